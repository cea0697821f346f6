//! The alpha-beta filter of seed 002 (eq. 7–25) with Kalata's steady-state gains and a
//! growing-memory start.
//!
//! Model (eq. 7–10): x(k+1) = F x(k) + v, z = H x + w, F = [[1, T], [0, 1]], H = [1, 0].
//! Predict x⁻ = x + T v; update x = x⁻ + α (z − x⁻), v = v + (β/T)(z − x⁻) (eq. 24).
//!
//! **Gains.** Kalata's tracking index λ = σ_a T² / σ_w (process noise σ_a as an acceleration,
//! measurement noise σ_w) gives r = (4 + λ − √(λ² + 8λ))/4, α = 1 − r², β = 2(1 − r)²
//! (the steady state of eq. 15–21; β²/(1 − α) = λ²). A fresh track would take tens of scans to
//! settle on those small gains, so the filter starts with the **growing-memory** (least-squares)
//! gains α_n = 2(2n+1)/((n+1)(n+2)), β_n = 6/((n+1)(n+2)) and switches to the steady state once
//! the gain falls to α_ss. With equal scan intervals and no prior (below) this start is the
//! least-squares straight-line fit of all plots so far, which is why the 1-minute trend is ready
//! in time; with the prior it is that fit regularised toward rest.
//!
//! **A velocity prior.** Two plots a scan apart give a velocity with the noise of both over one
//! scan: at 6 NM, σ 38 m in range makes ±21 m/s (±42 kn), and the least-squares line believes
//! it. A ship's speed is known better than that before any plot is seen, so the start is the
//! least-squares fit *with a prior* on the velocity — zero over ground, with σ per axis
//! [`TrackerConfig::typical_speed_kn`](super::TrackerConfig::typical_speed_kn) (the same reach
//! the second plot is scored with), or a knot for two echoes that held still. That is the
//! Kalman filter of the same model without process noise, started from P = diag(σ_w², σ_v²);
//! its gains are worked out with the nominal scan period ([`prior_gains`]) and tend to the
//! growing-memory gains as the prior is forgotten (an infinite prior gives them exactly). The
//! paper's range/bearing filters (`FilterFrame::Polar`) start without it: their rates are
//! relative to own ship, whose motion a new track is not given, so rest is not zero there.
//!
//! **Manoeuvres.** When an innovation falls outside the acceleration window (seed 002: "a
//! pre-set window to judge whether the target accelerated"), the gains switch to the manoeuvre
//! pair — the growing memory restarts from [`MANOEUVRE_RESTART_N`] — so the filter forgets the
//! old leg within a few scans instead of dragging the old course for minutes.
//!
//! Unequal scan intervals (a plot taken earlier or later in the sweep) are handled by using
//! the actual Δt in the prediction and in β/Δt.

use serde::Serialize;

/// Growing memory restarts here after a detected manoeuvre: n = 2, as if the track were two
/// plots old — the next gains are α = 0.83, β = 0.5, so the old leg's velocity is soon gone,
/// while the gate stays finite (a restart to n = 1 would make the prediction variance infinite).
pub const MANOEUVRE_RESTART_N: u32 = 2;

/// Steady-state gains from the tracking index λ (Kalata).
pub fn kalata_gains(lambda: f64) -> (f64, f64) {
    let r = (4.0 + lambda - (lambda * lambda + 8.0 * lambda).sqrt()) / 4.0;
    (1.0 - r * r, 2.0 * (1.0 - r) * (1.0 - r))
}

/// Growing-memory (least-squares) gains after `n` earlier updates (n = 0 for the first plot).
pub fn growing_memory_gains(n: u32) -> (f64, f64) {
    let n = n as f64;
    (2.0 * (2.0 * n + 1.0) / ((n + 1.0) * (n + 2.0)), 6.0 / ((n + 1.0) * (n + 2.0)))
}

