//! GNSS integrity: is the receiver's position to be trusted?
//!
//! Every GNSS fix, heading and log reading goes through [`GnssIntegrity`], which raises:
//! - **lost** — no valid fix for 5 s (MSC.112(73)), or the receiver says it has none (GGA
//!   quality 0, RMC status V, mode N);
//! - **degraded** — HDOP above the limit or too few satellites;
//! - **jump** — a fix farther from the last trusted one than the ship can go:
//!   v_max·Δt + 3σ (spoofing that moves the ship, such as the Black Sea 2017 incident, and the
//!   start of meaconing, whose delayed replay puts the ship back where it was);
//! - **drift** — the apparent current (GNSS velocity minus the water track from gyro and log)
//!   steps away from what the current and the log's scale error explain ([`CurrentFilter`],
//!   learned while GNSS is trusted) by more than the limit for a set time: a slow spoof that
//!   walks the ship off at a fraction of a knot shows as a sudden new "current", while a real
//!   current that changes, or a log a few per cent wrong when the ship changes speed, is
//!   explained (after ten minutes of following, so that a log's start is no alarm, and once the
//!   sea's wander has been judged from the measurements, about a quarter of an hour);
//! - **on land** — a fix on charted land.
//!
//! Lost, jump, drift and on land make the position untrusted: the engine dead-reckons from the
//! last trusted fix instead. A spoofed receiver keeps reporting a self-consistent track after
//! the jump, so distrust lasts until a fix comes back within the dead reckoning's uncertainty.

use crate::core::alerts::{AlertKey, AlertManager, Category, GnssAlert, Priority};
use crate::core::chart::LandMask;
use crate::core::current::CurrentFilter;
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane};
use crate::core::sensors::UtcTime;
use serde::Serialize;
use std::collections::VecDeque;
use std::sync::Arc;

/// A heading error dead reckoning cannot learn (after a turn), degrees σ.
pub const DR_HEADING_SIGMA_DEG: f64 = 0.5;
/// Leeway dead reckoning cannot learn (it changes with the heading), knots σ.
pub const DR_LEEWAY_SIGMA_KN: f64 = 0.1;

/// Fixes (seconds at 1 Hz) whose mean against the twice as many before shows a step.
const STEP_RECENT_N: usize = 20;
/// The drift check is armed by this time after the current was first seen even if the sea's
/// wander could not be judged (turns every few minutes leave no stretch long enough), seconds.
const ARM_AT_THE_LATEST_S: f64 = 1800.0;
/// After a gap in the fixes longer than this the current is learned again, seconds.
const OUTAGE_S: f64 = 30.0;
/// Limits of the checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GnssConfig {
    pub loss_timeout_s: f64,
    pub max_hdop: f32,
    pub min_satellites: u32,
    /// The fastest the ship can go over ground, knots (own ship's top speed plus the stream).
    pub max_speed_kn: f64,
    /// One-sigma position noise of a good fix, metres.
    pub sigma_m: f64,
    /// A step in the apparent current larger than this is a drift, knots: the limit for a
    /// receiver as quiet as a good one, raised where the residuals show a noisier one
    /// ([`DriftLimits`]).
    pub drift_step_kn: f64,
    /// … held this long, seconds.
    pub drift_persist_s: f64,
    /// No drift alarm until the apparent current has been followed this long, seconds (and the
    /// sea's wander judged and explained, or [`ARM_AT_THE_LATEST_S`] passed).
    pub drift_warmup_s: f64,
    /// Dead-reckoning uncertainty: metres at the start and metres per second of DR.
    pub dr_sigma0_m: f64,
    pub dr_sigma_rate_ms: f64,
}

impl Default for GnssConfig {
    fn default() -> Self {
        Self {
            loss_timeout_s: 5.0,
            max_hdop: 4.0,
            min_satellites: 4,
            max_speed_kn: 25.0,
            sigma_m: 10.0,
            drift_step_kn: 0.12,
            drift_persist_s: 60.0,
            drift_warmup_s: 600.0,
            dr_sigma0_m: 10.0,
            dr_sigma_rate_ms: 0.15,
        }
    }
}

