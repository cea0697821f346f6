//! The IMO tracking-accuracy test: the four operational scenarios of A.823(19) / MSC.64(67)
//! with the full sensor-error model of STANDARDS.md, the tracker under test, and the **ideal
//! estimator** beside it — a least-squares straight line through the same plots, which no
//! tracker beats on a constant-velocity target.
//!
//! Per run (seeded): both ships steam straight. Each scan the target's echo is displaced by
//! glint (σ 30 m along its length, 1 m across, for a 200 m ship), its range by the pulse
//! (σ 20 m) and quantisation (±0.01 NM), its bearing by roll (0.22° mean + 0.22° sine at twice
//! the roll frequency, × sin 2·relative bearing), beam shape (σ 0.05°), backlash (±0.05°),
//! quantisation (±0.1°), the encoder (σ 0.03°) and the gyro (0.5° bias, σ 0.12° about it). Own
//! ship is dead-reckoned from the gyro and the log (0.5 kn bias, 3σ 0.2 kn), which is what the
//! tracker is given. Errors are taken at the instant 1 or 3 minutes after acquisition, where the
//! target is at the scenario's range and bearing.

use super::{OwnMotion, Plot, Tracker, TrackerConfig, angle_error_deg, cpa::cpa};
use crate::core::geo::{EastNorth, KN_MS, NM_M};
use crate::core::sensors::UtcTime;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// One operational scenario (STANDARDS.md table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImoScenario {
    pub number: u32,
    pub own_course_deg: f64,
    pub own_speed_kn: f64,
    pub range_nm: f64,
    pub bearing_deg: f64,
    pub rel_course_deg: f64,
    pub rel_speed_kn: f64,
}

pub const SCENARIOS: [ImoScenario; 4] = [
    ImoScenario {
        number: 1,
        own_course_deg: 0.0,
        own_speed_kn: 10.0,
        range_nm: 8.0,
        bearing_deg: 0.0,
        rel_course_deg: 180.0,
        rel_speed_kn: 20.0,
    },
    ImoScenario {
        number: 2,
        own_course_deg: 0.0,
        own_speed_kn: 10.0,
        range_nm: 1.0,
        bearing_deg: 0.0,
        rel_course_deg: 90.0,
        rel_speed_kn: 10.0,
    },
    ImoScenario {
        number: 3,
        own_course_deg: 0.0,
        own_speed_kn: 5.0,
        range_nm: 8.0,
        bearing_deg: 45.0,
        rel_course_deg: 225.0,
        rel_speed_kn: 20.0,
    },
    ImoScenario {
        number: 4,
        own_course_deg: 0.0,
        own_speed_kn: 25.0,
        range_nm: 8.0,
        bearing_deg: 45.0,
        rel_course_deg: 225.0,
        rel_speed_kn: 20.0,
    },
];

/// 95 % limits (A.422(XI) 3.8.2/3.8.3): after 1 min rel course °, rel speed kn, CPA NM;
/// after 3 min also TCPA min, true course °, true speed kn. `None` where the table has "–".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub rel_course_deg: f64,
    pub rel_speed_kn: f64,
    pub cpa_nm: Option<f64>,
    pub tcpa_min: Option<f64>,
    pub true_course_deg: Option<f64>,
    pub true_speed_kn: Option<f64>,
}

pub fn limits(scenario: u32, minutes: u32) -> Limits {
    let l = |rc, rs, c, t, tc, ts| Limits {
        rel_course_deg: rc,
        rel_speed_kn: rs,
        cpa_nm: c,
        tcpa_min: t,
        true_course_deg: tc,
        true_speed_kn: ts,
    };
    match (scenario, minutes) {
        (1, 1) => l(11.0, 2.8, Some(1.6), None, None, None),
        (2, 1) => l(7.0, 0.6, None, None, None, None),
        (3, 1) => l(14.0, 2.2, Some(1.8), None, None, None),
        (4, 1) => l(15.0, 1.5, Some(2.0), None, None, None),
        (1, _) => l(3.0, 0.8, Some(0.5), Some(1.0), Some(7.5), Some(1.2)),
        (2, _) => l(2.3, 0.3, None, None, Some(2.9), Some(0.8)),
        (3, _) => l(4.4, 0.9, Some(0.7), Some(1.0), Some(3.3), Some(1.0)),
        _ => l(4.6, 0.8, Some(0.7), Some(1.0), Some(2.6), Some(1.2)),
    }
}

/// Errors of one estimate against the truth.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Errors {
    pub rel_course_deg: f64,
    pub rel_speed_kn: f64,
    pub cpa_nm: f64,
    pub tcpa_min: f64,
    pub true_course_deg: f64,
    pub true_speed_kn: f64,
}

