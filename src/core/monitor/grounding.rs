//! Anti-grounding: the look-ahead's predicted track against the ENC, beyond the paper and as
//! ECDIS does it (IEC 61174's "crossing safety contour" and "area with special conditions").
//!
//! From the ship's position along COG at SOG up to the look-ahead horizon, the track is sampled
//! every [`STEP_M`] against the cell's skin of the earth: water whose least depth (DRVAL1) is
//! less than the safety contour (or not given), or land, is a hazard where the first sample
//! meets it. A danger — a wreck, rock or obstruction, a point or an area (a fish haven, a foul
//! area), with less water over it than the safety contour or unknown — is a hazard where the
//! track first passes within [`DANGER_MARGIN_M`] of it. The dangers are classified as the route
//! check classifies them ([`crate::core::enc::route_check`]). What is shallower than the
//! navigator's safety contour is unsafe, as S-52 compares it; the line drawn for it is where
//! the chart's depth areas cross it.
//! Outside the cell's coverage nothing is known, and nothing is said.

use crate::core::enc::Cell;
use crate::core::enc::route_check::{self, Hazard, HazardKind, Shape};
use crate::core::enc::seabed::{Seabed, SeabedIndex};
use crate::core::geo::{EastNorth, LatLon, LocalPlane, rhumb_direct};
use serde::Serialize;
use std::sync::Arc;

/// The predicted track is sampled this often, metres (less than the narrowest shoal that
/// matters at 1:80 000 or larger).
pub const STEP_M: f64 = 20.0;
/// An isolated danger passed closer than this is a hazard, metres.
pub const DANGER_MARGIN_M: f64 = 100.0;

/// The first hazard on the predicted track.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroundingHazard {
    pub kind: HazardKind,
    /// Seconds from now at the predicted speed.
    pub in_s: f64,
    pub position: LatLon,
    /// The feature's record id and what it is ("DEPARE 3.6–5.4 m", "WRECKS 2.1 m").
    pub feature: u32,
    pub what: String,
}

/// A route check: the hazards met, and what could not be checked. Clear only when all three
/// are empty.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RouteCheck {
    pub crossings: Vec<route_check::Crossing>,
    /// Legs with a part the chart does not cover: not checked there.
    pub uncharted: Vec<crate::core::enc::cell_set::UnchartedLeg>,
    /// What was skipped reading the chart (cut short, records skipped, updates missing): the
    /// check may lack a hazard.
    pub chart_problems: Vec<String>,
}

impl RouteCheck {
    /// Nothing met, and everything checked.
    pub fn clear(&self) -> bool {
        self.crossings.is_empty() && self.uncharted.is_empty() && self.chart_problems.is_empty()
    }
}

/// The chart and the safety contour the predicted track is checked against.
#[derive(Debug, Clone)]
pub struct AntiGrounding {
    cell: Arc<Cell>,
    seabed: Arc<SeabedIndex>,
    /// The navigator's: what is shallower is unsafe (S-52 compares the mariner's value; the
    /// line drawn is where the chart's areas cross it, its next deeper contour).
    safety_contour_m: f64,
    /// Own ship's beam, for the route check's swath.
    beam_m: f64,
    /// The dangers, in a plane tangent at the cell's centre.
    plane: LocalPlane,
    dangers: Vec<Hazard>,
}

impl AntiGrounding {
    pub fn new(cell: Arc<Cell>, seabed: Arc<SeabedIndex>, safety_contour_m: f64) -> Self {
        let centre = cell.bounds().map_or(LatLon::new(0.0, 0.0), |(sw, ne)| {
            LatLon::new((sw.lat_deg + ne.lat_deg) / 2.0, (sw.lon_deg + ne.lon_deg) / 2.0)
        });
        let plane = LocalPlane::new(centre);
        let dangers = route_check::hazards(&cell, safety_contour_m, &plane)
            .into_iter()
            .filter(|h| h.kind == HazardKind::Danger)
            .collect();
        AntiGrounding {
            cell,
            seabed,
            safety_contour_m,
            beam_m: 0.0,
            plane,
            dangers,
        }
    }

    /// The same, for a ship of this beam (the route check's swath).
    pub fn with_beam_m(self, beam_m: f64) -> Self {
        AntiGrounding { beam_m, ..self }
    }

    /// The same chart for another safety contour (the navigator changed it).
    pub fn for_safety_contour(&self, safety_contour_m: f64) -> Self {
        Self::new(self.cell.clone(), self.seabed.clone(), safety_contour_m).with_beam_m(self.beam_m)
    }

    pub fn safety_contour_m(&self) -> f64 {
        self.safety_contour_m
    }

    /// IEC 61174's route check of `route` against this chart at the contour checked against,
    /// with the legs the chart does not cover and what it lacks, if it was not read whole.
    pub fn route_check(&self, route: &crate::core::route::Route) -> RouteCheck {
        RouteCheck {
            crossings: route_check::check_route(&self.cell, route, self.safety_contour_m, self.beam_m),
            uncharted: crate::core::enc::cell_set::legs_outside_cell(&self.cell, route),
            chart_problems: self.cell.notes.clone(),
        }
    }

