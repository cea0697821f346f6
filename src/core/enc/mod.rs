//! Electronic navigational charts: IHO S-57 ENC cells (issue 16).
//!
//! # Brief overview
//! - [`iso8211`]: the record layer (leader, directory, fields; subfields decoded from the DDR's
//!   own format controls).
//! - [`s57`]: the dataset's records — identity and parameters, nodes and edges, features with
//!   their attributes and spatial pointers — and the updates `.001 … .00n` applied in order.
//! - `geometry`: each feature's points, soundings, lines and areas with holes.
//! - [`catalogue`]: object-class and attribute codes by acronym.
//! - [`cache`]: the parsed cell kept, in the process and on disk.
//! - [`cell_set`]: several cells at once, the largest scale speaking where they overlap.
//!
//! [`Cell::open`] reads a base cell and every update beside it. Bad input never panics: a
//! damaged record stops that file's reading with a note naming the file, the record and the
//! byte, and what was read before it is kept; a missing update stops the updates there, said
//! the same way; a feature whose geometry cannot be built is kept without one, with a note.

pub mod cache;
pub mod catalogue;
pub mod cell_set;
mod geometry;
pub mod iso8211;
pub mod portrayal;
pub mod route_check;
pub mod s57;
pub mod seabed;

pub use geometry::{Geometry, Ring};

use crate::core::geo::LatLon;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The base cell `path` and the updates `.001`, `.002` … beside it, up to the first missing one.
pub fn cell_files(path: &Path) -> Vec<PathBuf> {
    let mut files = vec![path.to_path_buf()];
    for n in 1..1000 {
        let update = path.with_extension(format!("{n:03}"));
        if !update.exists() {
            break;
        }
        files.push(update);
    }
    files
}

/// Why a cell could not be opened at all.
#[derive(Debug, thiserror::Error)]
pub enum EncError {
    #[error("{file}: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    #[error("{file}: not an S-57 cell: {why}")]
    NotACell { file: PathBuf, why: String },
    #[error("{file}: an update of a cell (update {update}), not the cell: give {base}; the updates beside it are applied with it")]
    UpdateNotCell { file: PathBuf, update: u32, base: PathBuf },
}

/// A feature as the chart uses it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Feature {
    /// The record id (RCID), unique in the cell.
    pub id: u32,
    pub class: u16,
    /// The class acronym (`DEPARE`), or `class N` for one the catalogue does not have.
    pub acronym: String,
    /// Attributes by acronym (`DRVAL1` → "5.5"); an unknown code as `attribute N`.
    pub attributes: BTreeMap<String, String>,
    pub geometry: Geometry,
}

impl Feature {
    pub fn attribute(&self, acronym: &str) -> Option<&str> {
        self.attributes.get(acronym).map(String::as_str)
    }
    /// An attribute read as a number (`DRVAL1`, `VALSOU`, `SCAMIN` …).
    pub fn number(&self, acronym: &str) -> Option<f64> {
        self.attribute(acronym)?.trim().parse().ok()
    }
}

/// A cell with its updates applied.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    pub info: s57::DatasetInfo,
    /// The files read, base first.
    pub files: Vec<PathBuf>,
    pub features: Vec<Feature>,
    /// What was skipped and why (file, record, byte).
    pub notes: Vec<String>,
    /// The edges that bound the skin of the earth (depth, dredged, land and unsurveyed areas),
    /// each with the areas it bounds: S-52 draws the safety contour along them.
    pub area_edges: Vec<AreaEdge>,
}

/// An edge of the chart's topology with the skin-of-the-earth areas on either side of it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AreaEdge {
    pub points: Vec<LatLon>,
    /// Indices into [`Cell::features`]: one area, or the two it parts.
    pub areas: Vec<usize>,
    /// On the cell's limit (usage 3): what lies beyond is in another cell, not shallow water.
    pub cell_limit: bool,
}

/// The classes whose areas cover the cell once (S-57 Appendix B.1, group 1) and part at edges.
pub const SKIN_OF_THE_EARTH: [&str; 7] = ["DEPARE", "DRGARE", "FLODOC", "HULKES", "LNDARE", "PONTON", "UNSARE"];

