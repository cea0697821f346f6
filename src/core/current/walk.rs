//! How fast this sea's current wanders, judged from the measurements themselves.
//!
//! The current filter follows the sea as fast as its random walk lets it. Judged from the
//! filter's own estimates, the walk counts the estimates' noise too: a noisier receiver makes
//! noisier estimates, the walk grows, the filter follows faster and its estimates grow noisier
//! still — and a fast filter takes a spoofer's pull in before a step shows (the 0.2 kn pull in
//! smooth water at minute 30 of the demo drill was missed for this reason, with the walk judged
//! 18 times the sea's).
//!
//! Here the apparent current the filter is given (less the log's scale error as learned) is
//! averaged over minute windows. The second difference of three windows a horizon apart
//! cancels a current and its steady rate of change, which the filter models; what is left is
//! the wander the filter must follow, plus the windows' noise, which each window's own scatter
//! measures and which is taken off. Two horizons tell a walk of the current from a walk of its
//! rate of change (eddies met one after another are the second). The wander is judged per
//! metre sailed: a ship meets the sea's eddies faster the faster she goes, and the first
//! quarter hour of a voyage at harbour speed would otherwise judge the sea calm for the open
//! water at full speed. Windows across a turn or an outage are not compared: the apparent
//! current steps there for reasons the filter is told of (leeway, the gyro).

use crate::core::geo::EastNorth;
use std::collections::VecDeque;

/// The width of a window, s.
const WINDOW_S: f64 = 60.0;
/// A window holds at least this share of its width in measurements to count.
const WINDOW_FULL: f64 = 0.8;
/// The horizons the sea's wander is judged over, s: a walk of the current shows in both alike,
/// a walk of its rate of change far more in the longer.
const SHORT_AHEAD_S: f64 = 120.0;
const LONG_AHEAD_S: f64 = 300.0;
/// How long windows are kept, s: an hour, as the sea that eddied then is likely to eddy now.
pub const KEPT_S: f64 = 3600.0;
/// Triples of windows needed at each horizon before the judgement replaces the last one.
const MIN_TRIPLES: usize = 5;
/// Fixes a window needs.
const MIN_FIXES: u32 = 20;
/// Slower than this over ground (at a berth, drifting) the speed is the receiver's noise, and a
/// walk per metre divided by it means nothing: such windows are not judged, m/s.
const MIN_SPEED_MS: f64 = 1.0;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Window {
    start_s: f64,
    last_s: f64,
    /// Which stretch between turns or outages the window is in (an id).
    stretch: u64,
    n: u32,
    sum: EastNorth,
    /// Sums of squares per axis, (m/s)².
    sum_sq_east: f64,
    sum_sq_north: f64,
    /// Sum of the speeds over ground, m/s.
    sum_speed_ms: f64,
    /// Sum of the water velocities, m/s: the log's part of the apparent current is taken off
    /// with the scale error as known when judged, so that windows before it was learned count.
    sum_water: EastNorth,
}

impl Window {
    fn mean(&self) -> EastNorth {
        self.sum * (1.0 / self.n as f64)
    }

    /// The mean apparent current less the log's part at scale error `k`.
    fn mean_less_log(&self, k: f64) -> EastNorth {
        (self.sum - self.sum_water * k) * (1.0 / self.n as f64)
    }

    /// The variance of the mean, summed over both axes, (m/s)².
    fn mean_variance(&self) -> f64 {
        let n = self.n as f64;
        let m = self.mean();
        let var = (self.sum_sq_east / n - m.east_m * m.east_m) + (self.sum_sq_north / n - m.north_m * m.north_m);
        (var * n / (n - 1.0)).max(0.0) / n
    }

    fn mid_s(&self) -> f64 {
        0.5 * (self.start_s + self.last_s)
    }
}

/// Minute windows of the apparent current, and the walk they show.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SeaWalk {
    windows: VecDeque<Window>,
    open: Option<Window>,
    stretch: u64,
}

