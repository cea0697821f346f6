//! The sea's current and the speed log's scale error, learned from GNSS against the water track
//! while GNSS is trusted.
//!
//! Ground velocity from GNSS is the water velocity (gyro heading, log speed) plus the current;
//! a log that reads a few per cent wrong adds a part that grows with the speed, along the
//! heading. Taken together as an *apparent current* (ground minus water velocity), a log 5 %
//! low at 10 kn looks like 0.5 kn of current that becomes 0.25 kn when the ship slows to 5 kn —
//! a step the drift detector would take for a spoofer. So the apparent current z is modelled
//! as z = c + k·w, with c = (east, north) the current and k the log's scale error, w the water
//! velocity, in a small Kalman filter: c moves on at a rate of change that is itself a random
//! walk (a tidal stream turns smoothly, at up to 1.5 kn an hour at springs in Gyeonggi Bay, and
//! the ship meets the stream's changes along the route smoothly too: followed without lag), k a
//! much slower walk with a prior of ±3 % (IMO A.824 allows 2 %), observable only when the ship
//! changes speed or heading. What the filter cannot explain is the residual the drift detector
//! (`gnss.rs`) judges: a spoofer's pull starts as a step, which a smooth stream never makes.
//! While GNSS is lost, [`CurrentFilter::forecast`] holds the current, with the
//! uncertainty the model gives it.

use crate::core::geo::{EastNorth, KN_MS};

/// σ of the apparent current a single fix gives (GNSS velocity noise and the heading's), m/s.
const MEASUREMENT_SIGMA_MS: f64 = 0.2 * KN_MS;
/// The current's own random walk, (m/s)² per second: 0.05 kn in ten minutes, σ.
const CURRENT_WALK_M2S3: f64 = (0.05 * KN_MS) * (0.05 * KN_MS) / 600.0;
/// The random walk of the current's rate of change, (m/s²)² per second: the rate may change by
/// 1 kn/h in half an hour, σ (a spring tide's rate of change swings through ±1.5 kn/h in six
/// hours; the ship's passage through the stream's changes along the route adds to it).
const RATE_WALK_M2S5: f64 = (KN_MS / 3600.0) * (KN_MS / 3600.0) / 1800.0;
/// The log's scale error's random walk per second: 1 % in an hour, σ.
const SCALE_WALK_PER_S: f64 = 0.01 * 0.01 / 3600.0;
/// The log's scale error before anything is learned, σ.
const SCALE_PRIOR: f64 = 0.03;
/// The current before anything is learned, σ, m/s: 3 kn.
const CURRENT_PRIOR_MS: f64 = 3.0 * KN_MS;
/// Its rate of change before anything is learned, σ, m/s²: 2 kn/h.
const RATE_PRIOR_MS2: f64 = 2.0 * KN_MS / 3600.0;
/// An hour's spread of the sea holds few independent eddy crossings (one takes about a quarter
/// hour at full speed): the variance it gives, four of them, is raised to its upper one-σ bound.
const SPREAD_UPPER: f64 = 2.4;
/// The longest prediction step taken at once (a gap in the feed), s.
const MAX_STEP_S: f64 = 60.0;

/// States: current east, north (m/s), its rate of change east, north (m/s²), log scale error.
const N: usize = 5;
type Mat = [[f64; N]; N];

/// The filter: state and covariance. Five states and a two-dimensional measurement: written
/// out, not worth a matrix crate.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentFilter {
    x: [f64; N],
    p: Mat,
    /// Time of the last measurement, seconds (any epoch).
    last_s: Option<f64>,
    /// Measurements taken.
    pub updates: u64,
    /// The apparent currents measured, in minute windows, to judge the sea's wander by.
    sea: walk::SeaWalk,
    /// The walks of the current ((m/s)² per metre sailed) and of its rate of change (m⁻¹ s⁻²,
    /// which at speed v is a walk of v³ times it per second) the windows show, once judged.
    walk_per_m: Option<(f64, f64)>,
    /// What [`CurrentFilter::current_walk`] gives: the judged walk per metre at the speed now,
    /// never below the model's own.
    current_walk_m2s3: f64,
    /// The same of the rate of change's walk, (m/s²)² per second.
    rate_walk_m2s5: f64,
}

mod walk;

/// The filter's estimate alone — state, covariance, time, count — without the sea's windows:
/// what a doubted step's learning is undone to (`gnss::step`), small enough to keep a fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    x: [f64; N],
    p: Mat,
    last_s: Option<f64>,
    updates: u64,
}

