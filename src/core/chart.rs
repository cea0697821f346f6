//! The chart: land polygons from GeoJSON, their triangulation, and a land raster.
//!
//! [`Coastline::read_geojson`] loads `Polygon`/`MultiPolygon` features (outer ring plus holes)
//! in WGS84. [`Coastline::triangulate`] earcuts every polygon once (geo's earcut) into one
//! mesh in a [`LocalPlane`], for the GPU. [`LandMask`] is a bit raster of land in the same
//! plane (20 m cells by default), built by an even-odd scanline fill, for what must ask "is this
//! land?" millions of times a second: the radar video generator's ray marching, and later the
//! land checks of GNSS integrity. Exact geometry questions (does a corridor touch land?) go to
//! the polygons through [`Coastline::polygons_in_plane`].
//!
//! Bad GeoJSON is a [`ChartError`] naming the file and the line/column or the feature.

use crate::core::geo::{EastNorth, LatLon, LocalPlane};
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum ChartError {
    #[error("{file}: cannot read: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    #[error("{file}:{line}:{column}: not valid JSON: {reason}")]
    Json {
        file: PathBuf,
        line: usize,
        column: usize,
        reason: String,
    },
    #[error("{file}: {what}")]
    Invalid { file: PathBuf, what: String },
}

/// One land polygon: outer ring then holes, each ring a closed list of positions.
#[derive(Debug, Clone, PartialEq)]
pub struct LandPolygon {
    pub rings: Vec<Vec<LatLon>>,
}

/// All land of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Coastline {
    pub polygons: Vec<LandPolygon>,
    /// Attribution to show with the chart.
    pub attribution: String,
}

/// A triangle mesh in a local plane: vertex positions and index triples.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<EastNorth>,
    pub indices: Vec<u32>,
}

impl Coastline {
    pub fn read_geojson(path: &Path) -> Result<Self, ChartError> {
        let text = std::fs::read_to_string(path).map_err(|source| ChartError::Io { file: path.into(), source })?;
        Self::parse_geojson(&text, path)
    }

    pub fn parse_geojson(text: &str, file: &Path) -> Result<Self, ChartError> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| ChartError::Json {
            file: file.into(),
            line: e.line(),
            column: e.column(),
            reason: e.to_string(),
        })?;
        let mut polygons = Vec::new();
        for (i, f) in features(&v, file)?.iter().enumerate() {
            let where_ = format!("feature {i}");
            let g = f.get("geometry").ok_or_else(|| invalid(file, format!("{where_}: no geometry")))?;
            let coords = g
                .get("coordinates")
                .ok_or_else(|| invalid(file, format!("{where_}: geometry without coordinates")))?;
            match g.get("type").and_then(|t| t.as_str()) {
                Some("Polygon") => polygons.push(polygon(coords, &where_, file)?),
                Some("MultiPolygon") => {
                    for (j, p) in coords
                        .as_array()
                        .ok_or_else(|| invalid(file, format!("{where_}: MultiPolygon coordinates are not an array")))?
                        .iter()
                        .enumerate()
                    {
                        polygons.push(polygon(p, &format!("{where_}, part {j}"), file)?);
                    }
                }
                Some(t) => {
                    return Err(invalid(
                        file,
                        format!("{where_}: geometry type '{t}' is not land (expected Polygon or MultiPolygon)"),
                    ));
                }
                None => return Err(invalid(file, format!("{where_}: geometry without a type"))),
            }
        }
        if polygons.is_empty() {
            return Err(invalid(file, "no land polygons".into()));
        }
        let attribution = v.get("license").and_then(|l| l.as_str()).unwrap_or("").to_string();
        Ok(Coastline { polygons, attribution })
    }

    /// The polygons in `plane` coordinates as geo polygons (x = east, y = north).
    pub fn polygons_in_plane(&self, plane: &LocalPlane) -> Vec<geo::Polygon<f64>> {
        self.polygons
            .iter()
            .map(|p| {
                let ls = |r: &Vec<LatLon>| {
                    geo::LineString::from(
                        r.iter()
                            .map(|&ll| {
                                let en = plane.to_local(ll);
                                (en.east_m, en.north_m)
                            })
                            .collect::<Vec<_>>(),
                    )
                };
                geo::Polygon::new(ls(&p.rings[0]), p.rings[1..].iter().map(ls).collect())
            })
            .collect()
    }

    /// One triangle mesh of all land, in `plane`.
    pub fn triangulate(&self, plane: &LocalPlane) -> Mesh {
        use geo::TriangulateEarcut;
        let mut mesh = Mesh::default();
        for poly in self.polygons_in_plane(plane) {
            let raw = poly.earcut_triangles_raw();
            let base = mesh.vertices.len() as u32;
            mesh.vertices.extend(raw.vertices.iter().map(|v| EastNorth::new(v[0], v[1])));
            mesh.indices.extend(raw.triangle_indices.iter().map(|&i| base + i as u32));
        }
        mesh
    }

    /// Rings in plane coordinates, for stroking the coastline.
    pub fn rings_in_plane(&self, plane: &LocalPlane) -> Vec<Vec<EastNorth>> {
        self.polygons
            .iter()
            .flat_map(|p| p.rings.iter())
            .map(|r| r.iter().map(|&ll| plane.to_local(ll)).collect())
            .collect()
    }
}

