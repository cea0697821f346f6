//! Initiator: new tracks from the plots no track took (seed 002 §2.1, the third process, and
//! the track types input → tentative → firm).
//!
//! A leftover plot is an **input** track, kept as the plot alone. A plot of the next scan
//! within the distance a ship can cover (the fastest relative speed plus 3σ of noise; only the
//! noise when both echoes held still, [`Plot::still`]) makes the pair a **tentative** track,
//! started on the least-squares gains with a velocity prior (`filter`: after two plots the line
//! through them, taken toward rest by q/(q + 2)) with its gate at the next-to-largest step; the
//! other leftovers are
//! the next scan's inputs. A tentative track becomes **firm** when its score reaches the
//! confirmation threshold (`score.rs`), or is dropped silently once its score has fallen too far
//! or it has been tentative for [`MAX_TENTATIVE_SCANS`] scans; with
//! [`Confirmation::MOfN`], firm on its [`TrackerConfig::confirm_hits`]-th hit, dropped once it
//! has been tracked for more than [`TrackerConfig::confirm_window`] scans or missed two running.

use super::filter::AlphaBeta;
use super::gate::GATE_STEPS;
use super::grid::{PlotGrid, cell_of};
use super::score::{Confirmation, MAX_TENTATIVE_SCANS};
use super::track::State;
use super::{FilterFrame, Plot, Track, TrackEvent, TrackStatus, Tracker, TrackerConfig};
use crate::core::geo::{EastNorth, KN_MS, wrap_180};
use std::collections::VecDeque;

impl Tracker {
    /// Pairs this scan's leftover plots (those not `used` by any gate) with earlier scans'
    /// inputs into tentative tracks; the leftovers that found none are the next scan's inputs.
    /// Returns the confirmations of tracks firm on their second plot.
    pub(super) fn initiate(&mut self, plots: &[Plot], positions: &[EastNorth], used: &[bool]) -> Vec<TrackEvent> {
        let mut events = Vec::new();
        let before = std::mem::take(&mut self.inputs);
        let mut inputs = InputPlots::new(before.iter().map(|i| i.plot).collect());
        let at_start = self.scans_stepped == 1;
        let mut next_inputs = Vec::new();
        for pi in (0..plots.len()).filter(|pi| !used[*pi]) {
            let p = &plots[pi];
            match inputs.nearest_within_reach(&self.config, p, positions[pi]) {
                Some(ii) => {
                    inputs.taken[ii] = true;
                    let id = self.next_id;
                    self.next_id += 1;
                    let clutter = self.clutter.density_per_m2(positions[pi], self.config.clutter_floor_per_m2());
                    let mut t = tentative_track(&self.config, id, &inputs.plots[ii], p, clutter);
                    t.add_score(self.config.miss_gain() * before[ii].missed as f64);
                    if before[ii].at_start {
                        // at switch-on every echo in the picture is new: targets are not rarer
                        // among them than the picture's targets are
                        t.add_score((self.config.targets_at_start / self.config.new_targets_per_scan).ln());
                    }
                    t.scans += before[ii].missed;
                    // sparse clutter and a plot where a ship would be: firm on its second plot
                    events.extend(confirm(&mut t, &self.config));
                    self.tracks.push(t);
                }
                None => next_inputs.push(Input { plot: *p, missed: 0, at_start }),
            }
        }
        // by score, an input waits one scan more: a target missed once (P_D 0.9) still starts
        // in its third scan, and the miss is in its score
        if self.config.confirmation == Confirmation::Score {
            for (ii, input) in before.iter().enumerate() {
                if !inputs.taken[ii] && input.missed == 0 {
                    next_inputs.push(Input { missed: 1, ..*input });
                }
            }
        }
        self.inputs = next_inputs;
        events
    }
}

