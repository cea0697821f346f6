//! The reassembler on hand-made segments (order, retransmissions, wraparound, holes, limits), and
//! TCP read from built captures (IPv4, IPv6, Ethernet padding, IP fragments).

use super::*;
use crate::core::capture::tests::pcap_file;
use crate::core::capture::{read_capture_from, read_udp_from};
use etherparse::PacketBuilder;
use std::path::Path;

const A: &str = "192.168.1.10:10110";
const B: &str = "192.168.1.20:51234";

fn addr(s: &str) -> SocketAddr {
    s.parse().unwrap()
}

/// Feeds segments of the flow A → B (or any other) and keeps what comes out.
#[derive(Default)]
struct Run {
    flows: TcpFlows,
    stats: TcpStats,
    items: Vec<CaptureItem>,
}

impl Run {
    /// One segment at `t_s`; `flags` holds `S`, `F` and `R` as set.
    fn seg_of(&mut self, from: &str, to: &str, t_s: f64, seq: u32, flags: &str, payload: &[u8]) {
        let seg = Segment {
            time: UtcTime::from_seconds(t_s),
            source: addr(from),
            destination: addr(to),
            seq,
            syn: flags.contains('S'),
            fin: flags.contains('F'),
            rst: flags.contains('R'),
            payload,
        };
        let items = &mut self.items;
        self.flows.segment(seg, &mut self.stats, &mut |i| items.push(i));
    }

    fn seg(&mut self, t_s: f64, seq: u32, flags: &str, payload: &[u8]) {
        self.seg_of(A, B, t_s, seq, flags, payload);
    }

    fn finish(&mut self, t_s: f64) {
        let items = &mut self.items;
        self.flows.finish(UtcTime::from_seconds(t_s), &mut self.stats, &mut |i| items.push(i));
    }

    /// The flow A → B as text: chunks as they are, holes as `[hole N]`, the end as `[end]`.
    fn text(&self) -> String {
        let mut s = String::new();
        for i in &self.items {
            match i {
                CaptureItem::TcpData(c) if c.source == addr(A) => s += &String::from_utf8_lossy(&c.bytes),
                CaptureItem::TcpHole(h) if h.source == addr(A) => s += &format!("[hole {}]", h.bytes),
                CaptureItem::TcpEnd(e) if e.source == addr(A) => s += "[end]",
                _ => {}
            }
        }
        s
    }

    /// Whether the chunks came at these times (seconds).
    fn chunks_at(&self, times_s: &[f64]) -> bool {
        let got: Vec<UtcTime> = self
            .items
            .iter()
            .filter_map(|i| match i {
                CaptureItem::TcpData(c) => Some(c.time),
                _ => None,
            })
            .collect();
        got == times_s.iter().map(|t| UtcTime::from_seconds(*t)).collect::<Vec<_>>()
    }
}

#[test]
fn a_connection_from_syn_to_fin_gives_its_bytes_once_in_order() {
    let mut r = Run::default();
    r.seg(1.0, 1000, "S", b"");
    r.seg(1.1, 1001, "", b"$GPHDT,1");
    r.seg(1.2, 1009, "", b"0.0,T*00\r\n");
    r.seg(1.3, 1019, "F", b"");
    r.seg(1.4, 1019, "F", b""); // FIN again
    assert_eq!(r.text(), "$GPHDT,10.0,T*00\r\n[end]");
    assert!(r.chunks_at(&[1.1, 1.2]), "{:?}", r.items);
    assert_eq!(r.stats.flows, 1);
    assert_eq!(r.stats.bytes_delivered, 18);
    assert_eq!(r.stats.holes, 0);
    r.finish(2.0);
    assert_eq!(r.text(), "$GPHDT,10.0,T*00\r\n[end]", "an ended flow ends once");
}

