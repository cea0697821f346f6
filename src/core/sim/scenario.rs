//! Scenario files (TOML): what the trainer writes to set up a drill.
//!
//! A scenario names its route (RTZ) and its chart — a coastline (GeoJSON) or an ENC cell (S-57,
//! `enc`, whose land areas are then the land) — relative to the scenario file, and
//! describes own ship, the current, the GNSS receiver, the radar and the traffic. Traffic is
//! placed by **encounter**: "a ship from 090° relative, 12 kn, passing 0.4 NM from where own
//! ship will be at minute 12", which the loader turns into a start position using the route's
//! schedule — so a drill stays meaningful when the route changes. A plain `position` is
//! allowed too. Unknown keys are errors, so a misspelt key does not silently do nothing.

use super::instruments::{GyroSpec, LogSpec, WindSpec};
use super::scenario_defaults::*;
use super::tide::{StreamAtlas, TidalStream};
use crate::core::chart::{ChartError, CoastDistance, Coastline, LandMask};
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane, NM_M, wrap_360};
use crate::core::route::{Corridor, Route, RouteError, read_route};
use crate::core::sensors::UtcTime;
pub use crate::core::truth::{GnssFault, GnssFaultKind, SensorFault, SensorFaultKind};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ScenarioError {
    #[error("{file}: cannot read: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    #[error("{file}: {reason}")]
    Toml { file: PathBuf, reason: String },
    #[error("{file}: {what}")]
    Invalid { file: PathBuf, what: String },
    #[error(transparent)]
    Route(#[from] RouteError),
    #[error(transparent)]
    Chart(#[from] ChartError),
    #[error(transparent)]
    Enc(#[from] crate::core::enc::EncError),
}

/// Own ship.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OwnShipSpec {
    pub name: String,
    #[serde(default = "d_length")]
    pub length_m: f64,
    #[serde(default = "d_turn")]
    pub max_turn_rate_deg_s: f64,
    #[serde(default = "d_accel")]
    pub max_accel_ms2: f64,
    #[serde(default = "d_max_speed")]
    pub max_speed_kn: f64,
    /// Draught and the under-keel clearance wanted, metres: their sum is the safety contour the
    /// chart is shaded by and the anti-grounding checks against.
    #[serde(default = "d_draught")]
    pub draught_m: f64,
    #[serde(default = "d_ukc")]
    pub ukc_m: f64,
    /// Beam, metres: the width of the route check's swath (a sixth of the length if not given).
    #[serde(default, rename = "beam_m")]
    pub given_beam_m: Option<f64>,
    /// The autopilot keeps this far off the planned track, metres, positive to starboard
    /// (a ship that habitually keeps to one side of the fairway; the library's spread).
    #[serde(default)]
    pub track_offset_m: f64,
    /// Speed over the scheduled speed (1.0: on schedule; 0.9: 10 % slow).
    #[serde(default = "d_speed_factor")]
    pub speed_factor: f64,
    /// From this moment the autopilot holds a fixed ground track off the leg (a drifting ship).
    #[serde(default)]
    pub steering_fault: Option<SteeringFaultSpec>,
    /// Leeway speed per knot of wind on the beam (0.03: a 45 m ferry's windage; 0 for none).
    #[serde(default = "d_leeway")]
    pub leeway_coefficient: f64,
}

/// The tidal stream: an atlas of stations (`assets/tides/`), its rates × `scale`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TideSpec {
    pub atlas: PathBuf,
    #[serde(default = "d_one")]
    pub scale: f64,
    /// The eddies' rms as a fraction of the local rate (0: the atlas's smooth stream only).
    #[serde(default = "d_eddies")]
    pub eddy_fraction: f64,
}

/// A steering fault: from `at_min` the ship holds the leg's bearing plus `course_offset_deg` as
/// its ground track and no longer follows the route.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SteeringFaultSpec {
    pub at_min: f64,
    pub course_offset_deg: f64,
}