fn invalid(file: &Path, what: String) -> ChartError {
    ChartError::Invalid { file: file.into(), what }
}

/// The features of a GeoJSON document: those of a FeatureCollection, or a lone Feature.
fn features<'v>(v: &'v serde_json::Value, file: &Path) -> Result<Vec<&'v serde_json::Value>, ChartError> {
    match v.get("type").and_then(|t| t.as_str()) {
        Some("FeatureCollection") => Ok(v
            .get("features")
            .and_then(|f| f.as_array())
            .ok_or_else(|| invalid(file, "FeatureCollection without a 'features' array".into()))?
            .iter()
            .collect()),
        Some("Feature") => Ok(vec![v]),
        Some(t) => Err(invalid(file, format!("top-level type '{t}', expected FeatureCollection or Feature"))),
        None => Err(invalid(file, "no top-level 'type'".into())),
    }
}

/// A polygon's coordinates: its outer ring, then its holes; `where_` names it in errors.
fn polygon(p: &serde_json::Value, where_: &str, file: &Path) -> Result<LandPolygon, ChartError> {
    let rings = p
        .as_array()
        .ok_or_else(|| invalid(file, format!("{where_}: polygon coordinates are not an array")))?;
    if rings.is_empty() {
        return Err(invalid(file, format!("{where_}: polygon has no rings")));
    }
    Ok(LandPolygon {
        rings: rings
            .iter()
            .enumerate()
            .map(|(i, r)| ring(r, &format!("{where_}, ring {i}"), file))
            .collect::<Result<_, _>>()?,
    })
}

/// One ring of `[lon, lat]` positions; a GeoJSON ring is closed, so it has at least four.
fn ring(r: &serde_json::Value, where_: &str, file: &Path) -> Result<Vec<LatLon>, ChartError> {
    let pts = r.as_array().ok_or_else(|| invalid(file, format!("{where_}: a ring is not an array")))?;
    let mut out = Vec::with_capacity(pts.len());
    for (k, p) in pts.iter().enumerate() {
        let c = p
            .as_array()
            .filter(|c| c.len() >= 2)
            .ok_or_else(|| invalid(file, format!("{where_}, point {k}: not a [lon, lat] pair")))?;
        let (lon, lat) = (c[0].as_f64(), c[1].as_f64());
        let ll = match (lat, lon) {
            (Some(lat), Some(lon)) => LatLon::new(lat, lon),
            _ => {
                return Err(invalid(file, format!("{where_}, point {k}: coordinates are not numbers")));
            }
        };
        if !ll.is_valid() {
            return Err(invalid(
                file,
                format!("{where_}, point {k}: lon {} lat {} out of range", ll.lon_deg, ll.lat_deg),
            ));
        }
        out.push(ll);
    }
    if out.len() < 4 {
        return Err(invalid(file, format!("{where_}: a ring needs at least 4 positions, has {}", out.len())));
    }
    Ok(out)
}

/// A bit raster of land cells in a local plane.
#[derive(Debug, Clone, PartialEq)]
pub struct LandMask {
    pub min: EastNorth,
    pub cell_m: f64,
    pub width: usize,
    pub height: usize,
    bits: Vec<u64>,
}

