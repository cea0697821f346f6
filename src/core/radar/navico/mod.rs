//! Navico BR24 / 3G / 4G / HALO spoke frames: bytes in, spokes out. No I/O.
//!
//! A Navico radar multicasts its picture as UDP frames (4G and HALO20: 236.6.7.8:6678; HALO24:
//! 236.6.9.51:7059 for range A; the beacon, [`report`], names the addresses). Each frame is an
//! 8-byte frame header followed by up to 32 spoke lines; a spoke line is a 24-byte header and 512
//! bytes of 4-bit echo samples, two per byte, low nibble first (1024 samples from the antenna
//! outwards). The angle counts 4096 per revolution in steps of two, so a revolution is 2048
//! spokes. The heading, when the radar has one from the ship's network, is in the same 4096
//! counts with bit 0x4000 set.
//!
//! The layout was verified byte by byte against four captures (4G, HALO20, HALO24; Lookout's
//! `research/radar_protocols.md` §2) and agrees with the protocol notes of the open-source
//! mayara-server project (MIT); the code here is Lookout's own.
//!
//! Frame header (8 bytes): `01 00 00 00 00 n 00 02`, `n` the number of lines.
//!
//! Header of a 4G/HALO spoke line (little-endian, offsets from the start of the line):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 1 | header length, 24 |
//! | 1 | 1 | status: 0x02 or 0x12 a spoke; 0xC2 an empty marker line (HALO20), skipped |
//! | 2 | 2 | bits 0–11 spoke counter (+1 per line, wraps 4095 → 0), bits 12–15 flags |
//! | 4 | 2 | mark, `00 44` |
//! | 6 | 2 | large range |
//! | 8 | 2 | angle, 0…4095 (even on 4G/HALO20, odd on HALO24; spoke = angle / 2) |
//! | 10 | 2 | heading, 0x4000 \| 0…4095 when true heading is known |
//! | 12 | 2 | small range (0xffff when unused) |
//! | 14 | 2 | millisecond clock, 0…59 999 |
//! | 16 | 8 | unknown |
//! | 24 | 512 | samples, 4 bits each, low nibble first |
//!
//! Extent of the 1024 samples (distance of the last one): `small / 4` metres when large is
//! 0x80 (the 4G and the HALO's short ranges), otherwise `large · small / 512` (the HALO's long
//! ranges, where small is 512). Both agree where they overlap (HALO20 range changes, §2.5).
//!
//! BR24 and early 3G frames mark bytes 4–7 with `00 44 0d 0e` and carry a 24-bit range in
//! bytes 12–14 in units of 10/√2 m (mayara; no capture to check it).

pub mod report;

use thiserror::Error;

/// Spokes in one revolution.
pub const SPOKES_PER_REV: u16 = 2048;
/// Angle counts in one revolution as the radar sends them.
pub const ANGLE_COUNTS: u16 = 4096;
/// Echo samples along one spoke.
pub const SAMPLES_PER_SPOKE: usize = 1024;
/// Bytes before the first spoke line of a frame.
pub const FRAME_HEADER_BYTES: usize = 8;
/// Bytes of a spoke line's header.
pub const SPOKE_HEADER_BYTES: usize = 24;
/// Bytes of packed samples in a spoke line.
pub const SPOKE_DATA_BYTES: usize = SAMPLES_PER_SPOKE / 2;
/// A whole spoke line.
pub const SPOKE_LINE_BYTES: usize = SPOKE_HEADER_BYTES + SPOKE_DATA_BYTES;
/// Most spoke lines in one frame.
pub const MAX_SPOKES_PER_FRAME: usize = 32;
/// The largest 4-bit echo value.
pub const MAX_SAMPLE: u8 = 15;
/// Line status of an empty marker line: HALO20 sends one as transmit starts and now and then
/// between spokes (angle 0, range 0, no echoes). It is skipped, neither a spoke nor an error.
pub const MARKER_STATUS: u8 = 0xc2;
/// Bits of the line counter at bytes 2–3; the four above are flags.
pub const COUNTER_MASK: u16 = 0x0fff;
/// `large` range value that means "the range is in `small` alone, in quarter metres".
pub const SMALL_RANGE_ONLY: u32 = 0x80;

