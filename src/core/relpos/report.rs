//! The study as a Markdown report: Fig. 3 reproduced, the best α and a Lloyd–Max quantiser for
//! uniform targets and for the real AIS ranges, and the nearby-ships message's capacity.

use super::ais_ranges::{ranges_between_ships, read_ais_csv};
use super::message::{AIS_MSG1_LATLON_BITS, AIS_MSG8_ONE_SLOT_BITS, NearbyShips, default_format, targets_per_slot};
use super::study::*;
use super::{LatLonGrid, PolarQuantiser, Quantiser, RelPosFormat, uniform_levels};
use std::fmt::Write;
use std::path::Path;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Runs the study; `ais` adds the real-range case. Returns the report and the Fig. 3 table.
pub fn study_report(dmax_m: f64, samples: usize, ais: Option<&Path>) -> Result<(String, MseTable), String> {
    let (m, n) = (8u32, 8u32);
    let study = Study {
        dmax_m,
        samples,
        m,
        n,
        grid: LatLonGrid { dmax_m, bits: 8 },
        uniform: PolarQuantiser::new(uniform_levels(dmax_m, m), n, dmax_m, "polar uniform"),
        fig3: RelPosFormat::new(dmax_m, m, n, FIG3_ALPHA).map_err(|e| e.to_string())?,
    };
    let mut r = String::new();
    let _ = writeln!(r, "# Relative-position format: the study (seed 001)\n");
    let _ = writeln!(
        r,
        "K = 16 bits (M = N = 8), Dmax = {dmax_m} m, targets uniform in discs, {samples} Monte-Carlo targets per radius (seed 1), the same targets for every scheme. MSE in m². Regenerate: `lookout relpos --study --ais tests/data/ais/solent_ais_20160112_part_a.csv --plot docs/relpos_mse.png > docs/relpos_study.md`.\n"
    );
    let t = study.fig3_section(&mut r);
    let uniform_best_alpha = study.uniform_section(&mut r);
    if let Some(path) = ais {
        study.ais_section(&mut r, path, uniform_best_alpha)?;
    }
    message_section(&mut r)?;
    Ok((r, t))
}

/// The study's settings and the three schemes of Fig. 3, which every section compares against.
struct Study {
    dmax_m: f64,
    samples: usize,
    /// Distance bits (M) of the Fig. 3 formats.
    m: u32,
    /// Bearing bits (N) of the Fig. 3 formats.
    n: u32,
    grid: LatLonGrid,
    uniform: PolarQuantiser,
    fig3: RelPosFormat,
}

impl Study {
    /// Fig. 3 by Monte Carlo beside the closed forms; returns the table for the plot.
    fn fig3_section(&self, r: &mut String) -> MseTable {
        let Study { dmax_m, samples, m, n, .. } = *self;
        let (grid, uniform, fig3) = (&self.grid, &self.uniform, &self.fig3);
        let _ = writeln!(r, "## Fig. 3 reproduced (α = {FIG3_ALPHA}; the paper gives none)\n");
        let t = mse_table(&[grid, uniform, fig3], dmax_m, samples, 1);
        let _ = writeln!(r, "{}", t.to_markdown());
        let _ = writeln!(
            r,
            "Closed forms beside the Monte Carlo: lat/lon 8+8 = {:.3} m² at every radius; polar uniform at 200 m = {:.3}, at {dmax_m:.0} m = {:.3}. The look-up table is best within 400 m and worst at {dmax_m:.0} m, as in the paper; its error grows fastest with radius because its distance cells widen geometrically while the bearing error (N = 8: {:.2}°) is the same for all polar schemes.\n",
            analytic_mse_latlon(dmax_m, 8),
            analytic_mse_polar_uniform(dmax_m, m, n, 200.0),
            analytic_mse_polar_uniform(dmax_m, m, n, dmax_m),
            360.0 / 256.0
        );
        t
    }

