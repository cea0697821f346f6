//! Several cells at once: the chart a navigator has is a folio of cells of different scales
//! that overlap — an approach cell at 1:20 000 inside a coastal one at 1:80 000. Where cells
//! overlap, the one of the largest scale (smallest 1:N, its compilation scale) speaks for the
//! place, as S-52 (§10.1.4) asks of a display: its features are drawn there and the smaller
//! scale's are not, and a depth or a hazard there is the larger scale's.
//!
//! A cell's coverage is its M_COVR areas of CATCOV 1 ("coverage available"), less those of
//! CATCOV 2; a cell without M_COVR is taken to cover its features' extent.

use super::seabed::{Seabed, SeabedIndex};
use super::{Cell, Geometry, route_check::inside};
use crate::core::geo::{EastNorth, LatLon, LocalPlane};
use std::sync::Arc;

#[derive(Debug)]
struct Coverage {
    plane: LocalPlane,
    /// Each area covered, its rings in `plane`, and the areas not covered.
    covered: Vec<Vec<Vec<EastNorth>>>,
    not_covered: Vec<Vec<Vec<EastNorth>>>,
    /// South-west and north-east corners, degrees.
    bounds: (LatLon, LatLon),
}

impl Coverage {
    fn of(cell: &Cell) -> Coverage {
        let bounds = cell.bounds().unwrap_or((LatLon::new(0.0, 0.0), LatLon::new(0.0, 0.0)));
        let centre = LatLon::new((bounds.0.lat_deg + bounds.1.lat_deg) / 2.0, (bounds.0.lon_deg + bounds.1.lon_deg) / 2.0);
        let plane = LocalPlane::new(centre);
        let (mut covered, mut not_covered) = (Vec::new(), Vec::new());
        for f in cell.of_class("M_COVR") {
            let Geometry::Area(rings) = &f.geometry else { continue };
            let local: Vec<Vec<EastNorth>> = rings.iter().map(|r| r.points.iter().map(|p| plane.to_local(*p)).collect()).collect();
            match f.attribute("CATCOV").map(str::trim) {
                Some("2") => not_covered.push(local),
                _ => covered.push(local),
            }
        }
        Coverage {
            plane,
            covered,
            not_covered,
            bounds,
        }
    }

    fn holds(&self, p: LatLon) -> bool {
        let (sw, ne) = self.bounds;
        let in_box = (sw.lat_deg..=ne.lat_deg).contains(&p.lat_deg) && (sw.lon_deg..=ne.lon_deg).contains(&p.lon_deg);
        if !in_box {
            return false;
        }
        if self.covered.is_empty() {
            return true;
        }
        let q = self.plane.to_local(p);
        self.covered.iter().any(|a| inside(a, q)) && !self.not_covered.iter().any(|a| inside(a, q))
    }
}

/// The cells loaded, the largest scale first, each with its coverage and seabed.
#[derive(Debug)]
pub struct CellSet {
    cells: Vec<Arc<Cell>>,
    coverage: Vec<Coverage>,
    seabed: Vec<Arc<SeabedIndex>>,
}

impl CellSet {
    /// The cells ordered by compilation scale, largest first (a cell without one last); cells
    /// of the same scale keep the order given.
    pub fn new(mut cells: Vec<Arc<Cell>>) -> CellSet {
        cells.sort_by_key(|c| match c.info.compilation_scale {
            0 => u32::MAX,
            s => s,
        });
        let coverage = cells.iter().map(|c| Coverage::of(c)).collect();
        let seabed = cells.iter().map(|c| Arc::new(SeabedIndex::new(c))).collect();
        CellSet { cells, coverage, seabed }
    }

    pub fn one(cell: Arc<Cell>) -> CellSet {
        CellSet::new(vec![cell])
    }

    /// Best scale first.
    pub fn cells(&self) -> &[Arc<Cell>] {
        &self.cells
    }

    pub fn seabed(&self, i: usize) -> &Arc<SeabedIndex> {
        &self.seabed[i]
    }

    /// Whether cell `i`'s coverage holds `p`.
    pub fn covers(&self, i: usize, p: LatLon) -> bool {
        self.coverage.get(i).is_some_and(|c| c.holds(p))
    }

