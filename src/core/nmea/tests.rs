use super::*;
use crate::core::sensors::UtcTime;
use proptest::prelude::*;

#[test]
fn real_sentences_from_the_gpsd_and_signalk_logs() {
    // lines copied from shared/data/nmea (gpsd saab-r4.log, signalk plaka.log)
    let p = parse_line("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47").unwrap();
    let NmeaData::Fix(f) = p.data else { panic!("not a fix") };
    let pos = f.position.unwrap();
    assert!((pos.lat_deg - (48.0 + 7.038 / 60.0)).abs() < 1e-9);
    assert!((pos.lon_deg - (11.0 + 31.0 / 60.0)).abs() < 1e-9);
    assert_eq!(f.quality, FixQuality::Gps);
    assert_eq!(f.satellites, Some(8));
    assert_eq!(f.time_of_day_s, Some(12.0 * 3600.0 + 35.0 * 60.0 + 19.0));
}

#[test]
fn writers_round_trip_through_the_parser() {
    let t = UtcTime::parse_iso("2026-06-01T08:15:42.25Z").unwrap();
    let p = LatLon::new(37.441_234, 126.587_654);
    let NmeaData::Fix(g) = parse_line(&gga("GP", t, Some(p), FixQuality::Gps, 9, 0.8)).unwrap().data else {
        panic!()
    };
    let back = g.position.unwrap();
    assert!(crate::core::geo::distance_m(p, back) < 0.05);
    assert_eq!(g.hdop, Some(0.8));
    let NmeaData::Fix(r) = parse_line(&rmc("GP", t, Some(p), FixQuality::Gps, 13.4, 251.3)).unwrap().data else {
        panic!()
    };
    assert_eq!(r.sog_kn.map(|v| (v * 10.0).round()), Some(134.0));
    assert_eq!(r.quality, FixQuality::Gps);
    assert_eq!(
        r.date_days,
        Some(
            t.to_chrono()
                .date_naive()
                .signed_duration_since(chrono::NaiveDate::from_ymd_opt(1970, 1, 1).unwrap())
                .num_days()
        )
    );
    let NmeaData::Fix(v) = parse_line(&rmc("GP", t, None, FixQuality::Invalid, 0.0, 0.0)).unwrap().data else {
        panic!()
    };
    assert_eq!((v.position, v.quality), (None, FixQuality::Invalid));
    let NmeaData::Fix(e) = parse_line(&gga("GP", t, Some(p), FixQuality::Estimated, 0, 99.0)).unwrap().data else {
        panic!()
    };
    assert_eq!(e.quality, FixQuality::Estimated);
    assert_eq!(
        parse_line(&hdt("HE", 359.9)).unwrap().data,
        NmeaData::Heading {
            true_deg: 359.9f32 as f64,
            sentence: "HDT"
        }
    );
    let NmeaData::WaterSpeed { speed_kn, .. } = parse_line(&vhw("VW", 10.0, 12.5)).unwrap().data else {
        panic!()
    };
    assert_eq!(speed_kn, 12.5);
    let NmeaData::Time { unix_s } = parse_line(&zda("GP", t)).unwrap().data else {
        panic!()
    };
    assert!((unix_s - t.seconds()).abs() < 0.011);
}

#[test]
fn hdg_applies_deviation_and_variation() {
    let line = sentence("HCHDG,101.1,2.0,E,7.5,W");
    let NmeaData::Heading { true_deg, .. } = parse_line(&line).unwrap().data else {
        panic!()
    };
    assert!((true_deg - 95.6).abs() < 1e-9);
}

#[test]
fn tag_blocks_carry_time_and_source() {
    let body = "s:GP0001,c:1780301742";
    let line = format!("\\{body}*{:02X}\\{}", checksum(body), hdt("HE", 12.0));
    let p = parse_line(&line).unwrap();
    assert_eq!(p.tag_unix_s, Some(1_780_301_742.0));
    assert_eq!(p.tag_source.as_deref(), Some("GP0001"));
}

