//! The area earlier voyages kept to (seed 000 Ph1-StepB), and a better one.
//!
//! The library holds the positions of reference voyages against their elapsed time since
//! departure (the first recorded fix). For the elapsed time of the current fix, the positions of
//! every reference voyage within ± the window (1 min by default) are gathered and:
//!
//! - **Quadrilateral** (the paper): their mid point is the mean latitude and longitude (eq. 1);
//!   around it the four quadrants (NE, SE, SW, NW by latitude and longitude); in each, the point
//!   farthest from the mid point by the haversine distance; the four points joined in that order
//!   are the safe area.
//! - **Route band** (Lookout's): the same positions in route coordinates (distance along the
//!   route, cross-track distance), and the box from the smallest to the largest of each, widened
//!   by a margin. It bends with the route where the quadrilateral cuts corners, and it does not
//!   narrow to a point at the along-track ends the way the quadrilateral's diamond does, which
//!   is where a normal ship that is a little early or late sits. `tests` compare the two.
//!
//! The mean of longitudes does not handle the antimeridian; the library's voyages are local.

use super::route_index::RouteIndex;
use crate::core::geo::{EastNorth, LatLon, LocalPlane};

/// A library of earlier voyages asked at each step rather than held in memory: a fleet's library
/// on a server (`lookout::fleet`). The monitor asks its own library first and this one only when
/// its own has nothing for the moment ("the local cache first").
pub trait HistorySource: std::fmt::Debug + Send + Sync {
    /// The areas at `elapsed_s` ± `window_s` formed by the earlier voyages of `route` that passed
    /// near `here`, as [`HistoryLibrary::areas_at`] forms them; `None` when none was there then or
    /// the library cannot be reached (the source says why in [`HistorySource::describe`]).
    fn areas_at(&self, route: &RouteIndex, here: LatLon, elapsed_s: f64, window_s: f64, band_margin_m: f64) -> Option<HistoryAreas>;
    /// What the source is and how it stands, for the status line.
    fn describe(&self) -> String;
}

/// One reference voyage, in arrays (the monitor step walks them).
#[derive(Debug, Clone, Default)]
pub struct HistoryVoyage {
    pub name: String,
    /// Seconds since the voyage's first fix, increasing.
    pub elapsed_s: Vec<f64>,
    pub lat_deg: Vec<f64>,
    pub lon_deg: Vec<f64>,
    // route coordinates in f32 (a centimetre at 100 km): the step streams these, and memory
    // traffic, not arithmetic, is what it costs
    along_m: Vec<f32>,
    xtd_m: Vec<f32>,
}

/// The library of earlier voyages.
#[derive(Debug, Clone, Default)]
pub struct HistoryLibrary {
    pub voyages: Vec<HistoryVoyage>,
}

impl HistoryLibrary {
    /// Adds a voyage from its fixes `(elapsed_s, position)`; out-of-order or invalid fixes are
    /// dropped.
    pub fn push(&mut self, name: &str, fixes: impl IntoIterator<Item = (f64, LatLon)>) {
        let mut v = HistoryVoyage {
            name: name.into(),
            ..HistoryVoyage::default()
        };
        for (t, p) in fixes {
            if !t.is_finite() || !p.is_valid() || v.elapsed_s.last().is_some_and(|&l| t <= l) {
                continue;
            }
            v.elapsed_s.push(t);
            v.lat_deg.push(p.lat_deg);
            v.lon_deg.push(p.lon_deg);
        }
        if !v.elapsed_s.is_empty() {
            self.voyages.push(v);
        }
    }

