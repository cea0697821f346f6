//! A track: its filter state and the bookkeeping the other parts read and write — seed 002
//! §2.2, Fig. 5, the track/plot table (position, velocity, consecutive misses and successes,
//! track type, and the linked list of past plots, here a ring buffer), and what it reports to
//! the navigator (range, bearing, course, speed, CPA, TCPA).
//!
//! The prediction of eq. 11 is [`Track::state_at`]: every part that needs the track at a plot's
//! time or at the scan's asks it, so the state itself moves only when a plot updates it.

use super::filter::AlphaBeta;
use super::{OwnMotion, TrackStatus, cpa};
use crate::core::geo::{EastNorth, KN_MS};
use crate::core::sensors::UtcTime;
use serde::Serialize;
use std::collections::VecDeque;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub(super) enum State {
    Xy {
        e: AlphaBeta,
        n: AlphaBeta,
    },
    /// Range and bearing relative to own ship; bearing unwrapped, radians.
    RangeBearing {
        r: AlphaBeta,
        b: AlphaBeta,
    },
}

impl State {
    /// Both coordinates' filters, in the order they are updated.
    fn filters_mut(&mut self) -> [&mut AlphaBeta; 2] {
        match self {
            State::Xy { e, n } => [e, n],
            State::RangeBearing { r, b } => [r, b],
        }
    }

    /// The steady-state gains for the track's present range (they change as it closes).
    pub(super) fn set_steady_gains(&mut self, (alpha_ss, beta_ss): (f64, f64)) {
        for f in self.filters_mut() {
            f.alpha_ss = alpha_ss;
            f.beta_ss = beta_ss;
        }
    }

    /// Restarts both filters' growing memory (the manoeuvre gains of seed 002 §2.1).
    pub(super) fn restart_memory(&mut self, n: u32) {
        for f in self.filters_mut() {
            f.restart(n);
        }
    }
}

/// A track.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Track {
    pub id: u32,
    pub status: TrackStatus,
    pub(super) state: State,
    pub last_update: UtcTime,
    /// Time the state refers to (last update or coast).
    pub time: UtcTime,
    pub created: UtcTime,
    pub hits: u32,
    pub scans: u32,
    pub consecutive_misses: u32,
    pub gate_step: usize,
    pub manoeuvring: bool,
    pub(super) recent_nis: VecDeque<f64>,
    /// Whether each of the last three plots lay outside the gate (inside the acceleration window).
    pub(super) recent_outside: VecDeque<bool>,
    pub(super) calm_updates: u32,
    /// When the current manoeuvre was first seen: the look-back refit never reaches before it.
    pub(super) manoeuvre_since: Option<UtcTime>,
    /// Past plot positions (ring buffer), oldest first.
    pub history: VecDeque<(UtcTime, EastNorth)>,
    /// The track score (`score.rs`): log-likelihood ratio of target against clutter, and the
    /// highest it has been.
    pub score: f64,
    pub score_max: f64,
    /// Why the deleter lost it (set when it is).
    pub lost_because: Option<super::deleter::LossReason>,
}

/// What a track reports each scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackReport {
    pub id: u32,
    pub status: TrackStatus,
    pub time: UtcTime,
    pub position: EastNorth,
    pub velocity: EastNorth,
    pub range_m: f64,
    pub bearing_deg: f64,
    pub course_deg: f64,
    pub speed_kn: f64,
    pub rel_course_deg: f64,
    pub rel_speed_kn: f64,
    pub cpa_m: f64,
    pub tcpa_s: f64,
    /// Seconds since the track was started.
    pub tracked_s: f64,
}

/// A change of the frame tracks are kept in, made at `at`: what was relative to `own_before`
/// is turned by `turn_deg` clockwise and made relative to `own_after`. Coming onto the chart
/// `own_before` is the antenna (zero) and `own_after` own ship's motion there; a heading that
/// comes to a head-up picture turns it by the heading (less the swing it was steadied by).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrameChange {
    pub at: UtcTime,
    pub turn_deg: f64,
    pub own_before: OwnMotion,
    pub own_after: OwnMotion,
}

impl FrameChange {
    /// A place seen at time `t` in the old frame, in the new one; own ship's motion between
    /// `t` and the change taken as steady.
    pub fn place(&self, t: UtcTime, p: EastNorth) -> EastNorth {
        let dt = t.seconds_since(self.at);
        let (before, after) = (&self.own_before, &self.own_after);
        after.position + after.velocity * dt + (p - before.position - before.velocity * dt).turned_deg(self.turn_deg)
    }

    pub fn velocity(&self, v: EastNorth) -> EastNorth {
        self.own_after.velocity + (v - self.own_before.velocity).turned_deg(self.turn_deg)
    }
}

