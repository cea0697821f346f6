//! The route check's tests (`route_check.rs`), on the real NOAA cell US4MD81M.

use super::*;
use crate::core::route::{Leg, Waypoint};

fn cell() -> Cell {
    Cell::open(&crate::core::enc::tests::cell_path()).unwrap()
}

/// A route of one leg from `a` to `b`, `xtd_m` each side.
fn leg(a: LatLon, b: LatLon, xtd_m: f64) -> Route {
    let nm = xtd_m / crate::core::geo::NM_M;
    let wp = |id: i64, p: LatLon| Waypoint {
        id,
        name: format!("WP{id}"),
        position: p,
        radius_nm: None,
        leg: Leg {
            starboard_xtd_nm: Some(nm),
            portside_xtd_nm: Some(nm),
            ..Leg::default()
        },
        eta: None,
        etd: None,
        eta_window_before_s: None,
        eta_window_after_s: None,
    };
    Route {
        name: "test".into(),
        rtz_version: "1.1".into(),
        waypoints: vec![wp(1, a), wp(2, b)],
    }
}

/// A point inside the area's exterior ring (and outside its holes), found among the midpoints
/// of its vertices.
fn inside_point(f: &Feature, plane: &LocalPlane) -> Option<LatLon> {
    let Geometry::Area(rings) = &f.geometry else { return None };
    let local: Vec<Vec<EastNorth>> = rings.iter().map(|r| r.points.iter().map(|p| plane.to_local(*p)).collect()).collect();
    let ext = &local[0];
    let n = ext.len();
    (0..n)
        .flat_map(|i| (1..8).map(move |k| (i, (i + k * n / 8) % n)))
        .map(|(i, j)| (ext[i] + ext[j]) * 0.5)
        // well inside, so that a plane tangent elsewhere finds it inside too
        .find(|p| inside(&local, *p) && local.iter().flat_map(|r| r.windows(2)).all(|s| segment_distance(*p, s[0], s[1]) > 30.0))
        .map(|p| plane.to_latlon(p))
}

/// The cell's first point wreck with a least depth over half a metre: it, where, and the
/// depth.
fn a_wreck(c: &Cell) -> (&Feature, LatLon, f64) {
    c.of_class("WRECKS")
        .find_map(|f| match (&f.geometry, f.number("VALSOU")) {
            (Geometry::Point(p), Some(v)) if v > 0.5 => Some((f, *p, v)),
            _ => None,
        })
        .unwrap()
}

fn same_place(a: LatLon, b: LatLon) -> bool {
    (a.lat_deg - b.lat_deg).abs() < 1e-9 && (a.lon_deg - b.lon_deg).abs() < 1e-9
}

#[test]
fn a_leg_inside_a_shallow_area_is_flagged_only_when_the_safety_depth_is_greater() {
    let c = cell();
    let plane = LocalPlane::new(c.bounds().unwrap().0);
    let (f, p) = c
        .of_class("DEPARE")
        .filter(|f| f.number("DRVAL1").is_some_and(|d| d > 1.0))
        .find_map(|f| Some((f, inside_point(f, &plane)?)))
        .unwrap();
    let d1 = f.number("DRVAL1").unwrap();
    let q = plane.to_latlon(plane.to_local(p) + EastNorth::new(0.0, 1.0));
    let route = leg(p, q, 0.5);
    let deeper = check_route(&c, &route, d1 + 0.5, 0.0);
    let hit = deeper.iter().find(|x| x.feature == f.id).unwrap_or_else(|| panic!("{deeper:#?}"));
    assert!(
        hit.on_track && hit.kind == HazardKind::Shallow && hit.leg == 1 && same_place(hit.position, p),
        "{hit:?} {p:?}"
    );
    // a ship that needs no more than the area's least depth may cross it
    assert!(check_route(&c, &route, d1, 0.0).iter().all(|x| x.feature != f.id));
}

#[test]
fn a_leg_onto_land_is_flagged_where_it_reaches_the_land() {
    let c = cell();
    let plane = LocalPlane::new(c.bounds().unwrap().0);
    let deep = c
        .of_class("DEPARE")
        .filter(|f| f.number("DRVAL1").is_some_and(|d| d >= 10.0))
        .find_map(|f| inside_point(f, &plane))
        .unwrap();
    // the land area whose inside point is nearest the deep water
    let (land, ashore) = c
        .of_class("LNDARE")
        .filter_map(|f| Some((f, inside_point(f, &plane)?)))
        .min_by(|x, y| {
            (plane.to_local(x.1) - plane.to_local(deep))
                .norm_m()
                .total_cmp(&(plane.to_local(y.1) - plane.to_local(deep)).norm_m())
        })
        .unwrap();
    let found = check_route(&c, &leg(deep, ashore, 20.0), 3.0, 0.0);
    let hit = found.iter().find(|x| x.feature == land.id).unwrap_or_else(|| panic!("{found:#?}"));
    assert!(hit.on_track && hit.kind == HazardKind::Land, "{hit:?}");
    // the position is on the land's boundary, between the two ends
    let Geometry::Area(rings) = &land.geometry else { unreachable!() };
    let at = plane.to_local(hit.position);
    let to_boundary = rings
        .iter()
        .flat_map(|r| r.points.windows(2))
        .map(|s| segment_distance(at, plane.to_local(s[0]), plane.to_local(s[1])))
        .fold(f64::MAX, f64::min);
    assert!(to_boundary < 0.01, "{to_boundary} m off the boundary");
    assert!(segment_distance(at, plane.to_local(deep), plane.to_local(ashore)) < 0.01);
}

