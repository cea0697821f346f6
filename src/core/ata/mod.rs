//! ATA: automatic radar target tracking (seed 002, IEC 62388 / MSC.192(79)).
//!
//! # Brief overview
//! [`Tracker::step`] takes one scan's [`Plot`]s and own ship's state and reads like Stone
//! Soup's `MultiTargetTracker`: predict every track to the scan, gate ([`gate`]), associate
//! ([`associate`]), update or coast ([`filter`]), delete, and initiate from the plots left over.
//! It returns what happened ([`TrackEvent`]) beside the tracks.
//!
//! Track life (seed 002 "input, tentative, firm, deleted", plus the lost state a navigator
//! sees): an unassociated plot is an **input** track (kept as the plot alone); a plot in the
//! next scan within the distance a ship can cover makes the pair a **tentative** track; it becomes
//! **firm** after [`TrackerConfig::confirm_hits`] hits within
//! [`TrackerConfig::confirm_window`] scans, or is dropped. A firm track with no plot for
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
pub mod filter;
pub mod gate;
pub mod imo;

use crate::core::geo::{EastNorth, KN_MS, wrap_180, wrap_360};
use crate::core::sensors::UtcTime;
use associate::{Association, Candidate, associate};
use filter::{AlphaBeta, MANOEUVRE_RESTART_N, kalata_gains};
use gate::{GATE_STEPS, Gate};
use serde::Serialize;
use std::collections::VecDeque;

/// The acceleration window, as a multiple of a firm track's gate (5σ against the gate's 3σ).
pub const ACCELERATION_WINDOW: f64 = 5.0 / 3.0;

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
        }
    }

    pub fn position(&self) -> EastNorth {
        self.antenna + EastNorth::from_polar(self.range_m, self.bearing_deg)
    }
}

/// Own ship's motion as the tracker uses it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
    pub confirm_hits: u32,
    pub confirm_window: u32,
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
            confirm_hits: 5,
            confirm_window: 6,
            max_missed: 4,
            manoeuvre_nis: 40.0,
            pd: 0.9,
            clutter_per_gate: 0.01,
            history_len: 64,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
enum State {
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

/// A track.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Track {
    pub id: u32,
    pub status: TrackStatus,
    state: State,
    pub last_update: UtcTime,
    /// Time the state refers to (last update or coast).
    pub time: UtcTime,
    pub created: UtcTime,
    pub hits: u32,
    pub scans: u32,
    pub consecutive_misses: u32,
    pub gate_step: usize,
    pub manoeuvring: bool,
    recent_nis: VecDeque<f64>,
    /// Whether each of the last three plots lay outside the gate (inside the acceleration window).
    recent_outside: VecDeque<bool>,
    calm_updates: u32,
    /// When the current manoeuvre was first seen: the look-back refit never reaches before it.
    manoeuvre_since: Option<UtcTime>,
    /// Past plot positions (ring buffer), oldest first.
    pub history: VecDeque<(UtcTime, EastNorth)>,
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
}

/// Things the navigator is told about.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum TrackEvent {
    Confirmed { id: u32 },
    Lost { id: u32 },
}

impl Track {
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

    fn prediction_factor(&self) -> f64 {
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
        }
    }
}

/// The track-while-scan tracker.
#[derive(Debug, Clone, Serialize)]
pub struct Tracker {
    pub config: TrackerConfig,
    tracks: Vec<Track>,
    /// Seed 002's input tracks: last scan's plots that no track took, each waiting for a plot
    /// within reach in this scan to become a tentative track. Kept as plots, not tracks, so a
    /// scan of clutter costs a copy, not a track apiece.
    inputs: Vec<Plot>,
    next_id: u32,
}

impl Tracker {
    pub fn new(config: TrackerConfig) -> Self {
        Self {
            config,
            tracks: Vec::new(),
            inputs: Vec::new(),
            next_id: 1,
        }
    }

    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Measurement variance per axis, m², at `range_m` (range, bearing and glint in metres).
    fn meas_var(&self, range_m: f64) -> (f64, f64) {
        let c = &self.config;
        let var_r = c.sigma_range_m.powi(2) + c.sigma_glint_m.powi(2);
        let var_cross = (range_m * c.sigma_bearing_deg.to_radians()).powi(2) + c.sigma_glint_m.powi(2);
        (var_r, var_cross)
    }

    fn steady_gains(&self, range_m: f64) -> (f64, f64) {
        let (vr, vc) = self.meas_var(range_m);
        let sigma_w = (0.5 * (vr + vc)).sqrt();
        kalata_gains(self.config.gamma_ms2 * self.config.scan_s.powi(2) / sigma_w)
    }

