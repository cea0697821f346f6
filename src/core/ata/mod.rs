//! ATA: automatic radar target tracking (seed 002, IEC 62388 / MSC.192(79)).
//!
//! # Brief overview
//! [`Tracker::step`] takes one scan's [`Plot`]s and own ship's state and reads like Stone
//! Soup's `MultiTargetTracker`: delete the tracks reported lost, gate every track's prediction
//! (the hypothesiser, `hypothesiser.rs` on [`gate`]), associate ([`associate`]), update or coast
//! (the updater, `updater.rs` on [`filter`], with `manoeuvre.rs`), confirm or lose (`deleter.rs`),
//! and initiate from the plots left over (the initiator, `initiator.rs`). It returns what
//! happened ([`TrackEvent`]) beside the tracks. A [`Track`] (`track.rs`) predicts itself (eq. 11);
//! the measurement noise every part sizes things by is in `measurement.rs`.
//!
//! Track life (seed 002 "input, tentative, firm, deleted", plus the lost state a navigator
//! sees): an unassociated plot is an **input** track (kept as the plot alone); a plot in the
//! next scan within the distance a ship can cover makes the pair a **tentative** track; it becomes
//! **firm** when its track score — the log-likelihood ratio of target against clutter, with the
//! clutter density measured where its plots are (`score.rs`) — passes the threshold for the
//! chosen false-track probability, or is dropped when the score falls; or, with
//! [`Confirmation::MOfN`], after [`TrackerConfig::confirm_hits`] hits within
//! [`TrackerConfig::confirm_window`] scans. A firm track with no plot for
//! [`TrackerConfig::max_missed`] consecutive scans (4, as in the paper), or whose gate would
//! grow past the largest step, is **lost** — reported once with a lost-target event — and then
//! deleted. Each track keeps its past plot positions in a ring buffer (the paper's linked list).
//!
//! **Acceleration window** (seed 002: "whether the selected plot lies inside or outside the
//! pre-set window for judging acceleration decides which α-β gains are used"): a firm track
//! also takes a plot outside its gate but inside [`ACCELERATION_WINDOW`] × the gate; such a plot
//! means the target is manoeuvring, and the filter switches to the manoeuvre gains. Without it a
//! turning target leaves its gate before the filter notices, and the track is lost.
//!
//! Filtering is in the local east/north plane with own ship's motion removed (plots are placed
//! at the antenna position of their own spoke). Measurement noise is carried in metres: range
//! noise, bearing noise × range, and target glint. The paper's separate range and bearing
//! filters are [`FilterFrame::Polar`], for comparison (BENCHMARKS.md).

pub mod associate;
pub mod cpa;
pub mod csvio;
mod deleter;
pub mod filter;
pub mod gate;
mod grid;
mod hypothesiser;
pub mod imo;
mod initiator;
pub mod inspect;
mod manoeuvre;
pub mod measurement;
pub mod score;
mod track;
mod updater;

pub use deleter::LossReason;
pub use hypothesiser::ACCELERATION_WINDOW;
pub use score::Confirmation;
pub use track::{FrameChange, Track, TrackReport};

use crate::core::geo::{EastNorth, KN_MS, wrap_180, wrap_360};
use crate::core::sensors::UtcTime;
use associate::Association;

/// A firm track is under way ([`Tracker::tracks_under_way`]) when its plots moved this far …
pub const UNDER_WAY_MIN_M: f64 = 50.0;
/// … over at least this long (of the last minute) …
pub const UNDER_WAY_MIN_S: f64 = 20.0;
/// … at this net speed or more.
pub const UNDER_WAY_MIN_KN: f64 = 3.0;
use serde::Serialize;

/// One detected echo.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Plot {
    pub time: UtcTime,
    pub range_m: f64,
    /// True bearing from the antenna.
    pub bearing_deg: f64,
    pub amplitude: f64,
    /// Extent of the echo in range and bearing.
    pub range_extent_m: f64,
    pub bearing_extent_deg: f64,
    /// Antenna position when the echo was received.
    pub antenna: EastNorth,
    /// The echo has held still for sweeps (a moored boat, a buoy): a new track on it starts
    /// from rest and is paired only with an echo where it was.
    pub still: bool,
}

