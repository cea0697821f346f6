//! The nearby-ships message: own position in full and a list of K-bit relative codes.
//!
//! Bit-exact, most significant bit first (as AIS). Layout:
//!
//! | field | bits | meaning |
//! |---|---|---|
//! | version | 3 | [`VERSION`] |
//! | profile | 1 | 0: parameters follow; 1: the default profile (Dmax 1000 m, M = N = 8, α = [`DEFAULT_ALPHA`]) |
//! | M, N | 4 + 4 | range and bearing bits (profile 0 only) |
//! | Dmax | 16 | metres (profile 0 only) |
//! | α − 1 | 16 | units of 2⁻¹⁶ (profile 0 only) |
//! | own latitude | 27 | 1/10 000 minute, two's complement (AIS message 1's encoding) |
//! | own longitude | 28 | 1/10 000 minute, two's complement |
//! | count | 6 | targets that follow (0 … 63) |
//! | targets | count × K | distance index (M bits) then bearing index (N bits) |
//!
//! α travels quantised, so sender and receiver build the same table: [`wire_format`] gives
//! the format both must use.

use super::{RelPosError, RelPosFormat};
use crate::core::geo::LatLon;
use thiserror::Error;

pub const VERSION: u32 = 1;
/// α of the default profile: the best α for the real Solent AIS ranges within 1000 m, 1.01418
/// (docs/relpos_study.md), as the 16-bit field carries it.
pub const DEFAULT_ALPHA: f64 = 1.0 + 929.0 / 65536.0;
pub const DEFAULT_DMAX_M: f64 = 1000.0;
pub const MAX_TARGETS: usize = 63;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum MessageError {
    #[error("message ends at bit {have}, but field '{field}' needs bits up to {need}")]
    Truncated { field: &'static str, need: usize, have: usize },
    #[error("unknown message version {0} (this decoder reads version {VERSION})")]
    Version(u32),
    #[error("bad parameters in the message: {0}")]
    Parameters(#[from] RelPosError),
    #[error("own position {0:?} is not a valid position")]
    Position(LatLon),
    #[error("{0} targets do not fit (at most {MAX_TARGETS})")]
    TooMany(usize),
}

/// A bit string, most significant bit first.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Bits {
    pub bytes: Vec<u8>,
    pub len: usize,
}

impl Bits {
    pub fn push(&mut self, value: u64, width: u32) {
        for k in (0..width).rev() {
            if self.len % 8 == 0 {
                self.bytes.push(0);
            }
            if (value >> k) & 1 == 1 {
                let i = self.len / 8;
                self.bytes[i] |= 0x80 >> (self.len % 8);
            }
            self.len += 1;
        }
    }
}

struct Reader<'a> {
    bits: &'a Bits,
    pos: usize,
}

impl Reader<'_> {
    fn take(&mut self, width: u32, field: &'static str) -> Result<u64, MessageError> {
        let need = self.pos + width as usize;
        if need > self.bits.len {
            return Err(MessageError::Truncated {
                field,
                need,
                have: self.bits.len,
            });
        }
        let mut v = 0u64;
        for _ in 0..width {
            let bit = (self.bits.bytes[self.pos / 8] >> (7 - self.pos % 8)) & 1;
            v = (v << 1) | bit as u64;
            self.pos += 1;
        }
        Ok(v)
    }
}

/// The format a receiver will reconstruct: α rounded to its 16-bit field.
pub fn wire_format(f: &RelPosFormat) -> Result<RelPosFormat, RelPosError> {
    let q = ((f.alpha - 1.0) * 65536.0).round().clamp(1.0, 65535.0);
    RelPosFormat::new(f.dmax_m.round().clamp(1.0, 65535.0), f.range_bits, f.bearing_bits, 1.0 + q / 65536.0)
}

/// The default profile's format.
pub fn default_format() -> RelPosFormat {
    RelPosFormat::new(DEFAULT_DMAX_M, 8, 8, DEFAULT_ALPHA).expect("the default profile is valid")
}

/// Where a receiver of the nearby-ships message (the default profile) puts a target: the
/// decoded range and bearing from own ship and the quantisation cell around them, so the
/// display can show the format's trade-off against the tracked position.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ReceivedCell {
    pub range_m: f64,
    pub bearing_deg: f64,
    /// The cell: the ranges halfway to the neighbouring levels, and ± half a bearing step.
    pub range_lo_m: f64,
    pub range_hi_m: f64,
    pub bearing_half_width_deg: f64,
}

