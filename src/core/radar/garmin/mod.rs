//! Garmin radar spoke packets: xHD/Fantom ("enhanced") and legacy HD. Bytes in, spokes out; no I/O.
//!
//! A Garmin radar multicasts to 239.254.2.0: reports on port 50100, enhanced spokes on 50102.
//! It sends no beacon; it names itself in the CDM heartbeat ([`report`]). Every packet starts
//! with `[u32le type][u32le length of the rest]`.
//!
//! **xHD spoke packet**, type 0x0998 on port 50102, one spoke per datagram (verified on all
//! 2 227 spokes of the GMR xHD capture, `research/radar_protocols.md` §3.3):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | u32le type, 0x0998 |
//! | 4 | 4 | u32le length of the rest (datagram − 8) |
//! | 8 | 2 | 1 |
//! | 10 | 2 | the length again |
//! | 12 | 2 | u16le angle in 1/8 spoke: 0…11 519, spoke = angle / 8, [`XHD_SPOKES_PER_REV`] a revolution |
//! | 14 | 2 | 0 |
//! | 16 | 4 | u32le range_meters: the selected range (= report 0x091e) |
//! | 20 | 4 | u32le display_meters: the extent of the samples (see below) |
//! | 24 | 1 | range indicator: 0 range A, 1 range B |
//! | 25 | 1 | 0 |
//! | 26 | 2 | u16le sample count |
//! | 28 | 2 | 0x0108 |
//! | 30 | 4 | u32le sample count again |
//! | 34 | 2 | 0 |
//! | 36 | n | n samples, 8 bits each, from the antenna outwards |
//!
//! **Extent: display_meters.** The capture's 698 samples span 2 093 m (display_meters) while
//! the selected range is 1 852 m (range_meters): 3.00 m a sample. mayara's bridge to a Garmin
//! plotter scales the image by display_meters and shows range_meters as the range; its own
//! receiver uses range_meters, which would draw every echo 13 % too close. Lookout takes
//! display_meters as [`XhdSpoke::extent_m`] and keeps range_meters as the selected range.
//! *Open question:* the capture holds one range only, so the choice is not checked across ranges.
//!
//! **Legacy HD spoke packet**, type 0x02A3 on the *report* port 50100, four spokes per datagram,
//! [`HD_SPOKES_PER_REV`] a revolution, 1-bit samples. From mayara (`process_hd_spoke`); there is
//! no capture, so it is unverified:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | u32le type, 0x02A3 |
//! | 4 | 4 | u32le length of the rest |
//! | 8 | 2 | u16le angle: the packet's spokes are 2·angle + 0…3 (mod 720) |
//! | 10 | 2 | u16le sample bytes of all four spokes; each spoke has a quarter |
//! | 16 | 4 | u32le range − 1, metres |
//! | 52 | … | the spokes' bytes one after another, 8 samples a byte, least significant bit first |

pub mod report;

use crate::core::sensors::{Spoke, UtcTime};
use thiserror::Error;

/// Port of the enhanced spoke stream.
pub const SPOKE_PORT: u16 = 50102;
/// Port of the reports (and of the legacy HD spokes).
pub const REPORT_PORT: u16 = 50100;
/// Type of an xHD/Fantom spoke packet.
pub const MSG_XHD_SPOKE: u32 = 0x0998;
/// Type of a legacy HD spoke packet.
pub const MSG_HD_SPOKE: u32 = 0x02a3;
/// Bytes before every packet's payload: type and length.
pub const PACKET_HEADER_BYTES: usize = 8;

/// Spokes in an xHD revolution (0.25° each).
pub const XHD_SPOKES_PER_REV: u16 = 1440;
/// xHD angle units in one spoke.
pub const XHD_ANGLE_UNITS_PER_SPOKE: u16 = 8;
/// Bytes of an xHD spoke header.
pub const XHD_HEADER_BYTES: usize = 36;

/// Spokes in a legacy HD revolution (0.5° each).
pub const HD_SPOKES_PER_REV: u16 = 720;
/// Spokes in one HD packet.
pub const HD_SPOKES_PER_PACKET: usize = 4;
/// Bytes of an HD spoke header.
pub const HD_HEADER_BYTES: usize = 52;
/// The most samples an HD spoke carries (252 bytes × 8).
pub const HD_MAX_SAMPLES: usize = 2016;

/// What is wrong with a Garmin packet; each names what was expected and where.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GarminError {
    #[error("{what} of {len} bytes, expected at least {expected} (offset {len})")]
    TooShort { what: &'static str, len: usize, expected: usize },
    #[error("packet type 0x{got:04x}, expected 0x{expected:04x} (offset 0)")]
    Type { expected: u32, got: u32 },
    #[error("sample count {declared} but {available} bytes follow (offset {offset})")]
    SampleCount { declared: usize, available: usize, offset: usize },
    #[error("sample counts disagree: {short} as u16, {long} as u32, expected the same (offset 30)")]
    SampleCounts { short: u16, long: u32 },
    #[error("angle {got}, expected below {limit} (offset {offset})")]
    Angle { got: u16, limit: u16, offset: usize },
    #[error("extent (display_meters) of 0 m, expected above 0 (offset 20)")]
    NoExtent,
    #[error("{bytes} sample bytes per spoke, expected at most {max} (offset 10)")]
    HdSpokeBytes { bytes: usize, max: usize },
    #[error("report value of {width} bytes, expected 1, 2 or 4 (offset 4)")]
    ValueWidth { width: u32 },
    #[error("report of type 0x{kind:04x} says {declared} bytes follow, but {available} do (offset 4)")]
    ReportLength { kind: u32, declared: u32, available: usize },
    #[error("heartbeat version {got}, expected 2 (offset 8)")]
    HeartbeatVersion { got: u8 },
}