/// What is wrong with GNSS now.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct GnssFlags {
    pub lost: bool,
    pub degraded: bool,
    /// Distance of the jump that made the position untrusted, metres.
    pub jump_m: Option<f64>,
    /// Size of the apparent-current step, knots.
    pub drift_kn: Option<f64>,
    pub on_land: bool,
    /// C/N0 fell together on most satellites (the jamming signature), by this many dB (median).
    pub jamming_db: Option<f64>,
}

impl GnssFlags {
    pub fn trusted(&self) -> bool {
        !self.lost && self.jump_m.is_none() && self.drift_kn.is_none() && !self.on_land
    }
}

/// Satellites with a usual C/N0 needed before the jamming signature is believed.
pub const JAMMING_MIN_SATELLITES: usize = 4;
/// A satellite's C/N0 this far below its usual value counts as down.
pub const JAMMING_DROP_DB: f64 = 6.0;

/// The integrity monitor.
#[derive(Debug, Clone)]
pub struct GnssIntegrity {
    pub config: GnssConfig,
    land: Option<(Arc<LandMask>, LocalPlane)>,
    last_valid: Option<UtcTime>,
    /// Last trusted fix: time, position, and the velocity then.
    trusted_fix: Option<(UtcTime, LatLon)>,
    heading_deg: Option<f64>,
    water_speed_kn: Option<f64>,
    /// The current and the log's scale error, as GNSS and the water track have agreed on them.
    current: CurrentFilter,
    /// Each satellite's usual C/N0 while GNSS is trusted, and the GSV cycle being read.
    cn0_baseline: std::collections::BTreeMap<u32, f64>,
    cn0_cycle: Vec<(u32, Option<f64>)>,
    current_since: Option<UtcTime>,
    /// When the current filter last took a measurement.
    current_seen: Option<UtcTime>,
    residuals: VecDeque<(UtcTime, EastNorth)>,
    /// The filter's estimate before each of the last [`STEP_RECENT_N`] fixes it learned from, with
    /// what the fix measured (apparent current, water velocity): see `step.rs`.
    learned_from: VecDeque<(UtcTime, crate::core::current::Estimate, EastNorth, EastNorth)>,
    /// Headings of the last minute (smoothed over `turn::HEADING_SMOOTHING_S`) with the speed
    /// through the water, and when the ship last turned.
    headings: VecDeque<(UtcTime, f64, f64)>,
    /// The speed through the water changed within the last minute: the log's scale shows.
    speed_changed: bool,
    turned: Option<UtcTime>,
    /// The turn under way: the heading it started from, and the variance of the current
    /// opened for it so far, (m/s)².
    turn_from_deg: f64,
    turn_opened_m2s2: f64,
    /// The change of the ship's velocity under way, if one is (`turn.rs`).
    velocity_change: Option<turn::VelocityChange>,
    /// When the drift check last ran (a fix with velocity, heading and log).
    checked: Option<UtcTime>,
    /// The heading at the last trusted fix.
    fix_heading_deg: Option<f64>,
    /// Since when learning has waited on a doubt.
    doubted_since: Option<UtcTime>,
    /// The drift check's limits for this receiver's noise.
    limits: DriftLimits,
    /// The current filter has judged the sea's wander and then explained the residuals: until
    /// then it lags an eddy, and its lag would read as a pull.
    caught_up: bool,
    drift_since: Option<UtcTime>,
    flags: GnssFlags,
    receiver_says_no_fix: bool,
    log_silent: bool,
}

impl GnssIntegrity {
    pub fn new(config: GnssConfig) -> Self {
        GnssIntegrity {
            config,
            land: None,
            last_valid: None,
            trusted_fix: None,
            heading_deg: None,
            water_speed_kn: None,
            current: CurrentFilter::default(),
            cn0_baseline: Default::default(),
            cn0_cycle: Vec::new(),
            current_since: None,
            current_seen: None,
            residuals: VecDeque::new(),
            learned_from: VecDeque::new(),
            headings: VecDeque::new(),
            speed_changed: false,
            turned: None,
            turn_from_deg: 0.0,
            turn_opened_m2s2: 0.0,
            velocity_change: None,
            fix_heading_deg: None,
            checked: None,
            doubted_since: None,
            limits: DriftLimits::default(),
            caught_up: false,
            drift_since: None,
            flags: GnssFlags::default(),
            receiver_says_no_fix: false,
            log_silent: false,
        }
    }

