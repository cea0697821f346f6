//! GPX routes (`<rte>` of `<rtept>`), as OpenCPN, chart plotters and planning sites export them.
//!
//! A GPX route has positions and names only: no cross-track limits, speeds or schedule. Each leg
//! takes the default safe width ([`super::DEFAULT_XTD_NM`] a side, as for an RTZ leg without
//! XTDs) and is sailed as a rhumb line. A file may hold several `<rte>`: `route check` checks each,
//! the monitor sails the first ([`read_routes`], [`read_route`]). Elements are matched by local
//! name, so OpenCPN's and Garmin's `<extensions>` pass; Garmin's route-point shape points
//! (`gpxx:rpt`, the way an auto-guided route takes round the land) are kept as waypoints
//! after their point, named after it (`Harbour.1`, `Harbour.2`, …). A route that cannot be used — no `<rte>`,
//! fewer than two points, a position that is not a number or out of range — is a
//! [`RouteError`] naming the file and the line.

use super::rtz::child;
use super::{Leg, Route, RouteError, Waypoint};
use crate::core::geo::LatLon;
use std::path::Path;

/// Parses GPX text, its first route; `file` names it in errors.
pub fn parse_gpx(xml: &str, file: &Path) -> Result<Route, RouteError> {
    parse_gpx_routes(xml, file)?.into_iter().next().ok_or_else(|| RouteError::Invalid {
        file: file.into(),
        line: 1,
        what: "no <rte> (a GPX route); tracks and waypoints alone are not a route".into(),
    })
}

/// Parses GPX text, every route in it (a planning site's export may hold several); `file`
/// names it in errors. At least one.
pub fn parse_gpx_routes(xml: &str, file: &Path) -> Result<Vec<Route>, RouteError> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| RouteError::Xml {
        file: file.into(),
        reason: e.to_string(),
    })?;
    let invalid = |n: roxmltree::Node, what: String| RouteError::Invalid {
        file: file.into(),
        line: doc.text_pos_at(n.range().start).row,
        what,
    };
    let root = doc.root_element();
    if root.tag_name().name() != "gpx" {
        return Err(invalid(root, format!("root element is <{}>, expected <gpx>", root.tag_name().name())));
    }
    let routes: Vec<roxmltree::Node> = root.children().filter(|c| c.is_element() && c.tag_name().name() == "rte").collect();
    if routes.is_empty() {
        return Err(invalid(root, "no <rte> (a GPX route); tracks and waypoints alone are not a route".into()));
    }
    routes.into_iter().map(|rte| gpx_route(rte, &invalid)).collect()
}

/// One `<rte>`.
fn gpx_route(rte: roxmltree::Node, invalid: &dyn Fn(roxmltree::Node, String) -> RouteError) -> Result<Route, RouteError> {
    let text_of = |n: roxmltree::Node, name: &str| child(n, name).and_then(|c| c.text()).map(|t| t.trim().to_string());
    let point = |p: roxmltree::Node| -> Result<LatLon, RouteError> {
        let coordinate = |attr: &str, limit: f64| -> Result<f64, RouteError> {
            let tag = p.tag_name().name();
            let v = p.attribute(attr).ok_or_else(|| invalid(p, format!("<{tag}> without {attr}")))?;
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && x.abs() <= limit)
                .ok_or_else(|| invalid(p, format!("{attr}=\"{v}\" is not a {attr} in degrees")))
        };
        Ok(LatLon::new(coordinate("lat", 90.0)?, coordinate("lon", 180.0)?))
    };
    let waypoint = |id: usize, name: String, position: LatLon| Waypoint {
        id: id as i64,
        name,
        position,
        radius_nm: None,
        leg: Leg::default(),
        eta: None,
        etd: None,
        eta_window_before_s: None,
        eta_window_after_s: None,
    };
    let mut waypoints = Vec::new();
    let mut rtepts = 0;
    for (i, p) in rte.children().filter(|c| c.is_element() && c.tag_name().name() == "rtept").enumerate() {
        rtepts += 1;
        let name = text_of(p, "name").filter(|n| !n.is_empty()).unwrap_or_else(|| format!("WP{}", i + 1));
        waypoints.push(waypoint(waypoints.len() + 1, name.clone(), point(p)?));
        // Garmin's route-point extension: the shape points of the way on to the next point (an
        // auto-guided route follows them round the land); the straight line between the
        // points may cross it
        let shape = p.descendants().filter(|d| d.is_element() && d.tag_name().name() == "rpt");
        for (k, r) in shape.enumerate() {
            waypoints.push(waypoint(waypoints.len() + 1, format!("{name}.{}", k + 1), point(r)?));
        }
    }
    if rtepts < 2 {
        return Err(invalid(rte, format!("a route needs at least two <rtept>, this one has {rtepts}")));
    }
    Ok(Route {
        name: text_of(rte, "name").unwrap_or_default(),
        rtz_version: String::new(),
        waypoints,
    })
}