    /// The first hazard on the track from `from` along `cog_deg` at `speed_ms` for `horizon_s`.
    pub fn check(&self, from: LatLon, cog_deg: f64, speed_ms: f64, horizon_s: f64) -> Option<GroundingHazard> {
        let length_m = speed_ms.max(0.0) * horizon_s;
        if length_m < 1.0 {
            return None;
        }
        let steps = (length_m / STEP_M).ceil() as usize;
        let area = (0..=steps).find_map(|k| {
            let along_m = (k as f64 * STEP_M).min(length_m);
            let p = rhumb_direct(from, cog_deg, along_m);
            let (kind, feature, what) = match self.seabed.at(p) {
                Seabed::Land { feature } => (HazardKind::Land, feature, "LNDARE".to_string()),
                Seabed::Depth {
                    feature,
                    class,
                    drval1_m,
                    drval2_m,
                } if drval1_m.is_none_or(|d1| d1 < self.safety_contour_m) => {
                    let d2 = drval2_m.map_or("?".into(), |d| format!("{d}"));
                    let what = drval1_m.map_or(format!("{class} depth unknown"), |d1| format!("{class} {d1}–{d2} m"));
                    (HazardKind::Shallow, feature, what)
                }
                _ => return None,
            };
            Some(GroundingHazard {
                kind,
                in_s: along_m / speed_ms,
                position: p,
                feature,
                what,
            })
        });
        let danger = self.first_danger(from, cog_deg, length_m).map(|(along_m, h, at)| GroundingHazard {
            kind: HazardKind::Danger,
            in_s: along_m / speed_ms,
            position: self.plane.to_latlon(at),
            feature: h.feature,
            what: h.what.clone(),
        });
        match (area, danger) {
            (Some(a), Some(d)) => Some(if d.in_s < a.in_s { d } else { a }),
            (a, d) => a.or(d),
        }
    }

