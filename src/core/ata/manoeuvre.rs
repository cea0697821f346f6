//! Manoeuvres: seed 002 §2.1, "whether the selected plot lies inside or outside the pre-set
//! window for judging acceleration decides which α-β gains are used".
//!
//! A manoeuvre is declared when two of the last three plots lay in the acceleration window, or
//! when the normalised innovations of the last three scans sum too high; the growing memory
//! then restarts (the manoeuvre gains, `filter::MANOEUVRE_RESTART_N`). While manoeuvring, every
//! plot beyond 3σ restarts it again, so the filter follows the whole turn, and each update
//! looks back for the new leg: the longest run of recent plots a straight line explains, through
//! which the track is refitted by least squares. A leg that long, or enough calm plots, ends it.

use super::filter::MANOEUVRE_RESTART_N;
use super::gate::Gate;
use super::imo;
use super::track::State;
use super::{Track, TrackerConfig};
use crate::core::geo::EastNorth;
use crate::core::sensors::UtcTime;

/// Plots looked at for a manoeuvre: the last three.
const RECENT_PLOTS: usize = 3;

/// A manoeuvre is declared only on a track with more hits than this (a young track's large
/// innovations are its own settling).
const MIN_HITS: u32 = 6;

/// While manoeuvring, a normalised innovation above this (3σ) restarts the memory again.
const STILL_TURNING_NIS: f64 = 9.0;

/// A new leg of this many plots, or this many calm updates, ends the manoeuvre.
const NEW_LEG_PLOTS: usize = 24;
const CALM_UPDATES: u32 = 12;

/// After an update of `track` at `time` with innovation `innovation` (m) through `gate`:
/// declares, continues or ends a manoeuvre, restarting or refitting the filter.
pub(super) fn follow(track: &mut Track, innovation: EastNorth, gate: &Gate, outside_gate: bool, time: UtcTime, config: &TrackerConfig) {
    let nis = normalised_innovation(innovation, gate);
    remember(track, nis, outside_gate);
    let starts = !track.manoeuvring && track.hits > MIN_HITS && looks_like_a_turn(track, config.manoeuvre_nis);
    let continues = track.manoeuvring && nis > STILL_TURNING_NIS;
    if starts {
        // the manoeuvre began with the first of the plots that gave it away
        let back_s = track.recent_nis.len().saturating_sub(1) as f64 * config.scan_s;
        track.manoeuvre_since = Some(time.plus_seconds(-back_s - 0.1));
    }
    if starts || continues {
        track.manoeuvring = true;
        track.calm_updates = 0;
        track.state.restart_memory(MANOEUVRE_RESTART_N);
        track.recent_nis.clear();
        track.recent_outside.clear();
    } else if track.manoeuvring {
        track.calm_updates += 1;
    }
    if track.manoeuvring {
        let (var_along_m2, var_across_m2) = config.measurement_variance_m2(gate.range_m);
        if let Some(k) = refit_from_history(track, 0.5 * (var_along_m2 + var_across_m2)) {
            if k >= NEW_LEG_PLOTS || track.calm_updates >= CALM_UPDATES {
                track.manoeuvring = false;
                track.manoeuvre_since = None;
            }
        }
    }
}

/// The innovation's square over the larger of the gate's range and cross-range variances.
fn normalised_innovation(innovation: EastNorth, gate: &Gate) -> f64 {
    let s2 = gate.sigma_range_m.powi(2).max((gate.sigma_bearing_deg.to_radians() * gate.range_m).powi(2));
    (innovation.east_m.powi(2) + innovation.north_m.powi(2)) / s2
}

fn remember(track: &mut Track, nis: f64, outside_gate: bool) {
    track.recent_nis.push_back(nis);
    track.recent_outside.push_back(outside_gate);
    if track.recent_nis.len() > RECENT_PLOTS {
        track.recent_nis.pop_front();
        track.recent_outside.pop_front();
    }
}

/// Two of the last three plots in the acceleration window, or the last three normalised
/// innovations summing above `manoeuvre_nis`.
fn looks_like_a_turn(track: &Track, manoeuvre_nis: f64) -> bool {
    let nis_sum: f64 = track.recent_nis.iter().sum();
    let outside = track.recent_outside.iter().filter(|o| **o).count();
    outside >= 2 || (track.recent_nis.len() == RECENT_PLOTS && nis_sum > manoeuvre_nis)
}

