//! What really happened on a simulated voyage: the ground truth of own ship and traffic, and the
//! GNSS faults a trainer set.
//!
//! These are plain data shared by three layers that must not know each other: the simulator
//! makes them, the voyage store keeps them, the debrief compares the engine's belief with them.
//! Nothing here computes anything beyond unit conversions.
//!
//! A [`GnssFault`] is a tagged type, not a string: a scenario file or an instructor command with
//! a misspelt kind, or a setting the kind does not have, is refused with a message naming it,
//! instead of being recorded for the debrief and silently ignored by the simulator.

use crate::core::geo::{EastNorth, KN_MS, LatLon};
use crate::core::sensors::UtcTime;
use serde::{Deserialize, Serialize};

/// True state of own ship.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnShipTruth {
    pub position: EastNorth,
    pub heading_deg: f64,
    pub rate_of_turn_deg_s: f64,
    /// Speed through the water, m/s.
    pub speed_ms: f64,
    /// Velocity over ground, m/s east/north.
    pub velocity: EastNorth,
}

impl OwnShipTruth {
    pub fn sog_kn(&self) -> f64 {
        self.velocity.norm_m() / KN_MS
    }
    pub fn cog_deg(&self) -> f64 {
        self.velocity.bearing_deg()
    }
}

/// True state of a traffic ship.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetTruth {
    pub id: u32,
    pub name: String,
    pub position: EastNorth,
    pub course_deg: f64,
    pub speed_kn: f64,
    pub length_m: f64,
}

/// Everything true at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthSample {
    pub time: UtcTime,
    pub own: OwnShipTruth,
    pub own_latlon: LatLon,
    pub targets: Vec<(TargetTruth, LatLon)>,
}

/// What a GNSS fault does to the receiver's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GnssFaultKind {
    /// A jammer's power rises: C/N0 falls on every satellite, then the receiver has no fix.
    Jamming,
    /// The position moves by a fixed offset (spoofing such as the Black Sea 2017 incident).
    Jump { east_m: f64, north_m: f64 },
    /// The position walks off at `rate_kn` towards `towards_deg`, its velocity with it.
    Drift { rate_kn: f64, towards_deg: f64 },
    /// The position of `delay_s` ago is replayed.
    Meaconing { delay_s: f64 },
}

impl GnssFaultKind {
    /// The kind's name in scenario files and recordings.
    pub fn name(&self) -> &'static str {
        match self {
            GnssFaultKind::Jamming => "jamming",
            GnssFaultKind::Jump { .. } => "jump",
            GnssFaultKind::Drift { .. } => "drift",
            GnssFaultKind::Meaconing { .. } => "meaconing",
        }
    }
}

/// A GNSS fault the trainer sets (seed 000 Ph2 drills; hidden from the trainee's display), from
/// `at_min` after the start for `duration_min`.
///
/// Written and read flat, as scenario files and older recordings have it:
/// `kind = "drift"`, `at_min`, `duration_min`, and the kind's own settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GnssFaultFields", into = "GnssFaultFields")]
pub struct GnssFault {
    pub at_min: f64,
    pub duration_min: f64,
    pub kind: GnssFaultKind,
}

impl GnssFault {
    pub fn new(kind: GnssFaultKind, at_min: f64, duration_min: f64) -> Self {
        GnssFault { at_min, duration_min, kind }
    }
    pub fn jamming(at_min: f64, duration_min: f64) -> Self {
        Self::new(GnssFaultKind::Jamming, at_min, duration_min)
    }
    pub fn jump(at_min: f64, duration_min: f64, east_m: f64, north_m: f64) -> Self {
        Self::new(GnssFaultKind::Jump { east_m, north_m }, at_min, duration_min)
    }
    pub fn drift(at_min: f64, duration_min: f64, rate_kn: f64, towards_deg: f64) -> Self {
        Self::new(GnssFaultKind::Drift { rate_kn, towards_deg }, at_min, duration_min)
    }
    pub fn meaconing(at_min: f64, duration_min: f64, delay_s: f64) -> Self {
        Self::new(GnssFaultKind::Meaconing { delay_s }, at_min, duration_min)
    }

