//! Raymarine radars: Quantum and the analogue RD/E-series. Bytes in, spokes out; no I/O.
//!
//! # Brief overview
//! A Raymarine radar announces itself with **beacons** on 224.0.0.1:5800 (232.1.1.1:5800 for a
//! Quantum on WiFi) and sends its reports and spokes to one multicast group, where each message
//! starts with a u32le id. The spoke extent depends on the selected range, which only the status
//! report carries, so a [`RaymarineDecoder`] per group keeps the latest range and turns spoke
//! messages into [`RaymarineSpoke`]s. The message layouts are in [`quantum`] and [`rd`]; both were
//! verified on every message of a Quantum Q24D and an E-120 capture (`research/radar_protocols.md`
//! §4), with facts from mayara-server (MIT) where the bytes cannot show them.
//!
//! Beacons (u32le type at offset 0; addresses are u32le IPv4 + u16le port):
//!
//! | type | size | offset | field |
//! |---|---|---|---|
//! | 1 identity | 56 | 4 | u32le subtype: 0x66 Quantum, 0x01 RD; others (0x4D the Quantum's W3 WiFi bridge, 0x11 an MFD) are not radars |
//! | | | 8 | u32le link id |
//! | | | 20 | 32-byte model name, NUL padded ("QuantumRadar"; not text on the E-120) |
//! | 0 address | 36 | 4 | u32le link id |
//! | | | 8 | u32le subtype: 0x28 a Quantum's, 0x01 an RD's radar service |
//! | | | 20 | the group of reports and spokes (232.1.215.1:2574; 224.29.69.231:2566) |
//! | | | 28 | the command address |
//!
//! # Orientation: spokes are turned half a revolution
//! mayara adds half a revolution to every Quantum and RD azimuth ("rotate image 180 degrees to
//! get our 0 = up view"), and mayara is used on board with these radars. The captures carry no
//! heading or position, so they cannot settle it either way; Lookout follows the working
//! implementation rather than the unchecked raw value, so [`RaymarineSpoke::angle`] (relative to
//! the bow) is the raw azimuth + half the spokes of a revolution, and the raw azimuth is kept
//! in [`RaymarineSpoke::azimuth_raw`]. *Open question:* check against a capture with a heading.

pub mod quantum;
pub mod rd;

use crate::core::sensors::{Spoke, UtcTime};
use std::net::{Ipv4Addr, SocketAddrV4};
use thiserror::Error;

/// Port of the beacons.
pub const BEACON_PORT: u16 = 5800;
/// Identity beacon subtype of a Quantum.
pub const QUANTUM_SUBTYPE: u32 = 0x66;
/// Address beacon subtype of a Quantum's radar service.
pub const QUANTUM_ADDRESS_SUBTYPE: u32 = 0x28;
/// Identity and address beacon subtype of an RD.
pub const RD_SUBTYPE: u32 = 0x01;
/// The escape byte of run-length coded samples: `5C count value` is `count` copies of `value`.
pub const RUN_ESCAPE: u8 = 0x5c;
/// One thousandth of a nautical mile, in metres: the unit of the range tables.
pub const MILLI_NM_M: f32 = 1.852;

/// What is wrong with a Raymarine message; each names what was expected and where.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum RaymarineError {
    #[error("{what} of {len} bytes, expected at least {expected} (offset {len})")]
    TooShort { what: &'static str, len: usize, expected: usize },
    #[error("{what} is 0x{got:x}, expected 0x{expected:x} (offset {offset})")]
    Field {
        what: &'static str,
        got: u32,
        expected: u32,
        offset: usize,
    },
    #[error("data length {declared} but {available} bytes follow (offset {offset})")]
    DataLength { declared: usize, available: usize, offset: usize },
    #[error("{what} {got}, expected {expected} (offset {offset})")]
    Value {
        what: &'static str,
        got: u32,
        expected: &'static str,
        offset: usize,
    },
    #[error("frame says {declared} spokes, {parsed} read (offset 12)")]
    SpokeCount { declared: u32, parsed: u32 },
    #[error("spoke format words {words:?}, expected (1, 2, 1, 1, 500, 1) or (3, 2, 3, 1, 0, 1) (offset {offset})")]
    SpokeFormat { words: [u32; 6], offset: usize },
    #[error("range index {index} of a {table}-entry range table (offset {offset})")]
    RangeIndex { index: u8, table: usize, offset: usize },
    #[error("spokes before any status report: the range is unknown (offset 0)")]
    NoRange,
}

pub(crate) fn u16_at(b: &[u8], i: usize) -> u16 {
    u16::from_le_bytes([b[i], b[i + 1]])
}

pub(crate) fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]])
}

/// The message id at offset 0, when there are four bytes.
pub fn message_id(b: &[u8]) -> Option<u32> {
    (b.len() >= 4).then(|| u32_at(b, 0))
}

pub(crate) fn need(b: &[u8], what: &'static str, expected: usize) -> Result<(), RaymarineError> {
    if b.len() < expected {
        return Err(RaymarineError::TooShort { what, len: b.len(), expected });
    }
    Ok(())
}

