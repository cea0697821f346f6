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
//!   explained (after ten minutes of following, so that a log's start is no alarm);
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
    /// A step in the apparent current larger than this is a drift, knots.
    pub drift_step_kn: f64,
    /// … held this long, seconds.
    pub drift_persist_s: f64,
    /// No drift alarm until the apparent current has been followed this long, seconds.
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
    residuals: VecDeque<(UtcTime, EastNorth)>,
    drift_since: Option<UtcTime>,
    flags: GnssFlags,
    receiver_says_no_fix: bool,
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
            residuals: VecDeque::new(),
            drift_since: None,
            flags: GnssFlags::default(),
            receiver_says_no_fix: false,
        }
    }

    pub fn with_land(mut self, land: Arc<LandMask>, plane: LocalPlane) -> Self {
        self.land = Some((land, plane));
        self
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

    pub fn water_speed(&mut self, kn: f64) {
        self.water_speed_kn = Some(kn);
    }

    /// One-sigma uncertainty of a dead-reckoned position `age_s` after the last trusted fix.
    pub fn dr_sigma_m(&self, age_s: f64) -> f64 {
        self.config.dr_sigma0_m + self.config.dr_sigma_rate_ms * age_s.max(0.0)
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
                (Some(dr), Some((t0, _))) => crate::core::geo::haversine_m(dr, p) <= 3.0 * self.dr_sigma_m(now.seconds_since(t0)).max(c.sigma_m),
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
    /// jamming signature as a warning before lock is lost, a degraded fix as a caution).
    /// `hdop` and `satellites` are the receiver's last, for the degraded alert's text.
    pub fn raise_alerts(&self, hdop: Option<f32>, satellites: Option<u32>, alerts: &mut AlertManager, now: UtcTime) {
        let f = self.flags;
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
        ];
        for (kind, priority, active, text) in conditions {
            alerts.condition(AlertKey::Gnss(kind), priority, Category::B, &text, active, now);
        }
        alerts.tick(now);
    }

    fn drift_check(&mut self, now: UtcTime, sog_kn: Option<f64>, cog_deg: Option<f64>) {
        let c = self.config.clone();
        let (Some(sog), Some(cog), Some(hdg), Some(stw)) = (sog_kn, cog_deg, self.heading_deg, self.water_speed_kn) else {
            return;
        };
        let water = EastNorth::from_polar(stw * KN_MS, hdg);
        let apparent = EastNorth::from_polar(sog * KN_MS, cog) - water;
        let t_s = now.0 as f64 * 1e-6;
        if self.current_since.is_none() {
            self.current_since = Some(now);
            self.current.update(t_s, apparent, water);
            return;
        }
        let warm = self.current_since.is_some_and(|t| now.seconds_since(t) >= c.drift_warmup_s);
        self.residuals.push_back((now, self.current.innovation(apparent, water)));
        // a minute of residuals, and never more than a minute at 10 Hz (a flooded feed)
        while self.residuals.front().is_some_and(|(t, _)| now.seconds_since(*t) > 60.0) || self.residuals.len() > 600 {
            self.residuals.pop_front();
        }
        let n = self.residuals.len() as f64;
        let mean = self.residuals.iter().fold(EastNorth::default(), |a, (_, r)| a + *r) * (1.0 / n);
        let step_kn = mean.norm_m() / KN_MS;
        let suspicious = warm && step_kn > c.drift_step_kn && self.residuals.len() >= 30;
        if suspicious {
            let since = *self.drift_since.get_or_insert(now);
            if now.seconds_since(since) >= c.drift_persist_s {
                self.flags.drift_kn.get_or_insert(step_kn);
            }
        } else {
            self.drift_since = None;
        }
        // the current and the log are learned from what is trusted, and not while something
        // looks wrong (a spoofer's pull is not learned as current)
        if (!warm || step_kn < c.drift_step_kn / 2.0) && self.flags.trusted() {
            self.current.update(t_s, apparent, water);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(s: f64) -> UtcTime {
        UtcTime::from_seconds(1.78e9 + s)
    }

    #[test]
    fn jump_beyond_reach_is_flagged_on_the_first_fix_and_stays() {
        let mut g = GnssIntegrity::new(GnssConfig::default());
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        let at = |e: f64, n: f64| plane.to_latlon(EastNorth::new(e, n));
        for s in 0..10 {
            g.fix(t(s as f64), at(0.0, 5.0 * s as f64), Some(10.0), Some(0.0), Some(0.9), Some(9), None);
            assert!(g.flags().trusted());
        }
        // 25 NM inland, as in the Black Sea 2017
        g.fix(t(10.0), at(-40_000.0, 20_000.0), Some(10.0), Some(0.0), Some(0.9), Some(9), None);
        assert!(g.flags().jump_m.unwrap() > 44_000.0);
        assert!(!g.flags().trusted());
        // the spoofed track goes on smoothly from there: still untrusted
        g.fix(t(11.0), at(-40_000.0, 20_005.0), Some(10.0), Some(0.0), Some(0.9), Some(9), Some(at(0.0, 55.0)));
        assert!(!g.flags().trusted());
        // the true position again (within the dead reckoning's uncertainty): trusted
        g.fix(t(12.0), at(0.0, 60.0), Some(10.0), Some(0.0), Some(0.9), Some(9), Some(at(0.0, 58.0)));
        assert!(g.flags().trusted());
        // a fast but possible move is no jump: 25 kn for 1 s is 12.9 m, plus 3σ
        g.fix(t(13.0), at(0.0, 60.0 + 40.0), Some(10.0), Some(0.0), Some(0.9), Some(9), None);
        assert!(g.flags().trusted(), "{:?}", g.flags());
    }

    #[test]
    fn loss_after_five_seconds_or_when_the_receiver_says_so() {
        let mut g = GnssIntegrity::new(GnssConfig::default());
        let p = LatLon::new(37.0, 126.0);
        g.fix(t(0.0), p, None, None, None, None, None);
        g.tick(t(5.0));
        assert!(!g.flags().lost);
        g.tick(t(5.1));
        assert!(g.flags().lost && !g.flags().trusted());
        g.fix(t(6.0), p, None, None, None, None, None);
        assert!(!g.flags().lost);
        g.no_fix(t(6.5));
        assert!(g.flags().lost);
    }

    #[test]
    fn degraded_by_hdop_or_satellites() {
        let mut g = GnssIntegrity::new(GnssConfig::default());
        let p = LatLon::new(37.0, 126.0);
        g.fix(t(0.0), p, None, None, Some(5.5), Some(9), None);
        assert!(g.flags().degraded && g.flags().trusted(), "degraded is a caution, not distrust");
        g.fix(t(1.0), p, None, None, Some(1.0), Some(3), None);
        assert!(g.flags().degraded);
        g.fix(t(2.0), p, None, None, Some(1.0), Some(8), None);
        assert!(!g.flags().degraded);
        g.fix(t(3.0), p, None, None, Some(1.1), Some(0), None);
        assert!(!g.flags().degraded, "a fix with 0 satellites: the count is not reported");
    }

    #[test]
    fn a_slow_drift_shows_as_a_step_in_the_apparent_current() {
        let mut g = GnssIntegrity::new(GnssConfig::default());
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        let current = EastNorth::from_polar(0.4 * KN_MS, 110.0);
        let water = EastNorth::from_polar(10.0 * KN_MS, 0.0);
        let mut pos = EastNorth::default();
        let mut flagged = None;
        for s in 0..1800 {
            // from minute 10 the receiver adds 0.2 kn towards 270°
            let spoof = if s >= 600 {
                EastNorth::from_polar(0.2 * KN_MS, 270.0)
            } else {
                EastNorth::default()
            };
            let v = water + current + spoof;
            pos = pos + v;
            g.heading(0.0);
            g.water_speed(10.0);
            let (sog, cog) = (v.norm_m() / KN_MS, v.bearing_deg());
            g.fix(t(s as f64), plane.to_latlon(pos), Some(sog), Some(cog), Some(0.9), Some(9), None);
            if flagged.is_none() && g.flags().drift_kn.is_some() {
                flagged = Some(s);
            }
        }
        let s = flagged.expect("drift flagged");
        assert!((600..600 + 300).contains(&s), "flagged at {s} s");
    }

    /// Sails `seconds` at 1 Hz from `from_s`: water velocity `water(s)` as the log reads it
    /// (`scale_error` low), a current `current(s)`, a spoofer adding `spoof(s)` to GNSS; the
    /// first second the drift is flagged.
    #[allow(clippy::too_many_arguments)]
    fn sail(
        g: &mut GnssIntegrity,
        pos: &mut EastNorth,
        from_s: u32,
        seconds: u32,
        water: impl Fn(u32) -> EastNorth,
        current: impl Fn(u32) -> EastNorth,
        spoof: impl Fn(u32) -> EastNorth,
        scale_error: f64,
    ) -> Option<u32> {
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        let mut flagged = None;
        for s in from_s..from_s + seconds {
            let v = water(s) + current(s) + spoof(s);
            *pos = *pos + v;
            let read = water(s) * (1.0 / (1.0 + scale_error));
            g.heading(read.bearing_deg());
            g.water_speed(read.norm_m() / KN_MS);
            g.fix(
                t(s as f64),
                plane.to_latlon(*pos),
                Some(v.norm_m() / KN_MS),
                Some(v.bearing_deg()),
                Some(0.9),
                Some(9),
                None,
            );
            if flagged.is_none() && g.flags().drift_kn.is_some() {
                flagged = Some(s);
            }
        }
        flagged
    }

    /// Normal life that the step detector on a long-run mean took for a spoofer: a log 5 % low
    /// when the ship slows from 12 to 5 kn, and a tide turning at 3 kn an hour. Neither is a
    /// drift; a 0.2 kn spoofer's pull on top of them still is, within 5 minutes.
    #[test]
    fn a_wrong_log_and_a_turning_tide_are_no_drift_a_spoofer_is() {
        let none = |_| EastNorth::default();
        let tide = |s: u32| EastNorth::from_polar(1.5 * KN_MS * (1.0 - 2.0 * s as f64 / 3600.0), 45.0);
        let speed = |s: u32| if (1200..2400).contains(&s) { 5.0 } else { 12.0 };
        let water = move |s: u32| EastNorth::from_polar(speed(s) * KN_MS, 300.0);
        for (what, current) in [("log 5 % low", None), ("and the tide turning", Some(tide))] {
            let current = move |s: u32| current.map_or(EastNorth::from_polar(0.4 * KN_MS, 110.0), |c| c(s));
            let (mut g, mut pos) = (GnssIntegrity::new(GnssConfig::default()), EastNorth::default());
            assert_eq!(sail(&mut g, &mut pos, 0, 3600, water, current, none, 0.05), None, "{what}: a drift alarm");
            assert!((g.log_scale_error().unwrap() - 0.05).abs() < 0.01, "{what}: {:?}", g.log_scale_error());
            let spoof = |_| EastNorth::from_polar(0.2 * KN_MS, 200.0);
            let flagged = sail(&mut g, &mut pos, 3600, 600, water, current, spoof, 0.05).expect("the spoofer's pull is flagged");
            assert!(flagged - 3600 <= 300, "{what}: flagged {} s after the pull began", flagged - 3600);
        }
    }
}