/// Gains after `n` earlier updates (n = 0 for the first plot) of the least-squares start with a
/// zero-mean prior on the velocity of variance `prior_ratio` in units of (σ_w / T)²: the Kalman
/// recursion of the constant-velocity model without process noise, scan period T = 1, from
/// P = diag(1, prior_ratio) after the first plot.
pub fn prior_gains(n: u32, prior_ratio: f64) -> (f64, f64) {
    if n == 0 {
        return (1.0, 0.0);
    }
    // P after the first plot, in units of σ_w² (position) and (σ_w/T)² (velocity)
    let (mut p11, mut p12, mut p22) = (1.0, 0.0, prior_ratio);
    let mut gains = (1.0, 0.0);
    for _ in 0..n {
        let (m11, m12, m22) = (p11 + 2.0 * p12 + p22, p12 + p22, p22);
        let (a, b) = (m11 / (m11 + 1.0), m12 / (m11 + 1.0));
        (p11, p12, p22) = (a, b, m22 - b * m12);
        gains = (a, b);
    }
    gains
}

/// One coordinate's alpha-beta filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AlphaBeta {
    pub x: f64,
    pub v: f64,
    /// Updates so far (the growing-memory index).
    pub n: u32,
    pub alpha_ss: f64,
    pub beta_ss: f64,
    /// The start's velocity prior, its variance in units of (σ_w / T)² ([`prior_gains`]); `None`
    /// after a manoeuvre (the old leg's velocity says nothing of the new one) or for plain
    /// growing memory.
    pub velocity_prior_ratio: Option<f64>,
}

impl AlphaBeta {
    pub fn new(z: f64, alpha_ss: f64, beta_ss: f64) -> Self {
        Self {
            x: z,
            v: 0.0,
            n: 1,
            alpha_ss,
            beta_ss,
            velocity_prior_ratio: None,
        }
    }

    /// At rest on `z`, with a velocity prior of σ `sigma_v_per_s` (the coordinate's unit per
    /// second) where the measurement's σ is `sigma_w` and scans come every `scan_s`.
    pub fn with_velocity_prior(z: f64, alpha_ss: f64, beta_ss: f64, sigma_v_per_s: f64, sigma_w: f64, scan_s: f64) -> Self {
        Self {
            velocity_prior_ratio: Some((sigma_v_per_s * scan_s / sigma_w).powi(2)),
            ..Self::new(z, alpha_ss, beta_ss)
        }
    }

    /// Gains the next update will use.
    pub fn gains(&self) -> (f64, f64) {
        let (a, b) = match self.velocity_prior_ratio {
            Some(prior_ratio) => prior_gains(self.n, prior_ratio),
            None => growing_memory_gains(self.n),
        };
        if a <= self.alpha_ss { (self.alpha_ss, self.beta_ss) } else { (a, b) }
    }

    pub fn predicted(&self, dt: f64) -> f64 {
        self.x + self.v * dt
    }

    /// Predicts `dt` seconds and updates with measurement `z`; returns the innovation.
    pub fn update(&mut self, z: f64, dt: f64) -> f64 {
        let (a, b) = self.gains();
        let pred = self.predicted(dt);
        let nu = z - pred;
        self.x = pred + a * nu;
        if dt > 1e-6 {
            self.v += b / dt * nu;
        }
        self.n = self.n.saturating_add(1);
        nu
    }

    /// Predicts without a measurement (a missed scan).
    pub fn coast(&mut self, dt: f64) {
        self.x = self.predicted(dt);
    }

    /// Restarts the growing memory (after a manoeuvre) keeping the state.
    pub fn restart(&mut self, n: u32) {
        self.n = self.n.min(n);
        self.velocity_prior_ratio = None;
    }