/// The cell a target `rel` from own ship is received in; `None` beyond Dmax.
pub fn received_cell(rel: crate::core::geo::EastNorth) -> Option<ReceivedCell> {
    static FORMAT: std::sync::OnceLock<RelPosFormat> = std::sync::OnceLock::new();
    let f = FORMAT.get_or_init(default_format);
    let code = f.encode(rel.norm_m(), rel.bearing_deg())?;
    let (r, b) = f.decode(code);
    let l = f.levels_m();
    let i = l.iter().position(|&a| a == r).unwrap_or(0);
    let lo = if i == 0 { 0.0 } else { 0.5 * (l[i - 1] + l[i]) };
    let hi = if i + 1 < l.len() { 0.5 * (l[i] + l[i + 1]) } else { l[i] };
    Some(ReceivedCell {
        range_m: r,
        bearing_deg: b,
        range_lo_m: lo,
        range_hi_m: hi,
        bearing_half_width_deg: 0.5 * f.quantiser().bearing_step_deg(),
    })
}

/// A decoded nearby-ships message.
#[derive(Debug, Clone, PartialEq)]
pub struct NearbyShips {
    pub format: RelPosFormat,
    /// Own position, rounded to 1/10 000 minute as sent.
    pub own: LatLon,
    pub codes: Vec<u32>,
}

fn is_default(f: &RelPosFormat) -> bool {
    let d = default_format();
    f.range_bits == d.range_bits && f.bearing_bits == d.bearing_bits && f.dmax_m == d.dmax_m && f.alpha == d.alpha
}

fn to_ais(deg: f64, bits: u32) -> u64 {
    let v = (deg * 600_000.0).round() as i64;
    (v as u64) & ((1u64 << bits) - 1)
}

fn from_ais(v: u64, bits: u32) -> f64 {
    let shift = 64 - bits;
    (((v << shift) as i64) >> shift) as f64 / 600_000.0
}

impl NearbyShips {
    /// Header length in bits for a format.
    pub fn header_bits(format: &RelPosFormat) -> usize {
        3 + 1 + if is_default(format) { 0 } else { 4 + 4 + 16 + 16 } + 27 + 28 + 6
    }

    pub fn encode(&self) -> Result<Bits, MessageError> {
        if !self.own.is_valid() {
            return Err(MessageError::Position(self.own));
        }
        if self.codes.len() > MAX_TARGETS {
            return Err(MessageError::TooMany(self.codes.len()));
        }
        let mut b = Bits::default();
        b.push(VERSION as u64, 3);
        let f = &self.format;
        if is_default(f) {
            b.push(1, 1);
        } else {
            b.push(0, 1);
            b.push(f.range_bits as u64, 4);
            b.push(f.bearing_bits as u64, 4);
            b.push(f.dmax_m.round() as u64, 16);
            b.push(((f.alpha - 1.0) * 65536.0).round() as u64, 16);
        }
        b.push(to_ais(self.own.lat_deg, 27), 27);
        b.push(to_ais(self.own.lon_deg, 28), 28);
        b.push(self.codes.len() as u64, 6);
        for &c in &self.codes {
            b.push(c as u64, f.total_bits());
        }
        Ok(b)
    }

    pub fn decode(bits: &Bits) -> Result<NearbyShips, MessageError> {
        let mut r = Reader { bits, pos: 0 };
        let v = r.take(3, "version")? as u32;
        if v != VERSION {
            return Err(MessageError::Version(v));
        }
        let format = if r.take(1, "profile")? == 1 {
            default_format()
        } else {
            let m = r.take(4, "range bits")? as u32;
            let n = r.take(4, "bearing bits")? as u32;
            let dmax = r.take(16, "Dmax")? as f64;
            let a = r.take(16, "alpha")? as f64;
            RelPosFormat::new(dmax, m, n, 1.0 + a / 65536.0)?
        };
        let lat = from_ais(r.take(27, "own latitude")?, 27);
        let lon = from_ais(r.take(28, "own longitude")?, 28);
        let own = LatLon::new(lat, lon);
        if !own.is_valid() {
            return Err(MessageError::Position(own));
        }
        let count = r.take(6, "count")? as usize;
        let k = format.total_bits();
        let codes = (0..count).map(|_| r.take(k, "target").map(|c| c as u32)).collect::<Result<_, _>>()?;
        Ok(NearbyShips { format, own, codes })
    }
}

/// Bits of AIS message 1 spent on latitude and longitude.
pub const AIS_MSG1_LATLON_BITS: usize = 55;
/// Application bits of a one-slot AIS message 8.
pub const AIS_MSG8_ONE_SLOT_BITS: usize = 112;

/// How many targets of `format` fit in one slot of message 8, with the full header.
pub fn targets_per_slot(format: &RelPosFormat) -> usize {
    AIS_MSG8_ONE_SLOT_BITS.saturating_sub(NearbyShips::header_bits(format)) / format.total_bits() as usize
}
