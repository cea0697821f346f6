//! Navico BR24 / 3G / 4G / HALO spoke frames: bytes in, spokes out. No I/O.
//!
//! A Navico radar multicasts its picture as UDP frames (HALO: 236.6.9.51:7059 for range A).
//! Each frame is an 8-byte frame header followed by up to 32 spoke lines; a spoke line is a
//! 24-byte header and 512 bytes of 4-bit echo samples, two per byte, low nibble first
//! (1024 samples from the antenna outwards). The angle counts 4096 per revolution in steps of
//! two, so a revolution is 2048 spokes. The heading, when the radar has one from the ship's
//! network, is in the same 4096 counts with bit 0x4000 set.
//!
//! The layout follows the protocol notes of the open-source mayara-server project (MIT), whose
//! HALO capture is Lookout's test data; the code here is Lookout's own.
//!
//! Header of a 4G/HALO spoke line (little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 0 | header length, 24 |
//! | 1 | status, 0x02 or 0x12 (valid spoke) |
//! | 2–3 | scan number |
//! | 4–5 | mark |
//! | 6–7 | large range |
//! | 8–9 | angle, 0…4095 |
//! | 10–11 | heading, 0x4000 \| 0…4095 when true heading is known |
//! | 12–13 | small range (0xffff when unused) |
//! | 14–15 | rotation |
//!
//! BR24 and early 3G frames mark bytes 4–7 with `00 44 0d 0e` and carry a 24-bit range in
//! bytes 12–15 in units of 10/√2 m.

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

const HEADING_TRUE_FLAG: u16 = 0x4000;
const BR24_MARK: [u8; 4] = [0x00, 0x44, 0x0d, 0x0e];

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
    pub scan_number: u16,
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
}

/// True when `payload` has the shape of a spoke frame: whole spoke lines after the frame header
/// and a first line whose header length and status are those of a spoke.
pub fn looks_like_spoke_frame(payload: &[u8]) -> bool {
    let n = payload.len().wrapping_sub(FRAME_HEADER_BYTES);
    payload.len() > FRAME_HEADER_BYTES
        && n % SPOKE_LINE_BYTES == 0
        && n / SPOKE_LINE_BYTES <= MAX_SPOKES_PER_FRAME
        && payload[FRAME_HEADER_BYTES] == SPOKE_HEADER_BYTES as u8
        && matches!(payload[FRAME_HEADER_BYTES + 1], 0x02 | 0x12)
}

fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

/// Decodes every spoke line of a frame; a bad line is reported and skipped, the others kept.
pub fn parse_frame(payload: &[u8]) -> Result<FrameSpokes, NavicoError> {
    if payload.len() <= FRAME_HEADER_BYTES || (payload.len() - FRAME_HEADER_BYTES) % SPOKE_LINE_BYTES != 0 {
        return Err(NavicoError::FrameLength { len: payload.len() });
    }
    let mut out = FrameSpokes::default();
    for (index, line) in payload[FRAME_HEADER_BYTES..].chunks_exact(SPOKE_LINE_BYTES).enumerate() {
        match parse_line(index, line) {
            Ok(s) => out.spokes.push(s),
            Err(e) => out.errors.push(e),
        }
    }
    Ok(out)
}

fn parse_line(index: usize, line: &[u8]) -> Result<NavicoSpoke, NavicoError> {
    let h = &line[..SPOKE_HEADER_BYTES];
    if h[0] != SPOKE_HEADER_BYTES as u8 {
        return Err(NavicoError::HeaderLength { index, got: h[0] });
    }
    if !matches!(h[1], 0x02 | 0x12) {
        return Err(NavicoError::Status { index, got: h[1] });
    }
    let raw_angle = u16_at(h, 8);
    if raw_angle >= ANGLE_COUNTS {
        return Err(NavicoError::Angle { index, got: raw_angle });
    }
    let raw_heading = u16_at(h, 10);
    let heading_deg = (raw_heading & !(HEADING_TRUE_FLAG | (ANGLE_COUNTS - 1)) == 0 && raw_heading & HEADING_TRUE_FLAG != 0)
        .then(|| (raw_heading & (ANGLE_COUNTS - 1)) as f32 * 360.0 / ANGLE_COUNTS as f32);
    let range_m = if h[4..8] == BR24_MARK {
        let raw = u32::from_le_bytes([h[12], h[13], h[14], 0]);
        raw as f32 * (10.0 / std::f32::consts::SQRT_2)
    } else {
        let large = u16_at(h, 6) as u32;
        let small = u16_at(h, 12) as u32;
        if large == 0x80 {
            // 4G: the range is in the small field alone.
            if small == 0xffff { 0.0 } else { ((small * 463 + 808) / 1616) as f32 }
        } else {
            (large * small) as f32 / 512.0
        }
    };
    let mut samples = Vec::with_capacity(SAMPLES_PER_SPOKE);
    for b in &line[SPOKE_HEADER_BYTES..] {
        samples.push(b & 0x0f);
        samples.push(b >> 4);
    }
    Ok(NavicoSpoke {
        index_in_frame: index,
        angle: raw_angle / 2,
        heading_deg,
        range_m,
        scan_number: u16_at(h, 2),
        samples,
    })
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
