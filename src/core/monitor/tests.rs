use super::*;
use crate::core::alerts::AlertState;
use crate::core::route::{Leg, Waypoint};

fn plane() -> LocalPlane {
    LocalPlane::new(LatLon::new(37.0, 126.0))
}

/// A route due north: waypoints every 3 km, 0.1 NM each side, scheduled at 10 kn from `t0`,
/// with a 3 min / 5 min ETA window.
fn north_route(n: usize, t0: UtcTime) -> Route {
    let speed = 10.0 * KN_MS;
    Route {
        name: "north".into(),
        rtz_version: "1.1".into(),
        waypoints: (0..n)
            .map(|i| {
                let t = t0.plus_seconds(i as f64 * 3000.0 / speed);
                Waypoint {
                    id: i as i64 + 1,
                    name: format!("WP{}", i + 1),
                    position: plane().to_latlon(EastNorth::new(0.0, i as f64 * 3000.0)),
                    radius_nm: None,
                    leg: Leg {
                        starboard_xtd_nm: Some(0.1),
                        portside_xtd_nm: Some(0.1),
                        ..Leg::default()
                    },
                    eta: (i > 0).then_some(t),
                    etd: (i == 0).then_some(t),
                    eta_window_before_s: Some(180.0),
                    eta_window_after_s: Some(300.0),
                }
            })
            .collect(),
    }
}

fn t0() -> UtcTime {
    UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap()
}

fn fix_at(t_s: f64, east_m: f64, north_m: f64, cog: f64, sog: f64) -> Fix {
    Fix {
        time: t0().plus_seconds(t_s),
        position: plane().to_latlon(EastNorth::new(east_m, north_m)),
        cog_deg: cog,
        sog_kn: sog,
    }
}

fn monitor() -> Monitor {
    let mut m = Monitor::new(Arc::new(north_route(6, t0())), MonitorConfig::default());
    m.config.horizon_override_min = Some(15.0);
    m
}

#[test]
fn on_track_and_on_time_is_safe() {
    let mut m = monitor();
    let speed = 10.0 * KN_MS;
    let r = m.step(fix_at(4000.0 / speed, 5.0, 4000.0, 0.0, 10.0));
    assert_eq!(r.status, Status::Safe, "{r:?}");
    assert_eq!(r.messages, vec![Message::Safe]);
    assert!(r.in_safe_width && r.eta.ok == Some(true) && r.lookahead.ok);
    assert!(r.eta.schedule_offset_s.unwrap().abs() < 0.01);
    assert_eq!(r.nearest_waypoints[0], 1);
    assert!((r.route.unwrap().xtd_m - 5.0).abs() < 0.1);
}

#[test]
fn step_a_safe_width_is_asymmetric_and_checked_per_leg() {
    let mut route = north_route(4, t0());
    route.waypoints[2].leg.starboard_xtd_nm = Some(0.3);
    let mut m = Monitor::new(Arc::new(route), MonitorConfig::default());
    let speed = 10.0 * KN_MS;
    let t = 4500.0 / speed;
    // leg 2 (3 … 6 km north): 0.3 NM to starboard (east), 0.1 NM to port
    assert!(m.step(fix_at(t, 0.3 * NM_M - 10.0, 4500.0, 0.0, 10.0)).in_safe_width);
    let west = m.step(fix_at(t, -0.1 * NM_M - 10.0, 4500.0, 0.0, 10.0));
    assert!(!west.in_safe_width);
    assert_eq!(west.status, Status::Check);
    assert!(west.messages.contains(&Message::CheckRouteOrGps));
    assert!(west.route.unwrap().xtd_m < 0.0);
    // the way back: due east, to just inside the edge
    let g = west.guidance.unwrap();
    assert!(
        (g.to_corridor_deg - 90.0).abs() < 1.0 && (g.to_corridor_m - (10.0 + 0.05 * 0.1 * NM_M)).abs() < 1.0,
        "{g:?}"
    );
    assert_eq!(g.next_waypoint, 2);
    // leg 1 has only 0.1 NM to starboard
    assert!(!m.step(fix_at(1500.0 / speed, 0.2 * NM_M, 1500.0, 0.0, 10.0)).in_safe_width);
}