impl Plot {
    /// A point measurement (no extent known): what a plot file or a simulated sensor gives.
    pub fn measured(time: UtcTime, range_m: f64, bearing_deg: f64, antenna: EastNorth) -> Plot {
        Plot {
            time,
            range_m,
            bearing_deg,
            amplitude: 200.0,
            range_extent_m: 0.0,
            bearing_extent_deg: 0.0,
            antenna,
            still: false,
        }
    }

    pub fn position(&self) -> EastNorth {
        self.antenna + EastNorth::from_polar(self.range_m, self.bearing_deg)
    }
}

/// Own ship's motion as the tracker uses it (default: at rest at the plane's origin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct OwnMotion {
    pub position: EastNorth,
    /// Velocity, m/s east/north (from log and gyro, or GNSS).
    pub velocity: EastNorth,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TrackStatus {
    Tentative,
    Firm,
    Lost,
}

impl TrackStatus {
    pub fn label(self) -> &'static str {
        match self {
            TrackStatus::Tentative => "tentative",
            TrackStatus::Firm => "firm",
            TrackStatus::Lost => "lost",
        }
    }
}

/// Which coordinates the filters run in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum FilterFrame {
    /// East/north, ground-stabilised, own motion removed (default).
    #[default]
    Cartesian,
    /// Range and bearing from own ship, each with its own alpha-beta filter (seed 002).
    Polar,
}

/// Tracker settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackerConfig {
    pub association: Association,
    pub frame: FilterFrame,
    /// Range measurement noise σ, metres (pulse + quantisation).
    pub sigma_range_m: f64,
    /// Bearing measurement noise σ, degrees.
    pub sigma_bearing_deg: f64,
    /// Target glint σ, metres (along a large ship's length).
    pub sigma_glint_m: f64,
    /// Target acceleration σ (γ of eq. 1–4 and the process noise of the tracking index), m/s².
    pub gamma_ms2: f64,
    /// Nominal scan period, s.
    pub scan_s: f64,
    /// Fastest relative speed a new track may have (MSC.192: 100 kn).
    pub max_speed_kn: f64,
    /// Score-based (default) or M-of-N confirmation and deletion (`score.rs`).
    pub confirmation: Confirmation,
    /// M-of-N: hits to confirm, within this many scans.
    pub confirm_hits: u32,
    pub confirm_window: u32,
    /// Score: the probability of confirming a false track (α of Wald's test).
    pub false_track_probability: f64,
    /// Score: the probability of dropping a true tentative track (β).
    pub true_track_deletion_probability: f64,
    /// Score: new targets expected in the picture per scan (β_NT over the picture's area).
    pub new_targets_per_scan: f64,
    /// Score: targets expected in the picture when the tracker starts (its first scan's
    /// echoes are all new).
    pub targets_at_start: f64,
    /// Score and filter start: the speed over ground a new target is expected to have, per axis
    /// (the second plot's reach in its score, and the σ of the velocity prior a new track starts
    /// from, `filter`; the initiator's reach is [`Self::max_speed_kn`]).
    pub typical_speed_kn: f64,
    /// The picture's range scale, metres (its area is where new targets and clutter are).
    pub picture_range_m: f64,
    /// Side of the clutter map's cells, metres.
    pub clutter_cell_m: f64,
    /// Consecutive missed scans after which a firm track is lost (seed 002: 4).
    pub max_missed: u32,
    /// Sum of the last three normalised innovations above which a manoeuvre is declared.
    pub manoeuvre_nis: f64,
    /// Probability of detection and clutter plots per gate, for PDA.
    pub pd: f64,
    pub clutter_per_gate: f64,
    /// Past positions kept per track.
    pub history_len: usize,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            association: Association::default(),
            frame: FilterFrame::Cartesian,
            sigma_range_m: 25.0,
            sigma_bearing_deg: 0.25,
            sigma_glint_m: 20.0,
            gamma_ms2: 0.005,
            scan_s: 2.5,
            max_speed_kn: 100.0,
            confirmation: Confirmation::default(),
            confirm_hits: 5,
            confirm_window: 6,
            false_track_probability: 1e-4,
            true_track_deletion_probability: 0.01,
            new_targets_per_scan: 0.5,
            targets_at_start: 10.0,
            typical_speed_kn: 15.0,
            picture_range_m: measurement::REFERENCE_RANGE_M,
            clutter_cell_m: measurement::REFERENCE_RANGE_M / measurement::CLUTTER_CELLS_PER_RANGE,
            max_missed: 4,
            manoeuvre_nis: 40.0,
            pd: 0.9,
            clutter_per_gate: 0.01,
            history_len: 64,
        }
    }
}

