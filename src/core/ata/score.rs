//! Track score: the sequential log-likelihood ratio of a track being a target rather than
//! clutter (Blackman & Popoli, *Design and Analysis of Modern Tracking Systems*, 1999, §6.2),
//! and the clutter density it is measured against.
//!
//! A new track starts at L₁ = ln(β_NT / β_FA), the density of new targets against the density
//! of clutter plots where its plot is. Each plot it takes adds
//! ΔL = ln(P_D / (2π σ_along σ_across β_FA)) − D²/2 — the plot's likelihood as the target's
//! (a Gaussian on the innovation of the gate, `gate.rs`) against its likelihood as clutter;
//! each scan without one adds ln(1 − P_D). The second plot of a track has no prediction yet:
//! its innovation is the displacement from the first, with two plots' noise and the distance a
//! ship of [`TrackerConfig::typical_speed_kn`] covers in between.
//!
//! The thresholds are Wald's sequential test: a tentative track is **confirmed** when L reaches
//! ln((1 − β)/α), α the probability of confirming a false track
//! ([`TrackerConfig::false_track_probability`]) and β of deleting a true one
//! ([`TrackerConfig::true_track_deletion_probability`]); it is **deleted** once L has fallen
//! ln((1 − α)/β) below its highest. So where clutter is sparse a track is firm after two or
//! three plots; where it is dense (land, sea clutter, a marina's piers) every plot is worth
//! less, a poorly fitting one costs more, and confirmation waits. A firm track is lost when
//! its score falls [`FIRM_DROP`] below its highest at a miss, and at seed 002's fourth miss
//! running in any case.
//!
//! β_FA is measured, not assumed: [`ClutterMap`] counts, cell by cell on the ground, the plots
//! no firm track took, averaged over the last scans.

use super::associate::IndexMap;
use super::{Plot, TrackerConfig};
use crate::core::geo::{EastNorth, KN_MS};
use std::f64::consts::PI;

/// Weight of the newest scan in the clutter map's running mean (a time constant of ten scans).
const FORGET: f64 = 0.1;
/// However empty the picture, clutter is taken to be at least this many plots a scan over it.
pub const MIN_CLUTTER_PLOTS_PER_SCAN: f64 = 0.5;
/// A firm track is lost at a miss that leaves its score this far below its highest: just under
/// four misses (4 × ln 10 = 9.2) from a well-fitting run, sooner after poor plots.
pub const FIRM_DROP: f64 = 9.0;
/// A tentative track still short of the confirmation threshold after this many scans is dropped.
pub const MAX_TENTATIVE_SCANS: u32 = 12;

/// How tracks are confirmed and deleted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
pub enum Confirmation {
    /// The sequential track score against the measured clutter density (this module).
    #[default]
    Score,
    /// [`TrackerConfig::confirm_hits`] hits within [`TrackerConfig::confirm_window`] scans
    /// (seed 002's fixed rule).
    MOfN,
}

/// Clutter plots per scan and m², cell by cell on the ground.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct ClutterMap {
    cell_m: f64,
    #[serde(skip)]
    sums: IndexMap<(i64, i64), f64>,
    /// Σ (1 − FORGET)^k over the scans seen: dividing by it makes the mean right from the
    /// first scan on.
    weight: f64,
}

impl ClutterMap {
    fn cell(&self, p: EastNorth) -> (i64, i64) {
        ((p.east_m / self.cell_m).floor() as i64, (p.north_m / self.cell_m).floor() as i64)
    }

    /// One scan's clutter plots; `cell_m` is the configured cell (a new one starts the map again).
    pub fn observe(&mut self, cell_m: f64, clutter: impl Iterator<Item = EastNorth>) {
        if self.cell_m != cell_m {
            *self = ClutterMap {
                cell_m,
                ..ClutterMap::default()
            };
        }
        self.sums.retain(|_, s| {
            *s *= 1.0 - FORGET;
            *s > 1e-3
        });
        self.weight = self.weight * (1.0 - FORGET) + 1.0;
        for p in clutter {
            let c = self.cell(p);
            *self.sums.entry(c).or_default() += 1.0;
        }
    }

    /// Clutter plots per scan and m² around `p` (the 3 × 3 cells about it), at least `floor`.
    pub fn density_per_m2(&self, p: EastNorth, floor: f64) -> f64 {
        if self.weight <= 0.0 {
            return floor;
        }
        let (e, n) = self.cell(p);
        let mut sum = 0.0;
        for de in -1..=1 {
            for dn in -1..=1 {
                sum += self.sums.get(&(e + de, n + dn)).copied().unwrap_or(0.0);
            }
        }
        (sum / self.weight / (9.0 * self.cell_m * self.cell_m)).max(floor)
    }
}

impl TrackerConfig {
    /// ln((1 − β)/α): a tentative track whose score reaches it is firm.
    pub fn confirm_score(&self) -> f64 {
        ((1.0 - self.true_track_deletion_probability) / self.false_track_probability).ln()
    }

    /// ln((1 − α)/β): a tentative track whose score falls this far below its highest is dropped.
    pub fn delete_drop(&self) -> f64 {
        ((1.0 - self.false_track_probability) / self.true_track_deletion_probability).ln()
    }

    fn picture_area_m2(&self) -> f64 {
        PI * self.picture_range_m * self.picture_range_m
    }

    /// The clutter density assumed where none has been seen, per scan and m².
    pub(super) fn clutter_floor_per_m2(&self) -> f64 {
        MIN_CLUTTER_PLOTS_PER_SCAN / self.picture_area_m2()
    }

