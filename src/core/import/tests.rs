//! Unit tests of the importers on small made-up logs: where receive times come from, how bad
//! lines are named, and IEC 61162-450 payloads. The real recordings are in `tests/import.rs`.

use super::pcap::nmea_lines_of;
use super::*;
use crate::core::nmea::checksum;
use proptest::prelude::Strategy;

fn sentence(body: &str) -> String {
    format!("${body}*{:02X}", checksum(body))
}

#[test]
fn times_come_from_rmc_and_are_spread_over_the_lines_between() {
    let log = [
        sentence("GPHDT,10.0,T"),
        sentence("GPRMC,120000.00,A,5300.0,N,00500.0,E,5.0,10.0,010124,,,A"),
        sentence("GPHDT,10.0,T"),
        sentence("GPHDT,10.0,T"),
        sentence("GPRMC,120003.00,A,5300.0,N,00500.0,E,5.0,10.0,010124,,,A"),
        sentence("GPHDT,10.0,T"),
    ]
    .join("\r\n");
    let got = import_nmea_bytes(log.as_bytes(), Path::new("x.log"), None);
    let t: Vec<f64> = got.events.iter().map(|e| e.time().seconds() - 1_704_110_400.0).collect();
    assert_eq!(got.report.time_source, TimeSource::Sentences);
    assert_eq!(t, vec![0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(got.report.sentences["GPHDT"], 4);
}

#[test]
fn tag_block_times_win_and_bad_lines_are_named() {
    let tag = |c: &str| {
        let f = format!("c:{c}");
        format!("\\{f}*{:02X}\\", checksum(&f))
    };
    let log = format!(
        "{}{}\n$GPHDT,10.0,T*00\n{}{}\ngarbage\n",
        tag("1700000000"),
        sentence("GPHDT,1.0,T"),
        tag("1700000005000"),
        sentence("AIVDM,1,1,,A,13aEOK?P00PD2wVMdLDRhgvL289?,0")
    );
    let got = import_nmea_bytes(log.as_bytes(), Path::new("tags.log"), None);
    assert_eq!(got.report.time_source, TimeSource::TagBlocks);
    assert_eq!(got.events.len(), 2);
    assert_eq!(got.events[1].time(), UtcTime::from_seconds(1_700_000_005.0));
    assert_eq!(got.report.bad_lines, 2);
    assert!(got.report.first_bad[0].starts_with("tags.log:2: bad checksum"), "{:?}", got.report.first_bad);
    assert!(got.report.first_bad[1].starts_with("tags.log:4: malformed"), "{:?}", got.report.first_bad);
}

#[test]
fn an_untimed_log_is_spaced_from_the_start_given() {
    let log = format!("{}\n{}\n", sentence("AIVDM,1,1,,A,13aEOK?P00PD2wVMdLDRhgvL289?,0"), sentence("GPHDT,1.0,T"));
    let start = UtcTime::parse_iso("2020-01-01T00:00:00Z").unwrap();
    let got = import_nmea_bytes(log.as_bytes(), Path::new("a.log"), Some(start));
    assert_eq!(got.report.time_source, TimeSource::None);
    assert_eq!(got.events[1].time(), start.plus_seconds(UNTIMED_LINE_SPACING_S));
}

#[test]
fn a_time_going_backwards_is_not_used() {
    let log = [
        sentence("GPZDA,120000.00,01,01,2024,00,00"),
        sentence("GPHDT,1.0,T"),
        sentence("GPZDA,110000.00,01,01,2024,00,00"),
        sentence("GPZDA,120002.00,01,01,2024,00,00"),
    ]
    .join("\n");
    let got = import_nmea_bytes(log.as_bytes(), Path::new("b.log"), None);
    let t: Vec<f64> = got.events.iter().map(|e| e.time().seconds() - 1_704_110_400.0).collect();
    let want = [0.0, 2.0 / 3.0, 4.0 / 3.0, 2.0];
    assert!(t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6), "{t:?}");
    assert_eq!(got.report.time_notes.len(), 1);
}

#[test]
fn lone_cr_and_cr_cr_lf_end_lines_as_lf_does() {
    let lines = [sentence("GPHDT,1.0,T"), sentence("GPHDT,2.0,T"), "junk".to_string(), sentence("GPHDT,3.0,T")];
    for end in ["\n", "\r\n", "\r\r\n", "\n\r", "\r"] {
        let got = import_nmea_bytes(lines.join(end).as_bytes(), Path::new("e.log"), None);
        assert_eq!(got.report.sentences["GPHDT"], 3, "line end {end:?}");
        assert_eq!(got.report.bad_lines, 1, "line end {end:?}");
        assert!(got.report.first_bad[0].starts_with("e.log:3: "), "line end {end:?}: {:?}", got.report.first_bad);
    }
}

#[test]
fn a_long_bad_line_is_quoted_by_its_start_and_length() {
    let line = format!("$GPHDT,{}*00", "9".repeat(1 << 20));
    let got = import_nmea_bytes(line.as_bytes(), Path::new("l.log"), None);
    let quoted = &got.report.first_bad[0];
    assert!(quoted.len() < 400, "{} bytes quoted", quoted.len());
    assert!(quoted.contains(&format!("({} bytes in all)", line.len())), "{quoted}");
}

fn written(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

#[test]
fn a_gzip_log_cut_short_keeps_the_lines_before_the_cut_and_says_where() {
    use std::io::Write;
    let log: String = (0..2000).map(|i| sentence(&format!("GPHDT,{}.0,T", i % 360)) + "\n").collect();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(log.as_bytes()).unwrap();
    let gz = gz.finish().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = written(&dir, "cut.log.gz", &gz[..gz.len() * 2 / 3]);
    let got = import_nmea_log(&path, None).unwrap();
    let kept = got.report.sentences["GPHDT"];
    assert!(kept > 100 && kept < 2000, "{kept} of 2000 lines kept");
    let why = got.report.stopped_early.as_deref().unwrap();
    assert!(why.contains("cut.log.gz: the gzip stream breaks off after"), "{why}");
    assert!(got.report.summary().contains("warning: "), "{}", got.report.summary());
    let whole = written(&dir, "whole.log.gz", &gz);
    assert_eq!(import_nmea_log(&whole, None).unwrap().report.stopped_early, None);
}

#[test]
fn an_empty_log_or_one_of_comments_only_is_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let empty = import_nmea_log(&written(&dir, "empty.log", b""), None).unwrap_err().to_string();
    assert!(empty.ends_with("empty.log: nothing to import: the file is empty"), "{empty}");
    let comments = import_nmea_log(&written(&dir, "c.log", b"# a header\n\n# more\n"), None)
        .unwrap_err()
        .to_string();
    assert!(comments.ends_with("nothing to import: it holds only 3 comment and blank lines"), "{comments}");
}

#[test]
fn iec_61162_450_datagrams_give_their_lines() {
    let s = sentence("GPHDT,1.0,T");
    let mut p = b"UdPbC\0".to_vec();
    p.extend_from_slice(format!("\\s:GP0001*00\\{s}\r\n").as_bytes());
    assert_eq!(nmea_lines_of(&p).unwrap(), vec![format!("\\s:GP0001*00\\{s}")]);
    assert!(nmea_lines_of(&[0x01, 0xb2, 0, 0]).is_none());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
    /// Any bytes import without a panic, and times never go backwards.
    #[test]
    fn arbitrary_logs_never_panic(lines in proptest::collection::vec(
        proptest::prop_oneof![
            proptest::string::string_regex("[$!\\\\][A-Z]{2,5},[0-9.,A-Z]{0,40}\\*[0-9A-F]{2}").unwrap(),
            proptest::string::string_regex(".{0,60}").unwrap(),
            (0u32..235959, 1u32..28, 1u32..12).prop_map(|(t, d, m)| {
                let body = format!("GPRMC,{t:06}.00,A,5300.0,N,00500.0,E,5.0,10.0,{d:02}{m:02}24,,,A");
                format!("${body}*{:02X}", checksum(&body))
            }),
        ], 0..40)) {
        let text = lines.join("\n");
        let got = import_nmea_bytes(text.as_bytes(), Path::new("p.log"), None);
        proptest::prop_assert!(got.events.windows(2).all(|w| w[0].time() <= w[1].time()));
        proptest::prop_assert_eq!(got.events.len() as u64, got.report.sentence_count());
    }
}

// ---- NMEA lines from TCP streams ----

mod tcp {
    use super::super::pcap::take_nmea_line;
    use super::super::tcp_lines::TcpLines;
    use super::*;
    use crate::core::capture::{CaptureItem, TcpChunk, TcpEnd, TcpHole};
    use std::net::SocketAddr;

    const FROM: &str = "192.168.1.10:10110";
    const TO: &str = "192.168.1.20:51234";

    /// Feeds one flow's chunks (`Some(bytes)`) and holes (`None` with its size) and ends it.
    struct Feed {
        lines: TcpLines,
        events: Vec<SensorEvent>,
        report: ImportReport,
    }

    impl Feed {
        fn new() -> Self {
            Feed {
                lines: TcpLines::default(),
                events: Vec::new(),
                report: ImportReport::new(Path::new("tcp.pcap"), TimeSource::Capture),
            }
        }

        fn item(&mut self, item: CaptureItem) {
            let events = &mut self.events;
            self.lines.take(item, &mut self.report, &mut |r, t, l| {
                take_nmea_line(events, r, t, l).map_err(|e| e.to_string())
            });
        }

        fn chunk_of(&mut self, from: &str, t_s: f64, bytes: &[u8]) {
            self.item(CaptureItem::TcpData(TcpChunk {
                time: UtcTime::from_seconds(t_s),
                source: from.parse().unwrap(),
                destination: TO.parse().unwrap(),
                bytes: bytes.to_vec(),
            }));
        }

        fn chunk(&mut self, t_s: f64, bytes: &[u8]) {
            self.chunk_of(FROM, t_s, bytes);
        }

        fn hole(&mut self, t_s: f64, bytes: u64) {
            self.item(CaptureItem::TcpHole(TcpHole {
                time: UtcTime::from_seconds(t_s),
                source: FROM.parse().unwrap(),
                destination: TO.parse().unwrap(),
                bytes,
            }));
        }

        fn end_of(&mut self, from: &str, t_s: f64) {
            let source: SocketAddr = from.parse().unwrap();
            self.item(CaptureItem::TcpEnd(TcpEnd {
                time: UtcTime::from_seconds(t_s),
                source,
                destination: TO.parse().unwrap(),
            }));
        }

        fn finish(&mut self, t_s: f64) {
            let events = &mut self.events;
            let on_line = &mut |r: &mut ImportReport, t, l: &str| take_nmea_line(events, r, t, l).map_err(|e| e.to_string());
            self.lines.finish(UtcTime::from_seconds(t_s), &mut self.report, on_line);
        }

        /// The lines imported, with their times.
        fn got(&self) -> Vec<(f64, String)> {
            self.events
                .iter()
                .map(|e| match e {
                    SensorEvent::Nmea { time, line } => (time.seconds(), line.clone()),
                    other => panic!("{other:?}"),
                })
                .collect()
        }
    }

    #[test]
    fn lines_split_across_chunks_are_joined_at_the_time_of_the_chunk_that_ends_them() {
        let (hdt, rmc) = (sentence("GPHDT,10.0,T"), sentence("GPRMC,120000.00,A,5300.0,N,00500.0,E,5.0,10.0,010124,,,A"));
        let tagged = format!("\\s:GP0001*{:02X}\\{hdt}", checksum("s:GP0001"));
        let stream = format!("{hdt}\r\n{rmc}\n{tagged}\r\r\n\n{hdt}");
        let mut f = Feed::new();
        let (a, b) = stream.as_bytes().split_at(10);
        let (b, c) = b.split_at(b.len() - 3);
        f.chunk(1.0, a);
        f.chunk(2.0, b);
        f.chunk(3.0, c);
        f.end_of(FROM, 4.0);
        let want = vec![(2.0, hdt.clone()), (2.0, rmc), (2.0, tagged), (4.0, hdt)];
        assert_eq!(f.got(), want);
        assert_eq!(f.report.sentences["GPHDT"], 3);
        assert_eq!((f.report.bad_lines, f.report.tcp_nmea_flows, f.report.tcp_flows_without_nmea), (0, 1, 0));
    }

    #[test]
    fn a_line_cut_by_a_hole_is_dropped_and_named_never_glued_to_what_follows() {
        let (whole, next) = (sentence("GPHDT,10.0,T"), sentence("GPHDT,11.0,T"));
        let mut f = Feed::new();
        f.chunk(1.0, format!("{next}\r\n{}", &whole[..8]).as_bytes());
        // The 4 bytes missing are whole[8..12]; the rest would complete the line if glued.
        f.hole(7.0, 4);
        f.chunk(7.0, format!("{}\r\n{next}\r\n", &whole[8..]).as_bytes());
        f.chunk(8.0, b"$GPHDT,1");
        f.hole(14.0, 100);
        f.chunk(14.0, format!("{next}\r\n").as_bytes()); // the hole ended at a line start
        f.end_of(FROM, 15.0);
        assert_eq!(f.got(), vec![(1.0, next.clone()), (7.0, next.clone()), (14.0, next.clone())]);
        assert_eq!(f.report.bad_lines, 3, "{:?}", f.report.first_bad);
        let bad = &f.report.first_bad;
        assert!(
            bad[0].contains("line cut by a hole of 4 bytes") && bad[0].contains(&format!("{FROM} → {TO}")),
            "{bad:?}"
        );
        assert!(bad[1].contains("the rest of a line cut by a hole"), "{bad:?}");
        assert!(bad[2].contains("hole of 100 bytes"), "{bad:?}");
        assert_eq!(f.report.tcp_holes.len(), 2);
    }

    #[test]
    fn a_stream_without_nmea_is_counted_as_such_and_gives_no_bad_lines() {
        let mut f = Feed::new();
        f.chunk(1.0, b"\x81~\x00\xa6{\"name\":\"Batt Voltage\",\"value\":26.37}");
        f.chunk(1.1, b"HTTP/1.1 101 Switching Protocols\r\n\r\n\x81\x05hello\n$not,nmea\n!neither\r\n");
        f.hole(2.0, 10);
        f.chunk(2.0, b"more json}\n");
        f.end_of(FROM, 3.0);
        assert!(f.events.is_empty());
        assert_eq!(f.report.bad_lines, 0, "{:?}", f.report.first_bad);
        assert_eq!((f.report.tcp_nmea_flows, f.report.tcp_flows_without_nmea), (0, 1));
        assert_eq!(f.report.tcp_lines_in_flows_without_nmea, 3);
    }

    #[test]
    fn bad_lines_before_the_first_good_sentence_count_once_the_flow_speaks_nmea() {
        let mut f = Feed::new();
        let long = format!("${}\r\n", "A".repeat(MAX_TCP_LINE_BYTES + 10));
        f.chunk(1.0, format!("0,T*00\r\n$GPHDT,1.0,T*00\r\n{long}{}\r\n", sentence("GPHDT,1.0,T")).as_bytes());
        // a second flow interleaved, with its own line buffer
        f.chunk_of("10.0.0.1:2000", 1.5, b"$GPHDT,2");
        f.chunk(2.0, b"$GPHDT,3");
        f.chunk_of("10.0.0.1:2000", 2.5, b".0,T*");
        f.chunk_of("10.0.0.1:2000", 2.6, format!("{:02X}\n", checksum("GPHDT,2.0,T")).as_bytes());
        f.end_of("10.0.0.1:2000", 3.0);
        f.finish(4.0);
        // The mid-stream start "0,T*00" does not look like NMEA: passed over. The bad checksum
        // and the overlong line are bad; the last "$GPHDT,3" ends with the capture, bad too.
        assert_eq!(f.got().iter().map(|(t, _)| *t).collect::<Vec<_>>(), vec![1.0, 2.6]);
        assert_eq!(f.report.bad_lines, 3, "{:?}", f.report.first_bad);
        assert!(f.report.first_bad[0].contains("tcp.pcap:2: TCP"), "{:?}", f.report.first_bad);
        assert!(f.report.first_bad[1].contains("longer than 1024 bytes"), "{:?}", f.report.first_bad);
        assert_eq!(f.report.tcp_nmea_flows, 2);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(500))]
        /// Any chunks and holes never panic; every event is a counted sentence.
        #[test]
        fn arbitrary_streams_never_panic(parts in proptest::collection::vec(
            (proptest::prelude::any::<bool>(), proptest::collection::vec(
                proptest::prop_oneof![proptest::prelude::any::<u8>(), proptest::sample::select(b"$!\\\r\n,*GPHDT0123456789".to_vec())], 0..200)), 0..30)) {
            let mut f = Feed::new();
            for (i, (hole, bytes)) in parts.iter().enumerate() {
                if *hole {
                    f.hole(i as f64, bytes.len() as u64);
                } else {
                    f.chunk(i as f64, bytes);
                }
            }
            f.end_of(FROM, 99.0);
            proptest::prop_assert_eq!(f.events.len() as u64, f.report.sentence_count());
        }
    }
}