impl Cell {
    /// Reads the base cell `path` (`….000`) and the updates `.001`, `.002` … beside it, in
    /// order, up to the first missing one.
    pub fn open(path: &Path) -> Result<Cell, EncError> {
        let read = |p: &Path| std::fs::read(p).map_err(|source| EncError::Io { file: p.to_path_buf(), source });
        let base = iso8211::read(&read(path)?);
        let info = s57::DatasetInfo::of(&base).ok_or_else(|| EncError::NotACell {
            file: path.to_path_buf(),
            why: base.error.as_ref().map_or("no data set identification (DSID) record".into(), |e| e.to_string()),
        })?;
        // an update alone has no chart, and read as one it would check a route against nothing
        if info.revision {
            return Err(EncError::UpdateNotCell {
                file: path.to_path_buf(),
                update: info.update,
                base: path.with_extension("000"),
            });
        }
        let mut data = s57::Dataset { info, ..Default::default() };
        let mut cell = Cell {
            files: vec![path.to_path_buf()],
            ..Default::default()
        };
        cell.take(path, &base, &mut data);
        let files = cell_files(path);
        let n_found = files.len();
        let later = (n_found..n_found + 9).map(|k| path.with_extension(format!("{k:03}"))).find(|p| p.exists());
        if let Some(later) = later {
            cell.notes.push(format!(
                "{}: update {n_found} is missing, so it and the later ones are not applied",
                later.display()
            ));
        }
        for (n, update) in files.into_iter().enumerate().skip(1) {
            let records = iso8211::read(&read(&update)?);
            match s57::DatasetInfo::of(&records) {
                Some(u) if u.update == n as u32 && u.edition == data.info.edition => {
                    data.info.update = u.update;
                    data.info.issue_date = u.issue_date;
                }
                other => {
                    let got = other.map_or("no DSID".into(), |u| format!("edition {} update {}", u.edition, u.update));
                    cell.notes.push(format!(
                        "{}: expected edition {} update {n}, found {got}; it and the later ones are not applied",
                        update.display(),
                        data.info.edition
                    ));
                    break;
                }
            }
            cell.take(&update, &records, &mut data);
            cell.files.push(update);
        }
        cell.info = data.info.clone();
        cell.features = cell.build(&data);
        cell.area_edges = area_edges(&data, &cell.features);
        Ok(cell)
    }

    fn take(&mut self, file: &Path, records: &iso8211::Records, data: &mut s57::Dataset) {
        if let Some(e) = &records.error {
            self.notes.push(format!("{}: {e}; the records before it are kept", file.display()));
        }
        for n in data.apply(records) {
            self.notes.push(format!("{}: {n}", file.display()));
        }
    }

    fn build(&mut self, data: &s57::Dataset) -> Vec<Feature> {
        let mut out = Vec::with_capacity(data.features.len());
        for f in data.features.values() {
            let geometry = data.geometry(f).unwrap_or_else(|why| {
                self.notes
                    .push(format!("feature {} ({}): {why}; kept without geometry", f.rcid, acronym(f.objl)));
                Geometry::None
            });
            let attributes = f
                .attributes
                .iter()
                .chain(&f.national)
                .map(|(code, v)| {
                    (
                        catalogue::attribute_acronym(*code).map_or_else(|| format!("attribute {code}"), String::from),
                        v.clone(),
                    )
                })
                .collect();
            out.push(Feature {
                id: f.rcid,
                class: f.objl,
                acronym: acronym(f.objl),
                attributes,
                geometry,
            });
        }
        out
    }