    /// The best α and the Lloyd–Max levels for uniform targets; returns that best α, which the
    /// real case is measured with too.
    fn uniform_section(&self, r: &mut String) -> f64 {
        let Study { dmax_m, samples, m, n, .. } = *self;
        let (grid, uniform, fig3) = (&self.grid, &self.uniform, &self.fig3);
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(9);
        let uniform_ranges: Vec<f64> = (0..samples.min(100_000)).map(|_| dmax_m * rand::Rng::random::<f64>(&mut rng).sqrt()).collect();
        let (ua, umse) = optimal_alpha(&uniform_ranges, dmax_m, m, n);
        let ulm = lloyd_max_levels(&uniform_ranges, dmax_m, m, 300);
        let _ = writeln!(r, "## Best α and Lloyd–Max for targets uniform within {dmax_m:.0} m\n");
        let _ = writeln!(
            r,
            "| quantiser | MSE m² |\n|---|---|\n| lat/lon 8+8 | {:.3} |\n| polar uniform | {:.3} |\n| LUT α = {FIG3_ALPHA} | {:.3} |\n| LUT best α = {ua:.5} | {umse:.3} |\n| Lloyd–Max distance levels | {:.3} |\n",
            mse_on_sample_q(grid, &uniform_ranges),
            mse_on_sample(&uniform.levels_m, n, &uniform_ranges),
            mse_on_sample(fig3.levels_m(), n, &uniform_ranges),
            mse_on_sample(&ulm, n, &uniform_ranges)
        );
        let _ = writeln!(
            r,
            "No α reaches the uniform levels — eq. 1's levels are geometric, and as α → 1 they crowd towards Dmax, leaving a gap above a₀ = 0 — so for uniform targets even the best α is worse than uniform distance levels, which are already the Lloyd–Max optimum here. The look-up table only pays when targets crowd near own ship.\n"
        );
        ua
    }

    /// The real case: the ranges between ships in an AIS recording, each scheme's MSE on them,
    /// and the best split of the 16 bits between distance and bearing.
    fn ais_section(&self, r: &mut String, path: &Path, ua: f64) -> Result<(), String> {
        let Study { dmax_m, m, n, .. } = *self;
        let (grid, uniform, fig3) = (&self.grid, &self.uniform, &self.fig3);
        let tracks = read_ais_csv(path).map_err(|e| e.to_string())?;
        let all = ranges_between_ships(&tracks);
        let mut near: Vec<f64> = all.iter().copied().filter(|d| *d <= dmax_m).collect();
        near.sort_by(|a, b| a.total_cmp(b));
        let _ = writeln!(r, "## The real case: AIS tracks of the Solent, 2016-01-12\n");
        let _ = writeln!(
            r,
            "{} reports of {} vessels read, {} row(s) skipped ({}). Every minute each vessel in turn is own ship: {} ranges in all, {} ({:.1} %) within Dmax.",
            tracks.reports.len(),
            tracks.reports.iter().map(|r| r.mmsi).collect::<std::collections::BTreeSet<_>>().len(),
            tracks.skipped.len(),
            tracks.skipped.first().cloned().unwrap_or_default(),
            all.len(),
            near.len(),
            100.0 * near.len() as f64 / all.len().max(1) as f64
        );
        if near.len() < 10 {
            return Err("fewer than 10 AIS ranges within Dmax: the case cannot be studied".into());
        }
        let _ = writeln!(
            r,
            "Ranges within Dmax: median {:.0} m, 10 % {:.0} m, 90 % {:.0} m.\n",
            percentile(&near, 0.5),
            percentile(&near, 0.1),
            percentile(&near, 0.9)
        );
        let (aa, amse) = optimal_alpha(&near, dmax_m, m, n);
        let alm = lloyd_max_levels(&near, dmax_m, m, 300);
        let _ = writeln!(
            r,
            "| quantiser | MSE m² on the Solent ranges |\n|---|---|\n| lat/lon 8+8 | {:.3} |\n| polar uniform | {:.3} |\n| LUT α = {FIG3_ALPHA} | {:.3} |\n| LUT α = {ua:.5} (best for uniform) | {:.3} |\n| **LUT best α = {aa:.5}** (chosen for this distribution) | **{amse:.3}** |\n| Lloyd–Max distance levels | {:.3} |\n",
            mse_on_sample_q(grid, &near),
            mse_on_sample(&uniform.levels_m, n, &near),
            mse_on_sample(fig3.levels_m(), n, &near),
            mse_on_sample(super::lut_levels(dmax_m, m, ua).as_slice(), n, &near),
            mse_on_sample(&alm, n, &near)
        );
        let _ = writeln!(
            r,
            "On real traffic the ranges are spread out (median about 600 m), so the geometric table loses to uniform distance levels, and every polar scheme with N = 8 loses to the lat/lon grid: at 600 m the bearing step of 1.41° alone is a 15 m wide cell. Moving bits from distance to bearing is the better trade — the same 16 bits split otherwise:\n"
        );
        bit_split_section(r, &near, dmax_m, grid);
        Ok(())
    }
}