#[test]
fn step_a_eta_window_of_the_three_nearest_waypoints() {
    // near WP2 (3 km), the nearest are WP2, WP1 or WP3: window from ETD(WP1) − 3 min to
    // ETA(WP3) + 5 min
    let speed = 10.0 * KN_MS;
    let leg_s = 3000.0 / speed;
    let mut m = monitor();
    let r = m.step(fix_at(leg_s, 0.0, 3000.0, 0.0, 10.0));
    let (lo, hi) = r.eta.window.unwrap();
    assert!((lo.seconds_since(t0()) - (-180.0)).abs() < 0.01, "{}", lo.seconds_since(t0()));
    assert!((hi.seconds_since(t0()) - (2.0 * leg_s + 300.0)).abs() < 0.01);
    let mut m = monitor();
    let early = m.step(fix_at(-200.0, 0.0, 3000.0, 0.0, 10.0));
    assert_eq!(early.eta.ok, Some(false));
    assert!(matches!(early.messages[0], Message::CheckEta { late_s: Some(s) } if (s + leg_s + 200.0).abs() < 0.1));
    let mut m = monitor();
    let late = m.step(fix_at(2.0 * leg_s + 310.0, 0.0, 3000.0, 0.0, 10.0));
    assert_eq!(late.eta.ok, Some(false));
    assert!(late.message_text(Language::English).contains("min late"));
    assert!(late.message_text(Language::Korean).contains("늦음"));
    // a route without a schedule gives no ETA result, and no ETA alarm
    let mut route = north_route(4, t0());
    for w in &mut route.waypoints {
        w.eta = None;
        w.etd = None;
    }
    let r = Monitor::new(Arc::new(route), MonitorConfig::default()).step(fix_at(0.0, 0.0, 100.0, 0.0, 10.0));
    assert_eq!(r.eta.ok, None);
}

#[test]
fn step_c_predicts_when_a_steady_drift_leaves_the_corridor() {
    let mut m = monitor();
    let speed = 10.0 * KN_MS;
    // 50 m east of the track, steering 3° to starboard: the edge (185.2 m) is 135.2 m away
    // across, at 10 kn × sin 3° ⇒ 502 s, before the next waypoint (565 s ahead)
    let r = m.step(fix_at(100.0 / speed, 50.0, 100.0, 3.0, 10.0));
    let want = (0.1 * NM_M - 50.0) / (speed * 3f64.to_radians().sin());
    let got = r.lookahead.leaves_in_s.expect("predicted to leave");
    assert!((got - want).abs() < 2.0, "leaves in {got:.1} s, want {want:.1}");
    assert!(!r.lookahead.ok && r.in_safe_width);
    assert_eq!(r.status, Status::Check);
    // steering straight along the leg: nothing ahead
    let r = m.step(fix_at(100.0 / speed, 50.0, 100.0, 0.0, 10.0));
    assert!(r.lookahead.ok);
    // 2° would leave after the next waypoint, where the ship turns: not reported
    let r = m.step(fix_at(100.0 / speed, 50.0, 100.0, 2.0, 10.0));
    assert!(r.lookahead.ok, "{:?}", r.lookahead);
    // the check stops at the next waypoint: a 60° crossing that would leave only after the
    // next waypoint is not reported ahead of time
    let r = m.step(fix_at(2990.0 / speed, 0.0, 2990.0, 60.0, 10.0));
    assert!(r.lookahead.checked_s < 10.0, "{}", r.lookahead.checked_s);
}

