//! The route check of IEC 61174 against an ENC: each leg of a route, and its corridor (the
//! leg's starboard and port cross-track limits), against the areas shallower than the safety
//! depth (depth and dredged areas whose DRVAL1 is less: the safety contour's wrong side), land,
//! and the isolated dangers — wrecks, obstructions and rocks whose least depth (VALSOU) is less
//! than the safety depth, or unknown.
//!
//! The track is the one sailed: a waypoint with a turn radius (RTZ `radius`) is rounded on its
//! arc, which cuts the corner inside the two legs, and the ship is as wide as its beam — a
//! hazard within half a beam of the track is on it.
//!
//! Positions are worked in a plane tangent at the route's first waypoint (metres); a leg is a
//! few miles, where the plane's error is centimetres.

use super::{Cell, Feature, Geometry};
use crate::core::geo::{EastNorth, LatLon, LocalPlane};
use crate::core::route::Route;
use serde::Serialize;

/// What the route meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum HazardKind {
    /// An area shallower than the safety depth.
    Shallow,
    Land,
    /// A wreck, obstruction or rock with less water over it than the safety depth.
    Danger,
}

/// One hazard met by one leg.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossing {
    /// The leg arriving at waypoint `leg` (1 is the first leg).
    pub leg: usize,
    /// The track line itself meets it (else only the corridor does).
    pub on_track: bool,
    pub kind: HazardKind,
    /// The cell (its name) and the feature's record id in it, and what it is ("DEPARE
    /// 0–1.8 m", "WRECKS 1.2 m").
    pub cell: String,
    pub feature: u32,
    pub what: String,
    /// Where: the first point of the track on it, or (corridor only) its point nearest the track.
    pub position: LatLon,
}

#[derive(Debug, Clone)]
pub(crate) enum Shape {
    Rings(Vec<Vec<EastNorth>>),
    Point(EastNorth),
}

/// A hazard of the chart for one safety depth, in a plane (the route check's, the
/// anti-grounding's): one classification for both.
#[derive(Debug, Clone)]
pub(crate) struct Hazard {
    pub kind: HazardKind,
    pub feature: u32,
    pub what: String,
    pub shape: Shape,
    /// (min east, min north, max east, max north).
    bbox: [f64; 4],
}

impl HazardKind {
    /// What the navigator is told it is.
    pub fn describe(self) -> &'static str {
        match self {
            HazardKind::Shallow => "shallower than the safety contour",
            HazardKind::Land => "land",
            HazardKind::Danger => "isolated danger",
        }
    }
}

/// Every hazard of `cell` for a ship needing `safety_depth_m`, in `plane`.
pub(crate) fn hazards(cell: &Cell, safety_depth_m: f64, plane: &LocalPlane) -> Vec<Hazard> {
    cell.features.iter().filter_map(|f| hazard_of(f, safety_depth_m, plane)).collect()
}

fn bbox_of(points: impl Iterator<Item = EastNorth>) -> [f64; 4] {
    points.fold([f64::MAX, f64::MAX, f64::MIN, f64::MIN], |b, p| {
        [b[0].min(p.east_m), b[1].min(p.north_m), b[2].max(p.east_m), b[3].max(p.north_m)]
    })
}