impl Default for CurrentFilter {
    fn default() -> Self {
        let mut p = [[0.0; N]; N];
        let priors = [CURRENT_PRIOR_MS, CURRENT_PRIOR_MS, RATE_PRIOR_MS2, RATE_PRIOR_MS2, SCALE_PRIOR];
        for (i, s) in priors.into_iter().enumerate() {
            p[i][i] = s * s;
        }
        CurrentFilter {
            x: [0.0; N],
            p,
            last_s: None,
            updates: 0,
            sea: Default::default(),
            walk_per_m: None,
            current_walk_m2s3: CURRENT_WALK_M2S3,
            rate_walk_m2s5: RATE_WALK_M2S5,
        }
    }
}

/// A current as the filter knows it `ahead_s` after its last measurement, with its uncertainty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentForecast {
    pub current: EastNorth,
    /// σ of each axis (the larger of the two), m/s.
    pub sigma_ms: f64,
}

impl CurrentFilter {
    /// The estimate as it is now, to [`CurrentFilter::restore`] later.
    pub fn estimate(&self) -> Estimate {
        Estimate {
            x: self.x,
            p: self.p,
            last_s: self.last_s,
            updates: self.updates,
        }
    }

    /// Goes back to an earlier estimate; what the sea's windows saw since is kept.
    pub fn restore(&mut self, e: &Estimate) {
        self.x = e.x;
        self.p = e.p;
        self.last_s = e.last_s;
        self.updates = e.updates;
    }

    /// The current, m/s east/north.
    pub fn current(&self) -> EastNorth {
        EastNorth::new(self.x[0], self.x[1])
    }

    /// How fast the current is changing, m/s per second east/north.
    pub fn rate(&self) -> EastNorth {
        EastNorth::new(self.x[2], self.x[3])
    }

    /// The log's scale error: true speed through the water = (1 + this) × the log's reading.
    pub fn log_scale_error(&self) -> f64 {
        self.x[4]
    }

    /// σ of the log's scale error.
    pub fn log_scale_sigma(&self) -> f64 {
        self.p[4][4].sqrt()
    }

    /// The current `ahead_s` after the last measurement, with the uncertainty the filter's own
    /// model gives it by then. It is held, not carried on at its learned rate of change: in
    /// water that eddies, the rate of the last minutes misleads over a quarter of an hour (the
    /// jamming drill over 20 seeds, DR error after 16 min: held 120–448 m, carried on 20–704 m);
    /// the rate it leaves out is counted in the uncertainty instead, all of it no more than the
    /// sea has been seen to spread (`held_error_cap`).
    pub fn forecast(&self, ahead_s: f64) -> CurrentForecast {
        let t = ahead_s.max(0.0);
        let current = self.current();
        let cap = self.held_error_cap(t);
        let axis = |i: usize| {
            let (pc, pcr, pr) = (self.p[i][i], self.p[i][i + 2], self.p[i + 2][i + 2]);
            let held = 2.0 * t * pcr + t * t * pr + (self.x[i + 2] * t).powi(2) + self.current_walk() * t + self.rate_walk_m2s5 * t.powi(3) / 3.0;
            pc + held.min(cap)
        };
        CurrentForecast {
            current,
            sigma_ms: axis(0).max(axis(1)).max(0.0).sqrt(),
        }
    }

    /// Opens the uncertainty of the current's rate of change by `sigma_ms2` (m/s²) on each axis:
    /// the ship now meets the sea's changes at another rate (a change of her velocity).
    pub fn loosen_rate(&mut self, sigma_ms2: f64) {
        self.p[2][2] += sigma_ms2 * sigma_ms2;
        self.p[3][3] += sigma_ms2 * sigma_ms2;
    }

    /// Opens the current's uncertainty by `sigma_ms` (m/s) on each axis: something changed it
    /// that the model does not know (a turn: leeway and gyro errors move with the heading; an
    /// outage). The sea's wander is not judged across it.
    pub fn loosen(&mut self, sigma_ms: f64) {
        self.sea.new_stretch();
        self.p[0][0] += sigma_ms * sigma_ms;
        self.p[1][1] += sigma_ms * sigma_ms;
    }