#[test]
fn step_c_horizon_follows_the_sea_area() {
    let coast = crate::core::chart::Coastline::parse_geojson(
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[126.02,36.99],[126.03,36.99],[126.03,37.01],[126.02,37.01],[126.02,36.99]]]}}]}"#,
        std::path::Path::new("test.geojson"),
    )
    .unwrap();
    let mask = crate::core::chart::LandMask::new(&coast, &plane(), 20.0);
    let dist = Arc::new(CoastDistance::new(&mask, plane(), 100.0));
    // the island's west edge is ~1.78 km east of the route
    let d = dist.distance_m(plane().to_latlon(EastNorth::new(0.0, 1000.0)));
    assert!((d - 1780.0).abs() < 200.0, "{d}");
    let mut m = Monitor::new(Arc::new(north_route(6, t0())), MonitorConfig::default()).with_coast(dist);
    m.config.horizons.near_port_within_m = 2000.0;
    assert_eq!(m.step(fix_at(0.0, 0.0, 1000.0, 0.0, 10.0)).lookahead.area, SeaArea::NearPort);
    m.config.horizons.near_port_within_m = 1000.0;
    let r = m.step(fix_at(0.0, 0.0, 1000.0, 0.0, 10.0));
    assert_eq!((r.lookahead.area, r.lookahead.horizon_s), (SeaArea::Coastal, 900.0));
    m.config.horizons.coastal_within_m = 1000.0;
    assert_eq!(m.step(fix_at(0.0, 0.0, 1000.0, 0.0, 10.0)).lookahead.horizon_s, 1800.0);
}

#[test]
fn step_b_flags_a_ship_off_the_earlier_voyages() {
    // five earlier voyages 0, ±20, ±40 m east of the track, at 10 kn
    let speed = 10.0 * KN_MS;
    let mut lib = HistoryLibrary::default();
    for k in 0..5 {
        let off = [0.0, 20.0, -20.0, 40.0, -40.0][k];
        lib.push(
            &format!("v{k}"),
            (0..600).map(|s| (s as f64, plane().to_latlon(EastNorth::new(off, s as f64 * speed)))),
        );
    }
    for method in [HistoryMethod::Quadrilateral, HistoryMethod::RouteBand] {
        let mut m = Monitor::new(Arc::new(north_route(6, t0())), MonitorConfig::default()).with_history(lib.clone());
        m.config.history_method = method;
        m.set_departure(t0());
        let on = m.step(fix_at(300.0, 10.0, 300.0 * speed, 0.0, 10.0));
        assert!(on.history.as_ref().unwrap().in_area, "{method:?}: {on:?}");
        let off = m.step(fix_at(300.0, 150.0, 300.0 * speed, 0.0, 10.0));
        assert!(!off.history.as_ref().unwrap().in_area, "{method:?}");
        assert!(off.messages.contains(&Message::CheckHistory));
        // 150 m east is still inside the safe width: only Step B sees it
        assert!(off.in_safe_width);
    }
}

#[test]
fn step_d_alerts_follow_bridge_alert_management() {
    let mut m = monitor();
    let mut alerts = AlertManager::default();
    let speed = 10.0 * KN_MS;
    let mut t = 100.0;
    let step = |m: &mut Monitor, alerts: &mut AlertManager, t: f64, east: f64| {
        let r = m.step(fix_at(t, east, t * speed, 0.0, 10.0));
        m.raise_alerts(&r, alerts, Language::English);
        r
    };
    step(&mut m, &mut alerts, t, 0.0);
    assert!(alerts.active().is_empty());
    // off the safe width: a warning, unacknowledged, audible
    t += 1.0;
    step(&mut m, &mut alerts, t, 300.0);
    let a = alerts.get(ALERT_KEYS[0]).unwrap();
    assert_eq!((a.priority, a.state), (Priority::Warning, AlertState::ActiveUnacknowledged));
    assert!(a.text.contains("Check route or GPS position"));
    assert!(alerts.audible());
    // nobody acknowledges: repeated after 60 s, escalated to an alarm after two repetitions
    for _ in 0..125 {
        t += 1.0;
        step(&mut m, &mut alerts, t, 300.0);
    }
    let a = alerts.get(ALERT_KEYS[0]).unwrap();
    assert!(a.escalated && a.priority == Priority::Alarm, "{a:?}");
    alerts.acknowledge(ALERT_KEYS[0], true, t0().plus_seconds(t)).unwrap();
    // back inside: the acknowledged alert goes to normal once inside for the hold time
    t += 1.0;
    step(&mut m, &mut alerts, t, 0.0);
    assert!(alerts.get(ALERT_KEYS[0]).is_some(), "held while the condition may return");
    for _ in 0..alerts.timing.clear_hold_s as usize {
        t += 1.0;
        step(&mut m, &mut alerts, t, 0.0);
    }
    assert!(alerts.get(ALERT_KEYS[0]).is_none());
    assert!(alerts.closed.iter().any(|a| a.key == ALERT_KEYS[0]));
}