    pub fn with_land(mut self, land: Arc<LandMask>, plane: LocalPlane) -> Self {
        self.land = Some((land, plane));
        self
    }

    /// The drift check's limits for this receiver now, knots: of the minute's mean, of a step.
    pub fn drift_limits_kn(&self) -> (f64, f64) {
        self.limits.limits_kn(60, self.config.drift_step_kn)
    }

    pub fn flags(&self) -> GnssFlags {
        self.flags
    }

    /// The last trusted fix.
    pub fn trusted_fix(&self) -> Option<(UtcTime, LatLon)> {
        self.trusted_fix
    }

    pub fn heading(&mut self, deg: f64) {
        self.heading_deg = Some(deg);
    }

    /// The gyro fell silent: the water track is not known until it speaks again.
    pub fn heading_lost(&mut self) {
        self.heading_deg = None;
    }

    pub fn water_speed(&mut self, kn: f64) {
        self.water_speed_kn = Some(kn);
        self.log_silent = false;
    }

    /// The speed log has fallen silent: its last speed is no measure of the water track, so the
    /// drift check waits for it (dead reckoning still uses it, less sure).
    pub fn log_silent(&mut self) {
        self.log_silent = true;
    }

    /// One-sigma uncertainty of a dead-reckoned position `age_s` after the last trusted fix.
    ///
    /// With gyro, log and a learned current: the fix's own error plus the integral of the
    /// velocity's uncertainty — the current's and the log scale error's as the filter forecasts
    /// them at the present water velocity (growing as the current's rate of change may wander),
    /// and what the filter
    /// cannot have learned: a heading error of [`DR_HEADING_SIGMA_DEG`] after a turn (the gyro's
    /// ballistic error; a settle error learned as current on one heading is wrong on another)
    /// and [`DR_LEEWAY_SIGMA_KN`] of leeway that changes with the heading. The velocity errors
    /// are biases, not noise, so they add up linearly over time. Without them, the configured
    /// linear growth.
    ///
    /// `fix` is the last trusted fix (GNSS, or a confirmed radar fix): the current's forecast
    /// runs from its last measurement, which may be well before a radar fix.
    pub fn dr_sigma_m(&self, age_s: f64, fix: UtcTime) -> f64 {
        let t = age_s.max(0.0);
        let (Some(_), Some(_), Some(stw_kn)) = (self.current(), self.heading_deg, self.water_speed_kn) else {
            return self.config.dr_sigma0_m + self.config.dr_sigma_rate_ms * t;
        };
        let water = EastNorth::from_polar(stw_kn * KN_MS, self.heading_deg.unwrap_or(0.0));
        // what the filter learned holds on the heading it was learned on; it goes wrong as the
        // heading moves away from it (the chord of the turn, all of it from 60° on)
        let turned = self.fix_heading_deg.map_or(1.0, |h0| {
            (2.0 * (crate::core::geo::wrap_180(h0 - water.bearing_deg()).to_radians() / 2.0).sin().abs()).min(1.0)
        });
        let unlearnt = turned * turned * ((water.norm_m() * DR_HEADING_SIGMA_DEG.to_radians()).powi(2) + (DR_LEEWAY_SIGMA_KN * KN_MS).powi(2));
        let ahead = self.current_seen.map_or(0.0, |m| fix.seconds_since(m).max(0.0));
        let sigma_v = |tau: f64| (self.current.velocity_sigma_ms(ahead + tau, water).powi(2) + unlearnt).sqrt();
        // Simpson's rule: σ_v grows smoothly
        self.config.dr_sigma0_m + t / 6.0 * (sigma_v(0.0) + 4.0 * sigma_v(t / 2.0) + sigma_v(t))
    }

    /// The receiver reported no fix (GGA quality 0, RMC status V or mode N).
    pub fn no_fix(&mut self, now: UtcTime) {
        self.receiver_says_no_fix = true;
        self.tick(now);
    }

