//! The route as the monitor needs it: safe-width shapes that are exact on a route of any length,
//! found quickly on a route of thousands of waypoints.
//!
//! Each leg is held in its own tangent plane, centred on the leg's first waypoint, so a
//! 2000 km route is as exact as a 20 km one (one plane for a long route would be off by
//! hundreds of metres at its ends). An R-tree (rstar) over the shapes' latitude/longitude
//! envelopes gives the few shapes near a point or a predicted track; a second R-tree over the
//! legs as lines gives the nearest leg for the cross-track distance.
//!
//! The safe width is the union of a rectangle along each leg (starboard and port XTD of the
//! leg) and a circle at each waypoint (the larger half-width of the narrower adjacent leg; see
//! [`crate::core::route::Corridor`], which is the same corridor in one plane for drawing).

use crate::core::geo::{EastNorth, LatLon, LocalPlane, haversine_m, to_ecef};
use crate::core::route::Route;
use rstar::primitives::{GeomWithData, Line, Rectangle};
use rstar::{AABB, RTree};

/// Metres per degree of latitude (an envelope margin, so a round generous figure is right).
const M_PER_DEG: f64 = 111_000.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    /// Leg `i` runs from waypoint `i` to `i + 1`.
    Leg(usize),
    Circle(usize),
}

#[derive(Debug, Clone)]
struct LegGeom {
    plane: LocalPlane,
    to: EastNorth,
    len_m: f64,
    /// Unit vector along the leg.
    dir: EastNorth,
    starboard_m: f64,
    port_m: f64,
}

impl LegGeom {
    /// (along, xtd) of a plane point: along in metres from the start, xtd positive to starboard.
    fn frame(&self, p: EastNorth) -> (f64, f64) {
        let d = self.dir;
        (p.east_m * d.east_m + p.north_m * d.north_m, p.east_m * d.north_m - p.north_m * d.east_m)
    }
}

/// Where a position lies relative to the route.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RoutePosition {
    /// Index of the nearest leg's end waypoint (leg `i` runs from waypoint `i - 1` to `i`).
    pub leg: usize,
    /// Cross-track distance from the nearest leg, metres, positive to starboard.
    pub xtd_m: f64,
    /// Distance along the route of the foot on that leg (clamped to the leg), metres.
    pub along_m: f64,
    /// Fraction along that leg (clamped to 0 … 1).
    pub leg_fraction: f64,
    /// Distance to the leg segment, metres.
    pub distance_m: f64,
}

/// The route's shapes and indexes.
#[derive(Debug)]
pub struct RouteIndex {
    waypoints: Vec<LatLon>,
    legs: Vec<LegGeom>,
    circles: Vec<(usize, EastNorth, f64)>,
    cum_m: Vec<f64>,
    shapes: RTree<GeomWithData<Rectangle<[f64; 2]>, Shape>>,
    lines: RTree<GeomWithData<Line<[f64; 2]>, usize>>,
    points: RTree<GeomWithData<[f64; 2], usize>>,
}

/// Longitude scaled by the cosine of latitude, so that nearest-neighbour queries in degrees are
/// nearly isotropic (candidates only; exact distances are computed after).
fn scaled(p: LatLon) -> [f64; 2] {
    [p.lon_deg * p.lat_deg.to_radians().cos(), p.lat_deg]
}

fn envelope(points: &[LatLon], margin_m: f64) -> AABB<[f64; 2]> {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    let mut min_cos = 1.0f64;
    for p in points {
        lo = [lo[0].min(p.lon_deg), lo[1].min(p.lat_deg)];
        hi = [hi[0].max(p.lon_deg), hi[1].max(p.lat_deg)];
        min_cos = min_cos.min(p.lat_deg.to_radians().cos());
    }
    let dlat = margin_m / M_PER_DEG;
    let dlon = margin_m / (M_PER_DEG * min_cos.max(0.01));
    AABB::from_corners([lo[0] - dlon, lo[1] - dlat], [hi[0] + dlon, hi[1] + dlat])
}

