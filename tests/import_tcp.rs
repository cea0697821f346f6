//! NMEA 0183 over TCP in a capture: a capture built here (Ethernet/IPv4/TCP through etherparse's
//! PacketBuilder, pcap headers by hand) of an MFD serving RMC, GGA, GLL, AIVDM … on a TCP port,
//! with lines split across segments, a retransmission, a segment out of order, the handshake,
//! sequence numbers wrapping and an unrelated JSON flow beside it; the same capture with a segment
//! that never comes; and the real HALO capture, whose TCP flows hold no NMEA.
//!
//! The expected times are worked out here from the segments alone: a byte is readable once it
//! and every byte before it have come, and a line takes the time its line ending is readable.

use crate::util::{ais_type1, root};
use etherparse::PacketBuilder;
use lookout::core::import::import_pcap;
use lookout::core::nmea::checksum;
use lookout::core::sensors::{SensorEvent, UtcTime};
use std::path::Path;

/// The seed for `examples/fuzz_inputs.rs`: the capture built by [`nmea_capture`].
const SEED: &str = "tests/data/tcp/nmea_over_tcp.pcap";

const MFD: ([u8; 4], u16) = ([192, 168, 1, 10], 10110);
const CLIENT: ([u8; 4], u16) = ([192, 168, 1, 20], 51234);
const WEB: ([u8; 4], u16) = ([10, 0, 0, 5], 80);
const BROWSER: ([u8; 4], u16) = ([192, 168, 1, 20], 40000);
/// 2024-08-11T09:20:00Z, microseconds.
const T0_US: i64 = 1_723_368_000_000_000;
/// The MFD's initial sequence number: its stream wraps past 2³² after 300 bytes.
const MFD_ISN: u32 = u32::MAX - 300;
/// Bytes per segment of the MFD's stream: lines are split across segments.
const SEGMENT_BYTES: usize = 97;

fn sentence(body: &str) -> String {
    format!("${body}*{:02X}", checksum(body))
}

/// What the MFD sends, in order.
fn sentences() -> Vec<String> {
    let mut v = vec![
        sentence("GPRMC,092000.00,A,5310.2000,N,00524.9000,E,0.1,90.0,110824,,,A"),
        sentence("GPGGA,092000.00,5310.2000,N,00524.9000,E,1,09,0.9,1.2,M,47.0,M,,"),
        sentence("GPGLL,5310.2000,N,00524.9000,E,092000.00,A,A"),
    ];
    for k in 0..10 {
        v.push(ais_type1(244_000_000 + k, 53.17 + k as f64 * 0.001, 5.41, 4.5, 30.0 + k as f64, 31));
    }
    v.push(sentence("HEHDT,90.5,T"));
    let tag = "s:MFD001,c:1723368001";
    v.push(format!("\\{tag}*{:02X}\\{}", checksum(tag), sentence("HEHDT,90.6,T")));
    v.push(sentence("GPVTG,90.0,T,,M,0.1,N,0.2,K,A"));
    v
}

fn stream() -> Vec<u8> {
    sentences().iter().flat_map(|s| format!("{s}\r\n").into_bytes()).collect()
}

/// One Ethernet/IPv4/TCP frame; `flags` holds `S`, `A` and `F` as set.
fn tcp(from: ([u8; 4], u16), to: ([u8; 4], u16), seq: u32, flags: &str, payload: &[u8]) -> Vec<u8> {
    let mut b = PacketBuilder::ethernet2([2, 0, 0, 0, 0, 1], [2, 0, 0, 0, 0, 2])
        .ipv4(from.0, to.0, 64)
        .tcp(from.1, to.1, seq, 65535);
    if flags.contains('S') {
        b = b.syn();
    }
    if flags.contains('A') {
        b = b.ack(1);
    }
    if flags.contains('F') {
        b = b.fin();
    }
    let mut out = Vec::new();
    b.write(&mut out, payload).unwrap();
    out
}

fn udp(from: ([u8; 4], u16), to: ([u8; 4], u16), payload: &[u8]) -> Vec<u8> {
    let b = PacketBuilder::ethernet2([2, 0, 0, 0, 0, 1], [0xff; 6]).ipv4(from.0, to.0, 64).udp(from.1, to.1);
    let mut out = Vec::new();
    b.write(&mut out, payload).unwrap();
    out
}

