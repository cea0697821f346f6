//! A feature's geometry from its spatial pointers (S-57 3.1 §4.7, chain-node topology): a point
//! is an isolated node, soundings its 3-D coordinates, a line the edges in the pointers' order
//! (each from its beginning node through its own points to its end node, reversed where the
//! pointer says), an area the same edges closed into rings — exterior first, then holes.

use super::s57::{CONNECTED_NODE, Dataset, EDGE, FeatureRecord, ISOLATED_NODE, Pointer};
use crate::core::geo::LatLon;
use std::collections::HashMap;

/// A ring of an area: closed (its last point is its first).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ring {
    pub exterior: bool,
    pub points: Vec<LatLon>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
    pub(super) fn edge(&self, rcid: u32) -> Result<Vec<LatLon>, String> {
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
            3 => Ok(Geometry::Area(self.rings(f)?)),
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

impl Dataset {
    /// An area's boundary edges joined end to end into closed rings, exterior rings first. The
    /// edges of one ring are joined by their end nodes, not by their order in the pointers or
    /// their usage: an exterior ring runs through edges of usage 1 and usage 3 (where the cell's
    /// limit cuts it) alike, and a producer may list a ring's edges out of turn. A chain that
    /// finds no edge to go on with is closed to its start.
    fn rings(&self, f: &FeatureRecord) -> Result<Vec<Ring>, String> {
        let mut out = Vec::new();
        for exterior in [true, false] {
            let mut edges: Vec<Option<Vec<LatLon>>> = Vec::new();
            for p in f.spatial.iter().filter(|p| p.rcnm == EDGE && (p.usag != 2) == exterior) {
                let mut pts = self.edge(p.rcid)?;
                if p.ornt == 2 {
                    pts.reverse();
                }
                edges.push(Some(pts));
            }
            let key = |p: &LatLon| (p.lat_deg.to_bits(), p.lon_deg.to_bits());
            let mut by_start: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
            let mut by_end: HashMap<(u64, u64), Vec<usize>> = HashMap::new();
            for (i, e) in edges.iter().enumerate() {
                let e = e.as_ref().expect("all edges are there before joining");
                by_start.entry(key(&e[0])).or_default().push(i);
                by_end.entry(key(&e[e.len() - 1])).or_default().push(i);
            }
            for i in 0..edges.len() {
                let Some(mut ring) = edges[i].take() else { continue };
                while !closed(&ring) {
                    let end = key(&ring[ring.len() - 1]);
                    let forward = by_start.get(&end).and_then(|c| c.iter().copied().find(|&j| edges[j].is_some()));
                    let next = match forward {
                        Some(j) => edges[j].take(),
                        // an edge pointed the wrong way round
                        None => by_end
                            .get(&end)
                            .and_then(|c| c.iter().copied().find(|&j| edges[j].is_some()))
                            .and_then(|j| edges[j].take())
                            .map(|mut e| {
                                e.reverse();
                                e
                            }),
                    };
                    match next {
                        Some(e) => ring.extend(e.into_iter().skip(1)),
                        None => {
                            ring.push(ring[0]);
                            break;
                        }
                    }
                }
                if ring.len() >= 4 {
                    out.push(Ring { exterior, points: ring });
                }
            }
        }
        Ok(out)
    }
}
