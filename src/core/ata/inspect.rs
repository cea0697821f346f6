//! The tracker's reasons, for the developer's inspector (issue 17): per scan, every track's
//! gate, the plots in and near it with their cost and why each was or was not taken, the
//! filter's gains and innovation; and per track the history of its status with the reason of
//! each change (made tentative, confirmed by score or by M-of-N, coasting, manoeuvre detected,
//! lost after 4 misses, dropped).
//!
//! Switched on with [`Tracker::set_inspecting`]. Off, a scan costs one test of an `Option`
//! more: the replay is deterministic, so the inspector re-runs the scans it shows with the
//! reasons switched on rather than have every scan pay for them (`benches/ata.rs`).

use super::associate::{Assignment, MISS_COST_D2};
use super::grid::{PlotGrid, cell_of};
use super::hypothesiser::{Hypotheses, search_reach_m};
use super::score::Confirmation;
use super::track::State;
use super::{ACCELERATION_WINDOW, OwnMotion, Plot, Track, TrackEvent, TrackStatus, Tracker, TrackerConfig};
use crate::core::geo::EastNorth;
use crate::core::sensors::UtcTime;
use serde::Serialize;
use std::collections::{BTreeMap, VecDeque};

/// Tracks whose history is kept (the most recent ones): an hour of dense clutter makes tens of
/// thousands of tentative tracks.
const TRACKS_REMEMBERED: usize = 4096;
/// Entries kept per track's history.
const HISTORY_PER_TRACK: usize = 64;
/// Innovations kept per track (the last minute or so of scans).
pub const INNOVATIONS_PER_TRACK: usize = 24;

/// How far a track's plot was from where the track predicted it, along the line of sight and
/// across it (the gate's axes), with the predicted σ on each.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Innovation {
    pub scan: u32,
    pub time: UtcTime,
    pub range_m: f64,
    pub across_m: f64,
    pub sigma_range_m: f64,
    pub sigma_across_m: f64,
}

/// A track's gate this scan, in the tracker's plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GateView {
    /// Where the track was predicted at the scan's time.
    pub centre: EastNorth,
    /// The antenna the gate is seen from (range and bearing are from it).
    pub antenna: EastNorth,
    pub range_m: f64,
    pub bearing_deg: f64,
    pub half_range_m: f64,
    pub half_bearing_deg: f64,
    /// The step in the 10-step table (0 = smallest).
    pub step: usize,
    /// Innovation standard deviations: along the line of sight and across it.
    pub sigma_range_m: f64,
    pub sigma_across_m: f64,
    /// The gate × this is searched too (a firm track's acceleration window; 1 for a tentative).
    pub acceleration_window: f64,
    /// Plots within this of the centre are looked at by the tracker.
    pub reach_m: f64,
    /// Plots outside the gate are listed within this of the centre (twice the searched
    /// window, without the search's margin, which on a short range scale is most of the picture).
    pub listed_m: f64,
}

/// A plot in or near a track's gate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CandidateView {
    /// Index in the scan's plots; `None` for an echo that gave no plot.
    pub plot: Option<usize>,
    pub position: EastNorth,
    /// Statistical distance D² in the gate (eq. 6).
    pub cost: f64,
    pub chosen: bool,
    pub reason: String,
}

/// A change in a track's life, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transition {
    pub scan: u32,
    pub time: UtcTime,
    /// "tentative", "firm", "coasting", "tracking", "manoeuvring", "steady", "lost", "dropped".
    pub status: &'static str,
    pub reason: String,
}

/// One track at the end of a scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackScan {
    // said by the inspector's track, which this is flattened into
    #[serde(skip)]
    pub id: u32,
    #[serde(skip)]
    pub status: TrackStatus,
    /// `None` for a track made this scan (it had no gate yet).
    pub gate: Option<GateView>,
    pub candidates: Vec<CandidateView>,
    /// Plot minus prediction at the plot's time, metres, when a plot updated it.
    pub innovation_m: Option<EastNorth>,
    /// α and β the update used (east filter; both coordinates share them).
    pub gains: Option<(f64, f64)>,
    pub score: f64,
    pub score_max: f64,
    pub hits: u32,
    pub consecutive_misses: u32,
    pub manoeuvring: bool,
    pub position: EastNorth,
    pub velocity: EastNorth,
}