#[test]
fn retransmissions_are_dropped_also_when_they_overlap_in_part() {
    let mut r = Run::default();
    r.seg(1.0, 100, "S", b"");
    r.seg(1.1, 101, "", b"hello");
    r.seg(1.2, 101, "", b"hello"); // whole
    r.seg(1.3, 103, "", b"llo wor"); // three old, four new
    r.seg(1.4, 98, "", b"xyzhello world"); // starts before the stream: twelve old, two new
    assert_eq!(r.text(), "hello world");
    assert_eq!(r.stats.retransmitted_segments, 3);
    assert_eq!(r.stats.retransmitted_bytes, 5 + 3 + 12);
}

#[test]
fn out_of_order_segments_wait_for_the_gap_and_come_at_the_time_it_fills() {
    let mut r = Run::default();
    r.seg(1.0, 0, "S", b"");
    r.seg(1.1, 1, "", b"one ");
    r.seg(1.2, 9, "", b"three ");
    r.seg(1.3, 15, "", b"four");
    r.seg(1.4, 5, "", b"two ");
    assert_eq!(r.text(), "one two three four");
    assert!(r.chunks_at(&[1.1, 1.4]), "{:?}", r.items);
    assert_eq!(r.stats.out_of_order_segments, 2);
    assert_eq!(r.flows.buffered_cost(), 0);
}

#[test]
fn sequence_numbers_wrap_around() {
    let mut r = Run::default();
    let isn = u32::MAX - 3; // data starts at MAX − 2: three bytes before the wrap
    r.seg(1.0, isn, "S", b"");
    r.seg(1.1, isn.wrapping_add(1), "", b"abcdef");
    r.seg(1.2, isn.wrapping_add(13), "", b"mnop"); // past the wrap, out of order
    r.seg(1.3, isn.wrapping_add(7), "", b"ghijkl");
    r.seg(1.4, isn.wrapping_add(4), "", b"defg"); // retransmission across the wrap
    r.seg(1.5, isn.wrapping_add(17), "F", b"");
    assert_eq!(r.text(), "abcdefghijklmnop[end]");
    assert_eq!(r.stats.retransmitted_bytes, 4);
}

#[test]
fn a_capture_starting_mid_stream_starts_at_the_first_segment() {
    let mut r = Run::default();
    r.seg(1.0, 7_000_000, "", b"GGA,1*00\r\n$GPHDT");
    r.seg(1.1, 6_999_990, "", b"old bytes!"); // before the first seen: dropped
    r.seg(1.2, 7_000_016, "", b",1.0,T*00\r\n");
    assert_eq!(r.text(), "GGA,1*00\r\n$GPHDT,1.0,T*00\r\n");
    assert_eq!(r.stats.retransmitted_segments, 1);
    // A flow first seen by a pure ACK starts there too.
    let mut r = Run::default();
    r.seg(1.0, 500, "", b"");
    r.seg(1.1, 504, "", b"efgh");
    r.seg(1.2, 500, "", b"abcd");
    assert_eq!(r.text(), "abcdefgh");
}

#[test]
fn a_hole_that_never_fills_is_skipped_after_the_timeout_and_counted() {
    let mut r = Run::default();
    r.seg(1.0, 0, "S", b"");
    r.seg(1.0, 1, "", b"before ");
    r.seg(2.0, 21, "", b"after "); // 13 bytes never come
    r.seg(3.0, 27, "", b"more ");
    assert_eq!(r.text(), "before ");
    r.seg(2.0 + TCP_HOLE_TIMEOUT_S + 0.5, 32, "", b"still");
    assert_eq!(r.text(), "before [hole 13]after more still");
    // The bytes after the hole are readable from when they came, not from when it was given up.
    assert!(r.chunks_at(&[1.0, 2.0, 3.0, 7.5]), "{:?}", r.items);
    let hole = r.items.iter().find_map(|i| if let CaptureItem::TcpHole(h) = i { Some(h.time) } else { None });
    assert_eq!(hole, Some(UtcTime::from_seconds(2.0)), "the hole lies where the bytes after it were seen");
    assert_eq!((r.stats.holes, r.stats.hole_bytes, r.stats.holes_for_memory), (1, 13, 0));
    // A late retransmission of the hole's bytes is dropped: they were given up.
    r.seg(8.0, 8, "", b"missing bytes");
    assert_eq!(r.stats.retransmitted_segments, 1);
}

