//! The own-ship estimator: where own ship is, and where that belief comes from.
//!
//! [`OwnShipEstimator`] takes the parsed navigation sentences (GNSS fixes, course and speed,
//! heading, speed through the water, satellites), runs every fix through [`GnssIntegrity`], and
//! keeps [`OwnShip`] with its [`PositionSource`]:
//! - a GNSS fix is used while it is valid (quality not 0, RMC status A), fresh and trusted;
//! - after [`FIX_TIMEOUT_S`] without one, or while the integrity checks distrust the receiver,
//!   it dead-reckons from the last trusted fix — gyro heading and log speed plus the current
//!   GNSS and the water track agreed on, integrated step by step so turns are followed; without
//!   gyro, log or a current estimate, the last course and speed over ground;
//! - a confirmed radar fix (seed 000 Ph2-D) becomes the last trusted fix, and dead reckoning goes
//!   on from it.
//!
//! The GNSS alerts are raised by [`GnssIntegrity::raise_alerts`]; this module only decides when
//! (on each sentence, and at most every 0.1 s between them for the loss timer). It knows nothing
//! of radar, tracks or the route.

use crate::core::alerts::AlertManager;
use crate::core::ata::OwnMotion;
use crate::core::chart::LandMask;
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane};
use crate::core::gnss::{GnssConfig, GnssFlags, GnssIntegrity};
use crate::core::nmea::{FixQuality, NmeaData};
use crate::core::time::UtcTime;
use serde::Serialize;
use std::sync::Arc;

/// MSC.74(69): an indication within 5 s when no new position arrives.
pub const FIX_TIMEOUT_S: f64 = 5.0;
/// Between sentences only the loss timer can change the GNSS conditions, so spokes (tens of
/// thousands a second) check them at most this often.
const INTEGRITY_CHECK_EVERY_S: f64 = 0.1;
/// How far the ship's speed through the water may wander once the log has failed, knots σ.
const LOG_LOST_SIGMA_KN: f64 = 0.5;
/// A VTG this recent gives the course and speed of a fix sentence that has none (GLL, GGA).
const COURSE_SPEED_FRESH_S: f64 = 2.0;

/// Where own ship's position comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PositionSource {
    /// No position yet.
    None,
    Gnss,
    DeadReckoning,
    /// A confirmed radar fix (seed 000 Ph2-D), and dead reckoning from it.
    RadarFix,
}

impl PositionSource {
    pub fn label(self) -> &'static str {
        match self {
            PositionSource::None => "NO POSITION",
            PositionSource::Gnss => "GNSS",
            PositionSource::DeadReckoning => "DR",
            PositionSource::RadarFix => "RADAR FIX + DR",
        }
    }
}

/// Own ship as the engine believes it to be.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OwnShip {
    pub position: Option<LatLon>,
    pub source: PositionSource,
    pub cog_deg: Option<f64>,
    pub sog_kn: Option<f64>,
    pub heading_deg: Option<f64>,
    pub water_speed_kn: Option<f64>,
    pub fix_quality: Option<FixQuality>,
    pub hdop: Option<f32>,
    pub satellites: Option<u32>,
    /// Time of the last trusted fix.
    pub last_fix: Option<UtcTime>,
    /// GNSS integrity (seed 000 Ph2 starts when it fails).
    pub gnss: GnssFlags,
    /// One-sigma uncertainty of the dead-reckoned position, metres (while dead reckoning).
    pub dr_sigma_m: Option<f64>,
    /// The talker whose fixes are the position source (`GP`, `GN`, `II`…), when there is one.
    pub gnss_talker: Option<String>,
    /// Set and drift as GNSS and the water track agreed on them (what dead reckoning allows
    /// for): direction the water carries the ship towards, degrees true, and its rate, knots.
    pub set_deg: Option<f64>,
    pub drift_kn: Option<f64>,
    /// The speed log's scale error learned with them: true speed = (1 + this) × the reading.
    pub log_scale_error: Option<f64>,
}

impl OwnShip {
    fn unknown() -> Self {
        OwnShip {
            position: None,
            source: PositionSource::None,
            cog_deg: None,
            sog_kn: None,
            heading_deg: None,
            water_speed_kn: None,
            fix_quality: None,
            hdop: None,
            satellites: None,
            last_fix: None,
            gnss: Default::default(),
            dr_sigma_m: None,
            gnss_talker: None,
            set_deg: None,
            drift_kn: None,
            log_scale_error: None,
        }
    }