impl LandMask {
    /// Rasterises `coast` over its bounding box (plus a margin) at `cell_m` metres per cell.
    pub fn new(coast: &Coastline, plane: &LocalPlane, cell_m: f64) -> Self {
        let rings = coast.rings_in_plane(plane);
        let (mut lo, mut hi) = (EastNorth::new(f64::MAX, f64::MAX), EastNorth::new(f64::MIN, f64::MIN));
        for p in rings.iter().flatten() {
            lo = EastNorth::new(lo.east_m.min(p.east_m), lo.north_m.min(p.north_m));
            hi = EastNorth::new(hi.east_m.max(p.east_m), hi.north_m.max(p.north_m));
        }
        let margin = 20_000.0;
        let min = EastNorth::new(lo.east_m - margin, lo.north_m - margin);
        let width = ((hi.east_m - lo.east_m + 2.0 * margin) / cell_m).ceil() as usize;
        let height = ((hi.north_m - lo.north_m + 2.0 * margin) / cell_m).ceil() as usize;
        let words_per_row = width.div_ceil(64);
        let mut bits = vec![0u64; words_per_row * height];
        // crossings per row, even-odd rule at each row's centre line
        let mut crossings: Vec<Vec<f64>> = vec![Vec::new(); height];
        for r in &rings {
            for w in r.windows(2) {
                let (a, b) = (w[0], w[1]);
                let ya = (a.north_m - min.north_m) / cell_m - 0.5;
                let yb = (b.north_m - min.north_m) / cell_m - 0.5;
                let (y0, y1) = if ya < yb { (ya, yb) } else { (yb, ya) };
                let first = y0.ceil().max(0.0) as usize;
                let last = (y1.ceil() as isize - 1).min(height as isize - 1);
                if last < first as isize {
                    continue;
                }
                for row in first..=last as usize {
                    let t = (row as f64 - ya) / (yb - ya);
                    let x = (a.east_m - min.east_m) / cell_m + t * (b.east_m - a.east_m) / cell_m - 0.5;
                    crossings[row].push(x);
                }
            }
        }
        for (row, xs) in crossings.iter_mut().enumerate() {
            xs.sort_by(|a, b| a.total_cmp(b));
            for pair in xs.chunks_exact(2) {
                let c0 = pair[0].ceil().max(0.0) as usize;
                let c1 = (pair[1].ceil() as isize).min(width as isize);
                for col in c0..c1.max(0) as usize {
                    bits[row * words_per_row + col / 64] |= 1 << (col % 64);
                }
            }
        }
        LandMask {
            min,
            cell_m,
            width,
            height,
            bits,
        }
    }

    /// Marks as land the cells along each line, sampled a quarter of a cell at a time (a line
    /// that only grazes a cell's corner may leave it): structures narrower than a cell (piers,
    /// breakwaters, a bridge's deck), which echo as land does. Outside the raster, nothing.
    pub fn add_lines(&mut self, lines: &[Vec<EastNorth>]) {
        let words_per_row = self.width.div_ceil(64);
        for w in lines.iter().flat_map(|l| l.windows(2)) {
            let d = w[1] - w[0];
            let steps = (d.norm_m() / (self.cell_m / 4.0)).ceil().max(1.0) as usize;
            for k in 0..=steps {
                let p = w[0] + d * (k as f64 / steps as f64);
                let cx = ((p.east_m - self.min.east_m) / self.cell_m).floor();
                let cy = ((p.north_m - self.min.north_m) / self.cell_m).floor();
                if cx < 0.0 || cy < 0.0 || cx >= self.width as f64 || cy >= self.height as f64 {
                    continue;
                }
                let (cx, cy) = (cx as usize, cy as usize);
                self.bits[cy * words_per_row + cx / 64] |= 1 << (cx % 64);
            }
        }
    }

    /// Is the cell containing `p` land? Outside the raster is sea.
    #[inline]
    pub fn is_land(&self, p: EastNorth) -> bool {
        let cx = ((p.east_m - self.min.east_m) / self.cell_m).floor();
        let cy = ((p.north_m - self.min.north_m) / self.cell_m).floor();
        if cx < 0.0 || cy < 0.0 || cx >= self.width as f64 || cy >= self.height as f64 {
            return false;
        }
        let (cx, cy) = (cx as usize, cy as usize);
        self.bits[cy * self.width.div_ceil(64) + cx / 64] >> (cx % 64) & 1 == 1
    }