/// A steady current, on top of the tidal stream where there is one (a wind-driven drift, the
/// residual flow), or the only current of a drill without a tide.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct CurrentSpec {
    /// Direction the current flows towards, degrees true.
    pub set_deg: f64,
    pub drift_kn: f64,
}

/// GNSS receiver error model: first-order Gauss–Markov per axis plus white noise.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GnssSpec {
    #[serde(default = "d_sigma")]
    pub sigma_m: f64,
    #[serde(default = "d_tau")]
    pub correlation_s: f64,
    #[serde(default = "d_white")]
    pub white_m: f64,
    #[serde(default = "d_hdop")]
    pub hdop: f32,
    #[serde(default = "d_sats")]
    pub satellites: u32,
}
impl Default for GnssSpec {
    fn default() -> Self {
        Self {
            sigma_m: d_sigma(),
            correlation_s: d_tau(),
            white_m: d_white(),
            hdop: d_hdop(),
            satellites: d_sats(),
        }
    }
}

/// The radar and its video.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadarSpec {
    #[serde(default = "d_spokes")]
    pub spokes: u16,
    #[serde(default = "d_cells")]
    pub cells: usize,
    #[serde(default = "d_rpm")]
    pub rpm: f64,
    #[serde(default = "d_range")]
    pub range_nm: f64,
    /// Horizontal beam width (−3 dB), degrees.
    #[serde(default = "d_beam")]
    pub beam_width_deg: f64,
    /// Pulse length as range extent, metres (cτ/2).
    #[serde(default = "d_pulse")]
    pub pulse_length_m: f64,
    /// Sea clutter strength 0 … 1 (about sea state / 6).
    #[serde(default = "d_clutter")]
    pub sea_clutter: f64,
    /// Direction the wind (and so the sea) comes from, degrees true.
    #[serde(default = "d_wind")]
    pub wind_from_deg: f64,
    /// Mean receiver noise, echo units (0 … 255).
    #[serde(default = "d_noise")]
    pub noise_level: f64,
}
impl Default for RadarSpec {
    fn default() -> Self {
        Self {
            spokes: d_spokes(),
            cells: d_cells(),
            rpm: d_rpm(),
            range_nm: d_range(),
            beam_width_deg: d_beam(),
            pulse_length_m: d_pulse(),
            sea_clutter: d_clutter(),
            wind_from_deg: d_wind(),
            noise_level: d_noise(),
        }
    }
}

/// Where a target passes own ship.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EncounterSpec {
    /// Minutes after the start when the target passes own ship's predicted position.
    pub at_min: f64,
    /// Relative bearing it comes from, degrees (0 ahead, 90 starboard, 180 astern).
    pub from_rel_deg: f64,
    /// Passing distance from own ship's predicted position, NM; positive passes ahead/starboard.
    pub pass_nm: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PositionSpec {
    pub lat: f64,
    pub lon: f64,
    pub course_deg: f64,
}

/// A change of course and/or speed at a time.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ManoeuvreSpec {
    pub at_min: f64,
    pub course_deg: Option<f64>,
    pub speed_kn: Option<f64>,
}

/// One traffic ship.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    pub name: String,
    pub length_m: f64,
    #[serde(default)]
    pub beam_m: Option<f64>,
    pub speed_kn: f64,
    pub encounter: Option<EncounterSpec>,
    pub position: Option<PositionSpec>,
    #[serde(default = "d_target_turn")]
    pub turn_rate_deg_s: f64,
    /// Minutes after the start when the ship comes onto the scene (default 0).
    #[serde(default)]
    pub appear_min: f64,
    /// Minutes after the start when it leaves (default: never).
    pub disappear_min: Option<f64>,
    #[serde(default, rename = "manoeuvre")]
    pub manoeuvres: Vec<ManoeuvreSpec>,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    route: PathBuf,
    coastline: Option<PathBuf>,
    /// An S-57 cell: drawn, and its land (LNDARE) is the drill's land instead of `coastline`;
    /// its piers, breakwaters and bridges echo as land too.
    enc: Option<PathBuf>,
    #[serde(default)]
    seed: u64,
    start_utc: Option<String>,
    own_ship: OwnShipSpec,
    #[serde(default)]
    current: CurrentSpec,
    tide: Option<TideSpec>,
    wind: Option<WindSpec>,
    #[serde(default)]
    gyro: GyroSpec,
    #[serde(default)]
    log: LogSpec,
    #[serde(default)]
    gnss: GnssSpec,
    #[serde(default)]
    radar: RadarSpec,
    #[serde(default, rename = "target")]
    targets: Vec<TargetSpec>,
    #[serde(default, rename = "gnss_fault")]
    gnss_faults: Vec<GnssFault>,
    #[serde(default, rename = "sensor_fault")]
    sensor_faults: Vec<SensorFault>,
}