/// The datagrams of a real capture through the radar side of the import.
fn radar_import(datagrams: &[crate::core::capture::UdpDatagram]) -> (Vec<crate::core::sensors::SensorEvent>, ImportReport) {
    let mut radars = super::radar::Radars::default();
    for d in datagrams {
        radars.add(d);
    }
    let mut report = ImportReport::new(Path::new("r.pcap"), TimeSource::Capture);
    let events = radars.finish(&mut report);
    (events, report)
}

#[test]
fn unreadable_spokes_are_counted_and_named_with_brand_time_and_offset_and_the_rest_kept() {
    let mut all = crate::core::radar::captures::datagrams("garmin_xhd_tx_on_off.pcap.gz");
    let k = all.iter().position(|d| d.destination.port() == 50102).unwrap() + 100;
    all[k].payload.truncate(636);
    let (events, report) = radar_import(&all);
    assert_eq!((events.len(), report.radar_errors), (2226, 1));
    let t = all[k].time.seconds_since(all[0].time);
    let want = format!("garmin spoke at {t:.3} s: sample count 698 but 600 bytes follow (offset 30)");
    assert_eq!(report.first_radar_errors, vec![want.clone()]);
    assert!(
        report.summary().contains(&format!("1 unreadable spokes, the first:\n    {want}")),
        "{}",
        report.summary()
    );
}