const HEADING_TRUE_FLAG: u16 = 0x4000;
const BR24_MARK: [u8; 4] = [0x00, 0x44, 0x0d, 0x0e];
const SPOKE_STATUSES: [u8; 2] = [0x02, 0x12];

#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum NavicoError {
    #[error("spoke frame of {len} bytes: expected 8 header bytes and whole 536-byte spoke lines")]
    FrameLength { len: usize },
    #[error("spoke line {index}: header length {got}, expected 24")]
    HeaderLength { index: usize, got: u8 },
    #[error("spoke line {index}: status 0x{got:02x}, expected 0x02 or 0x12")]
    Status { index: usize, got: u8 },
    #[error("spoke line {index}: angle {got} beyond the 4096 counts of a revolution")]
    Angle { index: usize, got: u16 },
    #[error("spoke line {index}: range fields large 0x{large:04x} small 0x{small:04x} give no range, expected a range above 0 m")]
    NoRange { index: usize, large: u16, small: u16 },
    #[error("{what} of {len} bytes, expected at least {expected} (offset {len})")]
    TooShort { what: &'static str, len: usize, expected: usize },
    #[error("opcode {got:02x?} at offset 0, expected {expected:02x?}")]
    Opcode { expected: [u8; 2], got: [u8; 2] },
    #[error("beacon group at offset {offset} runs past the end of the {len}-byte beacon")]
    BeaconGroup { offset: usize, len: usize },
    #[error("report mark {got:02x?} at offset 1, expected 0xc4")]
    ReportMark { got: Option<u8> },
}

impl NavicoError {
    /// Byte offset in the frame of the field that was wrong.
    pub fn offset(&self) -> usize {
        let line = |index: &usize| FRAME_HEADER_BYTES + index * SPOKE_LINE_BYTES;
        match self {
            NavicoError::FrameLength { .. } => 0,
            NavicoError::HeaderLength { index, .. } => line(index),
            NavicoError::Status { index, .. } => line(index) + 1,
            NavicoError::Angle { index, .. } => line(index) + 8,
            NavicoError::NoRange { index, .. } => line(index) + 6,
            NavicoError::TooShort { len, .. } => *len,
            NavicoError::Opcode { .. } => 0,
            NavicoError::BeaconGroup { offset, .. } => *offset,
            NavicoError::ReportMark { .. } => 1,
        }
    }
}

/// One decoded spoke.
#[derive(Debug, Clone, PartialEq)]
pub struct NavicoSpoke {
    /// Position in the frame (0…31).
    pub index_in_frame: usize,
    /// Azimuth relative to the bow, 0…2047.
    pub angle: u16,
    /// True heading, degrees, when the radar was given one.
    pub heading_deg: Option<f32>,
    /// Range of the last sample, metres.
    pub range_m: f32,
    /// The line counter, 0…4095: +1 per line even when the angle jumps, so a gap in it means
    /// lost lines (a gap in the angle alone does not).
    pub counter: u16,
    /// The four flag bits above the counter (HALO24 sets 0x1 and toggles 0x8).
    pub counter_flags: u8,
    /// 1024 echo values, 0…15.
    pub samples: Vec<u8>,
}

impl NavicoSpoke {
    /// The engine's spoke, received at `time`, with the 4-bit echoes scaled to 0…255.
    pub fn to_spoke(&self, time: crate::core::sensors::UtcTime) -> crate::core::sensors::Spoke {
        crate::core::sensors::Spoke {
            time,
            spokes_per_rev: SPOKES_PER_REV,
            angle_rel_bow: self.angle,
            heading_deg: self.heading_deg,
            range_m: self.range_m,
            samples: self.samples.iter().map(|v| v * 17).collect(),
        }
    }
}

/// A frame's spokes, and the lines that could not be read (the rest are kept).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameSpokes {
    pub spokes: Vec<NavicoSpoke>,
    pub errors: Vec<NavicoError>,
    /// Empty marker lines ([`MARKER_STATUS`]) skipped.
    pub markers: usize,
}

