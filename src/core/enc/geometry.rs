//! A feature's geometry from its spatial pointers (S-57 3.1 §4.7, chain-node topology): a point
//! is an isolated node, soundings its 3-D coordinates, a line the edges in the pointers' order
//! (each from its beginning node through its own points to its end node, reversed where the
//! pointer says), an area the same edges closed into rings — exterior first, then holes.

use super::s57::{CONNECTED_NODE, Dataset, EDGE, FeatureRecord, ISOLATED_NODE, Pointer};
use crate::core::geo::LatLon;

/// A ring of an area: closed (its last point is its first).
#[derive(Debug, Clone, PartialEq)]
pub struct Ring {
    pub exterior: bool,
    pub points: Vec<LatLon>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    None,
    Point(LatLon),
    /// Position and depth, metres (positive down).
    Soundings(Vec<(LatLon, f64)>),
    /// Each part a polyline.
    Line(Vec<Vec<LatLon>>),
    Area(Vec<Ring>),
}

impl Dataset {
    fn latlon(&self, (y, x): (i64, i64)) -> LatLon {
        LatLon::new(y as f64 / self.info.comf, x as f64 / self.info.comf)
    }

    fn node(&self, p: &Pointer) -> Option<LatLon> {
        let v = self.vectors.get(&(p.rcnm, p.rcid))?;
        v.coords.first().map(|c| self.latlon(*c))
    }

    /// An edge's points from its beginning node to its end node.
    fn edge(&self, rcid: u32) -> Result<Vec<LatLon>, String> {
        let e = self.vectors.get(&(EDGE, rcid)).ok_or_else(|| format!("edge {rcid} is not in the cell"))?;
        let end = |topi: u8| {
            e.pointers
                .iter()
                .find(|p| p.topi == topi && p.rcnm == CONNECTED_NODE)
                .and_then(|p| self.node(p))
        };
        let (Some(begin), Some(last)) = (end(1), end(2)) else {
            return Err(format!("edge {rcid} lacks a beginning or an end node"));
        };
        let mut points = Vec::with_capacity(e.coords.len() + 2);
        points.push(begin);
        points.extend(e.coords.iter().map(|c| self.latlon(*c)));
        points.push(last);
        Ok(points)
    }

    /// The geometry of `f`, or why it has none.
    pub fn geometry(&self, f: &FeatureRecord) -> Result<Geometry, String> {
        match f.prim {
            1 => self.point_geometry(f),
            2 => Ok(Geometry::Line(self.chains(f)?.into_iter().map(|(_, pts)| pts).collect())),
            3 => Ok(Geometry::Area(rings(self.chains(f)?))),
            _ => Ok(Geometry::None),
        }
    }

    fn point_geometry(&self, f: &FeatureRecord) -> Result<Geometry, String> {
        let p = f.spatial.first().ok_or_else(|| format!("point feature {} has no node", f.rcid))?;
        let v = self
            .vectors
            .get(&(p.rcnm, p.rcid))
            .filter(|_| p.rcnm == ISOLATED_NODE || p.rcnm == CONNECTED_NODE)
            .ok_or_else(|| format!("feature {}'s node {} is not in the cell", f.rcid, p.rcid))?;
        if !v.soundings.is_empty() {
            let depth = |d: i64| d as f64 / self.info.somf;
            return Ok(Geometry::Soundings(
                v.soundings.iter().map(|(y, x, d)| (self.latlon((*y, *x)), depth(*d))).collect(),
            ));
        }
        v.coords
            .first()
            .map(|c| Geometry::Point(self.latlon(*c)))
            .ok_or_else(|| format!("feature {}'s node {} has no coordinate", f.rcid, p.rcid))
    }

    /// The feature's edges in order, each oriented, with its usage, joined where they meet.
    fn chains(&self, f: &FeatureRecord) -> Result<Vec<(u8, Vec<LatLon>)>, String> {
        let mut chains: Vec<(u8, Vec<LatLon>)> = Vec::new();
        for p in f.spatial.iter().filter(|p| p.rcnm == EDGE) {
            let mut pts = self.edge(p.rcid)?;
            if p.ornt == 2 {
                pts.reverse();
            }
            match chains.last_mut() {
                Some((usag, chain)) if *usag == p.usag && chain.last() == pts.first() && !closed(chain) => chain.extend(pts.into_iter().skip(1)),
                _ => chains.push((p.usag, pts)),
            }
        }
        Ok(chains)
    }
}

fn closed(chain: &[LatLon]) -> bool {
    chain.len() > 2 && chain.first() == chain.last()
}

/// Chains into closed rings: a chain that does not close by itself is closed to its start (the
/// cell's limit cuts some exterior boundaries, USAG 3).
fn rings(chains: Vec<(u8, Vec<LatLon>)>) -> Vec<Ring> {
    let mut out: Vec<Ring> = chains
        .into_iter()
        .filter(|(_, pts)| pts.len() >= 3)
        .map(|(usag, mut points)| {
            if !closed(&points) {
                points.push(points[0]);
            }
            Ring { exterior: usag != 2, points }
        })
        .collect();
    // exterior rings first, in their order, then the holes
    out.sort_by_key(|r| !r.exterior);
    out
}