#[test]
fn raymarine_spokes_before_any_status_report_are_named_unreadable() {
    let all = crate::core::radar::captures::datagrams("raymarine_quantum2_power_up_transmit.pcapng.gz");
    let no_status: Vec<_> = all
        .into_iter()
        .filter(|d| crate::core::radar::raymarine::message_id(&d.payload) != Some(0x0028_0002))
        .collect();
    let (events, report) = radar_import(&no_status);
    assert!(events.is_empty());
    assert_eq!(report.radar_errors, 2837);
    assert!(
        report.first_radar_errors[0].starts_with("raymarine spoke at "),
        "{:?}",
        report.first_radar_errors
    );
    assert!(
        report.first_radar_errors[0].ends_with("the range is unknown (offset 0)"),
        "{:?}",
        report.first_radar_errors
    );
    assert_eq!(report.first_radar_errors.len(), QUOTED_RADAR_ERRORS);
}

/// The datagrams of the brands' captures, read once: the seeds of the proptest below.
fn brand_datagrams() -> &'static [crate::core::capture::UdpDatagram] {
    static D: std::sync::OnceLock<Vec<crate::core::capture::UdpDatagram>> = std::sync::OnceLock::new();
    D.get_or_init(|| {
        [
            "navico_halo20_range_changes.pcap.gz",
            "garmin_xhd_tx_on_off.pcap.gz",
            "raymarine_quantum2_power_up_transmit.pcapng.gz",
            "raymarine_e120_tx_standby.pcapng.gz",
        ]
        .into_iter()
        .flat_map(crate::core::radar::captures::datagrams)
        .collect()
    })
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(500))]
    /// Runs of real radar datagrams, some bytes replaced and some cut, never panic the radar
    /// import, and every spoke it keeps is counted and lies inside its revolution.
    #[test]
    fn mutated_radar_datagrams_never_panic(
        pick in 0usize..1_000_000,
        edits in proptest::collection::vec((0usize..40, 0usize..20_000, proptest::prelude::any::<u8>()), 0..12),
        cuts in proptest::collection::vec((0usize..40, 0usize..20_000), 0..4),
    ) {
        let all = brand_datagrams();
        let start = pick % (all.len() - 40);
        let mut run: Vec<_> = all[start..start + 40].to_vec();
        for (k, i, b) in edits {
            let p = &mut run[k].payload;
            if !p.is_empty() {
                let n = p.len();
                p[i % n] = b;
            }
        }
        for (k, n) in cuts {
            run[k].payload.truncate(n);
        }
        let (events, report) = radar_import(&run);
        proptest::prop_assert_eq!(events.len() as u64, report.spokes);
        for e in &events {
            if let crate::core::sensors::SensorEvent::Radar(s) = e {
                proptest::prop_assert!(s.angle_rel_bow < s.spokes_per_rev && s.range_m > 0.0);
            }
        }
    }
}