/// A target resolved to a start state.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetStart {
    pub spec: TargetSpec,
    pub position: EastNorth,
    pub course_deg: f64,
}

/// A loaded, checked scenario with everything it refers to.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    pub file: PathBuf,
    pub seed: u64,
    pub start: UtcTime,
    pub route: Arc<Route>,
    pub coastline: Arc<Coastline>,
    /// The ENC cell the scenario is on, when it names one.
    pub enc: Option<Arc<crate::core::enc::Cell>>,
    /// The chart's buoys and beacons in `plane`: small strong echoes that never move.
    pub marks: Vec<EastNorth>,
    pub plane: LocalPlane,
    /// The land areas: own ship's on-land check, the monitor's distance to land.
    pub land: Arc<LandMask>,
    /// What echoes as land: the land areas with the piers, breakwaters and bridges of an ENC
    /// (the radar video and the tracker's land-like echoes; a ship passes under a bridge).
    pub echoing_land: Arc<LandMask>,
    /// Distance to land (the look-ahead horizon depends on it).
    pub coast_distance: Arc<CoastDistance>,
    pub corridor: Arc<Corridor>,
    pub own_ship: OwnShipSpec,
    pub current: CurrentSpec,
    /// The tidal stream (`None`: only the steady current).
    pub tide: Option<Arc<TidalStream>>,
    pub tide_atlas: Option<Arc<StreamAtlas>>,
    /// The eddies' rms as a fraction of the tidal rate; the simulator seeds them with the drill.
    pub eddy_fraction: f64,
    /// The wind (leeway); without a `[wind]`, 12 kn from the radar's sea direction.
    pub wind: WindSpec,
    pub gyro: GyroSpec,
    pub log: LogSpec,
    pub gnss: GnssSpec,
    pub radar: RadarSpec,
    pub targets: Vec<TargetStart>,
    /// GNSS faults of the drill.
    pub gnss_faults: Vec<GnssFault>,
    /// The other sensors' and the sea's faults of the drill.
    pub sensor_faults: Vec<SensorFault>,
    /// Scheduled speed on each leg (index = end waypoint), m/s.
    pub leg_speed_ms: Vec<f64>,
}

/// Land raster resolution used by the simulator, metres.
pub const LAND_CELL_M: f64 = 20.0;

