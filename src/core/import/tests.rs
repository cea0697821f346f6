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
