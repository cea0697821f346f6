//! The real radar captures in `tests/data/radar`, read for the parsers' tests, and the edits
//! their never-panic proptests make to real packets (test builds only).

use crate::core::capture::{UdpDatagram, read_udp};
use std::path::PathBuf;

/// Every UDP datagram of `tests/data/radar/<name>`.
pub(crate) fn datagrams(name: &str) -> Vec<UdpDatagram> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/radar").join(name);
    let mut out = Vec::new();
    read_udp(&path, |d| out.push(d)).unwrap_or_else(|e| panic!("{e}"));
    out
}

/// The payloads of the datagrams sent to `port`, with their seconds since the capture's first datagram.
pub(crate) fn to_port(name: &str, port: u16) -> Vec<(f64, Vec<u8>)> {
    let all = datagrams(name);
    let t0 = all.first().map(|d| d.time).unwrap_or_default();
    all.into_iter()
        .filter(|d| d.destination.port() == port)
        .map(|d| (d.time.seconds_since(t0), d.payload))
        .collect()
}

/// A real packet with random edits: the bytes at `edits` (index modulo the length) replaced,
/// then cut to `cut` bytes.
pub(crate) fn mutated(seed: &[u8], edits: &[(usize, u8)], cut: usize) -> Vec<u8> {
    let mut v = seed.to_vec();
    for &(i, b) in edits {
        if !v.is_empty() {
            let n = v.len();
            v[i % n] = b;
        }
    }
    v.truncate(cut.min(v.len()));
    v
}