/// Each split M + N = 16 of the bits on the real ranges, and the best of them.
fn bit_split_section(r: &mut String, near: &[f64], dmax_m: f64, grid: &LatLonGrid) {
    let _ = writeln!(r, "| M (distance) + N (bearing) | best α | LUT MSE m² | Lloyd–Max MSE m² |\n|---|---|---|---|");
    let mut best = (f64::MAX, 0u32);
    for mm in 4..=10u32 {
        let nn = 16 - mm;
        let (a, lut) = optimal_alpha(near, dmax_m, mm, nn);
        let lm = mse_on_sample(&lloyd_max_levels(near, dmax_m, mm, 300), nn, near);
        if lm < best.0 {
            best = (lm, mm);
        }
        let _ = writeln!(r, "| {mm} + {nn} | {a:.5} | {lut:.3} | {lm:.3} |");
    }
    let _ = writeln!(
        r,
        "\nThe best split for these ranges is M = {} + N = {} with Lloyd–Max distance levels ({:.3} m², against {:.3} m² for lat/lon 8+8).\n",
        best.1,
        16 - best.1,
        best.0,
        mse_on_sample_q(grid, near)
    );
}

/// The nearby-ships message: what a target costs against AIS message 1, and how many fit a slot.
fn message_section(r: &mut String) -> Result<(), String> {
    let d = default_format();
    let _ = writeln!(r, "## The nearby-ships message\n");
    let _ = writeln!(
        r,
        "A target costs K = {} bits against the {AIS_MSG1_LATLON_BITS} bits of latitude and longitude in AIS message 1 ({:.1}× fewer). The message header is {} bits with the default profile (version, profile flag, own position at AIS resolution, count) and {} bits with explicit parameters. One slot of message 8 carries {AIS_MSG8_ONE_SLOT_BITS} application bits: {} targets with the default profile, {} with explicit parameters — where message 1 needs a slot per ship.\n",
        d.total_bits(),
        AIS_MSG1_LATLON_BITS as f64 / d.total_bits() as f64,
        NearbyShips::header_bits(&d),
        NearbyShips::header_bits(&RelPosFormat::new(2000.0, 8, 8, 1.01).map_err(|e| e.to_string())?),
        targets_per_slot(&d),
        targets_per_slot(&RelPosFormat::new(2000.0, 8, 8, 1.01).map_err(|e| e.to_string())?)
    );
    Ok(())
}

fn mse_on_sample_q(q: &dyn Quantiser, ranges: &[f64]) -> f64 {
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0xA1FA);
    let mut s = 0.0;
    for &d in ranges {
        let b = rand::Rng::random::<f64>(&mut rng) * std::f64::consts::TAU;
        let (e, n) = (d * b.sin(), d * b.cos());
        if let Some((qe, qn)) = q.quantise(e, n) {
            s += (qe - e).powi(2) + (qn - n).powi(2);
        }
    }
    s / ranges.len().max(1) as f64
}