    /// Own ship's position at `time` as NMEA 0183 GGA and RMC (`talker` e.g. "EC"), with its
    /// source: a GNSS position as received (quality 1, mode A), a dead-reckoned or radar-fixed
    /// one as estimated (GGA quality 6, RMC mode E), so that other equipment is never told a DR
    /// position is a GNSS fix. `None` without a position.
    pub fn sentences(&self, time: Option<UtcTime>, talker: &str) -> Option<[String; 2]> {
        let (t, p) = (time?, self.position?);
        let q = match self.source {
            PositionSource::Gnss => FixQuality::Gps,
            PositionSource::DeadReckoning | PositionSource::RadarFix => FixQuality::Estimated,
            PositionSource::None => return None,
        };
        let (sog, cog) = (self.sog_kn.unwrap_or(0.0), self.cog_deg.unwrap_or(0.0));
        Some([
            crate::core::nmea::gga(talker, t, Some(p), q, self.satellites.unwrap_or(0), self.hdop.unwrap_or(99.9)),
            crate::core::nmea::rmc(talker, t, Some(p), q, sog, cog),
        ])
    }

    /// Own ship's position and velocity over ground in `plane`.
    pub fn motion_in(&self, plane: &LocalPlane) -> Option<OwnMotion> {
        let p = plane.to_local(self.position?);
        let v = EastNorth::from_polar(self.sog_kn.unwrap_or(0.0) * KN_MS, self.cog_deg.unwrap_or(0.0));
        Some(OwnMotion { position: p, velocity: v })
    }
}

/// The estimator.
#[derive(Debug, Clone)]
pub struct OwnShipEstimator {
    own: OwnShip,
    /// Where the last trusted fix (GNSS or radar) put own ship.
    last_fix_position: Option<LatLon>,
    gnss: GnssIntegrity,
    last_fix_from_radar: bool,
    integrity_checked: Option<UtcTime>,
    /// Dead reckoning so far: (time, offset from the last trusted fix).
    dr_track: Option<(UtcTime, EastNorth)>,
    /// The talker whose fixes are used: its name, fix quality, when last heard, and the time of
    /// day of its newest fix.
    talker: Option<ChosenTalker>,
    /// Talkers to choose first between fixes of equal quality, best first.
    preferred_talkers: Vec<String>,
    /// The last VTG: when, course and speed over ground.
    course_speed: Option<(UtcTime, Option<f64>, Option<f64>)>,
    /// The speed log's last reading: when, knots. Kept when the log falls silent: dead
    /// reckoning goes on at that speed (the engine's revolutions unchanged), less sure of it.
    log_heard: Option<(UtcTime, f64)>,
    /// When the gyro's heading was last heard. A heading silent longer than a fix may be is
    /// failed: it is not shown, dead reckoning goes on at the last course and speed over the
    /// ground, and the radar draws head up unless its own spokes carry a heading.
    heading_heard: Option<UtcTime>,
    /// The last DR uncertainty worked out: when, for which fix, metres.
    dr_sigma: Option<(UtcTime, UtcTime, f64)>,
}

/// The position source among the talkers sending fixes.
#[derive(Debug, Clone, PartialEq)]
struct ChosenTalker {
    name: String,
    quality: FixQuality,
    heard: UtcTime,
    /// The newest fix's time of day, and when it came.
    newest_fix_tod_s: Option<f64>,
    newest_at: UtcTime,
}

/// A chosen talker silent this long gives way to another.
const TALKER_SILENT_S: f64 = 3.0;
/// Fixes that all stay behind the newest this long are the receiver's clock stepped back, not a
/// late relay (which comes between newer fixes).
const CLOCK_STEPPED_BACK_S: f64 = TALKER_SILENT_S;

/// Better fixes first: RTK, differential, plain GNSS, anything else.
fn quality_rank(q: FixQuality) -> u8 {
    match q {
        FixQuality::Rtk => 3,
        FixQuality::Differential => 2,
        FixQuality::Gps => 1,
        _ => 0,
    }
}

impl Default for OwnShipEstimator {
    fn default() -> Self {
        OwnShipEstimator {
            own: OwnShip::unknown(),
            last_fix_position: None,
            gnss: GnssIntegrity::new(GnssConfig::default()),
            last_fix_from_radar: false,
            integrity_checked: None,
            dr_track: None,
            talker: None,
            preferred_talkers: Vec::new(),
            course_speed: None,
            log_heard: None,
            heading_heard: None,
            dr_sigma: None,
        }
    }
}

impl OwnShipEstimator {
    /// Flags fixes on this charted land.
    pub fn with_land(mut self, land: Arc<LandMask>, plane: LocalPlane) -> Self {
        self.gnss = self.gnss.clone().with_land(land, plane);
        self
    }

