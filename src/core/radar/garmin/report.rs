//! Garmin reports and the CDM heartbeat: which radar it is and what it is doing. No I/O.
//!
//! **Reports** go to 239.254.2.0:50100, one setting per datagram (verified on the xHD capture,
//! `research/radar_protocols.md` §3.2). The length field gives the width of a scalar value:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | u32le report type |
//! | 4 | 4 | u32le payload length: 1, 2 or 4 for a scalar (u8, u16le, u32le); 48 and 72 are structures |
//! | 8 | n | payload |
//!
//! The ones read here: 0x0919 transmit (1 transmit, 0 standby); 0x0992 scanner state (see
//! [`ScannerState`]); 0x091e / 0x091f the selected range A / B in metres. mayara's older notes
//! say every value is 4 bytes wide; the capture has all three widths.
//!
//! The **CDM heartbeat**, type 0x038e, goes to 239.254.2.2:50050 every 5 s from every Garmin
//! device (mayara `discovery.rs`, checked against the capture):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | u32le type, 0x038e |
//! | 4 | 4 | u32le payload length (26 on the xHD) |
//! | 8 | 1 | version, 2 |
//! | 10 | 2 | u16le product id, see [`GarminModel::from_product_id`] |
//! | 12 | 1 | simulator mode |
//! | 13 | 1 | product subtype |
//! | 14 | 1 | device class ("syc group"): 2 a radar, 6 a display |
//! | 16 | 1 | number of services n |
//! | 20 | 4·n | service ids, then the u32le unique id |
//!
//! The MFD sends heartbeats too (class 6, product 0x0683 in the capture); only class 2 names a
//! radar.

use super::{GarminError, PACKET_HEADER_BYTES, u16_at, u32_at};

/// Port of the CDM heartbeat.
pub const HEARTBEAT_PORT: u16 = 50050;
/// Type of the CDM heartbeat.
pub const MSG_HEARTBEAT: u32 = 0x038e;
/// Report: transmit (1) or standby (0).
pub const MSG_TRANSMIT: u32 = 0x0919;
/// Report: scanner state.
pub const MSG_SCANNER_STATE: u32 = 0x0992;
/// Report: selected range A, metres.
pub const MSG_RANGE_A: u32 = 0x091e;
/// Report: selected range B, metres.
pub const MSG_RANGE_B: u32 = 0x091f;
/// Device class of a radar in the heartbeat.
pub const RADAR_DEVICE_CLASS: u8 = 2;

const HEARTBEAT_PREFIX_BYTES: usize = PACKET_HEADER_BYTES + 12;

/// A Garmin radar model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum GarminModel {
    /// Enhanced-protocol spokes, no heartbeat: an xHD, xHD2 or Fantom.
    Enhanced,
    /// Legacy HD spokes, no heartbeat.
    Hd,
    Gmr18,
    Gmr18Hd,
    Gmr24Hd,
    GmrLegacy,
    Xhd,
    Fantom,
    /// A product id not in the table.
    Product(u16),
}

impl GarminModel {
    /// The model of a heartbeat's product id (mayara's table; 0x0f2c from its Fantom recordings).
    pub fn from_product_id(id: u16) -> Self {
        match id {
            0x010f => Self::Gmr18,
            0x0195 => Self::Gmr24Hd,
            0x01fd => Self::Gmr18Hd,
            0x021d | 0x0263 => Self::GmrLegacy,
            0x06d0 => Self::Xhd,
            0x0f2c => Self::Fantom,
            id => Self::Product(id),
        }
    }

    /// True when the model names one radar rather than a protocol.
    pub fn is_specific(&self) -> bool {
        !matches!(self, Self::Enhanced | Self::Hd)
    }