/// The hazard `f` is for a ship needing `safety_depth_m`, if it is one.
fn hazard_of(f: &Feature, safety_depth_m: f64, plane: &LocalPlane) -> Option<Hazard> {
    let (kind, what) = match f.acronym.as_str() {
        // an area whose least depth is not given is taken as drying, as S-52 shades it
        "DEPARE" | "DRGARE" => match f.number("DRVAL1") {
            Some(d1) if d1 >= safety_depth_m => return None,
            Some(d1) => (HazardKind::Shallow, format!("{} {d1}–{} m", f.acronym, f.attribute("DRVAL2").unwrap_or("?"))),
            None => (HazardKind::Shallow, format!("{} depth unknown", f.acronym)),
        },
        "LNDARE" => (HazardKind::Land, "LNDARE".to_string()),
        "WRECKS" | "OBSTRN" | "UWTROC" => match f.number("VALSOU") {
            Some(d) if d >= safety_depth_m => return None,
            Some(d) => (HazardKind::Danger, format!("{} {d} m", f.acronym)),
            None => (HazardKind::Danger, format!("{} depth unknown", f.acronym)),
        },
        _ => return None,
    };
    let shape = match &f.geometry {
        Geometry::Area(rings) => Shape::Rings(rings.iter().map(|r| r.points.iter().map(|p| plane.to_local(*p)).collect()).collect()),
        Geometry::Point(p) => Shape::Point(plane.to_local(*p)),
        _ => return None,
    };
    let bbox = match &shape {
        Shape::Rings(rings) => bbox_of(rings.iter().flatten().copied()),
        Shape::Point(p) => bbox_of(std::iter::once(*p)),
    };
    Some(Hazard {
        kind,
        feature: f.id,
        what,
        shape,
        bbox,
    })
}

/// Every hazard each leg of `route` meets, leg by leg in the order the ship meets them, for a
/// ship of `beam_m` needing `safety_depth_m`. A leg includes the turn at its last waypoint.
pub fn check_route(cell: &Cell, route: &Route, safety_depth_m: f64, beam_m: f64) -> Vec<Crossing> {
    check_route_of(cell, route, (safety_depth_m, beam_m), &|_| true, None)
}

/// [`check_route`] against the features `keep` keeps, on the parts of the track where
/// `speaks` holds (all of it for `None`): each cell of several checks the water it speaks for.
pub(crate) fn check_route_of(
    cell: &Cell,
    route: &Route,
    (safety_depth_m, beam_m): (f64, f64),
    keep: &dyn Fn(&Feature) -> bool,
    speaks: Option<&dyn Fn(LatLon) -> bool>,
) -> Vec<Crossing> {
    let Some(first) = route.waypoints.first() else { return Vec::new() };
    let plane = LocalPlane::new(first.position);
    let hazards: Vec<Hazard> = cell
        .features
        .iter()
        .filter(|f| keep(f))
        .filter_map(|f| hazard_of(f, safety_depth_m, &plane))
        .collect();
    let half_beam_m = (beam_m / 2.0).max(0.0);
    let mut out = Vec::new();
    for i in 1..route.waypoints.len() {
        let track = leg_track(route, &plane, i);
        let pieces = match speaks {
            None => vec![track],
            Some(speaks) => pieces_where(&track, &|p| speaks(plane.to_latlon(p))),
        };
        let (stbd_m, port_m) = route.leg_xtd_m(i);
        let mut leg: Vec<Crossing> = Vec::new();
        for piece in &pieces {
            for (h, on_track, at) in meet(&hazards, piece, (stbd_m.max(half_beam_m), port_m.max(half_beam_m)), half_beam_m) {
                // a hazard met on several pieces: on the track before in the corridor, else first
                if let Some(c) = leg.iter_mut().find(|c| c.feature == h.feature) {
                    if on_track && !c.on_track {
                        (c.on_track, c.position) = (true, plane.to_latlon(at));
                    }
                    continue;
                }
                leg.push(Crossing {
                    leg: i,
                    on_track,
                    kind: h.kind,
                    cell: cell.info.name.clone(),
                    feature: h.feature,
                    what: h.what.clone(),
                    position: plane.to_latlon(at),
                });
            }
        }
        out.extend(leg);
    }
    sort_as_met(route, &mut out);
    out
}

