//! Reading captures: datagrams, fragments, and damaged or cut-short files.
use super::*;
use etherparse::PacketBuilder;

/// A legacy little-endian pcap with Ethernet frames.
pub(super) fn pcap_file(frames: &[(f64, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(&0xa1b2_c3d4u32.to_le_bytes());
    out.extend_from_slice(&2u16.to_le_bytes());
    out.extend_from_slice(&4u16.to_le_bytes());
    out.extend_from_slice(&0i32.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&262_144u32.to_le_bytes());
    out.extend_from_slice(&1u32.to_le_bytes());
    for (t, f) in frames {
        out.extend_from_slice(&(t.trunc() as u32).to_le_bytes());
        out.extend_from_slice(&((t.fract() * 1e6).round() as u32).to_le_bytes());
        out.extend_from_slice(&(f.len() as u32).to_le_bytes());
        out.extend_from_slice(&(f.len() as u32).to_le_bytes());
        out.extend_from_slice(f);
    }
    out
}

fn udp_frame(payload: &[u8], port: u16) -> Vec<u8> {
    let b = PacketBuilder::ethernet2([1; 6], [2; 6])
        .ipv4([192, 168, 1, 2], [239, 2, 1, 1], 8)
        .udp(5000, port);
    let mut out = Vec::new();
    b.write(&mut out, payload).unwrap();
    out
}

/// Splits one UDP datagram into IPv4 fragments of at most `chunk` payload bytes (a multiple of 8).
fn fragments(payload: &[u8], port: u16, chunk: usize) -> Vec<Vec<u8>> {
    let whole = udp_frame(payload, port);
    let ip = &whole[14..];
    let ihl = (ip[0] & 15) as usize * 4;
    let body = &ip[ihl..];
    let mut out = Vec::new();
    for (i, part) in body.chunks(chunk).enumerate() {
        let mut h = ip[..ihl].to_vec();
        let more = (i + 1) * chunk < body.len();
        let off = (i * chunk / 8) as u16 | if more { 0x2000 } else { 0 };
        h[2..4].copy_from_slice(&((ihl + part.len()) as u16).to_be_bytes());
        h[4..6].copy_from_slice(&0x1234u16.to_be_bytes());
        h[6..8].copy_from_slice(&off.to_be_bytes());
        h[10..12].copy_from_slice(&[0, 0]);
        let sum = {
            let mut s = 0u32;
            for w in h.chunks(2) {
                s += u16::from_be_bytes([w[0], w[1]]) as u32;
            }
            while s > 0xffff {
                s = (s & 0xffff) + (s >> 16);
            }
            !(s as u16)
        };
        h[10..12].copy_from_slice(&sum.to_be_bytes());
        let mut f = whole[..14].to_vec();
        f.extend_from_slice(&h);
        f.extend_from_slice(part);
        out.push(f);
    }
    out
}

fn read(bytes: &[u8]) -> (Vec<UdpDatagram>, CaptureStats) {
    let mut got = Vec::new();
    let stats = read_udp_from(bytes, Path::new("test.pcap"), |d| got.push(d)).unwrap();
    (got, stats)
}

#[test]
fn plain_datagrams_keep_time_ports_and_payload() {
    let file = pcap_file(&[(100.25, udp_frame(b"$GPHDT,1.0,T*00\r\n", 10110)), (101.5, udp_frame(b"x", 7))]);
    let (got, stats) = read(&file);
    assert_eq!(got.len(), 2);
    assert_eq!(got[0].time, UtcTime(100_250_000));
    assert_eq!(got[0].destination.port(), 10110);
    assert_eq!(got[0].payload, b"$GPHDT,1.0,T*00\r\n");
    assert_eq!(stats.packets, 2);
    assert_eq!(stats.stopped_early, None);
}

#[test]
fn fragments_are_reassembled_in_any_order() {
    let payload: Vec<u8> = (0..17_160u32).map(|i| (i * 7 % 251) as u8).collect();
    let mut frags = fragments(&payload, 7059, 1480);
    assert!(frags.len() >= 12);
    frags.swap(1, 5);
    frags.reverse();
    let frames: Vec<(f64, Vec<u8>)> = frags.into_iter().map(|f| (5.0, f)).collect();
    let (got, stats) = read(&pcap_file(&frames));
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].payload, payload);
    assert_eq!(stats.reassembled, 1);
}

#[test]
fn a_capture_cut_short_keeps_what_came_before() {
    let file = pcap_file(&[(1.0, udp_frame(b"one", 1)), (2.0, udp_frame(b"two", 1))]);
    let cut = &file[..file.len() - 5];
    let (got, stats) = read(cut);
    assert_eq!(got.len(), 1);
    assert!(stats.stopped_early.as_deref().unwrap().contains("after packet 1"), "{stats:?}");
}

#[test]
fn gzip_is_recognised_and_a_broken_stream_keeps_the_good_part() {
    use std::io::Write;
    let file = pcap_file(&[(1.0, udp_frame(b"one", 1)), (2.0, udp_frame(&[9; 3000], 1))]);
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(&file).unwrap();
    let gz = gz.finish().unwrap();
    let (got, _) = read(&gz);
    assert_eq!(got.len(), 2);
    let (got, stats) = read(&gz[..gz.len() * 2 / 3]);
    assert!(got.len() <= 1);
    assert!(stats.stopped_early.is_some());
}

#[test]
fn not_a_capture_is_an_error_naming_the_file() {
    let e = read_udp_from(&b"$GPRMC,hello\r\n"[..], Path::new("notes.txt"), |_| {}).unwrap_err();
    assert!(e.to_string().starts_with("notes.txt: not a pcap"), "{e}");
    let e = read_udp_from(&b""[..], Path::new("empty.pcap"), |_| {}).unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
}

#[test]
fn lost_fragments_are_dropped_and_counted() {
    let payload = vec![3u8; 5000];
    let mut frames: Vec<(f64, Vec<u8>)> = Vec::new();
    // 50 datagrams each missing its last fragment, spread over 100 s.
    for k in 0..50 {
        let mut f = fragments(&payload, 7059, 1480);
        f.pop();
        for (j, mut part) in f.into_iter().enumerate() {
            part[14 + 4..14 + 6].copy_from_slice(&(k as u16).to_be_bytes());
            frames.push((k as f64 * 2.0 + j as f64 * 1e-3, part));
        }
    }
    let (got, stats) = read(&pcap_file(&frames));
    assert!(got.is_empty());
    assert_eq!(stats.incomplete_fragments, 50, "{stats:?}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
    /// Arbitrary bytes, and real captures with arbitrary bytes overwritten, never panic.
    #[test]
    fn arbitrary_input_never_panics(noise in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..600),
                                    at in 0usize..400, keep in 0usize..700) {
        let _ = read_udp_from(&noise[..], Path::new("noise"), |_| {});
        let mut frames = vec![(1.0, udp_frame(b"abc", 1))];
        frames.extend(fragments(&[5u8; 3000], 9, 1480).into_iter().map(|f| (2.0, f)));
        let mut file = pcap_file(&frames);
        let end = (at + noise.len()).min(file.len());
        let start = at.min(end);
        file[start..end].copy_from_slice(&noise[..end - start]);
        file.truncate(keep.max(24));
        let _ = read_udp_from(&file[..], Path::new("damaged"), |_| {});
    }
}
