//! The area earlier voyages kept to (seed 000 Ph1-StepB), and a better one.
//!
//! The library holds the positions of reference voyages against their elapsed time since
//! departure (the first recorded fix). For the elapsed time of the current fix, the positions of
//! every reference voyage within ± the window (1 min by default) are gathered and:
//!
//! - **Quadrilateral** (the paper): their mid point is the mean latitude and longitude (eq. 1);
//!   around it the four quadrants (NE, SE, SW, NW by latitude and longitude); in each, the point
//!   farthest from the mid point by the haversine distance; the four points joined in that order
//!   are the safe area. Farthest-by-haversine is found from unit vectors (the haversine distance
//!   grows with the chord, so the largest chord is the farthest point) to keep the step fast.
//! - **Route band** (Lookout's): the same positions in route coordinates (distance along the
//!   route, cross-track distance), and the box from the smallest to the largest of each, widened
//!   by a margin. It bends with the route where the quadrilateral cuts corners, and it does not
//!   narrow to a point at the along-track ends the way the quadrilateral's diamond does, which
//!   is where a normal ship that is a little early or late sits. `tests` compare the two.
//!
//! The mean of longitudes does not handle the antimeridian; the library's voyages are local.

use super::route_index::RouteIndex;
use crate::core::geo::{EastNorth, LatLon, LocalPlane};

/// One reference voyage, in arrays (the monitor step walks them).
#[derive(Debug, Clone, Default)]
pub struct HistoryVoyage {
    pub name: String,
    /// Seconds since the voyage's first fix, increasing.
    pub elapsed_s: Vec<f64>,
    pub lat_deg: Vec<f64>,
    pub lon_deg: Vec<f64>,
    unit: Vec<[f64; 3]>,
    along_m: Vec<f64>,
    xtd_m: Vec<f64>,
}

/// The library of earlier voyages.
#[derive(Debug, Clone, Default)]
pub struct HistoryLibrary {
    pub voyages: Vec<HistoryVoyage>,
}

fn unit(p: LatLon) -> [f64; 3] {
    let (la, lo) = (p.lat_deg.to_radians(), p.lon_deg.to_radians());
    [la.cos() * lo.cos(), la.cos() * lo.sin(), la.sin()]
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
            v.unit.push(unit(p));
        }
        if !v.elapsed_s.is_empty() {
            self.voyages.push(v);
        }
    }

    /// Computes every position's route coordinates (needed by the route band).
    pub fn attach_route(&mut self, route: &RouteIndex) {
        for v in &mut self.voyages {
            v.along_m.clear();
            v.xtd_m.clear();
            for i in 0..v.elapsed_s.len() {
                let rp = route.position(LatLon::new(v.lat_deg[i], v.lon_deg[i]));
                v.along_m.push(rp.map_or(f64::NAN, |r| r.along_m));
                v.xtd_m.push(rp.map_or(f64::NAN, |r| r.xtd_m));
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
            .map(|(k, v)| (k, v.elapsed_s.partition_point(|&t| t < lo), v.elapsed_s.partition_point(|&t| t <= hi)))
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
        let m = unit(mid);
        // farthest per quadrant: 0 NE, 1 SE, 2 SW, 3 NW
        let mut best = [(-1.0f64, 0usize, 0usize); 4];
        let (mut amin, mut amax, mut xmin, mut xmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(k, a, b) in &ranges {
            let v = &self.voyages[k];
            for i in a..b {
                let (la, lo) = (v.lat_deg[i], v.lon_deg[i]);
                let q = match (la > mid.lat_deg, lo > mid.lon_deg) {
                    (true, true) => 0,
                    (false, true) => 1,
                    (false, false) => 2,
                    (true, false) => 3,
                };
                let u = v.unit[i];
                let chord2 = (u[0] - m[0]).powi(2) + (u[1] - m[1]).powi(2) + (u[2] - m[2]).powi(2);
                if chord2 > best[q].0 {
                    best[q] = (chord2, k, i);
                }
                if let (Some(&al), Some(&x)) = (v.along_m.get(i), v.xtd_m.get(i)) {
                    amin = amin.min(al);
                    amax = amax.max(al);
                    xmin = xmin.min(x);
                    xmax = xmax.max(x);
                }
            }
        }
        let quadrilateral = best
            .iter()
            .filter(|b| b.0 >= 0.0)
            .map(|&(_, k, i)| LatLon::new(self.voyages[k].lat_deg[i], self.voyages[k].lon_deg[i]))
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
