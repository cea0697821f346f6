//! The relative-position format of seed 001 (Cho et al., KETI): a nearby ship as a K-bit code
//! of distance and bearing from own ship, instead of absolute latitude and longitude.
//!
//! A [`RelPosFormat`] has K = M + N bits: the distance index on M bits through the look-up
//! table of eq. 1, a₀ = 0, aᵢ = Dmax / α^(2^M − 1 − i) for i = 1 … 2^M − 1 (so the last level is
//! Dmax and the levels close in are dense), and the bearing on N bits uniformly over
//! [0°, 360°), code j meaning j·360°/2^N.
//!
//! **Encoding rule** (the paper does not give one): the bearing code is the nearest bearing, and
//! the distance level is the one nearest to d·cos(θ − φ), the target's distance projected on the
//! coded bearing φ. For every distance level the nearest bearing gives the smallest error, and
//! given the bearing that level is the nearest point of the coded ray, so the pair is the code
//! whose decoded position is closest to the target (`encode_minimises_the_error` checks it).
//!
//! The same polar quantiser with other level sets gives the paper's "polar, uniform distance"
//! scheme and a Lloyd–Max quantiser; [`LatLonGrid`] is the paper's existing scheme, lat/lon
//! offsets on 8 + 8 bits uniform over ±Dmax. [`study`] reproduces Fig. 3 and goes on;
//! [`message`] packs a nearby-ships message bit-exactly.

pub mod ais_ranges;
pub mod message;
pub mod plot;
pub mod report;
pub mod study;

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum RelPosError {
    #[error("range bits M = {m} plus bearing bits N = {n} is {sum}, but K = {k}")]
    BitsDoNotAddUp { k: u32, m: u32, n: u32, sum: u32 },
    #[error("range bits M = {0} out of range (1 … 16)")]
    RangeBits(u32),
    #[error("bearing bits N = {0} out of range (1 … 16)")]
    BearingBits(u32),
    #[error("alpha = {0} must be a number greater than 1")]
    Alpha(f64),
    #[error("Dmax = {0} m must be a positive number of metres")]
    Dmax(f64),
    #[error("alpha = {alpha} is too large for M = {m}: the first levels underflow to 0 (a_1 = {a1:e} m)")]
    Degenerate { alpha: f64, m: u32, a1: f64 },
}

/// Quantises positions relative to own ship (east/north metres) and back.
pub trait Quantiser {
    /// The decoded position of the code `p` would be sent as, or `None` when `p` cannot be sent.
    fn quantise(&self, east_m: f64, north_m: f64) -> Option<(f64, f64)>;
    fn name(&self) -> String;
}

/// A polar quantiser: sorted distance levels and uniform bearing codes.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarQuantiser {
    pub levels_m: Vec<f64>,
    pub bearing_bits: u32,
    /// Targets farther than this are not sent (Dmax).
    pub max_range_m: f64,
    pub label: String,
    index: LevelIndex,
    step_deg: f64,
    inv_step: f64,
    max_ok_m: f64,
}

/// Buckets over the level range, each naming the last level at or below its start, so the
/// nearest level is found in O(1) on average instead of by binary search.
#[derive(Debug, Clone, PartialEq, Default)]
struct LevelIndex {
    lo: f64,
    inv_width: f64,
    first: Vec<u32>,
}

const BUCKETS: usize = 4096;

impl LevelIndex {
    fn new(levels: &[f64]) -> Self {
        let (lo, hi) = (levels[0], *levels.last().unwrap_or(&levels[0]));
        if !(hi > lo) {
            return Self {
                lo,
                inv_width: 0.0,
                first: vec![0],
            };
        }
        let w = (hi - lo) / BUCKETS as f64;
        let first = (0..BUCKETS)
            .map(|b| (levels.partition_point(|&a| a <= lo + b as f64 * w).max(1) - 1) as u32)
            .collect();
        Self { lo, inv_width: 1.0 / w, first }
    }

    #[inline]
    fn nearest(&self, levels: &[f64], x: f64) -> usize {
        let b = ((x - self.lo) * self.inv_width).max(0.0) as usize;
        let mut k = self.first[b.min(self.first.len() - 1)] as usize;
        while k + 1 < levels.len() && levels[k + 1] <= x {
            k += 1;
        }
        // nearest of k and k + 1, without a data-dependent branch
        let next = (k + 1).min(levels.len() - 1);
        k + ((levels[next] - x < x - levels[k]) as usize & (next > k) as usize)
    }
}

