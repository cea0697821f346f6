//! What lies under a position: the depth area (DEPARE), dredged area (DRGARE) or land area
//! (LNDARE) holding it — the skin of the earth, which in a well-formed cell covers the cell once
//! (S-57 Appendix B.1, group 1), so the first area found holding the point is the answer.
//!
//! Areas are kept in a plane tangent at the cell's centre with an R-tree of their bounding
//! boxes, so a query tests the few areas whose box holds the point. A cell is a degree or so
//! across, where the plane bends its straight edges by centimetres.

use super::route_check::inside;
use super::{Cell, Geometry};
use crate::core::geo::{EastNorth, LatLon, LocalPlane};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{AABB, RTree};

/// The area a position is in.
#[derive(Debug, Clone, PartialEq)]
pub enum Seabed {
    /// A depth or dredged area, with its range of depths, metres (DRVAL1 may be negative:
    /// drying).
    Depth {
        feature: u32,
        /// `DEPARE` or `DRGARE`.
        class: &'static str,
        drval1_m: Option<f64>,
        drval2_m: Option<f64>,
    },
    Land {
        feature: u32,
    },
    /// Outside every area of the cell's skin of the earth.
    None,
}

#[derive(Debug)]
struct Area {
    seabed: Seabed,
    rings: Vec<Vec<EastNorth>>,
}

/// The skin-of-the-earth areas of a cell, indexed.
#[derive(Debug)]
pub struct SeabedIndex {
    plane: LocalPlane,
    areas: Vec<Area>,
    tree: RTree<GeomWithData<Rectangle<[f64; 2]>, usize>>,
}

impl SeabedIndex {
    pub fn new(cell: &Cell) -> Self {
        let centre = cell.bounds().map_or(LatLon::new(0.0, 0.0), |(sw, ne)| {
            LatLon::new((sw.lat_deg + ne.lat_deg) / 2.0, (sw.lon_deg + ne.lon_deg) / 2.0)
        });
        let plane = LocalPlane::new(centre);
        let mut areas = Vec::new();
        for f in &cell.features {
            let Geometry::Area(rings) = &f.geometry else { continue };
            let seabed = match f.acronym.as_str() {
                "LNDARE" => Seabed::Land { feature: f.id },
                "DEPARE" | "DRGARE" => Seabed::Depth {
                    feature: f.id,
                    class: if f.acronym == "DEPARE" { "DEPARE" } else { "DRGARE" },
                    drval1_m: f.number("DRVAL1"),
                    drval2_m: f.number("DRVAL2"),
                },
                _ => continue,
            };
            let rings = rings.iter().map(|r| r.points.iter().map(|p| plane.to_local(*p)).collect()).collect();
            areas.push(Area { seabed, rings });
        }
        let boxes = areas
            .iter()
            .enumerate()
            .filter_map(|(i, a)| {
                let mut pts = a.rings.iter().flatten();
                let first = pts.next()?;
                let (lo, hi) = pts.fold(([first.east_m, first.north_m], [first.east_m, first.north_m]), |(lo, hi), p| {
                    ([lo[0].min(p.east_m), lo[1].min(p.north_m)], [hi[0].max(p.east_m), hi[1].max(p.north_m)])
                });
                Some(GeomWithData::new(Rectangle::from_corners(lo, hi), i))
            })
            .collect();
        SeabedIndex {
            plane,
            areas,
            tree: RTree::bulk_load(boxes),
        }
    }

    /// The area holding `p`: land before water where a damaged cell has both.
    pub fn at(&self, p: LatLon) -> Seabed {
        let q = self.plane.to_local(p);
        let mut found: Option<&Seabed> = None;
        for hit in self.tree.locate_in_envelope_intersecting(&AABB::from_point([q.east_m, q.north_m])) {
            let a = &self.areas[hit.data];
            if inside(&a.rings, q) {
                if matches!(a.seabed, Seabed::Land { .. }) {
                    return a.seabed.clone();
                }
                found.get_or_insert(&a.seabed);
            }
        }
        found.cloned().unwrap_or(Seabed::None)
    }

    /// The shallowest charted depth at `p` (DRVAL1), metres: `None` on land, off the cell, or in
    /// an area without one.
    pub fn least_depth_m(&self, p: LatLon) -> Option<f64> {
        match self.at(p) {
            Seabed::Depth { drval1_m, .. } => drval1_m,
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::enc::tests::cell_path;

    /// S-58's check: no sounding is shallower than the least depth of its area. A deeper one
    /// is allowed — contours are generalised to the deep side (shoal bias) — but is rare.
    /// Before the rings were joined by their end nodes, 593 of 3 326 soundings failed this.
    #[test]
    fn no_sounding_is_shallower_than_the_depth_area_it_lies_in() {
        let cell = Cell::open(&cell_path()).unwrap();
        let index = SeabedIndex::new(&cell);
        let (mut n, mut deeper) = (0, 0);
        for f in cell.of_class("SOUNDG") {
            let Geometry::Soundings(s) = &f.geometry else { continue };
            for (p, depth_m) in s {
                n += 1;
                let Seabed::Depth { drval1_m, drval2_m, .. } = index.at(*p) else {
                    panic!("sounding {depth_m} m at {p:?} is in no depth area: {:?}", index.at(*p));
                };
                // soundings and contours are charted to the decimetre
                let least = drval1_m.unwrap_or(f64::MIN);
                assert!(*depth_m >= least - 0.05, "sounding {depth_m} m at {p:?} in an area from {least} m");
                deeper += usize::from(*depth_m > drval2_m.unwrap_or(f64::MAX) + 0.05);
            }
        }
        assert!(n > 3000, "{n} soundings");
        assert!(deeper * 10 < n, "{deeper} of {n} soundings deeper than their area");
    }
}
