//! The MSE study of seed 001 Fig. 3, and what goes past it.
//!
//! - [`mse_table`]: Monte-Carlo mean square position error (m²) for targets uniform in discs of
//!   radius 200, 400, …, Dmax, for any set of [`Quantiser`]s, with a fixed seed.
//! - [`analytic_mse_polar_uniform`], [`analytic_mse_latlon`]: the closed forms the Monte Carlo
//!   is checked against.
//! - [`optimal_alpha`]: the α of eq. 1 that minimises the MSE for a given sample of target
//!   ranges (coarse search over log(α − 1), then golden-section refinement).
//! - [`lloyd_max_levels`]: the Lloyd–Max distance quantiser for the same sample — the best any
//!   M-bit distance table can do for that distribution, to see how far eq. 1's one-parameter
//!   family is from it.

use super::{PolarQuantiser, Quantiser, lut_levels};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The α used to reproduce Fig. 3 (the paper gives none): with it the look-up table crosses the
/// lat/lon scheme between 400 and 600 m, as the paper's curves do.
pub const FIG3_ALPHA: f64 = 1.02;

/// A Monte-Carlo MSE table.
#[derive(Debug, Clone, PartialEq)]
pub struct MseTable {
    pub radii_m: Vec<f64>,
    pub schemes: Vec<String>,
    /// `mse_m2[row][scheme]`.
    pub mse_m2: Vec<Vec<f64>>,
}

impl MseTable {
    pub fn to_markdown(&self) -> String {
        let mut s = format!(
            "| target radius m | {} |\n|---|{}\n",
            self.schemes.join(" | "),
            "---|".repeat(self.schemes.len())
        );
        for (r, row) in self.radii_m.iter().zip(&self.mse_m2) {
            s.push_str(&format!(
                "| {r:.0} | {} |\n",
                row.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(" | ")
            ));
        }
        s
    }

    pub fn to_csv(&self) -> String {
        let mut s = format!("radius_m,{}\n", self.schemes.iter().map(|n| n.replace(',', ";")).collect::<Vec<_>>().join(","));
        for (r, row) in self.radii_m.iter().zip(&self.mse_m2) {
            s.push_str(&format!("{r:.0},{}\n", row.iter().map(|v| format!("{v:.6}")).collect::<Vec<_>>().join(",")));
        }
        s
    }
}

/// Radii 200, 400, … up to `dmax_m` (and `dmax_m` itself), at most [`MAX_STUDY_RADII`].
pub fn study_radii(dmax_m: f64) -> Vec<f64> {
    // seed 001's 200 m steps, but no more than MAX_STUDY_RADII of them: a Dmax of 100 000 km
    // would otherwise be half a million radii and never end
    let step_m = 200.0f64.max(dmax_m / MAX_STUDY_RADII as f64);
    let mut v: Vec<f64> = (1..=MAX_STUDY_RADII).map(|k| step_m * k as f64).take_while(|r| *r <= dmax_m + 1e-9).collect();
    if v.last().is_none_or(|&r| r < dmax_m - 1e-9) {
        v.push(dmax_m);
    }
    v
}

/// The most radii [`study_radii`] gives (the step grows past 200 m beyond 10 km).
pub const MAX_STUDY_RADII: usize = 50;

/// Mean square error, m², of `q` for `samples` targets uniform in a disc of `radius_m`.
pub fn mse_uniform_disc(q: &dyn Quantiser, radius_m: f64, samples: usize, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sum = 0.0;
    let mut n = 0usize;
    for _ in 0..samples {
        let d = radius_m * rng.random::<f64>().sqrt();
        let b = rng.random::<f64>() * std::f64::consts::TAU;
        let (e, no) = (d * b.sin(), d * b.cos());
        if let Some((qe, qn)) = q.quantise(e, no) {
            sum += (qe - e).powi(2) + (qn - no).powi(2);
            n += 1;
        }
    }
    sum / n.max(1) as f64
}

/// The whole table; the same random targets for every scheme (common random numbers).
pub fn mse_table(schemes: &[&dyn Quantiser], dmax_m: f64, samples: usize, seed: u64) -> MseTable {
    let radii_m = study_radii(dmax_m);
    let mse_m2 = radii_m
        .iter()
        .enumerate()
        .map(|(k, &r)| schemes.iter().map(|q| mse_uniform_disc(*q, r, samples, seed + k as u64)).collect())
        .collect();
    MseTable {
        radii_m,
        schemes: schemes.iter().map(|q| q.name()).collect(),
        mse_m2,
    }
}

