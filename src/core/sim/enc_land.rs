//! What a drill on an ENC takes from the cell for its radar: the buoys and beacons (point
//! echoes) and the structures that echo as land — piers, breakwaters, bridges — beside the land
//! areas.

use crate::core::enc::{Cell, Geometry};
use crate::core::geo::{EastNorth, LocalPlane};

/// The positions of a cell's buoys and beacons in `plane`.
pub(super) fn aids_to_navigation(cell: &Cell, plane: &LocalPlane) -> Vec<EastNorth> {
    cell.features
        .iter()
        .filter(|f| f.acronym.starts_with("BOY") || f.acronym.starts_with("BCN"))
        .filter_map(|f| match f.geometry {
            Geometry::Point(p) => Some(plane.to_local(p)),
            _ => None,
        })
        .collect()
}

/// The chart's shoreline constructions, bridges, pontoons, hulks and dykes as lines in `plane`:
/// what the radar sees as land besides the land areas (a pier, a breakwater, a bridge's deck),
/// and what the tracker must not take for ships. An area structure gives its outline.
pub(super) fn structures(cell: &Cell, plane: &LocalPlane) -> Vec<Vec<EastNorth>> {
    let mut out = Vec::new();
    for f in cell
        .features
        .iter()
        .filter(|f| matches!(f.acronym.as_str(), "SLCONS" | "BRIDGE" | "PONTON" | "HULKES" | "DYKCON"))
    {
        match &f.geometry {
            Geometry::Line(parts) => out.extend(parts.iter().map(|l| l.iter().map(|p| plane.to_local(*p)).collect())),
            Geometry::Area(rings) => out.extend(rings.iter().map(|r| r.points.iter().map(|p| plane.to_local(*p)).collect())),
            _ => {}
        }
    }
    out
}