/// True when `payload` has the shape of a spoke frame: whole spoke lines after the frame header
/// and a first line whose header length and status are those of a spoke or a marker line.
pub fn looks_like_spoke_frame(payload: &[u8]) -> bool {
    let n = payload.len().wrapping_sub(FRAME_HEADER_BYTES);
    payload.len() > FRAME_HEADER_BYTES
        && n.is_multiple_of(SPOKE_LINE_BYTES)
        && n / SPOKE_LINE_BYTES <= MAX_SPOKES_PER_FRAME
        && payload[FRAME_HEADER_BYTES] == SPOKE_HEADER_BYTES as u8
        && (SPOKE_STATUSES.contains(&payload[FRAME_HEADER_BYTES + 1]) || payload[FRAME_HEADER_BYTES + 1] == MARKER_STATUS)
}

fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

/// Decodes every spoke line of a frame; a bad line is reported and skipped, the others kept,
/// and marker lines are skipped silently. Byte 5 of the frame header (the line count) is not
/// checked: the lines are counted from the length.
pub fn parse_frame(payload: &[u8]) -> Result<FrameSpokes, NavicoError> {
    if payload.len() <= FRAME_HEADER_BYTES || !(payload.len() - FRAME_HEADER_BYTES).is_multiple_of(SPOKE_LINE_BYTES) {
        return Err(NavicoError::FrameLength { len: payload.len() });
    }
    let mut out = FrameSpokes::default();
    for (index, line) in payload[FRAME_HEADER_BYTES..].chunks_exact(SPOKE_LINE_BYTES).enumerate() {
        match parse_line(index, line) {
            Ok(Some(s)) => out.spokes.push(s),
            Ok(None) => out.markers += 1,
            Err(e) => out.errors.push(e),
        }
    }
    Ok(out)
}

/// One line: a spoke, `None` for a marker line, or what is wrong with it.
fn parse_line(index: usize, line: &[u8]) -> Result<Option<NavicoSpoke>, NavicoError> {
    let h = &line[..SPOKE_HEADER_BYTES];
    if h[0] != SPOKE_HEADER_BYTES as u8 {
        return Err(NavicoError::HeaderLength { index, got: h[0] });
    }
    if h[1] == MARKER_STATUS {
        return Ok(None);
    }
    if !SPOKE_STATUSES.contains(&h[1]) {
        return Err(NavicoError::Status { index, got: h[1] });
    }
    let raw_angle = u16_at(h, 8);
    if raw_angle >= ANGLE_COUNTS {
        return Err(NavicoError::Angle { index, got: raw_angle });
    }
    let raw_heading = u16_at(h, 10);
    let heading_deg = (raw_heading & !(HEADING_TRUE_FLAG | (ANGLE_COUNTS - 1)) == 0 && raw_heading & HEADING_TRUE_FLAG != 0)
        .then(|| (raw_heading & (ANGLE_COUNTS - 1)) as f32 * 360.0 / ANGLE_COUNTS as f32);
    let range_m = line_range_m(h);
    if range_m <= 0.0 {
        return Err(NavicoError::NoRange {
            index,
            large: u16_at(h, 6),
            small: u16_at(h, 12),
        });
    }
    let mut samples = Vec::with_capacity(SAMPLES_PER_SPOKE);
    for b in &line[SPOKE_HEADER_BYTES..] {
        samples.push(b & 0x0f);
        samples.push(b >> 4);
    }
    let counter = u16_at(h, 2);
    Ok(Some(NavicoSpoke {
        index_in_frame: index,
        angle: raw_angle / 2,
        heading_deg,
        range_m,
        counter: counter & COUNTER_MASK,
        counter_flags: (counter >> 12) as u8,
        samples,
    }))
}

