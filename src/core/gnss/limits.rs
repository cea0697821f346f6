//! The drift check's limits for the receiver at hand: measured from the spread of the residuals
//! of calm fixes, never under the configured step (`GnssConfig::drift_step_kn`).

use super::STEP_RECENT_N;
use crate::core::geo::{EastNorth, KN_MS};
use crate::core::sensors::UtcTime;
use std::collections::VecDeque;

/// The drift check's limits are at least the configured step, and this many σ of what the
/// receiver's own noise gives the minute's mean (an alarm, once held for a minute) …
const NOISE_SIGMAS: f64 = 5.5;
/// … and a step (a doubt, which only stops learning until the minute's mean shows what it was:
/// cheap when wrong, and a pull the filter learned would never be found).
const STEP_NOISE_SIGMAS: f64 = 3.0;
/// The residuals' spread is judged over this long, seconds, and from this many calm fixes on.
const NOISE_WINDOW_S: f64 = 1800.0;
const NOISE_MIN_FIXES: usize = 300;
/// The limits are worked out again this often, seconds.
const NOISE_EVERY_S: f64 = 10.0;
/// Calm residuals are kept one a second at most (a 10 Hz feed's are not independent anyway),
/// and this many at most: the half hour's.
const NOISE_MAX_FIXES: usize = NOISE_WINDOW_S as usize;
/// A minute's limit over this many times the configured step, for this long, is a caution to
/// the navigator: a slow pull under it goes unflagged.
pub const INSENSITIVE_OVER: f64 = 1.5;
pub const INSENSITIVE_AFTER_S: f64 = 300.0;
/// The limits are at most this many times the configured step.
const NOISE_CEILING: f64 = 3.0;

/// The drift check's limits for this receiver, knots: the configured step, or more where the
/// residuals of calm fixes spread more than a good receiver's — a small boat's antenna swinging
/// in a seaway, a receiver of poor velocity. A fix is calm when GNSS is trusted, the filter is
/// learning with no doubt on it, no turn is being relearned, and the current has been followed
/// for half the warm-up (its start-up is over). The spread is taken along and across the
/// heading (course noise shrinks with the speed, speed noise does not) as the median absolute
/// residual of the last half hour's calm fixes (robust: a pull that slips under the limits is a
/// few minutes of it), the larger axis as the σ of white noise per fix; each limit is a multiple
/// of what that noise gives its statistic: [`NOISE_SIGMAS`] for the minute's mean,
/// [`STEP_NOISE_SIGMAS`] for the last 20 fixes' mean against the 40 before. Until
/// [`NOISE_MIN_FIXES`] calm fixes are in, and for a good receiver (the drill's: 0.05 kn and
/// 0.4°), the limits are the configured step; they are never more than [`NOISE_CEILING`] times it,
/// so noise a spoofer adds before pulling cannot blind the check to a pull over that.
#[derive(Debug, Clone, Default)]
pub struct DriftLimits {
    /// Calm residuals along and across the heading, knots.
    calm_kn: VecDeque<(UtcTime, f64, f64)>,
    worked_out: Option<UtcTime>,
    /// σ of the receiver's noise per fix (the larger axis), knots; 0 until worked out.
    sigma_kn: f64,
    /// Since when the applied limit of the mean has been over [`INSENSITIVE_OVER`] times the
    /// step, and that limit (knots) when last applied.
    over_since: Option<UtcTime>,
    applied_at: Option<(UtcTime, f64)>,
}

impl DriftLimits {
    /// A calm fix's residual `r` (m/s, east/north) with the ship heading `heading_deg`.
    pub(super) fn calm(&mut self, now: UtcTime, r: EastNorth, heading_deg: f64) {
        if self.calm_kn.back().is_some_and(|(t, _, _)| (0.0..1.0).contains(&now.seconds_since(*t))) {
            return;
        }
        let along = EastNorth::from_polar(1.0, heading_deg);
        let (a, c) = (
            r.east_m * along.east_m + r.north_m * along.north_m,
            r.east_m * along.north_m - r.north_m * along.east_m,
        );
        self.calm_kn.push_back((now, a.abs() / KN_MS, c.abs() / KN_MS));
        self.prune(now);
    }

    fn prune(&mut self, now: UtcTime) {
        while self.calm_kn.front().is_some_and(|(t, _, _)| now.seconds_since(*t) > NOISE_WINDOW_S) || self.calm_kn.len() > NOISE_MAX_FIXES {
            self.calm_kn.pop_front();
        }
    }

    /// The limits at `now` of the mean of `n_mean` residuals and of a step, for a configured
    /// step of `floor_kn`; `armed`: the drift alarm is armed (how long the limit has been raised
    /// counts from then).
    pub(super) fn at(&mut self, now: UtcTime, n_mean: usize, floor_kn: f64, armed: bool) -> (f64, f64) {
        if self.worked_out.is_none_or(|t| !(0.0..NOISE_EVERY_S).contains(&now.seconds_since(t))) {
            self.worked_out = Some(now);
            self.prune(now);
            self.sigma_kn = 0.0;
            if self.calm_kn.len() >= NOISE_MIN_FIXES {
                // the median absolute value of white noise σ is 0.674 σ
                let median = |mut v: Vec<f64>| {
                    let k = v.len() / 2;
                    *v.select_nth_unstable_by(k, f64::total_cmp).1 / 0.6745
                };
                let along = median(self.calm_kn.iter().map(|r| r.1).collect());
                let across = median(self.calm_kn.iter().map(|r| r.2).collect());
                self.sigma_kn = along.max(across);
            }
        }
        let limits = self.limits_kn(n_mean, floor_kn);
        self.applied_at = Some((now, limits.0));
        if armed && limits.0 > INSENSITIVE_OVER * floor_kn {
            self.over_since.get_or_insert(now);
        } else {
            self.over_since = None;
        }
        limits
    }

    /// Whether the applied limit of the mean has been over [`INSENSITIVE_OVER`] times the configured step
    /// for [`INSENSITIVE_AFTER_S`]: a receiver's noise, not the few minutes in which the current
    /// filter settles at the start of a voyage (7 of the drill's 200 voyages, for up to 4 min).
    /// The limit then, knots; `None` when it is not, or when the check has not been applied in
    /// the last [`NOISE_EVERY_S`] (GNSS lost, no heading or log: the check is not running).
    pub fn insensitive(&self, now: UtcTime) -> Option<f64> {
        let (at, limit_kn) = self.applied_at?;
        let running = (0.0..=NOISE_EVERY_S).contains(&now.seconds_since(at));
        (running && self.over_since.is_some_and(|t| now.seconds_since(t) >= INSENSITIVE_AFTER_S)).then_some(limit_kn)
    }

    /// The limits as they stand, knots: of the mean of `n_mean` residuals, and of a step.
    pub fn limits_kn(&self, n_mean: usize, floor_kn: f64) -> (f64, f64) {
        let n = STEP_RECENT_N as f64;
        let mean_kn = NOISE_SIGMAS * self.sigma_kn / (n_mean.max(1) as f64).sqrt();
        let step_kn = STEP_NOISE_SIGMAS * self.sigma_kn * (1.0 / n + 1.0 / (2.0 * n)).sqrt();
        let limit = |x: f64| x.clamp(floor_kn, NOISE_CEILING * floor_kn);
        (limit(mean_kn), limit(step_kn))
    }
}
