use super::*;
use crate::core::geo::{EastNorth, LatLon, LocalPlane};
use std::path::{Path, PathBuf};

fn samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/rtz")
}

#[test]
fn reads_rtz_1_1_with_defaults_and_schedule() {
    let r = read_rtz(&samples().join("RTZ1.1AllOptionalElementsAndAttributes.rtz")).unwrap();
    assert_eq!(r.rtz_version, "1.1");
    assert_eq!(r.waypoints.len(), 6);
    assert_eq!(r.waypoints[0].id, 11);
    // defaultWaypoint gives starboardXTD 0.2 / portsideXTD 0.1; waypoint 43 overrides with 1 / 1.1
    assert_eq!(r.waypoints[1].leg.starboard_xtd_nm, Some(0.2));
    assert_eq!(r.waypoints[2].leg.portside_xtd_nm, Some(1.1));
    assert_eq!(r.waypoints[1].leg.geometry, LegGeometry::Loxodrome);
    assert_eq!(r.waypoints[3].leg.geometry, LegGeometry::Orthodrome);
    // first schedule with ETAs, calculated part
    assert_eq!(r.waypoints[1].eta, UtcTime::parse_iso("2020-02-18T00:04:22Z"));
    assert_eq!(r.waypoints[0].etd, UtcTime::parse_iso("2020-02-18T00:00:00Z"));
    assert_eq!(r.waypoints[0].scheduled_time(), r.waypoints[0].etd);
}

#[test]
fn every_shared_sample_imports_or_fails_clearly() {
    for entry in std::fs::read_dir(samples()).unwrap() {
        let p = entry.unwrap().path();
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !matches!(ext, "rtz" | "rtzp") {
            continue;
        }
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        match read_rtz(&p) {
            Ok(r) => {
                assert!(!name.contains("Error"), "{name} should have failed");
                assert!(r.waypoints.len() >= 2, "{name}");
                // export -> import round-trips
                let again = parse_rtz(&write_rtz(&r), Path::new("roundtrip.rtz")).unwrap();
                assert_eq!(again.waypoints, r.waypoints, "{name}");
                assert_eq!(again.name, r.name);
            }
            Err(e) => {
                assert!(name.contains("Error"), "{name} failed: {e}");
                let msg = e.to_string();
                assert!(msg.contains(&name) && msg.contains("duplicate waypoint id 11"), "{msg}");
            }
        }
    }
}

#[test]
fn zip_container_is_opened() {
    let r = read_rtz(&samples().join("defaultwaypoint.rtzp")).unwrap();
    assert_eq!(r.name, "DefaultWaypoint");
    assert_eq!(r.waypoints.len(), 12);
}

#[test]
fn rtz_1_0_misspelt_schedule_element_is_read() {
    let xml = r#"<?xml version="1.0"?>
<route xmlns="http://www.cirm.org/RTZ/1/0" version="1.0"><routeInfo routeName="old"/>
<waypoints><waypoint id="1"><position lat="37.4" lon="126.5"/></waypoint>
<waypoint id="2"><position lat="37.3" lon="126.4"/><leg starboardXTD="0.3" portsideXTD="0.2"/></waypoint></waypoints>
<schedules><schedule id="1"><calculated><sheduleElement waypointId="1" etd="2026-06-01T08:00:00Z"/>
<sheduleElement waypointId="2" eta="2026-06-01T08:30:00Z" etaWindowBefore="PT5M" etaWindowAfter="PT1M30S"/></calculated></schedule></schedules></route>"#;
    let r = parse_rtz(xml, Path::new("old.rtz")).unwrap();
    assert_eq!(r.waypoints[1].eta, UtcTime::parse_iso("2026-06-01T08:30:00Z"));
    assert_eq!(r.waypoints[1].eta_window_before_s, Some(300.0));
    assert_eq!(r.waypoints[1].eta_window_after_s, Some(90.0));
}

