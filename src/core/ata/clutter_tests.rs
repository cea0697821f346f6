//! The tracker in clutter: 20 targets and Poisson clutter, scored by OSPA — the association
//! strategies compared, and score-based confirmation against M-of-N (BENCHMARKS.md).

use super::associate::{Association, hungarian};
use super::tests::plot_at;
use super::*;
use crate::core::geo::{EastNorth, KN_MS, NM_M};
use crate::core::sensors::UtcTime;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Poisson};

/// OSPA distance (c, p = 1) between truth and estimated positions.
pub fn ospa(truth: &[EastNorth], est: &[EastNorth], c: f64) -> f64 {
    let (m, n) = (truth.len(), est.len());
    if m == 0 && n == 0 {
        return 0.0;
    }
    if m == 0 || n == 0 {
        return c;
    }
    let (rows, cols) = if m <= n { (truth, est) } else { (est, truth) };
    let cost: Vec<Vec<f64>> = rows.iter().map(|a| cols.iter().map(|b| (*a - *b).norm_m().min(c)).collect()).collect();
    let asg = hungarian(&cost);
    let sum: f64 = asg.iter().enumerate().map(|(i, j)| j.map(|j| cost[i][j]).unwrap_or(c)).sum();
    (sum + c * (m.max(n) - m.min(n)) as f64) / m.max(n) as f64
}

struct ClutterResult {
    mean_ospa_m: f64,
    worst_tracked_fraction: f64,
    false_firm_tracks: usize,
    swapped: bool,
    /// Scans from a target's first plot to its first firm report (1: the same scan), the
    /// slowest target and the mean.
    slowest_firm_scans: u32,
    mean_firm_scans: f64,
}

/// A clutter scene: the radar's noise and clutter, where the targets are, how long, and from
/// when OSPA is counted.
#[derive(Clone)]
struct ClutterCase {
    sigma_range_m: f64,
    sigma_bearing_deg: f64,
    clutter_from_m: f64,
    clutter_to_m: f64,
    targets_within_nm: f64,
    scans: usize,
    ospa_from_s: f64,
}

/// The association comparison's scene: range σ 20 m, bearing σ 0.2°, clutter within 6 NM,
/// targets 1–4 NM off, 240 scans, OSPA from minute 1.
const ASSOCIATION_CASE: ClutterCase = ClutterCase {
    sigma_range_m: 20.0,
    sigma_bearing_deg: 0.2,
    clutter_from_m: 0.0,
    clutter_to_m: 6.0 * NM_M,
    targets_within_nm: 4.0,
    scans: 240,
    ospa_from_s: 60.0,
};

/// Issue 14's scene: range σ 38 m, bearing σ 0.15°, clutter over 0.2–12 NM, targets 1–6 NM
/// off, 241 scans, OSPA over the whole run, start included.
const CONFIRMATION_CASE: ClutterCase = ClutterCase {
    sigma_range_m: 38.0,
    sigma_bearing_deg: 0.15,
    clutter_from_m: 0.2 * NM_M,
    clutter_to_m: 12.0 * NM_M,
    targets_within_nm: 6.0,
    scans: 241,
    ospa_from_s: 0.0,
};

/// The clutter scene's tracker settings for `case`.
fn clutter_config(case: &ClutterCase) -> TrackerConfig {
    TrackerConfig {
        sigma_range_m: case.sigma_range_m,
        sigma_bearing_deg: case.sigma_bearing_deg,
        sigma_glint_m: 10.0,
        clutter_per_gate: 0.02,
        picture_range_m: case.clutter_to_m,
        clutter_cell_m: case.clutter_to_m / measurement::CLUTTER_CELLS_PER_RANGE,
        ..TrackerConfig::default()
    }
}

/// 20 targets, 50 Poisson clutter plots per scan, Pd 0.9, 10 minutes; two of the targets cross
/// at 0.3 NM.
fn clutter_run(how: Association, seed: u64) -> ClutterResult {
    let case = ASSOCIATION_CASE;
    clutter_run_with(
        &case,
        TrackerConfig {
            association: how,
            ..clutter_config(&case)
        },
        seed,
    )
}

