//! Hypothesiser: which plots each track could have made this scan (seed 002 §3.1, the
//! correlation algorithm's gating, and §2.1's acceleration window).
//!
//! Each track's rectangular range/bearing window ([`Gate`], eq. 1–4) is centred on its
//! prediction, sized by the innovation variance and its step in the 10-step table, and judged
//! from each plot's own antenna position and time. A plot inside gives the hypothesis (track,
//! plot, D² of eq. 6). A firm track also takes a plot outside its gate but inside the
//! acceleration window ([`ACCELERATION_WINDOW`] × the gate): such a plot means the target is
//! manoeuvring, and it is marked so that the updater switches gains.

use super::associate::{Candidate, MISS_COST_D2};
use super::gate::Gate;
use super::grid::{PlotGrid, cell_of};
use super::{OwnMotion, Plot, Track, TrackStatus, TrackerConfig};
use crate::core::geo::EastNorth;
use crate::core::sensors::UtcTime;

/// The acceleration window, as a multiple of a firm track's gate (5σ against the gate's 3σ).
pub const ACCELERATION_WINDOW: f64 = 5.0 / 3.0;

/// Beyond a track's window, the grid search also looks this far for plots (a plot's own
/// antenna position and time move its gate a little from the scan's).
const SEARCH_MARGIN_M: f64 = 200.0;

/// This scan's hypotheses.
pub(super) struct Hypotheses {
    /// Every gated (track, plot) pair, track by track.
    pub(super) candidates: Vec<Candidate>,
    /// Each track's gate at the scan time from own ship: the updater's innovation scale.
    pub(super) gates: Vec<Gate>,
    /// (track, plot) pairs from the acceleration window (rare), sorted for lookup.
    outside_gate: Vec<(usize, usize)>,
}

impl Hypotheses {
    /// D² of plot `plot` in `track`'s gate (candidates are in track order).
    pub(super) fn d2(&self, track: usize, plot: usize) -> f64 {
        let from = self.candidates.partition_point(|c| c.track < track);
        self.candidates[from..]
            .iter()
            .take_while(|c| c.track == track)
            .find(|c| c.plot == plot)
            .map_or(super::associate::MISS_COST_D2, |c| c.d2)
    }

    /// Whether `plot` lay outside `track`'s gate, inside its acceleration window.
    pub(super) fn outside_gate(&self, track: usize, plot: usize) -> bool {
        self.outside_gate.binary_search(&(track, plot)).is_ok()
    }
}

/// Gates every track against this scan's plots (`positions`: each plot's, computed once).
pub(super) fn hypothesise(config: &TrackerConfig, tracks: &[Track], plots: &[Plot], positions: &[EastNorth], own: &OwnMotion) -> Hypotheses {
    let scan = ScanPlots {
        config,
        plots,
        grid: PlotGrid::new(positions),
        time: scan_time(plots, tracks),
        own,
    };
    let mut candidates = Vec::new();
    let mut gates = Vec::with_capacity(tracks.len());
    for (ti, t) in tracks.iter().enumerate() {
        let g = gate_of(config, t, scan.time, own.position, own);
        scan.gate_track(ti, t, &g, &mut candidates);
        gates.push(g);
    }
    let mut outside_gate: Vec<(usize, usize)> = candidates.iter().filter(|c| c.outside_gate).map(|c| (c.track, c.plot)).collect();
    outside_gate.sort_unstable();
    Hypotheses {
        candidates,
        gates,
        outside_gate,
    }
}

/// The scan's time: its latest plot, or with no plots the latest track (nothing moves then).
fn scan_time(plots: &[Plot], tracks: &[Track]) -> UtcTime {
    plots
        .iter()
        .map(|p| p.time)
        .max()
        .unwrap_or_else(|| tracks.iter().map(|t| t.time).max().unwrap_or_default())
}

/// The gate of track `t` for a plot seen from `antenna` at `time` (eq. 1–4 on the innovation
/// variance: the prediction's, eq. 14/18, plus the measurement's).
fn gate_of(config: &TrackerConfig, t: &Track, time: UtcTime, antenna: EastNorth, own: &OwnMotion) -> Gate {
    let (p, _) = t.state_at(time, own);
    let rel = p - antenna;
    let range = rel.norm_m().max(1.0);
    let (vr, vc) = config.measurement_variance_m2(range);
    let k = t.prediction_factor();
    let sigma_w2 = 0.5 * (vr + vc);
    Gate::new(
        range,
        rel.bearing_deg(),
        vr + k * sigma_w2,
        (vc + k * sigma_w2) / (range * range),
        config.gamma_ms2,
        config.scan_s,
        t.gate_step,
    )
}

/// The plots of one scan, ready for gating.
struct ScanPlots<'a> {
    config: &'a TrackerConfig,
    plots: &'a [Plot],
    grid: PlotGrid,
    time: UtcTime,
    own: &'a OwnMotion,
}

impl ScanPlots<'_> {
    /// The hypotheses of track `ti`, whose gate at the scan time is `scan_gate`.
    fn gate_track(&self, ti: usize, t: &Track, scan_gate: &Gate, out: &mut Vec<Candidate>) {
        let (centre, _) = t.state_at(self.time, self.own);
        let firm = t.status != TrackStatus::Tentative;
        let reach_m = search_reach_m(scan_gate, firm);
        let corner = EastNorth::new(reach_m, reach_m);
        for pi in self.grid.plots_in(cell_of(centre - corner), cell_of(centre + corner)) {
            let p = &self.plots[pi];
            // each plot is judged from its own antenna position and time
            let gate = if p.time == self.time && (p.antenna - self.own.position).norm_m() < 1.0 {
                *scan_gate
            } else {
                gate_of(self.config, t, p.time, p.antenna, self.own)
            };
            out.extend(hypothesis(ti, pi, p, &gate, firm));
        }
    }
}