    /// The cell that speaks for `p`: the largest scale whose coverage holds it.
    pub fn best_at(&self, p: LatLon) -> Option<usize> {
        (0..self.cells.len()).find(|&i| self.covers(i, p))
    }

    /// Whether cell `i`'s features at `p` are shown: it is the largest scale covering `p`, or
    /// no cell covers `p`.
    pub fn shown_at(&self, i: usize, p: LatLon) -> bool {
        self.best_at(p).is_none_or(|b| b == i)
    }

    /// The seabed at `p` from the cell that speaks for it, with that cell's index; a place no
    /// coverage holds is asked of each cell in turn (a cell whose M_COVR is short of its data).
    pub fn seabed_at(&self, p: LatLon) -> (Option<usize>, Seabed) {
        if let Some(i) = self.best_at(p) {
            return (Some(i), self.seabed[i].at(p));
        }
        (0..self.cells.len())
            .map(|i| (Some(i), self.seabed[i].at(p)))
            .find(|(_, s)| *s != Seabed::None)
            .unwrap_or((None, Seabed::None))
    }

    /// The features at `p` (a pick report) of the cell that speaks for it: (cell, feature).
    pub fn features_at(&self, p: LatLon, radius_m: f64) -> Vec<(usize, usize)> {
        let Some(i) = self.best_at(p).or((!self.cells.is_empty()).then_some(0)) else {
            return Vec::new();
        };
        self.cells[i].features_at(p, radius_m).into_iter().map(|f| (i, f)).collect()
    }

    /// The route check (IEC 61174) over every cell: each cell checks the parts of the track where
    /// it speaks for the place, against its hazards that reach there.
    pub fn check_route(&self, route: &crate::core::route::Route, safety_depth_m: f64, beam_m: f64) -> Vec<super::route_check::Crossing> {
        let mut out: Vec<super::route_check::Crossing> = Vec::new();
        for (i, cell) in self.cells.iter().enumerate() {
            let speaks = |f: &super::Feature| match &f.geometry {
                Geometry::Point(p) => self.shown_at(i, *p),
                Geometry::Area(rings) => rings.iter().flat_map(|r| &r.points).any(|p| self.shown_at(i, *p)),
                _ => false,
            };
            let here = |p: LatLon| self.shown_at(i, p);
            out.extend(super::route_check::check_route_of(cell, route, (safety_depth_m, beam_m), &speaks, Some(&here)));
        }
        super::route_check::sort_as_met(route, &mut out);
        out
    }

    /// The parts of the route's legs that no cell's coverage holds: there nothing was checked,
    /// and a check that found nothing must not read as clear water. Each leg is looked at every
    /// [`UNCHARTED_STEP_M`] at most.
    pub fn uncharted_legs(&self, route: &crate::core::route::Route) -> Vec<UnchartedLeg> {
        legs_outside(route, |p| self.best_at(p).is_some())
    }

    /// The legs (numbered from 1) of which some part is charted by cell `i` (it is the best
    /// there): where a cell not read whole ([`Cell::notes`]) speaks for the route.
    pub fn legs_charted_by(&self, i: usize, route: &crate::core::route::Route) -> Vec<usize> {
        let legs = route.waypoints.windows(2).enumerate();
        legs.filter(|(_, w)| leg_samples(w[0].position, w[1].position).2.any(|p| self.best_at(p) == Some(i)))
            .map(|(k, _)| k + 1)
            .collect()
    }
}

/// [`CellSet::uncharted_legs`] of one cell, without building its seabed (the monitor's route
/// check has the cell's already).
pub fn legs_outside_cell(cell: &Cell, route: &crate::core::route::Route) -> Vec<UnchartedLeg> {
    let coverage = Coverage::of(cell);
    legs_outside(route, |p| coverage.holds(p))
}