/// Firm on the rule's score or hit: returns the event the navigator is told.
pub(super) fn confirm(track: &mut Track, config: &TrackerConfig) -> Option<TrackEvent> {
    let due = match config.confirmation {
        Confirmation::Score => track.score >= config.confirm_score(),
        Confirmation::MOfN => track.hits >= config.confirm_hits,
    };
    if track.status == TrackStatus::Tentative && due {
        track.status = TrackStatus::Firm;
        return Some(TrackEvent::Confirmed { id: track.id });
    }
    None
}

/// Drops the tentative tracks that did not make it in time.
pub(super) fn drop_unconfirmed(tracks: &mut Vec<Track>, config: &TrackerConfig) {
    tracks.retain(|t| drop_reason(t, config).is_none());
}

/// Why a tentative track is dropped (said only for the inspector: most are clutter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum DropReason {
    TentativeTooLong,
    ScoreFell { score: f64, drop: f64, highest: f64 },
    NotConfirmedInWindow { scans: u32 },
    MissedTwice,
}

impl std::fmt::Display for DropReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DropReason::TentativeTooLong => write!(f, "dropped: tentative for more than {MAX_TENTATIVE_SCANS} scans"),
            DropReason::ScoreFell { score, drop, highest } => {
                write!(f, "dropped: its score fell to {score:.1}, {drop:.1} or more below its highest ({highest:.1})")
            }
            DropReason::NotConfirmedInWindow { scans } => write!(f, "dropped: not confirmed within {scans} scans"),
            DropReason::MissedTwice => write!(f, "dropped: missed two scans running"),
        }
    }
}

/// Why a tentative track is dropped now, or `None` when it is kept.
pub(super) fn drop_reason(t: &Track, config: &TrackerConfig) -> Option<DropReason> {
    if t.status != TrackStatus::Tentative {
        return None;
    }
    match config.confirmation {
        Confirmation::Score if t.scans > MAX_TENTATIVE_SCANS => Some(DropReason::TentativeTooLong),
        Confirmation::Score if t.score <= t.score_max - config.delete_drop() => Some(DropReason::ScoreFell {
            score: t.score,
            drop: config.delete_drop(),
            highest: t.score_max,
        }),
        Confirmation::MOfN if t.scans > config.confirm_window => Some(DropReason::NotConfirmedInWindow { scans: config.confirm_window }),
        Confirmation::MOfN if t.consecutive_misses >= 2 => Some(DropReason::MissedTwice),
        _ => None,
    }
}

/// A plot no track took, waiting for one within reach in a later scan.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub(super) struct Input {
    pub(super) plot: Plot,
    /// Scans it has waited without one.
    pub(super) missed: u32,
    /// Seen in the tracker's first scan.
    pub(super) at_start: bool,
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