/// Expands run-length coded bytes into `out` until it holds `limit` items, calling `put` once per
/// byte value (`put` may write one sample or two nibbles). A `5C` with fewer than two bytes after
/// it ends the data (a cut spoke, per the research's guards).
pub(crate) fn expand_runs(data: &[u8], limit: usize, out: &mut Vec<u8>, put: impl Fn(u8, &mut Vec<u8>)) {
    let mut i = 0;
    while i < data.len() && out.len() < limit {
        if data[i] != RUN_ESCAPE {
            put(data[i], out);
            i += 1;
            continue;
        }
        let (Some(&count), Some(&value)) = (data.get(i + 1), data.get(i + 2)) else {
            break;
        };
        for _ in 0..count {
            if out.len() >= limit {
                break;
            }
            put(value, out);
        }
        i += 3;
    }
    out.resize(limit, 0);
}

/// A Raymarine radar model, from beacons, info reports or the spokes alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RaymarineModel {
    /// A Quantum whose part number is not known.
    Quantum,
    Q24,
    Q24C,
    Q24D,
    Cyclone,
    CyclonePro,
    /// Another Quantum part number ("E70…").
    QuantumPart([u8; 6]),
    /// An RD/E-series analogue radar, no info report seen.
    Rd,
    /// An RD whose info report has a numeric or empty model field: a cabled scanner digitised by
    /// an E-series Classic MFD (E-80 or E-120; the bytes do not say which).
    RdViaMfd,
    /// An RD whose info report names its E-number.
    RdPart([u8; 6]),
}

impl RaymarineModel {
    /// The Quantum of an info report's part number (mayara's table).
    pub fn from_quantum_part(part: [u8; 6]) -> Self {
        match &part {
            b"E70210" => Self::Q24,
            b"E70344" => Self::Q24C,
            b"E70498" => Self::Q24D,
            b"E70620" => Self::Cyclone,
            b"E70621" => Self::CyclonePro,
            _ => Self::QuantumPart(part),
        }
    }

    /// True when the model names one radar rather than a family.
    pub fn is_specific(&self) -> bool {
        !matches!(self, Self::Quantum | Self::Rd)
    }

    pub fn name(&self) -> String {
        let text = |p: &[u8; 6]| String::from_utf8_lossy(p).into_owned();
        match self {
            Self::Quantum => "Quantum".into(),
            Self::Q24 => "Quantum Q24".into(),
            Self::Q24C => "Quantum Q24C".into(),
            Self::Q24D => "Quantum Q24D".into(),
            Self::Cyclone => "Cyclone".into(),
            Self::CyclonePro => "Cyclone Pro".into(),
            Self::QuantumPart(p) => format!("Quantum {}", text(p)),
            Self::Rd => "RD".into(),
            Self::RdViaMfd => "RD (via E-series MFD)".into(),
            Self::RdPart(p) => format!("RD {}", text(p)),
        }
    }
}

/// A decoded beacon.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Beacon {
    Identity {
        subtype: u32,
        link_id: u32,
        name: String,
    },
    Address {
        subtype: u32,
        link_id: u32,
        data: SocketAddrV4,
        command: SocketAddrV4,
    },
    /// Other types and sizes (the 70-byte type 2, the 28/37/40-byte address variants).
    Other {
        kind: u32,
        len: usize,
    },
}

impl Beacon {
    /// The radar an identity beacon names; `None` for the W3 bridge, an MFD and the rest.
    pub fn radar_model(&self) -> Option<RaymarineModel> {
        match self {
            Beacon::Identity { subtype: QUANTUM_SUBTYPE, .. } => Some(RaymarineModel::Quantum),
            Beacon::Identity { subtype: RD_SUBTYPE, .. } => Some(RaymarineModel::Rd),
            _ => None,
        }
    }

    /// The radar and the group of its reports and spokes that an address beacon names.
    pub fn radar_group(&self) -> Option<(RaymarineModel, SocketAddrV4)> {
        match self {
            Beacon::Address {
                subtype: QUANTUM_ADDRESS_SUBTYPE,
                data,
                ..
            } => Some((RaymarineModel::Quantum, *data)),
            Beacon::Address { subtype: RD_SUBTYPE, data, .. } => Some((RaymarineModel::Rd, *data)),
            _ => None,
        }
    }
}

fn address_at(b: &[u8], i: usize) -> SocketAddrV4 {
    SocketAddrV4::new(Ipv4Addr::from(u32_at(b, i)), u16_at(b, i + 4))
}

/// Decodes a beacon of 224.0.0.1:5800.
pub fn parse_beacon(b: &[u8]) -> Result<Beacon, RaymarineError> {
    need(b, "beacon", 12)?;
    Ok(match (u32_at(b, 0), b.len()) {
        (1, 56) => Beacon::Identity {
            subtype: u32_at(b, 4),
            link_id: u32_at(b, 8),
            name: b[20..52].iter().take_while(|&&c| c != 0).map(|&c| c as char).collect(),
        },
        (0, 36) => Beacon::Address {
            subtype: u32_at(b, 8),
            link_id: u32_at(b, 4),
            data: address_at(b, 20),
            command: address_at(b, 28),
        },
        (kind, len) => Beacon::Other { kind, len },
    })
}