#[test]
fn lookahead_alert_waits_for_persistence_and_restart_resets_it() {
    let mut m = monitor();
    let mut alerts = AlertManager::default();
    let speed = 10.0 * KN_MS;
    for s in 0..25 {
        let t = 100.0 + s as f64;
        let r = m.step(fix_at(t, 100.0, t * speed, 3.0, 10.0));
        assert!(!r.lookahead.ok);
        m.raise_alerts(&r, &mut alerts, Language::English);
        let raised = alerts.get(ALERT_KEYS[2]).is_some();
        assert_eq!(raised, s >= 20, "second {s}");
    }
    m.restart();
    // the timer restarted: the condition is not reported for the next 20 s, so the alert is
    // rectified once the hold time has passed (still unacknowledged: the danger has not gone away)
    for s in 0..=alerts.timing.clear_hold_s as usize {
        let t = 125.0 + s as f64;
        let r = m.step(fix_at(t, 100.0, t * speed, 3.0, 10.0));
        m.raise_alerts(&r, &mut alerts, Language::English);
    }
    let a = alerts.get(ALERT_KEYS[2]).unwrap();
    assert_eq!(a.state, AlertState::RectifiedUnacknowledged);
}

/// A library asked at each step that counts the questions and never has an answer.
#[derive(Debug, Default)]
struct CountingSource(std::sync::atomic::AtomicUsize);

impl HistorySource for CountingSource {
    fn areas_at(&self, _: &RouteIndex, _: LatLon, _: f64, _: f64, _: f64) -> Option<HistoryAreas> {
        self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        None
    }
    fn describe(&self) -> String {
        "counting".into()
    }
}

#[test]
fn the_own_library_is_asked_first_and_the_source_only_where_it_has_nothing() {
    let speed = 10.0 * KN_MS;
    let mut lib = HistoryLibrary::default();
    // the own library knows the first five minutes only
    lib.push("v", (0..300).map(|s| (s as f64, plane().to_latlon(EastNorth::new(0.0, s as f64 * speed)))));
    let source = Arc::new(CountingSource::default());
    let mut m = Monitor::new(Arc::new(north_route(6, t0())), MonitorConfig::default())
        .with_history(lib)
        .with_history_source(source.clone());
    m.set_departure(t0());
    for s in [60.0, 120.0, 180.0] {
        assert!(m.step(fix_at(s, 0.0, s * speed, 0.0, 10.0)).history.is_some());
    }
    assert_eq!(
        source.0.load(std::sync::atomic::Ordering::Relaxed),
        0,
        "asked while the own library had the answer"
    );
    // beyond what the own library knows, the source is asked (and has nothing either)
    assert!(m.step(fix_at(500.0, 0.0, 500.0 * speed, 0.0, 10.0)).history.is_none());
    assert_eq!(source.0.load(std::sync::atomic::Ordering::Relaxed), 1);
    assert_eq!(m.history_source_status().as_deref(), Some("counting"));
}
