//! Raymarine RD / E-series analogue radar messages (224.29.69.231:2566 from an E-120). No I/O.
//!
//! **Spoke frame** 0x010003, 1–n spokes (verified on all 2 789 frames of the E-120 capture; the
//! walk below consumes each datagram exactly). Frame header, 8 × u32le:
//!
//! | offset | field |
//! |---|---|
//! | 0 | 0x00010003 |
//! | 4 | 0 |
//! | 8 | 0x1C |
//! | 12 | n spokes in the frame (1–6 seen; at most [`MAX_SPOKES_PER_FRAME`]) |
//! | 16 | 0xFFFFFFFF |
//! | 20 | 0 |
//! | 24 | 1 |
//! | 28 | 0xFFFFFFFF (an RD418HD puts the first block's length here) |
//!
//! Then per spoke, walked by the blocks' own lengths:
//!
//! | block | offset | field |
//! |---|---|---|
//! | 1 (40 bytes) | 0, 4 | u32le 1, 0x28 |
//! | | 8 | u32le azimuth, 0…2047 ([`SPOKES_PER_REV`]) |
//! | | 12–36 | format words 3–9: (1, 2, 1, 1, 0x1F4, ·, 1) a 512-sample 4-bit spoke; (3, 2, 3, 1, 0, ·, 1) a 1024-sample 8-bit HD spoke (mayara) |
//! | 2 (optional) | 0, 4 | u32le 2, block length (28 on an RD418D; mayara), skipped |
//! | data | 0 | u32le 3, or 0x80000003 on the frame's last spoke |
//! | | 4 | u32le block length: 12 + data_len rounded up to 4 |
//! | | 8 | u32le data_len |
//! | | 12 | run-length coded bytes: `5C count value` is `count` × `value`; each byte holds two 4-bit samples, low nibble first |
//!
//! A spoke is cut or padded to 512 (D) or 1024 (HD) samples. The extent is **twice the selected
//! range** (mayara PR #495: the MFD draws only the inner half): 2 × 463 m over 512 samples in
//! the capture. Its echoes fit that loosely; the factor is not proven.
//!
//! **Status** 0x010001 (245 bytes; mayara `StatusReport`): 11 × u32le range table in 1/1000 nm
//! at 4–47, status at 180 (0 standby, 1 transmit, 2 warming up), range index at 193. The HD
//! variant 0x018801 has the status at 124 and the index at 296 (mayara, unverified).
//!
//! **Info** 0x010006 (40 bytes): ASCII serial at 4–10, model field at 20 (NUL-terminated). A
//! numeric or empty field means a cabled scanner digitised by an E-series Classic MFD.

use super::{RaymarineError, RaymarineMessage, RaymarineModel, RaymarineSpoke, Status, expand_runs, need, table_range_m, u32_at};

/// Id of a spoke frame.
pub const SPOKE_ID: u32 = 0x0001_0003;
/// Id of the status report.
pub const STATUS_ID: u32 = 0x0001_0001;
/// Id of the HD radar's status report.
pub const HD_STATUS_ID: u32 = 0x0001_8801;
/// Id of the info report.
pub const INFO_ID: u32 = 0x0001_0006;
/// Spokes in a revolution.
pub const SPOKES_PER_REV: u16 = 2048;
/// Samples of a D spoke (4 bits each) and of an HD spoke (8 bits each).
pub const D_SAMPLES: usize = 512;
pub const HD_SAMPLES: usize = 1024;
/// The most spokes a frame may declare (mayara's limit).
pub const MAX_SPOKES_PER_FRAME: u32 = 360;
/// The last sample lies at this multiple of the selected range.
pub const RANGE_FACTOR: f32 = 2.0;
/// Entries of the status report's range table.
pub const RANGE_TABLE_ENTRIES: usize = 11;

const FRAME_HEADER_BYTES: usize = 32;
const BLOCK1_BYTES: usize = 40;
const DATA_HEADER_BYTES: usize = 12;
const D_FORMAT: [u32; 6] = [1, 2, 1, 1, 0x1f4, 1];
const HD_FORMAT: [u32; 6] = [3, 2, 3, 1, 0, 1];

fn expect_word(b: &[u8], offset: usize, expected: u32, what: &'static str) -> Result<(), RaymarineError> {
    let got = u32_at(b, offset);
    if got != expected {
        return Err(RaymarineError::Field { what, got, expected, offset });
    }
    Ok(())
}

/// Decodes a spoke frame: every spoke up to the first block that cannot be read.
pub fn parse_frame(b: &[u8], selected_range_m: Option<f32>) -> Result<RaymarineMessage, RaymarineError> {
    need(b, "RD spoke frame", FRAME_HEADER_BYTES)?;
    expect_word(b, 0, SPOKE_ID, "frame id")?;
    expect_word(b, 8, 0x1c, "frame header word 2")?;
    expect_word(b, 24, 1, "frame header word 6")?;
    let declared = u32_at(b, 12);
    if declared == 0 || declared > MAX_SPOKES_PER_FRAME {
        return Err(RaymarineError::Value {
            what: "spoke count",
            got: declared,
            expected: "1 to 360",
            offset: 12,
        });
    }
    let extent_m = selected_range_m.ok_or(RaymarineError::NoRange)? * RANGE_FACTOR;
    let (mut spokes, mut errors) = (Vec::new(), Vec::new());
    let mut at = FRAME_HEADER_BYTES;
    while at < b.len() {
        match parse_spoke(b, at, extent_m) {
            Ok((spoke, next)) => {
                spokes.push(spoke);
                at = next;
            }
            Err(e) => {
                errors.push(e);
                break;
            }
        }
    }
    if errors.is_empty() && spokes.len() as u32 != declared {
        errors.push(RaymarineError::SpokeCount {
            declared,
            parsed: spokes.len() as u32,
        });
    }
    Ok(RaymarineMessage::Spokes { spokes, errors })
}