    /// The fault's settings that are out of range, as `field = value …`, or `None`.
    pub fn out_of_range(&self) -> Option<String> {
        let check =
            |name: &str, v: f64, lo: f64, hi: f64| (!(v.is_finite() && (lo..=hi).contains(&v))).then(|| format!("{name} = {v} is out of range ({lo} … {hi})"));
        let day_min = 24.0 * 60.0;
        let own = match self.kind {
            GnssFaultKind::Jamming => None,
            GnssFaultKind::Jump { east_m, north_m } => check("east_m", east_m, -1e6, 1e6).or_else(|| check("north_m", north_m, -1e6, 1e6)),
            GnssFaultKind::Drift { rate_kn, towards_deg } => check("rate_kn", rate_kn, 0.0, 50.0).or_else(|| check("towards_deg", towards_deg, -360.0, 360.0)),
            GnssFaultKind::Meaconing { delay_s } => check("delay_s", delay_s, 0.0, 3600.0),
        };
        check("at_min", self.at_min, 0.0, day_min)
            .or_else(|| check("duration_min", self.duration_min, 0.0, day_min))
            .or(own)
    }
}

/// The names a fault's kind may have.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
enum GnssFaultName {
    Jamming,
    Jump,
    Drift,
    Meaconing,
}

/// A fault as written: flat, every setting optional.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GnssFaultFields {
    kind: GnssFaultName,
    at_min: f64,
    duration_min: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    east_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    north_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rate_kn: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    towards_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    delay_s: Option<f64>,
}

impl TryFrom<GnssFaultFields> for GnssFault {
    type Error = String;

    fn try_from(f: GnssFaultFields) -> Result<Self, String> {
        let name = match f.kind {
            GnssFaultName::Jamming => "jamming",
            GnssFaultName::Jump => "jump",
            GnssFaultName::Drift => "drift",
            GnssFaultName::Meaconing => "meaconing",
        };
        // Older recordings write every setting, zero where the kind has none: zero is no setting.
        let foreign = |field: &str, v: Option<f64>, own: &[&str]| match v {
            Some(x) if x != 0.0 && !own.contains(&field) => Err(format!("{field} is not a setting of a {name} fault")),
            _ => Ok(()),
        };
        let own: &[&str] = match f.kind {
            GnssFaultName::Jamming => &[],
            GnssFaultName::Jump => &["east_m", "north_m"],
            GnssFaultName::Drift => &["rate_kn", "towards_deg"],
            GnssFaultName::Meaconing => &["delay_s"],
        };
        foreign("east_m", f.east_m, own)?;
        foreign("north_m", f.north_m, own)?;
        foreign("rate_kn", f.rate_kn, own)?;
        foreign("towards_deg", f.towards_deg, own)?;
        foreign("delay_s", f.delay_s, own)?;
        let z = |v: Option<f64>| v.unwrap_or(0.0);
        let kind = match f.kind {
            GnssFaultName::Jamming => GnssFaultKind::Jamming,
            GnssFaultName::Jump => GnssFaultKind::Jump {
                east_m: z(f.east_m),
                north_m: z(f.north_m),
            },
            GnssFaultName::Drift => GnssFaultKind::Drift {
                rate_kn: z(f.rate_kn),
                towards_deg: z(f.towards_deg),
            },
            GnssFaultName::Meaconing => GnssFaultKind::Meaconing { delay_s: z(f.delay_s) },
        };
        Ok(GnssFault::new(kind, f.at_min, f.duration_min))
    }
}

impl From<GnssFault> for GnssFaultFields {
    fn from(g: GnssFault) -> Self {
        let mut f = GnssFaultFields {
            kind: GnssFaultName::Jamming,
            at_min: g.at_min,
            duration_min: g.duration_min,
            east_m: None,
            north_m: None,
            rate_kn: None,
            towards_deg: None,
            delay_s: None,
        };
        match g.kind {
            GnssFaultKind::Jamming => {}
            GnssFaultKind::Jump { east_m, north_m } => {
                f.kind = GnssFaultName::Jump;
                (f.east_m, f.north_m) = (Some(east_m), Some(north_m));
            }
            GnssFaultKind::Drift { rate_kn, towards_deg } => {
                f.kind = GnssFaultName::Drift;
                (f.rate_kn, f.towards_deg) = (Some(rate_kn), Some(towards_deg));
            }
            GnssFaultKind::Meaconing { delay_s } => {
                f.kind = GnssFaultName::Meaconing;
                f.delay_s = Some(delay_s);
            }
        }
        f
    }
}