impl Errors {
    pub const NAMES: [&'static str; 6] = ["rel course °", "rel speed kn", "CPA NM", "TCPA min", "true course °", "true speed kn"];
    pub fn as_array(&self) -> [f64; 6] {
        [
            self.rel_course_deg,
            self.rel_speed_kn,
            self.cpa_nm,
            self.tcpa_min,
            self.true_course_deg,
            self.true_speed_kn,
        ]
    }
}

fn errors(rel_p: EastNorth, rel_v: EastNorth, true_v: EastNorth, truth_rel_p: EastNorth, truth_rel_v: EastNorth, truth_v: EastNorth) -> Errors {
    let (c, tc) = (cpa(rel_p, rel_v), cpa(truth_rel_p, truth_rel_v));
    Errors {
        rel_course_deg: angle_error_deg(rel_v.bearing_deg(), truth_rel_v.bearing_deg()),
        rel_speed_kn: (rel_v.norm_m() - truth_rel_v.norm_m()).abs() / KN_MS,
        cpa_nm: (c.cpa_m - tc.cpa_m).abs() / NM_M,
        tcpa_min: (c.tcpa_s - tc.tcpa_s).abs() / 60.0,
        true_course_deg: angle_error_deg(true_v.bearing_deg(), truth_v.bearing_deg()),
        true_speed_kn: (true_v.norm_m() - truth_v.norm_m()).abs() / KN_MS,
    }
}

/// The sensor errors of one run.
pub struct ErrorModel {
    rng: ChaCha8Rng,
    gyro_error_deg: f64,
    log_error_kn: f64,
    roll_period_s: f64,
    roll_phase: f64,
    /// Scale of all errors (1 = the standard's model; 0 = perfect sensors, for tests).
    pub scale: f64,
}

impl ErrorModel {
    pub fn new(seed: u64, scale: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = |rng: &mut ChaCha8Rng, s: f64| Normal::new(0.0, s).map(|d| d.sample(rng)).unwrap_or(0.0);
        let gyro_error_deg = scale * (0.5 + n(&mut rng, 0.12));
        let log_error_kn = scale * (0.5 + n(&mut rng, 0.2 / 3.0));
        let roll_phase = rng.random_range(0.0..std::f64::consts::TAU);
        Self {
            rng,
            gyro_error_deg,
            log_error_kn,
            roll_period_s: 10.0,
            roll_phase,
            scale,
        }
    }

    fn n(&mut self, s: f64) -> f64 {
        Normal::new(0.0, s * self.scale).map(|d| d.sample(&mut self.rng)).unwrap_or(0.0)
    }
    fn u(&mut self, a: f64) -> f64 {
        if self.scale == 0.0 { 0.0 } else { self.rng.random_range(-a..a) * self.scale }
    }

    /// The measured (range, bearing) of a target whose centre is at `rel` from the antenna.
    pub fn measure(&mut self, rel: EastNorth, target_heading_deg: f64, target_length_m: f64, own_heading_deg: f64, t_s: f64) -> (f64, f64) {
        let glint_along = self.n(30.0 * target_length_m / 200.0);
        let glint_across = self.n(1.0);
        let echo = rel + EastNorth::from_polar(glint_along, target_heading_deg) + EastNorth::from_polar(glint_across, target_heading_deg + 90.0);
        let range = echo.norm_m() + self.n(20.0) + self.u(0.01 * NM_M);
        let rel_bearing = (echo.bearing_deg() - own_heading_deg).to_radians();
        let roll = (2.0 * rel_bearing).sin() * (0.22 + 0.22 * (2.0 * std::f64::consts::TAU * t_s / self.roll_period_s + self.roll_phase).sin()) * self.scale;
        let bearing = echo.bearing_deg() + roll + self.n(0.05) + self.u(0.05) + self.u(0.1) + self.n(0.03) + self.gyro_error_deg;
        (range, bearing)
    }