/// The spoke whose block 1 starts at `at`, and where the next one starts.
fn parse_spoke(b: &[u8], at: usize, extent_m: f32) -> Result<(RaymarineSpoke, usize), RaymarineError> {
    let block = b.get(at..at + BLOCK1_BYTES).ok_or(RaymarineError::TooShort {
        what: "RD spoke frame",
        len: b.len(),
        expected: at + BLOCK1_BYTES,
    })?;
    expect_word(b, at, 1, "spoke block 1 type")?;
    expect_word(b, at + 4, 0x28, "spoke block 1 length")?;
    let azimuth = u32_at(block, 8);
    if azimuth >= SPOKES_PER_REV as u32 {
        return Err(RaymarineError::Value {
            what: "azimuth",
            got: azimuth,
            expected: "below 2048",
            offset: at + 8,
        });
    }
    let w = |k: usize| u32_at(block, 4 * k);
    let words = [w(3), w(4), w(5), w(6), w(7), w(9)];
    let hd = match words {
        D_FORMAT => false,
        HD_FORMAT => true,
        _ => return Err(RaymarineError::SpokeFormat { words, offset: at + 12 }),
    };
    let mut at = at + BLOCK1_BYTES;
    if b.len() >= at + 8 && u32_at(b, at) == 2 {
        let len = u32_at(b, at + 4) as usize;
        if len < 8 || at + len > b.len() {
            return Err(RaymarineError::DataLength {
                declared: len,
                available: b.len() - at,
                offset: at + 4,
            });
        }
        at += len;
    }
    let (data, next) = data_block(b, at)?;
    let mut samples = Vec::with_capacity(HD_SAMPLES);
    if hd {
        expand_runs(data, HD_SAMPLES, &mut samples, |v, out| out.push(v));
    } else {
        expand_runs(data, D_SAMPLES, &mut samples, |v, out| out.extend([v & 0x0f, v >> 4]));
    }
    let bits = if hd { 8 } else { 4 };
    Ok((RaymarineSpoke::new(azimuth as u16, SPOKES_PER_REV, extent_m, bits, samples), next))
}

/// The coded bytes of the data block at `at`, and where the block ends.
fn data_block(b: &[u8], at: usize) -> Result<(&[u8], usize), RaymarineError> {
    need(b, "RD spoke frame", at + DATA_HEADER_BYTES)?;
    let kind = u32_at(b, at);
    if kind & 0x7fff_ffff != 3 {
        return Err(RaymarineError::Field {
            what: "spoke data block type",
            got: kind,
            expected: 3,
            offset: at,
        });
    }
    let (len, data_len) = (u32_at(b, at + 4) as usize, u32_at(b, at + 8) as usize);
    if len < DATA_HEADER_BYTES + data_len {
        return Err(RaymarineError::Value {
            what: "data block length",
            got: len as u32,
            expected: "at least 12 + its data length",
            offset: at + 4,
        });
    }
    let start = at + DATA_HEADER_BYTES;
    let available = b.len() - start;
    if data_len > available {
        return Err(RaymarineError::DataLength {
            declared: data_len,
            available,
            offset: at + 8,
        });
    }
    // the padding after the last block may be missing: the next block starts at most at the end
    Ok((&b[start..start + data_len], (at + len).min(b.len())))
}

/// Decodes a status report (0x010001, or the HD radar's 0x018801).
pub(crate) fn parse_status(b: &[u8]) -> Result<Status, RaymarineError> {
    need(b, "RD status report", 4)?;
    let hd = u32_at(b, 0) == HD_STATUS_ID;
    let (status_at, index_at) = if hd { (124, 296) } else { (180, 193) };
    need(b, "RD status report", index_at + 1)?;
    Ok(Status {
        transmitting: b[status_at] == 1,
        selected_range_m: table_range_m(b, 4, RANGE_TABLE_ENTRIES, b[index_at], index_at)?,
    })
}

/// Decodes the info report: the RD its model field names.
pub(crate) fn parse_info(b: &[u8]) -> Result<RaymarineModel, RaymarineError> {
    need(b, "RD info report", 20)?;
    let field: Vec<u8> = b[20..].iter().copied().take_while(|&c| c != 0).collect();
    Ok(match field.get(..6) {
        _ if field.iter().all(u8::is_ascii_digit) => RaymarineModel::RdViaMfd,
        Some(part) if part[0] == b'E' && part[1..].iter().all(u8::is_ascii_digit) => {
            let mut p = [0u8; 6];
            p.copy_from_slice(part);
            RaymarineModel::RdPart(p)
        }
        _ => RaymarineModel::Rd,
    })
}