/// Refits a manoeuvring Cartesian track as the least-squares line through the longest run of
/// its latest plots whose residuals are consistent with the measurement noise (χ² below its
/// mean + 3σ). Returns the number of plots used.
fn refit_from_history(t: &mut Track, sigma_w2: f64) -> Option<usize> {
    let State::Xy { e, n } = &mut t.state else {
        return None;
    };
    let since = t.manoeuvre_since.unwrap_or(UtcTime(i64::MIN));
    let h: Vec<(f64, EastNorth)> = t
        .history
        .iter()
        .filter(|(tt, _)| *tt >= since)
        .map(|(tt, p)| (tt.seconds_since(t.time), *p))
        .collect();
    for k in (4..=h.len()).rev() {
        let w = &h[h.len() - k..];
        let (p, v) = imo::least_squares_line(w, 0.0);
        let sse: f64 = w
            .iter()
            .map(|(tt, q)| {
                let r = *q - (p + v * *tt);
                r.east_m.powi(2) + r.north_m.powi(2)
            })
            .sum();
        let dof = (2 * k - 4) as f64;
        if sse / sigma_w2 <= dof + 3.0 * (2.0 * dof).sqrt() {
            e.x = p.east_m;
            e.v = v.east_m;
            n.x = p.north_m;
            n.v = v.north_m;
            e.n = k as u32;
            n.n = k as u32;
            return Some(k);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::ata::{OwnMotion, Plot, TrackStatus, Tracker};

    /// A firm track on a target steaming 5 m/s east, twelve plots old.
    fn steady_track() -> (Track, Gate, UtcTime) {
        let own = OwnMotion {
            position: EastNorth::default(),
            velocity: EastNorth::default(),
        };
        let t0 = UtcTime::from_seconds(1e9);
        let mut tracker = Tracker::new(TrackerConfig::default());
        for k in 0..12 {
            let p = EastNorth::new(12.5 * k as f64, 4000.0);
            tracker.step(
                &[Plot::measured(t0.plus_seconds(2.5 * k as f64), p.norm_m(), p.bearing_deg(), own.position)],
                &own,
            );
        }
        let track = tracker.tracks()[0].clone();
        assert!(track.status == TrackStatus::Firm && !track.manoeuvring);
        (track, Gate::new(4000.0, 1.0, 900.0, 1e-5, 0.005, 2.5, 0), t0.plus_seconds(27.5))
    }

    fn memory(track: &Track) -> u32 {
        match &track.state {
            State::Xy { e, .. } | State::RangeBearing { r: e, .. } => e.n,
        }
    }

    #[test]
    fn two_plots_of_three_in_the_acceleration_window_start_a_manoeuvre() {
        let (mut track, gate, t) = steady_track();
        let config = TrackerConfig::default();
        follow(&mut track, EastNorth::default(), &gate, true, t, &config);
        assert!(!track.manoeuvring, "one plot in the window is not yet a turn");
        follow(&mut track, EastNorth::default(), &gate, false, t.plus_seconds(2.5), &config);
        follow(&mut track, EastNorth::default(), &gate, true, t.plus_seconds(5.0), &config);
        assert!(track.manoeuvring);
        assert_eq!(memory(&track), MANOEUVRE_RESTART_N, "the growing memory restarts");
        // it began with the first of the three plots
        assert_eq!(track.manoeuvre_since, Some(t.plus_seconds(5.0 - 5.0 - 0.1)));
    }

    #[test]
    fn large_innovations_three_scans_running_start_a_manoeuvre_small_ones_do_not() {
        let config = TrackerConfig::default();
        let (mut calm, gate, t) = steady_track();
        let mut turning = calm.clone();
        let sigma_m = gate.sigma_range_m.max(gate.sigma_bearing_deg.to_radians() * gate.range_m);
        for k in 0..3 {
            let at = t.plus_seconds(2.5 * k as f64);
            follow(&mut calm, EastNorth::new(sigma_m, 0.0), &gate, false, at, &config);
            follow(&mut turning, EastNorth::new(4.0 * sigma_m, 0.0), &gate, false, at, &config);
        }
        // 3 × 1 against 3 × 16, the threshold 40
        assert!(!calm.manoeuvring);
        assert!(turning.manoeuvring);
    }

    #[test]
    fn the_look_back_fits_the_straight_leg_since_the_manoeuvre_began() {
        let (mut track, _, t) = steady_track();
        track.manoeuvre_since = Some(t.plus_seconds(-2.5 * 8.0 - 0.1));
        let fitted = refit_from_history(&mut track, 900.0);
        // the plots of the last 20 s: all nine on the line
        assert_eq!(fitted, Some(9));
        let (p, v) = track.state_at(
            track.time,
            &OwnMotion {
                position: EastNorth::default(),
                velocity: EastNorth::default(),
            },
        );
        assert!(
            (v - EastNorth::new(5.0, 0.0)).norm_m() < 1e-6 && (p - EastNorth::new(137.5, 4000.0)).norm_m() < 1e-6,
            "{p:?} {v:?}"
        );
    }
}
