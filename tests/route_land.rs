//! The shipped route: no leg and no part of its safe-width corridor touches land.

use geo::{Coord, Intersects, LineString, Polygon};
use lookout::core::sim::Scenario;

fn ring(points: impl Iterator<Item = (f64, f64)>) -> Polygon<f64> {
    Polygon::new(LineString::from(points.map(|(x, y)| Coord { x, y }).collect::<Vec<_>>()), vec![])
}

#[test]
fn no_leg_or_corridor_of_the_demo_route_crosses_land() {
    let sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    let land = sc.coastline.polygons_in_plane(&sc.plane);
    assert!(land.len() > 100, "the real coastline has 124 polygons, got {}", land.len());
    for (i, leg) in sc.corridor.legs.iter().enumerate() {
        let line = LineString::from(vec![(leg.from.east_m, leg.from.north_m), (leg.to.east_m, leg.to.north_m)]);
        let rect = ring(leg.corners().iter().chain(leg.corners().first()).map(|p| (p.east_m, p.north_m)));
        for (k, poly) in land.iter().enumerate() {
            assert!(!poly.intersects(&line), "leg {} crosses land polygon {k}", i + 1);
            assert!(!poly.intersects(&rect), "corridor of leg {} touches land polygon {k}", i + 1);
        }
    }
    for (i, (c, r)) in sc.corridor.circles.iter().enumerate() {
        let circle = ring((0..=64).map(|k| {
            let a = k as f64 / 64.0 * std::f64::consts::TAU;
            (c.east_m + r * a.sin(), c.north_m + r * a.cos())
        }));
        for (k, poly) in land.iter().enumerate() {
            assert!(!poly.intersects(&circle), "waypoint {} circle touches land polygon {k}", i + 1);
        }
    }
    // the test can fail: a leg straight across Yeongjongdo (the airport island) does
    let across = LineString::from(
        vec![
            sc.plane.to_local(lookout::core::geo::LatLon::new(37.44, 126.40)),
            sc.plane.to_local(lookout::core::geo::LatLon::new(37.48, 126.50)),
        ]
        .into_iter()
        .map(|p| (p.east_m, p.north_m))
        .collect::<Vec<_>>(),
    );
    assert!(land.iter().any(|p| p.intersects(&across)));
}