/// A tentative track `id` from an input plot `first` and the plot `p` that followed it, where
/// clutter is `clutter_per_m2`.
pub(super) fn tentative_track(config: &TrackerConfig, id: u32, first: &Plot, p: &Plot, clutter_per_m2: f64) -> Track {
    let mut t = input_track(config, id, first);
    if first.still && p.still {
        t.state = start_state(config, first, STILL_ECHO_SPEED_KN * KN_MS);
    }
    t.score = config.initial_score(clutter_per_m2) + config.pair_gain(first, p, clutter_per_m2);
    t.score_max = t.score;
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

/// The speed per axis a track on two echoes that held still starts with as its prior: a moored
/// boat swings on its lines, a buoy on its chain.
pub const STILL_ECHO_SPEED_KN: f64 = 1.0;

/// A filter at rest on plot `p`, with a velocity prior of σ `speed_ms` per axis over ground
/// (`filter`). The Cartesian filters share one σ_w, the mean of the two axes' noise, as their
/// steady-state gains do. The paper's range/bearing filters start without a prior: their rates
/// are relative to own ship, and rest there is own ship's motion, which a new track is not given.
fn start_state(config: &TrackerConfig, p: &Plot, speed_ms: f64) -> State {
    let (a, b) = config.steady_gains(p.range_m);
    let pos = p.position();
    match config.frame {
        FilterFrame::Cartesian => {
            let (var_along_m2, var_across_m2) = config.measurement_variance_m2(p.range_m);
            let sigma_w_m = (0.5 * (var_along_m2 + var_across_m2)).sqrt();
            let start = |z: f64| AlphaBeta::with_velocity_prior(z, a, b, speed_ms, sigma_w_m, config.scan_s);
            State::Xy {
                e: start(pos.east_m),
                n: start(pos.north_m),
            }
        }
        FilterFrame::Polar => State::RangeBearing {
            r: AlphaBeta::new(p.range_m, a, b),
            b: AlphaBeta::new(p.bearing_deg.to_radians(), a, b),
        },
    }
}

/// The track of a single plot: at rest on it, the largest gate.
fn input_track(config: &TrackerConfig, id: u32, p: &Plot) -> Track {
    let state = start_state(config, p, config.typical_speed_kn * KN_MS);
    let pos = p.position();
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
        score: 0.0,
        score_max: 0.0,
        lost_because: None,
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
        // the line through the two plots is 40 m/s east; the velocity prior (`filter`) takes
        // it toward rest by the second plot's gain β = q/(q + 2), q = (σ_v T / σ_w)²
        let c = TrackerConfig::default();
        let (var_along_m2, var_across_m2) = c.measurement_variance_m2(3000.0);
        let q = (c.typical_speed_kn * KN_MS * 2.5).powi(2) / (0.5 * (var_along_m2 + var_across_m2));
        let (_, v) = t.state_at(t.time, &own());
        assert!((v - EastNorth::new(40.0 * q / (q + 2.0), 0.0)).norm_m() < 1e-6, "{v:?}");
        assert!(v.east_m < 10.0, "78 kn from two plots is not believed: {v:?}");
    }

    #[test]
    fn two_echoes_that_held_still_start_a_track_nearly_at_rest() {
        // the same 30 m between two plots: 12 m/s from moving echoes, from still ones the knot a
        // moored boat swings at is all the prior allows
        let velocity_of = |still: bool| {
            let (mut a, mut b) = (plot(0.0, EastNorth::new(0.0, 3000.0)), plot(2.5, EastNorth::new(30.0, 3000.0)));
            a.still = still;
            b.still = still;
            let t = tentative_track(&TrackerConfig::default(), 1, &a, &b, 1e-8);
            t.state_at(t.time, &own()).1.norm_m()
        };
        let (moving, still) = (velocity_of(false), velocity_of(true));
        assert!(moving > 1.0 && still < 0.1 * moving, "moving {moving} m/s, still {still} m/s");
        assert!(still < STILL_ECHO_SPEED_KN * KN_MS, "{still} m/s");
    }

    #[test]
    fn plots_of_the_same_instant_do_not_pair() {
        let mut tracker = Tracker::new(TrackerConfig::default());
        let p = EastNorth::new(0.0, 3000.0);
        tracker.step(&[plot(0.0, p)], &own());
        tracker.step(&[plot(0.0, p + EastNorth::new(10.0, 0.0))], &own());
        assert!(tracker.tracks().is_empty());
    }

    fn m_of_n() -> TrackerConfig {
        TrackerConfig {
            confirmation: Confirmation::MOfN,
            ..TrackerConfig::default()
        }
    }

    #[test]
    fn a_tentative_track_is_confirmed_on_the_rules_hit_and_not_before() {
        let config = m_of_n();
        let mut track = tentative_track(
            &config,
            7,
            &plot(0.0, EastNorth::new(0.0, 3000.0)),
            &plot(2.5, EastNorth::new(0.0, 3010.0)),
            1e-8,
        );
        for hits in 2..config.confirm_hits {
            track.hits = hits;
            assert_eq!(confirm(&mut track, &config), None, "{hits} hits");
        }
        track.hits = config.confirm_hits;
        assert_eq!(confirm(&mut track, &config), Some(TrackEvent::Confirmed { id: 7 }));
        assert_eq!(track.status, TrackStatus::Firm);
        track.hits += 1;
        assert_eq!(confirm(&mut track, &config), None, "confirmed once");
    }

    #[test]
    fn a_tentative_track_is_confirmed_when_its_score_reaches_the_threshold() {
        let config = TrackerConfig::default();
        let mut track = tentative_track(
            &config,
            7,
            &plot(0.0, EastNorth::new(0.0, 3000.0)),
            &plot(2.5, EastNorth::new(0.0, 3010.0)),
            1e-6,
        );
        track.score = config.confirm_score() - 0.01;
        assert_eq!(confirm(&mut track, &config), None);
        track.add_score(0.02);
        assert_eq!(confirm(&mut track, &config), Some(TrackEvent::Confirmed { id: 7 }));
    }

    #[test]
    fn the_same_echoes_are_firm_sooner_where_clutter_is_sparse() {
        use rand::{Rng, SeedableRng};
        // a ship at 10 kn 3 km north, seen every scan; clutter strewn around it sets the density
        let firm_after = |clutter_plots: usize| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
            let mut tracker = Tracker::new(TrackerConfig::default());
            let ship = |t: f64| EastNorth::new(5.0 * t, 3000.0);
            for k in 0..12 {
                let t = 2.5 * k as f64;
                let mut plots = vec![plot(t, ship(t))];
                for _ in 0..clutter_plots {
                    plots.push(plot(t, EastNorth::new(rng.random_range(-1500.0..1500.0), rng.random_range(1500.0..4500.0))));
                }
                tracker.step(&plots, &own());
                let on_ship = |tr: &&Track| tr.status == TrackStatus::Firm && (tr.history.back().unwrap().1 - ship(t)).norm_m() < 1.0;
                if tracker.tracks().iter().any(|tr| on_ship(&tr)) {
                    return Some(k + 1);
                }
            }
            None
        };
        let sparse = firm_after(0).unwrap();
        let dense = firm_after(60).unwrap();
        assert!(sparse <= 3, "firm on scan {sparse} in empty sea");
        assert!(dense > sparse, "firm on scan {dense} in dense clutter, {sparse} without");
    }

    #[test]
    fn the_tracker_confirms_on_the_configured_hit() {
        let mut tracker = Tracker::new(TrackerConfig { confirm_hits: 3, ..m_of_n() });
        let events: Vec<Vec<TrackEvent>> = (0..5)
            .map(|k| tracker.step(&[plot(2.5 * k as f64, EastNorth::new(10.0 * k as f64, 3000.0))], &own()))
            .collect();
        assert_eq!(events.iter().position(|e| e.contains(&TrackEvent::Confirmed { id: 1 })), Some(2));
    }

    #[test]
    fn tentative_tracks_that_miss_twice_or_take_too_long_are_dropped() {
        let config = m_of_n();
        let young = tentative_track(
            &config,
            1,
            &plot(0.0, EastNorth::new(0.0, 3000.0)),
            &plot(2.5, EastNorth::new(0.0, 3010.0)),
            1e-8,
        );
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
        let mut tracks = vec![young.clone(), twice_missed, too_slow, firm_and_old.clone()];
        drop_unconfirmed(&mut tracks, &config);
        assert_eq!(tracks.iter().map(|t| t.id).collect::<Vec<_>>(), vec![1, 4]);
        // by score: dropped when it has fallen far enough below its highest, or kept too long
        let config = TrackerConfig::default();
        let fallen = Track {
            id: 5,
            score: young.score_max - config.delete_drop() - 0.01,
            ..young.clone()
        };
        let slipping = Track {
            id: 6,
            score: young.score_max - config.delete_drop() + 0.01,
            ..young.clone()
        };
        let too_long = Track {
            id: 7,
            scans: MAX_TENTATIVE_SCANS + 1,
            ..young.clone()
        };
        let mut tracks = vec![fallen, slipping, too_long, firm_and_old];
        drop_unconfirmed(&mut tracks, &config);
        assert_eq!(tracks.iter().map(|t| t.id).collect::<Vec<_>>(), vec![6, 4]);
    }
}