/// Crossings leg by leg, and along each leg in the order the ship meets them (where the track
/// and the corridor meet at one place, the track first). Before, a leg's were in the chart's
/// feature order, and a navigator read the last shoal of a leg before its first.
pub(crate) fn sort_as_met(route: &Route, crossings: &mut [Crossing]) {
    let along_m = |c: &Crossing| {
        let (Some(from), Some(to)) = (route.waypoints.get(c.leg.wrapping_sub(1)), route.waypoints.get(c.leg)) else {
            return 0.0;
        };
        let plane = LocalPlane::new(from.position);
        let (leg, at) = (plane.to_local(to.position), plane.to_local(c.position));
        (leg.east_m * at.east_m + leg.north_m * at.north_m) / leg.norm_m().max(1e-9)
    };
    crossings.sort_by(|a, b| a.leg.cmp(&b.leg).then(along_m(a).total_cmp(&along_m(b))).then(b.on_track.cmp(&a.on_track)));
}

/// The hazards a track meets: each with whether the hull's swath does (else only the
/// corridor, `xtd_m` starboard and port) and where.
fn meet<'a>(hazards: &'a [Hazard], track: &[EastNorth], xtd_m: (f64, f64), half_beam_m: f64) -> Vec<(&'a Hazard, bool, EastNorth)> {
    let corridors = corridor_quads(track, xtd_m.0, xtd_m.1);
    let hull = corridor_quads(track, half_beam_m, half_beam_m);
    let cb = bbox_of(corridors.iter().flatten().copied());
    let mut found = Vec::new();
    for h in hazards
        .iter()
        .filter(|h| h.bbox[0] <= cb[2] && h.bbox[2] >= cb[0] && h.bbox[1] <= cb[3] && h.bbox[3] >= cb[1])
    {
        let meets = |k: usize, quad: &[EastNorth; 5]| {
            let (a, b) = (track[k], track[k + 1]);
            match &h.shape {
                Shape::Rings(rings) => meets_area(rings, a, b, quad),
                Shape::Point(p) => inside(&[&quad[..]], *p).then_some((segment_distance(*p, a, b) < 0.5, *p)),
            }
        };
        // on the track where the hull's swath meets it, else where the corridor does
        let on_track = hull.iter().enumerate().find_map(|(k, q)| meets(k, q).map(|(_, at)| (true, at)));
        if let Some((on, at)) = on_track.or_else(|| corridors.iter().enumerate().find_map(|(k, q)| meets(k, q))) {
            found.push((h, on, at));
        }
    }
    found
}

/// The runs of `track` where `holds` does, sampled every 50 m at most: each a polyline.
fn pieces_where(track: &[EastNorth], holds: &dyn Fn(EastNorth) -> bool) -> Vec<Vec<EastNorth>> {
    // (the segment each sample lies on, the sample)
    let mut samples = Vec::new();
    for (k, w) in track.windows(2).enumerate() {
        let d = w[1] - w[0];
        let n = (d.norm_m() / 50.0).ceil().max(1.0) as usize;
        samples.extend((0..n).map(|j| (k, w[0] + d * (j as f64 / n as f64))));
    }
    samples.extend(track.last().map(|p| (track.len(), *p)));
    let mut pieces: Vec<Vec<EastNorth>> = Vec::new();
    // a piece keeps the track's own corners and its two ends, not every sample between: a
    // long leg sampled every 50 m would make a corridor of thousands of pieces to check
    let mut run: Vec<(usize, EastNorth)> = Vec::new();
    for (k, p) in samples {
        if holds(p) {
            match run.as_slice() {
                [.., (a, _), (b, _)] if *a == k && *b == k => *run.last_mut().unwrap() = (k, p),
                _ => run.push((k, p)),
            }
        } else if !run.is_empty() {
            pieces.push(std::mem::take(&mut run).into_iter().map(|(_, p)| p).collect());
        }
    }
    pieces.push(run.into_iter().map(|(_, p)| p).collect());
    pieces.retain(|r| r.len() >= 2);
    pieces
}

/// The largest step round a turn's arc, degrees.
const ARC_STEP_DEG: f64 = 3.0;

