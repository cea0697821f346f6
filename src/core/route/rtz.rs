//! RTZ XML reading and writing.

use super::{Leg, LegGeometry, Route, Waypoint};
use crate::core::geo::LatLon;
use crate::core::sensors::UtcTime;
use std::collections::HashSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a route could not be read or used.
#[derive(Debug, Error)]
pub enum RouteError {
    #[error("{file}: cannot read: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    #[error("{file}: not a valid zip archive: {reason}")]
    Zip { file: PathBuf, reason: String },
    #[error("{file}: not well-formed XML: {reason}")]
    Xml { file: PathBuf, reason: String },
    #[error("{file}:{line}: {what}")]
    Invalid { file: PathBuf, line: u32, what: String },
}

/// Upper bound on a believable cross-track limit, nautical miles.
const MAX_XTD_NM: f64 = 50.0;

/// Reads an RTZ file (plain XML, or a zip archive holding one).
pub fn read_rtz(path: &Path) -> Result<Route, RouteError> {
    let bytes = std::fs::read(path).map_err(|source| RouteError::Io { file: path.into(), source })?;
    let xml = if bytes.starts_with(b"PK\x03\x04") {
        unzip_first_rtz(&bytes).map_err(|reason| RouteError::Zip { file: path.into(), reason })?
    } else {
        utf8(bytes, path)?
    };
    parse_rtz(&xml, path)
}

/// A route file's bytes as text, or why not.
pub(super) fn utf8(bytes: Vec<u8>, path: &Path) -> Result<String, RouteError> {
    String::from_utf8(bytes).map_err(|e| RouteError::Xml {
        file: path.into(),
        reason: format!("not UTF-8 at byte {}", e.utf8_error().valid_up_to()),
    })
}

fn unzip_first_rtz(bytes: &[u8]) -> Result<String, String> {
    let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| e.to_string())?;
    let name = (0..z.len())
        .filter_map(|i| z.name_for_index(i).map(str::to_string))
        .find(|n| n.to_ascii_lowercase().ends_with(".rtz"))
        .ok_or("the archive holds no .rtz file")?;
    let mut s = String::new();
    z.by_name(&name)
        .map_err(|e| e.to_string())?
        .read_to_string(&mut s)
        .map_err(|e| format!("{name}: {e}"))?;
    Ok(s)
}

/// ISO 8601 duration (`PT1M30S`, `P1DT2H`) to seconds.
pub fn parse_iso_duration_s(s: &str) -> Option<f64> {
    let s = s.trim();
    let (neg, s) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s),
    };
    let s = s.strip_prefix('P')?;
    let (mut total, mut in_time, mut num) = (0.0, false, String::new());
    for c in s.chars() {
        match c {
            'T' => in_time = true,
            '0'..='9' | '.' => num.push(c),
            _ => {
                let v: f64 = num.parse().ok()?;
                num.clear();
                total += v * match (c, in_time) {
                    ('D', false) => 86400.0,
                    ('W', false) => 7.0 * 86400.0,
                    ('H', true) => 3600.0,
                    ('M', true) => 60.0,
                    ('S', true) => 1.0,
                    _ => return None,
                };
            }
        }
    }
    if !num.is_empty() {
        return None;
    }
    Some(if neg { -total } else { total })
}

pub(super) fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == name)
}

/// Parses RTZ text; `file` names it in errors.
pub fn parse_rtz(xml: &str, file: &Path) -> Result<Route, RouteError> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| RouteError::Xml {
        file: file.into(),
        reason: e.to_string(),
    })?;
    let rtz = RtzDoc { doc: &doc, file };
    let root = doc.root_element();
    if root.tag_name().name() != "route" {
        return Err(rtz.invalid(root, format!("root element is <{}>, expected <route>", root.tag_name().name())));
    }
    let version = root.attribute("version").unwrap_or("").to_string();
    let name = child(root, "routeInfo").and_then(|ri| ri.attribute("routeName")).unwrap_or("").to_string();
    let wps_node = child(root, "waypoints").ok_or_else(|| rtz.invalid(root, "no <waypoints> element".into()))?;
    let mut waypoints = rtz.waypoints(wps_node)?;
    if let Some(schedules) = child(root, "schedules") {
        for e in chosen_schedule(schedules) {
            rtz.schedule_element(e, &mut waypoints)?;
        }
    }
    Ok(Route {
        name,
        rtz_version: version,
        waypoints,
    })
}