    pub fn own_ship(&self) -> &OwnShip {
        &self.own
    }

    /// Talkers to take fixes from first, between fixes of equal quality (best first).
    pub fn prefer_talkers(&mut self, talkers: Vec<String>) {
        self.preferred_talkers = talkers;
    }

    /// A talker's place in the preference: listed ones first, in order; the rest after them.
    fn preference(&self, talker: &str) -> usize {
        self.preferred_talkers.iter().position(|p| p == talker).unwrap_or(self.preferred_talkers.len())
    }

    /// Whether a valid fix is one to use: from the chosen talker (the first heard, or one with a
    /// better fix, or one of equal quality that comes earlier in the configured preference, or
    /// any once the chosen one has been silent [`TALKER_SILENT_S`]), and not older than its
    /// newest. Another talker relaying the same receiver a second late (an instrument bus's
    /// `II`), or a second receiver, is not a new fix. Fixes that all stay behind the newest for
    /// [`CLOCK_STEPPED_BACK_S`] are: the receiver's clock stepped back (the gpsd Humminbird log).
    fn from_chosen_talker(&mut self, t: UtcTime, f: &crate::core::nmea::GnssFix) -> bool {
        let switch = self.talker.as_ref().is_none_or(|c| {
            let (new, old) = (quality_rank(f.quality), quality_rank(c.quality));
            c.name != f.talker
                && (t.seconds_since(c.heard) > TALKER_SILENT_S || new > old || (new == old && self.preference(&f.talker) < self.preference(&c.name)))
        });
        if switch {
            self.talker = Some(ChosenTalker {
                name: f.talker.clone(),
                quality: f.quality,
                heard: t,
                newest_fix_tod_s: None,
                newest_at: t,
            });
            self.own.gnss_talker = Some(f.talker.clone());
        }
        let Some(c) = self.talker.as_mut().filter(|c| c.name == f.talker) else {
            return false;
        };
        c.heard = t;
        c.quality = f.quality;
        if let (Some(tod), Some(newest)) = (f.time_of_day_s, c.newest_fix_tod_s) {
            // older, unless the day turned over in between, or nothing newer has come for a while
            let behind = newest - tod;
            let stepped_back = t.seconds_since(c.newest_at) > CLOCK_STEPPED_BACK_S;
            if behind > 0.0 && behind < 43_200.0 && !stepped_back {
                return false;
            }
        }
        if f.time_of_day_s.is_some() {
            (c.newest_fix_tod_s, c.newest_at) = (f.time_of_day_s, t);
        }
        true
    }