/// The turn at waypoint `k` (not the first or last) on its radius: the arc from where it leaves
/// the leg arriving to where it joins the leg leaving, each at most halfway along its leg (a
/// radius too large for the legs is made smaller so). `None` for no radius or no turn.
fn turn_arc(route: &Route, plane: &LocalPlane, k: usize) -> Option<Vec<EastNorth>> {
    let w = &route.waypoints;
    if k == 0 || k + 1 >= w.len() {
        return None;
    }
    let radius_m = w[k].radius_nm.filter(|r| *r > 0.0)? * crate::core::geo::NM_M;
    let (a, p, b) = (
        plane.to_local(w[k - 1].position),
        plane.to_local(w[k].position),
        plane.to_local(w[k + 1].position),
    );
    let (din, dout) = (p - a, b - p);
    let (lin, lout) = (din.norm_m(), dout.norm_m());
    if lin < 1.0 || lout < 1.0 {
        return None;
    }
    let (uin, uout) = (din * (1.0 / lin), dout * (1.0 / lout));
    let cross = uin.east_m * uout.north_m - uin.north_m * uout.east_m;
    let turn_rad = cross.atan2(uin.east_m * uout.east_m + uin.north_m * uout.north_m);
    if turn_rad.abs() < 1e-3 {
        return None;
    }
    let half_tan = (turn_rad.abs() / 2.0).tan();
    let tangent_m = (radius_m * half_tan).min(lin / 2.0).min(lout / 2.0);
    // the radius that fits the legs
    let sailed_radius_m = tangent_m / half_tan;
    let start = p - uin * tangent_m;
    // the centre lies to port of the leg arriving for a turn to port (counter-clockwise)
    let side = turn_rad.signum();
    let centre = start + EastNorth::new(-uin.north_m, uin.east_m) * (sailed_radius_m * side);
    let steps = (turn_rad.abs().to_degrees() / ARC_STEP_DEG).ceil().max(1.0) as usize;
    let from = start - centre;
    Some(
        (0..=steps)
            .map(|s| {
                let t = turn_rad * s as f64 / steps as f64;
                let (sin, cos) = t.sin_cos();
                centre + EastNorth::new(from.east_m * cos - from.north_m * sin, from.east_m * sin + from.north_m * cos)
            })
            .collect(),
    )
}

/// The track of leg `i` as sailed: from the end of the turn at its first waypoint (or the
/// waypoint) to the start of the turn at its last, then round that turn.
pub(crate) fn leg_track(route: &Route, plane: &LocalPlane, i: usize) -> Vec<EastNorth> {
    let start = turn_arc(route, plane, i - 1)
        .and_then(|arc| arc.last().copied())
        .unwrap_or_else(|| plane.to_local(route.waypoints[i - 1].position));
    let mut track = vec![start];
    match turn_arc(route, plane, i) {
        Some(arc) => track.extend(arc),
        None => track.push(plane.to_local(route.waypoints[i].position)),
    }
    // two turns each taking half the leg meet in its middle: one point there, not two a
    // hair apart (a segment of no length has no direction to offset the corridor by)
    track.dedup_by(|b, a| (*b - *a).norm_m() < 1e-3);
    track
}

/// The corridor of a track, `stbd_m` and `port_m` either side: a quadrangle (closed) for each
/// segment, mitred at the joints so that round a turn they meet without gap or overlap.
pub(crate) fn corridor_quads(track: &[EastNorth], stbd_m: f64, port_m: f64) -> Vec<[EastNorth; 5]> {
    let right = |a: EastNorth, b: EastNorth| {
        let d = b - a;
        let len = d.norm_m().max(1e-9);
        EastNorth::new(d.north_m / len, -d.east_m / len)
    };
    let n = track.len();
    // the offset direction at each point of the track, scaled so that it reaches the offset
    // lines of both segments meeting there
    let offsets: Vec<EastNorth> = (0..n)
        .map(|k| {
            let before = (k > 0).then(|| right(track[k - 1], track[k]));
            let after = (k + 1 < n).then(|| right(track[k], track[k + 1]));
            match (before, after) {
                (Some(r1), Some(r2)) => {
                    let m = r1 + r2;
                    let m2 = m.east_m * m.east_m + m.north_m * m.north_m;
                    // nearly a reversal: no mitre, the segment's own offset
                    if m2 < 0.1 { r2 } else { m * (2.0 / m2) }
                }
                (Some(r), None) | (None, Some(r)) => r,
                (None, None) => EastNorth::default(),
            }
        })
        .collect();
    (0..n.saturating_sub(1))
        .map(|k| {
            let (a, b) = (track[k], track[k + 1]);
            let (oa, ob) = (offsets[k], offsets[k + 1]);
            [a + oa * stbd_m, b + ob * stbd_m, b - ob * port_m, a - oa * port_m, a + oa * stbd_m]
        })
        .collect()
}

