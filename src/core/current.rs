//! The sea's current and the speed log's scale error, learned from GNSS against the water track
//! while GNSS is trusted.
//!
//! Ground velocity from GNSS is the water velocity (gyro heading, log speed) plus the current;
//! a log that reads a few per cent wrong adds a part that grows with the speed, along the
//! heading. Taken together as an *apparent current* (ground minus water velocity), a log 5 %
//! low at 10 kn looks like 0.5 kn of current that becomes 0.25 kn when the ship slows to 5 kn —
//! a step the drift detector would take for a spoofer. So the apparent current z is modelled
//! as z = c + k·w, with c = (east, north) the current and k the log's scale error, w the water
//! velocity, in a small Kalman filter: c a random walk that follows a real current changing
//! along a fjord or with the tide (time constant about a minute at 1 Hz, a tide turning at 3 kn
//! an hour followed within 0.06 kn), k a much slower one with a prior of ±3 % (IMO A.824 allows
//! 2 %), observable only when the ship changes speed or heading. What the filter cannot
//! explain is the residual the drift detector (`gnss.rs`) judges.

use crate::core::geo::{EastNorth, KN_MS};

/// σ of the apparent current a single fix gives (GNSS velocity noise and the heading's), m/s.
const MEASUREMENT_SIGMA_MS: f64 = 0.2 * KN_MS;
/// The current's random walk, (m/s)² per second: 0.08 kn in ten minutes, σ.
const CURRENT_WALK_M2S3: f64 = (0.08 * KN_MS) * (0.08 * KN_MS) / 600.0;
/// The log's scale error's random walk per second: 1 % in an hour, σ.
const SCALE_WALK_PER_S: f64 = 0.01 * 0.01 / 3600.0;
/// The log's scale error before anything is learned, σ.
const SCALE_PRIOR: f64 = 0.03;
/// The current before anything is learned, σ, m/s: 3 kn.
const CURRENT_PRIOR_MS: f64 = 3.0 * KN_MS;
/// The longest prediction step taken at once (a gap in the feed), s.
const MAX_STEP_S: f64 = 60.0;

/// The filter: state (current east, current north, log scale error) and its covariance. Three
/// states and a two-dimensional measurement: written out, not worth a matrix crate.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentFilter {
    x: [f64; 3],
    p: [[f64; 3]; 3],
    /// Time of the last measurement, seconds (any epoch).
    last_s: Option<f64>,
    /// Measurements taken.
    pub updates: u64,
}

impl Default for CurrentFilter {
    fn default() -> Self {
        let (c2, k2) = (CURRENT_PRIOR_MS * CURRENT_PRIOR_MS, SCALE_PRIOR * SCALE_PRIOR);
        CurrentFilter {
            x: [0.0; 3],
            p: [[c2, 0.0, 0.0], [0.0, c2, 0.0], [0.0, 0.0, k2]],
            last_s: None,
            updates: 0,
        }
    }
}

impl CurrentFilter {
    /// The current, m/s east/north.
    pub fn current(&self) -> EastNorth {
        EastNorth::new(self.x[0], self.x[1])
    }

    /// The log's scale error: true speed through the water = (1 + this) × the log's reading.
    pub fn log_scale_error(&self) -> f64 {
        self.x[2]
    }

    /// The apparent current the filter expects for water velocity `water` (m/s).
    pub fn expected(&self, water: EastNorth) -> EastNorth {
        self.current() + water * self.x[2]
    }

    /// Carries the state to `t_s` (the random walks grow the covariance).
    pub fn predict(&mut self, t_s: f64) {
        let dt = self.last_s.map_or(0.0, |l| (t_s - l).clamp(0.0, MAX_STEP_S));
        for (i, q) in [CURRENT_WALK_M2S3, CURRENT_WALK_M2S3, SCALE_WALK_PER_S].into_iter().enumerate() {
            self.p[i][i] += q * dt;
        }
        self.last_s = Some(t_s);
    }

    /// The innovation of an apparent current `z` seen with water velocity `water` (m/s).
    pub fn innovation(&self, z: EastNorth, water: EastNorth) -> EastNorth {
        z - self.expected(water)
    }