/// What the tracker did in its last scan and why, and the tracks' histories.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct TrackerInspection {
    pub scan: u32,
    pub time: UtcTime,
    pub tracks: Vec<TrackScan>,
    /// Per track id, oldest first; of the [`TRACKS_REMEMBERED`] most recent tracks.
    pub history: BTreeMap<u32, Vec<Transition>>,
    /// Per track id, its last [`INNOVATIONS_PER_TRACK`] innovations, oldest first.
    pub innovations: BTreeMap<u32, VecDeque<Innovation>>,
    /// Track ids in the order their history began (to forget the oldest).
    #[serde(skip)]
    order: VecDeque<u32>,
    /// When the scan being made ends, if the tracker was told ([`Tracker::set_scan_end`]).
    #[serde(skip)]
    pub(super) scan_end: Option<UtcTime>,
}

/// What a scan's inspection needs from before the tracks are updated.
pub(super) struct Before {
    /// The scan's tracks, in order.
    tracks: Vec<BeforeTrack>,
}

/// A track before its update.
struct BeforeTrack {
    id: u32,
    status: TrackStatus,
    manoeuvring: bool,
    gate: GateView,
    candidates: Vec<CandidateView>,
    /// Its prediction at its plot's time, when a plot was assigned to it.
    predicted: Option<EastNorth>,
    /// The gains the update will use.
    gains: (f64, f64),
}

impl Before {
    pub(super) fn of(tracker: &Tracker, plots: &[Plot], positions: &[EastNorth], h: &Hypotheses, a: &Assignment, own: &OwnMotion) -> Before {
        let near = Near {
            grid: PlotGrid::new(positions),
            owner: {
                let mut owner = vec![None; positions.len()];
                for (ti, assigned) in a.per_track.iter().enumerate() {
                    for (pi, _) in assigned {
                        owner[*pi] = Some(ti);
                    }
                }
                owner
            },
        };
        let tracks = tracker
            .tracks
            .iter()
            .enumerate()
            .map(|(ti, t)| {
                let gate = gate_view(t, &h.gates[ti], own);
                let candidates = candidates_of(tracker, ti, &gate, positions, &near, h, a);
                let predicted = a.per_track[ti].first().map(|&(pi, _)| t.state_at(plots[pi].time, own).0);
                let gains = match &t.state {
                    State::Xy { e, .. } => e.gains(),
                    State::RangeBearing { r, .. } => r.gains(),
                };
                BeforeTrack {
                    id: t.id,
                    status: t.status,
                    manoeuvring: t.manoeuvring,
                    gate,
                    candidates,
                    predicted,
                    gains,
                }
            })
            .collect();
        Before { tracks }
    }
}

fn gate_view(t: &Track, g: &super::gate::Gate, own: &OwnMotion) -> GateView {
    let firm = t.status != TrackStatus::Tentative;
    GateView {
        centre: own.position + EastNorth::from_polar(g.range_m, g.bearing_deg),
        antenna: own.position,
        range_m: g.range_m,
        bearing_deg: g.bearing_deg,
        half_range_m: g.half_range_m,
        half_bearing_deg: g.half_bearing_deg,
        step: t.gate_step,
        sigma_range_m: g.sigma_range_m,
        sigma_across_m: g.sigma_across_m(),
        acceleration_window: if firm { ACCELERATION_WINDOW } else { 1.0 },
        reach_m: search_reach_m(g, firm),
        listed_m: 2.0 * if firm { ACCELERATION_WINDOW } else { 1.0 } * g.half_range_m.max(g.half_bearing_deg.to_radians() * g.range_m),
    }
}

/// The scan's plots by grid cell, and the track that took each.
struct Near {
    grid: PlotGrid,
    owner: Vec<Option<usize>>,
}