#[test]
fn a_quiet_flow_with_a_hole_is_swept_and_the_end_of_capture_skips_what_is_left() {
    let mut r = Run::default();
    r.seg(1.0, 0, "S", b"");
    r.seg(1.0, 1, "", b"a");
    r.seg(1.1, 3, "", b"c");
    // no more from this flow; another flow's segments move the clock on
    r.seg_of(B, A, 10.0, 77, "", b"");
    assert_eq!(r.text(), "a[hole 1]c");
    r.seg(10.5, 4, "", b"d");
    r.seg(10.6, 6, "", b"f");
    r.finish(11.0);
    assert_eq!(r.text(), "a[hole 1]cd[hole 1]f[end]");
    assert_eq!(r.stats.holes, 2);
}

#[test]
fn bytes_missing_before_a_fin_are_a_hole_at_the_end() {
    let mut r = Run::default();
    r.seg(1.0, 0, "S", b"");
    r.seg(1.0, 1, "", b"abc");
    r.seg(1.1, 10, "F", b"jk"); // 6 bytes missing, then the FIN after k
    r.finish(1.2);
    assert_eq!(r.text(), "abc[hole 6]jk[end]");
}

#[test]
fn rst_ends_the_flow_at_once_and_a_new_syn_starts_a_new_connection() {
    let mut r = Run::default();
    r.seg(1.0, 0, "S", b"");
    r.seg(1.0, 1, "", b"one");
    r.seg(1.1, 8, "", b"late"); // out of order, the gap never fills
    r.seg(1.2, 4, "R", b"");
    r.seg(1.3, 4, "", b"gap!"); // after the reset: dropped
    assert_eq!(r.text(), "one[hole 4]late[end]");
    r.seg(2.0, 90_000, "S", b"");
    r.seg(2.1, 90_001, "", b"two");
    r.finish(3.0);
    assert_eq!(r.text(), "one[hole 4]late[end]two[end]");
    assert_eq!(r.stats.flows, 2);
}

#[test]
fn a_stray_segment_far_ahead_is_dropped_while_the_stream_flows_and_a_stall_jumps_ahead() {
    let mut r = Run::default();
    r.seg(1.0, 0, "S", b"");
    r.seg(1.0, 1, "", b"ab");
    r.seg(1.1, 1_000_000, "", b"stray");
    r.seg(1.2, 3, "", b"cd");
    assert_eq!(r.text(), "abcd");
    assert_eq!(r.stats.out_of_window_segments, 1);
    // The capture loses a megabyte: after the timeout without progress the stream jumps.
    r.seg(1.3, 2_000_005, "", b"x");
    r.seg(1.2 + TCP_HOLE_TIMEOUT_S + 1.0, 2_000_006, "", b"yz");
    r.seg(1.2 + TCP_HOLE_TIMEOUT_S + 1.1, 2_000_008, "", b"!");
    assert_eq!(r.text(), "abcd[hole 2000001]yz!");
}

#[test]
fn a_flood_of_out_of_order_data_stays_within_the_buffer() {
    let mut r = Run::default();
    r.seg(0.0, 0, "S", b"");
    let chunk = [b'x'; 1000];
    // The first byte never comes; 2000 segments (2 MB) pile up behind it within one second.
    for k in 0..2000u32 {
        r.seg(k as f64 * 1e-4, 2 + k * 1000, "", &chunk);
        assert!(r.flows.buffered_cost() <= MAX_TCP_BUFFERED_BYTES, "{}", r.flows.buffered_cost());
    }
    assert!(r.stats.holes_for_memory >= 1, "{:?}", r.stats);
    assert_eq!(r.stats.hole_bytes, 1);
    r.finish(1.0);
    assert_eq!(r.stats.bytes_delivered, 2_000_000);
}