fn clutter_run_with(case: &ClutterCase, config: TrackerConfig, seed: u64) -> ClutterResult {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let own_v = EastNorth::from_polar(10.0 * KN_MS, 0.0);
    let scan_s = 2.5;
    let targets = clutter_targets(&mut rng, own_v, case.targets_within_nm);
    let mut tracker = Tracker::new(config);
    let mut radar = ClutterRadar::new(rng, case);
    let t0 = UtcTime::from_seconds(1.78e9);
    let mut score = ClutterScore::new(targets.len(), case.ospa_from_s);
    for k in 0..case.scans {
        let t = k as f64 * scan_s;
        let own = own_v * t;
        let truth: Vec<EastNorth> = targets.iter().map(|(p, v)| *p + *v * t).collect();
        let plots = radar.scan(t0.plus_seconds(t), own, &truth);
        let om = OwnMotion {
            position: own,
            velocity: own_v,
        };
        tracker.step(&plots, &om);
        let firm: Vec<(u32, EastNorth)> = tracker
            .reports(t0.plus_seconds(t), &om)
            .into_iter()
            .filter(|r| r.status == TrackStatus::Firm)
            .map(|r| (r.id, r.position))
            .collect();
        score.add(t, &truth, &firm, &radar.seen);
    }
    score.result()
}

/// The crossing pair first (at minute 5 they pass 0.3 NM apart, 2 NM east of own ship), then
/// random targets 1–`within_nm` NM off at 4–20 kn: (position at the start, velocity).
fn clutter_targets(rng: &mut ChaCha8Rng, own_v: EastNorth, within_nm: f64) -> Vec<(EastNorth, EastNorth)> {
    let mut targets: Vec<(EastNorth, EastNorth)> = Vec::new();
    let meet = own_v * 300.0 + EastNorth::new(2.0 * NM_M, 0.0);
    for (course, side) in [(45.0f64, 0.15), (135.0, -0.15)] {
        let v = EastNorth::from_polar(12.0 * KN_MS, course);
        let p = meet + EastNorth::new(0.0, side * NM_M) - v * 300.0;
        targets.push((p, v));
    }
    while targets.len() < 20 {
        let r = rng.random_range(1.0..within_nm) * NM_M;
        let b = rng.random_range(0.0..360.0);
        let v = EastNorth::from_polar(rng.random_range(4.0..20.0) * KN_MS, rng.random_range(0.0..360.0));
        targets.push((EastNorth::from_polar(r, b), v));
    }
    targets
}

/// The clutter scene's radar: each target seen with Pd 0.9 (the case's range and bearing σ),
/// 50 Poisson clutter plots a scan spread evenly over the case's annulus.
struct ClutterRadar {
    rng: ChaCha8Rng,
    clutter: Poisson<f64>,
    range_noise: Normal<f64>,
    bearing_noise: Normal<f64>,
    clutter_from_m: f64,
    clutter_to_m: f64,
    /// Whether each target made a plot this scan, and the plot.
    seen: Vec<bool>,
    target_plots: Vec<Option<Plot>>,
}

impl ClutterRadar {
    fn new(rng: ChaCha8Rng, case: &ClutterCase) -> Self {
        ClutterRadar {
            rng,
            clutter: Poisson::new(50.0).unwrap(),
            range_noise: Normal::new(0.0, case.sigma_range_m).unwrap(),
            bearing_noise: Normal::new(0.0, case.sigma_bearing_deg).unwrap(),
            clutter_from_m: case.clutter_from_m,
            clutter_to_m: case.clutter_to_m,
            seen: Vec::new(),
            target_plots: Vec::new(),
        }
    }