    /// Adds a voyage whose fixes' route coordinates are known already, `(elapsed_s, position,
    /// along_m, xtd_m)` as [`HistoryLibrary::attach_route`] gives them (a cache of a library
    /// asked at every step); fixes are dropped as [`HistoryLibrary::push`] drops them.
    pub fn push_with_route(&mut self, name: &str, fixes: impl IntoIterator<Item = (f64, LatLon, f32, f32)>) {
        let mut v = HistoryVoyage {
            name: name.into(),
            ..HistoryVoyage::default()
        };
        for (t, p, along, xtd) in fixes {
            if !t.is_finite() || !p.is_valid() || v.elapsed_s.last().is_some_and(|&l| t <= l) {
                continue;
            }
            v.elapsed_s.push(t);
            v.lat_deg.push(p.lat_deg);
            v.lon_deg.push(p.lon_deg);
            v.along_m.push(along);
            v.xtd_m.push(xtd);
        }
        if !v.elapsed_s.is_empty() {
            self.voyages.push(v);
        }
    }

    /// The route coordinates of a position as [`HistoryLibrary::attach_route`] stores them.
    pub fn route_coordinates(route: &RouteIndex, p: LatLon) -> (f32, f32) {
        let rp = route.position(p);
        (rp.map_or(f32::NAN, |r| r.along_m as f32), rp.map_or(f32::NAN, |r| r.xtd_m as f32))
    }

    /// Computes every position's route coordinates (needed by the route band).
    pub fn attach_route(&mut self, route: &RouteIndex) {
        for v in &mut self.voyages {
            v.along_m.clear();
            v.xtd_m.clear();
            for i in 0..v.elapsed_s.len() {
                let (along, xtd) = Self::route_coordinates(route, LatLon::new(v.lat_deg[i], v.lon_deg[i]));
                v.along_m.push(along);
                v.xtd_m.push(xtd);
            }
        }
    }

    pub fn samples(&self) -> usize {
        self.voyages.iter().map(|v| v.elapsed_s.len()).sum()
    }

    /// The areas at `elapsed_s` ± `window_s`, or `None` when no voyage has positions then.
    pub fn areas_at(&self, elapsed_s: f64, window_s: f64, band_margin_m: f64) -> Option<HistoryAreas> {
        let (lo, hi) = (elapsed_s - window_s, elapsed_s + window_s);
        let ranges: Vec<(usize, usize, usize)> = self
            .voyages
            .iter()
            .enumerate()
            .map(|(k, v)| (k, lower_bound(&v.elapsed_s, lo, false), lower_bound(&v.elapsed_s, hi, true)))
            .filter(|(_, a, b)| b > a)
            .collect();
        let n: usize = ranges.iter().map(|(_, a, b)| b - a).sum();
        if n == 0 {
            return None;
        }
        let (mut sum_lat, mut sum_lon) = (0.0, 0.0);
        for &(k, a, b) in &ranges {
            let v = &self.voyages[k];
            sum_lat += v.lat_deg[a..b].iter().sum::<f64>();
            sum_lon += v.lon_deg[a..b].iter().sum::<f64>();
        }
        let mid = LatLon::new(sum_lat / n as f64, sum_lon / n as f64);
        // Farthest per quadrant (0 NE, 1 SE, 2 SW, 3 NW). Within a few kilometres the
        // equirectangular distance differs from the haversine by a relative 1e-7, so it picks the
        // same farthest point (bar ties within a millimetre) without a trigonometric call per point.
        let k_lon = mid.lat_deg.to_radians().cos();
        // branch-free: near the mid point consecutive positions fall in any quadrant, and a
        // mispredicted branch per position cost more than everything else in the loop
        let mut best_d2 = [-1.0f64; 4];
        let mut best_at = [(0usize, 0usize); 4];
        let (mut amin, mut amax, mut xmin, mut xmax) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        for &(k, a, b) in &ranges {
            let v = &self.voyages[k];
            for (i, (&la, &lo)) in v.lat_deg[a..b].iter().zip(&v.lon_deg[a..b]).enumerate() {
                let q = ((la <= mid.lat_deg) as usize) ^ (((lo <= mid.lon_deg) as usize) * 3);
                let d2 = (la - mid.lat_deg).powi(2) + ((lo - mid.lon_deg) * k_lon).powi(2);
                let better = d2 > best_d2[q];
                best_d2[q] = if better { d2 } else { best_d2[q] };
                best_at[q] = if better { (k, a + i) } else { best_at[q] };
            }
            if v.along_m.len() == v.elapsed_s.len() {
                for (&al, &x) in v.along_m[a..b].iter().zip(&v.xtd_m[a..b]) {
                    amin = amin.min(al);
                    amax = amax.max(al);
                    xmin = xmin.min(x);
                    xmax = xmax.max(x);
                }
            }
        }
        let (amin, amax, xmin, xmax) = (amin as f64, amax as f64, xmin as f64, xmax as f64);
        let quadrilateral = (0..4)
            .filter(|&q| best_d2[q] >= 0.0)
            .map(|q| {
                let (k, i) = best_at[q];
                LatLon::new(self.voyages[k].lat_deg[i], self.voyages[k].lon_deg[i])
            })
            .collect();
        let band = (amin <= amax && xmin <= xmax).then(|| RouteBand {
            along_m: (amin - band_margin_m, amax + band_margin_m),
            xtd_m: (xmin - band_margin_m, xmax + band_margin_m),
        });
        Some(HistoryAreas {
            mid,
            quadrilateral,
            band,
            positions: n,
            voyages: ranges.len(),
        })
    }
}