    pub fn name(&self) -> String {
        match self {
            Self::Enhanced => "(xHD/Fantom protocol)".into(),
            Self::Hd => "HD".into(),
            Self::Gmr18 => "GMR 18".into(),
            Self::Gmr18Hd => "GMR 18 HD".into(),
            Self::Gmr24Hd => "GMR 24 HD".into(),
            Self::GmrLegacy => "GMR (legacy)".into(),
            Self::Xhd => "xHD".into(),
            Self::Fantom => "Fantom".into(),
            Self::Product(id) => format!("product 0x{id:04x}"),
        }
    }
}

/// Report 0x0992 (mayara's STATE_* constants; 3, 10, 4, 5, 6, 7 seen in that order in the capture).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScannerState {
    WarmingUp,
    Standby,
    SpinningUp,
    Transmit,
    Stopping,
    SpinningDown,
    Starting,
    Other(u32),
}

impl ScannerState {
    pub fn from_value(v: u32) -> Self {
        match v {
            2 => Self::WarmingUp,
            3 => Self::Standby,
            4 => Self::SpinningUp,
            5 => Self::Transmit,
            6 => Self::Stopping,
            7 => Self::SpinningDown,
            10 => Self::Starting,
            v => Self::Other(v),
        }
    }
}

/// A decoded report.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GarminReport {
    Transmit(bool),
    ScannerState(ScannerState),
    RangeAM(u32),
    RangeBM(u32),
    /// Another scalar report: its type and value.
    Scalar {
        kind: u32,
        value: u32,
    },
    /// A structure (48 or 72 bytes in the capture): its type and length.
    Structure {
        kind: u32,
        len: usize,
    },
}

/// Decodes a report: its type, and its value when the length says it is a scalar.
pub fn parse_report(b: &[u8]) -> Result<GarminReport, GarminError> {
    if b.len() < PACKET_HEADER_BYTES {
        return Err(GarminError::TooShort {
            what: "report",
            len: b.len(),
            expected: PACKET_HEADER_BYTES,
        });
    }
    let (kind, declared) = (u32_at(b, 0), u32_at(b, 4));
    let available = b.len() - PACKET_HEADER_BYTES;
    if declared as usize > available {
        return Err(GarminError::ReportLength { kind, declared, available });
    }
    let value = match declared {
        1 => b[8] as u32,
        2 => u16_at(b, 8) as u32,
        4 => u32_at(b, 8),
        len if len > 4 => return Ok(GarminReport::Structure { kind, len: len as usize }),
        width => return Err(GarminError::ValueWidth { width }),
    };
    Ok(match kind {
        MSG_TRANSMIT => GarminReport::Transmit(value == 1),
        MSG_SCANNER_STATE => GarminReport::ScannerState(ScannerState::from_value(value)),
        MSG_RANGE_A => GarminReport::RangeAM(value),
        MSG_RANGE_B => GarminReport::RangeBM(value),
        kind => GarminReport::Scalar { kind, value },
    })
}

/// A decoded CDM heartbeat.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Heartbeat {
    pub product_id: u16,
    pub device_class: u8,
    /// The per-device id after the service list, when the packet holds it.
    pub unique_id: Option<u32>,
}

impl Heartbeat {
    /// The radar this heartbeat names; `None` for a display or other device.
    pub fn radar_model(&self) -> Option<GarminModel> {
        (self.device_class == RADAR_DEVICE_CLASS).then(|| GarminModel::from_product_id(self.product_id))
    }
}

/// Decodes a CDM heartbeat (type 0x038e).
pub fn parse_heartbeat(b: &[u8]) -> Result<Heartbeat, GarminError> {
    super::expect_type(b, MSG_HEARTBEAT, "CDM heartbeat", HEARTBEAT_PREFIX_BYTES)?;
    if b[8] != 2 {
        return Err(GarminError::HeartbeatVersion { got: b[8] });
    }
    let at = HEARTBEAT_PREFIX_BYTES + 4 * b[16] as usize;
    Ok(Heartbeat {
        product_id: u16_at(b, 10),
        device_class: b[14],
        unique_id: (b.len() >= at + 4).then(|| u32_at(b, at)),
    })
}
