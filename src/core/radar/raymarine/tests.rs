//! The Raymarine parsers on the Quantum Q24D and E-120 captures in `tests/data/radar`, with the
//! counts of `research/radar_protocols.md` §4, and the research's worked examples.

use super::*;
use crate::core::radar::captures::{self, mutated};
use std::collections::BTreeSet;
use std::sync::OnceLock;

const QUANTUM: &str = "raymarine_quantum2_power_up_transmit.pcapng.gz";
const E120: &str = "raymarine_e120_tx_standby.pcapng.gz";

/// The messages of a capture's radar group, and its beacons, read once per capture.
struct Capture {
    group: Vec<Vec<u8>>,
    beacons: Vec<(Ipv4Addr, Vec<u8>)>,
}

fn load(name: &str, port: u16) -> Capture {
    let all = captures::datagrams(name);
    let ip = |a: std::net::SocketAddr| match a.ip() {
        std::net::IpAddr::V4(v4) => v4,
        _ => Ipv4Addr::UNSPECIFIED,
    };
    Capture {
        group: all.iter().filter(|d| d.destination.port() == port).map(|d| d.payload.clone()).collect(),
        beacons: all
            .iter()
            .filter(|d| d.destination.port() == BEACON_PORT)
            .map(|d| (ip(d.source), d.payload.clone()))
            .collect(),
    }
}

fn quantum() -> &'static Capture {
    static C: OnceLock<Capture> = OnceLock::new();
    C.get_or_init(|| load(QUANTUM, 2574))
}

fn e120() -> &'static Capture {
    static C: OnceLock<Capture> = OnceLock::new();
    C.get_or_init(|| load(E120, 2566))
}

/// Every message of the group through one decoder: the spokes, the frames that held them, the
/// models named, and the errors.
fn decode_all(c: &Capture) -> (Vec<RaymarineSpoke>, usize, Vec<RaymarineModel>, Vec<RaymarineError>) {
    let mut d = RaymarineDecoder::new();
    let (mut spokes, mut frames, mut models, mut errors) = (Vec::new(), 0, Vec::new(), Vec::new());
    for m in &c.group {
        match d.message(m) {
            Ok(RaymarineMessage::Spokes { spokes: s, errors: e }) => {
                frames += 1;
                spokes.extend(s);
                errors.extend(e);
            }
            Ok(RaymarineMessage::Identity(model)) => models.push(model),
            Ok(_) => {}
            Err(e) => errors.push(e),
        }
    }
    (spokes, frames, models, errors)
}

#[test]
fn every_quantum_spoke_of_the_capture_decodes_to_231_samples() {
    let (spokes, frames, models, errors) = decode_all(quantum());
    assert_eq!(errors, vec![]);
    assert_eq!((spokes.len(), frames), (2837, 2837));
    assert!(spokes.iter().all(|s| s.samples.len() == 231 && s.spokes_per_rev == 250 && s.sample_bits == 8));
    assert_eq!(spokes.iter().map(|s| s.azimuth_raw).collect::<BTreeSet<_>>().len(), 250);
    // range index 9 = 2 nm = 3 704 m at sample 103 of 231
    let extent = 2000.0 * 1.852 * 231.0 / 103.0;
    assert!(spokes.iter().all(|s| (s.range_m - extent).abs() < 0.01), "{}", spokes[0].range_m);
    assert!(spokes[..7].iter().all(|s| s.samples.iter().all(|&v| v == 0)), "the first 7 are empty");
    assert!(spokes.iter().all(|s| s.angle == (s.azimuth_raw + 125) % 250));
    let wraps = spokes.windows(2).filter(|w| w[1].azimuth_raw < w[0].azimuth_raw).count();
    assert_eq!(wraps, 12, "2 + 11 × 250 + 85 spokes");
    assert!(spokes.iter().flat_map(|s| &s.samples).any(|&v| v == 0xfe));
    assert!(models.iter().all(|&m| m == RaymarineModel::Q24D) && !models.is_empty());
    assert_eq!(RaymarineModel::Q24D.name(), "Quantum Q24D");
}