/// The first index whose time is ≥ `x` (> `x` when `after`). Recordings are close to evenly
/// spaced, so a guess from the mean spacing lands within a step or two and a short walk ends
/// it; a plain binary search over 100 voyages cost more than the rest of the step.
fn lower_bound(e: &[f64], x: f64, after: bool) -> usize {
    let before = |t: f64| if after { t <= x } else { t < x };
    let n = e.len();
    if n == 0 || !before(e[0]) {
        return 0;
    }
    if before(e[n - 1]) {
        return n;
    }
    let dt = (e[n - 1] - e[0]) / (n - 1).max(1) as f64;
    let mut i = (((x - e[0]) / dt) as usize).min(n - 1);
    let mut steps = 0;
    while i > 0 && !before(e[i - 1]) {
        i -= 1;
        steps += 1;
        if steps > 8 {
            return e.partition_point(|&t| before(t));
        }
    }
    while i < n && before(e[i]) {
        i += 1;
        steps += 1;
        if steps > 8 {
            return e.partition_point(|&t| before(t));
        }
    }
    i
}

/// A box in route coordinates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RouteBand {
    pub along_m: (f64, f64),
    pub xtd_m: (f64, f64),
}

impl RouteBand {
    pub fn contains(&self, along_m: f64, xtd_m: f64) -> bool {
        (self.along_m.0..=self.along_m.1).contains(&along_m) && (self.xtd_m.0..=self.xtd_m.1).contains(&xtd_m)
    }
}

/// The safe areas at one moment.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HistoryAreas {
    /// Eq. 1: mean latitude and longitude.
    pub mid: LatLon,
    /// The quadrant-farthest points NE, SE, SW, NW (fewer when a quadrant is empty).
    pub quadrilateral: Vec<LatLon>,
    pub band: Option<RouteBand>,
    /// Positions and voyages the areas were built from.
    pub positions: usize,
    pub voyages: usize,
}

impl HistoryAreas {
    /// Is `p` inside the quadrilateral? Fewer than three corners make no area: outside.
    pub fn in_quadrilateral(&self, p: LatLon) -> bool {
        if self.quadrilateral.len() < 3 {
            return false;
        }
        let plane = LocalPlane::new(self.mid);
        let poly: Vec<EastNorth> = self.quadrilateral.iter().map(|&c| plane.to_local(c)).collect();
        point_in_polygon(plane.to_local(p), &poly)
    }
}