/// A fault of the ship's other sensors or of the sea that a trainer sets on top of GNSS faults:
/// the log fails or reads low, the gyro drifts, the tidal stream runs stronger than predicted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SensorFaultKind {
    /// The speed log sends nothing.
    LogFailed,
    /// The speed log reads `percent` low.
    LogLow { percent: f64 },
    /// The gyro's error grows at this rate.
    GyroDrift { deg_per_min: f64 },
    /// The gyro sends nothing: no heading sentence, and the radar's spokes carry no heading
    /// (the picture goes head up).
    GyroFailed,
    /// The tidal stream runs at `factor` × the atlas's rate.
    StreamStronger { factor: f64 },
}

impl SensorFaultKind {
    /// The alert the fault must raise, by its key ([`FaultWindow::alarm`]): a failed sensor's.
    pub fn alarm(&self) -> Option<&'static str> {
        match self {
            SensorFaultKind::LogFailed => Some("sensor:log"),
            SensorFaultKind::GyroFailed => Some("sensor:heading"),
            _ => None,
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            SensorFaultKind::LogFailed => "log_failed",
            SensorFaultKind::LogLow { .. } => "log_low",
            SensorFaultKind::GyroDrift { .. } => "gyro_drift",
            SensorFaultKind::GyroFailed => "gyro_failed",
            SensorFaultKind::StreamStronger { .. } => "stream_stronger",
        }
    }
}

/// A sensor fault from `at_min` after the start for `duration_min`; written flat like
/// [`GnssFault`]: `kind = "log_low"`, `at_min`, `duration_min`, `percent`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "SensorFaultFields", into = "SensorFaultFields")]
pub struct SensorFault {
    pub at_min: f64,
    pub duration_min: f64,
    pub kind: SensorFaultKind,
}

impl SensorFault {
    pub fn new(kind: SensorFaultKind, at_min: f64, duration_min: f64) -> Self {
        SensorFault { at_min, duration_min, kind }
    }

    /// Active `elapsed_min` after the start.
    pub fn active(&self, elapsed_min: f64) -> bool {
        elapsed_min >= self.at_min && elapsed_min < self.at_min + self.duration_min
    }