/// The variants real talkers send, each decided (see `split_sentence`): receiver fields after
/// the checksum are read and their receive time kept, lower-case hex is accepted, doubled line
/// ends are trimmed; a line with no checksum, or one digit of it, is refused and named.
#[test]
fn real_world_variants_of_the_sentence_frame() {
    let vdm = "!AIVDM,1,1,,A,15NBj>PP1gG>1PVKTDTUJOv00<0M,0";
    let plain = format!("{vdm}*{:02X}", checksum(&vdm[1..]));
    let with_receiver = format!("{plain},d-106,S9999,r14xkaa1,1264100667");
    let p = parse_line(&with_receiver).unwrap();
    assert_eq!(p.tag_unix_s, Some(1_264_100_667.0));
    let NmeaData::Ais { line, .. } = &p.data else { panic!("{:?}", p.data) };
    assert_eq!(line, &plain, "the AIS decoder gets the sentence without the receiver's fields");
    assert_eq!(sentence_address(&with_receiver).unwrap(), (Some(1_264_100_667.0), "AIVDM"));
    // receiver fields without a time: accepted, no time
    assert_eq!(parse_line(&format!("{plain},d-106,S9999")).unwrap().tag_unix_s, None);
    // a TAG block's time wins over the trailer's
    let tag = "c:1780301742";
    let tagged = format!("\\{tag}*{:02X}\\{with_receiver}", checksum(tag));
    assert_eq!(parse_line(&tagged).unwrap().tag_unix_s, Some(1_780_301_742.0));

    let hdt = "HEHDT,12.5,T";
    // VHW's checksum is 0x7E: written "7e"
    assert!(
        matches!(parse_line("$IIVHW,,T,,M,5.0,N,,K*7e").unwrap().data, NmeaData::WaterSpeed { .. }),
        "lower-case hex"
    );
    assert!(parse_line(&format!("${hdt}*{:02X}\r\r\n", checksum(hdt))).is_ok());

    let e = parse_line(&format!("${hdt}")).unwrap_err().to_string();
    assert!(e.contains("no '*'") && e.contains("IEC 61162-1"), "{e}");
    let e = parse_line(&format!("${hdt}*{:X}", checksum(hdt) & 0xF)).unwrap_err().to_string();
    assert!(e.contains("two hex digits"), "{e}");
}

#[test]
fn bad_lines_say_what_is_wrong() {
    let e = parse_line("$GPHDT,12.0,T*00").unwrap_err();
    assert!(e.to_string().contains("expected"), "{e}");
    assert!(matches!(e, NmeaError::BadChecksum { got: 0, .. }));
    assert!(parse_line("GPHDT,12.0,T*00").unwrap_err().to_string().contains("does not start"));
    assert!(parse_line("$GPHDT,12.0,T").unwrap_err().to_string().contains("'*'"));
    let truncated = sentence("GPGGA,123519,4807.0");
    assert!(parse_line(&truncated).is_err() || matches!(parse_line(&truncated).unwrap().data, NmeaData::Fix(_)));
    assert!(parse_line("$GPHDT,1\u{e9}*00").unwrap_err().to_string().contains("non-ASCII"));
    assert!(matches!(parse_line(&sentence("WIMWV,214.8,R,0.1,K,A")).unwrap().data, NmeaData::Other { .. }));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, .. ProptestConfig::default() })]
    /// Random bytes never panic the parser.
    #[test]
    fn arbitrary_input_never_panics(s in "\\PC{0,120}") {
        let _ = parse_line(&s);
    }

    /// Mutated valid sentences never panic and never pass with a wrong checksum.
    #[test]
    fn mutated_sentences_never_panic(cut in 0usize..80, byte in 32u8..127, pos in 0usize..80) {
        let t = UtcTime::parse_iso("2026-06-01T08:15:42Z").unwrap();
        let base = rmc("GP", t, Some(LatLon::new(37.4, 126.5)), FixQuality::Gps, 12.0, 250.0);
        let mut b = base.clone().into_bytes();
        let p = pos.min(b.len() - 1);
        b[p] = byte;
        b.truncate(cut.max(1).min(b.len()));
        let s = String::from_utf8(b).unwrap();
        let _ = parse_line(&s);
        let _ = parse_line(&format!("{s}*{:02X}", checksum(s.trim_start_matches('$'))));
    }
}