    /// Runs the loss timer.
    pub fn tick(&mut self, now: UtcTime) {
        let stale = self.last_valid.is_none_or(|t| now.seconds_since(t) > self.config.loss_timeout_s);
        self.flags.lost = self.last_valid.is_some() && (stale || self.receiver_says_no_fix);
    }

    /// A valid fix. `dr` is where dead reckoning from the last trusted fix puts the ship now
    /// (used to decide when a distrusted receiver is believable again).
    #[allow(clippy::too_many_arguments)]
    pub fn fix(&mut self, now: UtcTime, p: LatLon, sog_kn: Option<f64>, cog_deg: Option<f64>, hdop: Option<f32>, satellites: Option<u32>, dr: Option<LatLon>) {
        let c = self.config.clone();
        self.receiver_says_no_fix = false;
        self.last_valid = Some(now);
        self.flags.lost = false;
        if let Some(h) = hdop {
            self.flags.degraded = h > c.max_hdop;
        }
        // a receiver with a fix has used satellites: "00" (gofree-merrimac.log, hemi.log) is a
        // count it does not report, not a count of none
        if let Some(n) = satellites.filter(|&n| n > 0) {
            self.flags.degraded |= n < c.min_satellites;
        }
        self.flags.on_land = self.land.as_ref().is_some_and(|(m, plane)| m.is_land(plane.to_local(p)));
        // jump: farther from the last trusted fix than the ship can go
        if let Some((t0, p0)) = self.trusted_fix {
            let dt = now.seconds_since(t0).max(0.0);
            let reach = c.max_speed_kn * KN_MS * dt + 3.0 * c.sigma_m;
            let d = crate::core::geo::haversine_m(p0, p);
            if self.flags.jump_m.is_none() && d > reach {
                self.flags.jump_m = Some(d);
            }
        }
        // a distrusted receiver is believed again when it agrees with dead reckoning
        if self.flags.jump_m.is_some() || self.flags.drift_kn.is_some() {
            let back = match (dr, self.trusted_fix) {
                (Some(dr), Some((t0, _))) => crate::core::geo::haversine_m(dr, p) <= 3.0 * self.dr_sigma_m(now.seconds_since(t0), t0).max(c.sigma_m),
                _ => false,
            };
            if back {
                self.flags.jump_m = None;
                self.flags.drift_kn = None;
                self.drift_since = None;
                self.residuals.clear();
            }
        }
        self.drift_check(now, sog_kn, cog_deg);
        if self.flags.trusted() {
            self.trusted_fix = Some((now, p));
            self.fix_heading_deg = self.heading_deg;
        }
    }

    /// The current (set and drift) as GNSS and the gyro/log water track have agreed on it, once
    /// a minute of both has been seen: ground velocity minus water velocity.
    pub fn current(&self) -> Option<EastNorth> {
        let since = self.current_since?;
        let last = self.trusted_fix.map(|(t, _)| t)?;
        (last.seconds_since(since) >= 60.0).then_some(self.current.current())
    }

    /// The speed log's scale error learned with the current (true = (1 + this) × read), once
    /// the current is known.
    pub fn log_scale_error(&self) -> Option<f64> {
        self.current().map(|_| self.current.log_scale_error())
    }

    /// One GSV sentence. At the end of a cycle, the jamming signature is looked for: at least
    /// [`JAMMING_MIN_SATELLITES`] satellites with a usual C/N0, and three quarters of them down by
    /// [`JAMMING_DROP_DB`] or more (or lost) at once. A satellite setting or hidden by the
    /// superstructure drops alone; jamming takes them all.
    pub fn satellites(&mut self, sentence: u32, total: u32, snr: &[(u32, Option<f64>)]) {
        if sentence <= 1 {
            self.cn0_cycle.clear();
        }
        self.cn0_cycle.extend_from_slice(snr);
        if sentence < total {
            return;
        }
        let known: Vec<(f64, Option<f64>)> = self
            .cn0_cycle
            .iter()
            .filter_map(|(prn, c)| self.cn0_baseline.get(prn).map(|b| (*b, *c)))
            .collect();
        let mut drops: Vec<f64> = known.iter().map(|(b, c)| c.map_or(*b, |c| b - c)).collect();
        drops.sort_by(f64::total_cmp);
        let down = drops.iter().filter(|d| **d >= JAMMING_DROP_DB).count();
        let jammed = known.len() >= JAMMING_MIN_SATELLITES && down * 4 >= known.len() * 3;
        self.flags.jamming_db = jammed.then(|| drops[drops.len() / 2]);
        if !jammed && self.flags.trusted() {
            for (prn, c) in &self.cn0_cycle {
                if let Some(c) = c {
                    let b = self.cn0_baseline.entry(*prn).or_insert(*c);
                    *b += (*c - *b) * 0.1;
                }
            }
        }
    }