impl SeaWalk {
    /// A measurement of the apparent current `y` (m/s) with water velocity `water` at `t_s`,
    /// sailing at `speed_ms` over ground. True when it closed a window (the walks may be judged
    /// again).
    pub fn add(&mut self, t_s: f64, y: EastNorth, water: EastNorth, speed_ms: f64) -> bool {
        let ends = self
            .open
            .is_some_and(|w| t_s - w.start_s >= WINDOW_S || t_s < w.last_s || w.stretch != self.stretch);
        if ends {
            self.close();
        }
        let stretch = self.stretch;
        let w = self.open.get_or_insert(Window {
            start_s: t_s,
            last_s: t_s,
            stretch,
            n: 0,
            sum: EastNorth::default(),
            sum_sq_east: 0.0,
            sum_sq_north: 0.0,
            sum_speed_ms: 0.0,
            sum_water: EastNorth::default(),
        });
        w.sum_speed_ms += speed_ms;
        w.sum_water = w.sum_water + water;
        w.last_s = t_s;
        w.n += 1;
        w.sum = w.sum + y;
        w.sum_sq_east += y.east_m * y.east_m;
        w.sum_sq_north += y.north_m * y.north_m;
        while self.windows.front().is_some_and(|w| t_s - w.start_s > KEPT_S) {
            self.windows.pop_front();
        }
        ends
    }

    /// Something stepped the apparent current that the filter was told of (a turn, an
    /// outage): windows before and after are not compared.
    pub fn new_stretch(&mut self) {
        self.stretch += 1;
    }

    fn close(&mut self) {
        if let Some(w) = self.open.take() {
            // most of the window's width, and fixes enough for its scatter to mean something (a
            // receiver's velocity every 2 s fills it; a 10 Hz feed too)
            if w.n >= MIN_FIXES && w.last_s - w.start_s >= WINDOW_FULL * (WINDOW_S - 1.0) {
                self.windows.push_back(w);
            }
        }
    }

    /// The walks of the current and of its rate of change per metre sailed that the windows
    /// show at two horizons: the sea's eddies are met faster the faster the ship goes. The
    /// second difference of window means τ apart, of a walk q per metre at speed v, is
    /// 2 q v (τ − W/2) per axis, and of a walk of the rate's q_r per metre, m⁻¹ s⁻²,
    /// (2/3) q_r v³ (τ³ − τ W²/4); both fitted by least squares, neither below zero (where
    /// one would be, it is set there and the other fitted alone, which judges a walk of the
    /// current alone about a sixth low). `log_scale_error` is the filter's now.
    pub fn judged_walks_per_m(&self, log_scale_error: f64) -> Option<(f64, f64)> {
        let mut rows = Vec::new();
        for tau_s in [SHORT_AHEAD_S, LONG_AHEAD_S] {
            let triples = self.triples(tau_s, log_scale_error);
            if triples.len() < MIN_TRIPLES {
                return None;
            }
            let w = WINDOW_S;
            rows.extend(
                triples
                    .into_iter()
                    .map(|(y, v)| (2.0 * v * (tau_s - w / 2.0), 2.0 / 3.0 * v.powi(3) * (tau_s.powi(3) - tau_s * w * w / 4.0), y)),
            );
        }
        let (mut aa, mut ab, mut bb, mut ay, mut by) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (a, b, y) in &rows {
            aa += a * a;
            ab += a * b;
            bb += b * b;
            ay += a * y;
            by += b * y;
        }
        let det = aa * bb - ab * ab;
        // the two horizons at nearly one speed are far from collinear; a rounding-sized
        // determinant is not trusted, and the current's walk is fitted alone
        let (mut q, mut qr) = if det > 1e-9 * aa * bb {
            ((ay * bb - by * ab) / det, (aa * by - ab * ay) / det)
        } else {
            (ay / aa, 0.0)
        };
        if q < 0.0 {
            q = 0.0;
            qr = (by / bb).max(0.0);
        } else if qr < 0.0 {
            qr = 0.0;
            q = (ay / aa).max(0.0);
        }
        Some((q, qr))
    }

    /// How far the apparent current (less the log's part at scale error `k`) has spread over
    /// the windows kept: the variance per axis of their means, (m/s)², once there are a
    /// quarter hour of them. A current held for dead reckoning is wrong by no more than the sea
    /// has been seen to wander, however long it is held.
    pub fn spread_m2s2(&self, k: f64) -> Option<f64> {
        let n = self.windows.len();
        if n < 15 {
            return None;
        }
        let mean = self.windows.iter().fold(EastNorth::default(), |a, w| a + w.mean_less_log(k)) * (1.0 / n as f64);
        let sum: f64 = self.windows.iter().map(|w| (w.mean_less_log(k) - mean).norm_m().powi(2)).sum();
        Some(sum / (2.0 * (n as f64 - 1.0)))
    }

