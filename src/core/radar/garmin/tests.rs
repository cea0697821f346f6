//! The Garmin parsers on the GMR xHD capture (`tests/data/radar/garmin_xhd_tx_on_off.pcap.gz`),
//! with the counts of `research/radar_protocols.md` §3, and the legacy HD packet built from its
//! documented layout.

use super::report::*;
use super::*;
use crate::core::radar::captures::{self, mutated};
use std::collections::BTreeSet;
use std::sync::OnceLock;

const CAPTURE: &str = "garmin_xhd_tx_on_off.pcap.gz";

/// The capture's spoke packets, read once.
fn spoke_packets() -> &'static [(f64, Vec<u8>)] {
    static P: OnceLock<Vec<(f64, Vec<u8>)>> = OnceLock::new();
    P.get_or_init(|| captures::to_port(CAPTURE, SPOKE_PORT))
}

#[test]
fn every_xhd_spoke_of_the_capture_decodes() {
    let packets = spoke_packets();
    assert_eq!(packets.len(), 2227);
    let spokes: Vec<XhdSpoke> = packets.iter().map(|(_, p)| parse_xhd_spoke(p).unwrap()).collect();
    let angles: BTreeSet<u16> = spokes.iter().map(|s| s.angle).collect();
    assert_eq!(angles.len(), 1440);
    assert_eq!(*angles.last().unwrap(), 1439);
    assert!(
        spokes
            .iter()
            .all(|s| s.samples.len() == 698 && s.selected_range_m == 1852 && s.extent_m == 2093 && !s.range_b)
    );
    // the first header of the research: angle 0x1c40 = 7232 → spoke 904
    assert_eq!(spokes[0].angle, 904);
    // one spoke further each packet, and the first 10 samples always 0 (the research says 11;
    // sample 10 has echo in 253 spokes)
    assert!(spokes.windows(2).all(|w| (w[0].angle + 1) % XHD_SPOKES_PER_REV == w[1].angle));
    assert!(spokes.iter().all(|s| s.samples[..10].iter().all(|&v| v == 0)));
    let wraps = spokes.windows(2).filter(|w| w[1].angle < w[0].angle).count();
    assert_eq!(wraps, 2, "536 + 1440 + 251 spokes");
    let s = spokes[0].to_spoke(UtcTime(7));
    assert_eq!((s.spokes_per_rev, s.angle_rel_bow, s.range_m, s.heading_deg), (1440, 904, 2093.0, None));
    assert_eq!(s.samples, spokes[0].samples);
}

#[test]
fn a_cut_or_wrong_xhd_packet_names_what_and_where() {
    let p = &spoke_packets()[0].1;
    let e = parse_xhd_spoke(&p[..636]).unwrap_err();
    assert_eq!(e.to_string(), "sample count 698 but 600 bytes follow (offset 30)");
    assert_eq!(
        parse_xhd_spoke(&p[..20]).unwrap_err().to_string(),
        "xHD spoke packet of 20 bytes, expected at least 36 (offset 20)"
    );
    let mut bad = p.clone();
    bad[12..14].copy_from_slice(&11520u16.to_le_bytes());
    assert_eq!(
        parse_xhd_spoke(&bad),
        Err(GarminError::Angle {
            got: 11520,
            limit: 11520,
            offset: 12
        })
    );
    bad[0] = 0x99;
    assert_eq!(parse_xhd_spoke(&bad).unwrap_err().to_string(), "packet type 0x0999, expected 0x0998 (offset 0)");
    let mut no_extent = p.clone();
    no_extent[20..24].fill(0);
    assert_eq!(
        parse_xhd_spoke(&no_extent).unwrap_err().to_string(),
        "extent (display_meters) of 0 m, expected above 0 (offset 20)"
    );
    let mut counts = p.clone();
    counts[30] = 0;
    assert!(matches!(parse_xhd_spoke(&counts), Err(GarminError::SampleCounts { short: 698, .. })));
}

#[test]
fn the_reports_and_heartbeat_of_the_capture_name_the_xhd_and_its_states() {
    let reports = captures::to_port(CAPTURE, REPORT_PORT);
    assert_eq!(reports.len(), 1057);
    let mut states = Vec::new();
    let mut ranges = BTreeSet::new();
    for (_, r) in &reports {
        match parse_report(r).unwrap() {
            GarminReport::ScannerState(s) if states.last() != Some(&s) => states.push(s),
            GarminReport::RangeAM(m) => {
                ranges.insert(m);
            }
            _ => {}
        }
    }
    use ScannerState::*;
    assert_eq!(states, vec![Standby, Starting, SpinningUp, Transmit, Stopping, SpinningDown]);
    assert_eq!(ranges, BTreeSet::from([1852]));
    let beats: Vec<Heartbeat> = captures::to_port(CAPTURE, HEARTBEAT_PORT)
        .iter()
        .map(|(_, b)| parse_heartbeat(b).unwrap())
        .collect();
    assert_eq!(beats.len(), 6, "the radar's and the MFD's, every 5 s");
    let radars: Vec<&Heartbeat> = beats.iter().filter(|h| h.radar_model().is_some()).collect();
    assert_eq!(radars.len(), 3);
    assert!(
        radars
            .iter()
            .all(|h| h.radar_model() == Some(GarminModel::Xhd) && h.unique_id == Some(0x08d4_0aa0))
    );
    // the MFD (product 0x0683) is a display, not a radar
    assert!(beats.iter().any(|h| h.product_id == 0x0683 && h.device_class == 6));
    assert_eq!(GarminModel::Xhd.name(), "xHD");
}