impl PolarQuantiser {
    pub fn new(levels_m: Vec<f64>, bearing_bits: u32, max_range_m: f64, label: impl Into<String>) -> Self {
        let index = LevelIndex::new(&levels_m);
        let step_deg = 360.0 / (1u64 << bearing_bits) as f64;
        Self {
            levels_m,
            bearing_bits,
            max_range_m,
            label: label.into(),
            index,
            step_deg,
            inv_step: 1.0 / step_deg,
            max_ok_m: max_range_m * (1.0 + 1e-12),
        }
    }

    pub fn bearing_step_deg(&self) -> f64 {
        self.step_deg
    }

    /// (distance index, bearing index) for a target at `range_m`, `bearing_deg`.
    #[inline]
    pub fn encode_polar(&self, range_m: f64, bearing_deg: f64) -> Option<(u32, u32)> {
        if !(range_m.is_finite() && bearing_deg.is_finite()) || range_m < 0.0 || range_m > self.max_range_m * (1.0 + 1e-12) {
            return None;
        }
        let nb = 1i64 << self.bearing_bits;
        let step = self.step_deg;
        // round half up by offset and truncation: f64::round is a library call on baseline x86-64
        const OFFSET: f64 = 1_048_576.0;
        let jj = (bearing_deg * self.inv_step + 0.5 + OFFSET) as i64 - OFFSET as i64;
        let delta = (bearing_deg - jj as f64 * step).to_radians();
        // |δ| ≤ half a bearing step: cos δ to 1e-14 without calling cos
        let d2 = delta * delta;
        let projected = range_m * (1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0)));
        let j = (jj & (nb - 1)) as u32;
        if !(delta.abs() < 0.8) {
            // bearing far outside ±360°: fall back to the exact form
            let j = ((bearing_deg.rem_euclid(360.0) / step).round() as i64 & (nb - 1)) as u32;
            let delta = (bearing_deg - j as f64 * step).to_radians();
            return Some((self.index.nearest(&self.levels_m, range_m * delta.cos()) as u32, j));
        }
        Some((self.index.nearest(&self.levels_m, projected) as u32, j))
    }

    #[inline]
    pub fn decode_polar(&self, range_index: u32, bearing_index: u32) -> (f64, f64) {
        let r = self.levels_m[(range_index as usize).min(self.levels_m.len() - 1)];
        (r, bearing_index as f64 * self.step_deg)
    }

    /// Half the width of the level interval that holds `range_m` (for error bounds).
    pub fn half_cell_m(&self, range_m: f64) -> f64 {
        let l = &self.levels_m;
        let k = l.partition_point(|&a| a <= range_m).clamp(1, l.len() - 1);
        0.5 * (l[k] - l[k - 1])
    }
}

impl Quantiser for PolarQuantiser {
    fn quantise(&self, east_m: f64, north_m: f64) -> Option<(f64, f64)> {
        let r = east_m.hypot(north_m);
        let b = east_m.atan2(north_m).to_degrees();
        let (i, j) = self.encode_polar(r, b)?;
        let (rr, bb) = self.decode_polar(i, j);
        let (s, c) = bb.to_radians().sin_cos();
        Some((rr * s, rr * c))
    }
    fn name(&self) -> String {
        self.label.clone()
    }
}

/// The look-up table of eq. 1.
pub fn lut_levels(dmax_m: f64, m: u32, alpha: f64) -> Vec<f64> {
    let n = 1usize << m;
    let mut v = Vec::with_capacity(n);
    v.push(0.0);
    for i in 1..n {
        v.push(dmax_m / alpha.powi((n - 1 - i) as i32));
    }
    v
}

/// Uniform distance levels i·Dmax/(2^M − 1): the same end points as the look-up table.
pub fn uniform_levels(dmax_m: f64, m: u32) -> Vec<f64> {
    let n = (1usize << m) - 1;
    (0..=n).map(|i| dmax_m * i as f64 / n as f64).collect()
}

/// The format of seed 001: K = M + N bits, look-up-table distance, uniform bearing.
#[derive(Debug, Clone, PartialEq)]
pub struct RelPosFormat {
    pub dmax_m: f64,
    pub range_bits: u32,
    pub bearing_bits: u32,
    pub alpha: f64,
    quantiser: PolarQuantiser,
}

