//! Initiator: new tracks from the plots no track took (seed 002 §2.1, the third process, and
//! the track types input → tentative → firm).
//!
//! A leftover plot is an **input** track, kept as the plot alone. A plot of the next scan
//! within the distance a ship can cover (the fastest relative speed plus 3σ of noise; only the
//! noise when both echoes held still, [`Plot::still`]) makes the pair a **tentative** track, started on the growing-memory gains (`filter`: after two plots
//! the line through them) with its gate at the next-to-largest step; the other leftovers are
//! the next scan's inputs. A tentative track becomes **firm** on its
//! [`TrackerConfig::confirm_hits`]-th hit, or is dropped silently once it has been tracked for
//! more than [`TrackerConfig::confirm_window`] scans or missed two running.

use super::filter::AlphaBeta;
use super::gate::GATE_STEPS;
use super::grid::{PlotGrid, cell_of};
use super::track::State;
use super::{FilterFrame, Plot, Track, TrackEvent, TrackStatus, Tracker, TrackerConfig};
use crate::core::geo::{EastNorth, KN_MS, wrap_180};
use std::collections::VecDeque;

impl Tracker {
    /// Pairs this scan's leftover plots (those not `used` by any gate) with last scan's inputs
    /// into tentative tracks; the leftovers that found none are the next scan's inputs.
    pub(super) fn initiate(&mut self, plots: &[Plot], positions: &[EastNorth], used: &[bool]) {
        let mut inputs = InputPlots::new(std::mem::take(&mut self.inputs));
        let mut next_inputs = Vec::new();
        for pi in (0..plots.len()).filter(|pi| !used[*pi]) {
            let p = &plots[pi];
            match inputs.nearest_within_reach(&self.config, p, positions[pi]) {
                Some(ii) => {
                    inputs.taken[ii] = true;
                    let id = self.next_id;
                    self.next_id += 1;
                    self.tracks.push(tentative_track(&self.config, id, &inputs.plots[ii], p));
                }
                None => next_inputs.push(*p),
            }
        }
        self.inputs = next_inputs;
    }
}

/// Firm on the rule's hit: returns the event the navigator is told.
pub(super) fn confirm(track: &mut Track, confirm_hits: u32) -> Option<TrackEvent> {
    if track.status == TrackStatus::Tentative && track.hits >= confirm_hits {
        track.status = TrackStatus::Firm;
        return Some(TrackEvent::Confirmed { id: track.id });
    }
    None
}

/// Drops the tentative tracks that did not make it in time.
pub(super) fn drop_unconfirmed(tracks: &mut Vec<Track>, config: &TrackerConfig) {
    tracks.retain(|t| t.status != TrackStatus::Tentative || (t.scans <= config.confirm_window && t.consecutive_misses < 2));
}

/// Last scan's inputs, by grid cell.
struct InputPlots {
    plots: Vec<Plot>,
    positions: Vec<EastNorth>,
    grid: PlotGrid,
    /// Already paired this scan.
    taken: Vec<bool>,
}

impl InputPlots {
    fn new(plots: Vec<Plot>) -> InputPlots {
        let positions: Vec<EastNorth> = plots.iter().map(Plot::position).collect();
        InputPlots {
            grid: PlotGrid::new(&positions),
            taken: vec![false; plots.len()],
            plots,
            positions,
        }
    }

    /// The nearest free input that plot `p` (at `position`) could have come from since.
    fn nearest_within_reach(&self, config: &TrackerConfig, p: &Plot, position: EastNorth) -> Option<usize> {
        let (vr, vc) = config.measurement_variance_m2(p.range_m);
        let (east, north) = cell_of(position);
        let mut best: Option<(f64, usize)> = None;
        for ii in self.grid.plots_in((east - 1, north - 1), (east + 1, north + 1)) {
            if self.taken[ii] {
                continue;
            }
            let dt = p.time.seconds_since(self.plots[ii].time);
            let noise_m = 3.0 * (vr.max(vc) * 2.0).sqrt();
            // two echoes that held still are one moored boat or none: no motion between them
            let moving_m = if p.still && self.plots[ii].still {
                0.0
            } else {
                config.max_speed_kn * KN_MS * dt.max(0.0)
            };
            let reach_m = moving_m + noise_m;
            let d = (self.positions[ii] - position).norm_m();
            if dt > 0.0 && d <= reach_m && best.is_none_or(|b| d < b.0) {
                best = Some((d, ii));
            }
        }
        best.map(|(_, ii)| ii)
    }
}

/// A tentative track `id` from an input plot `first` and the plot `p` that followed it.
pub(super) fn tentative_track(config: &TrackerConfig, id: u32, first: &Plot, p: &Plot) -> Track {
    let mut t = input_track(config, id, first);
    let dt = p.time.seconds_since(first.time);
    match &mut t.state {
        State::Xy { e, n } => {
            let z = p.position();
            e.update(z.east_m, dt);
            n.update(z.north_m, dt);
        }
        State::RangeBearing { r, b } => {
            // the second plot as seen from its own antenna position
            r.update(p.range_m, dt);
            let zb = b.x + wrap_180((p.bearing_deg.to_radians() - b.x).to_degrees()).to_radians();
            b.update(zb, dt);
        }
    }
    t.time = p.time;
    t.last_update = p.time;
    t.hits = 2;
    t.scans = 2;
    t.gate_step = GATE_STEPS.len() - 2;
    t.history.push_back((p.time, p.position()));
    t
}