/// Each leg with a part where `charted` is false: on its track, or on either edge of its
/// corridor (the route check looks for hazards across the corridor, so a corridor edge off
/// every chart is a part not checked too).
fn legs_outside(route: &crate::core::route::Route, charted: impl Fn(LatLon) -> bool) -> Vec<UnchartedLeg> {
    let mut out = Vec::new();
    for (k, w) in route.waypoints.windows(2).enumerate() {
        let (length_m, steps, samples) = leg_samples(w[0].position, w[1].position);
        let (a, b, xtd_m) = (w[0].position, w[1].position, route.leg_xtd_m(k + 1));
        let mut outside = samples.filter_map(|p| abeam(a, b, p, xtd_m).into_iter().find(|q| !charted(*q)));
        if let Some(first) = outside.next() {
            out.push(UnchartedLeg {
                leg: k + 1,
                outside_m: length_m * (1 + outside.count()) as f64 / (steps + 1) as f64,
                first,
            });
        }
    }
    out
}

/// The point `p` of the leg from `a` to `b` and the corridor's edges abeam of it, `xtd_m`
/// (starboard, port) off the track: the leg is sampled straight in latitude and longitude, so
/// its direction is the same all along, turned into metres at `p`'s latitude.
fn abeam(a: LatLon, b: LatLon, p: LatLon, (stbd_m, port_m): (f64, f64)) -> [LatLon; 3] {
    let cos_lat = p.lat_deg.to_radians().cos().max(1e-6);
    let along = EastNorth::new(crate::core::geo::wrap_180(b.lon_deg - a.lon_deg) * cos_lat, b.lat_deg - a.lat_deg);
    if along.norm_m() == 0.0 {
        return [p; 3];
    }
    let to_starboard = (along * (1.0 / along.norm_m())).turned_deg(90.0);
    let off = |m: f64| {
        let deg = (m / crate::core::geo::MEAN_EARTH_RADIUS_M).to_degrees();
        let lon = crate::core::geo::wrap_180(p.lon_deg + to_starboard.east_m * deg / cos_lat);
        LatLon::new(p.lat_deg + to_starboard.north_m * deg, lon)
    };
    [p, off(stbd_m), off(-port_m)]
}

/// A leg's length, metres, the steps it is looked at in, and the places along it every
/// [`UNCHARTED_STEP_M`] or less, both ends included, the short way round (across the
/// antimeridian too).
fn leg_samples(a: LatLon, b: LatLon) -> (f64, usize, impl Iterator<Item = LatLon>) {
    let length_m = crate::core::geo::haversine_m(a, b);
    let steps = ((length_m / UNCHARTED_STEP_M).ceil() as usize).max(1);
    let dlon = crate::core::geo::wrap_180(b.lon_deg - a.lon_deg);
    let at = move |j: usize| {
        let f = j as f64 / steps as f64;
        LatLon::new(a.lat_deg + f * (b.lat_deg - a.lat_deg), crate::core::geo::wrap_180(a.lon_deg + f * dlon))
    };
    (length_m, steps, (0..=steps).map(at))
}

/// [`CellSet::uncharted_legs`] looks at a leg this often, metres.
pub const UNCHARTED_STEP_M: f64 = 50.0;

/// A leg, numbered from 1 as in [`CellSet::check_route`], with a part (of its track or its
/// corridor) no chart covers.
#[derive(Debug, Clone, PartialEq)]
pub struct UnchartedLeg {
    pub leg: usize,
    /// About how much of it lies outside every cell's coverage, metres.
    pub outside_m: f64,
    /// The first place on its track or corridor edges that does.
    pub first: LatLon,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::enc::tests::cell_path;

