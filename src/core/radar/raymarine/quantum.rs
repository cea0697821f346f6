//! Raymarine Quantum messages (on 232.1.215.1:2574 in the capture). No I/O.
//!
//! **Spoke** 0x280003, one per datagram (verified on all 2 837 of the Q24D capture):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | u32le id 0x00280003 |
//! | 4 | 2 | u16le sequence, +1 a message |
//! | 6 | 2 | 0x0101 |
//! | 8 | 2 | u16le scan_len: samples after decoding (231) |
//! | 10 | 2 | u16le spokes per revolution (250) |
//! | 12 | 2 | 8 |
//! | 14 | 2 | u16le returns_per_range: the sample at the selected range (103) |
//! | 16 | 2 | u16le azimuth, 0 … spokes per revolution − 1 |
//! | 18 | 2 | u16le data_len; 20 + data_len is the datagram's length |
//! | 20 | data_len | 8-bit samples, run-length coded: `5C count value` is `count` × `value`, any other byte one sample |
//!
//! The decoded spoke is cut or padded to scan_len. How a literal 0x5C sample is escaped is never
//! shown by the capture. The extent (mayara) is `selected range × scan_len / returns_per_range`:
//! 3 704 m × 231 / 103 = 8 307 m in the capture.
//!
//! **Status** 0x280002 (260 bytes; mayara `StatusReport`):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 4 | 1 | status: 0 standby, 1 transmit (2 preparing, 3 off, 4 transmit with no display, 0x0A self-test fault) |
//! | 20 | 1 | range index into the table |
//! | 21 | 1 | mode: 0 harbour |
//! | 148 | 80 | 20 × u32le range table, 1/1000 nm |
//!
//! **Info** 0x280001 (68 bytes): ASCII part number at 4–9 ("E70498"), serial at 10–16.

use super::{RaymarineError, RaymarineMessage, RaymarineModel, RaymarineSpoke, Status, expand_runs, need, table_range_m, u16_at};

/// Id of a spoke message.
pub const SPOKE_ID: u32 = 0x0028_0003;
/// Id of the status report.
pub const STATUS_ID: u32 = 0x0028_0002;
/// Id of the info report.
pub const INFO_ID: u32 = 0x0028_0001;
/// Bytes of a spoke message's header.
pub const SPOKE_HEADER_BYTES: usize = 20;
/// Entries of the status report's range table.
pub const RANGE_TABLE_ENTRIES: usize = 20;

const STATUS_RANGE_INDEX: usize = 20;
const STATUS_TABLE: usize = 148;
/// Status values that mean the radar transmits (1, and 4 "transmitting, no display").
const TRANSMITTING: [u8; 2] = [1, 4];

fn value(what: &'static str, got: u16, expected: &'static str, offset: usize) -> RaymarineError {
    RaymarineError::Value {
        what,
        got: got as u32,
        expected,
        offset,
    }
}

/// Decodes a spoke message; its extent needs the selected range of a status report.
pub fn parse_spoke(b: &[u8], selected_range_m: Option<f32>) -> Result<RaymarineMessage, RaymarineError> {
    need(b, "Quantum spoke", SPOKE_HEADER_BYTES)?;
    let scan_len = u16_at(b, 8);
    let per_rev = u16_at(b, 10);
    let returns_per_range = u16_at(b, 14);
    let azimuth = u16_at(b, 16);
    let data_len = u16_at(b, 18) as usize;
    if scan_len == 0 {
        return Err(value("scan length", 0, "some samples", 8));
    }
    if per_rev == 0 {
        return Err(value("spokes per revolution", 0, "above 0", 10));
    }
    if returns_per_range == 0 {
        return Err(value("returns per range", 0, "above 0", 14));
    }
    if azimuth >= per_rev {
        return Err(value("azimuth", azimuth, "below the spokes per revolution", 16));
    }
    let available = b.len() - SPOKE_HEADER_BYTES;
    if data_len > available {
        return Err(RaymarineError::DataLength {
            declared: data_len,
            available,
            offset: 18,
        });
    }
    let range_m = selected_range_m.ok_or(RaymarineError::NoRange)?;
    let mut samples = Vec::with_capacity(scan_len as usize);
    let data = &b[SPOKE_HEADER_BYTES..SPOKE_HEADER_BYTES + data_len];
    expand_runs(data, scan_len as usize, &mut samples, |v, out| out.push(v));
    let extent_m = range_m * scan_len as f32 / returns_per_range as f32;
    Ok(RaymarineMessage::Spokes {
        spokes: vec![RaymarineSpoke::new(azimuth, per_rev, extent_m, 8, samples)],
        errors: Vec::new(),
    })
}

/// Decodes the status report: transmit state and selected range.
pub(crate) fn parse_status(b: &[u8]) -> Result<Status, RaymarineError> {
    need(b, "Quantum status report", STATUS_TABLE + 4 * RANGE_TABLE_ENTRIES)?;
    let index = b[STATUS_RANGE_INDEX];
    Ok(Status {
        transmitting: TRANSMITTING.contains(&b[4]),
        selected_range_m: table_range_m(b, STATUS_TABLE, RANGE_TABLE_ENTRIES, index, STATUS_RANGE_INDEX)?,
    })
}

/// Decodes the info report: the Quantum its part number names.
pub(crate) fn parse_info(b: &[u8]) -> Result<RaymarineModel, RaymarineError> {
    need(b, "Quantum info report", 10)?;
    let mut part = [0u8; 6];
    part.copy_from_slice(&b[4..10]);
    if !part.iter().all(u8::is_ascii_alphanumeric) {
        return Err(RaymarineError::Value {
            what: "part number byte",
            got: part.iter().copied().find(|c| !c.is_ascii_alphanumeric()).unwrap_or(0) as u32,
            expected: "ASCII letters and digits",
            offset: 4,
        });
    }
    Ok(RaymarineModel::from_quantum_part(part))
}