#[test]
fn flows_beyond_the_limit_end_the_flow_idle_longest() {
    let mut r = Run::default();
    for k in 0..(MAX_TCP_FLOWS as u16 + 10) {
        let from = format!("10.0.0.1:{}", 1000 + k);
        r.seg_of(&from, B, k as f64 * 1e-3, 1, "", b"abc");
        r.seg_of(&from, B, k as f64 * 1e-3, 8, "", b"kept"); // out of order, kept
        assert!(r.flows.open_flows() <= MAX_TCP_FLOWS);
    }
    assert_eq!(r.stats.evicted_flows, 10);
    assert_eq!(r.stats.flows, MAX_TCP_FLOWS as u64 + 10);
    let ends = r.items.iter().filter(|i| matches!(i, CaptureItem::TcpEnd(_))).count();
    assert_eq!(ends, 10);
    // the evicted flows' kept bytes came out after their hole
    assert_eq!(r.stats.holes, 10);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(500))]
    /// Any segments never panic and stay within the limits.
    #[test]
    fn arbitrary_segments_never_panic(segs in proptest::collection::vec(
        (0u8..4, proptest::prelude::any::<u32>(), 0u8..16, 0i32..3000, proptest::collection::vec(proptest::prelude::any::<u8>(), 0..300)), 0..200)) {
        let mut r = Run::default();
        let base = segs.first().map_or(0, |s| s.1);
        for (who, seq, flags, dt_ms, payload) in &segs {
            let from = format!("10.0.0.{}:1", who);
            // mostly near one sequence number, sometimes anywhere
            let seq = if flags & 8 == 0 { base.wrapping_add(seq % 5000) } else { *seq };
            let f = format!("{}{}{}", if flags & 1 != 0 { "S" } else { "" }, if flags & 2 != 0 { "F" } else { "" }, if flags & 4 != 0 && flags & 8 != 0 { "R" } else { "" });
            r.seg_of(&from, B, *dt_ms as f64 * 1e-3, seq, &f, payload);
            proptest::prop_assert!(r.flows.buffered_cost() <= MAX_TCP_BUFFERED_BYTES);
        }
        r.finish(10.0);
        let delivered: usize = r.items.iter().map(|i| match i { CaptureItem::TcpData(c) => c.bytes.len(), _ => 0 }).sum();
        proptest::prop_assert_eq!(delivered as u64, r.stats.bytes_delivered);
    }

    /// A stream cut into segments, shuffled and partly sent twice, comes out whole and once.
    #[test]
    fn a_shuffled_stream_with_duplicates_comes_out_whole(len in 1usize..4000, cuts in proptest::collection::vec(16usize..200, 1..300),
                                                          order in proptest::collection::vec(proptest::prelude::any::<u32>(), 300),
                                                          isn in proptest::prelude::any::<u32>()) {
        let stream: Vec<u8> = (0..len).map(|i| (i * 31 % 251) as u8).collect();
        let mut pieces = Vec::new();
        let mut at = 0;
        for c in cuts.iter().cycle().take(len) {
            if at >= len { break; }
            let end = (at + c).min(len);
            pieces.push((at, end));
            at = end;
        }
        let mut sent: Vec<(usize, usize)> = pieces.iter().copied().chain(pieces.iter().step_by(3).copied()).collect();
        let mut keyed: Vec<(u32, (usize, usize))> = sent.drain(..).enumerate().map(|(i, p)| (order[i % order.len()], p)).collect();
        keyed.sort_by_key(|(k, _)| *k);
        let mut r = Run::default();
        r.seg(0.0, isn, "S", b"");
        for (_, (a, b)) in keyed {
            r.seg(0.5, isn.wrapping_add(1 + a as u32), "", &stream[a..b]);
        }
        r.finish(1.0);
        let got: Vec<u8> = r.items.iter().flat_map(|i| match i { CaptureItem::TcpData(c) => c.bytes.clone(), _ => Vec::new() }).collect();
        proptest::prop_assert_eq!(got, stream);
        proptest::prop_assert_eq!(r.stats.holes, 0);
    }
}

// ---- TCP in built captures ----