impl RouteIndex {
    pub fn new(route: &Route) -> Self {
        let waypoints: Vec<LatLon> = route.waypoints.iter().map(|w| w.position).collect();
        let mut legs = Vec::with_capacity(waypoints.len().saturating_sub(1));
        let mut cum_m = vec![0.0];
        for i in 1..waypoints.len() {
            let plane = LocalPlane::new(waypoints[i - 1]);
            let to = plane.to_local(waypoints[i]);
            let len_m = to.norm_m();
            let dir = if len_m > 0.0 { to * (1.0 / len_m) } else { EastNorth::new(0.0, 1.0) };
            let (starboard_m, port_m) = route.leg_xtd_m(i);
            legs.push(LegGeom {
                plane,
                to,
                len_m,
                dir,
                starboard_m,
                port_m,
            });
            cum_m.push(cum_m[i - 1] + len_m);
        }
        let circles: Vec<(usize, EastNorth, f64)> = (0..waypoints.len())
            .filter(|_| !legs.is_empty())
            .map(|i| {
                let half_widths: Vec<(f64, f64)> = legs.iter().map(|l| (l.starboard_m, l.port_m)).collect();
                // the circle lives in the plane of the leg leaving it (or arriving, at the end)
                let (leg, centre) = if i < legs.len() { (i, EastNorth::default()) } else { (i - 1, legs[i - 1].to) };
                (leg, centre, crate::core::route::waypoint_circle_m(&half_widths, i))
            })
            .collect();
        let mut shapes = Vec::new();
        for (i, l) in legs.iter().enumerate() {
            let m = l.starboard_m.max(l.port_m);
            shapes.push(GeomWithData::new(
                Rectangle::from_aabb(envelope(&[waypoints[i], waypoints[i + 1]], m)),
                Shape::Leg(i),
            ));
        }
        for (i, c) in circles.iter().enumerate() {
            shapes.push(GeomWithData::new(Rectangle::from_aabb(envelope(&[waypoints[i]], c.2)), Shape::Circle(i)));
        }
        let lines = (0..legs.len())
            .map(|i| GeomWithData::new(Line::new(scaled(waypoints[i]), scaled(waypoints[i + 1])), i))
            .collect();
        let points = waypoints.iter().enumerate().map(|(i, &p)| GeomWithData::new(scaled(p), i)).collect();
        RouteIndex {
            waypoints,
            legs,
            circles,
            cum_m,
            shapes: RTree::bulk_load(shapes),
            lines: RTree::bulk_load(lines),
            points: RTree::bulk_load(points),
        }
    }

    pub fn waypoints(&self) -> &[LatLon] {
        &self.waypoints
    }

    /// Length of the route along its legs, metres.
    pub fn length_m(&self) -> f64 {
        *self.cum_m.last().unwrap_or(&0.0)
    }

    /// Distance along the route of waypoint `i`, metres.
    pub fn waypoint_along_m(&self, i: usize) -> f64 {
        self.cum_m[i.min(self.cum_m.len() - 1)]
    }

    /// The `n` waypoints nearest to `p` (haversine), nearest first.
    pub fn nearest_waypoints(&self, p: LatLon, n: usize) -> Vec<usize> {
        // the scaled metric is within a fraction of a per cent of the true one over a few
        // waypoints, so a few extra candidates are enough to get the exact order
        let mut c: Vec<(f64, usize)> = self
            .points
            .nearest_neighbor_iter(&scaled(p))
            .take(n + 4)
            .map(|g| (haversine_m(p, self.waypoints[g.data]), g.data))
            .collect();
        c.sort_by(|a, b| a.0.total_cmp(&b.0));
        c.into_iter().take(n).map(|(_, i)| i).collect()
    }

    /// `e`: the point in ECEF (converted once for all shapes).
    fn shape_contains(&self, s: Shape, e: [f64; 3]) -> bool {
        match s {
            Shape::Leg(i) => {
                let l = &self.legs[i];
                let (along, xtd) = l.frame(l.plane.ecef_to_local(e));
                (0.0..=l.len_m).contains(&along) && xtd <= l.starboard_m && -xtd <= l.port_m
            }
            Shape::Circle(i) => {
                let (leg, c, r) = self.circles[i];
                (self.legs[leg].plane.ecef_to_local(e) - c).norm_m() <= r
            }
        }
    }