/// The leg and radius a waypoint takes when it gives none of its own (`<defaultWaypoint>`).
struct WaypointDefaults {
    leg: Leg,
    radius_nm: Option<f64>,
}

/// A parsed RTZ document with its file name, so that every error names the file and line.
struct RtzDoc<'a, 'i> {
    doc: &'a roxmltree::Document<'i>,
    file: &'a Path,
}

impl RtzDoc<'_, '_> {
    fn invalid(&self, n: roxmltree::Node, what: String) -> RouteError {
        RouteError::Invalid {
            file: self.file.into(),
            line: self.doc.text_pos_at(n.range().start).row,
            what,
        }
    }

    /// An optional numeric attribute: absent is `None`, present but not a finite number an error.
    fn num(&self, n: roxmltree::Node, attr: &str) -> Result<Option<f64>, RouteError> {
        match n.attribute(attr) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| self.invalid(n, format!("{attr}=\"{v}\" is not a number"))),
        }
    }

    /// A cross-track limit, or `default_nm` when the leg gives none.
    fn xtd_nm(&self, n: roxmltree::Node, attr: &str, default_nm: Option<f64>) -> Result<Option<f64>, RouteError> {
        match self.num(n, attr)? {
            Some(x) if !(0.0..=MAX_XTD_NM).contains(&x) => Err(self.invalid(n, format!("{attr}=\"{x}\" is out of range (0 … {MAX_XTD_NM} NM)"))),
            Some(x) => Ok(Some(x)),
            None => Ok(default_nm),
        }
    }

    /// A `<leg>`; what it leaves out comes from `base` (the default waypoint's leg).
    fn leg(&self, n: roxmltree::Node, base: &Leg) -> Result<Leg, RouteError> {
        Ok(Leg {
            starboard_xtd_nm: self.xtd_nm(n, "starboardXTD", base.starboard_xtd_nm)?,
            portside_xtd_nm: self.xtd_nm(n, "portsideXTD", base.portside_xtd_nm)?,
            geometry: match n.attribute("geometryType") {
                Some("Orthodrome") => LegGeometry::Orthodrome,
                Some("Loxodrome") => LegGeometry::Loxodrome,
                Some(other) => {
                    return Err(self.invalid(n, format!("geometryType=\"{other}\", expected Loxodrome or Orthodrome")));
                }
                None => base.geometry,
            },
            speed_min_kn: self.num(n, "speedMin")?.or(base.speed_min_kn),
            speed_max_kn: self.num(n, "speedMax")?.or(base.speed_max_kn),
        })
    }

    fn defaults(&self, wps_node: roxmltree::Node) -> Result<WaypointDefaults, RouteError> {
        let default_wp = child(wps_node, "defaultWaypoint");
        let leg = match default_wp.and_then(|d| child(d, "leg")) {
            Some(l) => self.leg(l, &Leg::default())?,
            None => Leg::default(),
        };
        let radius_nm = match default_wp {
            Some(d) => self.num(d, "radius")?,
            None => None,
        };
        Ok(WaypointDefaults { leg, radius_nm })
    }

    /// The `<waypoint>`s of `<waypoints>`, in file order; a route needs two.
    fn waypoints(&self, wps_node: roxmltree::Node) -> Result<Vec<Waypoint>, RouteError> {
        let defaults = self.defaults(wps_node)?;
        let mut waypoints = Vec::new();
        let mut ids = HashSet::new();
        for w in wps_node.children().filter(|c| c.is_element() && c.tag_name().name() == "waypoint") {
            waypoints.push(self.waypoint(w, &defaults, &mut ids)?);
        }
        if waypoints.len() < 2 {
            return Err(self.invalid(wps_node, format!("a route needs at least two waypoints, found {}", waypoints.len())));
        }
        Ok(waypoints)
    }

    /// One `<waypoint>`; `ids` holds the ids seen so far, for a duplicate to be named.
    fn waypoint(&self, w: roxmltree::Node, defaults: &WaypointDefaults, ids: &mut HashSet<i64>) -> Result<Waypoint, RouteError> {
        let id_s = w.attribute("id").ok_or_else(|| self.invalid(w, "waypoint without an id".into()))?;
        let id: i64 = id_s
            .trim()
            .parse()
            .map_err(|_| self.invalid(w, format!("waypoint id=\"{id_s}\" is not an integer")))?;
        if !ids.insert(id) {
            return Err(self.invalid(w, format!("duplicate waypoint id {id}")));
        }
        let pos = child(w, "position").ok_or_else(|| self.invalid(w, format!("waypoint {id} has no <position>")))?;
        let lat = self
            .num(pos, "lat")?
            .ok_or_else(|| self.invalid(pos, format!("waypoint {id}: position without lat")))?;
        let lon = self
            .num(pos, "lon")?
            .ok_or_else(|| self.invalid(pos, format!("waypoint {id}: position without lon")))?;
        if !(-90.0..=90.0).contains(&lat) || !(-180.0..=180.0).contains(&lon) {
            return Err(self.invalid(pos, format!("waypoint {id}: position lat={lat} lon={lon} is out of range")));
        }
        let leg = match child(w, "leg") {
            Some(l) => self.leg(l, &defaults.leg)?,
            None => defaults.leg.clone(),
        };
        Ok(Waypoint {
            id,
            name: w.attribute("name").unwrap_or("").to_string(),
            position: LatLon::new(lat, lon),
            radius_nm: self.num(w, "radius")?.or(defaults.radius_nm),
            leg,
            eta: None,
            etd: None,
            eta_window_before_s: None,
            eta_window_after_s: None,
        })
    }

    /// Puts one `<scheduleElement>`'s times on the waypoint it names.
    fn schedule_element(&self, e: roxmltree::Node, waypoints: &mut [Waypoint]) -> Result<(), RouteError> {
        let wid_s = e.attribute("waypointId").unwrap_or("");
        let wid: i64 = wid_s
            .trim()
            .parse()
            .map_err(|_| self.invalid(e, format!("scheduleElement waypointId=\"{wid_s}\" is not an integer")))?;
        let wp = waypoints
            .iter_mut()
            .find(|w| w.id == wid)
            .ok_or_else(|| self.invalid(e, format!("scheduleElement names waypoint {wid}, which the route does not have")))?;
        wp.eta = self.time(e, "eta")?;
        wp.etd = self.time(e, "etd")?;
        wp.eta_window_before_s = self.duration_s(e, "etaWindowBefore")?;
        wp.eta_window_after_s = self.duration_s(e, "etaWindowAfter")?;
        Ok(())
    }

    fn time(&self, e: roxmltree::Node, attr: &str) -> Result<Option<UtcTime>, RouteError> {
        match e.attribute(attr) {
            None => Ok(None),
            Some(v) => UtcTime::parse_iso(v)
                .map(Some)
                .ok_or_else(|| self.invalid(e, format!("{attr}=\"{v}\" is not an ISO 8601 time"))),
        }
    }

    fn duration_s(&self, e: roxmltree::Node, attr: &str) -> Result<Option<f64>, RouteError> {
        match e.attribute(attr) {
            None => Ok(None),
            Some(v) => parse_iso_duration_s(v)
                .map(Some)
                .ok_or_else(|| self.invalid(e, format!("{attr}=\"{v}\" is not an ISO 8601 duration"))),
        }
    }
}