    /// Is cell (`cx`, `cy`) land? Cell coordinates are metres from [`LandMask::min`] / cell size.
    #[inline]
    pub fn is_land_cell(&self, cx: f64, cy: f64) -> bool {
        if cx < 0.0 || cy < 0.0 || cx >= self.width as f64 || cy >= self.height as f64 {
            return false;
        }
        let (cx, cy) = (cx as usize, cy as usize);
        self.bits[cy * self.width.div_ceil(64) + cx / 64] >> (cx % 64) & 1 == 1
    }

    /// Is any cell within `radius_m` of `p` land? Every cell of the disc is looked at, so a
    /// breakwater one cell wide is not missed.
    pub fn land_within(&self, p: EastNorth, radius_m: f64) -> bool {
        let n = (radius_m / self.cell_m).ceil() as i64;
        let (cx, cy) = ((p.east_m - self.min.east_m) / self.cell_m, (p.north_m - self.min.north_m) / self.cell_m);
        (-n..=n).any(|dy| {
            let half = ((n * n - dy * dy) as f64).sqrt() as i64;
            (-half..=half).any(|dx| self.is_land_cell(cx + dx as f64, cy + dy as f64))
        })
    }

    /// Fraction of cells that are land (for tests and diagnostics).
    pub fn land_fraction(&self) -> f64 {
        let n: u64 = self.bits.iter().map(|w| w.count_ones() as u64).sum();
        n as f64 / (self.width * self.height) as f64
    }
}

/// Distance to the nearest land, from a [`LandMask`], for choosing the look-ahead horizon.
///
/// A chamfer (3-4) distance transform on a coarse copy of the mask: within 8 % of the true
/// distance plus one cell, which is plenty to tell "near port" from "coastal" from "open sea".
#[derive(Debug, Clone)]
pub struct CoastDistance {
    plane: LocalPlane,
    min: EastNorth,
    cell_m: f64,
    width: usize,
    height: usize,
    dist_m: Vec<f32>,
}

impl CoastDistance {
    pub fn new(mask: &LandMask, plane: LocalPlane, cell_m: f64) -> Self {
        let k = (cell_m / mask.cell_m).round().max(1.0) as usize;
        let cell_m = k as f64 * mask.cell_m;
        let (width, height) = (mask.width.div_ceil(k), mask.height.div_ceil(k));
        const FAR: f32 = 1e9;
        let mut d = vec![FAR; width * height];
        for y in 0..mask.height {
            for x in 0..mask.width {
                if mask.is_land_cell(x as f64, y as f64) {
                    d[(y / k) * width + x / k] = 0.0;
                }
            }
        }
        let (a, b) = (cell_m as f32, (cell_m * std::f64::consts::SQRT_2) as f32);
        let idx = |x: usize, y: usize| y * width + x;
        for y in 0..height {
            for x in 0..width {
                let mut v = d[idx(x, y)];
                if x > 0 {
                    v = v.min(d[idx(x - 1, y)] + a);
                }
                if y > 0 {
                    v = v.min(d[idx(x, y - 1)] + a);
                    if x > 0 {
                        v = v.min(d[idx(x - 1, y - 1)] + b);
                    }
                    if x + 1 < width {
                        v = v.min(d[idx(x + 1, y - 1)] + b);
                    }
                }
                d[idx(x, y)] = v;
            }
        }
        for y in (0..height).rev() {
            for x in (0..width).rev() {
                let mut v = d[idx(x, y)];
                if x + 1 < width {
                    v = v.min(d[idx(x + 1, y)] + a);
                }
                if y + 1 < height {
                    v = v.min(d[idx(x, y + 1)] + a);
                    if x + 1 < width {
                        v = v.min(d[idx(x + 1, y + 1)] + b);
                    }
                    if x > 0 {
                        v = v.min(d[idx(x - 1, y + 1)] + b);
                    }
                }
                d[idx(x, y)] = v;
            }
        }
        CoastDistance {
            plane,
            min: mask.min,
            cell_m,
            width,
            height,
            dist_m: d,
        }
    }

