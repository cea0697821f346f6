//! Gates: the rectangular range/bearing window of seed 002 eq. 1–4 and the 10-step table.
//!
//! RWMIN/RWMAX = D* ∓ (3√P_r + √(γ²T⁴/3)), BWMIN/BWMAX = B* ∓ (3√P_az + √(γ²T⁴/3)/D*), with
//! D*, B* the predicted range and bearing, P the prediction variances and γ the standard
//! deviation of the target's acceleration. Two choices where the paper is vague, said here:
//! P is the *innovation* variance (prediction plus measurement, glint included, in metres) —
//! a gate on the prediction alone would cut off good plots of a well-settled track — and the
//! window is scaled by the track's step in the 10-step table ([`GATE_STEPS`]): a new track
//! starts at the largest step, shrinks one step per hit, grows one per miss, and is lost when
//! it would grow beyond the largest.

use crate::core::geo::wrap_180;

/// Window scale of each gate step, smallest first.
pub const GATE_STEPS: [f64; 10] = [1.0, 1.12, 1.26, 1.42, 1.6, 1.8, 2.05, 2.35, 2.7, 3.1];

/// The step after a hit: one smaller, down to the smallest.
pub fn step_after_hit(step: usize) -> usize {
    step.saturating_sub(1)
}

/// The step after a miss: one larger, up to the largest; and whether the gate would have
/// grown past the largest, which loses the track.
pub fn step_after_miss(step: usize) -> (usize, bool) {
    let grown = step + 1;
    (grown.min(GATE_STEPS.len() - 1), grown >= GATE_STEPS.len())
}

/// A range/bearing window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate {
    pub range_m: f64,
    pub bearing_deg: f64,
    pub half_range_m: f64,
    pub half_bearing_deg: f64,
    /// Innovation standard deviations, for the statistical distance of eq. 6.
    pub sigma_range_m: f64,
    pub sigma_bearing_deg: f64,
}

impl Gate {
    /// Eq. 1–4 at gate step `step` (0 = smallest).
    pub fn new(range_m: f64, bearing_deg: f64, var_range_m2: f64, var_bearing_rad2: f64, gamma_ms2: f64, scan_s: f64, step: usize) -> Gate {
        let accel_m = (gamma_ms2 * gamma_ms2 * scan_s.powi(4) / 3.0).sqrt();
        let k = GATE_STEPS[step.min(GATE_STEPS.len() - 1)];
        let half_range_m = k * (3.0 * var_range_m2.sqrt() + accel_m);
        let half_bearing_rad = k * (3.0 * var_bearing_rad2.sqrt() + accel_m / range_m.max(50.0));
        Gate {
            range_m,
            bearing_deg,
            half_range_m,
            half_bearing_deg: half_bearing_rad.to_degrees().min(180.0),
            sigma_range_m: var_range_m2.sqrt().max(1e-3),
            sigma_bearing_deg: var_bearing_rad2.sqrt().to_degrees().max(1e-6),
        }
    }

    /// The same window `k` times larger (the acceleration window around a firm track's gate).
    pub fn scaled(&self, k: f64) -> Gate {
        Gate {
            half_range_m: self.half_range_m * k,
            half_bearing_deg: (self.half_bearing_deg * k).min(180.0),
            ..*self
        }
    }

    /// The innovation's σ across the line of sight, metres.
    pub fn sigma_across_m(&self) -> f64 {
        self.sigma_bearing_deg.to_radians() * self.range_m.max(1.0)
    }

    pub fn contains(&self, range_m: f64, bearing_deg: f64) -> bool {
        (range_m - self.range_m).abs() <= self.half_range_m && wrap_180(bearing_deg - self.bearing_deg).abs() <= self.half_bearing_deg
    }

    /// Statistical distance D² of eq. 6 (differences, not differences of squares, as the
    /// paper's typesetting has it).
    pub fn distance2(&self, range_m: f64, bearing_deg: f64) -> f64 {
        ((range_m - self.range_m) / self.sigma_range_m).powi(2) + (wrap_180(bearing_deg - self.bearing_deg) / self.sigma_bearing_deg).powi(2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equations_1_to_4() {
        // P_r = 400 m², P_az = (0.2°)², gamma 0.5 m/s², T = 2.5 s, at 5000 m, smallest step
        let g = Gate::new(5000.0, 90.0, 400.0, 0.2f64.to_radians().powi(2), 0.5, 2.5, 0);
        let accel = (0.25 * 2.5f64.powi(4) / 3.0).sqrt();
        assert!((g.half_range_m - (60.0 + accel)).abs() < 1e-9);
        assert!((g.half_bearing_deg - (0.6 + (accel / 5000.0).to_degrees())).abs() < 1e-9);
        assert!(g.contains(5000.0 + 60.0, 90.5) && !g.contains(5000.0 + 70.0, 90.0));
        assert!(!g.contains(5000.0, 90.0 + 0.65));
        // bearing wraps through north
        let n = Gate::new(5000.0, 359.9, 400.0, 0.2f64.to_radians().powi(2), 0.5, 2.5, 0);
        assert!(n.contains(5000.0, 0.3));
        // larger steps are larger windows
        let big = Gate::new(5000.0, 90.0, 400.0, 0.2f64.to_radians().powi(2), 0.5, 2.5, 9);
        assert!((big.half_range_m / g.half_range_m - 3.1).abs() < 1e-9);
        assert!(GATE_STEPS.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn a_hit_shrinks_the_gate_a_miss_grows_it_and_beyond_the_largest_is_lost() {
        assert_eq!(step_after_hit(4), 3);
        assert_eq!(step_after_hit(0), 0);
        assert_eq!(step_after_miss(4), (5, false));
        assert_eq!(step_after_miss(GATE_STEPS.len() - 2), (GATE_STEPS.len() - 1, false));
        assert_eq!(step_after_miss(GATE_STEPS.len() - 1), (GATE_STEPS.len() - 1, true));
    }
}