/// The track of a single plot: at rest on it, the largest gate.
fn input_track(config: &TrackerConfig, id: u32, p: &Plot) -> Track {
    let (a, b) = config.steady_gains(p.range_m);
    let pos = p.position();
    let state = match config.frame {
        FilterFrame::Cartesian => State::Xy {
            e: AlphaBeta::new(pos.east_m, a, b),
            n: AlphaBeta::new(pos.north_m, a, b),
        },
        FilterFrame::Polar => State::RangeBearing {
            r: AlphaBeta::new(p.range_m, a, b),
            b: AlphaBeta::new(p.bearing_deg.to_radians(), a, b),
        },
    };
    let mut history = VecDeque::new();
    history.push_back((p.time, pos));
    Track {
        id,
        status: TrackStatus::Tentative,
        state,
        last_update: p.time,
        time: p.time,
        created: p.time,
        hits: 1,
        scans: 1,
        consecutive_misses: 0,
        gate_step: GATE_STEPS.len() - 1,
        manoeuvring: false,
        recent_nis: VecDeque::new(),
        recent_outside: VecDeque::new(),
        calm_updates: 0,
        manoeuvre_since: None,
        history,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::ata::OwnMotion;
    use crate::core::sensors::UtcTime;

    fn own() -> OwnMotion {
        OwnMotion {
            position: EastNorth::default(),
            velocity: EastNorth::default(),
        }
    }

    fn plot(t: f64, p: EastNorth) -> Plot {
        Plot::measured(UtcTime::from_seconds(1e9 + t), p.norm_m(), p.bearing_deg(), EastNorth::default())
    }

    #[test]
    fn a_plot_within_reach_of_an_input_makes_a_tentative_track_one_beyond_does_not() {
        let mut tracker = Tracker::new(TrackerConfig::default());
        let (near, far) = (EastNorth::new(0.0, 3000.0), EastNorth::new(-3000.0, 0.0));
        assert!(tracker.step(&[plot(0.0, near), plot(0.0, far)], &own()).is_empty());
        assert!(tracker.tracks().is_empty(), "single plots are inputs, not tracks");
        // 100 kn for 2.5 s is 129 m, and 3σ of noise 136 m more: 100 m on is within reach, 600 m is not
        tracker.step(
            &[plot(2.5, near + EastNorth::new(100.0, 0.0)), plot(2.5, far + EastNorth::new(0.0, 600.0))],
            &own(),
        );
        assert_eq!(tracker.tracks().len(), 1);
        let t = &tracker.tracks()[0];
        assert_eq!((t.status, t.hits, t.gate_step), (TrackStatus::Tentative, 2, GATE_STEPS.len() - 2));
        let (_, v) = t.state_at(t.time, &own());
        assert!((v - EastNorth::new(40.0, 0.0)).norm_m() < 1e-6, "the line through the two plots: {v:?}");
    }

    #[test]
    fn plots_of_the_same_instant_do_not_pair() {
        let mut tracker = Tracker::new(TrackerConfig::default());
        let p = EastNorth::new(0.0, 3000.0);
        tracker.step(&[plot(0.0, p)], &own());
        tracker.step(&[plot(0.0, p + EastNorth::new(10.0, 0.0))], &own());
        assert!(tracker.tracks().is_empty());
    }

    #[test]
    fn a_tentative_track_is_confirmed_on_the_rules_hit_and_not_before() {
        let config = TrackerConfig::default();
        let mut track = tentative_track(&config, 7, &plot(0.0, EastNorth::new(0.0, 3000.0)), &plot(2.5, EastNorth::new(0.0, 3010.0)));
        for hits in 2..config.confirm_hits {
            track.hits = hits;
            assert_eq!(confirm(&mut track, config.confirm_hits), None, "{hits} hits");
        }
        track.hits = config.confirm_hits;
        assert_eq!(confirm(&mut track, config.confirm_hits), Some(TrackEvent::Confirmed { id: 7 }));
        assert_eq!(track.status, TrackStatus::Firm);
        track.hits += 1;
        assert_eq!(confirm(&mut track, config.confirm_hits), None, "confirmed once");
    }

    #[test]
    fn the_tracker_confirms_on_the_configured_hit() {
        let mut tracker = Tracker::new(TrackerConfig {
            confirm_hits: 3,
            ..TrackerConfig::default()
        });
        let events: Vec<Vec<TrackEvent>> = (0..5)
            .map(|k| tracker.step(&[plot(2.5 * k as f64, EastNorth::new(10.0 * k as f64, 3000.0))], &own()))
            .collect();
        assert_eq!(events.iter().position(|e| e.contains(&TrackEvent::Confirmed { id: 1 })), Some(2));
    }

    #[test]
    fn tentative_tracks_that_miss_twice_or_take_too_long_are_dropped() {
        let config = TrackerConfig::default();
        let young = tentative_track(&config, 1, &plot(0.0, EastNorth::new(0.0, 3000.0)), &plot(2.5, EastNorth::new(0.0, 3010.0)));
        let twice_missed = Track {
            id: 2,
            consecutive_misses: 2,
            ..young.clone()
        };
        let too_slow = Track {
            id: 3,
            scans: config.confirm_window + 1,
            ..young.clone()
        };
        let firm_and_old = Track {
            id: 4,
            status: TrackStatus::Firm,
            scans: 100,
            consecutive_misses: 3,
            ..young.clone()
        };
        let mut tracks = vec![young, twice_missed, too_slow, firm_and_old];
        drop_unconfirmed(&mut tracks, &config);
        assert_eq!(tracks.iter().map(|t| t.id).collect::<Vec<_>>(), vec![1, 4]);
    }
}