impl Scenario {
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io { file: path.into(), source })?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let f: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Toml {
            file: path.into(),
            reason: one_line(&e.to_string()),
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let route = read_route(&dir.join(&f.route))?;
        let enc = match &f.enc {
            Some(cell) => Some(crate::core::enc::cache::open(&dir.join(cell))?),
            None => None,
        };
        let coastline = match (&enc, &f.coastline) {
            (Some(cell), _) => cell.land_coastline(),
            (None, Some(geojson)) => Coastline::read_geojson(&dir.join(geojson))?,
            (None, None) => return Err(invalid(path, "no chart: expected `coastline` (GeoJSON) or `enc` (an S-57 cell)".into())),
        };
        let start = start_time(&f, &route, path)?;
        check_settings(&f, path)?;
        let plane = plane_around(&route);
        let land = LandMask::new(&coastline, &plane, LAND_CELL_M);
        let coast_distance = CoastDistance::new(&land, plane, 100.0);
        let mut echoing_land = land.clone();
        if let Some(cell) = &enc {
            echoing_land.add_lines(&super::enc_land::structures(cell, &plane));
        }
        let corridor = Corridor::new(&route, &plane);
        let leg_speed_ms = scheduled_leg_speeds_ms(&route, &plane, f.own_ship.max_speed_kn * KN_MS);
        let tide_atlas = match &f.tide {
            Some(t) => Some(Arc::new(
                StreamAtlas::read(&dir.join(&t.atlas)).map_err(|what| invalid(path, format!("tide.atlas: {what}")))?,
            )),
            None => None,
        };
        let tide = tide_atlas
            .as_ref()
            .zip(f.tide.as_ref())
            .map(|(a, t)| Arc::new(TidalStream::new(a, &plane, t.scale)));
        let eddy_fraction = f.tide.as_ref().map_or(0.0, |t| t.eddy_fraction);
        let wind = f.wind.clone().unwrap_or(WindSpec {
            from_deg: f.radar.wind_from_deg,
            ..WindSpec::default()
        });
        let mut sc = Scenario {
            name: f.name,
            file: path.into(),
            seed: f.seed,
            start,
            route: Arc::new(route),
            coastline: Arc::new(coastline),
            marks: enc.as_deref().map_or_else(Vec::new, |c| super::enc_land::aids_to_navigation(c, &plane)),
            enc,
            plane,
            land: Arc::new(land),
            echoing_land: Arc::new(echoing_land),
            coast_distance: Arc::new(coast_distance),
            corridor: Arc::new(corridor),
            own_ship: f.own_ship,
            current: f.current,
            tide,
            tide_atlas,
            eddy_fraction,
            wind,
            gyro: f.gyro,
            log: f.log,
            gnss: f.gnss,
            radar: f.radar,
            targets: Vec::new(),
            gnss_faults: f.gnss_faults.clone(),
            sensor_faults: f.sensor_faults.clone(),
            leg_speed_ms,
        };
        for (i, t) in f.targets.into_iter().enumerate() {
            let target = sc.target_start(i, t, path)?;
            sc.targets.push(target);
        }
        Ok(sc)
    }

    /// Places target `i` (from 0): where it starts and on what course. An encounter is placed
    /// from own ship's planned track, which is why the rest of the scenario is read first.
    fn target_start(&self, i: usize, t: TargetSpec, path: &Path) -> Result<TargetStart, ScenarioError> {
        let where_ = format!("target {} ('{}')", i + 1, t.name);
        check_range(path, &format!("{where_}.length_m"), t.length_m, 2.0, 500.0)?;
        check_range(path, &format!("{where_}.speed_kn"), t.speed_kn, 0.0, 60.0)?;
        let (position, course_deg) = match (&t.encounter, &t.position) {
            (Some(e), None) => {
                check_range(path, &format!("{where_}.encounter.at_min"), e.at_min, 0.0, 24.0 * 60.0)?;
                let (own, own_course) = self.planned_position(e.at_min * 60.0);
                let course = wrap_360(own_course + e.from_rel_deg + 180.0);
                let v = EastNorth::from_polar(t.speed_kn * KN_MS, course);
                // passing side: to the right of the target's track
                let side = EastNorth::from_polar(e.pass_nm * NM_M, course + 90.0);
                (own + side - v * (e.at_min * 60.0), course)
            }
            (None, Some(p)) => {
                let ll = LatLon::new(p.lat, p.lon);
                if !ll.is_valid() {
                    return Err(invalid(path, format!("{where_}.position lat {} lon {} is out of range", p.lat, p.lon)));
                }
                (self.plane.to_local(ll), p.course_deg)
            }
            _ => {
                return Err(invalid(path, format!("{where_}: give exactly one of [encounter] or [position]")));
            }
        };
        Ok(TargetStart { spec: t, position, course_deg })
    }

    /// Where own ship is planned to be `t_s` seconds after the start, and its course there:
    /// along the legs at the scheduled speeds.
    pub fn planned_position(&self, t_s: f64) -> (EastNorth, f64) {
        let pts: Vec<EastNorth> = self.route.waypoints.iter().map(|w| self.plane.to_local(w.position)).collect();
        let mut left = t_s.max(0.0);
        for i in 1..pts.len() {
            let d = pts[i] - pts[i - 1];
            let leg_t = d.norm_m() / self.leg_speed_ms[i];
            if left <= leg_t || i == pts.len() - 1 {
                let f = (left / leg_t).min(1.0);
                return (pts[i - 1] + d * f, d.bearing_deg());
            }
            left -= leg_t;
        }
        (pts[0], 0.0)
    }
}