    /// A parsed navigation sentence at `t`. Sentences that say nothing of own ship are ignored.
    pub fn sentence(&mut self, t: UtcTime, d: &NmeaData) {
        match d {
            NmeaData::Fix(f) if f.quality != FixQuality::Invalid && f.position.is_some() && !self.from_chosen_talker(t, f) => {}
            NmeaData::Fix(f) => {
                let valid = f.quality != FixQuality::Invalid && f.quality != FixQuality::Estimated;
                if f.sentence == "GGA" || f.sentence == "GNS" {
                    self.own.hdop = f.hdop;
                    self.own.satellites = f.satellites;
                }
                if let (true, Some(p)) = (valid, f.position) {
                    // a receiver that gives GLL or GGA and VTG: the fix's velocity is the VTG's
                    let vtg = self.course_speed.filter(|(at, _, _)| t.seconds_since(*at).abs() <= COURSE_SPEED_FRESH_S);
                    let sog = f.sog_kn.or(vtg.and_then(|v| v.2));
                    let cog = f.cog_deg.or(vtg.and_then(|v| v.1));
                    self.gnss_fix(t, p, f.quality, sog, cog, f.hdop, f.satellites);
                } else if f.sentence == "GGA" || f.sentence == "RMC" {
                    self.own.fix_quality = Some(f.quality);
                    if !valid {
                        self.gnss.no_fix(t);
                    }
                }
            }
            NmeaData::CourseSpeed { cog_deg, sog_kn } => {
                self.course_speed = Some((t, *cog_deg, *sog_kn));
                if cog_deg.is_some() {
                    self.own.cog_deg = *cog_deg;
                }
                if sog_kn.is_some() {
                    self.own.sog_kn = *sog_kn;
                }
            }
            NmeaData::Heading { true_deg, .. } => {
                self.own.heading_deg = Some(*true_deg);
                self.heading_heard = Some(t);
                self.gnss.heading(*true_deg);
            }
            NmeaData::WaterSpeed { speed_kn, .. } => {
                self.own.water_speed_kn = Some(*speed_kn);
                self.log_heard = Some((t, *speed_kn));
                self.gnss.water_speed(*speed_kn);
            }
            NmeaData::Satellites { sentence, total, snr } => self.gnss.satellites(*sentence, *total, snr),
            NmeaData::Ais { .. } | NmeaData::Time { .. } | NmeaData::Other { .. } => {}
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn gnss_fix(&mut self, t: UtcTime, p: LatLon, quality: FixQuality, sog_kn: Option<f64>, cog_deg: Option<f64>, hdop: Option<f32>, satellites: Option<u32>) {
        let dr = self.dead_reckoned(t);
        self.gnss.fix(t, p, sog_kn, cog_deg, hdop, satellites, dr);
        self.own.fix_quality = Some(quality);
        // an untrusted fix (a jump, a drift, on land) moves nothing: dead reckoning goes on
        if self.gnss.flags().trusted() {
            self.last_fix_from_radar = false;
            self.own.position = Some(p);
            self.own.source = PositionSource::Gnss;
            self.own.last_fix = Some(t);
            self.last_fix_position = Some(p);
            self.dr_track = None;
            if let Some(c) = cog_deg {
                self.own.cog_deg = Some(c);
            }
            if let Some(s) = sog_kn {
                self.own.sog_kn = Some(s);
            }
        }
    }

    /// Runs the integrity checks at `now` and reports them to `alerts`: after every sentence
    /// (`after_sentence`), and otherwise at most every 0.1 s.
    pub fn check_integrity(&mut self, now: UtcTime, after_sentence: bool, alerts: &mut AlertManager) {
        if after_sentence || self.integrity_checked.is_none_or(|t| now.seconds_since(t) >= INTEGRITY_CHECK_EVERY_S) {
            // nothing at all came for longer than a sensor may be silent: a gap in the input (a
            // logger paused, recordings joined), not failed sensors; each gets its time again
            if self.integrity_checked.is_some_and(|t| now.seconds_since(t) > FIX_TIMEOUT_S) {
                self.heading_heard = self.heading_heard.map(|_| now);
                self.log_heard = self.log_heard.map(|(_, v)| (now, v));
            }
            self.integrity_checked = Some(now);
            self.gnss.tick(now);
            if self.log_heard.is_some_and(|(t, _)| now.seconds_since(t) > FIX_TIMEOUT_S) {
                self.gnss.log_silent();
                self.own.water_speed_kn = None;
            }
            if self.heading_heard.is_some_and(|t| now.seconds_since(t) > FIX_TIMEOUT_S) {
                self.gnss.heading_lost();
                self.own.heading_deg = None;
            }
            self.own.gnss = self.gnss.flags();
            let current = self.gnss.current();
            self.own.set_deg = current.map(|c| c.bearing_deg());
            self.own.drift_kn = current.map(|c| c.norm_m() / KN_MS);
            self.own.log_scale_error = self.gnss.log_scale_error();
            self.raise_sensor_alerts(alerts, now);
            self.gnss.raise_alerts(self.own.hdop, self.own.satellites, alerts, now);
        }
    }

    /// A heading or a speed log heard before and silent for longer than a fix may be is a
    /// failed sensor, alerted (a warning for the heading: the radar loses its stabilisation and
    /// true vectors; a caution for the log: only dead reckoning's certainty suffers). A boat
    /// with no log at all is not alerted.
    fn raise_sensor_alerts(&self, alerts: &mut AlertManager, now: UtcTime) {
        use crate::core::alerts::{AlertKey, Category, Priority, SensorAlert};
        let silent_s = |heard: Option<UtcTime>| heard.map(|t| now.seconds_since(t)).filter(|s| *s > FIX_TIMEOUT_S);
        let sensors = [
            (SensorAlert::Heading, Priority::Warning, silent_s(self.heading_heard), "Heading lost"),
            (SensorAlert::Log, Priority::Caution, silent_s(self.log_heard.map(|(t, _)| t)), "Speed log lost"),
        ];
        for (sensor, priority, silent, what) in sensors {
            let text = format!("{what}: nothing heard for over {FIX_TIMEOUT_S:.0} s");
            alerts.condition(AlertKey::Sensor(sensor), priority, Category::B, &text, silent.is_some(), now);
        }
    }

    /// Dead-reckons to `now` when the last trusted fix is too old or GNSS is not trusted.
    pub fn dead_reckon(&mut self, now: UtcTime) {
        let Some(fix_t) = self.own.last_fix else { return };
        let age = now.seconds_since(fix_t);
        self.own.dr_sigma_m = None;
        if age <= FIX_TIMEOUT_S && self.gnss.flags().trusted() {
            return;
        }
        // a log silent for longer than a fix may be is failed: its speed is shown no more
        let log_silent_s = self.log_heard.map_or(0.0, |(t, _)| now.seconds_since(t));
        if log_silent_s > FIX_TIMEOUT_S {
            self.own.water_speed_kn = None;
        }
        // dead reckoning from the last trusted fix (GNSS, or a confirmed radar fix)
        let log_lost_m = if log_silent_s > FIX_TIMEOUT_S {
            LOG_LOST_SIGMA_KN * KN_MS * log_silent_s.min(age)
        } else {
            0.0
        };
        // its uncertainty changes slowly: worked out again every tenth of a second, not on every
        // radar spoke
        let sigma = match self.dr_sigma {
            Some((t, f, s)) if f == fix_t && now.seconds_since(t).abs() < INTEGRITY_CHECK_EVERY_S => s,
            _ => {
                let s = self.gnss.dr_sigma_m(age, fix_t) + log_lost_m;
                self.dr_sigma = Some((now, fix_t, s));
                s
            }
        };
        self.own.dr_sigma_m = Some(sigma);
        let v = self.dr_velocity();
        let offset = self.dr_offset_at(now, v);
        self.own.position = self.last_fix_position.zip(offset).map(|(p0, o)| LocalPlane::new(p0).to_latlon(o));
        self.dr_track = offset.map(|o| (now, o));
        if self.gnss.current().is_some() && self.own.heading_deg.is_some() && self.log_heard.is_some() {
            // the estimated course and speed over ground are those of the dead reckoning
            self.own.cog_deg = Some(v.bearing_deg());
            self.own.sog_kn = Some(v.norm_m() / KN_MS);
        }
        self.own.source = if self.last_fix_from_radar {
            PositionSource::RadarFix
        } else {
            PositionSource::DeadReckoning
        };
    }

    /// The navigator confirmed a radar fix: own ship was at `position` at `captured_at`; it is
    /// moved on for the time the matching took (gyro/log and current when known) and becomes the
    /// last trusted fix (Ph2-D ②).
    pub fn confirm_radar_fix(&mut self, position: LatLon, captured_at: UtcTime, now: UtcTime) {
        let moved = LocalPlane::new(position).to_latlon(self.dr_velocity() * now.seconds_since(captured_at).max(0.0));
        self.own.position = Some(moved);
        self.own.last_fix = Some(now);
        self.last_fix_position = Some(moved);
        self.dr_track = None;
        self.own.source = PositionSource::RadarFix;
        self.last_fix_from_radar = true;
    }

    /// Own ship's velocity for dead reckoning: the gyro heading and the log's speed through the
    /// water (its scale error taken out) plus the current GNSS and the water track agreed on
    /// before GNSS was lost; without gyro, log or a current estimate, the last course and speed
    /// over ground.
    fn dr_velocity(&self) -> EastNorth {
        // the learned current is held while dead reckoning (`CurrentFilter::forecast` says why)
        match (self.own.heading_deg, self.log_heard.map(|l| l.1), self.gnss.current()) {
            (Some(h), Some(stw), Some(current)) => {
                let scale = 1.0 + self.gnss.log_scale_error().unwrap_or(0.0);
                EastNorth::from_polar(stw * KN_MS, h) * scale + current
            }
            _ => EastNorth::from_polar(self.own.sog_kn.unwrap_or(0.0) * KN_MS, self.own.cog_deg.unwrap_or(0.0)),
        }
    }

    /// The dead-reckoned position at `t`: from the last trusted fix, integrated step by step so
    /// that the gyro's turns are followed.
    fn dead_reckoned(&self, t: UtcTime) -> Option<LatLon> {
        let p0 = self.last_fix_position?;
        Some(LocalPlane::new(p0).to_latlon(self.dr_offset_at(t, self.dr_velocity())?))
    }

    /// How far dead reckoning at velocity `v` has carried own ship from the last trusted fix by `t`.
    fn dr_offset_at(&self, t: UtcTime, v: EastNorth) -> Option<EastNorth> {
        let fix_t = self.own.last_fix?;
        let (since, offset) = self.dr_track.filter(|(s, _)| *s >= fix_t).unwrap_or((fix_t, EastNorth::default()));
        Some(offset + v * t.seconds_since(since).max(0.0))
    }
}