impl Track {
    /// The track moved into another frame: its state, velocity and past plots. Gains, memory,
    /// score and counts stay: it is the same target seen the same way, only written otherwise.
    pub(super) fn reframe(&mut self, change: &FrameChange) {
        match &mut self.state {
            State::Xy { e, n } => {
                let p = change.place(self.time, EastNorth::new(e.x, n.x));
                let v = change.velocity(EastNorth::new(e.v, n.v));
                (e.x, n.x, e.v, n.v) = (p.east_m, p.north_m, v.east_m, v.north_m);
            }
            // already relative to own ship: only the bearing turns
            State::RangeBearing { b, .. } => b.x += change.turn_deg.to_radians(),
        }
        for (t, p) in self.history.iter_mut() {
            *p = change.place(*t, *p);
        }
    }

    /// Adds ΔL to the score.
    pub(super) fn add_score(&mut self, gain: f64) {
        self.score += gain;
        self.score_max = self.score_max.max(self.score);
    }

    /// Whether plot `p` lies where this track expects its plot at the plot's time.
    pub fn expects(&self, p: &crate::core::ata::Plot, own: &OwnMotion) -> bool {
        (self.state_at(p.time, own).0 - p.position()).norm_m() <= 100.0 + 0.5 * p.range_extent_m
    }

    /// Position and velocity (ground frame) at time `t`.
    pub fn state_at(&self, t: UtcTime, own: &OwnMotion) -> (EastNorth, EastNorth) {
        let dt = t.seconds_since(self.time);
        match &self.state {
            State::Xy { e, n } => (EastNorth::new(e.predicted(dt), n.predicted(dt)), EastNorth::new(e.v, n.v)),
            State::RangeBearing { r, b } => {
                let (rr, bb) = (r.predicted(dt), b.predicted(dt));
                let u = EastNorth::new(bb.sin(), bb.cos());
                let ub = EastNorth::new(bb.cos(), -bb.sin());
                let rel_v = u * r.v + ub * (rr * b.v);
                (own.position + u * rr, rel_v + own.velocity)
            }
        }
    }

    /// The one-step prediction variance in units of the measurement variance (eq. 16, m₁₁).
    pub(super) fn prediction_factor(&self) -> f64 {
        match &self.state {
            State::Xy { e, .. } => e.prediction_variance_factor(),
            State::RangeBearing { r, .. } => r.prediction_variance_factor(),
        }
    }

    pub fn report(&self, t: UtcTime, own: &OwnMotion) -> TrackReport {
        let (p, v) = self.state_at(t, own);
        let rel_p = p - own.position;
        let rel_v = v - own.velocity;
        let c = cpa::cpa(rel_p, rel_v);
        TrackReport {
            id: self.id,
            status: self.status,
            time: t,
            position: p,
            velocity: v,
            range_m: rel_p.norm_m(),
            bearing_deg: rel_p.bearing_deg(),
            course_deg: v.bearing_deg(),
            speed_kn: v.norm_m() / KN_MS,
            rel_course_deg: rel_v.bearing_deg(),
            rel_speed_kn: rel_v.norm_m() / KN_MS,
            cpa_m: c.cpa_m,
            tcpa_s: c.tcpa_s,
            tracked_s: t.seconds_since(self.created),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::ata::initiator::tentative_track;
    use crate::core::ata::{Plot, TrackerConfig};

    #[test]
    fn a_track_predicts_along_its_line_and_reports_course_speed_and_cpa() {
        let own = OwnMotion {
            position: EastNorth::default(),
            velocity: EastNorth::default(),
        };
        let at = |t: f64, p: EastNorth| Plot::measured(UtcTime::from_seconds(1e9 + t), p.norm_m(), p.bearing_deg(), own.position);
        // 10 m/s east, passing 3 km north of own ship; no velocity prior to speak of, so the
        // track is the line through its two plots
        let no_prior = TrackerConfig {
            typical_speed_kn: 1e6,
            ..TrackerConfig::default()
        };
        let track = tentative_track(
            &no_prior,
            1,
            &at(0.0, EastNorth::new(-100.0, 3000.0)),
            &at(2.5, EastNorth::new(-75.0, 3000.0)),
            1e-8,
        );
        let later = track.time.plus_seconds(10.0);
        let (p, v) = track.state_at(later, &own);
        assert!(
            (p - EastNorth::new(25.0, 3000.0)).norm_m() < 1e-6 && (v - EastNorth::new(10.0, 0.0)).norm_m() < 1e-6,
            "{p:?} {v:?}"
        );
        let r = track.report(later, &own);
        assert!((r.course_deg - 90.0).abs() < 1e-6 && (r.speed_kn - 10.0 / KN_MS).abs() < 1e-6, "{r:?}");
        assert!((r.cpa_m - 3000.0).abs() < 1e-3 && (r.tcpa_s + 2.5).abs() < 1e-3, "{r:?}");
    }
}