/// The plots in track `ti`'s gate (its hypotheses) and those near it that are not, each with
/// why it was or was not taken.
fn candidates_of(tracker: &Tracker, ti: usize, gate: &GateView, positions: &[EastNorth], near: &Near, h: &Hypotheses, a: &Assignment) -> Vec<CandidateView> {
    let mine = &a.per_track[ti];
    let owner = |pi: usize| near.owner[pi];
    let mut out: Vec<CandidateView> = h
        .candidates
        .iter()
        .filter(|c| c.track == ti)
        .map(|c| {
            let chosen = mine.iter().find(|(q, _)| *q == c.plot);
            let reason = match (chosen, owner(c.plot)) {
                (Some(_), _) if c.outside_gate => "chosen from the acceleration window: the target manoeuvres".to_string(),
                (Some(&(_, w)), _) if mine.len() > 1 => format!("weighted {w:.2} with the gate's other plots (PDA)"),
                (Some(_), _) => "chosen".to_string(),
                (None, Some(o)) => format!("taken by track {}", tracker.tracks[o].id),
                (None, None) if !mine.is_empty() => format!("a cheaper plot was chosen (D² {:.1})", h.d2(ti, mine[0].0)),
                (None, None) => format!("costlier than going without (D² {:.1} against {MISS_COST_D2})", c.d2),
            };
            CandidateView {
                plot: Some(c.plot),
                position: positions[c.plot],
                cost: c.d2,
                chosen: chosen.is_some(),
                reason,
            }
        })
        .collect();
    let g = &h.gates[ti];
    let corner = EastNorth::new(gate.listed_m, gate.listed_m);
    for pi in near.grid.plots_in(cell_of(gate.centre - corner), cell_of(gate.centre + corner)) {
        let p = &positions[pi];
        if (*p - gate.centre).norm_m() <= gate.listed_m && !out.iter().any(|c| c.plot == Some(pi)) {
            let rel = *p - gate.antenna;
            out.push(CandidateView {
                plot: Some(pi),
                position: *p,
                cost: g.distance2(rel.norm_m(), rel.bearing_deg()),
                chosen: false,
                reason: "outside the gate".into(),
            });
        }
    }
    out.sort_by(|x, y| x.cost.total_cmp(&y.cost));
    out
}

impl TrackerInspection {
    /// The last scan's places moved into the tracks' new frame with them, so the inspector
    /// draws them where the tracks are until the next scan. Histories and innovations are not
    /// places (changes of status; range and across the line of sight) and stay as they are.
    pub(super) fn reframe(&mut self, change: &super::FrameChange) {
        let at = self.time;
        for t in &mut self.tracks {
            t.position = change.place(at, t.position);
            t.velocity = change.velocity(t.velocity);
            t.innovation_m = t.innovation_m.map(|i| i.turned_deg(change.turn_deg));
            if let Some(g) = t.gate.as_mut() {
                (g.centre, g.antenna) = (change.place(at, g.centre), change.place(at, g.antenna));
                g.bearing_deg = crate::core::geo::wrap_360(g.bearing_deg + change.turn_deg);
            }
            for c in &mut t.candidates {
                c.position = change.place(at, c.position);
            }
        }
    }

    /// Records a scan: `before` from ahead of the updates, `dropped` the tentative tracks the
    /// initiator dropped (id and why), `events` what the navigator was told.
    pub(super) fn record(&mut self, tracker: &Tracker, before: Before, dropped: Vec<(u32, String)>, events: &[TrackEvent], time: UtcTime, own: &OwnMotion) {
        self.scan = tracker.scans_stepped;
        self.time = time;
        let config = &tracker.config;
        let mut by_id: BTreeMap<u32, BeforeTrack> = before.tracks.into_iter().map(|b| (b.id, b)).collect();
        for (id, why) in dropped {
            self.note(id, "dropped", why);
        }
        self.tracks.clear();
        for t in &tracker.tracks {
            let b = by_id.remove(&t.id);
            let (gate, candidates, innovation_m, gains) = match b {
                Some(b) => {
                    self.note_changes(t, b.status, b.manoeuvring, &b.candidates, events, config);
                    let innovation = b.predicted.and_then(|p| t.history.back().map(|(_, z)| *z - p));
                    if let Some(d) = innovation {
                        self.note_innovation(t.id, d, &b.gate);
                    }
                    (Some(b.gate), b.candidates, innovation, b.predicted.map(|_| b.gains))
                }
                None => {
                    self.note_new(t, events, config);
                    (None, Vec::new(), None, None)
                }
            };
            let (position, velocity) = t.state_at(time, own);
            self.tracks.push(TrackScan {
                id: t.id,
                status: t.status,
                gate,
                candidates,
                innovation_m,
                gains,
                score: t.score,
                score_max: t.score_max,
                hits: t.hits,
                consecutive_misses: t.consecutive_misses,
                manoeuvring: t.manoeuvring,
                position,
                velocity,
            });
        }
    }

