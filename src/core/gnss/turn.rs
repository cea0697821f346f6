//! Turns and changes of speed: what they do to the apparent current and to its rate of change.
//!
//! A turn moves the apparent current (leeway and the gyro's errors change with the heading), so
//! it is learned again while the drift alarm waits. A change of the ship's velocity — a turn or
//! a change of speed — also changes how fast she meets the sea's changes: a stream's eddies
//! change over kilometres, not minutes, so most of the current's rate of change a ship sees is
//! the sea's gradient times her velocity over ground. At 5 kn she meets a gradient at half the
//! rate she meets it at 10 kn; on a new heading she meets another. The rate learned before the
//! change is then wrong by up to the rate times the change's share of her speed, and the filter,
//! held to it, falls behind the eddy: in the drill (seed 2), after WP2's turn and speed-up from
//! 5.3 to 9.6 kn, the current along the new track changed 0.06 kn a minute against the rate
//! learned before, the filter fell 0.19 kn behind in two and a half minutes, and the drift alarm
//! was raised with no spoofer. So the rate's uncertainty is opened by that much as the velocity
//! changes (the part of the rate that is the sea's own change in time does not move, so this
//! errs wide).

use super::{GnssIntegrity, KN_MS};
use crate::core::geo::EastNorth;
use crate::core::sensors::UtcTime;

/// A change of speed through the water within a minute that shows the log's scale, knots.
const SCALE_SPEED_CHANGE_KN: f64 = 1.0;
/// A heading change of more than this within a minute is a turn, degrees: the apparent current
/// moves with it (leeway, the gyro's errors). A 6° alteration of course stepped it 0.13 kn in
/// the drill, more than the drift check's limit.
const ALTERATION_DEG: f64 = 4.0;
/// A turn of this much or more may move the apparent current by [`TURN_CURRENT_SIGMA_KN`]; a
/// smaller one by its share of it, degrees.
const TURN_DEG: f64 = 10.0;
/// After a turn the apparent current is learned again for this long before the drift check
/// raises an alarm on it, seconds (a step after the heading is steady is doubted sooner).
const RELEARN_AFTER_TURN_S: f64 = 120.0;
/// A heading is smoothed over this long before turns are looked for in it, so that a ship's yaw
/// in a seaway (±3°) is no turn, seconds.
const HEADING_SMOOTHING_S: f64 = 10.0;
/// How far a turn may move the apparent current (leeway and gyro errors), knots σ.
const TURN_CURRENT_SIGMA_KN: f64 = 0.3;

/// A change of the water velocity within a minute under this is no change of the ship's
/// velocity (the log's noise, yaw), knots.
const VELOCITY_CHANGE_KN: f64 = 0.5;
/// Below this speed over ground the rate is not divided by it, m/s.
const MIN_GROUND_MS: f64 = 1.0;

/// A change of the ship's velocity under way: what she sailed at before it, and what the rate
/// of change's uncertainty has been opened by for it so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct VelocityChange {
    /// The water velocity before the change, m/s.
    from_water: EastNorth,
    /// The current's rate of change as learned before it, m/s².
    rate_ms2: f64,
    /// The speed over ground before it, m/s.
    ground_ms: f64,
    /// The variance of the rate opened so far, (m/s²)².
    opened_m2s4: f64,
}

impl GnssIntegrity {
    /// Whether the ship is turning or turned in the last [`RELEARN_AFTER_TURN_S`]: the leeway,
    /// the gyro's settle error and its ballistic error all change with the heading, so the
    /// apparent current steps at a turn as a spoofer's pull would. It is learned again (its
    /// uncertainty opened by the turn's share of [`TURN_CURRENT_SIGMA_KN`] as the heading
    /// moves) and the drift alarm waits. A turn or a change of speed also opens the current's
    /// rate of change (the module's doc says why).
    pub(super) fn after_turn(&mut self, now: UtcTime, raw_heading_deg: f64, stw_kn: f64) -> bool {
        let heading_deg = match self.headings.back() {
            Some((t, h, _)) => {
                let share = (now.seconds_since(*t) / HEADING_SMOOTHING_S).clamp(0.0, 1.0);
                (h + crate::core::geo::wrap_180(raw_heading_deg - h) * share).rem_euclid(360.0)
            }
            None => raw_heading_deg,
        };
        self.headings.push_back((now, heading_deg, stw_kn));
        while self.headings.front().is_some_and(|(t, _, _)| now.seconds_since(*t) > 60.0) || self.headings.len() > 600 {
            self.headings.pop_front();
        }
        self.speed_changed = self.headings.iter().any(|(_, _, v)| (v - stw_kn).abs() > SCALE_SPEED_CHANGE_KN);
        self.open_rate_for_velocity_change(EastNorth::from_polar(stw_kn * KN_MS, heading_deg));
        let turned_deg = |from: f64| crate::core::geo::wrap_180(from - heading_deg).abs();
        let turning = self.headings.iter().any(|(_, h, _)| turned_deg(*h) > ALTERATION_DEG);
        if turning {
            if self.turned.is_none_or(|t| now.seconds_since(t) > RELEARN_AFTER_TURN_S) {
                // a new turn, from the heading of a minute ago
                self.turn_from_deg = self.headings.front().map_or(heading_deg, |(_, h, _)| *h);
                self.turn_opened_m2s2 = 0.0;
            }
            // opened as the turn goes on, by what this turn has not opened yet
            let sigma_ms = TURN_CURRENT_SIGMA_KN * KN_MS * (turned_deg(self.turn_from_deg) / TURN_DEG).min(1.0);
            if sigma_ms * sigma_ms > self.turn_opened_m2s2 {
                self.current.loosen((sigma_ms * sigma_ms - self.turn_opened_m2s2).sqrt());
                self.turn_opened_m2s2 = sigma_ms * sigma_ms;
            }
            self.turned = Some(now);
            self.residuals.clear();
        }
        self.turned.is_some_and(|t| now.seconds_since(t) <= RELEARN_AFTER_TURN_S)
    }

    /// Opens the current's rate of change as the water velocity changes from the minute-old one
    /// (`self.headings`' first) to `water` (m/s), by the rate learned before the change times the
    /// change's share of the speed over ground; a minute with no change ends it.
    fn open_rate_for_velocity_change(&mut self, water: EastNorth) {
        let minute_ago = self.headings.front().map_or(water, |(_, h, v)| EastNorth::from_polar(v * KN_MS, *h));
        if (water - minute_ago).norm_m() < VELOCITY_CHANGE_KN * KN_MS {
            self.velocity_change = None;
            return;
        }
        let current = self.current.current();
        let rate_ms2 = self.current.rate().norm_m();
        let change = self.velocity_change.get_or_insert(VelocityChange {
            from_water: minute_ago,
            rate_ms2,
            ground_ms: (minute_ago + current).norm_m().max(MIN_GROUND_MS),
            opened_m2s4: 0.0,
        });
        let sigma_ms2 = change.rate_ms2 * (water - change.from_water).norm_m() / change.ground_ms;
        if sigma_ms2 * sigma_ms2 > change.opened_m2s4 {
            self.current.loosen_rate((sigma_ms2 * sigma_ms2 - change.opened_m2s4).sqrt());
            change.opened_m2s4 = sigma_ms2 * sigma_ms2;
        }
    }
}