    /// Takes the apparent current `z` seen at `t_s` with water velocity `water`.
    pub fn update(&mut self, t_s: f64, z: EastNorth, water: EastNorth) {
        self.predict(t_s);
        // H = [[1, 0, w_e], [0, 1, w_n]]
        let h = [[1.0, 0.0, water.east_m], [0.0, 1.0, water.north_m]];
        let p = self.p;
        // P Hᵀ (3 × 2)
        let mut pht = [[0.0; 2]; 3];
        for (i, row) in pht.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (0..3).map(|k| p[i][k] * h[j][k]).sum();
            }
        }
        // S = H P Hᵀ + R (2 × 2), and its inverse
        let r = MEASUREMENT_SIGMA_MS * MEASUREMENT_SIGMA_MS;
        let s = |a: usize, b: usize| (0..3).map(|k| h[a][k] * pht[k][b]).sum::<f64>() + if a == b { r } else { 0.0 };
        let (s00, s01, s10, s11) = (s(0, 0), s(0, 1), s(1, 0), s(1, 1));
        let det = s00 * s11 - s01 * s10;
        if det.abs() < 1e-18 {
            return;
        }
        let s_inv = [[s11 / det, -s01 / det], [-s10 / det, s00 / det]];
        // K = P Hᵀ S⁻¹ (3 × 2)
        let mut k = [[0.0; 2]; 3];
        for (i, row) in k.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = pht[i][0] * s_inv[0][j] + pht[i][1] * s_inv[1][j];
            }
        }
        let nu = self.innovation(z, water);
        for (i, x) in self.x.iter_mut().enumerate() {
            *x += k[i][0] * nu.east_m + k[i][1] * nu.north_m;
        }
        // P = (I − K H) P, kept symmetric against rounding
        let mut next = [[0.0; 3]; 3];
        for (i, row) in next.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                let ikh = |a: usize, b: usize| (if a == b { 1.0 } else { 0.0 }) - k[a][0] * h[0][b] - k[a][1] * h[1][b];
                *v = (0..3).map(|m| ikh(i, m) * p[m][j]).sum();
            }
        }
        for i in 0..3 {
            for j in 0..3 {
                self.p[i][j] = 0.5 * (next[i][j] + next[j][i]);
            }
        }
        self.updates += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds `seconds` of 1 Hz apparent currents for a ship whose water velocity is `water(s)`,
    /// in a current `current(s)`, with a log reading `scale_error` wrong.
    fn feed(f: &mut CurrentFilter, from_s: u32, seconds: u32, water: impl Fn(u32) -> EastNorth, current: impl Fn(u32) -> EastNorth, scale_error: f64) -> f64 {
        let mut worst: f64 = 0.0;
        for s in from_s..from_s + seconds {
            // the log reads low: the water velocity it gives is the true one / (1 + error)
            let measured_water = water(s) * (1.0 / (1.0 + scale_error));
            let z = water(s) + current(s) - measured_water;
            worst = worst.max(f.innovation(z, measured_water).norm_m() / KN_MS);
            f.update(s as f64, z, measured_water);
        }
        worst
    }

    #[test]
    fn a_log_reading_five_per_cent_low_is_learned_once_the_ship_changes_speed() {
        let mut f = CurrentFilter::default();
        let current = |_| EastNorth::from_polar(0.4 * KN_MS, 110.0);
        let fast = |_| EastNorth::from_polar(10.0 * KN_MS, 30.0);
        let slow = |_| EastNorth::from_polar(5.0 * KN_MS, 30.0);
        feed(&mut f, 0, 900, fast, current, 0.05);
        // the slow-down is a step in the apparent current; the filter puts it down to the log
        let worst_after_slowing = feed(&mut f, 900, 600, slow, current, 0.05);
        feed(&mut f, 1500, 600, fast, current, 0.05);
        let tail = feed(&mut f, 2100, 300, slow, current, 0.05);
        assert!((f.log_scale_error() - 0.05).abs() < 0.01, "scale error {}", f.log_scale_error());
        assert!((f.current() - current(0)).norm_m() / KN_MS < 0.05, "current {:?}", f.current());
        assert!(tail < 0.05, "still {tail:.3} kn unexplained after learning the log");
        assert!(worst_after_slowing < 0.3, "{worst_after_slowing}");
    }

    #[test]
    fn a_current_that_turns_with_the_tide_is_followed() {
        let mut f = CurrentFilter::default();
        let water = |_| EastNorth::from_polar(8.0 * KN_MS, 200.0);
        // 1.5 kn of flood easing to slack and turning to ebb over an hour: 3 kn an hour
        let tide = |s: u32| EastNorth::from_polar(1.5 * KN_MS * (1.0 - 2.0 * s as f64 / 3600.0), 45.0);
        feed(&mut f, 0, 600, water, tide, 0.0);
        let lag = feed(&mut f, 600, 3000, water, tide, 0.0);
        assert!(lag < 0.06, "the ramp left {lag:.3} kn unexplained");
    }
}