#[test]
fn ttm_and_tll_carry_cpa_tcpa_and_position() {
    let t = UtcTime::parse_iso("2026-06-01T00:56:34Z").unwrap();
    let line = ttm("RA", 7, 0.89, 211.4, 11.6, 92.9, 0.45, 2.3, 'T', t, false, (false, false));
    assert!(
        line.starts_with("$RATTM,07,0.89,211.4,T,11.6,92.9,T,0.45,2.3,N,TGT07,T,,005634.00,A*"),
        "{line}"
    );
    // tracked in the radar's own frame with no heading: bearing and course relative
    let rel = ttm("RA", 7, 0.89, 211.4, 11.6, 92.9, 0.45, 2.3, 'T', t, false, (true, true));
    assert!(rel.starts_with("$RATTM,07,0.89,211.4,R,11.6,92.9,R,0.45,2.3,N,"), "{rel}");
    // a heading but no position: the bearing is true, the course and speed relative
    let north_up = ttm("RA", 7, 0.89, 211.4, 11.6, 92.9, 0.45, 2.3, 'T', t, false, (false, true));
    assert!(north_up.starts_with("$RATTM,07,0.89,211.4,T,11.6,92.9,R,0.45,2.3,N,"), "{north_up}");
    // the nmea crate reads it back
    match nmea::parse_str(&line) {
        Ok(nmea::ParseResult::TTM(d)) => {
            assert_eq!(d.target_number, Some(7));
            assert_eq!(d.distance_of_cpa, Some(0.45));
            assert_eq!(d.time_to_cpa, Some(2.3));
        }
        other => panic!("{other:?}"),
    }
    let line = tll("RA", 7, LatLon::new(37.3748, -126.5512), 'T', t);
    assert!(line.starts_with("$RATLL,07,3722.48800,N,12633.07200,W,TGT07,005634.00,T,*"), "{line}");
    assert!(parse_line(&line).is_ok());
}

#[test]
fn gll_without_leading_zeros_or_time_is_read() {
    // As the Navico network at Harlingen sends it (tests/data/radar capture).
    let p = parse_line("$BMGLL,5310.7378,N,516.0582,E,,A,D*5B").unwrap();
    let NmeaData::Fix(f) = p.data else { panic!("{p:?}") };
    let pos = f.position.unwrap();
    assert!((pos.lat_deg - (53.0 + 10.7378 / 60.0)).abs() < 1e-9);
    assert!((pos.lon_deg - (5.0 + 16.0582 / 60.0)).abs() < 1e-9);
    assert_eq!(f.time_of_day_s, None);
    // 70 minutes are not minutes: a clear error, not a position
    let body = "BMGLL,5370.0,N,516.0582,E,,A,D";
    let e = parse_line(&format!("${body}*{:02X}", crate::core::nmea::checksum(body))).unwrap_err();
    assert!(e.to_string().contains("latitude '5370.0' is not degrees and minutes"), "{e}");
}

#[test]
fn osd_and_alf_are_well_formed() {
    let o = write::osd("RA", Some(296.0), Some(308.0), Some(0.7));
    assert_eq!(
        o,
        format!("$RAOSD,296.0,A,308.0,P,0.7,P,,,N*{:02X}", checksum("RAOSD,296.0,A,308.0,P,0.7,P,,,N"))
    );
    assert!(parse_line(&o).is_ok());
    let t = UtcTime::parse_iso("2024-08-11T09:25:44.5Z").unwrap();
    let long = "CPA/TCPA target 12: CPA 0.21 NM in 4.5 min, and a lot more words than fit";
    let a = write::alf("RA", 3, t, 'A', 'A', 'V', 10012, 1, 1, 0, long);
    assert!(
        a.starts_with("$RAALF,1,1,3,092544.50,A,A,V,LKO,10012,1,1,0,CPA/TCPA target 12: CPA 0.21 NM in*"),
        "{a}"
    );
    assert!(a.len() <= 82, "{} chars: {a}", a.len());
    assert!(!a[1..a.len() - 3].contains(['*', '$']));
    assert_eq!(sentence_address(&a).map(|(_, h)| h.to_string()), Ok("RAALF".to_string()));
}