/// Things the navigator is told about.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum TrackEvent {
    Confirmed { id: u32 },
    Lost { id: u32 },
}

/// The track-while-scan tracker.
#[derive(Debug, Clone, Serialize)]
pub struct Tracker {
    pub config: TrackerConfig,
    tracks: Vec<Track>,
    /// Seed 002's input tracks: the plots of the last scan (by score, of the last two) that no
    /// track took, each waiting for a plot within reach to become a tentative track, with the
    /// scans it has waited. Kept as plots, not tracks, so a scan of clutter costs a copy, not a
    /// track apiece.
    inputs: Vec<initiator::Input>,
    next_id: u32,
    /// Scans stepped so far.
    scans_stepped: u32,
    /// Where clutter plots fall, for the track score.
    clutter: score::ClutterMap,
    /// The reasons of the last scan and the tracks' histories, when inspecting.
    #[serde(skip)]
    inspection: Option<Box<inspect::TrackerInspection>>,
}

impl Tracker {
    pub fn new(config: TrackerConfig) -> Self {
        Self {
            config,
            tracks: Vec::new(),
            inputs: Vec::new(),
            next_id: 1,
            scans_stepped: 0,
            clutter: score::ClutterMap::default(),
            inspection: None,
        }
    }

    /// A tracker with no tracks that goes on numbering from where this one was: a number seen
    /// before (in an alert, a selection, a tracks file) does not name another target soon
    /// (TTM's two-digit field repeats every hundred).
    pub fn restarted(&self) -> Self {
        Self {
            next_id: self.next_id,
            ..Self::new(self.config.clone())
        }
    }

    /// Every track moved into another frame (a heading or a position came or went), so that
    /// tracks, their numbers and their alarms go on across the change. The plots waiting to start
    /// tracks and the clutter map are of the old frame and are dropped.
    pub fn change_frame(&mut self, change: &FrameChange) {
        for t in &mut self.tracks {
            t.reframe(change);
        }
        if let Some(i) = self.inspection.as_mut() {
            i.reframe(change);
        }
        self.inputs.clear();
        self.clutter = score::ClutterMap::default();
    }

    /// Drops the tracks `is_gone` picks, and says which: coming onto the chart shows some of
    /// those made in the radar's own frame to be charted land's echoes, which the chart's plots
    /// leave out from now on (they would only coast and be lost).
    pub fn drop_tracks(&mut self, mut is_gone: impl FnMut(&Track) -> bool) -> Vec<u32> {
        let mut gone = Vec::new();
        self.tracks.retain(|t| {
            let drop = is_gone(t);
            if drop {
                gone.push(t.id);
            }
            !drop
        });
        gone
    }

    /// Records the reasons of every scan from now on (or stops, and forgets them).
    pub fn set_inspecting(&mut self, on: bool) {
        if on != self.inspection.is_some() {
            self.inspection = on.then(Box::default);
        }
    }

    /// When the coming scan ends (its last spoke), for the inspection's times: a scan without
    /// plots has no time of its own.
    pub fn set_scan_end(&mut self, t: UtcTime) {
        if let Some(i) = self.inspection.as_mut() {
            i.scan_end = Some(t);
        }
    }

    /// The last scan's reasons and the tracks' histories, when inspecting.
    pub fn inspection(&self) -> Option<&inspect::TrackerInspection> {
        self.inspection.as_deref()
    }

    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// The firm tracks under way, once a scan, for [`Track::expects`]: a ship closing slowly
    /// along the line of sight overlaps its own echo scan after scan, and the stationary-echo
    /// map cannot tell its smear from a pier's. Under way: its plots of the last minute (at
    /// least [`UNDER_WAY_MIN_S`]) moved [`UNDER_WAY_MIN_M`] or more, at [`UNDER_WAY_MIN_KN`] or
    /// more net — a still echo's jitter goes nowhere.
    pub fn tracks_under_way(&self) -> Vec<&Track> {
        self.tracks
            .iter()
            .filter(|t| t.status == TrackStatus::Firm)
            .filter(|t| {
                let recent = t.history.iter().rev().take_while(|(time, _)| t.time.seconds_since(*time) <= 60.0);
                let (Some(&(t0, p0)), Some(&(t1, p1))) = (recent.last(), t.history.back()) else {
                    return false;
                };
                let (moved_m, over_s) = ((p1 - p0).norm_m(), t1.seconds_since(t0));
                over_s >= UNDER_WAY_MIN_S && moved_m >= UNDER_WAY_MIN_M && moved_m / over_s >= UNDER_WAY_MIN_KN * KN_MS
            })
            .collect()
    }

