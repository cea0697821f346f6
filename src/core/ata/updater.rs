//! Updater: a track with a plot is predicted to the plot's time and updated (seed 002 §3.2,
//! eq. 11 and eq. 24, x = x⁻ + [α, β/T]ᵀ (z − z⁻), with the gains of `filter`); a track
//! without one coasts. The gate shrinks one step per hit and grows one per miss (§3.3 (1),
//! the 10-step table).
//!
//! The measurement z is the plot, or for PDA (§3.1 ②, all-neighbour) the prediction plus the
//! weighted innovations of every plot in the gate. In the polar frame the range and bearing
//! filters each take their coordinate of z seen from the plot's own antenna position.

use super::gate::{self, Gate};
use super::manoeuvre;
use super::track::State;
use super::{OwnMotion, Plot, Track, TrackerConfig};
use crate::core::geo::{EastNorth, wrap_180};
use crate::core::sensors::UtcTime;

/// Updates `track` with its `assigned` plots ((plot, weight) pairs, best first); `gate` is its
/// gate this scan and `outside_gate` whether the plot lay in the acceleration window.
pub(super) fn update(track: &mut Track, assigned: &[(usize, f64)], plots: &[Plot], gate: &Gate, outside_gate: bool, own: &OwnMotion, config: &TrackerConfig) {
    let steady = config.steady_gains(gate.range_m);
    let nearest = &plots[assigned[0].0];
    let time = nearest.time;
    let z = measured_position(track, assigned, plots, own);
    let dt = time.seconds_since(track.time);
    let innovation = filter(&mut track.state, z, nearest, dt, steady);
    record_hit(track, time, nearest.position(), config.history_len);
    manoeuvre::follow(track, innovation, gate, outside_gate, time, config);
}

/// A scan without a plot: the state is left for the next prediction to carry on, the miss is
/// counted and the gate grows. Returns whether it would have grown past the largest step.
pub(super) fn coast(track: &mut Track) -> bool {
    track.consecutive_misses += 1;
    let (step, beyond_largest_gate) = gate::step_after_miss(track.gate_step);
    track.gate_step = step;
    beyond_largest_gate
}

/// The measurement: one plot, or the PDA-weighted mean position (weights sum < 1: the rest is
/// the chance that none of them is the target).
fn measured_position(track: &Track, assigned: &[(usize, f64)], plots: &[Plot], own: &OwnMotion) -> EastNorth {
    let w_sum: f64 = assigned.iter().map(|a| a.1).sum();
    let nearest = &plots[assigned[0].0];
    if assigned.len() == 1 && (w_sum - 1.0).abs() < 1e-12 {
        return nearest.position();
    }
    let (pred, _) = track.state_at(nearest.time, own);
    let inn = assigned
        .iter()
        .fold(EastNorth::default(), |acc, (pi, w)| acc + (plots[*pi].position() - pred) * *w);
    pred + inn
}

/// Eq. 24 on both coordinates, with the steady gains for the track's present range; returns
/// the innovation in metres (east/north, or across/along the line of sight in the polar frame).
fn filter(state: &mut State, z: EastNorth, plot: &Plot, dt: f64, steady: (f64, f64)) -> EastNorth {
    state.set_steady_gains(steady);
    match state {
        State::Xy { e, n } => EastNorth::new(e.update(z.east_m, dt), n.update(z.north_m, dt)),
        State::RangeBearing { r, b } => {
            let rel = z - plot.antenna;
            let zr = rel.norm_m();
            let zb_raw = rel.bearing_deg().to_radians();
            let pred_b = b.predicted(dt);
            let zb = pred_b + wrap_180((zb_raw - pred_b).to_degrees()).to_radians();
            let nr = r.update(zr, dt);
            let nb = b.update(zb, dt);
            EastNorth::new(nb * zr, nr)
        }
    }
}

