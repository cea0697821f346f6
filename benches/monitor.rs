//! One route-monitor step (seed 000 Ph1 A–D) on a 1000-waypoint route with a 100-voyage library
//! of earlier voyages recorded at 1 Hz. Target: ≤ 50 µs per step (fixes arrive at 1 Hz, so
//! this is also 20 000× real time). See BENCHMARKS.md.

use criterion::{Criterion, criterion_group, criterion_main};
use lookout::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane};
use lookout::core::monitor::{Fix, HistoryLibrary, HistoryMethod, Monitor, MonitorConfig};
use lookout::core::route::{Leg, Route, Waypoint};
use lookout::core::sensors::UtcTime;
use std::hint::black_box;
use std::sync::Arc;

const WAYPOINTS: usize = 1000;
const LEG_M: f64 = 250.0;
const VOYAGES: usize = 100;
const SPEED_KN: f64 = 12.0;

/// A zig-zag coastal route, legs alternating ±25° about north-east, scheduled at 12 kn.
fn route(t0: UtcTime) -> (Route, Vec<EastNorth>, LocalPlane) {
    let plane = LocalPlane::new(LatLon::new(35.0, 128.0));
    let mut pts = vec![EastNorth::default()];
    for i in 1..WAYPOINTS {
        let b = if i % 2 == 0 { 20.0 } else { 70.0 };
        pts.push(pts[i - 1] + EastNorth::from_polar(LEG_M, b));
    }
    let v = SPEED_KN * KN_MS;
    let waypoints = pts
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let t = t0.plus_seconds(i as f64 * LEG_M / v);
            Waypoint {
                id: i as i64 + 1,
                name: format!("WP{}", i + 1),
                position: plane.to_latlon(p),
                radius_nm: None,
                leg: Leg {
                    starboard_xtd_nm: Some(0.1 + 0.05 * (i % 4) as f64),
                    portside_xtd_nm: Some(0.1),
                    ..Leg::default()
                },
                eta: (i > 0).then_some(t),
                etd: (i == 0).then_some(t),
                eta_window_before_s: Some(180.0),
                eta_window_after_s: Some(300.0),
            }
        })
        .collect();
    (
        Route {
            name: "bench".into(),
            rtz_version: "1.1".into(),
            waypoints,
        },
        pts,
        plane,
    )
}

/// Position along the polyline at distance `s`, offset `off` metres to starboard.
fn along(pts: &[EastNorth], s: f64, off: f64) -> EastNorth {
    let i = ((s / LEG_M).floor() as usize).min(pts.len() - 2);
    let d = pts[i + 1] - pts[i];
    let u = d * (1.0 / d.norm_m());
    let f = (s - i as f64 * LEG_M).clamp(0.0, LEG_M);
    pts[i] + u * f + EastNorth::new(u.north_m, -u.east_m) * off
}

/// The library: `VOYAGES` voyages along the route, each with its own offset and speed.
fn library(pts: &[EastNorth], plane: &LocalPlane, v: f64) -> HistoryLibrary {
    let total_m = LEG_M * (WAYPOINTS - 1) as f64;
    let mut lib = HistoryLibrary::default();
    for k in 0..VOYAGES {
        let off = ((k as f64 * 0.618_034).fract() - 0.5) * 80.0;
        let speed = v * (1.0 + ((k as f64 * 0.754_877).fract() - 0.5) * 0.04);
        let n = (total_m / speed) as usize;
        lib.push(&format!("v{k}"), (0..n).map(|s| (s as f64, plane.to_latlon(along(pts, s as f64 * speed, off)))));
    }
    lib
}

/// 600 fixes 20 m to starboard of the route from an hour in, `every_s` apart.
fn fixes(t0: UtcTime, pts: &[EastNorth], plane: &LocalPlane, v: f64, every_s: f64) -> Vec<Fix> {
    (0..600)
        .map(|k| {
            let t = 3600.0 + k as f64 * every_s;
            Fix {
                time: t0.plus_seconds(t),
                position: plane.to_latlon(along(pts, t * v, 20.0)),
                cog_deg: 45.0,
                sog_kn: SPEED_KN,
            }
        })
        .collect()
}

fn monitor(route: &Route, lib: &HistoryLibrary, method: HistoryMethod, t0: UtcTime) -> Monitor {
    let mut m = Monitor::new(
        Arc::new(route.clone()),
        MonitorConfig {
            history_method: method,
            horizon_override_min: Some(15.0),
            ..MonitorConfig::default()
        },
    )
    .with_history(lib.clone());
    m.set_departure(t0);
    m
}

fn step(c: &mut Criterion) {
    let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
    let (route, pts, plane) = route(t0);
    let v = SPEED_KN * KN_MS;
    let lib = library(&pts, &plane, v);
    let samples = lib.samples();
    // as fixes arrive: one a second (the window moves by a second, most of it still in cache)
    let fixes = fixes(t0, &pts, &plane, v, 1.0);
    let mut g = c.benchmark_group("monitor");
    {
        let mut lib = lib.clone();
        lib.attach_route(&lookout::core::monitor::RouteIndex::new(&route));
        let mut i = 0;
        g.bench_function("history_areas_only_100voyages", |b| {
            b.iter(|| {
                i = (i + 1) % fixes.len();
                black_box(lib.areas_at(fixes[i].time.seconds_since(t0), 60.0, 60.0))
            })
        });
        let index = lookout::core::monitor::RouteIndex::new(&route);
        g.bench_function("route_queries_only_1000wp", |b| {
            b.iter(|| {
                i = (i + 1) % fixes.len();
                let p = fixes[i].position;
                black_box((index.nearest_waypoints(p, 3), index.position(p), index.contains(p)))
            })
        });
    }
    for (name, method) in [
        ("step_1000wp_100voyages_band", HistoryMethod::RouteBand),
        ("step_1000wp_100voyages_quadrilateral", HistoryMethod::Quadrilateral),
    ] {
        let mut m = monitor(&route, &lib, method, t0);
        let r = m.step(fixes[0]);
        assert!(r.history.as_ref().is_some_and(|h| h.areas.voyages == VOYAGES), "every voyage in the window");
        eprintln!("{samples} library samples; {} in one window", r.history.unwrap().areas.positions);
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % fixes.len();
                black_box(m.step(black_box(fixes[i])))
            })
        });
    }
    // the worst case: every step in a different part of the voyage (cold cache), 37 s apart
    let scattered = self::fixes(t0, &pts, &plane, v, 37.0);
    let mut m = monitor(&route, &lib, HistoryMethod::RouteBand, t0);
    let mut i = 0;
    g.bench_function("step_1000wp_100voyages_band_scattered", |b| {
        b.iter(|| {
            i = (i + 1) % scattered.len();
            black_box(m.step(black_box(scattered[i])))
        })
    });
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
