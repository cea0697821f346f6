//! Associator: which plot updates which track (seed 002 §3.1, the correlation rules for
//! situations 1–3 and the distance matrix of Fig. 7).
//!
//! Input is, per track, the plots inside its gate with their statistical distance D² (the
//! hypotheses, best first; a track may also go without — the missed hypothesis). Strategies:
//! - [`Association::NearestNeighbour`] — seed 002 ① "simple": each track takes its nearest
//!   plot, even one another track takes too (situations 1 and 2 of the paper);
//! - [`Association::Algorithm1`] — Fig. 7, algorithm 1: repeatedly give the closest
//!   (track, plot) pair of the distance matrix to each other and strike both;
//! - [`Association::Algorithm2`] — Fig. 7, algorithm 2: first settle every gate that holds
//!   exactly one plot, then as algorithm 1;
//! - [`Association::Gnn`] — global nearest neighbour: the assignment with the least total D²
//!   (Hungarian method per cluster of overlapping gates), with a missed-track cost so that a
//!   far plot is not forced onto a track; none of the papers has it;
//! - [`Association::Pda`] — seed 002 ② all-neighbour / probabilistic data association: a track
//!   is updated with the probability-weighted mean of all plots in its gate.
//!
//! The default is chosen by measured accuracy in clutter (BENCHMARKS.md, `tests` in
//! `ata::clutter_tests`). The tracker runs it twice a scan, established tracks first
//! ([`associate_established_first`]).

use super::{Track, TrackStatus, TrackerConfig};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Association {
    NearestNeighbour,
    Algorithm1,
    Algorithm2,
    #[default]
    Gnn,
    Pda,
}

impl Association {
    pub const ALL: [Association; 5] = [
        Association::NearestNeighbour,
        Association::Algorithm1,
        Association::Algorithm2,
        Association::Gnn,
        Association::Pda,
    ];
}

/// One gated (track, plot) pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub track: usize,
    pub plot: usize,
    pub d2: f64,
    /// Outside the track's gate, inside its acceleration window.
    pub outside_gate: bool,
}

/// A fast hasher for small integer keys (grid cells, indices): SipHash's DoS resistance buys
/// nothing here and costs a tenth of a scan update.
#[derive(Default, Clone, Copy)]
pub struct IndexHasher(u64);

impl std::hash::Hasher for IndexHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0.rotate_left(5) ^ *b as u64).wrapping_mul(0x51_7C_C1_B7_27_22_0A_95);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7C_C1_B7_27_22_0A_95);
    }
    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
}

pub type IndexMap<K, V> = std::collections::HashMap<K, V, std::hash::BuildHasherDefault<IndexHasher>>;

/// What each track gets: a single plot, or weighted plots (PDA).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Assignment {
    /// `per_track[t]`: (plot, weight) pairs; empty = missed.
    pub per_track: Vec<Vec<(usize, f64)>>,
    /// Plots used by any track (not free for initiation).
    pub used: Vec<bool>,
}

/// Cost of leaving a track without a plot in the GNN (a D² beyond which a plot is not worth it).
pub const MISS_COST_D2: f64 = 25.0;

/// Clusters of more tracks than this are assigned greedily (as algorithm 1): the Hungarian
/// method is cubic in the cluster, and a cluster this large means gates overlapping in dense
/// clutter, where the optimum gains nothing over the greedy choice.
pub const MAX_GNN_CLUSTER: usize = 64;

pub fn associate(how: Association, n_tracks: usize, n_plots: usize, candidates: &[Candidate], pd: f64, clutter_density_per_gate: f64) -> Assignment {
    let mut a = Assignment {
        per_track: vec![Vec::new(); n_tracks],
        used: vec![false; n_plots],
    };
    // each track's hypotheses, grouped once (every strategy below looks them up by track)
    let mut by_track: Vec<Vec<Candidate>> = vec![Vec::new(); n_tracks];
    for c in candidates {
        a.used[c.plot] = true;
        by_track[c.track].push(*c);
    }
    match how {
        Association::NearestNeighbour => nearest_neighbour(&by_track, &mut a.per_track),
        Association::Algorithm1 => closest_pairs_first(None, n_plots, candidates, &mut a.per_track),
        Association::Algorithm2 => closest_pairs_first(Some(&by_track), n_plots, candidates, &mut a.per_track),
        Association::Gnn => global_nearest_neighbour(n_plots, candidates, &by_track, &mut a.per_track),
        Association::Pda => probabilistic(&by_track, pd, clutter_density_per_gate, &mut a.per_track),
    }
    a
}