    /// Reports each integrity condition to the bridge alert manager (the loss as an alarm, the
    /// jamming signature as a warning before lock is lost, a degraded fix as a caution, and a
    /// caution while a noisy receiver has raised the drift check's limit: the navigator must
    /// know that a slow pull under it goes unflagged).
    /// `hdop` and `satellites` are the receiver's last, for the degraded alert's text.
    pub fn raise_alerts(&self, hdop: Option<f32>, satellites: Option<u32>, alerts: &mut AlertManager, now: UtcTime) {
        let f = self.flags;
        let insensitive_kn = self.limits.insensitive(now);
        let conditions = [
            (GnssAlert::Lost, Priority::Alarm, f.lost, "GNSS position lost: dead reckoning".to_string()),
            (
                GnssAlert::Jamming,
                Priority::Warning,
                f.jamming_db.is_some(),
                format!(
                    "GNSS jamming suspected: signal strength down {:.0} dB on nearly every satellite",
                    f.jamming_db.unwrap_or(0.0)
                ),
            ),
            (
                GnssAlert::Jump,
                Priority::Alarm,
                f.jump_m.is_some(),
                format!(
                    "GNSS position jumped {:.1} NM: possible spoofing, dead reckoning",
                    f.jump_m.unwrap_or(0.0) / crate::core::geo::NM_M
                ),
            ),
            (
                GnssAlert::Drift,
                Priority::Alarm,
                f.drift_kn.is_some(),
                format!(
                    "GNSS drifting {:.2} kn from the water track: possible spoofing, dead reckoning",
                    f.drift_kn.unwrap_or(0.0)
                ),
            ),
            (
                GnssAlert::OnLand,
                Priority::Alarm,
                f.on_land,
                "GNSS position on land: possible spoofing".to_string(),
            ),
            (
                GnssAlert::Degraded,
                Priority::Caution,
                f.degraded,
                format!(
                    "GNSS degraded: HDOP {}, {} satellites",
                    hdop.map_or("-".into(), |h| format!("{h:.1}")),
                    satellites.map_or("-".into(), |n| n.to_string())
                ),
            ),
            (
                GnssAlert::DriftInsensitive,
                Priority::Caution,
                insensitive_kn.is_some(),
                format!(
                    "GNSS drift check less sensitive: a pull under {:.2} kn is not flagged (GNSS against the water track scatters more than usual: a noisy receiver, or a current still being learned)",
                    insensitive_kn.unwrap_or(0.0)
                ),
            ),
        ];
        for (kind, priority, active, text) in conditions {
            alerts.condition(AlertKey::Gnss(kind), priority, Category::B, &text, active, now);
        }
        alerts.tick(now);
    }