/// Reads a route file, its first route: GPX when its extension is `.gpx`, else RTZ.
pub fn read_route(path: &Path) -> Result<Route, RouteError> {
    read_routes(path)?.into_iter().next().ok_or_else(|| RouteError::Invalid {
        file: path.into(),
        line: 1,
        what: "no route in the file".into(),
    })
}

/// Reads every route of a route file: a GPX file's each `<rte>`, an RTZ file's one.
pub fn read_routes(path: &Path) -> Result<Vec<Route>, RouteError> {
    let is_gpx = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("gpx"));
    if !is_gpx {
        return Ok(vec![super::read_rtz(path)?]);
    }
    let bytes = std::fs::read(path).map_err(|source| RouteError::Io { file: path.into(), source })?;
    parse_gpx_routes(&super::rtz::utf8(bytes, path)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::route::DEFAULT_XTD_NM;
    use proptest::prelude::*;

    fn data(name: &str) -> std::path::PathBuf {
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/routes").join(name)
    }

    /// The Chesapeake route in OpenCPN's export shape reads as the same waypoints as its RTZ,
    /// with the default safe width.
    #[test]
    fn an_opencpn_gpx_route_reads_as_the_rtz_of_the_same_route() {
        let gpx = read_route(&data("chesapeake_southbound_opencpn.gpx")).unwrap();
        let rtz = read_route(&std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/routes/chesapeake_southbound.rtz")).unwrap();
        assert_eq!(gpx.name, "Chesapeake Bay southbound");
        assert_eq!(gpx.waypoints.len(), rtz.waypoints.len());
        for (g, r) in gpx.waypoints.iter().zip(&rtz.waypoints) {
            assert_eq!((g.name.as_str(), g.position), (r.name.as_str(), r.position));
        }
        assert_eq!(gpx.leg_xtd_m(1), (DEFAULT_XTD_NM * 1852.0, DEFAULT_XTD_NM * 1852.0));
    }

    #[test]
    fn a_bad_gpx_route_is_named_by_file_and_line() {
        let f = Path::new("r.gpx");
        let err = |xml: &str| parse_gpx(xml, f).unwrap_err().to_string();
        let gpx = |body: &str| format!("<?xml version=\"1.0\"?>\n<gpx version=\"1.1\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n{body}\n</gpx>");
        assert!(err(&gpx("<wpt lat=\"1\" lon=\"2\"/>")).contains("r.gpx:2: no <rte>"));
        let one = err(&gpx("<rte>\n<rtept lat=\"38.9\" lon=\"-76.4\"/>\n</rte>"));
        assert!(one.contains("r.gpx:3: a route needs at least two <rtept>, this one has 1"), "{one}");
        let bad = err(&gpx("<rte>\n<rtept lat=\"38.9\" lon=\"-76.4\"/>\n<rtept lat=\"north\" lon=\"-76.4\"/>\n</rte>"));
        assert!(bad.contains("r.gpx:5: lat=\"north\" is not a lat in degrees"), "{bad}");
        assert!(err("<gpx><rte>").contains("not well-formed XML"));
        assert!(err("<route/>").contains("expected <gpx>"));
    }

    /// A planning site's export with two routes gives both, each with its own name and points;
    /// the monitor's reader takes the first.
    #[test]
    fn every_route_of_a_gpx_file_is_read() {
        let xml = "<gpx version=\"1.1\">\n<rte><name>out</name><rtept lat=\"38.9\" lon=\"-76.4\"/><rtept lat=\"38.8\" lon=\"-76.4\"/></rte>\n\
                   <rte><name>back</name><rtept lat=\"38.8\" lon=\"-76.4\"/><rtept lat=\"38.85\" lon=\"-76.45\"/><rtept lat=\"38.9\" lon=\"-76.4\"/></rte>\n</gpx>";
        let routes = parse_gpx_routes(xml, Path::new("two.gpx")).unwrap();
        let names: Vec<(&str, usize)> = routes.iter().map(|r| (r.name.as_str(), r.waypoints.len())).collect();
        assert_eq!(names, [("out", 2), ("back", 3)]);
        assert_eq!(parse_gpx(xml, Path::new("two.gpx")).unwrap().name, "out");
        // a bad second route is an error with its line, not silently dropped
        let bad = xml.replace("lat=\"38.85\"", "lat=\"x\"");
        let err = parse_gpx_routes(&bad, Path::new("two.gpx")).unwrap_err().to_string();
        assert!(err.contains("two.gpx:3: lat=\"x\""), "{err}");
    }

    /// A Garmin route with the shape points of its way round a point of land: they are
    /// sailed, in order, between the route's points. Before, the straight line between the two
    /// points was the route, across the land the shape points go round.
    #[test]
    fn garmin_shape_points_are_sailed_between_the_route_points() {
        let xml = "<gpx version=\"1.1\" xmlns:gpxx=\"http://www.garmin.com/xmlschemas/GpxExtensions/v3\">\n<rte><name>round</name>\n\
            <rtept lat=\"38.90\" lon=\"-76.40\"><name>Start</name><extensions><gpxx:RoutePointExtension>\n\
            <gpxx:rpt lat=\"38.88\" lon=\"-76.38\"/><gpxx:rpt lat=\"38.86\" lon=\"-76.38\"/>\n\
            </gpxx:RoutePointExtension></extensions></rtept>\n<rtept lat=\"38.84\" lon=\"-76.40\"><name>End</name></rtept>\n</rte></gpx>";
        let r = parse_gpx(xml, Path::new("g.gpx")).unwrap();
        let got: Vec<(i64, &str, f64)> = r.waypoints.iter().map(|w| (w.id, w.name.as_str(), w.position.lat_deg)).collect();
        assert_eq!(got, [(1, "Start", 38.90), (2, "Start.1", 38.88), (3, "Start.2", 38.86), (4, "End", 38.84)]);
        let bad = xml.replace("lat=\"38.86\"", "lat=\"south\"");
        let err = parse_gpx(&bad, Path::new("g.gpx")).unwrap_err().to_string();
        assert!(err.contains("g.gpx:4: lat=\"south\" is not a lat in degrees"), "{err}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        /// Damaged GPX never panics: it reads, or says why not.
        #[test]
        fn damaged_gpx_never_panics(cut in 0usize..1400, flips in proptest::collection::vec((0usize..1400, any::<u8>()), 0..6)) {
            let text = std::fs::read(data("chesapeake_southbound_opencpn.gpx")).unwrap();
            let mut bytes = text[..cut.min(text.len())].to_vec();
            for (at, b) in flips {
                if at < bytes.len() {
                    bytes[at] = b;
                }
            }
            let _ = parse_gpx(&String::from_utf8_lossy(&bytes), Path::new("d.gpx"));
        }
    }
}