    /// Is `p` inside the safe width (any leg rectangle or waypoint circle)?
    pub fn contains(&self, p: LatLon) -> bool {
        let e = to_ecef(p);
        self.shapes.locate_all_at_point(&[p.lon_deg, p.lat_deg]).any(|g| self.shape_contains(g.data, e))
    }

    /// Is `p` inside the safe width of the legs and circles of these waypoints (seed 000
    /// Ph1-StepA: "the safe width of the three nearest waypoints")?
    pub fn contains_near(&self, p: LatLon, waypoints: &[usize]) -> bool {
        let e = to_ecef(p);
        waypoints.iter().any(|&w| {
            (w < self.circles.len() && self.shape_contains(Shape::Circle(w), e))
                || (w > 0 && self.shape_contains(Shape::Leg(w - 1), e))
                || (w < self.legs.len() && self.shape_contains(Shape::Leg(w), e))
        })
    }

    /// Where `p` lies relative to the nearest leg.
    pub fn position(&self, p: LatLon) -> Option<RoutePosition> {
        let e = to_ecef(p);
        self.lines
            .nearest_neighbor_iter(&scaled(p))
            .take(4)
            .map(|g| {
                let i = g.data;
                let l = &self.legs[i];
                let (along, xtd) = l.frame(l.plane.ecef_to_local(e));
                let a = along.clamp(0.0, l.len_m);
                let distance_m = ((along - a).powi(2) + xtd * xtd).sqrt();
                RoutePosition {
                    leg: i + 1,
                    xtd_m: xtd,
                    along_m: self.cum_m[i] + a,
                    leg_fraction: if l.len_m > 0.0 { a / l.len_m } else { 0.0 },
                    distance_m,
                }
            })
            .min_by(|a, b| a.distance_m.total_cmp(&b.distance_m))
    }

    /// The position `along_m` along the route and `xtd_m` to starboard of it (for drawing the
    /// route band).
    pub fn point_at(&self, along_m: f64, xtd_m: f64) -> Option<LatLon> {
        if self.legs.is_empty() {
            return None;
        }
        let i = self.cum_m.partition_point(|&c| c <= along_m).saturating_sub(1).min(self.legs.len() - 1);
        let l = &self.legs[i];
        let a = along_m - self.cum_m[i];
        let p = l.dir * a + EastNorth::new(l.dir.north_m, -l.dir.east_m) * xtd_m;
        Some(l.plane.to_latlon(p))
    }

    /// The nearest point of the safe width of the leg `rp` is on (the edge, for a position
    /// outside it): seed 000 Ph2-D's way back into the corridor.
    pub fn corridor_point(&self, rp: &RoutePosition) -> Option<LatLon> {
        let l = self.legs.get(rp.leg.checked_sub(1)?)?;
        // a little inside the edge, so that steering for it ends inside
        let x = rp.xtd_m.clamp(-l.port_m * 0.95, l.starboard_m * 0.95);
        self.point_at(rp.along_m, x)
    }

    /// The outline of a box in route coordinates, as positions (every ~`step_m` along).
    pub fn band_outline(&self, along_m: (f64, f64), xtd_m: (f64, f64), step_m: f64) -> Vec<LatLon> {
        let (a0, a1) = (along_m.0.max(0.0), along_m.1.min(self.length_m()));
        if a1 <= a0 {
            return Vec::new();
        }
        let n = (((a1 - a0) / step_m.max(1.0)).ceil() as usize).clamp(1, 2000);
        let at = |k: usize| a0 + (a1 - a0) * k as f64 / n as f64;
        let mut out: Vec<LatLon> = (0..=n).filter_map(|k| self.point_at(at(k), xtd_m.1)).collect();
        out.extend((0..=n).rev().filter_map(|k| self.point_at(at(k), xtd_m.0)));
        out
    }

