//! Import of real recordings: every NMEA log in `tests/data/nmea`, and the Navico HALO capture in
//! `tests/data/radar`, checked against counts made here independently of Lookout's parsers.

use crate::util::root;
use lookout::core::import::{TimeSource, import_nmea_log, import_pcap, write_voyage};
use lookout::core::sensors::SensorEvent;
use lookout::core::voyage::VoyageDb;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

fn read_all(path: &Path) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap();
    if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::new();
        flate2::read::GzDecoder::new(&bytes[..]).read_to_end(&mut out).unwrap();
        out
    } else {
        bytes
    }
}

/// Sentences per address with a correct checksum, counted the simple way.
fn reference_counts(text: &str) -> BTreeMap<String, u64> {
    let mut counts = BTreeMap::new();
    for line in text.lines() {
        let line = line.trim();
        if !(line.starts_with('$') || line.starts_with('!')) {
            continue;
        }
        let Some(star) = line.rfind('*') else { continue };
        let body = &line[1..star];
        let Ok(sum) = u8::from_str_radix(line[star + 1..].trim(), 16) else { continue };
        if body.bytes().fold(0, |a, b| a ^ b) != sum {
            continue;
        }
        let address = body.split(',').next().unwrap();
        *counts.entry(address.to_string()).or_insert(0) += 1;
    }
    counts
}

fn logs() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("tests/data/nmea"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().to_string();
            n.ends_with(".log") || n.ends_with(".log.gz") || n.ends_with(".ais") || n == "nmea_data_sample.txt"
        })
        .collect();
    v.sort();
    v
}