#[test]
fn a_wreck_in_the_corridor_is_a_danger_when_it_has_too_little_water_over_it() {
    let c = cell();
    let plane = LocalPlane::new(c.bounds().unwrap().0);
    let (w, at, v) = a_wreck(&c);
    // a leg passing 20 m to the west of it, north-south
    let x = plane.to_local(at) + EastNorth::new(-20.0, 0.0);
    let (a, b) = (
        plane.to_latlon(x + EastNorth::new(0.0, -200.0)),
        plane.to_latlon(x + EastNorth::new(0.0, 200.0)),
    );
    let wide = check_route(&c, &leg(a, b, 50.0), v + 1.0, 0.0);
    let hit = wide.iter().find(|x| x.feature == w.id).unwrap_or_else(|| panic!("{wide:#?}"));
    assert!(!hit.on_track && hit.kind == HazardKind::Danger && hit.position == at, "{hit:?}");
    assert!(
        check_route(&c, &leg(a, b, 10.0), v + 1.0, 0.0).iter().all(|x| x.feature != w.id),
        "outside a 10 m corridor"
    );
    assert!(
        check_route(&c, &leg(a, b, 50.0), v, 0.0).iter().all(|x| x.feature != w.id),
        "enough water over it"
    );
}

/// A route round a wreck, a 90° turn to port 141 m north-east of it, with 50 m each side:
/// the straight legs pass 100 m off, clear; on a turn radius of 341 m the arc cuts the
/// corner over the wreck, as the ship will sail it.
#[test]
fn a_turn_on_its_radius_cuts_the_corner_over_a_wreck_the_straight_legs_pass() {
    let c = cell();
    let plane = LocalPlane::new(c.bounds().unwrap().0);
    let (w, at, v) = a_wreck(&c);
    let o = plane.to_local(at);
    let corner = o + EastNorth::new(100.0, 100.0);
    let mut route = leg(plane.to_latlon(corner + EastNorth::new(0.0, -1000.0)), plane.to_latlon(corner), 50.0);
    let mut last = route.waypoints[1].clone();
    last.id = 3;
    last.position = plane.to_latlon(corner + EastNorth::new(-1000.0, 0.0));
    route.waypoints.push(last);
    let wreck = |r: &Route| check_route(&c, r, v + 1.0, 20.0).into_iter().find(|x| x.feature == w.id);
    assert_eq!(wreck(&route), None, "the straight legs are 100 m off");
    route.waypoints[1].radius_nm = Some(341.0 / crate::core::geo::NM_M);
    let hit = wreck(&route).expect("the arc passes over it");
    assert!(hit.on_track && hit.leg == 1, "{hit:?}");
    // a smaller turn keeps clear of it again
    route.waypoints[1].radius_nm = Some(100.0 / crate::core::geo::NM_M);
    assert_eq!(wreck(&route), None);
}

/// A leg 8 m off a wreck: in the corridor for a line, on the track for a ship 20 m wide.
#[test]
fn a_wreck_within_half_the_beam_is_on_the_track() {
    let c = cell();
    let plane = LocalPlane::new(c.bounds().unwrap().0);
    let (w, at, v) = a_wreck(&c);
    let x = plane.to_local(at) + EastNorth::new(-8.0, 0.0);
    let route = leg(
        plane.to_latlon(x + EastNorth::new(0.0, -200.0)),
        plane.to_latlon(x + EastNorth::new(0.0, 200.0)),
        50.0,
    );
    let on = |beam_m: f64| {
        check_route(&c, &route, v + 1.0, beam_m)
            .into_iter()
            .find(|h| h.feature == w.id)
            .map(|h| h.on_track)
    };
    assert_eq!(on(0.0), Some(false));
    assert_eq!(on(15.0), Some(false), "7.5 m each side");
    assert_eq!(on(20.0), Some(true));
}