    fn scan(&mut self, time: UtcTime, own: EastNorth, truth: &[EastNorth]) -> Vec<Plot> {
        let rng = &mut self.rng;
        let mut plots = Vec::new();
        self.seen.clear();
        self.target_plots.clear();
        for p in truth {
            let seen = rng.random::<f64>() < 0.9;
            self.seen.push(seen);
            self.target_plots.push(None);
            if seen {
                let rel = *p - own;
                let mut pl = plot_at(time, own, *p);
                pl.range_m = rel.norm_m() + self.range_noise.sample(rng);
                pl.bearing_deg = rel.bearing_deg() + self.bearing_noise.sample(rng);
                plots.push(pl);
                *self.target_plots.last_mut().unwrap() = Some(pl);
            }
        }
        let (r0, r1) = (self.clutter_from_m.powi(2), self.clutter_to_m.powi(2));
        for _ in 0..self.clutter.sample(rng) as usize {
            let c = own + EastNorth::from_polar(rng.random_range(r0..r1).sqrt(), rng.random_range(0.0..360.0));
            plots.push(plot_at(time, own, c));
        }
        // the radar reports plots in azimuth order, not truth-first
        plots.sort_by(|a, b| a.bearing_deg.total_cmp(&b.bearing_deg));
        plots
    }
}

/// The clutter scene's figures, scan by scan.
struct ClutterScore {
    ospa_from_s: f64,
    ospa_sum: f64,
    ospa_n: u32,
    /// Per target: the scans from its first plot to its first firm track within 250 m (1 = firm
    /// in the scan of its first plot), while not yet firm the scans so far.
    first_plot_scan: Vec<Option<u32>>,
    firm_latency: Vec<Option<u32>>,
    scan: u32,
    /// Scans (from minute 1) in which each target had a firm track within 250 m.
    tracked: Vec<u32>,
    counted: u32,
    /// Per firm track: scans within 300 m of some target, and scans in all.
    near_truth: std::collections::HashMap<u32, (u32, u32)>,
    /// The crossing pair's nearest firm tracks at minutes 3 and 8.
    pair_ids: [[Option<u32>; 2]; 2],
}

impl ClutterScore {
    fn new(n_targets: usize, ospa_from_s: f64) -> Self {
        ClutterScore {
            ospa_from_s,
            ospa_sum: 0.0,
            ospa_n: 0,
            first_plot_scan: vec![None; n_targets],
            firm_latency: vec![None; n_targets],
            scan: 0,
            tracked: vec![0; n_targets],
            counted: 0,
            near_truth: std::collections::HashMap::new(),
            pair_ids: [[None; 2]; 2],
        }
    }

    fn add(&mut self, t: f64, truth: &[EastNorth], firm: &[(u32, EastNorth)], seen: &[bool]) {
        for (i, p) in truth.iter().enumerate() {
            if seen[i] && self.first_plot_scan[i].is_none() {
                self.first_plot_scan[i] = Some(self.scan);
            }
            if let (Some(first), None) = (self.first_plot_scan[i], self.firm_latency[i]) {
                if firm.iter().any(|r| (*p - r.1).norm_m() < 250.0) {
                    self.firm_latency[i] = Some(self.scan - first + 1);
                }
            }
        }
        self.scan += 1;
        if t >= self.ospa_from_s {
            let est: Vec<EastNorth> = firm.iter().map(|r| r.1).collect();
            self.ospa_sum += ospa(truth, &est, 500.0);
            self.ospa_n += 1;
        }
        for r in firm {
            let e = self.near_truth.entry(r.0).or_default();
            e.1 += 1;
            if truth.iter().any(|p| (*p - r.1).norm_m() < 300.0) {
                e.0 += 1;
            }
        }
        if t >= 60.0 {
            self.counted += 1;
            for (i, p) in truth.iter().enumerate() {
                if firm.iter().any(|r| (*p - r.1).norm_m() < 250.0) {
                    self.tracked[i] += 1;
                }
            }
        }
        for (slot, at) in [(0usize, 180.0), (1, 480.0)] {
            if (t - at).abs() < 1e-9 {
                for i in 0..2 {
                    self.pair_ids[slot][i] = firm
                        .iter()
                        .min_by(|a, b| (a.1 - truth[i]).norm_m().total_cmp(&(b.1 - truth[i]).norm_m()))
                        .map(|r| r.0);
                }
            }
        }
    }