    /// Own ship's velocity as gyro and log give it.
    pub fn own_velocity(&self, course_deg: f64, speed_kn: f64) -> EastNorth {
        EastNorth::from_polar((speed_kn + self.log_error_kn) * KN_MS, course_deg + self.gyro_error_deg)
    }
}

/// The tracker settings matched to this error model.
pub fn config_for_imo() -> TrackerConfig {
    TrackerConfig {
        sigma_range_m: (20.0f64.powi(2) + (0.01 * NM_M).powi(2) / 3.0).sqrt(),
        sigma_bearing_deg: (0.05f64.powi(2) + 0.05f64.powi(2) / 3.0 + 0.1f64.powi(2) / 3.0 + 0.03f64.powi(2) + 0.27f64.powi(2)).sqrt(),
        sigma_glint_m: 30.0,
        ..TrackerConfig::default()
    }
}

/// Errors of the tracker and of the ideal estimator for one run.
pub fn run_once(sc: &ImoScenario, minutes: u32, seed: u64, config: &TrackerConfig) -> Option<(Errors, Errors)> {
    let scan_s = 2.5;
    let t_eval = minutes as f64 * 60.0;
    let own_v = EastNorth::from_polar(sc.own_speed_kn * KN_MS, sc.own_course_deg);
    let rel_v = EastNorth::from_polar(sc.rel_speed_kn * KN_MS, sc.rel_course_deg);
    let tgt_v = own_v + rel_v;
    // own ship at the origin at t_eval; target at the scenario's range and bearing then
    let own_at = |t: f64| own_v * (t - t_eval);
    let tgt_at = |t: f64| EastNorth::from_polar(sc.range_nm * NM_M, sc.bearing_deg) + tgt_v * (t - t_eval);
    let mut em = ErrorModel::new(seed, 1.0);
    let own_v_meas = em.own_velocity(sc.own_course_deg, sc.own_speed_kn);
    let dr_at = |t: f64| own_at(0.0) + own_v_meas * t;
    let mut tracker = Tracker::new(config.clone());
    let t0 = UtcTime::from_seconds(1.78e9);
    let mut fit = Vec::new();
    let n_scans = (t_eval / scan_s).round() as usize;
    for k in 0..=n_scans {
        let t = k as f64 * scan_s;
        let rel_true = tgt_at(t) - own_at(t);
        let (r, b) = em.measure(rel_true, tgt_v.bearing_deg(), 200.0, sc.own_course_deg, t);
        let antenna = dr_at(t);
        let plot = Plot::measured(t0.plus_seconds(t), r, b, antenna);
        fit.push((t, plot.position() - antenna));
        tracker.step(
            &[plot],
            &OwnMotion {
                position: antenna,
                velocity: own_v_meas,
            },
        );
    }
    let own = OwnMotion {
        position: dr_at(t_eval),
        velocity: own_v_meas,
    };
    let rep = tracker
        .reports(t0.plus_seconds(t_eval), &own)
        .into_iter()
        .find(|r| r.status == super::TrackStatus::Firm)?;
    let truth_rel_p = tgt_at(t_eval) - own_at(t_eval);
    let tracker_err = errors(
        rep.position - own.position,
        rep.velocity - own.velocity,
        rep.velocity,
        truth_rel_p,
        rel_v,
        tgt_v,
    );
    // the ideal estimator: least-squares line through the relative positions
    let (ls_p, ls_v) = least_squares_line(&fit, t_eval);
    let ideal_err = errors(ls_p, ls_v, ls_v + own_v_meas, truth_rel_p, rel_v, tgt_v);
    Some((tracker_err, ideal_err))
}

/// Least-squares straight line through (t, position) samples: position at `t` and velocity.
pub fn least_squares_line(samples: &[(f64, EastNorth)], t: f64) -> (EastNorth, EastNorth) {
    let n = samples.len() as f64;
    let mt = samples.iter().map(|s| s.0).sum::<f64>() / n;
    let me = samples.iter().map(|s| s.1.east_m).sum::<f64>() / n;
    let mn = samples.iter().map(|s| s.1.north_m).sum::<f64>() / n;
    let stt: f64 = samples.iter().map(|s| (s.0 - mt).powi(2)).sum();
    let se: f64 = samples.iter().map(|s| (s.0 - mt) * (s.1.east_m - me)).sum::<f64>() / stt;
    let sn: f64 = samples.iter().map(|s| (s.0 - mt) * (s.1.north_m - mn)).sum::<f64>() / stt;
    (EastNorth::new(me + se * (t - mt), mn + sn * (t - mt)), EastNorth::new(se, sn))
}

/// 95th percentile of each error over runs.
pub fn p95(errs: &[Errors]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (k, o) in out.iter_mut().enumerate() {
        let mut v: Vec<f64> = errs.iter().map(|e| e.as_array()[k]).collect();
        v.sort_by(|a, b| a.total_cmp(b));
        *o = v[((v.len() as f64 * 0.95).ceil() as usize).clamp(1, v.len()) - 1];
    }
    out
}

/// Monte Carlo over `runs` seeds: (tracker p95, ideal p95, runs where the tracker held a firm track).
pub fn evaluate(sc: &ImoScenario, minutes: u32, runs: u64, config: &TrackerConfig) -> ([f64; 6], [f64; 6], usize) {
    let mut tr = Vec::new();
    let mut id = Vec::new();
    for seed in 0..runs {
        if let Some((a, b)) = run_once(sc, minutes, seed * 7919 + sc.number as u64 * 104_729 + minutes as u64, config) {
            tr.push(a);
            id.push(b);
        }
    }
    (p95(&tr), p95(&id), tr.len())
}
