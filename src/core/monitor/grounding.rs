//! Anti-grounding: the look-ahead's predicted track against the ENC, beyond the paper and as
//! ECDIS does it (IEC 61174's "crossing safety contour" and "area with special conditions").
//!
//! From the ship's position along COG at SOG up to the look-ahead horizon, the track is sampled
//! every [`STEP_M`] against the cell's skin of the earth: water whose least depth (DRVAL1) is
//! less than the safety contour, or land, is a hazard where the first sample meets it. An
//! isolated danger — a wreck, rock or obstruction with less water over it than the safety
//! contour (or unknown) — is a hazard where the track passes within [`DANGER_MARGIN_M`] of it.
//! Outside the cell's coverage nothing is known, and nothing is said.

use crate::core::enc::route_check::HazardKind;
use crate::core::enc::seabed::{Seabed, SeabedIndex};
use crate::core::enc::{Cell, Geometry};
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

#[derive(Debug, Clone, Copy)]
struct Danger {
    position: LatLon,
    feature: u32,
    depth_m: Option<f64>,
    class: &'static str,
}

/// The chart and the safety contour the predicted track is checked against.
#[derive(Debug, Clone)]
pub struct AntiGrounding {
    cell: Arc<Cell>,
    seabed: Arc<SeabedIndex>,
    safety_contour_m: f64,
    dangers: Vec<Danger>,
}

impl AntiGrounding {
    pub fn new(cell: Arc<Cell>, seabed: Arc<SeabedIndex>, safety_contour_m: f64) -> Self {
        let dangers = cell
            .features
            .iter()
            .filter_map(|f| {
                let class = match f.acronym.as_str() {
                    "WRECKS" => "WRECKS",
                    "UWTROC" => "UWTROC",
                    "OBSTRN" => "OBSTRN",
                    _ => return None,
                };
                let Geometry::Point(position) = f.geometry else { return None };
                let depth_m = f.number("VALSOU");
                depth_m.is_none_or(|d| d < safety_contour_m).then_some(Danger {
                    position,
                    feature: f.id,
                    depth_m,
                    class,
                })
            })
            .collect();
        AntiGrounding {
            cell,
            seabed,
            safety_contour_m,
            dangers,
        }
    }

    /// The same chart for another safety contour (the navigator changed it).
    pub fn for_safety_contour(&self, safety_contour_m: f64) -> Self {
        Self::new(self.cell.clone(), self.seabed.clone(), safety_contour_m)
    }

    pub fn safety_contour_m(&self) -> f64 {
        self.safety_contour_m
    }

    /// IEC 61174's route check of `route` against this chart at this safety contour.
    pub fn route_check(&self, route: &crate::core::route::Route) -> Vec<crate::core::enc::route_check::Crossing> {
        crate::core::enc::route_check::check_route(&self.cell, route, self.safety_contour_m)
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
                    drval1_m: Some(d1),
                    drval2_m,
                } if d1 < self.safety_contour_m => {
                    let d2 = drval2_m.map_or("?".into(), |d| format!("{d}"));
                    (HazardKind::Shallow, feature, format!("{class} {d1}–{d2} m"))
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
        let plane = LocalPlane::new(from);
        let dir = EastNorth::from_polar(1.0, cog_deg);
        let danger = self
            .dangers
            .iter()
            .filter_map(|d| {
                let q = plane.to_local(d.position);
                let along_m = q.east_m * dir.east_m + q.north_m * dir.north_m;
                let off_m = (q.east_m * dir.north_m - q.north_m * dir.east_m).abs();
                ((0.0..=length_m).contains(&along_m) && off_m <= DANGER_MARGIN_M).then_some((along_m, d))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(along_m, d)| GroundingHazard {
                kind: HazardKind::Danger,
                in_s: along_m / speed_ms,
                position: d.position,
                feature: d.feature,
                what: d.depth_m.map_or(format!("{} depth unknown", d.class), |v| format!("{} {v} m", d.class)),
            });
        match (area, danger) {
            (Some(a), Some(d)) => Some(if d.in_s < a.in_s { d } else { a }),
            (a, d) => a.or(d),
        }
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
    /// met at 9 m; steering west out of it at 12 kn meets the 9.1 m area's edge, then land. The
    /// time given is the distance to that edge, measured independently along the track.
    #[test]
    fn a_track_out_of_the_channel_meets_the_safety_contour_where_the_chart_says() {
        let (_, ag) = anti_grounding(10.0);
        let channel = LatLon::new(38.75, -76.44);
        let speed = 12.0 * KN_MS;
        assert_eq!(ag.check(channel, 180.0, speed, 900.0), None, "south down the channel");
        let west = ag.check(channel, 270.0, speed, 1800.0).expect("the western shore");
        assert_eq!(west.kind, HazardKind::Shallow, "{west:?}");
        assert!(west.what.starts_with("DEPARE 9.1") || west.what.starts_with("DEPARE 5.4"), "{west:?}");
        // the sample before the hazard is still deep water, the hazard's position is not
        let before = rhumb_direct(channel, 270.0, west.in_s * speed - STEP_M);
        assert!(ag.seabed.least_depth_m(before).is_some_and(|d| d >= 10.0));
        assert!(ag.seabed.least_depth_m(west.position).is_some_and(|d| d < 10.0));
        let d = geodesic_inverse(channel, west.position).distance_m;
        assert!((d - west.in_s * speed).abs() < 1.0, "{d} m");
        // a ship needing 5 m may go further west before it is warned
        let shallow_ship = ag.for_safety_contour(5.0);
        let later = shallow_ship.check(channel, 270.0, speed, 1800.0).expect("the shore");
        assert!(later.in_s > west.in_s, "{later:?} vs {west:?}");
        // a horizon short of the edge sees nothing
        assert_eq!(ag.check(channel, 270.0, speed, west.in_s - 10.0), None);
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
                Geometry::Point(p) if ag.seabed.least_depth_m(p).is_some_and(|d| d >= 10.9) => Some((f, p)),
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
}