/// One spoke of either radar.
#[derive(Debug, Clone, PartialEq)]
pub struct RaymarineSpoke {
    /// The azimuth as sent.
    pub azimuth_raw: u16,
    /// Azimuth relative to the bow: the raw one turned half a revolution (module doc).
    pub angle: u16,
    pub spokes_per_rev: u16,
    /// Distance of the last sample, metres.
    pub range_m: f32,
    /// 4 (RD) or 8 (Quantum, RD HD).
    pub sample_bits: u8,
    pub samples: Vec<u8>,
}

impl RaymarineSpoke {
    fn new(azimuth_raw: u16, spokes_per_rev: u16, range_m: f32, sample_bits: u8, samples: Vec<u8>) -> Self {
        // half a revolution: see "Orientation" in the module doc
        let turn = spokes_per_rev as u32 / 2;
        Self {
            azimuth_raw,
            angle: ((azimuth_raw as u32 + turn) % spokes_per_rev.max(1) as u32) as u16,
            spokes_per_rev,
            range_m,
            sample_bits,
            samples,
        }
    }

    /// The engine's spoke, received at `time`: 4-bit echoes scaled to 0…255, no heading.
    pub fn to_spoke(&self, time: UtcTime) -> Spoke {
        let scale = if self.sample_bits == 4 { 17 } else { 1 };
        Spoke {
            time,
            spokes_per_rev: self.spokes_per_rev,
            angle_rel_bow: self.angle,
            heading_deg: None,
            range_m: self.range_m,
            samples: self.samples.iter().map(|&v| v * scale).collect(),
        }
    }
}

/// What a message of the radar's group was.
#[derive(Debug, Clone, PartialEq)]
pub enum RaymarineMessage {
    /// A spoke message: its spokes, and what stopped the rest of the frame being read.
    Spokes { spokes: Vec<RaymarineSpoke>, errors: Vec<RaymarineError> },
    /// A status report: transmitting or not, and the selected range.
    Status { transmitting: bool, selected_range_m: f32 },
    /// An info report naming the radar.
    Identity(RaymarineModel),
    /// Any other id.
    Other(u32),
}

/// The messages of one radar group in arrival order: keeps the selected range of the latest
/// status report so that spokes get their extent. Still no I/O.
#[derive(Debug, Clone, Default)]
pub struct RaymarineDecoder {
    selected_range_m: Option<f32>,
}

impl RaymarineDecoder {
    pub fn new() -> Self {
        Self::default()
    }

    /// The selected range of the latest status report.
    pub fn selected_range_m(&self) -> Option<f32> {
        self.selected_range_m
    }

    /// Decodes one message; a status report updates the range later spokes use.
    pub fn message(&mut self, b: &[u8]) -> Result<RaymarineMessage, RaymarineError> {
        need(b, "message", 4)?;
        let id = u32_at(b, 0);
        let status = match id {
            quantum::SPOKE_ID => return quantum::parse_spoke(b, self.selected_range_m),
            rd::SPOKE_ID => return rd::parse_frame(b, self.selected_range_m),
            quantum::INFO_ID => return quantum::parse_info(b).map(RaymarineMessage::Identity),
            rd::INFO_ID => return rd::parse_info(b).map(RaymarineMessage::Identity),
            quantum::STATUS_ID => quantum::parse_status(b)?,
            rd::STATUS_ID | rd::HD_STATUS_ID => rd::parse_status(b)?,
            other => return Ok(RaymarineMessage::Other(other)),
        };
        self.selected_range_m = Some(status.selected_range_m);
        Ok(RaymarineMessage::Status {
            transmitting: status.transmitting,
            selected_range_m: status.selected_range_m,
        })
    }
}

/// A status report's transmit state and range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Status {
    pub transmitting: bool,
    pub selected_range_m: f32,
}

/// Entry `index` of a u32le range table of `n` entries at `at` (1/1000 nm), in metres; a zero
/// entry is an error, as spokes need an extent.
pub(crate) fn table_range_m(b: &[u8], at: usize, n: usize, index: u8, index_offset: usize) -> Result<f32, RaymarineError> {
    if index as usize >= n {
        return Err(RaymarineError::RangeIndex {
            index,
            table: n,
            offset: index_offset,
        });
    }
    let entry_at = at + 4 * index as usize;
    match u32_at(b, entry_at) {
        0 => Err(RaymarineError::Value {
            what: "selected range table entry",
            got: 0,
            expected: "above 0",
            offset: entry_at,
        }),
        milli_nm => Ok(milli_nm as f32 * MILLI_NM_M),
    }
}

#[cfg(test)]
mod tests;