    fn result(&self) -> ClutterResult {
        ClutterResult {
            mean_ospa_m: self.ospa_sum / self.ospa_n as f64,
            worst_tracked_fraction: self.tracked.iter().map(|&n| n as f64 / self.counted as f64).fold(1.0, f64::min),
            false_firm_tracks: self
                .near_truth
                .values()
                .filter(|(near, total)| *total >= 3 && (*near as f64) < 0.5 * *total as f64)
                .count(),
            swapped: self.pair_ids[0] != self.pair_ids[1] || self.pair_ids[0][0].is_none(),
            slowest_firm_scans: self.firm_latency.iter().map(|l| l.unwrap_or(u32::MAX)).max().unwrap_or(0),
            mean_firm_scans: self.firm_latency.iter().map(|l| l.unwrap_or(u32::MAX) as f64).sum::<f64>() / self.firm_latency.len() as f64,
        }
    }
}

/// Clutter: every target tracked, no swap in the crossing, at most one false firm track in
/// 10 minutes, for the default association. All five are run on the same 10 seeded scenes;
/// the default must be the most accurate (lowest mean OSPA, c = 500 m, p = 1) of those that
/// meet the requirements (within 1 %), with no more false firm tracks than any of them.
#[test]
fn tracks_twenty_targets_in_clutter() {
    let mut rows = Vec::new();
    for how in Association::ALL {
        let r: Vec<ClutterResult> = (0..10).map(|s| clutter_run(how, 100 + s)).collect();
        let ospa = r.iter().map(|x| x.mean_ospa_m).sum::<f64>() / r.len() as f64;
        let worst = r.iter().map(|x| x.worst_tracked_fraction).fold(1.0, f64::min);
        let false_max = r.iter().map(|x| x.false_firm_tracks).max().unwrap();
        let swaps = r.iter().filter(|x| x.swapped).count();
        eprintln!(
            "{how:?}: mean OSPA {ospa:.1} m, worst target tracked {:.0} % of scans, false firm tracks per 10 min (worst run) {false_max}, runs with a swap {swaps}",
            100.0 * worst
        );
        rows.push((how, ospa, worst, false_max, swaps));
    }
    let default = rows.iter().find(|r| r.0 == Association::default()).unwrap();
    assert!(default.2 >= 0.9, "a target was tracked in only {:.0} % of scans", 100.0 * default.2);
    assert!(default.3 <= 1, "{} false firm tracks in 10 minutes", default.3);
    assert_eq!(default.4, 0, "track swap in the crossing");
    // the default: within 1 % of the best mean OSPA among those that pass, and no more false
    // firm tracks than any of them (GNN; see BENCHMARKS.md)
    let passing: Vec<_> = rows.iter().filter(|r| r.2 >= 0.9 && r.3 <= 1 && r.4 == 0).collect();
    let best = passing.iter().map(|r| r.1).fold(f64::MAX, f64::min);
    assert!(default.1 <= 1.01 * best, "the default association is not among the most accurate: {rows:?}");
    assert!(passing.iter().all(|r| default.3 <= r.3), "another association has fewer false tracks: {rows:?}");
}