pub(crate) fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

pub(crate) fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

/// The packet type at offset 0, when there are four bytes.
pub fn packet_type(b: &[u8]) -> Option<u32> {
    (b.len() >= 4).then(|| u32_at(b, 0))
}

fn expect_type(b: &[u8], expected: u32, what: &'static str, header: usize) -> Result<(), GarminError> {
    if b.len() < header {
        return Err(GarminError::TooShort {
            what,
            len: b.len(),
            expected: header,
        });
    }
    match u32_at(b, 0) {
        got if got == expected => Ok(()),
        got => Err(GarminError::Type { expected, got }),
    }
}

/// One xHD/Fantom spoke.
#[derive(Debug, Clone, PartialEq)]
pub struct XhdSpoke {
    /// Azimuth relative to the bow, 0…1439.
    pub angle: u16,
    /// The selected range (range_meters, offset 16).
    pub selected_range_m: u32,
    /// Distance of the last sample (display_meters, offset 20).
    pub extent_m: u32,
    /// Range B of a dual-range radar.
    pub range_b: bool,
    /// Echo strengths 0…255.
    pub samples: Vec<u8>,
}

impl XhdSpoke {
    /// The engine's spoke, received at `time`: 8-bit echoes as they are, no heading.
    pub fn to_spoke(&self, time: UtcTime) -> Spoke {
        Spoke {
            time,
            spokes_per_rev: XHD_SPOKES_PER_REV,
            angle_rel_bow: self.angle,
            heading_deg: None,
            range_m: self.extent_m as f32,
            samples: self.samples.clone(),
        }
    }
}

/// Decodes an xHD/Fantom spoke packet (type 0x0998).
pub fn parse_xhd_spoke(b: &[u8]) -> Result<XhdSpoke, GarminError> {
    expect_type(b, MSG_XHD_SPOKE, "xHD spoke packet", XHD_HEADER_BYTES)?;
    let raw_angle = u16_at(b, 12);
    let limit = XHD_SPOKES_PER_REV * XHD_ANGLE_UNITS_PER_SPOKE;
    if raw_angle >= limit {
        return Err(GarminError::Angle {
            got: raw_angle,
            limit,
            offset: 12,
        });
    }
    let (short, long) = (u16_at(b, 26), u32_at(b, 30));
    if short as u32 != long {
        return Err(GarminError::SampleCounts { short, long });
    }
    let available = b.len() - XHD_HEADER_BYTES;
    if short as usize > available {
        return Err(GarminError::SampleCount {
            declared: short as usize,
            available,
            offset: 30,
        });
    }
    let extent_m = u32_at(b, 20);
    if extent_m == 0 {
        return Err(GarminError::NoExtent);
    }
    Ok(XhdSpoke {
        angle: raw_angle / XHD_ANGLE_UNITS_PER_SPOKE,
        selected_range_m: u32_at(b, 16),
        extent_m,
        range_b: b[24] == 1,
        samples: b[XHD_HEADER_BYTES..XHD_HEADER_BYTES + short as usize].to_vec(),
    })
}

/// One legacy HD spoke.
#[derive(Debug, Clone, PartialEq)]
pub struct HdSpoke {
    /// Azimuth relative to the bow, 0…719.
    pub angle: u16,
    /// Distance of the last sample, metres (the packet's range + 1).
    pub range_m: u32,
    /// Echo or none per sample: 0 or 1.
    pub samples: Vec<u8>,
}

impl HdSpoke {
    /// The engine's spoke, received at `time`, 1-bit echoes as 0 or 255.
    pub fn to_spoke(&self, time: UtcTime) -> Spoke {
        Spoke {
            time,
            spokes_per_rev: HD_SPOKES_PER_REV,
            angle_rel_bow: self.angle,
            heading_deg: None,
            range_m: self.range_m as f32,
            samples: self.samples.iter().map(|&s| s * 255).collect(),
        }
    }
}

/// Decodes a legacy HD spoke packet (type 0x02A3): its four spokes.
pub fn parse_hd_spokes(b: &[u8]) -> Result<Vec<HdSpoke>, GarminError> {
    expect_type(b, MSG_HD_SPOKE, "HD spoke packet", HD_HEADER_BYTES)?;
    let raw_angle = u16_at(b, 8);
    if raw_angle >= HD_SPOKES_PER_REV / 2 {
        return Err(GarminError::Angle {
            got: raw_angle,
            limit: HD_SPOKES_PER_REV / 2,
            offset: 8,
        });
    }
    let total = u16_at(b, 10) as usize;
    let available = b.len() - HD_HEADER_BYTES;
    if total > available {
        return Err(GarminError::SampleCount {
            declared: total,
            available,
            offset: 10,
        });
    }
    let per_spoke = total / HD_SPOKES_PER_PACKET;
    if per_spoke * 8 > HD_MAX_SAMPLES {
        return Err(GarminError::HdSpokeBytes {
            bytes: per_spoke,
            max: HD_MAX_SAMPLES / 8,
        });
    }
    let range_m = u32_at(b, 16).saturating_add(1);
    let data = &b[HD_HEADER_BYTES..];
    Ok((0..HD_SPOKES_PER_PACKET)
        .map(|i| HdSpoke {
            angle: ((raw_angle as usize * 2 + i) % HD_SPOKES_PER_REV as usize) as u16,
            range_m,
            samples: data[i * per_spoke..(i + 1) * per_spoke]
                .iter()
                .flat_map(|byte| (0..8).map(move |bit| (byte >> bit) & 1))
                .collect(),
        })
        .collect())
}

#[cfg(test)]
mod tests;
