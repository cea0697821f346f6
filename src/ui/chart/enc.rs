//! The ENC layer: a cell's features drawn after their portrayal (`core::enc::portrayal`).
//!
//! Areas are triangulated once per cell and plane (earcut, holes included), lines and rings are
//! put in the plane at the same time; a frame only moves the visible ones to the screen. The
//! portrayal — each feature's colour and category for the mariner's settings — is worked out
//! again only when those settings change. The safety contour is drawn along the depth areas'
//! edges over the other lines. Areas, their edges and the lines go under the radar
//! echoes ([`draw_under`]); soundings and symbols over them ([`draw_over`]), as S-52's radar
//! overlay asks.

use super::Layer;
use super::enc_symbols;
use crate::core::enc::portrayal::{Dash, Mariner, Portrayal, Style, portray, shown};
use crate::core::enc::seabed::SeabedIndex;
use crate::core::enc::{Cell, Geometry, Ring};
use crate::core::geo::{EastNorth, LocalPlane};
use crate::ui::chart_colours::colour;
use egui::{Color32, Shape, Stroke};
use std::sync::Arc;

/// A feature's geometry in the display's plane, with its bounding box.
enum Placed {
    None,
    Point(EastNorth),
    Soundings(Vec<EastNorth>),
    Lines(Vec<Vec<EastNorth>>),
    Area {
        vertices: Vec<EastNorth>,
        indices: Vec<u32>,
        rings: Vec<Vec<EastNorth>>,
    },
}

struct FeatureGeom {
    placed: Placed,
    lo: EastNorth,
    hi: EastNorth,
}

/// The loaded cell, placed and portrayed.
pub struct EncChart {
    pub cell: Arc<Cell>,
    pub seabed: Arc<SeabedIndex>,
    plane: Option<LocalPlane>,
    geoms: Vec<FeatureGeom>,
    mariner: Option<Mariner>,
    pub portrayal: Portrayal,
    /// The edges of the skin of the earth in the plane, for the safety contour.
    edges: Vec<Vec<EastNorth>>,
}

/// A display scale (1:N) from the view's metres per point, at S-52's 0.28 mm a pixel.
pub fn scale_of(metres_per_point: f64) -> f64 {
    metres_per_point / 0.000_28
}

fn bbox(points: impl Iterator<Item = EastNorth>) -> (EastNorth, EastNorth) {
    points.fold((EastNorth::new(f64::MAX, f64::MAX), EastNorth::new(f64::MIN, f64::MIN)), |(lo, hi), p| {
        (
            EastNorth::new(lo.east_m.min(p.east_m), lo.north_m.min(p.north_m)),
            EastNorth::new(hi.east_m.max(p.east_m), hi.north_m.max(p.north_m)),
        )
    })
}

/// An area's rings triangulated: each exterior ring with the holes that lie in it.
fn triangulate(rings: &[Vec<EastNorth>], exterior: &[bool]) -> (Vec<EastNorth>, Vec<u32>) {
    use geo::{Contains, TriangulateEarcut};
    let ls = |r: &Vec<EastNorth>| geo::LineString::from(r.iter().map(|p| (p.east_m, p.north_m)).collect::<Vec<_>>());
    let outers: Vec<usize> = (0..rings.len()).filter(|&i| exterior[i]).collect();
    let holes: Vec<usize> = (0..rings.len()).filter(|&i| !exterior[i]).collect();
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    for &o in &outers {
        let outer = geo::Polygon::new(ls(&rings[o]), vec![]);
        let inner = holes
            .iter()
            .filter(|&&h| outers.len() == 1 || outer.contains(&geo::Point::new(rings[h][0].east_m, rings[h][0].north_m)))
            .map(|&h| ls(&rings[h]))
            .collect();
        let raw = geo::Polygon::new(ls(&rings[o]), inner).earcut_triangles_raw();
        let base = vertices.len() as u32;
        vertices.extend(raw.vertices.iter().map(|v| EastNorth::new(v[0], v[1])));
        indices.extend(raw.triangle_indices.iter().map(|&i| base + i as u32));
    }
    (vertices, indices)
}

fn place(g: &Geometry, plane: &LocalPlane) -> FeatureGeom {
    let placed = match g {
        Geometry::None => Placed::None,
        Geometry::Point(p) => Placed::Point(plane.to_local(*p)),
        Geometry::Soundings(s) => Placed::Soundings(s.iter().map(|(p, _)| plane.to_local(*p)).collect()),
        Geometry::Line(parts) => Placed::Lines(parts.iter().map(|l| l.iter().map(|p| plane.to_local(*p)).collect()).collect()),
        Geometry::Area(rings) => {
            let local: Vec<Vec<EastNorth>> = rings.iter().map(|r: &Ring| r.points.iter().map(|p| plane.to_local(*p)).collect()).collect();
            let exterior: Vec<bool> = rings.iter().map(|r| r.exterior).collect();
            let (vertices, indices) = triangulate(&local, &exterior);
            Placed::Area {
                vertices,
                indices,
                rings: local,
            }
        }
    };
    let (lo, hi) = match &placed {
        Placed::None => (EastNorth::default(), EastNorth::default()),
        Placed::Point(p) => (*p, *p),
        Placed::Soundings(s) => bbox(s.iter().copied()),
        Placed::Lines(parts) => bbox(parts.iter().flatten().copied()),
        Placed::Area { rings, .. } => bbox(rings.iter().flatten().copied()),
    };
    FeatureGeom { placed, lo, hi }
}