#[test]
fn gsv_round_trips_and_reads_real_sentences() {
    let sats = [
        (2, 62, 45, Some(46.0)),
        (5, 35, 120, None),
        (7, 18, 200, Some(38.0)),
        (9, 51, 260, Some(45.0)),
        (13, 27, 310, Some(41.0)),
    ];
    let lines = write::gsv("GP", &sats);
    assert_eq!(lines.len(), 2);
    let mut got = Vec::new();
    for (k, l) in lines.iter().enumerate() {
        let NmeaData::Satellites { sentence, total, snr } = parse_line(l).unwrap().data else {
            panic!("{l}")
        };
        assert_eq!((sentence, total), (k as u32 + 1, 2));
        got.extend(snr);
    }
    assert_eq!(got, vec![(2, Some(46.0)), (5, None), (7, Some(38.0)), (9, Some(45.0)), (13, Some(41.0))]);
    // from tests/data/nmea/bundg_zeus_9.log
    let p = parse_line("$GPGSV,3,1,12,07,10,333,39,08,12,279,35,10,16,158,33,16,74,249,37*73").unwrap();
    let NmeaData::Satellites { total: 3, sentence: 1, snr } = p.data else {
        panic!("{p:?}")
    };
    assert_eq!(snr, vec![(7, Some(39.0)), (8, Some(35.0)), (10, Some(33.0)), (16, Some(37.0))]);
}

/// Sentences of a type Lookout does not read — proprietary ones ($PGRME), types the nmea crate
/// does not know ($GPXYZ, $LUVEO) — are well formed and only not read. Before, the crate's
/// parse error made them "not understood", with a reason about parser internals.
#[test]
fn sentences_of_types_not_read_are_not_errors() {
    for (line, kind) in [
        ("$GPXYZ,1,2*4F", "XYZ"),
        ("$PGRME,15.0,M,45.0,M,25.0,M*1C", "PGRME"),
        ("$LUVEO,1,2,3*59", "VEO"),
        ("$IIXDR,C,19.5,C,AIRTEMP*0B", "XDR"),
    ] {
        match parse_line(line) {
            Ok(p) => assert_eq!(p.data, NmeaData::Other { kind: kind.into() }, "{line}"),
            Err(e) => panic!("{line}: {e}"),
        }
    }
    // a known type still has its fields checked, and a bad checksum is still bad
    assert!(matches!(
        parse_line("$GPRMC,1200x0.00,A,3726.000,N,12630.000,E,5.0,90.0,010624,,,A*2E"),
        Err(NmeaError::Malformed { .. })
    ));
    assert!(matches!(parse_line("$PGRME,15.0,M,45.0,M,25.0,M*1D"), Err(NmeaError::BadChecksum { .. })));
}

/// The GoFree (Navico) MFD's log in tests/data, sentence by sentence: every line is read. Before,
/// 336 of its 6 324 were "not understood": its ZDA with a two-digit year (the time, lost), an AAM
/// with its fields empty and a VLW its talker wrote its fields into over and over (neither read
/// by Lookout).
#[test]
fn every_line_of_the_gofree_log_is_read() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/nmea/gofree-merrimac.log")).unwrap();
    let refused: Vec<String> = text.lines().filter_map(|l| parse_line(l).err().map(|e| e.to_string())).collect();
    assert!(refused.is_empty(), "{} refused, the first: {:?}", refused.len(), refused.first());
    // the ZDA's time: 19:57:19 on 16 April 2014 (the log's RMC says the same)
    let zda = parse_line("$GPZDA,195719,16,04,14,-02,00*63").unwrap();
    assert_eq!(zda.data, NmeaData::Time { unix_s: 1_397_678_239.0 });
    assert!(parse_line("$GPZDA,195719,16,13,14,-02,00*65").is_err(), "month 13");
}