impl RelPosFormat {
    pub fn new(dmax_m: f64, range_bits: u32, bearing_bits: u32, alpha: f64) -> Result<Self, RelPosError> {
        if !(1..=16).contains(&range_bits) {
            return Err(RelPosError::RangeBits(range_bits));
        }
        if !(1..=16).contains(&bearing_bits) {
            return Err(RelPosError::BearingBits(bearing_bits));
        }
        if !(alpha.is_finite() && alpha > 1.0) {
            return Err(RelPosError::Alpha(alpha));
        }
        if !(dmax_m.is_finite() && dmax_m > 0.0) {
            return Err(RelPosError::Dmax(dmax_m));
        }
        let levels = lut_levels(dmax_m, range_bits, alpha);
        if levels.len() > 1 && !(levels[1] > 0.0 && levels.windows(2).all(|w| w[1] > w[0])) {
            return Err(RelPosError::Degenerate {
                alpha,
                m: range_bits,
                a1: levels[1],
            });
        }
        Ok(Self {
            dmax_m,
            range_bits,
            bearing_bits,
            alpha,
            quantiser: PolarQuantiser::new(levels, bearing_bits, dmax_m, format!("polar LUT (alpha {alpha:.4})")),
        })
    }

    /// As [`new`](Self::new), checking that M + N = K.
    pub fn with_total_bits(k: u32, dmax_m: f64, range_bits: u32, bearing_bits: u32, alpha: f64) -> Result<Self, RelPosError> {
        if range_bits + bearing_bits != k {
            return Err(RelPosError::BitsDoNotAddUp {
                k,
                m: range_bits,
                n: bearing_bits,
                sum: range_bits + bearing_bits,
            });
        }
        Self::new(dmax_m, range_bits, bearing_bits, alpha)
    }

    pub fn total_bits(&self) -> u32 {
        self.range_bits + self.bearing_bits
    }

    pub fn levels_m(&self) -> &[f64] {
        &self.quantiser.levels_m
    }

    pub fn quantiser(&self) -> &PolarQuantiser {
        &self.quantiser
    }

    /// The K-bit code (distance index in the high M bits), or `None` beyond Dmax.
    #[inline]
    pub fn encode(&self, range_m: f64, bearing_deg: f64) -> Option<u32> {
        let (i, j) = self.quantiser.encode_polar(range_m, bearing_deg)?;
        Some((i << self.bearing_bits) | j)
    }

    /// (range m, bearing °) of a code.
    #[inline]
    pub fn decode(&self, code: u32) -> (f64, f64) {
        let j = code & ((1u32 << self.bearing_bits) - 1);
        let i = (code >> self.bearing_bits) & ((1u32 << self.range_bits) - 1);
        self.quantiser.decode_polar(i, j)
    }
}

impl Quantiser for RelPosFormat {
    fn quantise(&self, east_m: f64, north_m: f64) -> Option<(f64, f64)> {
        self.quantiser.quantise(east_m, north_m)
    }
    fn name(&self) -> String {
        self.quantiser.label.clone()
    }
}

/// The paper's existing scheme: lat and lon offsets from own ship, each on `bits` bits uniform
/// over ±Dmax (mid-rise). Near own ship a degree of offset is a fixed number of metres, so the
/// grid is uniform in metres east and north.
#[derive(Debug, Clone, PartialEq)]
pub struct LatLonGrid {
    pub dmax_m: f64,
    pub bits: u32,
}

impl LatLonGrid {
    pub fn step_m(&self) -> f64 {
        2.0 * self.dmax_m / (1u64 << self.bits) as f64
    }
    fn q(&self, x: f64) -> Option<f64> {
        if !x.is_finite() || x.abs() > self.dmax_m {
            return None;
        }
        let s = self.step_m();
        let n = (1i64 << self.bits) as f64;
        let i = ((x + self.dmax_m) / s).floor().clamp(0.0, n - 1.0);
        Some(-self.dmax_m + (i + 0.5) * s)
    }
}

impl Quantiser for LatLonGrid {
    fn quantise(&self, east_m: f64, north_m: f64) -> Option<(f64, f64)> {
        Some((self.q(east_m)?, self.q(north_m)?))
    }
    fn name(&self) -> String {
        format!("lat/lon {}+{} uniform", self.bits, self.bits)
    }
}

#[cfg(test)]
mod tests;