/// A legacy little-endian pcap (microsecond times) of Ethernet frames.
fn pcap_file(frames: &[(i64, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    for v in [0xa1b2_c3d4u32, 0x0004_0002, 0, 0, 262_144, 1] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for (t_us, f) in frames {
        for v in [(t_us / 1_000_000) as u32, (t_us % 1_000_000) as u32, f.len() as u32, f.len() as u32] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(f);
    }
    out
}

/// The MFD's data segments as sent: stream byte range and capture time, in capture order.
/// Segment 3 comes twice (the second time with 10 bytes more in front), segment 6 before 5,
/// and `lost` (if any) never comes.
fn mfd_segments(lost: Option<usize>) -> Vec<(std::ops::Range<usize>, i64)> {
    let len = stream().len();
    let ranges: Vec<_> = (0..len).step_by(SEGMENT_BYTES).map(|a| a..(a + SEGMENT_BYTES).min(len)).collect();
    let mut order: Vec<usize> = (0..ranges.len()).collect();
    order.swap(5, 6);
    let mut sent = Vec::new();
    for (slot, &k) in order.iter().enumerate() {
        let t_us = T0_US + 1_000_000 + slot as i64 * 100_000;
        if Some(k) != lost {
            sent.push((ranges[k].clone(), t_us));
        }
        if k == 4 && lost.is_none() {
            sent.push((ranges[3].start - 10..ranges[3].end, t_us + 20_000)); // the retransmission
        }
    }
    sent
}

/// The capture: handshake, the MFD's stream, an NMEA datagram, a JSON flow beside, and the FIN.
fn nmea_capture(lost: Option<usize>) -> Vec<u8> {
    let s = stream();
    let seq = |at: usize| MFD_ISN.wrapping_add(1).wrapping_add(at as u32);
    let mut frames = vec![
        (T0_US, tcp(CLIENT, MFD, 7000, "S", b"")),
        (T0_US + 1_000, tcp(MFD, CLIENT, MFD_ISN, "SA", b"")),
        (T0_US + 2_000, tcp(CLIENT, MFD, 7001, "A", b"")),
        (
            T0_US + 1_050_000,
            udp(MFD, ([192, 168, 1, 255], 10110), format!("{}\r\n", sentence("GPHDT,91.0,T")).as_bytes()),
        ),
    ];
    for (range, t_us) in mfd_segments(lost) {
        frames.push((t_us, tcp(MFD, CLIENT, seq(range.start), "A", &s[range])));
        frames.push((t_us + 500, tcp(CLIENT, MFD, 7001, "A", b"")));
    }
    let mut json_seq = 90_000u32;
    for k in 0..12 {
        let json = format!("{{\"name\":\"Batt Voltage\",\"value\":26.{k}}}\n");
        frames.push((T0_US + 1_010_000 + k * 150_000, tcp(WEB, BROWSER, json_seq, "A", json.as_bytes())));
        json_seq += json.len() as u32;
    }
    // the JSON flow goes on for a while, so that a hole in the MFD's stream times out
    frames.push((T0_US + 9_000_000, tcp(WEB, BROWSER, json_seq, "A", b"")));
    frames.push((T0_US + 9_500_000, tcp(MFD, CLIENT, seq(s.len()), "AF", b"")));
    frames.sort_by_key(|(t, _)| *t);
    pcap_file(&frames)
}

/// Each sentence's expected time: when its line ending became readable in order (bytes that
/// never came do not hold the rest back: the receiver had them, only the capture missed them).
fn expected_times(segments: &[(std::ops::Range<usize>, i64)]) -> Vec<UtcTime> {
    let s = stream();
    let mut first_seen = vec![i64::MAX; s.len()];
    for (range, t_us) in segments {
        for b in range.clone() {
            first_seen[b] = first_seen[b].min(*t_us);
        }
    }
    let mut readable = Vec::with_capacity(s.len());
    let mut latest = i64::MIN;
    for t in first_seen {
        if t != i64::MAX {
            latest = latest.max(t);
        }
        readable.push(latest);
    }
    let mut at = 0;
    sentences()
        .iter()
        .map(|line| {
            at += line.len(); // the CR
            let t = UtcTime(readable[at]);
            at += 2;
            t
        })
        .collect()
}

fn nmea_events(events: &[SensorEvent]) -> Vec<(UtcTime, String)> {
    events
        .iter()
        .filter_map(|e| match e {
            SensorEvent::Nmea { time, line } => Some((*time, line.clone())),
            _ => None,
        })
        .collect()
}

fn import_bytes(bytes: &[u8], name: &str) -> lookout::core::import::Imported {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    import_pcap(&path, |_| {}).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn nmea_on_a_tcp_stream_is_imported_once_in_order_with_the_times_it_became_readable() {
    let bytes = nmea_capture(None);
    let seed = root().join(SEED);
    if std::env::var_os("LOOKOUT_WRITE_SEEDS").is_some() {
        std::fs::write(&seed, &bytes).unwrap();
    }
    assert!(
        std::fs::read(&seed).ok() == Some(bytes.clone()),
        "{SEED} is not the capture built here: rerun with LOOKOUT_WRITE_SEEDS=1"
    );
    let got = import_bytes(&bytes, "nmea_over_tcp.pcap");
    let r = &got.report;
    eprintln!("{}", r.summary());
    let udp_line = (UtcTime(T0_US + 1_050_000), sentence("GPHDT,91.0,T"));
    let mut want: Vec<(UtcTime, String)> = expected_times(&mfd_segments(None)).into_iter().zip(sentences()).collect();
    want.push(udp_line);
    want.sort_by_key(|(t, _)| *t);
    assert_eq!(nmea_events(&got.events), want);
    assert_eq!(r.sentences["AIVDM"], 10);
    assert_eq!(r.sentence_count(), sentences().len() as u64 + 1);
    assert_eq!((r.bad_lines, r.tcp_nmea_flows, r.tcp_flows_without_nmea), (0, 1, 1), "{:?}", r.first_bad);
    let tcp = &r.capture.as_ref().unwrap().tcp;
    assert_eq!(tcp.retransmitted_segments, 1);
    assert_eq!(tcp.retransmitted_bytes, SEGMENT_BYTES as u64 + 10);
    assert_eq!(tcp.out_of_order_segments, 1);
    assert_eq!(tcp.holes, 0);
    assert_eq!(tcp.flows, 3); // the MFD's stream, the client's SYN and ACKs, the JSON flow
    assert!(r.summary().contains("TCP: "), "{}", r.summary());
}

#[test]
fn a_segment_that_never_comes_is_a_named_hole_and_the_lines_after_it_are_read() {
    let lost = 4;
    let got = import_bytes(&nmea_capture(Some(lost)), "lost.pcap");
    let r = &got.report;
    let summary = r.summary();
    eprintln!("{summary}");
    let hole = lost * SEGMENT_BYTES..(lost + 1) * SEGMENT_BYTES;
    // The sentences wholly outside the hole, in order; those it touches are gone.
    let mut at = 0;
    let mut want = Vec::new();
    for (line, time) in sentences().into_iter().zip(expected_times(&mfd_segments(Some(lost)))) {
        let span = at..at + line.len() + 2;
        at = span.end;
        if span.end <= hole.start || span.start >= hole.end {
            want.push((time, line));
        }
    }
    let lines: Vec<(UtcTime, String)> = nmea_events(&got.events).into_iter().filter(|(_, l)| !l.starts_with("$GPHDT")).collect();
    assert_eq!(lines, want);
    assert!(want.len() < sentences().len() - 1, "the hole cuts lines");
    // The line the hole begins in and the one it ends in are cut: both bad, named.
    assert_eq!(r.bad_lines, 2, "{:?}", r.first_bad);
    assert!(r.first_bad[0].contains("line cut by a hole of 97 bytes"), "{:?}", r.first_bad);
    assert!(r.first_bad[0].contains("192.168.1.10:10110 → 192.168.1.20:51234"), "{:?}", r.first_bad);
    assert!(summary.contains("1 hole of 97 bytes (192.168.1.10:10110 → 192.168.1.20:51234 at "), "{summary}");
    // The hole lies where the segment after it came (segment 6, which overtook 5).
    let first = got.report.first.unwrap();
    assert!(
        summary.contains(&format!("at {:.1} s)", UtcTime(T0_US + 1_500_000).seconds_since(first))),
        "{summary}"
    );
}

#[test]
fn the_real_captures_tcp_flows_hold_no_nmea_and_give_no_bad_lines() {
    // The HALO capture's TCP: a WebSocket of JSON from 10.56.0.1:80 and a TLS flow, with their ACKs.
    let got = import_pcap(&root().join("tests/data/radar/halo_and_0183.pcap.gz"), |_| {}).unwrap();
    let r = &got.report;
    eprintln!("{}", r.summary());
    assert_eq!(r.bad_lines, 0, "{:?}", r.first_bad);
    assert_eq!((r.tcp_nmea_flows, r.tcp_flows_without_nmea), (0, 2));
    let c = r.capture.as_ref().unwrap();
    assert_eq!((c.tcp.segments, c.tcp.flows, c.tcp.holes), (137, 4, 0));
    // what it imported before TCP was read: the same
    assert_eq!((r.sentence_count(), r.spokes, c.udp_datagrams, c.not_udp), (829, 6528, 1538, 146));
    assert!(Path::new(&root().join(SEED)).exists());
}