    /// Follows the straight track from `from` to `to` (a few kilometres to tens of kilometres)
    /// and returns the first fraction of it (0 … 1) that is outside the safe width, or `None` if
    /// all of it is inside. 0 means `from` is already outside.
    pub fn first_exit(&self, from: LatLon, to: LatLon) -> Option<f64> {
        let env = envelope(&[from, to], 0.0);
        let (ef, et) = (to_ecef(from), to_ecef(to));
        let mut spans: Vec<(f64, f64)> = Vec::new();
        for g in self.shapes.locate_in_envelope_intersecting(&env) {
            let span = match g.data {
                Shape::Leg(i) => {
                    let l = &self.legs[i];
                    let (a0, x0) = l.frame(l.plane.ecef_to_local(ef));
                    let (a1, x1) = l.frame(l.plane.ecef_to_local(et));
                    clip_box(a0, x0, a1, x1, 0.0, l.len_m, -l.port_m, l.starboard_m)
                }
                Shape::Circle(i) => {
                    let (leg, c, r) = self.circles[i];
                    let plane = &self.legs[leg].plane;
                    clip_circle(plane.ecef_to_local(ef) - c, plane.ecef_to_local(et) - c, r)
                }
            };
            if let Some(s) = span {
                spans.push(s);
            }
        }
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut covered = 0.0;
        let mut inside_at_start = false;
        for (s0, s1) in spans {
            if s0 > covered + 1e-9 {
                break;
            }
            if s1 >= covered {
                inside_at_start = true;
                covered = s1;
            }
        }
        if !inside_at_start {
            return Some(0.0);
        }
        (covered < 1.0).then_some(covered)
    }
}

/// The part of the segment (a0,x0)→(a1,x1), as fractions, inside the box
/// [amin, amax] × [xmin, xmax] (Liang–Barsky).
#[allow(clippy::too_many_arguments)]
fn clip_box(a0: f64, x0: f64, a1: f64, x1: f64, amin: f64, amax: f64, xmin: f64, xmax: f64) -> Option<(f64, f64)> {
    let (da, dx) = (a1 - a0, x1 - x0);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-da, a0 - amin), (da, amax - a0), (-dx, x0 - xmin), (dx, xmax - x0)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// The part of the segment p0→p1 (relative to the circle's centre) inside the circle.