    /// The features of class `acronym`.
    pub fn of_class<'a>(&'a self, acronym: &'a str) -> impl Iterator<Item = &'a Feature> + 'a {
        self.features.iter().filter(move |f| f.acronym == acronym)
    }

    /// The cell's land areas (LNDARE) as a coastline: what the simulator's radar sees as land,
    /// the land mask of the tracker and the route monitor's distance to land, where a scenario
    /// is on an ENC. Each exterior ring is a polygon with the holes that lie in it.
    pub fn land_coastline(&self) -> crate::core::chart::Coastline {
        use geo::Contains;
        let ring = |r: &Ring| geo::LineString::from(r.points.iter().map(|p| (p.lon_deg, p.lat_deg)).collect::<Vec<_>>());
        let mut polygons = Vec::new();
        for f in self.of_class("LNDARE") {
            let Geometry::Area(rings) = &f.geometry else { continue };
            let exteriors: Vec<&Ring> = rings.iter().filter(|r| r.exterior).collect();
            for ext in &exteriors {
                let outline = geo::Polygon::new(ring(ext), vec![]);
                let mut polygon = vec![ext.points.clone()];
                let holes = rings
                    .iter()
                    .filter(|r| !r.exterior)
                    .filter(|h| exteriors.len() == 1 || outline.contains(&geo::Point::new(h.points[0].lon_deg, h.points[0].lat_deg)));
                polygon.extend(holes.map(|h| h.points.clone()));
                polygons.push(crate::core::chart::LandPolygon { rings: polygon });
            }
        }
        crate::core::chart::Coastline {
            polygons,
            attribution: format!(
                "ENC {} edition {} update {} (NOAA, not for navigation)",
                self.info.name, self.info.edition, self.info.update
            ),
        }
    }

    /// The features at `p` (a pick report): points and lines within `radius_m`, then the areas
    /// that hold it, as indices into [`Cell::features`].
    pub fn features_at(&self, p: LatLon, radius_m: f64) -> Vec<usize> {
        use crate::core::geo::{EastNorth, LocalPlane};
        let plane = LocalPlane::new(p);
        let near = |q: &LatLon| plane.to_local(*q).norm_m() <= radius_m;
        let near_segment = |a: &LatLon, b: &LatLon| {
            let (a, b) = (plane.to_local(*a), plane.to_local(*b));
            let d = b - a;
            let t = if d.norm_m() < 1e-9 {
                0.0
            } else {
                (-(a.east_m * d.east_m + a.north_m * d.north_m) / (d.norm_m() * d.norm_m())).clamp(0.0, 1.0)
            };
            (a + d * t).norm_m() <= radius_m
        };
        let (mut points, mut lines, mut areas) = (Vec::new(), Vec::new(), Vec::new());
        for (i, f) in self.features.iter().enumerate() {
            match &f.geometry {
                Geometry::None => {}
                Geometry::Point(q) if near(q) => points.push(i),
                Geometry::Soundings(s) if s.iter().any(|(q, _)| near(q)) => points.push(i),
                Geometry::Line(parts) if parts.iter().any(|l| l.windows(2).any(|w| near_segment(&w[0], &w[1]))) => lines.push(i),
                Geometry::Area(rings) => {
                    let local: Vec<Vec<EastNorth>> = rings.iter().map(|r| r.points.iter().map(|q| plane.to_local(*q)).collect()).collect();
                    if route_check::inside(&local, EastNorth::default()) {
                        areas.push(i);
                    }
                }
                _ => {}
            }
        }
        points.extend(lines);
        points.extend(areas);
        points
    }

    /// The south-west and north-east corners of everything in the cell.
    pub fn bounds(&self) -> Option<(LatLon, LatLon)> {
        let mut b: Option<(LatLon, LatLon)> = None;
        let mut add = |p: &LatLon| {
            let (lo, hi) = b.get_or_insert((*p, *p));
            *lo = LatLon::new(lo.lat_deg.min(p.lat_deg), lo.lon_deg.min(p.lon_deg));
            *hi = LatLon::new(hi.lat_deg.max(p.lat_deg), hi.lon_deg.max(p.lon_deg));
        };
        for f in &self.features {
            match &f.geometry {
                Geometry::None => {}
                Geometry::Point(p) => add(p),
                Geometry::Soundings(s) => s.iter().for_each(|(p, _)| add(p)),
                Geometry::Line(parts) => parts.iter().flatten().for_each(&mut add),
                Geometry::Area(rings) => rings.iter().flat_map(|r| &r.points).for_each(&mut add),
            }
        }
        b
    }
}

/// Every edge an area of the skin of the earth uses, with the areas that use it.
fn area_edges(data: &s57::Dataset, features: &[Feature]) -> Vec<AreaEdge> {
    let mut by_edge: BTreeMap<u32, AreaEdge> = BTreeMap::new();
    for (i, (f, built)) in data.features.values().zip(features).enumerate() {
        if f.prim != 3 || !SKIN_OF_THE_EARTH.contains(&built.acronym.as_str()) {
            continue;
        }
        for p in f.spatial.iter().filter(|p| p.rcnm == s57::EDGE) {
            let edge = match by_edge.entry(p.rcid) {
                std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::btree_map::Entry::Vacant(v) => {
                    // an edge that cannot be built was noted with its feature's geometry
                    let Ok(points) = data.edge(p.rcid) else { continue };
                    v.insert(AreaEdge {
                        points,
                        areas: Vec::new(),
                        cell_limit: false,
                    })
                }
            };
            if !edge.areas.contains(&i) {
                edge.areas.push(i);
            }
            edge.cell_limit |= p.usag == 3;
        }
    }
    by_edge.into_values().collect()
}

fn acronym(code: u16) -> String {
    catalogue::class_acronym(code).map_or_else(|| format!("class {code}"), String::from)
}

#[cfg(test)]
pub(crate) mod tests;