/// The bookkeeping of a hit: the state's time, the hit count, the gate a step smaller, and the
/// plot in the history ring.
fn record_hit(track: &mut Track, time: UtcTime, plot_position: EastNorth, history_len: usize) {
    track.time = time;
    track.last_update = time;
    track.hits += 1;
    track.consecutive_misses = 0;
    track.gate_step = gate::step_after_hit(track.gate_step);
    if track.history.len() == history_len {
        track.history.pop_front();
    }
    track.history.push_back((time, plot_position));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::ata::gate::GATE_STEPS;
    use crate::core::ata::initiator::tentative_track;

    fn own() -> OwnMotion {
        OwnMotion {
            position: EastNorth::default(),
            velocity: EastNorth::default(),
        }
    }

    fn plot(t: f64, p: EastNorth) -> Plot {
        Plot::measured(UtcTime::from_seconds(1e9 + t), p.norm_m(), p.bearing_deg(), EastNorth::default())
    }

    /// A tentative track from two plots 2.5 s apart, moving 10 m/s east (no velocity prior to
    /// speak of, so it is the line through them).
    fn young_track(config: &TrackerConfig) -> Track {
        let no_prior = TrackerConfig {
            typical_speed_kn: 1e6,
            ..config.clone()
        };
        tentative_track(
            &no_prior,
            1,
            &plot(0.0, EastNorth::new(0.0, 3000.0)),
            &plot(2.5, EastNorth::new(25.0, 3000.0)),
            1e-8,
        )
    }

    fn gate_of(track: &Track) -> Gate {
        Gate::new(3000.0, 0.5, 900.0, 1e-4, 0.005, 2.5, track.gate_step)
    }

    #[test]
    fn a_hit_moves_the_track_onto_its_line_and_shrinks_the_gate() {
        let config = TrackerConfig::default();
        let mut track = young_track(&config);
        let before = track.gate_step;
        let plots = [plot(5.0, EastNorth::new(50.0, 3000.0))];
        let gate = gate_of(&track);
        update(&mut track, &[(0, 1.0)], &plots, &gate, false, &own(), &config);
        let (p, v) = track.state_at(plots[0].time, &own());
        assert!((p - EastNorth::new(50.0, 3000.0)).norm_m() < 1e-6, "{p:?}");
        assert!((v - EastNorth::new(10.0, 0.0)).norm_m() < 1e-6, "{v:?}");
        assert_eq!((track.hits, track.gate_step, track.time), (3, before - 1, plots[0].time));
        assert_eq!(track.history.back(), Some(&(plots[0].time, plots[0].position())));
    }

    #[test]
    fn the_pda_measurement_is_the_prediction_plus_the_weighted_innovations() {
        let config = TrackerConfig::default();
        let track = young_track(&config);
        // predicted at (50, 3000); two plots 40 m either side, and one 100 m north
        let plots = [
            plot(5.0, EastNorth::new(10.0, 3000.0)),
            plot(5.0, EastNorth::new(90.0, 3000.0)),
            plot(5.0, EastNorth::new(50.0, 3100.0)),
        ];
        let z = measured_position(&track, &[(0, 0.3), (1, 0.3), (2, 0.2)], &plots, &own());
        assert!((z - EastNorth::new(50.0, 3020.0)).norm_m() < 1e-6, "{z:?}");
        assert_eq!(measured_position(&track, &[(2, 1.0)], &plots, &own()), plots[2].position());
    }

    #[test]
    fn the_history_ring_keeps_the_latest_plots() {
        let config = TrackerConfig {
            history_len: 3,
            ..TrackerConfig::default()
        };
        let mut track = young_track(&config);
        for k in 2..6 {
            let plots = [plot(2.5 * k as f64, EastNorth::new(25.0 * k as f64, 3000.0))];
            let gate = gate_of(&track);
            update(&mut track, &[(0, 1.0)], &plots, &gate, false, &own(), &config);
        }
        let kept: Vec<f64> = track.history.iter().map(|(_, p)| p.east_m).collect();
        assert_eq!(kept.len(), 3);
        assert!((kept[0] - 75.0).abs() < 1e-6 && (kept[2] - 125.0).abs() < 1e-6, "{kept:?}");
    }

    #[test]
    fn coasting_counts_the_miss_and_grows_the_gate_to_the_largest() {
        let config = TrackerConfig::default();
        let mut track = young_track(&config);
        assert_eq!(track.gate_step, GATE_STEPS.len() - 2);
        assert!(!coast(&mut track));
        assert_eq!((track.consecutive_misses, track.gate_step), (1, GATE_STEPS.len() - 1));
        assert!(coast(&mut track), "past the largest step");
        assert_eq!((track.consecutive_misses, track.gate_step), (2, GATE_STEPS.len() - 1));
        assert_eq!(track.hits, 2, "a miss is no hit");
    }
}