    /// The first danger the track passes within the margin of: how far along, which, where.
    fn first_danger(&self, from: LatLon, cog_deg: f64, length_m: f64) -> Option<(f64, &Hazard, EastNorth)> {
        let a = self.plane.to_local(from);
        let dir = EastNorth::from_polar(1.0, cog_deg);
        let b = a + dir * length_m;
        let ahead = |p: EastNorth| (p - a).east_m * dir.east_m + (p - a).north_m * dir.north_m;
        let along = |p: EastNorth| ahead(p).max(0.0);
        let band = route_check::corridor(a, b, DANGER_MARGIN_M, DANGER_MARGIN_M);
        self.dangers
            .iter()
            .filter_map(|h| match &h.shape {
                // one astern is passed already
                Shape::Point(p) => (ahead(*p) >= 0.0 && route_check::segment_distance(*p, a, b) <= DANGER_MARGIN_M).then_some((along(*p), h, *p)),
                Shape::Rings(rings) => route_check::meets_area(rings, a, b, &band).map(|(_, at)| (along(at), h, at)),
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::enc::tests::cell_path;
    use crate::core::geo::{KN_MS, geodesic_inverse};

    fn anti_grounding(safety_m: f64) -> (Arc<Cell>, AntiGrounding) {
        let cell = Arc::new(Cell::open(&cell_path()).unwrap());
        let seabed = Arc::new(SeabedIndex::new(&cell));
        let ag = AntiGrounding::new(cell.clone(), seabed, safety_m);
        (cell, ag)
    }

    /// Ground truth from the chart itself: down the main channel (10.9 m and deeper) nothing is
    /// met for a 10 m safety contour; steering west out of it at 12 kn meets the edge of water
    /// shallower than 10 m (the 9.1–10.9 m area). Where the chart's water first
    /// gets shallower along the track is found here by stepping a metre at a time through the
    /// seabed index, apart from the check's own 20 m samples.
    #[test]
    fn a_track_out_of_the_channel_meets_the_safety_contour_where_the_chart_says() {
        let (_, ag) = anti_grounding(10.0);
        let channel = LatLon::new(38.75, -76.44);
        let speed = 12.0 * KN_MS;
        assert_eq!(ag.check(channel, 180.0, speed, 900.0), None, "south down the channel");
        let west = ag.check(channel, 270.0, speed, 1800.0).expect("the western shore");
        assert_eq!(west.kind, HazardKind::Shallow, "{west:?}");
        let edge_m = (0..20_000)
            .map(|m| m as f64)
            .find(|m| ag.seabed.least_depth_m(rhumb_direct(channel, 270.0, *m)).is_none_or(|d| d < 10.0))
            .unwrap();
        let found_m = west.in_s * speed;
        assert!(
            found_m >= edge_m && found_m < edge_m + STEP_M,
            "found at {found_m:.0} m, the edge at {edge_m:.0} m"
        );
        assert!(ag.seabed.least_depth_m(west.position).is_none_or(|d| d < 10.0));
        assert!((geodesic_inverse(channel, west.position).distance_m - found_m).abs() < 1.0);
        // a ship needing 5 m may go further west before it is warned
        let shallow_ship = ag.for_safety_contour(5.0);
        let later = shallow_ship.check(channel, 270.0, speed, 1800.0).expect("the shore");
        assert!(later.in_s > west.in_s, "{later:?} vs {west:?}");
        // a horizon short of the edge sees nothing
        assert_eq!(ag.check(channel, 270.0, speed, (edge_m - 1.0) / speed), None);
    }

    /// The fish haven OBSTRN 3479, an area with 4.5 m over it in the 10.9 m channel, is a
    /// danger to a ship needing 5 m when the track runs into it.
    #[test]
    fn an_area_danger_on_the_track_is_a_hazard_where_the_track_reaches_it() {
        let (cell, ag) = anti_grounding(5.0);
        let haven = cell.features.iter().find(|f| f.id == 3479).unwrap();
        let crate::core::enc::Geometry::Area(rings) = &haven.geometry else {
            panic!("{haven:?}")
        };
        let inside = rings[0].points.iter().fold((0.0, 0.0), |(la, lo), p| (la + p.lat_deg, lo + p.lon_deg));
        let n = rings[0].points.len() as f64;
        let centre = LatLon::new(inside.0 / n, inside.1 / n);
        let start = rhumb_direct(centre, 180.0, 3000.0);
        let hit = ag.check(start, 0.0, 10.0 * KN_MS, 900.0).expect("the fish haven");
        assert_eq!((hit.kind, hit.feature), (HazardKind::Danger, 3479), "{hit:?}");
        assert!(hit.what.contains("4.5"), "{hit:?}");
        // a ship needing 4.6 m does not pass over its 4.5 m; one needing 4 m does, though the
        // chart's contour drawn for it is 5.4 m: the ship's own need decides
        assert_eq!(ag.for_safety_contour(4.6).check(start, 0.0, 10.0 * KN_MS, 900.0).map(|h| h.feature), Some(3479));
        assert!(
            ag.for_safety_contour(4.0)
                .check(start, 0.0, 10.0 * KN_MS, 900.0)
                .is_none_or(|h| h.feature != 3479)
        );
    }

    #[test]
    fn an_isolated_danger_near_the_track_is_a_hazard_at_its_own_position() {
        let (cell, ag) = anti_grounding(10.0);
        // a charted wreck or obstruction with less than 10 m over it, in deeper water
        let (f, at) = cell
            .features
            .iter()
            .filter(|f| matches!(f.acronym.as_str(), "WRECKS" | "OBSTRN" | "UWTROC"))
            .filter(|f| f.number("VALSOU").is_some_and(|d| d < 10.0))
            .find_map(|f| match f.geometry {
                crate::core::enc::Geometry::Point(p) if ag.seabed.least_depth_m(p).is_some_and(|d| d >= 10.9) => Some((f, p)),
                _ => None,
            })
            .expect("a danger in deep water");
        // approach it from 1 km south, passing 60 m to its west: a hazard; passing 200 m west: none
        let speed = 10.0 * KN_MS;
        let start = |west_m: f64| rhumb_direct(rhumb_direct(at, 180.0, 1000.0), 270.0, west_m);
        let near = ag.check(start(60.0), 0.0, speed, 600.0).expect("the danger");
        assert_eq!((near.kind, near.feature), (HazardKind::Danger, f.id), "{near:?}");
        assert!((near.in_s * speed - 1000.0).abs() < 5.0, "{near:?}");
        let clear = ag.check(start(200.0), 0.0, speed, 600.0);
        assert!(clear.as_ref().is_none_or(|h| h.feature != f.id), "{clear:?}");
    }

    /// The route check the monitor shows is clear only when all of the route was checked: the
    /// test route down the channel is clear against the whole cell; a route off Newfoundland
    /// (not on this cell) and the channel route against the cell cut short are not.
    #[test]
    fn the_route_check_is_clear_only_where_the_chart_covers_all_of_a_whole_route() {
        let read = |p: &str| crate::core::route::read_route(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(p)).unwrap();
        let (channel, far) = (read("tests/data/s57/chesapeake_main_channel.rtz"), read("tests/data/rtz/DefaultWaypoint.rtz"));
        let (_, ag) = anti_grounding(4.0);
        let whole = ag.route_check(&channel);
        assert!(whole.clear(), "{whole:?}");
        let off = ag.route_check(&far);
        assert!(!off.clear() && off.crossings.is_empty() && !off.uncharted.is_empty(), "{off:?}");
        let dir = tempfile::tempdir().unwrap();
        let cut = dir.path().join("US4MD81M.000");
        let data = std::fs::read(cell_path()).unwrap();
        std::fs::write(&cut, &data[..data.len() * 9 / 10]).unwrap();
        let cell = Arc::new(Cell::open(&cut).unwrap());
        let damaged = AntiGrounding::new(cell.clone(), Arc::new(SeabedIndex::new(&cell)), 4.0).route_check(&channel);
        assert!(!damaged.clear() && damaged.chart_problems[0].contains("truncated"), "{damaged:?}");
    }
}