#[test]
fn report_values_take_the_width_the_length_gives() {
    assert_eq!(parse_report(&[0x19, 9, 0, 0, 1, 0, 0, 0, 1]), Ok(GarminReport::Transmit(true)));
    assert_eq!(parse_report(&[0x1e, 9, 0, 0, 4, 0, 0, 0, 0x3c, 0x07, 0, 0]), Ok(GarminReport::RangeAM(1852)));
    assert_eq!(
        parse_report(&[0x21, 9, 0, 0, 2, 0, 0, 0, 0x10, 0x27]),
        Ok(GarminReport::Scalar { kind: 0x0921, value: 10000 })
    );
    assert_eq!(parse_report(&[0x21, 9, 0, 0, 3, 0, 0, 0, 1, 2, 3]), Err(GarminError::ValueWidth { width: 3 }));
    let e = parse_report(&[0x1e, 9, 0, 0, 4, 0, 0, 0, 0x3c]).unwrap_err();
    assert_eq!(e.to_string(), "report of type 0x091e says 4 bytes follow, but 1 do (offset 4)");
}

/// A legacy HD packet as mayara documents it: type 0x02A3, angle at 8, the four spokes' sample
/// bytes at 10, range − 1 at 16, samples from 52, one bit each, least significant first.
fn hd_packet(angle: u16, per_spoke: &[[u8; 2]; 4], range_minus_1: u32) -> Vec<u8> {
    let mut p = vec![0u8; HD_HEADER_BYTES];
    p[0..4].copy_from_slice(&MSG_HD_SPOKE.to_le_bytes());
    p[8..10].copy_from_slice(&angle.to_le_bytes());
    p[10..12].copy_from_slice(&8u16.to_le_bytes());
    p[16..20].copy_from_slice(&range_minus_1.to_le_bytes());
    p.extend(per_spoke.iter().flatten());
    let rest = (p.len() - PACKET_HEADER_BYTES) as u32;
    p[4..8].copy_from_slice(&rest.to_le_bytes());
    p
}

#[test]
fn a_legacy_hd_packet_gives_four_one_bit_spokes() {
    let p = hd_packet(359, &[[0b0000_0001, 0x80], [0xff, 0], [0, 0], [0b1010_0000, 0x01]], 1851);
    let s = parse_hd_spokes(&p).unwrap();
    assert_eq!(s.iter().map(|s| s.angle).collect::<Vec<_>>(), vec![718, 719, 0, 1]);
    assert!(s.iter().all(|s| s.range_m == 1852 && s.samples.len() == 16));
    assert_eq!(s[0].samples, [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
    assert_eq!(&s[1].samples[..9], &[1, 1, 1, 1, 1, 1, 1, 1, 0]);
    assert_eq!(&s[3].samples[..9], &[0, 0, 0, 0, 0, 1, 0, 1, 1]);
    let e = s[0].to_spoke(UtcTime(0));
    assert_eq!((e.spokes_per_rev, e.range_m, e.samples[0], e.samples[1]), (720, 1852.0, 255, 0));
    assert_eq!(
        parse_hd_spokes(&p[..p.len() - 1]).unwrap_err().to_string(),
        "sample count 8 but 7 bytes follow (offset 10)"
    );
    assert!(matches!(
        parse_hd_spokes(&hd_packet(360, &[[0; 2]; 4], 0)),
        Err(GarminError::Angle { offset: 8, .. })
    ));
}

fn any_packet(b: &[u8]) {
    let _ = parse_xhd_spoke(b);
    let _ = parse_hd_spokes(b);
    let _ = parse_report(b);
    let _ = parse_heartbeat(b);
    if let Ok(s) = parse_xhd_spoke(b) {
        assert!(s.angle < XHD_SPOKES_PER_REV && s.samples.len() <= b.len() && s.extent_m > 0);
    }
    if let Ok(s) = parse_hd_spokes(b) {
        assert!(s.len() == 4 && s.iter().all(|s| s.angle < HD_SPOKES_PER_REV && s.samples.len() <= HD_MAX_SAMPLES));
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
    #[test]
    fn arbitrary_bytes_never_panic(b in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..800), kind in 0usize..4) {
        let mut b = b;
        let types = [MSG_XHD_SPOKE, MSG_HD_SPOKE, MSG_HEARTBEAT, MSG_RANGE_A];
        if b.len() >= 4 {
            b[..4].copy_from_slice(&types[kind].to_le_bytes());
        }
        any_packet(&b);
    }

    #[test]
    fn mutated_real_packets_never_panic(
        pick in 0usize..2227,
        edits in proptest::collection::vec((0usize..800, proptest::prelude::any::<u8>()), 0..8),
        cut in 0usize..800,
    ) {
        let p = &spoke_packets()[pick].1;
        any_packet(&mutated(p, &edits, cut));
        let hd = hd_packet((pick % 400) as u16, &[[pick as u8; 2]; 4], pick as u32);
        any_packet(&mutated(&hd, &edits, cut));
    }
}