    /// The random walk of the current that this sea needs, (m/s)² per second: the model's own,
    /// or more where the measurements of the last hour show the sea wandering more than a
    /// steady rate of change explains (eddies, a stream that changes along the route faster
    /// than a tide turns), judged per metre sailed and apart from the receiver's noise
    /// (the `walk` module), at the speed now. What cannot be learned is at least measured.
    pub fn current_walk(&self) -> f64 {
        self.current_walk_m2s3
    }

    /// Whether the sea's wander has been judged yet: until it has, the filter follows at the
    /// model's own walk, which eddying water outruns.
    pub fn walk_judged(&self) -> bool {
        self.walk_per_m.is_some()
    }

    /// σ (the larger axis) of the velocity error dead reckoning makes `ahead_s` after the last
    /// measurement with water velocity `water` (m/s): the current's forecast error and the log's
    /// scale error together, with their correlation (on a steady heading and speed the filter
    /// cannot tell them apart, and need not: their sum is what it knows well).
    pub fn velocity_sigma_ms(&self, ahead_s: f64, water: EastNorth) -> f64 {
        let t = ahead_s.max(0.0);
        let h = [[1.0, 0.0, t, 0.0, water.east_m], [0.0, 1.0, 0.0, t, water.north_m]];
        let h0 = [[1.0, 0.0, 0.0, 0.0, water.east_m], [0.0, 1.0, 0.0, 0.0, water.north_m]];
        let v = |h: &[[f64; N]; 2], a: usize, b: usize| (0..N).map(|i| (0..N).map(|j| h[a][i] * self.p[i][j] * h[b][j]).sum::<f64>()).sum::<f64>();
        let q = self.current_walk() * t + self.rate_walk_m2s5 * t.powi(3) / 3.0;
        // the held current leaves its rate of change out: a bias that grows with the time
        let (re, rn) = (self.x[2] * t, self.x[3] * t);
        let (a0, b0, c0) = (v(&h0, 0, 0), v(&h0, 0, 1), v(&h0, 1, 1));
        // what holding the current adds, no more than the sea has been seen to wander (a mix of
        // the two covariances, so still one)
        let (ga, gb, gc) = (v(&h, 0, 0) - a0 + q + re * re, v(&h, 0, 1) - b0 + re * rn, v(&h, 1, 1) - c0 + q + rn * rn);
        let shrink = (self.held_error_cap(t) / ga.max(gc).max(f64::MIN_POSITIVE)).min(1.0);
        let (a, b, c) = (a0 + ga * shrink, b0 + gb * shrink, c0 + gc * shrink);
        // the larger eigenvalue of [[a, b], [b, c]]
        let larger = (a + c) / 2.0 + (((a - c) / 2.0).powi(2) + b * b).sqrt();
        larger.max(0.0).sqrt()
    }

    /// The most that holding the current for `held_s` can add to its error variance per axis,
    /// (m/s)²: the current then and later are both the sea's, which has been seen to spread
    /// this much over the last hour (twice its variance, raised to its upper bound), never less
    /// than the model's own walk makes in an hour; unbounded until it has been seen. Held for
    /// longer than the hour seen, a tide's ramp goes on beyond what the hour spread: the cap
    /// grows with the square of the time beyond it.
    fn held_error_cap(&self, held_s: f64) -> f64 {
        let floor = CURRENT_WALK_M2S3 * 3600.0;
        let beyond = (held_s / walk::KEPT_S).max(1.0).powi(2);
        self.sea
            .spread_m2s2(self.x[4])
            .map_or(f64::INFINITY, |v| (2.0 * SPREAD_UPPER * v).max(floor) * beyond)
    }

    /// The apparent current the filter expects for water velocity `water` (m/s).
    pub fn expected(&self, water: EastNorth) -> EastNorth {
        self.current() + water * self.x[4]
    }

    /// Carries the state to `t_s`: the current moves on at its rate; the random walks grow the
    /// covariance.
    pub fn predict(&mut self, t_s: f64) {
        let dt = self.last_s.map_or(0.0, |l| (t_s - l).clamp(0.0, MAX_STEP_S));
        self.last_s = Some(t_s);
        if dt == 0.0 {
            return;
        }
        // F = I with c += r dt
        let mut f = identity();
        f[0][2] = dt;
        f[1][3] = dt;
        self.x[0] += self.x[2] * dt;
        self.x[1] += self.x[3] * dt;
        let mut p = mul(&mul(&f, &self.p), &transpose(&f));
        for i in 0..2 {
            // white noise on the rate, integrated: the discrete Q of a constant-velocity model
            // the walk this sea has shown: eddies need it to be followed, or they read as a pull
            let qr = self.rate_walk_m2s5;
            p[i][i] += qr * dt.powi(3) / 3.0 + self.current_walk_m2s3 * dt;
            p[i][i + 2] += qr * dt * dt / 2.0;
            p[i + 2][i] += qr * dt * dt / 2.0;
            p[i + 2][i + 2] += qr * dt;
        }
        p[4][4] += SCALE_WALK_PER_S * dt;
        self.p = p;
    }