/// Established tracks first: a new track's wide gate makes every plot look close to it, and it
/// would otherwise starve the firm track it grew beside. Tentative tracks then share the plots
/// no established track took, with the same strategy: in dense clutter their wide gates
/// overlap into clusters too large for an optimal assignment (the GNN goes greedy there), and a
/// wrong plot costs only a tentative track.
pub fn associate_established_first(config: &TrackerConfig, tracks: &[Track], n_plots: usize, candidates: &[Candidate]) -> Assignment {
    let tentative = |c: &Candidate| tracks[c.track].status == TrackStatus::Tentative;
    let run = |these: &[Candidate]| associate(config.association, tracks.len(), n_plots, these, config.pd, config.clutter_per_gate);
    let established: Vec<Candidate> = candidates.iter().copied().filter(|c| !tentative(c)).collect();
    let mut assignment = run(&established);
    let mut taken = vec![false; n_plots];
    for (q, _) in assignment.per_track.iter().flatten() {
        taken[*q] = true;
    }
    let rest: Vec<Candidate> = candidates.iter().copied().filter(|c| tentative(c) && !taken[c.plot]).collect();
    let second = run(&rest);
    for (t, a) in second.per_track.into_iter().enumerate() {
        if !a.is_empty() {
            assignment.per_track[t] = a;
        }
    }
    for (u, v) in assignment.used.iter_mut().zip(second.used) {
        *u |= v;
    }
    assignment
}

/// Seed 002 ① "simple": each track its nearest plot, shared or not (situations 1 and 2).
fn nearest_neighbour(by_track: &[Vec<Candidate>], per_track: &mut [Vec<(usize, f64)>]) {
    for (mine, out) in by_track.iter().zip(per_track.iter_mut()) {
        if let Some(c) = mine.iter().min_by(|x, y| x.d2.total_cmp(&y.d2)) {
            out.push((c.plot, 1.0));
        }
    }
}

/// Fig. 7, algorithm 1: the closest (track, plot) pair of the distance matrix first, strike
/// both, repeat. Given each track's hypotheses (`lone_gates_first`), algorithm 2: every gate
/// holding exactly one plot is settled before that.
fn closest_pairs_first(lone_gates_first: Option<&[Vec<Candidate>]>, n_plots: usize, candidates: &[Candidate], per_track: &mut [Vec<(usize, f64)>]) {
    let mut track_done = vec![false; per_track.len()];
    let mut plot_done = vec![false; n_plots];
    for (t, mine) in lone_gates_first.unwrap_or_default().iter().enumerate() {
        if let [only] = mine[..] {
            if !plot_done[only.plot] {
                per_track[t].push((only.plot, 1.0));
                track_done[t] = true;
                plot_done[only.plot] = true;
            }
        }
    }
    let mut sorted: Vec<&Candidate> = candidates.iter().collect();
    sorted.sort_by(|x, y| x.d2.total_cmp(&y.d2));
    for c in sorted {
        if !track_done[c.track] && !plot_done[c.plot] {
            per_track[c.track].push((c.plot, 1.0));
            track_done[c.track] = true;
            plot_done[c.plot] = true;
        }
    }
}

/// Global nearest neighbour: per cluster of shared gates, the assignment with the least total
/// D², a miss costing [`MISS_COST_D2`].
fn global_nearest_neighbour(n_plots: usize, candidates: &[Candidate], by_track: &[Vec<Candidate>], per_track: &mut [Vec<(usize, f64)>]) {
    for (tracks, plots) in clusters(by_track.len(), candidates) {
        if let [t] = tracks[..] {
            // a gate nobody shares: the optimum is its nearest plot, if better than a miss
            if let Some(c) = by_track[t].iter().filter(|c| c.d2 < MISS_COST_D2).min_by(|x, y| x.d2.total_cmp(&y.d2)) {
                per_track[t].push((c.plot, 1.0));
            }
            continue;
        }
        if tracks.len() > MAX_GNN_CLUSTER {
            let sub: Vec<Candidate> = tracks.iter().flat_map(|&t| by_track[t].iter().copied()).collect();
            let mut greedy = vec![Vec::new(); by_track.len()];
            closest_pairs_first(None, n_plots, &sub, &mut greedy);
            for &t in &tracks {
                per_track[t] = std::mem::take(&mut greedy[t]);
            }
            continue;
        }
        for (row, col) in hungarian(&cluster_costs(&tracks, &plots, by_track)).into_iter().enumerate() {
            if let Some(col) = col.filter(|&c| c < plots.len()) {
                per_track[tracks[row]].push((plots[col], 1.0));
            }
        }
    }
}