    fn drift_check(&mut self, now: UtcTime, sog_kn: Option<f64>, cog_deg: Option<f64>) {
        let c = self.config.clone();
        let (Some(sog), Some(cog), Some(hdg), Some(stw)) = (sog_kn, cog_deg, self.heading_deg, self.water_speed_kn.filter(|_| !self.log_silent)) else {
            return;
        };
        let water = EastNorth::from_polar(stw * KN_MS, hdg);
        let apparent = EastNorth::from_polar(sog * KN_MS, cog) - water;
        let t_s = now.0 as f64 * 1e-6;
        if self.current_since.is_none() {
            self.current_since = Some(now);
            self.current_seen = Some(now);
            self.current.update(t_s, apparent, water);
            return;
        }
        // back from an outage: the current moved on unseen; learn it again as after a turn
        let previous = self.checked.replace(now);
        if let (Some(seen), Some(_)) = (self.current_seen, previous.filter(|t| now.seconds_since(*t) > OUTAGE_S)) {
            let gap = now.seconds_since(seen);
            let grown = self.current.forecast(gap).sigma_ms;
            self.current.loosen(grown);
            self.turned = Some(now);
            self.residuals.clear();
            self.current_seen = Some(now);
        }
        let relearning = self.after_turn(now, hdg, stw);
        // and not before the sea's wander is known: the filter would lag an eddy, and its lag
        // read as a pull
        let warmed_up = self.current_since.is_some_and(|t| now.seconds_since(t) >= c.drift_warmup_s) && self.caught_up;
        let warm = warmed_up && !relearning;
        // once the heading is steady again (and the step test has its minute of residuals, which
        // a turn clears) a step is no longer the turn's, even while the turn's change is still
        // being learned: a spoofer who starts just after a turn is doubted too
        let judging_steps = warmed_up && self.turned != Some(now);
        let residual = self.current.innovation(apparent, water);
        self.residuals.push_back((now, residual));
        // a minute of residuals, and never more than a minute at 10 Hz (a flooded feed)
        while self.residuals.front().is_some_and(|(t, _)| now.seconds_since(*t) > 60.0) || self.residuals.len() > 600 {
            self.residuals.pop_front();
        }
        let n = self.residuals.len() as f64;
        let mean = self.residuals.iter().fold(EastNorth::default(), |a, (_, r)| a + *r) * (1.0 / n);
        let step_kn = mean.norm_m() / KN_MS;
        let (mean_limit_kn, step_limit_kn) = self.limits.at(now, self.residuals.len(), c.drift_step_kn, self.caught_up);
        // the filter has followed the sea at its judged walk long enough to explain it; a ship
        // that turns too often for the sea to be judged is armed at the model's own walk later
        let long_since = self.current_since.is_some_and(|t| now.seconds_since(t) >= ARM_AT_THE_LATEST_S);
        self.caught_up |= (self.current.walk_judged() || long_since) && step_kn < mean_limit_kn / 2.0 && self.residuals.len() >= 30;
        let suspicious = warm && step_kn > mean_limit_kn && self.residuals.len() >= 30;
        if suspicious {
            let since = *self.drift_since.get_or_insert(now);
            if now.seconds_since(since) >= c.drift_persist_s {
                self.flags.drift_kn.get_or_insert(step_kn);
            }
        } else {
            self.drift_since = None;
        }
        // The current and the log are learned from what is trusted, and not after a step (a
        // spoofer's pull starts as one; learned, it would never be found). The sea changes
        // smoothly, however fast: a residual that grows smoothly is the filter catching up,
        // and it goes on learning (a pull that grows as smoothly as the sea changes is learned
        // as the sea: this check cannot tell the two apart).
        self.judge_step(now, (step_kn, mean_limit_kn, step_limit_kn), (suspicious, judging_steps), (apparent, water));
        let learn = !judging_steps || self.doubted_since.is_none();
        let started = self.current_since.is_some_and(|t| now.seconds_since(t) >= c.drift_warmup_s / 2.0);
        if learn && started && !relearning && !suspicious && self.doubted_since.is_none() && self.flags.trusted() {
            self.limits.calm(now, residual, hdg);
        }
        if learn && self.flags.trusted() {
            self.current_seen = Some(now);
            // the log's scale is learned where it shows (the speed changes) and nowhere else: on
            // a steady speed it cannot be told from the current, and the filter's walks would let
            // it wander off (to −15 % with a log 1 % out). A turn does not stop it: what a turn
            // changes (leeway, the gyro's errors) lies across the water track, the scale's part
            // along it; and a speed changed during a turn, with the scale left out, left a
            // residual along the track that no current explains (a false drift alarm after WP2)
            self.remember_learning(now, apparent, water);
            self.current.update_with(t_s, apparent, water, self.speed_changed);
        }
    }
}

mod limits;
mod step;
mod turn;
pub use limits::DriftLimits;

#[cfg(test)]
mod tests;
