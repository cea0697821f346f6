//! The measurement noise σ_w of eq. 8 and 14 in metres, and the steady-state gains it gives.
//!
//! A plot's error is range noise along the line of sight and bearing noise × range across it,
//! each with the target's glint added (a large ship's echo wanders along its length). The
//! gates (eq. 1–4), the filter gains (eq. 15–21, through Kalata's tracking index) and the
//! initiator's reach all start from these two variances.

use super::TrackerConfig;
use super::filter::kalata_gains;

/// The range scale the default measurement model is for (the drill's 3 NM).
pub const REFERENCE_RANGE_M: f64 = 3.0 * crate::core::geo::NM_M;
/// A small-craft radar's pulse, as a fraction of its range scale (Navico: about 10 m at ½ NM to
/// 150 m at 24 NM; the stationary-echo map's figure).
pub const PULSE_FRACTION_OF_RANGE: f64 = 0.006;
/// The clutter map's cells: this many to the range scale.
pub const CLUTTER_CELLS_PER_RANGE: f64 = 8.0;
/// The smallest range noise and glint a picture is given, metres.
const MIN_SIGMA_M: f64 = 2.0;

impl TrackerConfig {
    /// This model for a picture reaching `range_m`: below the reference scale, range noise and
    /// glint shrink with it (a short range has a short pulse, fine cells and, in a marina, small
    /// targets a few metres apart); above it the range noise is at least half the pulse's
    /// length, which grows with the range scale (a plot 50 km off is not known to 25 m). The
    /// track score's picture area and clutter cells follow the range at every scale.
    pub fn scaled_to_range(&self, range_m: f64) -> TrackerConfig {
        let k = (range_m / REFERENCE_RANGE_M).clamp(0.0, 1.0);
        let base = TrackerConfig::default();
        let half_pulse_m = 0.5 * PULSE_FRACTION_OF_RANGE * range_m;
        TrackerConfig {
            sigma_range_m: (base.sigma_range_m * k).max(MIN_SIGMA_M).max(half_pulse_m),
            sigma_glint_m: (base.sigma_glint_m * k).max(MIN_SIGMA_M),
            picture_range_m: range_m,
            clutter_cell_m: range_m / CLUTTER_CELLS_PER_RANGE,
            ..self.clone()
        }
    }

    /// Measurement variance per axis, m², at `range_m`: (along the line of sight, across it).
    pub(super) fn measurement_variance_m2(&self, range_m: f64) -> (f64, f64) {
        let var_r = self.sigma_range_m.powi(2) + self.sigma_glint_m.powi(2);
        let var_cross = (range_m * self.sigma_bearing_deg.to_radians()).powi(2) + self.sigma_glint_m.powi(2);
        (var_r, var_cross)
    }

    /// Kalata's steady-state (α, β) at `range_m`: the tracking index from the scan's
    /// acceleration γT² against the mean of the two axes' noise.
    pub(super) fn steady_gains(&self, range_m: f64) -> (f64, f64) {
        let (var_along_m2, var_across_m2) = self.measurement_variance_m2(range_m);
        let sigma_w_m = (0.5 * (var_along_m2 + var_across_m2)).sqrt();
        kalata_gains(self.gamma_ms2 * self.scan_s.powi(2) / sigma_w_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_range_noise_grows_with_range_and_glint_adds_to_both() {
        let c = TrackerConfig {
            sigma_range_m: 20.0,
            sigma_bearing_deg: 0.2,
            sigma_glint_m: 10.0,
            ..TrackerConfig::default()
        };
        let (along_m2, across_m2) = c.measurement_variance_m2(5000.0);
        assert_eq!(along_m2, 400.0 + 100.0);
        assert!((across_m2 - ((5000.0 * 0.2f64.to_radians()).powi(2) + 100.0)).abs() < 1e-9);
        let (_, near_m2) = c.measurement_variance_m2(500.0);
        assert!(near_m2 < across_m2);
    }

    #[test]
    fn steady_gains_fall_as_the_noise_grows() {
        let c = TrackerConfig::default();
        let (near_alpha, _) = c.steady_gains(1000.0);
        let (far_alpha, _) = c.steady_gains(20_000.0);
        // more noise, smaller tracking index, more smoothing
        assert!(far_alpha < near_alpha, "{far_alpha} {near_alpha}");
        let (along_m2, across_m2) = c.measurement_variance_m2(1000.0);
        let lambda = c.gamma_ms2 * c.scan_s.powi(2) / (0.5 * (along_m2 + across_m2)).sqrt();
        assert_eq!(c.steady_gains(1000.0), kalata_gains(lambda));
    }
}