    /// The real cell and a copy made a harbour cell at 1:20 000 whose coverage is a box of
    /// 2 × 2 km at Annapolis and one depth area of it 0.3 m shallower.
    fn folio() -> (Arc<Cell>, Arc<Cell>, LatLon, u32) {
        let coastal = Arc::new(Cell::open(&cell_path()).unwrap());
        let mut harbour = (*coastal).clone();
        harbour.info.name = "US5HARBR.000".into();
        harbour.info.compilation_scale = 20_000;
        let centre = LatLon::new(38.95, -76.45);
        let plane = LocalPlane::new(centre);
        let square: Vec<LatLon> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0)]
            .iter()
            .map(|(e, n)| plane.to_latlon(EastNorth::new(e * 1000.0, n * 1000.0)))
            .collect();
        harbour.features.retain(|f| f.acronym != "M_COVR");
        let mut cov = coastal.of_class("M_COVR").next().unwrap().clone();
        cov.attributes.insert("CATCOV".into(), "1".into());
        cov.geometry = Geometry::Area(vec![super::super::Ring {
            exterior: true,
            points: square,
        }]);
        harbour.features.push(cov);
        let index = SeabedIndex::new(&coastal);
        let Seabed::Depth { feature, .. } = index.at(centre) else {
            panic!("{:?}", index.at(centre))
        };
        let f = harbour.features.iter_mut().find(|f| f.id == feature).unwrap();
        let d1 = f.number("DRVAL1").unwrap();
        f.attributes.insert("DRVAL1".into(), format!("{}", d1 - 0.3));
        (coastal, Arc::new(harbour), centre, feature)
    }

    /// A route of one leg from `a` to `b`, the default safe width.
    fn one_leg(a: LatLon, b: LatLon) -> crate::core::route::Route {
        let wp = |id: i64, position: LatLon| crate::core::route::Waypoint {
            id,
            name: format!("WP{id}"),
            position,
            radius_nm: None,
            leg: crate::core::route::Leg::default(),
            eta: None,
            etd: None,
            eta_window_before_s: None,
            eta_window_after_s: None,
        };
        crate::core::route::Route {
            name: "one leg".into(),
            rtz_version: "1.1".into(),
            waypoints: vec![wp(1, a), wp(2, b)],
        }
    }

    /// A leg whose track is charted but whose corridor (0.1 NM either side) runs off the chart
    /// is not fully checked: named, with the first place off it on the corridor's edge. One
    /// wholly inside the chart, or with its corridor just inside, is not.
    #[test]
    fn a_corridor_edge_off_the_chart_is_a_part_not_checked() {
        let (_, harbour, centre, _) = folio();
        let plane = LocalPlane::new(centre);
        // the harbour cell's coverage is 2 × 2 km around the centre; legs east-west across it
        let leg_at = |north_m: f64| {
            one_leg(
                plane.to_latlon(EastNorth::new(-800.0, north_m)),
                plane.to_latlon(EastNorth::new(800.0, north_m)),
            )
        };
        assert!(legs_outside_cell(&harbour, &leg_at(0.0)).is_empty());
        assert!(legs_outside_cell(&harbour, &leg_at(780.0)).is_empty(), "the corridor's edge at 965 m: inside");
        let off = legs_outside_cell(&harbour, &leg_at(900.0));
        assert_eq!(off.len(), 1, "the track at 900 m, its port edge at 1 085 m: {off:?}");
        let first = plane.to_local(off[0].first);
        assert!((first.north_m - 1085.2).abs() < 5.0 && (first.east_m + 800.0).abs() < 5.0, "{first:?}");
        assert!((off[0].outside_m - 1600.0).abs() < 60.0, "all of it: {}", off[0].outside_m);
    }

    #[test]
    fn the_larger_scale_speaks_inside_its_coverage_and_the_smaller_outside() {
        let (coastal, harbour, centre, feature) = folio();
        // given smaller scale first: ordered by scale
        let set = CellSet::new(vec![coastal.clone(), harbour.clone()]);
        assert_eq!(set.cells()[0].info.name, "US5HARBR.000");
        let depth = |p: LatLon| match set.seabed_at(p) {
            (Some(i), Seabed::Depth { drval1_m, feature: f, .. }) => (i, f, drval1_m.unwrap()),
            other => panic!("{other:?}"),
        };
        let coastal_d1 = coastal.features.iter().find(|f| f.id == feature).unwrap().number("DRVAL1").unwrap();
        let (i, f, d1) = depth(centre);
        assert_eq!((i, f), (0, feature));
        assert!((d1 - (coastal_d1 - 0.3)).abs() < 1e-9, "the harbour cell's {d1}");
        // 1.5 km east: outside the harbour cell's coverage, the coastal cell's answer
        let plane = LocalPlane::new(centre);
        let outside = plane.to_latlon(EastNorth::new(1500.0, 0.0));
        assert_eq!(depth(outside).0, 1);
        assert!(set.shown_at(1, outside) && !set.shown_at(0, outside));
        assert!(set.shown_at(0, centre) && !set.shown_at(1, centre));
        // the coastal cell's own coverage: its CATCOV 1 area, not all of its bounding box —
        // where it has no coverage, it has no seabed either
        let coastal_only = CellSet::one(coastal.clone());
        assert!(coastal_only.covers(0, centre));
        let (sw, ne) = coastal.bounds().unwrap();
        let grid = (0..=30).flat_map(|i| (0..=30).map(move |j| (i, j))).map(|(i, j)| {
            LatLon::new(
                sw.lat_deg + (ne.lat_deg - sw.lat_deg) * i as f64 / 30.0,
                sw.lon_deg + (ne.lon_deg - sw.lon_deg) * j as f64 / 30.0,
            )
        });
        let uncovered: Vec<LatLon> = grid.filter(|p| !coastal_only.covers(0, *p)).collect();
        assert!(uncovered.len() > 10, "{} of 961 points of the box outside the coverage", uncovered.len());
        assert!(uncovered.iter().all(|p| coastal_only.seabed(0).at(*p) == Seabed::None));
    }

    /// The route check over both: a leg across the altered depth area, at a safety depth
    /// between the two cells' DRVAL1, is flagged by the harbour cell alone, in its coverage.
    #[test]
    fn the_route_check_takes_each_hazard_from_the_cell_that_speaks_for_it() {
        let (coastal, harbour, centre, feature) = folio();
        let d1 = coastal.features.iter().find(|f| f.id == feature).unwrap().number("DRVAL1").unwrap();
        let plane = LocalPlane::new(centre);
        let at = |e: f64| plane.to_latlon(EastNorth::new(e, 0.0));
        let route = one_leg(at(-1.0), at(1.0));
        let safety_m = d1 - 0.1;
        let set = CellSet::new(vec![coastal.clone(), harbour]);
        let found = set.check_route(&route, safety_m, 0.0);
        assert!(found.iter().any(|c| c.feature == feature && c.on_track), "{found:#?}");
        assert!(CellSet::one(coastal).check_route(&route, safety_m, 0.0).iter().all(|c| c.feature != feature));
    }

    /// A smaller scale's shallow area running out of the harbour cell's coverage, where the
    /// harbour cell has deep water: the route through it is warned of where it leaves the
    /// harbour's water and meets the area beyond, not inside the harbour.
    #[test]
    fn a_hazard_across_the_coverage_limit_is_met_only_where_its_cell_speaks() {
        let (coastal, harbour, centre, feature) = folio();
        let mut deep = (*harbour).clone();
        deep.features
            .iter_mut()
            .find(|f| f.id == feature)
            .unwrap()
            .attributes
            .insert("DRVAL1".into(), "50".into());
        let d1 = coastal.features.iter().find(|f| f.id == feature).unwrap().number("DRVAL1").unwrap();
        let plane = LocalPlane::new(centre);
        let index = SeabedIndex::new(&coastal);
        let in_area = |p: LatLon| matches!(index.at(p), Seabed::Depth { feature: f, .. } if f == feature);
        // a straight line from the centre to 1.3 km out that stays in the area all the way
        let end = (0..24)
            .map(|k| EastNorth::from_polar(1300.0, k as f64 * 15.0))
            .find(|e| (0..=26).all(|j| in_area(plane.to_latlon(*e * (j as f64 / 26.0)))))
            .expect("a way out of the box inside the area");
        let route = one_leg(centre, plane.to_latlon(end));
        let set = CellSet::new(vec![coastal.clone(), Arc::new(deep)]);
        let found = set.check_route(&route, d1 + 0.1, 0.0);
        let hit = found.iter().find(|c| c.feature == feature).unwrap_or_else(|| panic!("{found:#?}"));
        assert_eq!(hit.cell, coastal.info.name);
        assert!(!set.covers(0, hit.position), "met inside the harbour's coverage: {hit:?}");
        assert!(plane.to_local(hit.position).norm_m() > 900.0, "{hit:?}");
    }
}