#[test]
fn every_real_nmea_log_imports_with_every_sentence_counted() {
    let logs = logs();
    assert_eq!(logs.len(), 9, "{logs:?}");
    for log in logs {
        let text = String::from_utf8_lossy(&read_all(&log)).to_string();
        let want = reference_counts(&text);
        let got = import_nmea_log(&log, None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(got.report.sentences, want, "{}", log.display());
        assert_eq!(got.events.len() as u64, want.values().sum::<u64>());
        assert!(got.events.windows(2).all(|w| w[0].time() <= w[1].time()), "{}", log.display());
        let name = log.file_name().unwrap().to_string_lossy();
        // Logs with RMC/ZDA/PGHP are timed from them; the AIS sample has no time at all.
        let expect = if name == "nmea_data_sample.txt" {
            TimeSource::None
        } else {
            TimeSource::Sentences
        };
        assert_eq!(got.report.time_source, expect, "{name}");
        if name != "timestamped.ais" && expect != TimeSource::None {
            // the logs run for hours at most; a day-sized gap would be a dating error
            let span_s = got.report.last.unwrap().seconds_since(got.report.first.unwrap());
            assert!((0.0..6.0 * 3600.0).contains(&span_s), "{name}: {span_s} s");
        }
    }
}

#[test]
fn a_log_is_timed_from_its_own_sentences() {
    // plaka.log: 4 h in the Gulf of Finland with ZDA and GLL, no RMC.
    // Its ZDA carries no date, so the day is the one given (the epoch's when none).
    let start = lookout::core::sensors::UtcTime::parse_iso("2019-07-01T00:00:00Z");
    let got = import_nmea_log(&root().join("tests/data/nmea/plaka.log.gz"), start).unwrap();
    let (a, b) = (got.report.first.unwrap(), got.report.last.unwrap());
    assert!(a.iso().starts_with("2019-07-01T09:5"), "{a}");
    assert!(got.report.time_notes.iter().any(|n| n.contains("no date")), "{:?}", got.report.time_notes);
    let hours = b.seconds_since(a) / 3600.0;
    assert!((3.0..5.0).contains(&hours), "{hours} h");
    // The Gatehouse sample is timed by $PGHP in 2008 (the one 2009 line goes backwards a year).
    let got = import_nmea_log(&root().join("tests/data/nmea/timestamped.ais"), None).unwrap();
    assert!(got.report.first.unwrap().iso().starts_with("2008-05-09"), "{:?}", got.report.first);
}

/// The capture's NMEA-on-UDP lines (port 10110), counted by walking the legacy pcap by hand.
fn reference_capture_nmea(pcap: &[u8]) -> BTreeMap<String, u64> {
    let mut counts = BTreeMap::new();
    let mut o = 24;
    while o + 16 <= pcap.len() {
        let caplen = u32::from_le_bytes(pcap[o + 8..o + 12].try_into().unwrap()) as usize;
        let frame = &pcap[o + 16..o + 16 + caplen];
        o += 16 + caplen;
        if frame.len() < 42 || frame[12..14] != [0x08, 0x00] || frame[23] != 17 {
            continue;
        }
        let ihl = (frame[14] & 15) as usize * 4;
        let flags = u16::from_be_bytes([frame[20], frame[21]]);
        if flags & 0x3fff != 0 {
            continue; // fragment: NMEA datagrams are small and never fragmented
        }
        let udp = &frame[14 + ihl..];
        if u16::from_be_bytes([udp[2], udp[3]]) != 10110 {
            continue;
        }
        for (k, v) in reference_counts(&String::from_utf8_lossy(&udp[8..])) {
            *counts.entry(k).or_insert(0) += v;
        }
    }
    counts
}

#[test]
fn the_halo_capture_imports_whole_revolutions_of_2048_spokes_with_heading() {
    let path = root().join("tests/data/radar/halo_and_0183.pcap.gz");
    let got = import_pcap(&path, |_| {}).unwrap();
    let r = &got.report;
    eprintln!("{}", r.summary());
    assert_eq!(r.radar_source.as_deref(), Some("236.6.9.51:7059"));
    assert!(r.revolution_spokes.len() >= 2, "{:?}", r.revolution_spokes);
    assert!(r.revolution_spokes.iter().all(|&n| n == 2048), "{:?}", r.revolution_spokes);
    assert_eq!(r.spokes_with_heading, r.spokes);
    assert_eq!(r.spokes, 204 * 32);
    assert_eq!(r.radar_errors, 0);
    let c = r.capture.as_ref().unwrap();
    assert_eq!(c.stopped_early, None);
    // every spoke frame came in fragments
    assert!(c.reassembled >= 204, "{c:?}");
    assert_eq!(r.sentences, reference_capture_nmea(&read_all(&path)));
    assert!(r.sentences["AIVDM"] > 100);
    // Spokes carry the radar's heading and a range; each spoke has its own time.
    let spokes: Vec<_> = got
        .events
        .iter()
        .filter_map(|e| match e {
            SensorEvent::Radar(s) => Some(s),
            _ => None,
        })
        .collect();
    assert!(spokes.windows(2).all(|w| w[0].time <= w[1].time));
    let distinct_times = spokes.windows(2).filter(|w| w[0].time != w[1].time).count();
    assert!(distinct_times > spokes.len() * 9 / 10, "{distinct_times}");
    assert!(spokes.iter().all(|s| s.samples.len() == 1024 && s.range_m > 0.0));
}

#[test]
fn an_import_stored_as_a_voyage_replays_the_same_events() {
    let dir = tempfile::tempdir().unwrap();
    let got = import_pcap(&root().join("tests/data/radar/halo_and_0183.pcap.gz"), |_| {}).unwrap();
    let file = dir.path().join("halo.db");
    let mut db = VoyageDb::create(&file).unwrap();
    let id = write_voyage(&mut db, "halo", &got, |_, _| {}).unwrap();
    drop(db);
    let db = VoyageDb::open_read_only(&file).unwrap();
    let (a, b) = db.input_span(id).unwrap().unwrap();
    assert_eq!(a, got.report.first.unwrap());
    assert_eq!(b, got.report.last.unwrap());
    let back = db.events_between(id, a, b.plus_seconds(1e-6)).unwrap();
    assert_eq!(back.len(), got.events.len());
    // Same events; at equal times the order within a kind is kept.
    let key = |e: &SensorEvent| (e.time(), matches!(e, SensorEvent::Radar(_)));
    let mut want = got.events.clone();
    want.sort_by_key(key);
    assert!(back == want, "events differ after the round trip");
    // A window in the middle holds exactly the events of that window.
    let (from, to) = (a.plus_seconds(2.0), a.plus_seconds(3.0));
    let window = db.events_between(id, from, to).unwrap();
    assert_eq!(window.len(), want.iter().filter(|e| e.time() >= from && e.time() < to).count());
}

#[test]
fn a_capture_cut_short_keeps_everything_before_the_cut() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = read_all(&root().join("tests/data/radar/halo_and_0183.pcap.gz"));
    let cut = dir.path().join("cut.pcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2 + 1234]).unwrap();
    let got = import_pcap(&cut, |_| {}).unwrap();
    let c = got.report.capture.as_ref().unwrap();
    assert!(c.stopped_early.as_deref().unwrap().contains("cut short"), "{c:?}");
    assert!(got.report.spokes > 2048, "{}", got.report.spokes);
    let not_capture = dir.path().join("notes.pcap");
    std::fs::write(&not_capture, "$GPHDT,1.0,T*00\n").unwrap();
    let e = import_pcap(&not_capture, |_| {}).unwrap_err().to_string();
    assert!(e.contains("notes.pcap") && e.contains("not a pcap"), "{e}");
}

/// The offsets of a capture's records (legacy pcap: 16-byte headers; pcapng: blocks).
fn record_offsets(bytes: &[u8], pcapng: bool) -> Vec<usize> {
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    let (mut at, mut offsets) = (if pcapng { 0 } else { 24 }, Vec::new());
    while at + 16 <= bytes.len() {
        offsets.push(at);
        at += if pcapng { u32_at(at + 4) } else { 16 + u32_at(at + 8) };
    }
    offsets
}

#[test]
fn a_damaged_record_in_the_middle_is_named_and_skipped_and_the_rest_kept() {
    let dir = tempfile::tempdir().unwrap();
    for (file, pcapng) in [("halo_and_0183.pcap.gz", false), ("raymarine_e120_tx_standby.pcapng.gz", true)] {
        let mut bytes = read_all(&root().join("tests/data/radar").join(file));
        let whole_path = dir.path().join("whole");
        std::fs::write(&whole_path, &bytes).unwrap();
        let whole = import_pcap(&whole_path, |_| {}).unwrap().report.capture.unwrap().packets;
        let offsets = record_offsets(&bytes, pcapng);
        let bad = offsets[offsets.len() / 2];
        // a length no record has: the header says more than the rest of the file
        let length_at = bad + if pcapng { 4 } else { 8 };
        bytes[length_at..length_at + 4].copy_from_slice(&0x7fff_fff0u32.to_le_bytes());
        let damaged = dir.path().join(file.trim_end_matches(".gz"));
        std::fs::write(&damaged, &bytes).unwrap();
        let got = import_pcap(&damaged, |_| {}).unwrap();
        let c = got.report.capture.as_ref().unwrap();
        assert_eq!(c.packets, whole - 1, "{file}: every record but the damaged one is read");
        assert_eq!((c.damaged_records, c.stopped_early.as_deref()), (1, None), "{file}: {c:?}");
        let skipped = offsets[offsets.len() / 2 + 1] - bad;
        assert_eq!(c.skipped_bytes as usize, skipped, "{file}");
        let named = format!("byte {bad} after packet {}", offsets.len() / 2 - usize::from(pcapng) * 2);
        assert!(c.first_damage[0].starts_with(&named), "{file}: {:?}, wanted {named}", c.first_damage);
        assert!(got.report.summary().contains("1 damaged record skipped"), "{}", got.report.summary());
    }
    // a legacy length damaged 8 bytes short: that record is read cut (undecodable), the next
    // header is 8 bytes early and makes no sense, and reading goes on 8 bytes further
    let mut bytes = read_all(&root().join("tests/data/radar/halo_and_0183.pcap.gz"));
    let offsets = record_offsets(&bytes, false);
    let bad = offsets[offsets.len() / 2];
    let length = u32::from_le_bytes(bytes[bad + 8..bad + 12].try_into().unwrap());
    bytes[bad + 8..bad + 12].copy_from_slice(&(length - 8).to_le_bytes());
    let short = dir.path().join("short.pcap");
    std::fs::write(&short, &bytes).unwrap();
    let c = import_pcap(&short, |_| {}).unwrap().report.capture.unwrap();
    assert_eq!(
        (c.packets as usize, c.damaged_records, c.skipped_bytes, c.undecodable),
        (offsets.len(), 1, 8, 1),
        "{c:?}"
    );
}

#[test]
fn ais_targets_of_the_real_recordings_appear_with_positions_near_own_ship() {
    use lookout::core::engine::Engine;
    // The HALO capture and the GoFree log, both Harlingen: AIS targets within VHF range (80 km) of own ship.
    for (got, min_targets) in [
        (import_pcap(&root().join("tests/data/radar/halo_and_0183.pcap.gz"), |_| {}).unwrap(), 10),
        (import_nmea_log(&root().join("tests/data/nmea/gofree-merrimac.log"), None).unwrap(), 40),
    ] {
        let mut e = Engine::default();
        for ev in &got.events {
            e.handle(ev);
        }
        let pic = e.picture();
        let own = pic.own_ship.position.expect("own position");
        let with_pos: Vec<_> = pic.ais.iter().filter(|a| a.position.is_some()).collect();
        assert!(
            with_pos.len() >= min_targets,
            "{} AIS targets with a position: {:?}",
            with_pos.len(),
            pic.ais_stats
        );
        for a in &with_pos {
            let d = lookout::core::geo::distance_m(own, a.position.unwrap());
            assert!(d < 80_000.0, "MMSI {} {d:.0} m away", a.target.mmsi);
            assert!(a.range_m.is_some() && a.cpa_m.is_some());
        }
        // nearly every sentence decodes (a few are fragments cut off at the start of the recording)
        let s = &pic.ais_stats;
        assert!(s.errors * 20 <= s.sentences, "{s:?}");
        assert!(pic.ais.iter().any(|a| a.target.name.is_some()), "static data gives names");
    }
}

/// Real echoes against an independent truth: in the HALO capture the AIS ships under way within
/// 8 km lie a median 218 m from the nearest radar plot after three sweeps (pulse, beam and the
/// few seconds' age of the AIS reports), and the same plots turned ±10° about own ship or scaled by
/// ±10 % lie at least 1.3× further off (326–756 m). So the spokes' heading, angle and range scale
/// are read right.
#[test]
fn real_radar_plots_lie_on_the_ais_ships() {
    use lookout::core::engine::Engine;
    use lookout::core::geo::{EastNorth, LocalPlane};
    let got = import_pcap(&root().join("tests/data/radar/halo_and_0183.pcap.gz"), |_| {}).unwrap();
    let mut e = Engine::default();
    for ev in &got.events {
        e.handle(ev);
    }
    let pic = e.picture();
    assert!(pic.targets.scans >= 2);
    let own = pic.own_ship.position.unwrap();
    let plane = LocalPlane::new(own); // the engine's plane: it starts at the first fix, which is this one
    let origin = plane.to_local(own);
    let plots: Vec<EastNorth> = e.last_plots().iter().map(|p| p.position() - origin).collect();
    assert!(plots.len() > 50, "{}", plots.len());
    let ships: Vec<EastNorth> = pic
        .ais
        .iter()
        .filter(|a| !a.lost && a.target.sog_kn.is_some_and(|s| s > 1.0) && a.range_m.is_some_and(|r| r < 8000.0))
        .map(|a| plane.to_local(a.position.unwrap()) - origin)
        .collect();
    assert!(ships.len() >= 6, "{} AIS ships under way within 8 km", ships.len());
    // the median distance from each AIS ship to its nearest plot
    let median = |f: &dyn Fn(EastNorth) -> EastNorth| {
        let mut d: Vec<f64> = ships
            .iter()
            .map(|s| plots.iter().map(|p| (f(*p) - *s).norm_m()).fold(f64::MAX, f64::min))
            .collect();
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    };
    let as_read = median(&|p| p);
    let turned = [-10.0, 10.0].map(|deg| median(&|p: EastNorth| EastNorth::from_polar(p.norm_m(), p.bearing_deg() + deg)));
    let scaled = [0.9, 1.1].map(|k| median(&|p: EastNorth| p * k));
    eprintln!("median nearest plot: as read {as_read:.0} m, turned ±10° {turned:.0?}, scaled ±10 % {scaled:.0?}");
    assert!(as_read < 300.0, "{as_read} m");
    for other in turned.into_iter().chain(scaled) {
        assert!(as_read * 1.3 < other, "as read {as_read:.0} m is not clearly better than {other:.0} m");
    }
}

/// The radar spokes of an import.
fn spokes_of(got: &lookout::core::import::Imported) -> Vec<&lookout::core::sensors::Spoke> {
    got.events
        .iter()
        .filter_map(|e| match e {
            SensorEvent::Radar(s) => Some(s),
            _ => None,
        })
        .collect()
}

/// One real capture of each brand (radar_pi's test data, GPL-2.0), and what
/// `research/radar_protocols.md` counted in it.
struct BrandCapture {
    file: &'static str,
    brand: &'static str,
    /// The data address of the spokes.
    source: &'static str,
    spokes: u64,
    per_rev: u16,
    /// Revolutions run from one wrap of the angle relative to the bow to the next; Raymarine's
    /// half-turn (see `core::radar::raymarine`) moves the wrap, so the Quantum's
    /// 2 + 11 × 250 + 85 raw spokes are 127 + 10 × 250 + 210 here.
    whole: usize,
    samples: usize,
    /// The nearest and farthest extent of the spokes (distance of the last sample), metres.
    extent_m: (f32, f32),
}

const BRAND_CAPTURES: [BrandCapture; 5] = [
    BrandCapture {
        file: "navico_4g_no_position.pcap.gz",
        brand: "Navico 4G",
        source: "236.6.7.8:6678",
        spokes: 38176,
        per_rev: 2048,
        whole: 17,
        samples: 1024,
        extent_m: (488.0, 488.0),
    },
    BrandCapture {
        file: "navico_halo20_range_changes.pcap.gz",
        brand: "Navico HALO20",
        source: "236.6.7.8:6678",
        spokes: 43872,
        per_rev: 2048,
        whole: 20,
        samples: 1024,
        extent_m: (98.0, 57860.0),
    },
    BrandCapture {
        file: "garmin_xhd_tx_on_off.pcap.gz",
        brand: "Garmin xHD",
        source: "239.254.2.0:50102",
        spokes: 2227,
        per_rev: 1440,
        whole: 1,
        samples: 698,
        // display_meters, not the selected 1 852 m (see `core::radar::garmin`)
        extent_m: (2093.0, 2093.0),
    },
    BrandCapture {
        file: "raymarine_quantum2_power_up_transmit.pcapng.gz",
        brand: "Raymarine Quantum Q24D",
        source: "232.1.215.1:2574",
        spokes: 2837,
        per_rev: 250,
        whole: 10,
        samples: 231,
        // 2 nm × 231 / 103 samples
        extent_m: (8307.0, 8307.0),
    },
    BrandCapture {
        file: "raymarine_e120_tx_standby.pcapng.gz",
        brand: "Raymarine RD (via E-series MFD)",
        source: "224.29.69.231:2566",
        spokes: 11745,
        per_rev: 2048,
        whole: 3,
        samples: 512,
        // twice the selected ¼ nm
        extent_m: (926.0, 926.0),
    },
];

#[test]
fn a_capture_of_each_brand_imports_its_spokes_and_whole_revolutions() {
    for c in BRAND_CAPTURES {
        let file = c.file;
        let got = import_pcap(&root().join("tests/data/radar").join(file), |_| {}).unwrap_or_else(|e| panic!("{e}"));
        let r = &got.report;
        let summary = r.summary();
        assert_eq!(r.radar.map(|b| b.display_name()).as_deref(), Some(c.brand), "{file}");
        assert_eq!(r.radar_source.as_deref(), Some(c.source), "{file}");
        assert_eq!(
            (r.spokes, r.spokes_per_rev, r.whole_revolutions()),
            (c.spokes, Some(c.per_rev), c.whole),
            "{file}"
        );
        assert_eq!((r.radar_errors, r.other_radar_frames), (0, 0), "{file}: {:?}", r.first_radar_errors);
        let (near, far) = r.spoke_extent_m.unwrap();
        assert!(
            (near - c.extent_m.0).abs() < 0.5 && (far - c.extent_m.1).abs() < 0.5,
            "{file}: {near} … {far} m"
        );
        let (brand, spokes, source, whole, per_rev) = (c.brand, c.spokes, c.source, c.whole, c.per_rev);
        assert!(summary.contains(&format!("{brand}: {spokes} radar spokes from {source}")), "{summary}");
        assert!(summary.contains(&format!("{whole} whole revolutions of [{per_rev}] spokes")), "{summary}");
        let s = spokes_of(&got);
        assert!(
            s.iter().all(|s| s.samples.len() == c.samples && s.range_m > 0.0 && s.spokes_per_rev == per_rev),
            "{file}"
        );
        assert!(s.iter().all(|s| s.heading_deg.is_none()), "{file}: no heading flagged in any of these");
        // the spokes are timed as swept: their span over their count is a 24 rpm antenna's
        let span_s = s.last().unwrap().time.seconds_since(s[0].time);
        let revolution_s = span_s / spokes as f64 * per_rev as f64;
        assert!((2.3..2.8).contains(&revolution_s), "{file}: {revolution_s:.3} s a revolution");
    }
}

#[test]
fn the_4g_capture_reads_488_m_and_the_halo20_follows_its_28_ranges() {
    let got = import_pcap(&root().join("tests/data/radar/navico_4g_no_position.pcap.gz"), |_| {}).unwrap();
    assert!(spokes_of(&got).iter().all(|s| s.range_m == 488.0));
    // the spin-up revolution after the azimuth jump lacks spokes, and so does the last
    assert_eq!(got.report.revolution_spokes.iter().filter(|&&n| n != 2048).collect::<Vec<_>>(), vec![&1603]);
    let got = import_pcap(&root().join("tests/data/radar/navico_halo20_range_changes.pcap.gz"), |_| {}).unwrap();
    let mut extents: Vec<f32> = spokes_of(&got).iter().map(|s| s.range_m).collect();
    extents.dedup();
    // research §2.7: the extent of every range setting in turn, small/4 to 6 366 m, then large
    let want = [
        796.0, 397.0, 198.0, 98.0, 198.0, 397.0, 796.0, 1592.0, 2387.0, 3183.0, 4775.0, 6366.0, 9549.0, 12732.0, 19099.0, 25465.0, 38197.0, 50930.0, 57860.0,
        50930.0, 38197.0, 25465.0, 19099.0, 12732.0, 9549.0, 6366.0, 4775.0, 3183.0,
    ];
    assert_eq!(extents, want);
    let at_3183 = spokes_of(&got).iter().filter(|s| s.range_m == 3183.0).count();
    assert_eq!(at_3183, 31963);
}

#[test]
fn a_capture_without_radar_or_nmea_names_where_its_datagrams_went() {
    let dir = tempfile::tempdir().unwrap();
    // the xHD capture's first seconds: reports and heartbeats in standby, no spokes yet
    let bytes = read_all(&root().join("tests/data/radar/garmin_xhd_tx_on_off.pcap.gz"));
    let standby = dir.path().join("standby.pcap");
    std::fs::write(&standby, &bytes[..30_000]).unwrap();
    let e = import_pcap(&standby, |_| {}).unwrap_err().to_string();
    assert!(e.contains("standby.pcap: nothing to import"), "{e}");
    assert!(e.contains("no radar spokes (Navico, Garmin or Raymarine)"), "{e}");
    assert!(e.contains("its datagrams went to 239.254.2.0:50100 ("), "{e}");
}

/// A real log (the Hemisphere's) as other loggers and editors write it: a byte-order mark, a
/// serial line's noise before a sentence, NULs after it, a logger's own time before it. Every
/// sentence is kept, and the summary says how many lines had something before the sentence.
/// A capture, or a log compressed otherwise than gzip, given as a log is named for what it is.
#[test]
fn a_log_with_noise_around_its_sentences_loses_none_and_other_files_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let log = std::fs::read_to_string(root().join("tests/data/nmea/hemi.log")).unwrap();
    let reference = import_nmea_log(&root().join("tests/data/nmea/hemi.log"), None).unwrap();
    let mut noisy = b"\xef\xbb\xbf".to_vec();
    for (i, line) in log.lines().enumerate() {
        match i % 4 {
            1 if line.starts_with('$') => noisy.extend_from_slice(b"\x01\xfe~"),
            2 if line.starts_with('$') => noisy.extend_from_slice(b"2016-06-01T10:00:00Z;"),
            _ => {}
        }
        noisy.extend_from_slice(line.as_bytes());
        noisy.extend_from_slice(if i % 4 == 3 { b"\0\0\r\n" } else { b"\r\n" });
    }
    let path = dir.path().join("noisy.log");
    std::fs::write(&path, &noisy).unwrap();
    let got = import_nmea_log(&path, None).unwrap();
    assert_eq!(got.report.sentences, reference.report.sentences);
    assert_eq!((got.report.bad_lines, got.events.len()), (reference.report.bad_lines, reference.events.len()));
    assert!(
        got.report.summary().contains("lines had something before the sentence"),
        "{}",
        got.report.summary()
    );
    for (name, bytes, says) in [
        (
            "c.log",
            std::fs::read(root().join("tests/data/radar/raymarine_e120_tx_standby.pcapng.gz")).unwrap(),
            "a pcapng capture (give it with --pcap)",
        ),
        ("b.log", b"BZh91AY&SY".to_vec(), "bzip2-compressed"),
        ("z.log", b"PK\x03\x04\x14\0\0\0".to_vec(), "a zip archive"),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, &bytes).unwrap();
        let e = import_nmea_log(&p, None).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains(says), "{name}: {e}");
    }
}