fn tcp_frame_v4(seq: u32, flags: &str, payload: &[u8]) -> Vec<u8> {
    let mut b = PacketBuilder::ethernet2([1; 6], [2; 6])
        .ipv4([192, 168, 1, 10], [192, 168, 1, 20], 64)
        .tcp(10110, 51234, seq, 1024);
    if flags.contains('S') {
        b = b.syn();
    }
    if flags.contains('F') {
        b = b.fin();
    }
    let mut out = Vec::new();
    b.write(&mut out, payload).unwrap();
    out
}

fn capture_items(frames: &[(f64, Vec<u8>)]) -> (Vec<CaptureItem>, crate::core::capture::CaptureStats) {
    let mut items = Vec::new();
    let stats = read_capture_from(&pcap_file(frames)[..], Path::new("tcp.pcap"), |i| items.push(i)).unwrap();
    (items, stats)
}

fn stream_of(items: &[CaptureItem]) -> Vec<u8> {
    items
        .iter()
        .flat_map(|i| match i {
            CaptureItem::TcpData(c) => c.bytes.clone(),
            _ => Vec::new(),
        })
        .collect()
}

#[test]
fn tcp_over_ipv4_with_ethernet_padding_is_read_and_read_udp_leaves_it_alone() {
    let mut short = tcp_frame_v4(12, "", b"c\n");
    short.resize(60, 0); // Ethernet pads short frames: the padding is not stream data
    let frames = vec![
        (1.0, tcp_frame_v4(9, "S", b"")),
        (1.1, tcp_frame_v4(10, "", b"ab")),
        (1.2, short),
        (1.3, tcp_frame_v4(14, "F", b"")),
    ];
    let (items, stats) = capture_items(&frames);
    assert_eq!(stream_of(&items), b"abc\n");
    assert!(matches!(items.last(), Some(CaptureItem::TcpEnd(_))), "{items:?}");
    assert_eq!((stats.tcp.segments, stats.tcp.flows, stats.not_udp), (4, 1, 4));
    let mut n = 0;
    let udp_stats = read_udp_from(&pcap_file(&frames)[..], Path::new("tcp.pcap"), |_| n += 1).unwrap();
    assert_eq!(n, 0);
    assert_eq!(udp_stats.tcp, TcpStats::default());
    assert_eq!(udp_stats.not_udp, 4);
}

#[test]
fn tcp_over_ipv6_and_in_ip_fragments_is_read() {
    let v6 = |seq: u32, payload: &[u8]| {
        let b = PacketBuilder::ethernet2([1; 6], [2; 6])
            .ipv6([0xfe; 16], [0xfd; 16], 64)
            .tcp(10110, 4000, seq, 1024);
        let mut out = Vec::new();
        b.write(&mut out, payload).unwrap();
        out
    };
    let (items, stats) = capture_items(&[(1.0, v6(5, b"$GP")), (1.1, v6(8, b"HDT"))]);
    assert_eq!(stream_of(&items), b"$GPHDT");
    assert_eq!(stats.tcp.flows, 1);
    // One IPv4 TCP segment of 3000 bytes sent as three fragments, out of order.
    let payload: Vec<u8> = (0..3000u32).map(|i| (i % 200) as u8 + 32).collect();
    let whole = tcp_frame_v4(1, "", &payload);
    let ip = &whole[14..];
    let body = &ip[20..];
    let mut frames = Vec::new();
    for (i, part) in body.chunks(1480).enumerate() {
        let mut h = ip[..20].to_vec();
        let more = (i + 1) * 1480 < body.len();
        let off = (i * 1480 / 8) as u16 | if more { 0x2000 } else { 0 };
        h[2..4].copy_from_slice(&((20 + part.len()) as u16).to_be_bytes());
        h[4..6].copy_from_slice(&7u16.to_be_bytes());
        h[6..8].copy_from_slice(&off.to_be_bytes());
        h[10..12].copy_from_slice(&[0, 0]);
        let mut f = whole[..14].to_vec();
        f.extend_from_slice(&h);
        f.extend_from_slice(part);
        frames.push((2.0, f));
    }
    frames.swap(0, 2);
    let (items, stats) = capture_items(&frames);
    assert_eq!(stream_of(&items), payload, "{stats:?}");
}