fn invalid(path: &Path, what: String) -> ScenarioError {
    ScenarioError::Invalid { file: path.into(), what }
}

/// `name = v` must be a finite number in `lo … hi`, so that a misprint is named instead of
/// running a drill that cannot happen.
fn check_range(path: &Path, name: &str, v: f64, lo: f64, hi: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(invalid(path, format!("{name} = {v} is out of range ({lo} … {hi})")))
    }
}

impl OwnShipSpec {
    /// The safety contour: draught and under-keel clearance, metres.
    pub fn safety_contour_m(&self) -> f64 {
        self.draught_m + self.ukc_m
    }

    /// The beam, metres: as given, or a sixth of the length.
    pub fn beam_m(&self) -> f64 {
        self.given_beam_m.unwrap_or(self.length_m / 6.0)
    }
}

/// The drill's start: `start_utc`, or else the ETD of the route's first waypoint.
fn start_time(f: &ScenarioFile, route: &Route, path: &Path) -> Result<UtcTime, ScenarioError> {
    match &f.start_utc {
        Some(s) => UtcTime::parse_iso(s).ok_or_else(|| invalid(path, format!("start_utc = \"{s}\" is not an ISO 8601 time"))),
        None => route.waypoints[0]
            .scheduled_time()
            .ok_or_else(|| invalid(path, "no start_utc and the route's first waypoint has no ETD".into())),
    }
}