/// The HALO capture as `tcpdump -i any` writes it today: Linux cooked v2 (link type 276), each
/// Ethernet header put back as the 20-byte SLL2 header. The same spokes and sentences come out
/// (before, "no UDP datagrams").
#[test]
fn a_linux_cooked_v2_capture_imports_as_its_ethernet_original() {
    let dir = tempfile::tempdir().unwrap();
    let original = root().join("tests/data/radar/halo_and_0183.pcap.gz");
    let bytes = read_all(&original);
    let mut sll2 = bytes[..24].to_vec();
    sll2[20..24].copy_from_slice(&276u32.to_le_bytes());
    for at in record_offsets(&bytes, false) {
        let caplen = u32::from_le_bytes(bytes[at + 8..at + 12].try_into().unwrap()) as usize;
        let origlen = u32::from_le_bytes(bytes[at + 12..at + 16].try_into().unwrap()) as usize;
        let frame = &bytes[at + 16..at + 16 + caplen];
        let mut header = [0u8; 20];
        header[..2].copy_from_slice(&frame[12..14]);
        header[8..10].copy_from_slice(&1u16.to_be_bytes());
        header[11] = 6;
        header[12..18].copy_from_slice(&frame[6..12]);
        sll2.extend_from_slice(&bytes[at..at + 8]);
        sll2.extend_from_slice(&((caplen + 6) as u32).to_le_bytes());
        sll2.extend_from_slice(&((origlen + 6) as u32).to_le_bytes());
        sll2.extend_from_slice(&header);
        sll2.extend_from_slice(&frame[14..]);
    }
    let path = dir.path().join("any.pcap");
    std::fs::write(&path, &sll2).unwrap();
    let (a, b) = (import_pcap(&original, |_| {}).unwrap(), import_pcap(&path, |_| {}).unwrap());
    assert_eq!((b.report.spokes, b.report.sentences.clone()), (a.report.spokes, a.report.sentences.clone()));
    assert_eq!(b.events.len(), a.events.len());
    assert!(b.report.spokes > 6000);
}