fn clip_circle(p0: EastNorth, p1: EastNorth, r: f64) -> Option<(f64, f64)> {
    let d = p1 - p0;
    let a = d.east_m * d.east_m + d.north_m * d.north_m;
    let b = 2.0 * (p0.east_m * d.east_m + p0.north_m * d.north_m);
    let c = p0.east_m * p0.east_m + p0.north_m * p0.north_m - r * r;
    if a == 0.0 {
        return (c <= 0.0).then_some((0.0, 1.0));
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = ((-b - s) / (2.0 * a), (-b + s) / (2.0 * a));
    let (t0, t1) = (t0.max(0.0), t1.min(1.0));
    (t0 <= t1).then_some((t0, t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geo::NM_M;
    use crate::core::route::{Leg, Waypoint};

    pub(crate) fn straight_route(n: usize, leg_m: f64, xtd_nm: f64) -> Route {
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        Route {
            name: "test".into(),
            rtz_version: "1.1".into(),
            waypoints: (0..n)
                .map(|i| Waypoint {
                    id: i as i64 + 1,
                    name: format!("WP{}", i + 1),
                    position: plane.to_latlon(EastNorth::new(0.0, i as f64 * leg_m)),
                    radius_nm: None,
                    leg: Leg {
                        starboard_xtd_nm: Some(xtd_nm),
                        portside_xtd_nm: Some(xtd_nm),
                        ..Leg::default()
                    },
                    eta: None,
                    etd: None,
                    eta_window_before_s: None,
                    eta_window_after_s: None,
                })
                .collect(),
        }
    }

    #[test]
    fn containment_matches_the_one_plane_corridor() {
        // a dog-leg route: the one-plane Corridor and the per-leg index must agree
        let mut route = straight_route(3, 3000.0, 0.1);
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        route.waypoints[2].position = plane.to_latlon(EastNorth::new(2500.0, 4500.0));
        route.waypoints[2].leg.starboard_xtd_nm = Some(0.2);
        let idx = RouteIndex::new(&route);
        let corridor = crate::core::route::Corridor::new(&route, &plane);
        let mut disagree = 0;
        for i in -40..40 {
            for j in -10..60 {
                let p = EastNorth::new(i as f64 * 100.0 + 7.0, j as f64 * 100.0 + 3.0);
                if idx.contains(plane.to_latlon(p)) != corridor.contains(p) {
                    disagree += 1;
                }
            }
        }
        // planes differ by centimetres over 5 km: only points on an edge can disagree
        assert!(disagree <= 2, "{disagree} points disagree");
    }

    #[test]
    fn xtd_and_along_of_a_point_beside_the_route() {
        let route = straight_route(4, 2000.0, 0.1);
        let idx = RouteIndex::new(&route);
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        // route runs north; a point 150 m east is to starboard
        let rp = idx.position(plane.to_latlon(EastNorth::new(150.0, 3100.0))).unwrap();
        assert_eq!(rp.leg, 2);
        assert!((rp.xtd_m - 150.0).abs() < 0.5, "{rp:?}");
        assert!((rp.along_m - 3100.0).abs() < 0.5, "{rp:?}");
        assert!(!idx.contains(plane.to_latlon(EastNorth::new(0.1 * NM_M + 5.0, 3100.0))));
        assert!(idx.contains(plane.to_latlon(EastNorth::new(0.1 * NM_M - 5.0, 3100.0))));
    }

    #[test]
    fn first_exit_of_a_track_crossing_the_edge() {
        let route = straight_route(4, 2000.0, 0.1);
        let idx = RouteIndex::new(&route);
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        let from = plane.to_latlon(EastNorth::new(0.0, 500.0));
        // heading out east at 45°: leaves at east = 185.2 m, i.e. at 185.2/1000 of the way
        let to = plane.to_latlon(EastNorth::new(1000.0, 1500.0));
        let s = idx.first_exit(from, to).unwrap();
        assert!((s - 0.1852).abs() < 0.002, "{s}");
        // straight along the route: never leaves
        assert_eq!(idx.first_exit(from, plane.to_latlon(EastNorth::new(0.0, 5500.0))), None);
        // already outside
        let out = plane.to_latlon(EastNorth::new(400.0, 500.0));
        assert_eq!(idx.first_exit(out, plane.to_latlon(EastNorth::new(400.0, 900.0))), Some(0.0));
        // past the last waypoint's circle
        let s = idx.first_exit(from, plane.to_latlon(EastNorth::new(0.0, 8000.0))).unwrap();
        assert!((s - (6000.0 + 0.1 * NM_M - 500.0) / 7500.0).abs() < 0.002, "{s}");
    }

    #[test]
    fn point_at_inverts_position() {
        let route = straight_route(4, 2000.0, 0.1);
        let idx = RouteIndex::new(&route);
        for (a, x) in [(100.0, 30.0), (2500.0, -60.0), (5999.0, 10.0)] {
            let rp = idx.position(idx.point_at(a, x).unwrap()).unwrap();
            assert!((rp.along_m - a).abs() < 0.01 && (rp.xtd_m - x).abs() < 0.01, "{a} {x}: {rp:?}");
        }
        assert_eq!(idx.band_outline((100.0, 300.0), (-10.0, 10.0), 50.0).len(), 10);
    }

    #[test]
    fn nearest_waypoints_in_order() {
        let route = straight_route(10, 1000.0, 0.1);
        let idx = RouteIndex::new(&route);
        let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
        assert_eq!(idx.nearest_waypoints(plane.to_latlon(EastNorth::new(30.0, 4400.0)), 3), vec![4, 5, 3]);
    }
}