/// A cluster's cost matrix: a row per track, a column per plot (D², or forbidden outside the
/// gate) and one private "missed" column per track.
fn cluster_costs(tracks: &[usize], plots: &[usize], by_track: &[Vec<Candidate>]) -> Vec<Vec<f64>> {
    tracks
        .iter()
        .map(|&t| {
            let mut row: Vec<f64> = plots
                .iter()
                .map(|&p| by_track[t].iter().find(|c| c.plot == p).map(|c| c.d2).unwrap_or(f64::INFINITY))
                .collect();
            row.extend(tracks.iter().map(|&u| if u == t { MISS_COST_D2 } else { f64::INFINITY }));
            row
        })
        .collect()
}

/// Seed 002 ② all-neighbour (PDA): each track takes every plot in its gate, weighted by its
/// likelihood; the weights sum below 1, the rest being the chance that none is the target.
fn probabilistic(by_track: &[Vec<Candidate>], pd: f64, clutter_density_per_gate: f64, per_track: &mut [Vec<(usize, f64)>]) {
    // e_i = exp(-D²/2); b from the clutter density and (1 - Pd Pg)/Pd, Pg ≈ 1 (3σ gates)
    let b = clutter_density_per_gate.max(1e-6) * (1.0 - pd * 0.99) / pd.max(1e-3);
    for (mine, out) in by_track.iter().zip(per_track.iter_mut()) {
        let e: Vec<f64> = mine.iter().map(|c| (-0.5 * c.d2).exp()).collect();
        let sum: f64 = e.iter().sum();
        if mine.is_empty() || sum <= 0.0 {
            continue;
        }
        let norm = b + sum;
        *out = mine.iter().zip(&e).map(|(c, e)| (c.plot, e / norm)).collect();
    }
}

/// Groups tracks and plots connected through shared gates.
fn clusters(n_tracks: usize, candidates: &[Candidate]) -> Vec<(Vec<usize>, Vec<usize>)> {
    let mut parent: Vec<usize> = (0..n_tracks).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    let mut first_track_of_plot: IndexMap<usize, usize> = IndexMap::default();
    for c in candidates {
        if let Some(&t0) = first_track_of_plot.get(&c.plot) {
            let (a, b) = (find(&mut parent, t0), find(&mut parent, c.track));
            parent[a] = b;
        } else {
            first_track_of_plot.insert(c.plot, c.track);
        }
    }
    let mut groups: std::collections::BTreeMap<usize, (Vec<usize>, Vec<usize>)> = std::collections::BTreeMap::new();
    let mut has_candidates = vec![false; n_tracks];
    for c in candidates {
        has_candidates[c.track] = true;
    }
    for t in 0..n_tracks {
        if has_candidates[t] {
            let r = find(&mut parent, t);
            groups.entry(r).or_default().0.push(t);
        }
    }
    let mut plots: Vec<(usize, usize)> = first_track_of_plot.into_iter().collect();
    plots.sort();
    for (p, t) in plots {
        let r = find(&mut parent, t);
        groups.entry(r).or_default().1.push(p);
    }
    groups.into_values().collect()
}