/// Closed form for the polar scheme with uniform distance levels (step Δ = Dmax/(2^M − 1)) and
/// targets uniform in a disc of radius R: Δ²/12 along the coded ray plus E[d²]·E[sin²δ] across
/// it, with E[d²] = R²/2 and δ uniform in ±h, h = half the bearing step: E[sin²δ] = ½ − sin 2h / 4h.
pub fn analytic_mse_polar_uniform(dmax_m: f64, range_bits: u32, bearing_bits: u32, radius_m: f64) -> f64 {
    let step = dmax_m / ((1u64 << range_bits) - 1) as f64;
    let h = std::f64::consts::PI / (1u64 << bearing_bits) as f64;
    step * step / 12.0 + radius_m * radius_m / 2.0 * (0.5 - (2.0 * h).sin() / (4.0 * h))
}

/// Closed form for the lat/lon grid: two independent uniform errors of step s = 2·Dmax/2^bits.
pub fn analytic_mse_latlon(dmax_m: f64, bits: u32) -> f64 {
    let s = 2.0 * dmax_m / (1u64 << bits) as f64;
    2.0 * s * s / 12.0
}

/// MSE of a polar level set for given (range, bearing-offset) pairs.
fn mse_for(levels: &[f64], bearing_bits: u32, pairs: &[(f64, f64)]) -> f64 {
    let q = PolarQuantiser::new(levels.to_vec(), bearing_bits, f64::INFINITY, String::new());
    let mut s = 0.0;
    for &(d, b) in pairs {
        if let Some((e, n)) = q.quantise(d * b.sin(), d * b.cos()) {
            s += (e - d * b.sin()).powi(2) + (n - d * b.cos()).powi(2);
        }
    }
    s / pairs.len().max(1) as f64
}

fn pairs_for(ranges_m: &[f64], seed: u64) -> Vec<(f64, f64)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    ranges_m.iter().map(|&d| (d, rng.random::<f64>() * std::f64::consts::TAU)).collect()
}

/// The α minimising the MSE for targets at `ranges_m` (bearings uniform); returns (α, MSE m²).
pub fn optimal_alpha(ranges_m: &[f64], dmax_m: f64, range_bits: u32, bearing_bits: u32) -> (f64, f64) {
    let pairs = pairs_for(ranges_m, 0xA1FA);
    let eval = |log_am1: f64| {
        let alpha = 1.0 + log_am1.exp();
        let lv = lut_levels(dmax_m, range_bits, alpha);
        if lv.len() > 1 && lv[1] <= 0.0 {
            f64::INFINITY
        } else {
            mse_for(&lv, bearing_bits, &pairs)
        }
    };
    let (lo, hi) = ((1e-5f64).ln(), (0.5f64).ln());
    let n = 60;
    let grid: Vec<(f64, f64)> = (0..=n).map(|k| lo + (hi - lo) * k as f64 / n as f64).map(|x| (x, eval(x))).collect();
    let best = grid.iter().enumerate().min_by(|a, b| a.1.1.total_cmp(&b.1.1)).map(|(i, _)| i).unwrap_or(0);
    let (mut a, mut b) = (grid[best.saturating_sub(1)].0, grid[(best + 1).min(n)].0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (eval(c), eval(d));
    for _ in 0..40 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = eval(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = eval(d);
        }
    }
    let x = if fc < fd { c } else { d };
    let (fx, fb) = (eval(x), grid[best].1);
    if fb < fx { (1.0 + grid[best].0.exp(), fb) } else { (1.0 + x.exp(), fx) }
}

/// Lloyd–Max distance levels (2^M of them) for the sample `ranges_m`, by Lloyd's iteration
/// from uniform levels; empty cells keep their level.
pub fn lloyd_max_levels(ranges_m: &[f64], dmax_m: f64, range_bits: u32, iterations: usize) -> Vec<f64> {
    let n = 1usize << range_bits;
    let mut levels: Vec<f64> = (0..n).map(|i| dmax_m * (i as f64 + 0.5) / n as f64).collect();
    let mut sorted: Vec<f64> = ranges_m.iter().copied().filter(|d| d.is_finite() && *d >= 0.0 && *d <= dmax_m).collect();
    sorted.sort_by(|a, b| a.total_cmp(b));
    if sorted.is_empty() {
        return levels;
    }
    for _ in 0..iterations {
        let mut sums = vec![0.0; n];
        let mut counts = vec![0usize; n];
        let mut k = 0;
        for &d in &sorted {
            while k + 1 < n && d > 0.5 * (levels[k] + levels[k + 1]) {
                k += 1;
            }
            sums[k] += d;
            counts[k] += 1;
        }
        let mut moved = 0.0f64;
        for i in 0..n {
            if counts[i] > 0 {
                let c = sums[i] / counts[i] as f64;
                moved = moved.max((c - levels[i]).abs());
                levels[i] = c;
            }
        }
        levels.sort_by(|a, b| a.total_cmp(b));
        if moved < 1e-9 {
            break;
        }
    }
    levels
}

/// MSE of a polar level set on a range sample (bearings uniform), m².
pub fn mse_on_sample(levels: &[f64], bearing_bits: u32, ranges_m: &[f64]) -> f64 {
    mse_for(levels, bearing_bits, &pairs_for(ranges_m, 0xA1FA))
}