/// How far from its predicted position a track's plots are looked for: its gate, or for a firm
/// track its acceleration window, and a margin.
pub(super) fn search_reach_m(gate: &Gate, firm: bool) -> f64 {
    let window = if firm { ACCELERATION_WINDOW } else { 1.0 };
    window * gate.half_range_m.max(gate.half_bearing_deg.to_radians() * gate.range_m) + SEARCH_MARGIN_M
}

/// Track `track` and plot `plot` as a hypothesis, if the plot lies in the track's gate or (for
/// a firm track) in its acceleration window.
fn hypothesis(track: usize, plot: usize, p: &Plot, gate: &Gate, firm: bool) -> Option<Candidate> {
    if gate.contains(p.range_m, p.bearing_deg) {
        return Some(Candidate {
            track,
            plot,
            d2: gate.distance2(p.range_m, p.bearing_deg),
            outside_gate: false,
        });
    }
    if firm && gate.scaled(ACCELERATION_WINDOW).contains(p.range_m, p.bearing_deg) {
        // a plot in the acceleration window beats losing the track, but a plot inside the
        // gate beats it
        let d2 = gate.distance2(p.range_m, p.bearing_deg).min(0.9 * MISS_COST_D2);
        return Some(Candidate {
            track,
            plot,
            d2,
            outside_gate: true,
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::ata::Tracker;

    /// A firm track on a buoy 4 km north, settled to the smallest gate.
    fn settled_track() -> (Track, OwnMotion, UtcTime) {
        let own = OwnMotion {
            position: EastNorth::default(),
            velocity: EastNorth::default(),
        };
        let t0 = UtcTime::from_seconds(1e9);
        let mut tracker = Tracker::new(TrackerConfig::default());
        for k in 0..12 {
            tracker.step(&[Plot::measured(t0.plus_seconds(2.5 * k as f64), 4000.0, 0.0, own.position)], &own);
        }
        let track = tracker.tracks()[0].clone();
        assert_eq!((track.status, track.gate_step), (TrackStatus::Firm, 0));
        (track, own, t0.plus_seconds(2.5 * 12.0))
    }

    fn gated(track: &Track, own: &OwnMotion, plots: &[Plot]) -> Hypotheses {
        let positions: Vec<EastNorth> = plots.iter().map(Plot::position).collect();
        hypothesise(&TrackerConfig::default(), std::slice::from_ref(track), plots, &positions, own)
    }

    #[test]
    fn the_gate_takes_plots_inside_and_leaves_those_outside() {
        let (track, own, t) = settled_track();
        let g = gate_of(&TrackerConfig::default(), &track, t, own.position, &own);
        let at = |range_m: f64, bearing_deg: f64| Plot::measured(t, range_m, bearing_deg, own.position);
        let plots = [
            at(g.range_m + 0.9 * g.half_range_m, 0.0),
            at(g.range_m, 0.9 * g.half_bearing_deg),
            at(g.range_m + 3.0 * g.half_range_m, 0.0),
            at(g.range_m, 180.0),
        ];
        let h = gated(&track, &own, &plots);
        let mut taken: Vec<(usize, bool)> = h.candidates.iter().map(|c| (c.plot, c.outside_gate)).collect();
        taken.sort_unstable();
        assert_eq!(taken, vec![(0, false), (1, false)]);
        // each weighed by the statistical distance of eq. 6
        for c in &h.candidates {
            assert_eq!(c.d2, g.distance2(plots[c.plot].range_m, plots[c.plot].bearing_deg));
        }
        assert_eq!(h.gates, vec![g]);
    }

    #[test]
    fn a_firm_track_takes_a_plot_in_its_acceleration_window_a_tentative_one_does_not() {
        let (track, own, t) = settled_track();
        let g = gate_of(&TrackerConfig::default(), &track, t, own.position, &own);
        let window_plot = [Plot::measured(t, g.range_m + 1.3 * g.half_range_m, 0.0, own.position)];
        let h = gated(&track, &own, &window_plot);
        assert_eq!(h.candidates.len(), 1);
        assert!(h.outside_gate(0, 0) && h.candidates[0].outside_gate);
        assert!(h.candidates[0].d2 <= 0.9 * MISS_COST_D2, "a plot in the gate would beat it");
        let tentative = Track {
            status: TrackStatus::Tentative,
            ..track
        };
        assert!(gated(&tentative, &own, &window_plot).candidates.is_empty());
    }

    #[test]
    fn a_plot_seen_from_elsewhere_is_gated_from_its_own_antenna() {
        let (track, own, t) = settled_track();
        // the antenna has moved 300 m east since: the buoy is at another range and bearing
        let antenna = EastNorth::new(300.0, 0.0);
        let rel = EastNorth::new(0.0, 4000.0) - antenna;
        let from_there = Plot::measured(t, rel.norm_m(), rel.bearing_deg(), antenna);
        let h = gated(&track, &own, &[from_there]);
        assert_eq!(h.candidates.len(), 1);
        assert!(!h.candidates[0].outside_gate && h.candidates[0].d2 < 1.0, "{:?}", h.candidates);
    }
}