    /// Each triple of windows `tau_s` apart in one stretch: the square second difference per
    /// axis less the windows' noise, (m/s)², and the mean speed over ground, m/s.
    fn triples(&self, tau_s: f64, scale: f64) -> Vec<(f64, f64)> {
        let w = &self.windows;
        let near = |from: usize, mid_s: f64| (from..w.len()).find(|&j| (w[j].mid_s() - mid_s).abs() <= WINDOW_S / 2.0 && w[j].stretch == w[from].stretch);
        let mut each = Vec::new();
        for i in 0..w.len() {
            let Some(j) = near(i, w[i].mid_s() + tau_s) else { continue };
            let Some(k) = near(j, w[j].mid_s() + tau_s) else { continue };
            let (a, b, c) = (w[i].mean_less_log(scale), w[j].mean_less_log(scale), w[k].mean_less_log(scale));
            let d = c - b * 2.0 + a;
            let noise = w[i].mean_variance() + 4.0 * w[j].mean_variance() + w[k].mean_variance();
            let n = (w[i].n + w[j].n + w[k].n) as f64;
            let speed = (w[i].sum_speed_ms + w[j].sum_speed_ms + w[k].sum_speed_ms) / n;
            if speed < MIN_SPEED_MS {
                continue;
            }
            each.push(((d.norm_m().powi(2) - noise) / 2.0, speed));
        }
        each
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geo::KN_MS;

    fn gauss(rng: &mut crate::core::rng::FastRng) -> f64 {
        (-2.0 * (1.0 - rng.uniform()).ln()).sqrt() * (std::f64::consts::TAU * rng.uniform()).cos()
    }

    /// Half an hour at `speed_ms` through a current that walks `q_per_m` per axis per metre
    /// sailed (and has a steady rate of change on top), measured with white noise `noise_ms`:
    /// the walk judged per metre.
    fn judged(q_per_m: f64, speed_ms: f64, noise_ms: f64, seed: u64) -> f64 {
        let mut rng = crate::core::rng::FastRng::new(seed);
        let mut w = SeaWalk::default();
        let mut c = EastNorth::new(0.3, -0.2);
        let rate = EastNorth::new(1e-5, 2e-5);
        let per_s = (q_per_m * speed_ms).sqrt();
        for s in 0..1800 {
            c = c + rate + EastNorth::new(gauss(&mut rng) * per_s, gauss(&mut rng) * per_s);
            let noise = EastNorth::new(gauss(&mut rng) * noise_ms, gauss(&mut rng) * noise_ms);
            w.add(s as f64, c + noise, EastNorth::new(0.0, speed_ms), speed_ms);
        }
        w.judged_walks_per_m(0.0).expect("half an hour of windows").0
    }

    #[test]
    fn the_walk_is_judged_per_metre_and_apart_from_the_receivers_noise() {
        // ten times the filter's own walk at 5 m/s; a half hour judges it within a factor of
        // about two, so the judgement is checked on the mean over 20 seeds
        let q = (0.05 * KN_MS).powi(2) / 600.0 * 10.0 / 5.0;
        let mean_over_seeds = |q: f64, speed_ms: f64, noise_ms: f64| (1..=20).map(|seed| judged(q, speed_ms, noise_ms, seed)).sum::<f64>() / 20.0;
        for (speed_ms, noise_kn) in [(5.0, 0.1), (5.0, 0.5), (2.5, 0.1), (10.0, 0.5)] {
            let judged = mean_over_seeds(q, speed_ms, noise_kn * KN_MS);
            assert!((judged / q - 1.0).abs() < 0.25, "{speed_ms} m/s, {noise_kn} kn of noise: {:.2} q", judged / q);
        }
        // no walk at all: a noisy receiver's noise is not taken for one
        let still = mean_over_seeds(0.0, 5.0, 0.5 * KN_MS);
        assert!(still.abs() < 0.25 * q, "{:.2} q from noise alone", still / q);
    }

    #[test]
    fn windows_across_a_turn_are_not_compared() {
        let mut w = SeaWalk::default();
        for s in 0..1800 {
            if s % 900 == 930 % 900 {
                w.new_stretch();
            }
            // each stretch its own steady current: a step at every turn, mid-window
            let c = EastNorth::new(0.1 * ((s + 870) / 900) as f64, 0.0);
            w.add(s as f64, c, EastNorth::new(0.0, 5.0), 5.0);
        }
        let judged = w.judged_walks_per_m(0.0);
        assert!(judged.is_some_and(|(q, qr)| q.abs() < 1e-12 && qr.abs() < 1e-12), "{judged:?}");
    }
}