pub(crate) fn corridor(a: EastNorth, b: EastNorth, stbd_m: f64, port_m: f64) -> [EastNorth; 5] {
    corridor_quads(&[a, b], stbd_m, port_m)[0]
}

/// Whether the track (then the corridor) meets the area, and where.
pub(crate) fn meets_area(rings: &[Vec<EastNorth>], a: EastNorth, b: EastNorth, corridor: &[EastNorth; 5]) -> Option<(bool, EastNorth)> {
    if inside(rings, a) {
        return Some((true, a));
    }
    let first_crossing = rings
        .iter()
        .flat_map(|r| r.windows(2))
        .filter_map(|s| intersection(a, b, s[0], s[1]))
        .min_by(|x, y| x.0.total_cmp(&y.0));
    if let Some((_, p)) = first_crossing {
        return Some((true, p));
    }
    // the corridor: an area vertex inside it, or one of its edges across the area's
    let vertex = rings
        .iter()
        .flatten()
        .filter(|p| inside(&[&corridor[..]], **p))
        .min_by(|x, y| segment_distance(**x, a, b).total_cmp(&segment_distance(**y, a, b)));
    if let Some(p) = vertex {
        return Some((false, *p));
    }
    corridor
        .windows(2)
        .find_map(|e| rings.iter().flat_map(|r| r.windows(2)).find_map(|s| intersection(e[0], e[1], s[0], s[1])))
        .map(|(_, p)| (false, p))
}

/// Even-odd rule over all rings (holes included).
pub(super) fn inside<R: AsRef<[EastNorth]>>(rings: &[R], p: EastNorth) -> bool {
    let mut c = false;
    for r in rings {
        for s in r.as_ref().windows(2) {
            let (u, v) = (s[0], s[1]);
            if (u.north_m > p.north_m) != (v.north_m > p.north_m) {
                let x = u.east_m + (p.north_m - u.north_m) / (v.north_m - u.north_m) * (v.east_m - u.east_m);
                if p.east_m < x {
                    c = !c;
                }
            }
        }
    }
    c
}

/// Where segment a–b meets c–d: the fraction along a–b and the point.
fn intersection(a: EastNorth, b: EastNorth, c: EastNorth, d: EastNorth) -> Option<(f64, EastNorth)> {
    let (r, s) = (b - a, d - c);
    let den = r.east_m * s.north_m - r.north_m * s.east_m;
    if den.abs() < 1e-12 {
        return None;
    }
    let q = c - a;
    let t = (q.east_m * s.north_m - q.north_m * s.east_m) / den;
    let u = (q.east_m * r.north_m - q.north_m * r.east_m) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then(|| (t, a + r * t))
}

pub(crate) fn segment_distance(p: EastNorth, a: EastNorth, b: EastNorth) -> f64 {
    let d = b - a;
    let len2 = d.east_m * d.east_m + d.north_m * d.north_m;
    let t = if len2 > 0.0 {
        (((p - a).east_m * d.east_m + (p - a).north_m * d.north_m) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + d * t)).norm_m()
}

#[cfg(test)]
#[path = "route_check_tests.rs"]
mod tests;