    /// The innovation of an apparent current `z` seen with water velocity `water` (m/s).
    pub fn innovation(&self, z: EastNorth, water: EastNorth) -> EastNorth {
        z - self.expected(water)
    }

    /// Takes the apparent current `z` seen at `t_s` with water velocity `water`.
    pub fn update(&mut self, t_s: f64, z: EastNorth, water: EastNorth) {
        self.update_with(t_s, z, water, true);
    }

    /// [`CurrentFilter::update`], learning the log's scale error only when `learn_scale` (a
    /// "consider" state otherwise: its uncertainty is kept and counted, its value left alone).
    pub fn update_with(&mut self, t_s: f64, z: EastNorth, water: EastNorth, learn_scale: bool) {
        self.predict(t_s);
        // H = [[1, 0, 0, 0, w_e], [0, 1, 0, 0, w_n]]
        let h = [[1.0, 0.0, 0.0, 0.0, water.east_m], [0.0, 1.0, 0.0, 0.0, water.north_m]];
        let p = self.p;
        // P Hᵀ (N × 2)
        let mut pht = [[0.0; 2]; N];
        for (i, row) in pht.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (0..N).map(|k| p[i][k] * h[j][k]).sum();
            }
        }
        // S = H P Hᵀ + R (2 × 2), and its inverse
        let r = MEASUREMENT_SIGMA_MS * MEASUREMENT_SIGMA_MS;
        let s = |a: usize, b: usize| (0..N).map(|k| h[a][k] * pht[k][b]).sum::<f64>() + if a == b { r } else { 0.0 };
        let (s00, s01, s10, s11) = (s(0, 0), s(0, 1), s(1, 0), s(1, 1));
        let det = s00 * s11 - s01 * s10;
        if det.abs() < 1e-18 {
            return;
        }
        let s_inv = [[s11 / det, -s01 / det], [-s10 / det, s00 / det]];
        // K = P Hᵀ S⁻¹ (N × 2)
        let mut k = [[0.0; 2]; N];
        for (i, row) in k.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = pht[i][0] * s_inv[0][j] + pht[i][1] * s_inv[1][j];
            }
        }
        if !learn_scale {
            k[4] = [0.0, 0.0];
        }
        let nu = self.innovation(z, water);
        let closed = self.sea.add(t_s, z, water, (z + water).norm_m());
        for (i, x) in self.x.iter_mut().enumerate() {
            *x += k[i][0] * nu.east_m + k[i][1] * nu.north_m;
        }
        // Joseph form, P = (I − K H) P (I − K H)ᵀ + K R Kᵀ: right for any gain, the one with
        // the scale's row left out too; kept symmetric against rounding
        let mut ikh = identity();
        for (i, row) in ikh.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v -= k[i][0] * h[0][j] + k[i][1] * h[1][j];
            }
        }
        let mut next = mul(&mul(&ikh, &p), &transpose(&ikh));
        for (i, row) in next.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v += r * (k[i][0] * k[j][0] + k[i][1] * k[j][1]);
            }
        }
        for i in 0..N {
            for j in 0..N {
                self.p[i][j] = 0.5 * (next[i][j] + next[j][i]);
            }
        }
        self.updates += 1;
        if closed {
            self.walk_per_m = self.sea.judged_walks_per_m(self.x[4]).or(self.walk_per_m);
        }
        if let Some((q, qr)) = self.walk_per_m {
            let v_ms = (z + water).norm_m();
            self.current_walk_m2s3 = (q * v_ms).max(CURRENT_WALK_M2S3);
            self.rate_walk_m2s5 = (qr * v_ms.powi(3)).max(RATE_WALK_M2S5);
        }
    }
}

fn identity() -> Mat {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

fn mul(a: &Mat, b: &Mat) -> Mat {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..N).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn transpose(a: &Mat) -> Mat {
    let mut m = [[0.0; N]; N];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[j][i];
        }
    }
    m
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