    /// One scan: delete the tracks reported lost, gate, associate, update or coast, confirm or
    /// lose, and initiate from the plots left over.
    pub fn step(&mut self, plots: &[Plot], own: &OwnMotion) -> Vec<TrackEvent> {
        self.scans_stepped += 1;
        deleter::delete_reported_lost(&mut self.tracks);
        // each plot's position once (a sine and a cosine each)
        let positions: Vec<EastNorth> = plots.iter().map(Plot::position).collect();
        let hypotheses = hypothesiser::hypothesise(&self.config, &self.tracks, plots, &positions, own);
        let assignment = associate::associate_established_first(&self.config, &self.tracks, plots.len(), &hypotheses.candidates);
        self.observe_clutter(&positions, &assignment.per_track);
        let before = self
            .inspection
            .is_some()
            .then(|| inspect::Before::of(self, plots, &positions, &hypotheses, &assignment, own));
        let mut events = Vec::new();
        for (ti, assigned) in assignment.per_track.iter().enumerate() {
            let track = &mut self.tracks[ti];
            track.scans += 1;
            let event = if assigned.is_empty() {
                let beyond_largest_gate = updater::coast(track);
                track.add_score(self.config.miss_gain());
                deleter::lose_if_missed(track, beyond_largest_gate, &self.config)
            } else {
                let (pi, gate) = (assigned[0].0, &hypotheses.gates[ti]);
                let d2 = hypotheses.d2(ti, pi);
                let clutter = self.clutter.density_per_m2(positions[pi], self.config.clutter_floor_per_m2());
                track.add_score(self.config.detection_gain(gate.sigma_range_m, gate.sigma_across_m(), d2, clutter));
                let outside_gate = hypotheses.outside_gate(ti, pi);
                updater::update(track, assigned, plots, gate, outside_gate, own, &self.config);
                initiator::confirm(track, &self.config)
            };
            events.extend(event);
        }
        let dropped: Vec<(u32, String)> = match before {
            Some(_) => self
                .tracks
                .iter()
                .filter_map(|t| Some((t.id, initiator::drop_reason(t, &self.config)?.to_string())))
                .collect(),
            None => Vec::new(),
        };
        initiator::drop_unconfirmed(&mut self.tracks, &self.config);
        events.extend(self.initiate(plots, &positions, &assignment.used));
        if let (Some(before), Some(mut inspection)) = (before, self.inspection.take()) {
            let time = inspection.scan_end.take().or(plots.iter().map(|p| p.time).max()).unwrap_or(inspection.time);
            inspection.record(self, before, dropped, &events, time, own);
            self.inspection = Some(inspection);
        }
        events
    }

    /// The clutter map takes every plot of the scan that no firm track took, nor a tentative
    /// one more likely a target than not (score above 0): where ships are close together their
    /// own echoes would otherwise count as clutter and slow their confirmation.
    fn observe_clutter(&mut self, positions: &[EastNorth], per_track: &[Vec<(usize, f64)>]) {
        let mut firm_plot = vec![false; positions.len()];
        for (t, assigned) in self.tracks.iter().zip(per_track) {
            if t.status == TrackStatus::Firm || t.score > 0.0 {
                for (pi, _) in assigned {
                    firm_plot[*pi] = true;
                }
            }
        }
        let clutter = positions.iter().zip(&firm_plot).filter(|(_, f)| !**f).map(|(p, _)| *p);
        self.clutter.observe(self.config.clutter_cell_m, clutter);
    }

    /// Reports of every track at `t` (tentative, firm, and lost this scan).
    pub fn reports(&self, t: UtcTime, own: &OwnMotion) -> Vec<TrackReport> {
        self.tracks.iter().map(|tr| tr.report(t, own)).collect()
    }
}

/// Angle difference for error statistics, degrees in [0, 180].
pub fn angle_error_deg(a: f64, b: f64) -> f64 {
    wrap_180(wrap_360(a) - wrap_360(b)).abs()
}

#[cfg(test)]
mod clutter_tests;
#[cfg(test)]
mod tests;