/// Minimum-cost assignment of rows to columns (rows ≤ columns; `INFINITY` = forbidden).
/// Returns each row's column. The Hungarian method with potentials, O(n²m).
pub fn hungarian(cost: &[Vec<f64>]) -> Vec<Option<usize>> {
    let n = cost.len();
    if n == 0 {
        return Vec::new();
    }
    let m = cost[0].len();
    let big = 1e12;
    let c = |i: usize, j: usize| {
        let v = cost[i][j];
        if v.is_finite() { v } else { big }
    };
    // 1-based arrays as in the classic formulation
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; m + 1]);
    let (mut p, mut way) = (vec![0usize; m + 1], vec![0usize; m + 1]);
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if !used[j] {
                    let cur = c(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![None; n];
    for j in 1..=m {
        if p[j] != 0 && cost[p[j] - 1][j - 1].is_finite() {
            out[p[j] - 1] = Some(j - 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::ata::Plot;
    use crate::core::ata::initiator::tentative_track;
    use crate::core::geo::EastNorth;
    use crate::core::sensors::UtcTime;

    /// Seed 002 Fig. 7: measurements 7, 8, 9 against tracks 1, 2, 3.
    fn fig7() -> Vec<Candidate> {
        // rows: measurement 7: 4.2, 5.4, 8.3; 8: 1.2, 3.1, X; 9: X, 7.2, X
        let m = [[Some(4.2), Some(5.4), Some(8.3)], [Some(1.2), Some(3.1), None], [None, Some(7.2), None]];
        let mut c = Vec::new();
        for (plot, row) in m.iter().enumerate() {
            for (track, d) in row.iter().enumerate() {
                if let Some(d2) = d {
                    c.push(Candidate {
                        track,
                        plot,
                        d2: *d2,
                        outside_gate: false,
                    });
                }
            }
        }
        c
    }

    fn plots_of(a: &Assignment) -> Vec<Option<usize>> {
        a.per_track.iter().map(|v| v.first().map(|p| p.0)).collect()
    }

    #[test]
    fn figure_7_by_each_algorithm() {
        let c = fig7();
        // simple NN: tracks 1 and 2 both take measurement 8, track 3 takes 7
        assert_eq!(
            plots_of(&associate(Association::NearestNeighbour, 3, 3, &c, 0.9, 0.01)),
            vec![Some(1), Some(1), Some(0)]
        );
        // algorithm 1: (1,8)=1.2 first, then (2,7)=5.4, then (3,-)... track 3's only plot 7 is taken
        assert_eq!(plots_of(&associate(Association::Algorithm1, 3, 3, &c, 0.9, 0.01)), vec![Some(1), Some(0), None]);
        // algorithm 2: track 3's gate holds only 7 -> settled first; then (1,8), then (2,9)
        assert_eq!(
            plots_of(&associate(Association::Algorithm2, 3, 3, &c, 0.9, 0.01)),
            vec![Some(1), Some(2), Some(0)]
        );
        // GNN: least total: (1,8)+(2,9)+(3,7) = 1.2+7.2+8.3 = 16.7 vs alternatives
        assert_eq!(plots_of(&associate(Association::Gnn, 3, 3, &c, 0.9, 0.01)), vec![Some(1), Some(2), Some(0)]);
        let pda = associate(Association::Pda, 3, 3, &c, 0.9, 0.01);
        let w: f64 = pda.per_track[0].iter().map(|p| p.1).sum();
        assert!(w > 0.0 && w < 1.0 && pda.per_track[0].len() == 2);
    }

    #[test]
    fn established_tracks_choose_before_tentative_ones() {
        let config = TrackerConfig::default();
        let at = |t: f64, north_m: f64| Plot::measured(UtcTime::from_seconds(1e9 + t), north_m, 0.0, EastNorth::default());
        let young = tentative_track(&config, 1, &at(0.0, 3000.0), &at(2.5, 3000.0), 1e-8);
        let firm = Track {
            id: 2,
            status: TrackStatus::Firm,
            ..young.clone()
        };
        let tracks = [firm, young];
        let c = |track, plot, d2| Candidate {
            track,
            plot,
            d2,
            outside_gate: false,
        };
        // plot 0 lies nearer the tentative track but in the firm one's gate too; plot 1 only in
        // the tentative one's (algorithm 1 alone would give plot 0 to the tentative track)
        let candidates = [c(0, 0, 4.0), c(1, 0, 1.0), c(1, 1, 2.0)];
        for how in Association::ALL {
            let cfg = TrackerConfig {
                association: how,
                ..config.clone()
            };
            let a = associate_established_first(&cfg, &tracks, 2, &candidates);
            assert_eq!(plots_of(&a), vec![Some(0), Some(1)], "{how:?}");
            assert_eq!(a.used, vec![true, true]);
        }
    }

    #[test]
    fn hungarian_finds_the_optimum_by_brute_force() {
        let cost = vec![vec![4.0, 1.0, 3.0, 9.0], vec![2.0, 0.5, 5.0, 9.0], vec![3.0, 2.0, 2.0, 1.0]];
        let a = hungarian(&cost);
        let total: f64 = a.iter().enumerate().map(|(i, j)| cost[i][j.unwrap()]).sum();
        let mut best = f64::MAX;
        for x in 0..4 {
            for y in 0..4 {
                for z in 0..4 {
                    if x != y && y != z && x != z {
                        best = best.min(cost[0][x] + cost[1][y] + cost[2][z]);
                    }
                }
            }
        }
        assert_eq!(total, best);
    }
}