    /// Distance from `p` to the nearest land cell, metres. Outside the raster (which reaches
    /// 20 km past the coastline's extent) the distance to the raster's edge is added.
    pub fn distance_m(&self, p: LatLon) -> f64 {
        let q = self.plane.to_local(p);
        let fx = (q.east_m - self.min.east_m) / self.cell_m;
        let fy = (q.north_m - self.min.north_m) / self.cell_m;
        let cx = fx.floor().clamp(0.0, self.width as f64 - 1.0);
        let cy = fy.floor().clamp(0.0, self.height as f64 - 1.0);
        let outside = ((fx - cx - 0.5).abs() - 0.5).max(0.0).hypot(((fy - cy - 0.5).abs() - 0.5).max(0.0)) * self.cell_m;
        self.dist_m[cy as usize * self.width + cx as usize] as f64 + outside
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(lat: f64, lon: f64, d: f64) -> String {
        format!(
            "[[{lon},{lat}],[{},{lat}],[{},{}],[{lon},{}],[{lon},{lat}]]",
            lon + d,
            lon + d,
            lat + d,
            lat + d
        )
    }

    #[test]
    fn mask_matches_polygon_with_hole() {
        let text = format!(
            r#"{{"type":"FeatureCollection","features":[{{"type":"Feature","geometry":{{"type":"Polygon","coordinates":[{},{}]}}}}]}}"#,
            square(37.0, 126.0, 0.1),
            square(37.03, 126.03, 0.04)
        );
        let coast = Coastline::parse_geojson(&text, Path::new("t.geojson")).unwrap();
        let plane = LocalPlane::new(LatLon::new(37.05, 126.05));
        let mask = LandMask::new(&coast, &plane, 20.0);
        let at = |lat, lon| mask.is_land(plane.to_local(LatLon::new(lat, lon)));
        assert!(at(37.01, 126.01));
        assert!(!at(37.05, 126.05), "inside the hole");
        assert!(!at(36.99, 126.05), "south of the square");
        assert!(!at(37.2, 126.2), "far outside");
        let mesh = coast.triangulate(&plane);
        assert!(!mesh.indices.is_empty() && mesh.indices.len() % 3 == 0);
    }

    /// A breakwater 30 m wide (under two cells) is found from anywhere within the radius, and
    /// not from beyond it.
    #[test]
    fn land_within_a_radius_finds_a_thin_breakwater() {
        let (lat, lon) = (37.0, 126.0);
        let d_lat = 30.0 / 111_000.0;
        let text = format!(
            r#"{{"type":"FeatureCollection","features":[{{"type":"Feature","geometry":{{"type":"Polygon","coordinates":[[[{lon},{lat}],[{},{lat}],[{},{}],[{lon},{}],[{lon},{lat}]]]}}}}]}}"#,
            lon + 0.02,
            lon + 0.02,
            lat + d_lat,
            lat + d_lat
        );
        let coast = Coastline::parse_geojson(&text, Path::new("t.geojson")).unwrap();
        let plane = LocalPlane::new(LatLon::new(lat, lon + 0.01));
        let mask = LandMask::new(&coast, &plane, 20.0);
        let on = plane.to_local(LatLon::new(lat, lon + 0.01));
        for (north_m, within) in [(-100.0, true), (-260.0, true), (-340.0, false), (400.0, false), (280.0, true)] {
            for bearing in [0.0, 45.0, 180.0] {
                let from = on + EastNorth::new(0.0, north_m) + EastNorth::from_polar(1.0, bearing);
                assert_eq!(mask.land_within(from, 300.0), within, "{north_m} m north of the breakwater");
            }
        }
    }

    #[test]
    fn bad_geojson_names_file_and_place() {
        let e = Coastline::parse_geojson("{\"type\": \"FeatureCollection\",\n \"features\": [}", Path::new("c.geojson"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.geojson:2:"), "{e}");
        let e = Coastline::parse_geojson(
            r#"{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Point","coordinates":[1,2]}}]}"#,
            Path::new("c.geojson"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("feature 0: geometry type 'Point'"), "{e}");
        let e = Coastline::parse_geojson(
            r#"{"type":"Feature","geometry":{"type":"Polygon","coordinates":[[[1,2],[3,"x"],[1,2],[1,2]]]}}"#,
            Path::new("c.geojson"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("feature 0, ring 0, point 1: coordinates are not numbers"), "{e}");
    }
}