/// The schedule elements to use: those of the first schedule with any ETA, calculated preferred
/// over manual.
fn chosen_schedule<'a, 'i>(schedules: roxmltree::Node<'a, 'i>) -> Vec<roxmltree::Node<'a, 'i>> {
    for s in schedules.children().filter(|c| c.is_element() && c.tag_name().name() == "schedule") {
        for part in ["calculated", "manual"] {
            if let Some(p) = child(s, part) {
                let elems: Vec<_> = p
                    .children()
                    .filter(|c| c.is_element() && matches!(c.tag_name().name(), "scheduleElement" | "sheduleElement"))
                    .collect();
                if elems.iter().any(|e| e.attribute("eta").is_some()) {
                    return elems;
                }
            }
        }
    }
    Vec::new()
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn fmt_duration(s: f64) -> String {
    format!("PT{}S", (s * 1000.0).round() / 1000.0)
}

/// Writes a route as RTZ 1.1 (namespace `http://www.cirm.org/RTZ/1/1`).
pub fn write_rtz(route: &Route) -> String {
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str("<route xmlns=\"http://www.cirm.org/RTZ/1/1\" version=\"1.1\">\n");
    x.push_str(&format!("  <routeInfo routeName=\"{}\"/>\n  <waypoints>\n", esc(&route.name)));
    for w in &route.waypoints {
        let radius = w.radius_nm.map(|r| format!(" radius=\"{r}\"")).unwrap_or_default();
        x.push_str(&format!("    <waypoint id=\"{}\" name=\"{}\"{radius}>\n", w.id, esc(&w.name)));
        x.push_str(&format!("      <position lat=\"{}\" lon=\"{}\"/>\n", w.position.lat_deg, w.position.lon_deg));
        let l = &w.leg;
        let mut attrs = String::new();
        for (k, v) in [
            ("starboardXTD", l.starboard_xtd_nm),
            ("portsideXTD", l.portside_xtd_nm),
            ("speedMin", l.speed_min_kn),
            ("speedMax", l.speed_max_kn),
        ] {
            if let Some(v) = v {
                attrs.push_str(&format!(" {k}=\"{v}\""));
            }
        }
        let geom = match l.geometry {
            LegGeometry::Loxodrome => "Loxodrome",
            LegGeometry::Orthodrome => "Orthodrome",
        };
        x.push_str(&format!("      <leg{attrs} geometryType=\"{geom}\"/>\n    </waypoint>\n"));
    }
    x.push_str("  </waypoints>\n");
    if route.waypoints.iter().any(|w| w.eta.is_some() || w.etd.is_some()) {
        x.push_str("  <schedules>\n    <schedule id=\"1\" name=\"Lookout\">\n      <calculated>\n");
        for w in &route.waypoints {
            let mut a = String::new();
            if let Some(t) = w.etd {
                a.push_str(&format!(" etd=\"{}\"", t.to_chrono().to_rfc3339_opts(chrono::SecondsFormat::Millis, true)));
            }
            if let Some(t) = w.eta {
                a.push_str(&format!(" eta=\"{}\"", t.to_chrono().to_rfc3339_opts(chrono::SecondsFormat::Millis, true)));
            }
            if let Some(s) = w.eta_window_before_s {
                a.push_str(&format!(" etaWindowBefore=\"{}\"", fmt_duration(s)));
            }
            if let Some(s) = w.eta_window_after_s {
                a.push_str(&format!(" etaWindowAfter=\"{}\"", fmt_duration(s)));
            }
            x.push_str(&format!("        <scheduleElement waypointId=\"{}\"{a}/>\n", w.id));
        }
        x.push_str("      </calculated>\n    </schedule>\n  </schedules>\n");
    }
    x.push_str("</route>\n");
    x
}