/// The own ship, current, GNSS, radar and GNSS fault settings, each within its believable range.
fn check_settings(f: &ScenarioFile, path: &Path) -> Result<(), ScenarioError> {
    let check = |name: &str, v: f64, lo: f64, hi: f64| check_range(path, name, v, lo, hi);
    check("own_ship.length_m", f.own_ship.length_m, 2.0, 500.0)?;
    check("own_ship.max_turn_rate_deg_s", f.own_ship.max_turn_rate_deg_s, 0.01, 10.0)?;
    check("own_ship.max_accel_ms2", f.own_ship.max_accel_ms2, 0.001, 2.0)?;
    check("own_ship.max_speed_kn", f.own_ship.max_speed_kn, 1.0, 60.0)?;
    check("own_ship.track_offset_m", f.own_ship.track_offset_m, -5000.0, 5000.0)?;
    check("own_ship.speed_factor", f.own_ship.speed_factor, 0.2, 3.0)?;
    check("own_ship.draught_m", f.own_ship.draught_m, 0.1, 30.0)?;
    if let Some(beam) = f.own_ship.given_beam_m {
        check("own_ship.beam_m", beam, 1.0, 80.0)?;
    }
    check("own_ship.ukc_m", f.own_ship.ukc_m, 0.0, 20.0)?;
    if f.enc.is_some() && f.coastline.is_some() {
        return Err(invalid(
            path,
            "both `coastline` and `enc`: name one chart (an ENC's land areas are its coastline)".into(),
        ));
    }
    if let Some(fault) = &f.own_ship.steering_fault {
        check("own_ship.steering_fault.at_min", fault.at_min, 0.0, 24.0 * 60.0)?;
        check("own_ship.steering_fault.course_offset_deg", fault.course_offset_deg, -180.0, 180.0)?;
    }
    check("current.drift_kn", f.current.drift_kn, 0.0, 10.0)?;
    check("own_ship.leeway_coefficient", f.own_ship.leeway_coefficient, 0.0, 0.2)?;
    if let Some(t) = &f.tide {
        check("tide.scale", t.scale, 0.0, 5.0)?;
        check("tide.eddy_fraction", t.eddy_fraction, 0.0, 1.0)?;
    }
    if let Some(w) = &f.wind {
        check("wind.speed_kn", w.speed_kn, 0.0, 100.0)?;
        check("wind.from_deg", w.from_deg, -360.0, 360.0)?;
    }
    if let Some(what) = super::instruments::out_of_range(&f.gyro, &f.log) {
        return Err(invalid(path, what));
    }
    check("gnss.sigma_m", f.gnss.sigma_m, 0.0, 1000.0)?;
    check("gnss.correlation_s", f.gnss.correlation_s, 1.0, 1e5)?;
    check("radar.rpm", f.radar.rpm, 6.0, 120.0)?;
    check("radar.range_nm", f.radar.range_nm, 0.125, 96.0)?;
    check("radar.beam_width_deg", f.radar.beam_width_deg, 0.1, 30.0)?;
    check("radar.sea_clutter", f.radar.sea_clutter, 0.0, 1.0)?;
    if !(64..=8192).contains(&f.radar.spokes) || !(64..=4096).contains(&f.radar.cells) {
        return Err(invalid(
            path,
            format!(
                "radar.spokes = {} / radar.cells = {} out of range (64 … 8192 / 64 … 4096)",
                f.radar.spokes, f.radar.cells
            ),
        ));
    }
    for (i, g) in f.gnss_faults.iter().enumerate() {
        if let Some(why) = g.out_of_range() {
            return Err(invalid(path, format!("gnss_fault {}.{why}", i + 1)));
        }
    }
    for (i, g) in f.sensor_faults.iter().enumerate() {
        if let Some(why) = g.out_of_range() {
            return Err(invalid(path, format!("sensor_fault {}.{why}", i + 1)));
        }
    }
    Ok(())
}

/// The simulator's plane, centred on the middle of the route's waypoints: a plane's distances
/// are truest near its origin ([`LocalPlane`]), and the drill happens along the route.
fn plane_around(route: &Route) -> LocalPlane {
    let lats: Vec<f64> = route.waypoints.iter().map(|w| w.position.lat_deg).collect();
    let lons: Vec<f64> = route.waypoints.iter().map(|w| w.position.lon_deg).collect();
    let mid = |v: &[f64]| (v.iter().cloned().fold(f64::MAX, f64::min) + v.iter().cloned().fold(f64::MIN, f64::max)) / 2.0;
    LocalPlane::new(LatLon::new(mid(&lats), mid(&lons)))
}

/// Speed on each leg (index = end waypoint), m/s: what the ETAs need, or 0.8 × own ship's
/// `max_ms` where the leg has no schedule.
fn scheduled_leg_speeds_ms(route: &Route, plane: &LocalPlane, max_ms: f64) -> Vec<f64> {
    let mut leg_speed_ms = vec![0.0; route.waypoints.len()];
    for i in 1..route.waypoints.len() {
        let (a, b) = (&route.waypoints[i - 1], &route.waypoints[i]);
        let len = (plane.to_local(b.position) - plane.to_local(a.position)).norm_m();
        leg_speed_ms[i] = match (a.scheduled_time(), b.eta) {
            // not slower than 1.5 m/s for a far ETA, never faster than the ship (which may be
            // slower than that)
            (Some(ta), Some(tb)) if tb.seconds_since(ta) > 0.0 => (len / tb.seconds_since(ta)).max(1.5).min(max_ms),
            _ => max_ms * 0.8,
        };
    }
    leg_speed_ms
}

fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.chars().all(|c| c == '|' || c == '^' || c == ' '))
        .collect::<Vec<_>>()
        .join(" ")
}