/// Issue 14's case (20 targets, two crossing, 50 clutter plots a scan over 0.2–12 NM, Pd 0.9,
/// 241 scans, σ 38 m / 0.15°), 10 seeded scenes: score-based confirmation against M-of-N and
/// against the oracle that knows which plot is which target, OSPA over the whole run with the
/// start (BENCHMARKS.md prints the table).
#[test]
fn score_confirmation_is_fast_and_strict_in_clutter() {
    let case = CONFIRMATION_CASE;
    let seeds = 300..310;
    let summary = |name: &str, r: Vec<ClutterResult>| {
        let row = ClutterRow {
            ospa_m: r.iter().map(|x| x.mean_ospa_m).sum::<f64>() / r.len() as f64,
            ospa_worst_m: r.iter().map(|x| x.mean_ospa_m).fold(0.0, f64::max),
            mean_firm_scans: r.iter().map(|x| x.mean_firm_scans).sum::<f64>() / r.len() as f64,
            slowest_firm_scans: r.iter().map(|x| x.slowest_firm_scans).max().unwrap(),
            false_firm: r.iter().map(|x| x.false_firm_tracks).sum(),
            swaps: r.iter().filter(|x| x.swapped).count(),
            worst_tracked: r.iter().map(|x| x.worst_tracked_fraction).fold(1.0, f64::min),
        };
        eprintln!(
            "| {name} | {:.1} | {:.1} | {:.2} | {} | {} | {} | {:.0} % |",
            row.ospa_m,
            row.ospa_worst_m,
            row.mean_firm_scans,
            row.slowest_firm_scans,
            row.false_firm,
            row.swaps,
            100.0 * row.worst_tracked
        );
        row
    };
    let default = TrackerConfig::default();
    let mut rows = Vec::new();
    for (name, confirmation, alpha) in [
        ("score, α = 1e-4 (default)", Confirmation::Score, default.false_track_probability),
        ("score, α = 1e-3", Confirmation::Score, 1e-3),
        ("score, α = 1e-2", Confirmation::Score, 1e-2),
        ("score, α = 0.3 (firm on the second plot)", Confirmation::Score, 0.3),
        ("5 of 6", Confirmation::MOfN, default.false_track_probability),
    ] {
        let config = TrackerConfig {
            confirmation,
            false_track_probability: alpha,
            ..clutter_config(&case)
        };
        rows.push(summary(name, seeds.clone().map(|s| clutter_run_with(&case, config.clone(), s)).collect()));
    }
    let oracle: Vec<ClutterRow> = [3, 2]
        .into_iter()
        .map(|from| {
            summary(
                &format!("oracle, reports from plot {from}"),
                seeds.clone().map(|s| oracle_run(&case, s, from)).collect(),
            )
        })
        .collect();
    let (score, second_plot, m_of_n) = (&rows[0], &rows[3], &rows[4]);
    assert!(score.false_firm == 0, "false firm tracks: {rows:?}");
    assert_eq!(score.swaps, 0, "a swap in the crossing: {rows:?}");
    assert!(score.worst_tracked >= 0.9, "a target tracked in too few scans: {rows:?}");
    assert!(score.ospa_m < m_of_n.ospa_m, "the score is not more accurate than M-of-N: {rows:?}");
    assert!(
        score.mean_firm_scans < m_of_n.mean_firm_scans - 1.0,
        "the score does not confirm a scan sooner than M-of-N: {rows:?}"
    );
    // the reference: even the oracle, reporting from a target's third plot, scores over 12 m;
    // 12 m needs reports from the second plot, and a track firm on its second plot in this
    // clutter is often a pair of clutter plots
    assert!(oracle[0].ospa_m > 12.0 && oracle[1].ospa_m < 12.0, "{oracle:?}");
    assert!(second_plot.false_firm >= 5 && second_plot.ospa_m > score.ospa_m - 0.5, "{rows:?}");
    // the tracker behind the oracle, and within a quarter of it (15.5 m against 13.0 m)
    assert!(score.ospa_m > oracle[0].ospa_m && score.ospa_m < 1.25 * oracle[0].ospa_m, "{rows:?} {oracle:?}");
}

/// One row of the confirmation table, over the seeded scenes.
#[derive(Debug)]
struct ClutterRow {
    ospa_m: f64,
    ospa_worst_m: f64,
    mean_firm_scans: f64,
    slowest_firm_scans: u32,
    false_firm: usize,
    swaps: usize,
    worst_tracked: f64,
}