impl EncChart {
    pub fn new(cell: Arc<Cell>) -> Self {
        let seabed = Arc::new(SeabedIndex::new(&cell));
        EncChart {
            cell,
            seabed,
            plane: None,
            geoms: Vec::new(),
            mariner: None,
            portrayal: Portrayal::default(),
            edges: Vec::new(),
        }
    }

    /// Places the cell in `plane` (once per plane) and portrays it for `m` (once per setting).
    pub fn follow(&mut self, plane: LocalPlane, m: &Mariner) {
        if self.plane != Some(plane) {
            self.geoms = self.cell.features.iter().map(|f| place(&f.geometry, &plane)).collect();
            self.edges = self
                .cell
                .area_edges
                .iter()
                .map(|e| e.points.iter().map(|p| plane.to_local(*p)).collect())
                .collect();
            self.plane = Some(plane);
        }
        if self.mariner.as_ref() != Some(m) {
            self.portrayal = portray(&self.cell, &self.seabed, m);
            self.mariner = Some(*m);
        }
    }

    fn visible(&self, i: usize, layer: &Layer<'_>) -> bool {
        let (lo, hi) = layer.view.visible_bounds();
        let g = &self.geoms[i];
        !(g.hi.east_m < lo.east_m || g.lo.east_m > hi.east_m || g.hi.north_m < lo.north_m || g.lo.north_m > hi.north_m)
    }

    /// The portrayed features the display shows now, with their geometry.
    fn shown_now<'a>(&'a self, layer: &'a Layer<'_>, m: &'a Mariner) -> impl Iterator<Item = (&'a Style, &'a Placed, usize)> + 'a {
        let scale = scale_of(layer.view.metres_per_point);
        self.portrayal
            .items
            .iter()
            .filter(move |p| p.index < self.geoms.len() && shown(p, m.category, scale) && self.visible(p.index, layer))
            .map(|p| (&p.style, &self.geoms[p.index].placed, p.index))
    }
}

fn stroke_line(layer: &Layer<'_>, points: &[EastNorth], colour: Color32, width: f32, dash: Dash) {
    let screen: Vec<egui::Pos2> = points.iter().map(|p| layer.view.to_screen(*p)).collect();
    let stroke = Stroke::new(width, colour);
    match dash {
        Dash::Solid => {
            layer.painter.add(Shape::line(screen, stroke));
        }
        Dash::Dashed => {
            layer.painter.extend(Shape::dashed_line(&screen, stroke, 8.0, 5.0));
        }
        Dash::Dotted => {
            layer.painter.extend(Shape::dotted_line(&screen, colour, 4.0, width * 0.6));
        }
    }
}

/// Areas, their limits and the lines: under the echoes.
pub fn draw_under(layer: &Layer<'_>, enc: &EncChart, m: &Mariner) {
    let table = &layer.pal.chart;
    let mut mesh = egui::Mesh::default();
    for (style, placed, _) in enc.shown_now(layer, m) {
        if let (Style::Area { fill: Some(c), .. }, Placed::Area { vertices, indices, .. }) = (style, placed) {
            let base = mesh.vertices.len() as u32;
            let c = colour(table, *c);
            for v in vertices {
                mesh.colored_vertex(layer.view.to_screen(*v), c);
            }
            mesh.indices.extend(indices.iter().map(|i| base + i));
        }
    }
    layer.painter.add(Shape::mesh(mesh));
    for (style, placed, _) in enc.shown_now(layer, m) {
        match (style, placed) {
            (Style::Area { edge: Some((c, w, dash)), .. }, Placed::Area { rings, .. }) => {
                for r in rings {
                    stroke_line(layer, r, colour(table, *c), *w, *dash);
                }
            }
            (Style::Line { colour: c, width_px, dash }, Placed::Lines(parts)) => {
                for part in parts {
                    stroke_line(layer, part, colour(table, *c), *width_px, *dash);
                }
            }
            (Style::Line { colour: c, width_px, dash }, Placed::Area { rings, .. }) => {
                for r in rings {
                    stroke_line(layer, r, colour(table, *c), *width_px, *dash);
                }
            }
            _ => {}
        }
    }
    let safety_contour = colour(table, crate::core::enc::portrayal::ChartColour::DEPSC);
    for &i in &enc.portrayal.safety_edges {
        if let Some(points) = enc.edges.get(i) {
            stroke_line(layer, points, safety_contour, 2.5, Dash::Solid);
        }
    }
}

/// Soundings and point symbols: over the echoes.
pub fn draw_over(layer: &Layer<'_>, enc: &EncChart, m: &Mariner) {
    for (style, placed, index) in enc.shown_now(layer, m) {
        match (style, placed) {
            (Style::Soundings(s), Placed::Soundings(at)) => {
                for ((_, depth_m, shallow), p) in s.iter().zip(at) {
                    enc_symbols::sounding(layer, layer.view.to_screen(*p), *depth_m, *shallow);
                }
            }
            (Style::Point(symbol), Placed::Point(p)) => {
                let labels = m.category == crate::core::enc::portrayal::DisplayCategory::All;
                let name = enc.cell.features[index].attribute("OBJNAM");
                enc_symbols::symbol(layer, layer.view.to_screen(*p), symbol, labels, name);
            }
            _ => {}
        }
    }
}