/// Round a turn the mitred quadrangles cover every point within the corridor's width of the
/// arc, and nothing beyond it by more than the chords' sag.
#[test]
fn the_corridor_round_a_turn_has_no_gaps() {
    let arc: Vec<EastNorth> = (0..=30).map(|k| EastNorth::from_polar(500.0, k as f64 * 3.0)).collect();
    let quads = corridor_quads(&arc, 100.0, 100.0);
    for k in 0..=880 {
        let bearing = 1.05 + k as f64 * 0.1;
        for r in [405.0, 450.0, 500.0, 550.0, 595.0] {
            let p = EastNorth::from_polar(r, bearing);
            assert!(quads.iter().any(|q| inside(&[&q[..]], p)), "{r} m at {bearing}°");
        }
        for r in [390.0, 610.0] {
            let p = EastNorth::from_polar(r, bearing);
            assert!(!quads.iter().any(|q| inside(&[&q[..]], p)), "{r} m at {bearing}° is outside");
        }
    }
}

/// A zigzag whose turns are each too wide for the legs: both turns take half of the middle
/// leg and meet in its middle. The corridor there is as wide as asked — not pinched, not
/// doubled — either side of the track.
#[test]
fn two_turns_that_meet_mid_leg_keep_the_corridor_its_width() {
    let plane = LocalPlane::new(LatLon::new(38.7, -76.4));
    let at = |e: f64, n: f64| plane.to_latlon(EastNorth::new(e, n));
    let mut route = leg(at(0.0, 0.0), at(0.0, 1000.0), 50.0);
    for (id, (e, n)) in [(3, (1000.0, 1000.0)), (4, (1000.0, 2000.0))] {
        let mut w = route.waypoints[1].clone();
        w.id = id;
        w.position = at(e, n);
        route.waypoints.push(w);
    }
    route.waypoints[1].radius_nm = Some(5.0);
    route.waypoints[2].radius_nm = Some(5.0);
    let track = leg_track(&route, &plane, 2);
    assert!(track.windows(2).all(|w| (w[1] - w[0]).norm_m() > 1e-3), "no segment of no length");
    let quads = corridor_quads(&track, 50.0, 50.0);
    // leg 2's track starts in the middle of the leg, (500, 1000), heading east; 5 m on, 40 m
    // either side is in the corridor, 60 m is not
    let mid = plane.to_local(at(505.0, 1000.0));
    for (across_m, inside_wanted) in [(40.0, true), (-40.0, true), (60.0, false), (-60.0, false)] {
        let p = mid + EastNorth::new(0.0, across_m);
        assert_eq!(quads.iter().any(|q| inside(&[&q[..]], p)), inside_wanted, "{across_m} m across");
    }
}

/// The runs where a cell speaks keep the track's corners and ends, not every 50 m sample: a
/// leg across an ocean off every chart made a corridor of a hundred thousand pieces, and the
/// check ran for minutes.
#[test]
fn a_piece_of_track_keeps_its_corners_not_its_samples() {
    let track = [EastNorth::new(0.0, 0.0), EastNorth::new(10_000.0, 0.0), EastNorth::new(10_000.0, 8_000.0)];
    let whole = pieces_where(&track, &|_| true);
    assert_eq!(whole.len(), 1);
    let corners: Vec<(i64, i64)> = whole[0].iter().map(|p| (p.east_m.round() as i64, p.north_m.round() as i64)).collect();
    assert_eq!(corners, [(0, 0), (9950, 0), (10_000, 0), (10_000, 7950), (10_000, 8000)]);
    // where it does not speak the piece ends, at the last sample before
    let west = pieces_where(&track, &|p| p.east_m < 5_000.0);
    assert_eq!(west.len(), 1);
    assert_eq!((west[0].len(), west[0][1].east_m.round()), (2, 4950.0));
    let apart = pieces_where(&track, &|p| p.east_m < 3_000.0 || p.north_m > 4_000.0);
    assert_eq!(apart.len(), 2, "{apart:?}");
}

/// The Chesapeake route for a deep draught meets many hazards; each leg's come in the order the
/// ship meets them, not in the chart's feature order (as they were: on leg 4, southbound, the
/// shoal off Plum Point was listed before the one off Chesapeake Beach).
#[test]
fn hazards_come_in_the_order_the_ship_meets_them() {
    let route = crate::core::route::read_route(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/routes/chesapeake_southbound.rtz")).unwrap();
    let found = check_route(&cell(), &route, 13.0, 0.0);
    assert!(found.len() >= 5, "{found:#?}");
    let plane = LocalPlane::new(route.waypoints[0].position);
    let along = |c: &Crossing| {
        let (a, b) = (
            plane.to_local(route.waypoints[c.leg - 1].position),
            plane.to_local(route.waypoints[c.leg].position),
        );
        let (d, p) = (b - a, plane.to_local(c.position) - a);
        (d.east_m * p.east_m + d.north_m * p.north_m) / d.norm_m()
    };
    for w in found.windows(2) {
        assert!(w[0].leg < w[1].leg || (w[0].leg == w[1].leg && along(&w[0]) <= along(&w[1]) + 1.0), "{:#?}", w);
    }
    // and that order is not the features' own
    assert!(found.windows(2).any(|w| w[0].leg == w[1].leg && w[0].feature > w[1].feature), "{found:#?}");
}