    fn note_new(&mut self, t: &Track, events: &[TrackEvent], config: &TrackerConfig) {
        self.note(t.id, "tentative", "two plots within a ship's reach of each other in consecutive scans".into());
        if events.contains(&TrackEvent::Confirmed { id: t.id }) {
            self.note(t.id, "firm", confirmed_because(t, config));
        }
    }

    fn note_changes(
        &mut self,
        t: &Track,
        was: TrackStatus,
        was_manoeuvring: bool,
        candidates: &[CandidateView],
        events: &[TrackEvent],
        config: &TrackerConfig,
    ) {
        if events.contains(&TrackEvent::Confirmed { id: t.id }) {
            self.note(t.id, "firm", confirmed_because(t, config));
        }
        if t.consecutive_misses > 0 && was != TrackStatus::Lost {
            let why = match candidates.iter().find(|c| c.reason != "outside the gate") {
                Some(c) => format!("no plot taken ({}): miss {} of {}", c.reason, t.consecutive_misses, config.max_missed),
                None => format!("no plot in the gate: miss {} of {}", t.consecutive_misses, config.max_missed),
            };
            self.note(t.id, "coasting", why);
        } else if t.hits > 0 && self.last_status(t.id) == Some("coasting") {
            self.note(t.id, "tracking", "a plot in the gate again".into());
        }
        if t.manoeuvring && !was_manoeuvring {
            self.note(
                t.id,
                "manoeuvring",
                "manoeuvre detected: its last innovations were too large for a straight course".into(),
            );
        } else if !t.manoeuvring && was_manoeuvring {
            self.note(t.id, "steady", "manoeuvre over: the plots since fit a straight course".into());
        }
        if t.status == TrackStatus::Lost && was == TrackStatus::Firm {
            self.note(t.id, "lost", t.lost_because.map_or_else(|| "lost".into(), |why| why.describe(t)));
        }
    }

    fn note_innovation(&mut self, id: u32, d: EastNorth, gate: &GateView) {
        // the line of sight from the antenna, clockwise from north
        let (sin_b, cos_b) = gate.bearing_deg.to_radians().sin_cos();
        let series = self.innovations.entry(id).or_default();
        if series.len() == INNOVATIONS_PER_TRACK {
            series.pop_front();
        }
        series.push_back(Innovation {
            scan: self.scan,
            time: self.time,
            range_m: d.east_m * sin_b + d.north_m * cos_b,
            across_m: d.east_m * cos_b - d.north_m * sin_b,
            sigma_range_m: gate.sigma_range_m,
            sigma_across_m: gate.sigma_across_m,
        });
    }

    fn last_status(&self, id: u32) -> Option<&'static str> {
        self.history.get(&id)?.last().map(|e| e.status)
    }

    fn note(&mut self, id: u32, status: &'static str, reason: String) {
        if !self.history.contains_key(&id) {
            self.order.push_back(id);
            if self.order.len() > TRACKS_REMEMBERED {
                let oldest = self.order.pop_front().expect("longer than the limit");
                self.history.remove(&oldest);
                self.innovations.remove(&oldest);
            }
        }
        let h = self.history.entry(id).or_default();
        if h.len() == HISTORY_PER_TRACK {
            h.remove(1);
        }
        h.push(Transition {
            scan: self.scan,
            time: self.time,
            status,
            reason,
        });
    }
}