    /// The fault's settings that are out of range, or `None`.
    pub fn out_of_range(&self) -> Option<String> {
        let check =
            |name: &str, v: f64, lo: f64, hi: f64| (!(v.is_finite() && (lo..=hi).contains(&v))).then(|| format!("{name} = {v} is out of range ({lo} … {hi})"));
        let own = match self.kind {
            SensorFaultKind::LogFailed | SensorFaultKind::GyroFailed => None,
            SensorFaultKind::LogLow { percent } => check("percent", percent, 0.0, 100.0),
            SensorFaultKind::GyroDrift { deg_per_min } => check("deg_per_min", deg_per_min, -10.0, 10.0),
            SensorFaultKind::StreamStronger { factor } => check("factor", factor, 0.0, 5.0),
        };
        check("at_min", self.at_min, 0.0, 1440.0)
            .or_else(|| check("duration_min", self.duration_min, 0.0, 1440.0))
            .or(own)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum SensorFaultName {
    LogFailed,
    LogLow,
    GyroDrift,
    GyroFailed,
    StreamStronger,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorFaultFields {
    kind: SensorFaultName,
    at_min: f64,
    duration_min: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    percent: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    deg_per_min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    factor: Option<f64>,
}

impl TryFrom<SensorFaultFields> for SensorFault {
    type Error = String;

    fn try_from(f: SensorFaultFields) -> Result<Self, String> {
        let (name, own): (&str, &[&str]) = match f.kind {
            SensorFaultName::LogFailed => ("log_failed", &[]),
            SensorFaultName::LogLow => ("log_low", &["percent"]),
            SensorFaultName::GyroDrift => ("gyro_drift", &["deg_per_min"]),
            SensorFaultName::GyroFailed => ("gyro_failed", &[]),
            SensorFaultName::StreamStronger => ("stream_stronger", &["factor"]),
        };
        let fields = [("percent", f.percent), ("deg_per_min", f.deg_per_min), ("factor", f.factor)];
        if let Some((field, _)) = fields.iter().find(|(field, v)| v.is_some() && !own.contains(field)) {
            return Err(format!("{field} is not a setting of a {name} fault"));
        }
        if let Some((field, _)) = fields.iter().find(|(field, v)| v.is_none() && own.contains(field)) {
            return Err(format!("a {name} fault needs {field}"));
        }
        let kind = match f.kind {
            SensorFaultName::LogFailed => SensorFaultKind::LogFailed,
            SensorFaultName::GyroFailed => SensorFaultKind::GyroFailed,
            SensorFaultName::LogLow => SensorFaultKind::LogLow {
                percent: f.percent.unwrap_or(0.0),
            },
            SensorFaultName::GyroDrift => SensorFaultKind::GyroDrift {
                deg_per_min: f.deg_per_min.unwrap_or(0.0),
            },
            SensorFaultName::StreamStronger => SensorFaultKind::StreamStronger {
                factor: f.factor.unwrap_or(1.0),
            },
        };
        Ok(SensorFault::new(kind, f.at_min, f.duration_min))
    }
}

impl From<SensorFault> for SensorFaultFields {
    fn from(s: SensorFault) -> Self {
        let mut f = SensorFaultFields {
            kind: SensorFaultName::LogFailed,
            at_min: s.at_min,
            duration_min: s.duration_min,
            percent: None,
            deg_per_min: None,
            factor: None,
        };
        match s.kind {
            SensorFaultKind::LogFailed => {}
            SensorFaultKind::GyroFailed => f.kind = SensorFaultName::GyroFailed,
            SensorFaultKind::LogLow { percent } => (f.kind, f.percent) = (SensorFaultName::LogLow, Some(percent)),
            SensorFaultKind::GyroDrift { deg_per_min } => (f.kind, f.deg_per_min) = (SensorFaultName::GyroDrift, Some(deg_per_min)),
            SensorFaultKind::StreamStronger { factor } => (f.kind, f.factor) = (SensorFaultName::StreamStronger, Some(factor)),
        }
        f
    }
}

/// Any fault a trainer injects: GNSS, or another sensor's or the sea's. Recorded as the fault's
/// own flat form (the kinds' names do not overlap).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DrillFault {
    Gnss(GnssFault),
    Sensor(SensorFault),
}

/// When a planned fault runs, named as the debrief and the timeline say it ("jamming",
/// "log low").
#[derive(Debug, Clone, PartialEq)]
pub struct FaultWindow {
    pub name: String,
    /// The alerts it must raise, by their key's start ("gnss", "sensor:heading"); `None` for a
    /// fault no alert can tell (a log reading low, a stronger stream).
    pub alarm: Option<&'static str>,
    pub start: UtcTime,
    pub end: UtcTime,
}

/// The windows of a drill's planned faults, GNSS first, for a drill that starts at `start`.
pub fn fault_windows(start: UtcTime, gnss: &[GnssFault], sensors: &[SensorFault]) -> Vec<FaultWindow> {
    let gnss = gnss.iter().map(|f| (f.kind.name().to_string(), Some("gnss"), f.at_min, f.duration_min));
    let sensors = sensors
        .iter()
        .map(|f| (f.kind.name().replace('_', " "), f.kind.alarm(), f.at_min, f.duration_min));
    gnss.chain(sensors)
        .map(|(name, alarm, at_min, duration_min)| {
            let from = start.plus_seconds(at_min * 60.0);
            FaultWindow {
                name,
                alarm,
                start: from,
                end: from.plus_seconds(duration_min * 60.0),
            }
        })
        .collect()
}

impl DrillFault {
    /// [`FaultWindow::alarm`] of this fault.
    pub fn alarm(&self) -> Option<&'static str> {
        match self {
            DrillFault::Gnss(_) => Some("gnss"),
            DrillFault::Sensor(s) => s.kind.alarm(),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            DrillFault::Gnss(g) => g.kind.name(),
            DrillFault::Sensor(s) => s.kind.name(),
        }
    }
    pub fn at_min(&self) -> f64 {
        match self {
            DrillFault::Gnss(g) => g.at_min,
            DrillFault::Sensor(s) => s.at_min,
        }
    }
    pub fn duration_min(&self) -> f64 {
        match self {
            DrillFault::Gnss(g) => g.duration_min,
            DrillFault::Sensor(s) => s.duration_min,
        }
    }
    /// Ends the fault at `now_min` if it would run longer.
    pub fn end_at(&mut self, now_min: f64) {
        let at = self.at_min();
        let d = match self {
            DrillFault::Gnss(g) => &mut g.duration_min,
            DrillFault::Sensor(s) => &mut s.duration_min,
        };
        *d = d.min((now_min - at).max(0.0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_faults_read_and_write_flat_and_name_what_is_wrong() {
        let f: DrillFault = serde_json::from_str(r#"{"kind":"log_low","at_min":1,"duration_min":5,"percent":10}"#).unwrap();
        assert_eq!(f, DrillFault::Sensor(SensorFault::new(SensorFaultKind::LogLow { percent: 10.0 }, 1.0, 5.0)));
        let back: DrillFault = serde_json::from_str(&serde_json::to_string(&f).unwrap()).unwrap();
        assert_eq!(back, f);
        let g: DrillFault = serde_json::from_str(r#"{"kind":"jamming","at_min":1,"duration_min":5}"#).unwrap();
        assert!(matches!(g, DrillFault::Gnss(_)));
        let e = toml::from_str::<SensorFault>("kind = \"log_low\"\nat_min = 1.0\nduration_min = 2.0\n").unwrap_err();
        assert!(e.to_string().contains("needs percent"), "{e}");
        let e = toml::from_str::<SensorFault>("kind = \"gyro_drift\"\nat_min = 1.0\nduration_min = 2.0\nfactor = 2.0\n").unwrap_err();
        assert!(e.to_string().contains("factor is not a setting of a gyro_drift fault"), "{e}");
    }

    #[test]
    fn faults_read_as_scenario_files_and_older_recordings_write_them() {
        let old = r#"{"kind":"drift","at_min":20.0,"duration_min":10.0,"east_m":0.0,"north_m":0.0,"rate_kn":0.2,"towards_deg":0.0,"delay_s":0.0}"#;
        let f: GnssFault = serde_json::from_str(old).unwrap();
        assert_eq!(f, GnssFault::drift(20.0, 10.0, 0.2, 0.0));
        let back: GnssFault = serde_json::from_str(&serde_json::to_string(&f).unwrap()).unwrap();
        assert_eq!(back, f);
        let toml_text = "kind = \"jump\"\nat_min = 1.0\nduration_min = 2.0\neast_m = 500.0\n";
        let j: GnssFault = toml::from_str(toml_text).unwrap();
        assert_eq!(j.kind, GnssFaultKind::Jump { east_m: 500.0, north_m: 0.0 });
    }

    #[test]
    fn a_misspelt_kind_or_a_foreign_setting_is_named() {
        let e = serde_json::from_str::<GnssFault>(r#"{"kind":"jaming","at_min":1,"duration_min":1}"#).unwrap_err();
        assert!(e.to_string().contains("jaming") && e.to_string().contains("jamming"), "{e}");
        let e = serde_json::from_str::<GnssFault>(r#"{"kind":"jamming","at_min":1,"duration_min":1,"rate_kn":0.5}"#).unwrap_err();
        assert!(e.to_string().contains("rate_kn is not a setting of a jamming fault"), "{e}");
        let e = serde_json::from_str::<GnssFault>(r#"{"kind":"jamming","at_min":1,"duration_min":1,"speed":0.5}"#).unwrap_err();
        assert!(e.to_string().contains("speed"), "{e}");
        assert!(GnssFault::meaconing(1.0, 1.0, -3.0).out_of_range().unwrap().contains("delay_s"));
        assert!(GnssFault::jamming(1.0, 1.0).out_of_range().is_none());
    }
}