/// A reference for any tracker on a clutter scene: an oracle that knows which plot is which
/// target (no clutter, no association, no false track), and estimates each target by weighted
/// least squares on all its plots so far under the true model — a straight course at constant
/// speed, the radar's true range and bearing noise, and the targets' true spread of velocity as
/// a zero-mean prior (4–20 kn on any course: σ 4.7 m/s an axis). That is the best linear
/// estimate of the scene (the targets' speeds are not Gaussian, and OSPA is not the squared
/// error, so it is a reference, not a strict bound). It reports a target from its
/// `report_from_plot`-th plot on.
fn oracle_run(case: &ClutterCase, seed: u64, report_from_plot: u32) -> ClutterResult {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let own_v = EastNorth::from_polar(10.0 * KN_MS, 0.0);
    let scan_s = 2.5;
    let targets = clutter_targets(&mut rng, own_v, case.targets_within_nm);
    let mut radar = ClutterRadar::new(rng, case);
    let t0 = UtcTime::from_seconds(1.78e9);
    let mut score = ClutterScore::new(targets.len(), case.ospa_from_s);
    let mut fits = vec![LeastSquares::with_velocity_prior(ORACLE_VELOCITY_SIGMA_MS); targets.len()];
    for k in 0..case.scans {
        let t = k as f64 * scan_s;
        let own = own_v * t;
        let truth: Vec<EastNorth> = targets.iter().map(|(p, v)| *p + *v * t).collect();
        radar.scan(t0.plus_seconds(t), own, &truth);
        let mut reports = Vec::new();
        for (i, fit) in fits.iter_mut().enumerate() {
            if let Some(p) = radar.target_plots[i] {
                fit.add(t, &p, case);
            }
            if fit.plots >= report_from_plot {
                reports.push((i as u32, fit.position_at(t)));
            }
        }
        score.add(t, &truth, &reports, &radar.seen);
    }
    score.result()
}

/// The spread of the clutter scene's target velocities, per axis: speeds uniform over 4–20 kn
/// on any course give E[v²]/2 = 82.7 kn².
const ORACLE_VELOCITY_SIGMA_MS: f64 = 9.09 * KN_MS;

/// Normal equations of the state (position at t = 0, velocity), east and north together.
#[derive(Clone)]
struct LeastSquares {
    info: [[f64; 4]; 4],
    rhs: [f64; 4],
    plots: u32,
}

impl LeastSquares {
    fn with_velocity_prior(sigma_ms: f64) -> Self {
        let mut info = [[0.0; 4]; 4];
        info[2][2] = 1.0 / (sigma_ms * sigma_ms);
        info[3][3] = info[2][2];
        LeastSquares { info, rhs: [0.0; 4], plots: 0 }
    }

    /// A plot at `t` s: its position, weighted by the inverse of its range/bearing covariance.
    fn add(&mut self, t_s: f64, p: &Plot, case: &ClutterCase) {
        let z = p.position();
        let (s, c) = p.bearing_deg.to_radians().sin_cos();
        let (var_range_m2, var_across_m2) = (case.sigma_range_m.powi(2), (p.range_m * case.sigma_bearing_deg.to_radians()).powi(2));
        // R = var_range·u uᵀ + var_across·w wᵀ with u the line of sight and w across it; R⁻¹ likewise
        let (u, w) = ([s, c], [c, -s]);
        let r_inv = |a: usize, b: usize| u[a] * u[b] / var_range_m2 + w[a] * w[b] / var_across_m2;
        let h = |row: usize, col: usize| match (row, col) {
            (a, b) if b < 2 => f64::from(u8::from(a == b)),
            (a, b) => t_s * f64::from(u8::from(a == b - 2)),
        };
        let zv = [z.east_m, z.north_m];
        for i in 0..4 {
            for a in 0..2 {
                for b in 0..2 {
                    self.rhs[i] += h(a, i) * r_inv(a, b) * zv[b];
                    for j in 0..4 {
                        self.info[i][j] += h(a, i) * r_inv(a, b) * h(b, j);
                    }
                }
            }
        }
        self.plots += 1;
    }

    fn position_at(&self, t_s: f64) -> EastNorth {
        let x = solve4(self.info, self.rhs);
        EastNorth::new(x[0] + x[2] * t_s, x[1] + x[3] * t_s)
    }
}

/// Gaussian elimination with partial pivoting (the oracle's 4 × 4 normal equations).
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> [f64; 4] {
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap();
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..4 {
            let f = a[row][col] / a[col][col];
            for k in col..4 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 4];
    for row in (0..4).rev() {
        x[row] = (b[row] - (row + 1..4).map(|k| a[row][k] * x[k]).sum::<f64>()) / a[row][row];
    }
    x
}