fn confirmed_because(t: &Track, config: &TrackerConfig) -> String {
    match config.confirmation {
        Confirmation::Score => format!("confirmed by score: {:.1} reached the threshold {:.1}", t.score, config.confirm_score()),
        Confirmation::MOfN => format!("confirmed by M-of-N: {} hits within {} scans", t.hits, config.confirm_window),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A target 4 km north going east at 5 m/s, seen at scan `k`.
    fn target(k: u32) -> Plot {
        let p = EastNorth::new(-500.0 + 12.5 * k as f64, 4000.0);
        Plot::measured(UtcTime::from_seconds(1e9 + 2.5 * k as f64), p.norm_m(), p.bearing_deg(), EastNorth::default())
    }

    fn inspecting() -> Tracker {
        let mut t = Tracker::new(TrackerConfig::default());
        t.set_inspecting(true);
        t
    }

    #[test]
    fn a_target_that_fades_is_lost_after_four_misses_at_the_fourth_scan_without_it() {
        let mut tracker = inspecting();
        for k in 0..12 {
            tracker.step(&[target(k)], &OwnMotion::default());
        }
        let id = tracker.tracks()[0].id;
        assert_eq!(tracker.tracks()[0].status, TrackStatus::Firm);
        // the echo fades for five scans: nothing but a far clutter plot
        let clutter = |k: u32| Plot::measured(UtcTime::from_seconds(1e9 + 2.5 * k as f64), 9000.0, 200.0, EastNorth::default());
        for k in 12..17 {
            tracker.step(&[clutter(k)], &OwnMotion::default());
        }
        let h = &tracker.inspection().unwrap().history[&id];
        let lost: Vec<&Transition> = h.iter().filter(|e| e.status == "lost").collect();
        assert_eq!(lost.len(), 1, "{h:#?}");
        // scans are counted from 1: the twelve with the echo, then misses in scans 13 … 16
        assert_eq!((lost[0].scan, lost[0].reason.as_str()), (16, "lost after 4 misses"), "{h:#?}");
        let misses: Vec<(u32, &str)> = h.iter().filter(|e| e.status == "coasting").map(|e| (e.scan, e.reason.as_str())).collect();
        assert_eq!(
            misses,
            [
                (13, "no plot in the gate: miss 1 of 4"),
                (14, "no plot in the gate: miss 2 of 4"),
                (15, "no plot in the gate: miss 3 of 4"),
                (16, "no plot in the gate: miss 4 of 4")
            ]
        );
        assert_eq!(h[0].status, "tentative");
        assert!(h.iter().any(|e| e.status == "firm" && e.reason.starts_with("confirmed by score")), "{h:#?}");
    }

    #[test]
    fn each_plot_near_a_gate_says_why_it_was_or_was_not_taken() {
        let mut tracker = inspecting();
        for k in 0..12 {
            tracker.step(&[target(k)], &OwnMotion::default());
        }
        // the target's echo, a second echo 30 m beside it, and one beyond the acceleration
        // window but within the search's margin
        let h = tracker.inspection().unwrap().tracks[0].gate.as_ref().unwrap().half_range_m;
        let p = target(12);
        let beside = Plot {
            range_m: p.range_m + 30.0,
            ..p
        };
        let off = Plot {
            range_m: p.range_m + ACCELERATION_WINDOW * h + 100.0,
            ..p
        };
        tracker.step(&[p, beside, off], &OwnMotion::default());
        let scan = &tracker.inspection().unwrap().tracks[0];
        let reasons: Vec<(Option<usize>, bool, &str)> = scan.candidates.iter().map(|c| (c.plot, c.chosen, c.reason.as_str())).collect();
        assert_eq!(reasons[0], (Some(0), true, "chosen"), "{reasons:?}");
        assert_eq!((reasons[1].0, reasons[1].1), (Some(1), false));
        assert!(reasons[1].2.starts_with("a cheaper plot was chosen"), "{reasons:?}");
        assert_eq!(reasons[2], (Some(2), false, "outside the gate"), "{reasons:?}");
        assert!(scan.candidates[0].cost < scan.candidates[1].cost && scan.candidates[1].cost < scan.candidates[2].cost);
        let inn = scan.innovation_m.unwrap();
        assert!(inn.norm_m() < 20.0, "{inn:?}");
        let (alpha, beta) = scan.gains.unwrap();
        assert!(alpha > 0.0 && alpha < 1.0 && beta > 0.0 && beta < alpha, "{:?}", scan.gains);
        let g = scan.gate.as_ref().unwrap();
        assert!((g.centre - p.position()).norm_m() < 20.0 && g.half_range_m > 0.0, "{g:?}");
    }

    #[test]
    fn inspecting_changes_nothing_the_tracker_does() {
        let mut plain = Tracker::new(TrackerConfig::default());
        let mut seen = inspecting();
        let mut rng = crate::core::rng::FastRng::new(7);
        for k in 0..40 {
            let mut plots = vec![target(k)];
            for _ in 0..20 {
                plots.push(Plot::measured(
                    target(k).time,
                    500.0 + 8000.0 * rng.uniform(),
                    360.0 * rng.uniform(),
                    EastNorth::default(),
                ));
            }
            assert_eq!(plain.step(&plots, &OwnMotion::default()), seen.step(&plots, &OwnMotion::default()), "scan {k}");
            assert_eq!(plain.tracks(), seen.tracks(), "scan {k}");
        }
        assert!(seen.inspection().unwrap().history.len() > 1);
    }

    /// A target that steps 60 m towards the antenna at one scan: the innovation series has that
    /// scan's jump on the line of sight, not across it, and the scans around it small.
    #[test]
    fn the_innovations_follow_the_line_of_sight_and_are_kept_per_track() {
        let mut tracker = inspecting();
        for k in 0..10 {
            let mut p = target(k);
            if k == 8 {
                p = Plot::measured(p.time, p.range_m - 60.0, p.bearing_deg, EastNorth::default());
            }
            tracker.step(&[p], &OwnMotion::default());
        }
        let id = tracker.tracks()[0].id;
        let series = &tracker.inspection().unwrap().innovations[&id];
        let at = |scan: u32| series.iter().find(|i| i.scan == scan).unwrap_or_else(|| panic!("scan {scan}: {series:#?}"));
        let jump = at(9);
        assert!((jump.range_m + 60.0).abs() < 15.0 && jump.across_m.abs() < 10.0, "{jump:?}");
        assert!(at(8).range_m.abs() < 10.0 && at(8).across_m.abs() < 10.0, "{:?}", at(8));
        assert!(jump.sigma_range_m > 0.0 && series.iter().is_sorted_by_key(|i| i.scan));
        for k in 10..(10 + INNOVATIONS_PER_TRACK as u32 + 5) {
            tracker.step(&[target(k)], &OwnMotion::default());
        }
        assert_eq!(tracker.inspection().unwrap().innovations[&id].len(), INNOVATIONS_PER_TRACK);
    }

    /// A change of frame moves the last scan's gate, plot and track with the track itself: the
    /// heading of 090° coming to the head-up frame puts what was 4 km ahead 4 km east.
    #[test]
    fn the_last_scan_s_places_move_with_the_tracks_at_a_change_of_frame() {
        let mut tracker = inspecting();
        for k in 0..8 {
            tracker.step(&[target(k)], &OwnMotion::default());
        }
        let at = tracker.inspection().unwrap().time;
        tracker.change_frame(&super::super::FrameChange {
            at,
            turn_deg: 90.0,
            own_before: OwnMotion::default(),
            own_after: OwnMotion::default(),
        });
        let i = tracker.inspection().unwrap();
        let (scan, track) = (&i.tracks[0], &tracker.tracks()[0]);
        assert!((scan.position - track.state_at(at, &OwnMotion::default()).0).norm_m() < 1.0, "{scan:?}");
        let gate = scan.gate.as_ref().unwrap();
        assert!((gate.centre.east_m - 4000.0).abs() < 150.0 && gate.centre.north_m.abs() < 600.0, "{gate:?}");
        assert!((gate.bearing_deg - 90.0).abs() < 10.0, "{gate:?}");
        assert!(
            !scan.candidates.is_empty() && scan.candidates.iter().all(|c| c.position.east_m > 3500.0),
            "{:?}",
            scan.candidates
        );
    }
}