    /// L₁ of a track started on a plot where clutter is `clutter_per_m2`.
    pub(super) fn initial_score(&self, clutter_per_m2: f64) -> f64 {
        (self.new_targets_per_scan / self.picture_area_m2() / clutter_per_m2).ln()
    }

    /// ΔL of a plot at statistical distance `d2` in a gate of innovation σ `sigma_along_m`
    /// (range) and `sigma_across_m`.
    pub(super) fn detection_gain(&self, sigma_along_m: f64, sigma_across_m: f64, d2: f64, clutter_per_m2: f64) -> f64 {
        (self.pd / (2.0 * PI * sigma_along_m * sigma_across_m * clutter_per_m2)).ln() - 0.5 * d2
    }

    /// ΔL of a scan without a plot.
    pub(super) fn miss_gain(&self) -> f64 {
        (1.0 - self.pd).max(1e-6).ln()
    }

    /// ΔL of `second`, the plot that makes a tentative track of `first`.
    pub(super) fn pair_gain(&self, first: &Plot, second: &Plot, clutter_per_m2: f64) -> f64 {
        let dt = second.time.seconds_since(first.time).max(0.0);
        let (var_along_m2, var_across_m2) = self.measurement_variance_m2(first.range_m);
        let motion_m2 = if first.still && second.still {
            0.0
        } else {
            (self.typical_speed_kn * KN_MS * dt).powi(2)
        };
        let (s_along_m2, s_across_m2) = (2.0 * var_along_m2 + motion_m2, 2.0 * var_across_m2 + motion_m2);
        let d = second.position() - first.position();
        let along = EastNorth::from_polar(1.0, first.bearing_deg);
        let d_along = d.east_m * along.east_m + d.north_m * along.north_m;
        let d_across = d.east_m * along.north_m - d.north_m * along.east_m;
        let d2 = d_along * d_along / s_along_m2 + d_across * d_across / s_across_m2;
        self.detection_gain(s_along_m2.sqrt(), s_across_m2.sqrt(), d2, clutter_per_m2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::sensors::UtcTime;

    fn plot(t: f64, p: EastNorth) -> Plot {
        Plot::measured(UtcTime::from_seconds(1e9 + t), p.norm_m(), p.bearing_deg(), EastNorth::default())
    }

    #[test]
    fn the_clutter_map_is_the_mean_count_per_scan_and_area_from_the_first_scan_on() {
        let mut map = ClutterMap::default();
        let cell_m = 1000.0;
        // four plots a scan in one cell: 4 per 9 km² around it, from the first scan and after twenty
        let at = EastNorth::new(500.0, 500.0);
        map.observe(cell_m, std::iter::repeat_n(at, 4));
        assert!((map.density_per_m2(at, 0.0) - 4.0 / 9e6).abs() < 1e-12);
        for _ in 0..20 {
            map.observe(cell_m, std::iter::repeat_n(at, 4));
        }
        assert!((map.density_per_m2(at, 0.0) - 4.0 / 9e6).abs() < 1e-12);
        // far away: the floor
        assert_eq!(map.density_per_m2(EastNorth::new(9000.0, 0.0), 1e-9), 1e-9);
        // the clutter goes: after ten empty scans about a third is left
        for _ in 0..10 {
            map.observe(cell_m, std::iter::empty());
        }
        let left = map.density_per_m2(at, 0.0) / (4.0 / 9e6);
        assert!((0.3..0.4).contains(&left), "{left}");
        // another cell size starts again
        map.observe(500.0, std::iter::empty());
        assert_eq!(map.density_per_m2(at, 0.0), 0.0);
    }

    #[test]
    fn a_plot_where_the_track_predicted_it_gains_more_in_sparse_clutter_than_in_dense() {
        let c = TrackerConfig::default();
        let sparse = c.detection_gain(50.0, 30.0, 1.0, 1e-8);
        let dense = c.detection_gain(50.0, 30.0, 1.0, 1e-6);
        assert!((sparse - dense - 100f64.ln()).abs() < 1e-9);
        assert!(sparse > 0.0 && c.detection_gain(50.0, 30.0, 25.0, 1e-8) < 0.0, "a far plot costs");
        assert!(c.miss_gain() < 0.0);
    }

    #[test]
    fn thresholds_follow_walds_test() {
        let c = TrackerConfig {
            false_track_probability: 1e-4,
            true_track_deletion_probability: 0.01,
            ..TrackerConfig::default()
        };
        assert!((c.confirm_score() - (0.99f64 / 1e-4).ln()).abs() < 1e-12);
        assert!((c.delete_drop() - (0.9999f64 / 0.01).ln()).abs() < 1e-12);
    }

    #[test]
    fn the_second_plot_scores_by_how_far_a_ship_could_have_gone() {
        let c = TrackerConfig::default();
        let first = plot(0.0, EastNorth::new(0.0, 3000.0));
        let near = c.pair_gain(&first, &plot(2.5, EastNorth::new(10.0, 3005.0)), 1e-7);
        let far = c.pair_gain(&first, &plot(2.5, EastNorth::new(150.0, 3000.0)), 1e-7);
        assert!(near > far + 3.0, "{near} {far}");
        // two still echoes: no motion allowed between them, so a close pair gains more
        let (mut a, mut b) = (first, plot(2.5, EastNorth::new(1.0, 3001.0)));
        let moving = c.pair_gain(&a, &b, 1e-7);
        a.still = true;
        b.still = true;
        assert!(c.pair_gain(&a, &b, 1e-7) > moving);
    }
}