fn bad(xml_waypoints: &str) -> String {
    let xml = format!(r#"<route xmlns="urn:vendor" version="1.2"><waypoints>{xml_waypoints}</waypoints></route>"#);
    parse_rtz(&xml, Path::new("bad.rtz")).unwrap_err().to_string()
}

#[test]
fn bad_routes_get_clear_errors() {
    let one = r#"<waypoint id="1"><position lat="37" lon="126"/></waypoint>"#;
    assert!(bad(one).contains("at least two waypoints, found 1"), "{}", bad(one));
    let nan = r#"<waypoint id="1"><position lat="NaN" lon="126"/></waypoint><waypoint id="2"><position lat="37" lon="126"/></waypoint>"#;
    assert!(bad(nan).contains("lat=\"NaN\" is not a number"), "{}", bad(nan));
    let far = r#"<waypoint id="1"><position lat="97" lon="126"/></waypoint><waypoint id="2"><position lat="37" lon="126"/></waypoint>"#;
    assert!(bad(far).contains("out of range"));
    let xtd =
        r#"<waypoint id="1"><position lat="37" lon="126"/></waypoint><waypoint id="2"><position lat="37.1" lon="126"/><leg starboardXTD="-1"/></waypoint>"#;
    let e = bad(xtd);
    assert!(e.starts_with("bad.rtz:1:") && e.contains("starboardXTD=\"-1\" is out of range"), "{e}");
    assert!(
        parse_rtz("<route><waypoints>", Path::new("t.rtz"))
            .unwrap_err()
            .to_string()
            .contains("not well-formed")
    );
    assert!(parse_rtz("<gpx/>", Path::new("t.rtz")).unwrap_err().to_string().contains("expected <route>"));
    assert!(read_rtz(Path::new("/nonexistent.rtz")).unwrap_err().to_string().contains("/nonexistent.rtz"));
}

#[test]
fn durations() {
    assert_eq!(parse_iso_duration_s("PT2H"), Some(7200.0));
    assert_eq!(parse_iso_duration_s("PT555M59S"), Some(555.0 * 60.0 + 59.0));
    assert_eq!(parse_iso_duration_s("P1DT1S"), Some(86401.0));
    assert_eq!(parse_iso_duration_s("2H"), None);
    assert_eq!(parse_iso_duration_s("PT5"), None);
}

#[test]
fn corridor_is_asymmetric_and_has_turn_circles() {
    let o = LatLon::new(37.0, 126.0);
    let plane = LocalPlane::new(o);
    let mk = |id, e: f64, n: f64, s: f64, p: f64| Waypoint {
        id,
        name: String::new(),
        position: plane.to_latlon(EastNorth::new(e, n)),
        radius_nm: None,
        leg: Leg {
            starboard_xtd_nm: Some(s),
            portside_xtd_nm: Some(p),
            ..Leg::default()
        },
        eta: None,
        etd: None,
        eta_window_before_s: None,
        eta_window_after_s: None,
    };
    // north 10 km, then east 10 km; starboard 0.2 NM, port 0.1 NM
    let r = Route {
        name: "t".into(),
        rtz_version: "1.1".into(),
        waypoints: vec![mk(1, 0.0, 0.0, 0.2, 0.1), mk(2, 0.0, 10_000.0, 0.2, 0.1), mk(3, 10_000.0, 10_000.0, 0.2, 0.1)],
    };
    let c = Corridor::new(&r, &plane);
    let nm = crate::core::geo::NM_M;
    assert!(c.contains(EastNorth::new(0.19 * nm, 5000.0)), "inside to starboard (east of a northbound leg)");
    assert!(!c.contains(EastNorth::new(-0.11 * nm, 5000.0)), "outside to port");
    assert!(c.contains(EastNorth::new(-0.09 * nm, 5000.0)));
    // outside corner of the turn (north-west of waypoint 2) is covered by the circle only
    assert!(c.contains(EastNorth::new(-0.1 * nm, 10_000.0 + 0.1 * nm)));
    assert!(!c.contains(EastNorth::new(-0.2 * nm, 10_000.0 + 0.2 * nm)));
    let off = c.nearest_leg(EastNorth::new(100.0, 5000.0)).unwrap();
    assert_eq!(off.leg, 1);
    assert!((off.xtd_m - 100.0).abs() < 1e-6);
}