/// The extent of a line's samples from its header (see the module doc).
fn line_range_m(h: &[u8]) -> f32 {
    if h[4..8] == BR24_MARK {
        let raw = u32::from_le_bytes([h[12], h[13], h[14], 0]);
        return raw as f32 * (10.0 / std::f32::consts::SQRT_2);
    }
    let large = u16_at(h, 6) as u32;
    let small = u16_at(h, 12) as u32;
    match (large, small) {
        (SMALL_RANGE_ONLY, 0xffff) => 0.0,
        (SMALL_RANGE_ONLY, _) => small as f32 / 4.0,
        _ => (large * small) as f32 / 512.0,
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A HALO spoke line as the radar writes it.
    pub(crate) fn halo_line(angle4096: u16, heading4096: Option<u16>, large: u16, small: u16, samples: &[u8]) -> Vec<u8> {
        let mut h = vec![0u8; SPOKE_HEADER_BYTES];
        h[0] = 24;
        h[1] = 0x02;
        h[6..8].copy_from_slice(&large.to_le_bytes());
        h[8..10].copy_from_slice(&angle4096.to_le_bytes());
        h[10..12].copy_from_slice(&heading4096.map_or(0u16, |x| x | 0x4000).to_le_bytes());
        h[12..14].copy_from_slice(&small.to_le_bytes());
        let mut packed = vec![0u8; SPOKE_DATA_BYTES];
        for (i, s) in samples.iter().enumerate().take(SAMPLES_PER_SPOKE) {
            packed[i / 2] |= (s & 15) << (4 * (i % 2));
        }
        h.extend(packed);
        h
    }

    pub(crate) fn frame(lines: &[Vec<u8>]) -> Vec<u8> {
        let mut f = vec![0x01, 0, 0, 0, 0, 0x20, 0, 0x02];
        for l in lines {
            f.extend_from_slice(l);
        }
        f
    }

    #[test]
    fn halo_line_decodes_angle_heading_range_and_nibbles() {
        let samples: Vec<u8> = (0..1024).map(|i| (i % 16) as u8).collect();
        let f = frame(&[halo_line(1210, Some(3367), 25465, 512, &samples)]);
        assert!(looks_like_spoke_frame(&f));
        let s = parse_frame(&f).unwrap();
        assert!(s.errors.is_empty());
        let sp = &s.spokes[0];
        assert_eq!(sp.angle, 605);
        assert!((sp.heading_deg.unwrap() - 295.93).abs() < 0.01);
        assert_eq!(sp.range_m, 25465.0);
        assert_eq!(sp.samples, samples);
    }

    #[test]
    fn no_heading_flag_means_no_heading() {
        let f = frame(&[halo_line(0, None, 100, 512, &[])]);
        assert_eq!(parse_frame(&f).unwrap().spokes[0].heading_deg, None);
    }

    #[test]
    fn a_bad_line_is_reported_and_the_others_kept() {
        let mut bad = halo_line(2, None, 1, 512, &[]);
        bad[1] = 0x07;
        let f = frame(&[halo_line(0, None, 1, 512, &[]), bad, halo_line(4, None, 1, 512, &[])]);
        let s = parse_frame(&f).unwrap();
        assert_eq!(s.spokes.len(), 2);
        assert_eq!(s.errors, vec![NavicoError::Status { index: 1, got: 7 }]);
        assert_eq!(s.errors[0].to_string(), "spoke line 1: status 0x07, expected 0x02 or 0x12");
    }

    #[test]
    fn wrong_lengths_are_errors() {
        assert_eq!(parse_frame(&[0; 100]), Err(NavicoError::FrameLength { len: 100 }));
        assert!(!looks_like_spoke_frame(&[0; 8 + 536]));
    }

    #[test]
    fn br24_range_is_in_ten_over_root_two_metres() {
        let mut l = halo_line(0, None, 0, 0, &[]);
        l[4..8].copy_from_slice(&BR24_MARK);
        l[12..16].copy_from_slice(&1414u32.to_le_bytes());
        let s = parse_frame(&frame(&[l])).unwrap();
        assert!((s.spokes[0].range_m - 10_000.0).abs() < 5.0);
    }

    /// Every frame of a real capture sent to 236.6.7.8:6678, read once per capture.
    fn real_frames(name: &str) -> Vec<FrameSpokes> {
        let frames = crate::core::radar::captures::to_port(name, 6678);
        frames.iter().map(|(_, p)| parse_frame(p).unwrap()).collect()
    }

    fn four_g() -> &'static [FrameSpokes] {
        static F: std::sync::OnceLock<Vec<FrameSpokes>> = std::sync::OnceLock::new();
        F.get_or_init(|| real_frames("navico_4g_no_position.pcap.gz"))
    }

    #[test]
    fn the_4g_capture_reads_488_m_and_a_counter_without_gaps() {
        let f = four_g();
        assert_eq!(f.len(), 1193);
        let spokes: Vec<&NavicoSpoke> = f.iter().flat_map(|f| &f.spokes).collect();
        assert_eq!(spokes.len(), 38176);
        assert!(f.iter().all(|f| f.errors.is_empty() && f.markers == 0));
        // small = 1952 with large = 0x80: 1952 / 4 m (the old (small·463 + 808) / 1616 gave 559)
        assert!(spokes.iter().all(|s| s.range_m == 488.0 && s.heading_deg.is_none() && s.counter_flags == 0));
        // the counter steps by one through the azimuth jump at spin-up (3928 → 890 raw)
        assert!(spokes.windows(2).all(|w| (w[0].counter + 1) & COUNTER_MASK == w[1].counter));
        let jumps: Vec<(u16, u16)> = spokes
            .windows(2)
            .filter(|w| (w[0].angle + 1) % SPOKES_PER_REV != w[1].angle)
            .map(|w| (w[0].angle, w[1].angle))
            .collect();
        assert_eq!(jumps, vec![(1964, 445)]);
        assert_eq!(spokes[0].to_spoke(crate::core::sensors::UtcTime(0)).samples.len(), SAMPLES_PER_SPOKE);
    }

    #[test]
    fn the_halo20_marker_lines_are_skipped_silently_and_its_ranges_read() {
        let f = real_frames("navico_halo20_range_changes.pcap.gz");
        assert_eq!(f.len(), 1373);
        assert_eq!(f.iter().map(|f| f.markers).sum::<usize>(), 2);
        assert!(f.iter().all(|f| f.errors.is_empty()));
        let spokes: Vec<&NavicoSpoke> = f.iter().flat_map(|f| &f.spokes).collect();
        assert_eq!(spokes.len(), 43872);
        let ranges: std::collections::BTreeSet<u32> = spokes.iter().map(|s| s.range_m as u32).collect();
        let want = [98, 198, 397, 796, 1592, 2387, 3183, 4775, 6366, 9549, 12732, 19099, 25465, 38197, 50930, 57860];
        assert_eq!(ranges.into_iter().collect::<Vec<_>>(), want);
        // a marker line reads as nothing; with its status changed it would be a line without a range
        let mut marker = halo_line(0, None, 0, 0, &[]);
        marker[1] = MARKER_STATUS;
        let m = parse_frame(&frame(&[marker.clone()])).unwrap();
        assert_eq!((m.spokes.len(), m.errors.len(), m.markers), (0, 0, 1));
        marker[1] = 0x02;
        let e = parse_frame(&frame(&[marker])).unwrap().errors;
        assert_eq!(e, vec![NavicoError::NoRange { index: 0, large: 0, small: 0 }]);
        assert_eq!(e[0].offset(), 8 + 6);
    }

    #[test]
    fn real_identity_reports_name_the_4g_and_the_halo20() {
        use report::{NavicoModel, NavicoReport, parse_report};
        for (name, port, model, hours) in [
            ("navico_4g_no_position.pcap.gz", 6679, NavicoModel::G4, 656),
            ("navico_halo20_range_changes.pcap.gz", 6679, NavicoModel::Halo20, 268),
        ] {
            let reports = crate::core::radar::captures::to_port(name, port);
            let ids: Vec<NavicoReport> = reports
                .iter()
                .filter_map(|(_, r)| match parse_report(r) {
                    Ok(i @ NavicoReport::Identity { .. }) => Some(i),
                    _ => None,
                })
                .collect();
            assert!(!ids.is_empty(), "{name}");
            assert!(
                ids.iter()
                    .all(|i| matches!(i, NavicoReport::Identity { model: m, hours: h, .. } if *m == model && *h == hours)),
                "{name}: {ids:?}"
            );
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(5000))]
        #[test]
        fn arbitrary_bytes_never_panic(b in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..2000)) {
            let _ = looks_like_spoke_frame(&b);
            if let Ok(s) = parse_frame(&b) {
                for sp in s.spokes {
                    proptest::prop_assert!(sp.angle < SPOKES_PER_REV);
                    proptest::prop_assert!(sp.samples.iter().all(|&x| x <= MAX_SAMPLE));
                }
            }
        }
    }
}