/// Even-odd rule; points on an edge count as inside.
pub fn point_in_polygon(p: EastNorth, poly: &[EastNorth]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        // on the edge
        let cross = (b.east_m - a.east_m) * (p.north_m - a.north_m) - (b.north_m - a.north_m) * (p.east_m - a.east_m);
        let within = (p.east_m - a.east_m) * (p.east_m - b.east_m) <= 0.0 && (p.north_m - a.north_m) * (p.north_m - b.north_m) <= 0.0;
        if cross.abs() < 1e-6 && within {
            return true;
        }
        if (a.north_m > p.north_m) != (b.north_m > p.north_m) {
            let x = a.east_m + (p.north_m - a.north_m) * (b.east_m - a.east_m) / (b.north_m - a.north_m);
            if p.east_m < x {
                inside = !inside;
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geo::haversine_m;

    #[test]
    fn quadrilateral_by_hand() {
        // five voyages at one moment: a cross around (37, 126) plus a point near the middle
        let pts = [(37.001, 126.001), (36.998, 126.002), (36.999, 125.997), (37.002, 125.999), (37.0, 126.0004)];
        let mut lib = HistoryLibrary::default();
        for (i, &(la, lo)) in pts.iter().enumerate() {
            lib.push(&format!("v{i}"), [(100.0, LatLon::new(la, lo))]);
        }
        let a = lib.areas_at(100.0, 60.0, 0.0).unwrap();
        let mean_lat = pts.iter().map(|p| p.0).sum::<f64>() / 5.0;
        let mean_lon = pts.iter().map(|p| p.1).sum::<f64>() / 5.0;
        assert!((a.mid.lat_deg - mean_lat).abs() < 1e-12 && (a.mid.lon_deg - mean_lon).abs() < 1e-12);
        // each quadrant's farthest point by haversine, computed the slow way
        let quad = |la: f64, lo: f64| match (la > mean_lat, lo > mean_lon) {
            (true, true) => 0,
            (false, true) => 1,
            (false, false) => 2,
            (true, false) => 3,
        };
        for q in 0..4 {
            let want = pts
                .iter()
                .filter(|p| quad(p.0, p.1) == q)
                .max_by(|x, y| haversine_m(a.mid, LatLon::new(x.0, x.1)).total_cmp(&haversine_m(a.mid, LatLon::new(y.0, y.1))))
                .unwrap();
            assert_eq!(a.quadrilateral[q], LatLon::new(want.0, want.1), "quadrant {q}");
        }
        assert!(a.in_quadrilateral(LatLon::new(37.0, 126.0)));
        assert!(!a.in_quadrilateral(LatLon::new(37.003, 126.003)));
        assert_eq!(a.positions, 5);
        // outside the window: nothing
        assert!(lib.areas_at(200.0, 60.0, 0.0).is_none());
    }

    #[test]
    fn lower_bound_matches_partition_point() {
        let mut e: Vec<f64> = (0..500).map(|i| i as f64 + if i % 7 == 0 { 0.3 } else { 0.0 }).collect();
        e.extend((0..50).map(|i| 600.0 + i as f64 * 13.0));
        for k in -20..16000 {
            let x = k as f64 * 0.05;
            assert_eq!(lower_bound(&e, x, false), e.partition_point(|&t| t < x), "{x}");
            assert_eq!(lower_bound(&e, x, true), e.partition_point(|&t| t <= x), "{x}");
        }
        assert_eq!(lower_bound(&[], 1.0, false), 0);
    }

    #[test]
    fn polygon_rule() {
        let sq = [
            EastNorth::new(0.0, 0.0),
            EastNorth::new(10.0, 0.0),
            EastNorth::new(10.0, 10.0),
            EastNorth::new(0.0, 10.0),
        ];
        assert!(point_in_polygon(EastNorth::new(5.0, 5.0), &sq));
        assert!(point_in_polygon(EastNorth::new(10.0, 5.0), &sq));
        assert!(!point_in_polygon(EastNorth::new(10.1, 5.0), &sq));
        assert!(!point_in_polygon(EastNorth::new(-5.0, 5.0), &sq));
    }
}