#[test]
fn the_quantum_beacons_name_the_radar_and_its_group_and_not_the_w3_bridge() {
    let beacons: Vec<(Ipv4Addr, Beacon)> = quantum().beacons.iter().map(|(ip, b)| (*ip, parse_beacon(b).unwrap())).collect();
    let radar = Ipv4Addr::new(198, 18, 4, 117);
    let named: BTreeSet<(Ipv4Addr, RaymarineModel)> = beacons.iter().filter_map(|(ip, b)| Some((*ip, b.radar_model()?))).collect();
    assert_eq!(named, BTreeSet::from([(radar, RaymarineModel::Quantum)]));
    let groups: BTreeSet<(RaymarineModel, SocketAddrV4)> = beacons.iter().filter_map(|(_, b)| b.radar_group()).collect();
    assert_eq!(
        groups,
        BTreeSet::from([(RaymarineModel::Quantum, SocketAddrV4::new(Ipv4Addr::new(232, 1, 215, 1), 2574))])
    );
    assert!(
        beacons
            .iter()
            .any(|(_, b)| matches!(b, Beacon::Identity { subtype: 0x4d, name, .. } if name == "Quantum_W3"))
    );
    assert!(
        beacons
            .iter()
            .any(|(_, b)| matches!(b, Beacon::Identity { subtype: 0x66, name, .. } if name == "QuantumRadar"))
    );
}

#[test]
fn every_rd_frame_of_the_e120_capture_decodes_to_512_four_bit_samples() {
    let (spokes, frames, models, errors) = decode_all(e120());
    assert_eq!(errors, vec![]);
    assert_eq!((spokes.len(), frames), (11745, 2789));
    assert!(
        spokes
            .iter()
            .all(|s| s.samples.len() == 512 && s.sample_bits == 4 && s.samples.iter().all(|&v| v <= 15))
    );
    assert_eq!(spokes.iter().map(|s| s.azimuth_raw).collect::<BTreeSet<_>>().len(), 2048);
    // index 1 = ¼ nm = 463 m; the last sample at twice that
    assert!(spokes.iter().all(|s| (s.range_m - 926.0).abs() < 0.01), "{}", spokes[0].range_m);
    assert_eq!(spokes.iter().filter(|s| s.samples.iter().all(|&v| v == 0)).count(), 6529);
    let jumps = spokes.windows(2).filter(|w| (w[0].azimuth_raw + 1) % 2048 != w[1].azimuth_raw).count();
    assert_eq!(jumps, 3, "2008 → 1405, 313 → 1405 and one spoke skipped");
    assert!(models.iter().all(|&m| m == RaymarineModel::RdViaMfd) && !models.is_empty());
    let s = spokes[0].to_spoke(UtcTime(0));
    assert_eq!((s.spokes_per_rev, s.angle_rel_bow), (2048, (spokes[0].azimuth_raw + 1024) % 2048));
    assert!(s.samples.iter().all(|v| v % 17 == 0));
}

#[test]
fn the_e120_beacons_name_an_rd_and_its_group() {
    let beacons: Vec<Beacon> = e120().beacons.iter().map(|(_, b)| parse_beacon(b).unwrap()).collect();
    assert!(beacons.iter().any(|b| b.radar_model() == Some(RaymarineModel::Rd)));
    let groups: BTreeSet<(RaymarineModel, SocketAddrV4)> = beacons.iter().filter_map(Beacon::radar_group).collect();
    assert_eq!(
        groups,
        BTreeSet::from([(RaymarineModel::Rd, SocketAddrV4::new(Ipv4Addr::new(224, 29, 69, 231), 2566))])
    );
}

fn hex(s: &str) -> Vec<u8> {
    let s: String = s.chars().filter(|c| c.is_ascii_hexdigit()).collect();
    (0..s.len() / 2).map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).unwrap()).collect()
}

#[test]
fn the_research_examples_decode_as_written() {
    let q = hex("03 00 28 00 30 00 01 01 e7 00 fa 00 08 00 67 00 2e 00 08 00 5c 0f 00 52 64 5c d6 00");
    let Ok(RaymarineMessage::Spokes { spokes, .. }) = quantum::parse_spoke(&q, Some(3704.0)) else {
        panic!()
    };
    let mut want = vec![0u8; 15];
    want.extend([0x52, 0x64]);
    want.resize(231, 0);
    assert_eq!((spokes[0].azimuth_raw, &spokes[0].samples), (46, &want));
    assert_eq!(quantum::parse_spoke(&q, None), Err(RaymarineError::NoRange));
    let e = quantum::parse_spoke(&q[..27], Some(1.0)).unwrap_err();
    assert_eq!(e.to_string(), "data length 8 but 7 bytes follow (offset 18)");
    // RD: 91 × 00, c0 ff ff ff 03, 128 × 00, 32 × 00 = 256 bytes = 512 nibbles
    let mut out = Vec::new();
    expand_runs(&hex("5c 5b 00 c0 ff ff ff 03 5c 80 00 5c 20 00"), 512, &mut out, |v, o| {
        o.extend([v & 15, v >> 4])
    });
    assert_eq!(out.len(), 512);
    assert_eq!(&out[182..192], &[0, 0xc, 0xf, 0xf, 0xf, 0xf, 0xf, 0xf, 3, 0]);
    // a run cut after its escape byte ends the data, and the spoke is padded
    let mut cut = Vec::new();
    expand_runs(&[7, RUN_ESCAPE, 3], 4, &mut cut, |v, o| o.push(v));
    assert_eq!(cut, vec![7, 0, 0, 0]);
}