    /// A tentative track from an input plot `first` and the plot `p` that followed it.
    fn new_track(&mut self, first: &Plot, p: &Plot) -> Track {
        let mut t = self.start_track(first);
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

    fn start_track(&mut self, p: &Plot) -> Track {
        let (a, b) = self.steady_gains(p.range_m);
        let pos = p.position();
        let state = match self.config.frame {
            FilterFrame::Cartesian => State::Xy {
                e: AlphaBeta::new(pos.east_m, a, b),
                n: AlphaBeta::new(pos.north_m, a, b),
            },
            FilterFrame::Polar => State::RangeBearing {
                r: AlphaBeta::new(p.range_m, a, b),
                b: AlphaBeta::new(p.bearing_deg.to_radians(), a, b),
            },
        };
        let id = self.next_id;
        self.next_id += 1;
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

    /// The gate of track `t` for a plot seen from `antenna` at `time`.
    fn gate_for(&self, t: &Track, time: UtcTime, antenna: EastNorth, own: &OwnMotion) -> Gate {
        let (p, _) = t.state_at(time, own);
        let rel = p - antenna;
        let range = rel.norm_m().max(1.0);
        let (vr, vc) = self.meas_var(range);
        let c = &self.config;
        let k = t.prediction_factor();
        let sigma_w2 = 0.5 * (vr + vc);
        Gate::new(
            range,
            rel.bearing_deg(),
            vr + k * sigma_w2,
            (vc + k * sigma_w2) / (range * range),
            c.gamma_ms2,
            c.scan_s,
            t.gate_step,
        )
    }

    /// One scan: predict, gate, associate, update or coast, delete, initiate.
    pub fn step(&mut self, plots: &[Plot], own: &OwnMotion) -> Vec<TrackEvent> {
        let mut events = Vec::new();
        // drop the tracks lost last scan (they were reported once as lost)
        self.tracks.retain(|t| t.status != TrackStatus::Lost);

        // gate: a coarse grid keeps this near-linear in tracks + plots
        let cell = 1000.0;
        let key = |p: EastNorth| ((p.east_m / cell).floor() as i64, (p.north_m / cell).floor() as i64);
        let mut grid: associate::IndexMap<(i64, i64), Vec<usize>> = associate::IndexMap::default();
        // each plot's position once (a sine and a cosine each)
        let positions: Vec<EastNorth> = plots.iter().map(Plot::position).collect();
        for (i, p) in positions.iter().enumerate() {
            grid.entry(key(*p)).or_default().push(i);
        }
        let mut candidates = Vec::new();
        let scan_time = plots
            .iter()
            .map(|p| p.time)
            .max()
            .unwrap_or_else(|| self.tracks.iter().map(|t| t.time).max().unwrap_or_default());
        let mut gates = Vec::with_capacity(self.tracks.len());
        for (ti, t) in self.tracks.iter().enumerate() {
            let g = self.gate_for(t, scan_time, own.position, own);
            let (centre, _) = t.state_at(scan_time, own);
            let firm = t.status != TrackStatus::Tentative;
            let window = if firm { ACCELERATION_WINDOW } else { 1.0 };
            let reach = window * g.half_range_m.max(g.half_bearing_deg.to_radians() * g.range_m) + 200.0;
            let (k0, k1) = (key(centre - EastNorth::new(reach, reach)), key(centre + EastNorth::new(reach, reach)));
            for kx in k0.0..=k1.0 {
                for ky in k0.1..=k1.1 {
                    for &pi in grid.get(&(kx, ky)).map(|v| v.as_slice()).unwrap_or(&[]) {
                        let p = &plots[pi];
                        // each plot is judged from its own antenna position and time
                        let gp = if p.time == scan_time && (p.antenna - own.position).norm_m() < 1.0 {
                            g
                        } else {
                            self.gate_for(t, p.time, p.antenna, own)
                        };
                        if gp.contains(p.range_m, p.bearing_deg) {
                            candidates.push(Candidate {
                                track: ti,
                                plot: pi,
                                d2: gp.distance2(p.range_m, p.bearing_deg),
                                outside_gate: false,
                            });
                        } else if firm && gp.scaled(window).contains(p.range_m, p.bearing_deg) {
                            // a plot in the acceleration window beats losing the track, but a plot
                            // inside the gate beats it
                            let d2 = gp.distance2(p.range_m, p.bearing_deg).min(0.9 * associate::MISS_COST_D2);
                            candidates.push(Candidate {
                                track: ti,
                                plot: pi,
                                d2,
                                outside_gate: true,
                            });
                        }
                    }
                }
            }
            gates.push(g);
        }
        // pairs taken from the acceleration window (rare): sorted for lookup after the update
        let mut outside_gate: Vec<(usize, usize)> = candidates.iter().filter(|c| c.outside_gate).map(|c| (c.track, c.plot)).collect();
        outside_gate.sort_unstable();
        // Established tracks first: a new track's wide gate makes every plot look close to it,
        // and it would otherwise starve the firm track it grew beside. Tentative tracks then
        // share what is left, greedily (algorithm 1): in dense clutter their wide gates overlap
        // into clusters too large for an optimal assignment, and a wrong plot there costs only
        // a tentative track.
        let firm_first: Vec<Candidate> = candidates
            .iter()
            .copied()
            .filter(|c| self.tracks[c.track].status != TrackStatus::Tentative)
            .collect();
        let mut assignment = associate(
            self.config.association,
            self.tracks.len(),
            plots.len(),
            &firm_first,
            self.config.pd,
            self.config.clutter_per_gate,
        );
        let mut taken = vec![false; plots.len()];
        for (q, _) in assignment.per_track.iter().flatten() {
            taken[*q] = true;
        }
        let rest: Vec<Candidate> = candidates
            .iter()
            .copied()
            .filter(|c| self.tracks[c.track].status == TrackStatus::Tentative && !taken[c.plot])
            .collect();
        let second = associate(
            self.config.association,
            self.tracks.len(),
            plots.len(),
            &rest,
            self.config.pd,
            self.config.clutter_per_gate,
        );
        for (t, a) in second.per_track.into_iter().enumerate() {
            if !a.is_empty() {
                assignment.per_track[t] = a;
            }
        }
        for (u, v) in assignment.used.iter_mut().zip(second.used) {
            *u |= v;
        }

        // update or coast
        let config = self.config.clone();
        for (ti, assigned) in assignment.per_track.iter().enumerate() {
            let steady = self.steady_gains(gates[ti].range_m);
            let (meas_vr, meas_vc) = self.meas_var(gates[ti].range_m);
            let t = &mut self.tracks[ti];
            t.scans += 1;
            if assigned.is_empty() {
                t.consecutive_misses += 1;
                t.gate_step += 1;
                let lost = t.consecutive_misses >= config.max_missed || t.gate_step >= GATE_STEPS.len();
                t.gate_step = t.gate_step.min(GATE_STEPS.len() - 1);
                if t.status == TrackStatus::Firm && lost {
                    t.status = TrackStatus::Lost;
                    events.push(TrackEvent::Lost { id: t.id });
                }
                continue;
            }
            // the measurement: one plot, or the PDA-weighted mean position (weights sum < 1:
            // the rest is the chance that none of them is the target)
            let w_sum: f64 = assigned.iter().map(|a| a.1).sum();
            let p0 = &plots[assigned[0].0];
            let time = p0.time;
            let z = if assigned.len() == 1 && (w_sum - 1.0).abs() < 1e-12 {
                p0.position()
            } else {
                let (pred, _) = t.state_at(time, own);
                let inn = assigned
                    .iter()
                    .fold(EastNorth::default(), |acc, (pi, w)| acc + (plots[*pi].position() - pred) * *w);
                pred + inn
            };
            let dt = time.seconds_since(t.time);
            let nu = match &mut t.state {
                State::Xy { e, n } => {
                    e.alpha_ss = steady.0;
                    e.beta_ss = steady.1;
                    n.alpha_ss = steady.0;
                    n.beta_ss = steady.1;
                    EastNorth::new(e.update(z.east_m, dt), n.update(z.north_m, dt))
                }
                State::RangeBearing { r, b } => {
                    let rel = z - p0.antenna;
                    let zr = rel.norm_m();
                    let zb_raw = rel.bearing_deg().to_radians();
                    let pred_b = b.predicted(dt);
                    let zb = pred_b + wrap_180((zb_raw - pred_b).to_degrees()).to_radians();
                    r.alpha_ss = steady.0;
                    r.beta_ss = steady.1;
                    b.alpha_ss = steady.0;
                    b.beta_ss = steady.1;
                    let nr = r.update(zr, dt);
                    let nb = b.update(zb, dt);
                    EastNorth::new(nb * zr, nr)
                }
            };
            t.time = time;
            t.last_update = time;
            t.hits += 1;
            t.consecutive_misses = 0;
            t.gate_step = t.gate_step.saturating_sub(1);
            if t.history.len() == config.history_len {
                t.history.pop_front();
            }
            t.history.push_back((time, p0.position()));
            // manoeuvre detection: two of the last three plots in the acceleration window, or
            // the normalised innovations of the last three scans summing too high; while
            // manoeuvring, every plot beyond 3σ restarts the memory again, so the filter follows
            // the whole turn; six quiet plots end it
            let g = &gates[ti];
            let s2 = g.sigma_range_m.powi(2).max((g.sigma_bearing_deg.to_radians() * g.range_m).powi(2));
            let nis = (nu.east_m.powi(2) + nu.north_m.powi(2)) / s2;
            t.recent_nis.push_back(nis);
            t.recent_outside.push_back(outside_gate.binary_search(&(ti, assigned[0].0)).is_ok());
            if t.recent_nis.len() > 3 {
                t.recent_nis.pop_front();
                t.recent_outside.pop_front();
            }
            let nis_sum: f64 = t.recent_nis.iter().sum();
            let outside = t.recent_outside.iter().filter(|o| **o).count();
            let starts = !t.manoeuvring && t.hits > 6 && (outside >= 2 || (t.recent_nis.len() == 3 && nis_sum > config.manoeuvre_nis));
            let continues = t.manoeuvring && nis > 9.0;
            if starts {
                // the manoeuvre began with the first of the plots that gave it away
                let back = t.recent_nis.len().saturating_sub(1) as f64 * config.scan_s;
                t.manoeuvre_since = Some(time.plus_seconds(-back - 0.1));
            }
            if starts || continues {
                t.manoeuvring = true;
                t.calm_updates = 0;
                match &mut t.state {
                    State::Xy { e, n } => {
                        e.restart(MANOEUVRE_RESTART_N);
                        n.restart(MANOEUVRE_RESTART_N);
                    }
                    State::RangeBearing { r, b } => {
                        r.restart(MANOEUVRE_RESTART_N);
                        b.restart(MANOEUVRE_RESTART_N);
                    }
                }
                t.recent_nis.clear();
                t.recent_outside.clear();
            } else if t.manoeuvring {
                t.calm_updates += 1;
            }
            if t.manoeuvring {
                // look back: the longest run of recent plots that a straight line explains is
                // the new leg; restart the growing memory as the least-squares fit through it
                if let Some(k) = refit_from_history(t, 0.5 * (meas_vr + meas_vc)) {
                    if k >= 24 || t.calm_updates >= 12 {
                        t.manoeuvring = false;
                        t.manoeuvre_since = None;
                    }
                }
            }
            if t.status == TrackStatus::Tentative && t.hits >= config.confirm_hits {
                t.status = TrackStatus::Firm;
                events.push(TrackEvent::Confirmed { id: t.id });
            }
        }
        // tentative tracks that did not make it in time are dropped silently
        self.tracks
            .retain(|t| t.status != TrackStatus::Tentative || (t.scans <= config.confirm_window && t.consecutive_misses < 2));

        // initiate: a leftover plot within one scan's reach of an input becomes a tentative
        // track of the two; the other leftovers are the next scan's inputs
        let leftovers: Vec<usize> = (0..plots.len()).filter(|pi| !assignment.used[*pi]).collect();
        let inputs = std::mem::take(&mut self.inputs);
        let input_pos: Vec<EastNorth> = inputs.iter().map(Plot::position).collect();
        let mut input_grid: associate::IndexMap<(i64, i64), Vec<usize>> = associate::IndexMap::default();
        for (i, p) in input_pos.iter().enumerate() {
            input_grid.entry(key(*p)).or_default().push(i);
        }
        let mut input_used = vec![false; inputs.len()];
        let mut next_inputs = Vec::new();
        for pi in leftovers {
            let (p, pos) = (&plots[pi], positions[pi]);
            let (vr, vc) = self.meas_var(p.range_m);
            let k = key(pos);
            let mut best: Option<(f64, usize)> = None;
            for kx in k.0 - 1..=k.0 + 1 {
                for ky in k.1 - 1..=k.1 + 1 {
                    for &ii in input_grid.get(&(kx, ky)).map(|v| v.as_slice()).unwrap_or(&[]) {
                        if input_used[ii] {
                            continue;
                        }
                        let q = &inputs[ii];
                        let dt = p.time.seconds_since(q.time);
                        let reach = self.config.max_speed_kn * KN_MS * dt.max(0.0) + 3.0 * (vr.max(vc) * 2.0).sqrt();
                        let d = (input_pos[ii] - pos).norm_m();
                        if dt > 0.0 && d <= reach && best.is_none_or(|b| d < b.0) {
                            best = Some((d, ii));
                        }
                    }
                }
            }
            match best {
                Some((_, ii)) => {
                    input_used[ii] = true;
                    let t = self.new_track(&inputs[ii], p);
                    self.tracks.push(t);
                }
                None => next_inputs.push(*p),
            }
        }
        self.inputs = next_inputs;
        events
    }

    /// Reports of every track at `t` (tentative, firm, and lost this scan).
    pub fn reports(&self, t: UtcTime, own: &OwnMotion) -> Vec<TrackReport> {
        self.tracks.iter().map(|tr| tr.report(t, own)).collect()
    }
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

/// Angle difference for error statistics, degrees in [0, 180].
pub fn angle_error_deg(a: f64, b: f64) -> f64 {
    wrap_180(wrap_360(a) - wrap_360(b)).abs()
}

#[cfg(test)]
mod tests;