    /// Variance of the one-step prediction, in units of σ_w²: α/(1 − α) for the current gain
    /// (the Kalman-equivalent m₁₁ of eq. 16/20).
    pub fn prediction_variance_factor(&self) -> f64 {
        let (a, _) = self.gains();
        (a / (1.0 - a).max(1e-3)).max(self.alpha_ss / (1.0 - self.alpha_ss))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The values of STANDARDS.md "Alpha-beta filter facts".
    #[test]
    fn kalata_gains_match_the_table() {
        for (lambda, a, b) in [
            (0.001, 0.043735, 0.000978),
            (0.01, 0.131851, 0.009317),
            (0.1, 0.36, 0.08),
            (1.0, 0.75, 0.5),
            (3.0, 0.901492, 0.941578),
        ] {
            let (ga, gb) = kalata_gains(lambda);
            assert!((ga - a).abs() < 2e-6 && (gb - b).abs() < 2e-6, "lambda {lambda}: {ga} {gb}");
            assert!((gb * gb / (1.0 - ga) - lambda * lambda).abs() < 1e-9, "identity beta^2/(1-alpha) = lambda^2");
            assert!(ga > 0.0 && ga < 2.0 && gb > 0.0 && gb < 4.0 - 2.0 * ga, "stable");
        }
    }

    #[test]
    fn growing_memory_is_the_least_squares_line() {
        // noisy straight line: the filter after n plots equals the LS fit's last point and slope
        let t = 2.5;
        let zs: Vec<f64> = (0..30).map(|k| 100.0 + 3.0 * k as f64 * t + if k % 3 == 0 { 5.0 } else { -2.5 }).collect();
        let mut f = AlphaBeta::new(zs[0], 1e-6, 1e-9);
        for z in &zs[1..] {
            f.update(*z, t);
        }
        let n = zs.len() as f64;
        let ts: Vec<f64> = (0..zs.len()).map(|k| k as f64 * t).collect();
        let (mt, mz) = (ts.iter().sum::<f64>() / n, zs.iter().sum::<f64>() / n);
        let slope = ts.iter().zip(&zs).map(|(a, b)| (a - mt) * (b - mz)).sum::<f64>() / ts.iter().map(|a| (a - mt).powi(2)).sum::<f64>();
        let at_end = mz + slope * (ts[ts.len() - 1] - mt);
        assert!((f.v - slope).abs() < 1e-9, "{} {}", f.v, slope);
        assert!((f.x - at_end).abs() < 1e-9);
    }

    #[test]
    fn an_infinite_prior_is_growing_memory_and_a_finite_one_is_the_least_squares_fit_with_it() {
        for n in 1..40 {
            let (a, b) = (prior_gains(n, 1e8), growing_memory_gains(n));
            assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6, "n {n}: {a:?} {b:?}");
        }
        // three plots a scan apart with a prior: the filter equals the regularised fit
        // min Σ (z_k − x₀ − v t_k)² / σ_w² + v² / σ_v², solved by hand for x₀ and v
        let (t, sigma_w, sigma_v) = (2.5, 20.0, 4.0);
        let zs = [0.0, 30.0, 35.0];
        let mut f = AlphaBeta::with_velocity_prior(zs[0], 1e-6, 1e-9, sigma_v, sigma_w, t);
        for z in &zs[1..] {
            f.update(*z, t);
        }
        let ts = [0.0, t, 2.0 * t];
        let lam = (sigma_w / sigma_v).powi(2);
        // normal equations [[n, Σt], [Σt, Σt² + λ]] [x₀, v] = [Σz, Σtz]
        let (n, st, stt) = (3.0, ts.iter().sum::<f64>(), ts.iter().map(|x| x * x).sum::<f64>() + lam);
        let (sz, stz) = (zs.iter().sum::<f64>(), ts.iter().zip(&zs).map(|(a, b)| a * b).sum::<f64>());
        let det = n * stt - st * st;
        let (x0, v) = ((stt * sz - st * stz) / det, (n * stz - st * sz) / det);
        assert!((f.v - v).abs() < 1e-9, "{} {}", f.v, v);
        assert!((f.x - (x0 + v * 2.0 * t)).abs() < 1e-9, "{} {}", f.x, x0 + v * 2.0 * t);
        // a manoeuvre forgets the prior
        f.restart(MANOEUVRE_RESTART_N);
        assert_eq!(f.gains(), growing_memory_gains(MANOEUVRE_RESTART_N));
    }

    #[test]
    fn switches_to_steady_state_when_the_growing_gain_falls_below() {
        let (a_ss, b_ss) = kalata_gains(0.01);
        let mut f = AlphaBeta::new(0.0, a_ss, b_ss);
        let mut switched_at = None;
        for k in 1..100 {
            if f.gains() == (a_ss, b_ss) && switched_at.is_none() {
                switched_at = Some(k);
            }
            f.update(0.0, 2.5);
        }
        // alpha_n = 2(2n+1)/((n+1)(n+2)): 0.1355 at n = 27, 0.1310 <= 0.131851 at n = 28
        assert_eq!(switched_at, Some(28));
        f.restart(MANOEUVRE_RESTART_N);
        assert_eq!(f.gains(), growing_memory_gains(MANOEUVRE_RESTART_N));
    }
}