#[test]
fn a_bad_rd_frame_keeps_the_spokes_before_the_damage_and_names_it() {
    let frame = e120().group.iter().find(|m| message_id(m) == Some(rd::SPOKE_ID) && u32_at(m, 12) == 6).unwrap();
    let first_data = 32 + 40;
    let next = first_data + u32_at(frame, first_data + 4) as usize;
    let mut bad = frame.clone();
    bad[next + 4] = 0x29;
    let Ok(RaymarineMessage::Spokes { spokes, errors }) = rd::parse_frame(&bad, Some(463.0)) else {
        panic!()
    };
    assert_eq!(spokes.len(), 1);
    assert_eq!(
        errors[0].to_string(),
        format!("spoke block 1 length is 0x29, expected 0x28 (offset {})", next + 4)
    );
    let Ok(RaymarineMessage::Spokes { errors, .. }) = rd::parse_frame(&frame[..frame.len() - 20], Some(463.0)) else {
        panic!()
    };
    assert!(!errors.is_empty());
    let mut count = frame.clone();
    count[12] = 7;
    let Ok(RaymarineMessage::Spokes { errors, .. }) = rd::parse_frame(&count, Some(463.0)) else {
        panic!()
    };
    assert_eq!(errors, vec![RaymarineError::SpokeCount { declared: 7, parsed: 6 }]);
}

#[test]
fn a_status_report_whose_range_is_zero_is_named_and_leaves_the_range_unknown() {
    let status = quantum().group.iter().find(|m| message_id(m) == Some(quantum::STATUS_ID)).unwrap();
    let entry = 148 + 4 * status[20] as usize;
    let mut zero = status.clone();
    zero[entry..entry + 4].fill(0);
    let mut d = RaymarineDecoder::new();
    let e = d.message(&zero).unwrap_err();
    assert_eq!(e.to_string(), format!("selected range table entry 0, expected above 0 (offset {entry})"));
    assert_eq!(d.selected_range_m(), None);
    let Ok(RaymarineMessage::Status { selected_range_m, .. }) = d.message(status) else {
        panic!("the real report reads")
    };
    assert!(selected_range_m > 0.0 && d.selected_range_m() == Some(selected_range_m));
}

fn any_message(b: &[u8]) {
    let _ = parse_beacon(b);
    let mut d = RaymarineDecoder::new();
    d.selected_range_m = Some(463.0);
    if let Ok(RaymarineMessage::Spokes { spokes, .. }) = d.message(b) {
        for s in spokes {
            assert!(s.angle < s.spokes_per_rev && s.azimuth_raw < s.spokes_per_rev);
            assert!(s.samples.len() <= u16::MAX as usize && s.range_m > 0.0);
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
    #[test]
    fn arbitrary_bytes_never_panic(b in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..600), kind in 0usize..8) {
        let ids = [quantum::SPOKE_ID, quantum::STATUS_ID, quantum::INFO_ID, rd::SPOKE_ID, rd::STATUS_ID, rd::HD_STATUS_ID, rd::INFO_ID, 1];
        let mut b = b;
        if b.len() >= 4 {
            b[..4].copy_from_slice(&ids[kind].to_le_bytes());
        }
        any_message(&b);
    }

    #[test]
    fn mutated_real_messages_never_panic(
        pick in 0usize..100_000,
        edits in proptest::collection::vec((0usize..600, proptest::prelude::any::<u8>()), 0..8),
        cut in 0usize..600,
    ) {
        for c in [quantum(), e120()] {
            any_message(&mutated(&c.group[pick % c.group.len()], &edits, cut));
            any_message(&mutated(&c.beacons[pick % c.beacons.len()].1, &edits, cut));
        }
    }
}
