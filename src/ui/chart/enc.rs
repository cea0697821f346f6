//! The ENC layer: the cells' features drawn after their portrayal (`core::enc::portrayal`);
//! of several cells, each place is drawn from the largest scale covering it
//! (`core::enc::cell_set`).
//!
//! Areas are triangulated once per cell and plane (earcut, holes included), lines and rings are
//! put in the plane at the same time; a frame only moves the visible ones to the screen. The
//! portrayal — each feature's colour and category for the mariner's settings — is worked out
//! again only when those settings change. The safety contour is drawn along the depth areas'
//! edges over the other lines. Areas, their edges and the lines go under the radar
//! echoes ([`draw_under`]); soundings and symbols over them ([`draw_over`]), as S-52's radar
//! overlay asks.

use super::Layer;
use super::enc_gpu::GpuCell;
use super::enc_symbols;
use crate::core::enc::cell_set::CellSet;
use crate::core::enc::portrayal::{Dash, Mariner, Portrayal, Style, portray, shown};
use crate::core::enc::seabed::SeabedIndex;
use crate::core::enc::{Cell, Geometry, Ring};
use crate::core::geo::{EastNorth, LocalPlane};
use crate::ui::chart_colours::colour;
use egui::{Color32, Shape, Stroke};
use std::sync::Arc;

/// A feature's geometry in the display's plane, with its bounding box.
pub(super) enum Placed {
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

pub(super) struct FeatureGeom {
    pub placed: Placed,
    lo: EastNorth,
    hi: EastNorth,
}

/// One cell of the set, placed and portrayed.
struct CellLayer {
    /// Its areas and lines for the GPU.
    gpu: GpuCell,
    cell: Arc<Cell>,
    seabed: Arc<SeabedIndex>,
    geoms: Vec<FeatureGeom>,
    /// The edges of the skin of the earth in the plane, for the safety contour.
    edges: Vec<Vec<EastNorth>>,
    portrayal: Portrayal,
    /// For each feature, whether each of its points (a symbol, each sounding) is shown: a
    /// cell of a larger scale speaks for the place where it is not.
    points_shown: Vec<Vec<bool>>,
}

/// The loaded cells, placed and portrayed, the largest scale first.
pub struct EncChart {
    pub set: Arc<CellSet>,
    layers: Vec<CellLayer>,
    plane: Option<LocalPlane>,
    mariner: Option<Mariner>,
    /// The areas and lines go to the GPU (`ui::enc_layer`) where the window has wgpu, else are
    /// moved to the screen here each frame.
    pub on_gpu: bool,
}

/// The centroid of a closed ring's area (its last point its first); its vertices' mean where
/// the area is nil.
fn centroid(ring: &[EastNorth]) -> Option<EastNorth> {
    let open = ring.get(..ring.len().checked_sub(1)?).filter(|o| !o.is_empty())?;
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for w in ring.windows(2) {
        let cross = w[0].east_m * w[1].north_m - w[1].east_m * w[0].north_m;
        a2 += cross;
        cx += (w[0].east_m + w[1].east_m) * cross;
        cy += (w[0].north_m + w[1].north_m) * cross;
    }
    if a2.abs() < 1e-9 {
        let n = open.len().max(1) as f64;
        return Some(open.iter().fold(EastNorth::default(), |a, p| a + *p) * (1.0 / n));
    }
    Some(EastNorth::new(cx / (3.0 * a2), cy / (3.0 * a2)))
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
    pub fn new(set: Arc<CellSet>) -> Self {
        let layers = (0..set.cells().len())
            .map(|i| {
                let cell = set.cells()[i].clone();
                let shown = |p: &crate::core::geo::LatLon| set.shown_at(i, *p);
                let points_shown = cell
                    .features
                    .iter()
                    .map(|f| match &f.geometry {
                        Geometry::Point(p) => vec![shown(p)],
                        Geometry::Soundings(s) => s.iter().map(|(p, _)| shown(p)).collect(),
                        // an area's symbol goes at its centroid
                        Geometry::Area(rings) => {
                            let plane = LocalPlane::new(
                                rings
                                    .first()
                                    .and_then(|r| r.points.first())
                                    .copied()
                                    .unwrap_or(crate::core::geo::LatLon::new(0.0, 0.0)),
                            );
                            let outline: Vec<EastNorth> = rings.first().map_or_else(Vec::new, |r| r.points.iter().map(|p| plane.to_local(*p)).collect());
                            centroid(&outline).map_or_else(Vec::new, |c| vec![shown(&plane.to_latlon(c))])
                        }
                        _ => Vec::new(),
                    })
                    .collect();
                CellLayer {
                    gpu: GpuCell::empty(),
                    seabed: set.seabed(i).clone(),
                    cell,
                    geoms: Vec::new(),
                    edges: Vec::new(),
                    portrayal: Portrayal::default(),
                    points_shown,
                }
            })
            .collect();
        EncChart {
            set,
            layers,
            plane: None,
            mariner: None,
            on_gpu: false,
        }
    }

    /// Places the cells in `plane` (once per plane), portrays them for `m` (once per setting)
    /// and, drawing on the GPU, builds their meshes (once per plane) and works out which
    /// features are drawn at the display's scale, 1:`display_scale` (sent when that changes).
    pub fn follow(&mut self, plane: LocalPlane, m: &Mariner, display_scale: f64) {
        if self.plane != Some(plane) {
            for l in &mut self.layers {
                l.geoms = l.cell.features.iter().map(|f| place(&f.geometry, &plane)).collect();
                l.edges = l
                    .cell
                    .area_edges
                    .iter()
                    .map(|e| e.points.iter().map(|p| plane.to_local(*p)).collect())
                    .collect();
                l.gpu.built = false;
            }
            self.plane = Some(plane);
        }
        if self.mariner.as_ref() != Some(m) {
            for l in &mut self.layers {
                l.portrayal = portray(&l.cell, &l.seabed, m);
            }
            self.mariner = Some(*m);
        }
        // the GPU's meshes and styles only where they are drawn (a window without wgpu, or the
        // CPU path chosen, has no use for them)
        for l in self.layers.iter_mut().filter(|_| self.on_gpu) {
            if !l.gpu.built {
                l.gpu.build(&l.geoms, &l.edges);
            }
            l.gpu.follow(&l.portrayal, l.geoms.len(), l.edges.len(), m, display_scale);
        }
    }

    /// "CHART 1:57 000 OVERSCALE ×1.4": the display's scale and, where it is larger than the
    /// compilation scale of the cell that speaks for `at`, by how much (S-52 §10.1.6's
    /// overscale indication: the chart is shown in more detail than it was surveyed for).
    pub fn scale_text(&self, at: crate::core::geo::LatLon, metres_per_point: f64) -> Option<String> {
        let display = scale_of(metres_per_point);
        let cell = &self.set.cells()[self.set.best_at(at)?];
        let compiled = cell.info.compilation_scale as f64;
        let thousands = |n: f64| {
            let digits = (n.round() as u64).to_string();
            let mut out = String::new();
            for (i, c) in digits.chars().enumerate() {
                if i > 0 && (digits.len() - i) % 3 == 0 {
                    out.push(' ');
                }
                out.push(c);
            }
            out
        };
        let mut text = format!("CHART 1:{}", thousands(display));
        if compiled > 0.0 && compiled / display > 1.05 {
            text += &format!(" OVERSCALE ×{:.1}", compiled / display);
        }
        Some(text)
    }
}

impl CellLayer {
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

/// Areas, their limits and the lines: under the echoes. The cells go on smallest scale first,
/// so that a larger scale's areas cover what a smaller one has under them.
pub fn draw_under(layer: &Layer<'_>, enc: &EncChart, m: &Mariner) {
    for l in enc.layers.iter().rev() {
        draw_cell_under(layer, l, m, enc.on_gpu);
    }
}

fn draw_cell_under(layer: &Layer<'_>, l: &CellLayer, m: &Mariner, on_gpu: bool) {
    let table = &layer.pal.chart;
    if on_gpu {
        // areas and lines, both kept on the GPU
        for cb in l.gpu.callbacks(&layer.view, table) {
            layer.painter.add(eframe::egui_wgpu::Callback::new_paint_callback(layer.view.rect, cb));
        }
        return;
    }
    let mut mesh = egui::Mesh::default();
    for (style, placed, _) in l.shown_now(layer, m) {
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
    for (style, placed, _) in l.shown_now(layer, m) {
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
    for &i in &l.portrayal.safety_edges {
        if let Some(points) = l.edges.get(i) {
            stroke_line(layer, points, safety_contour, 2.5, Dash::Solid);
        }
    }
}

/// Soundings and point symbols: over the echoes, each only where its cell speaks for the place.
pub fn draw_over(layer: &Layer<'_>, enc: &EncChart, m: &Mariner) {
    let labels = m.category == crate::core::enc::portrayal::DisplayCategory::All;
    for l in enc.layers.iter().rev() {
        for (style, placed, index) in l.shown_now(layer, m) {
            let points_shown = &l.points_shown[index];
            match (style, placed) {
                (Style::Soundings(s), Placed::Soundings(at)) => {
                    for (((_, depth_m, shallow), p), _) in s.iter().zip(at).zip(points_shown).filter(|(_, shown)| **shown) {
                        enc_symbols::sounding(layer, layer.view.to_screen(*p), *depth_m, *shallow);
                    }
                }
                (Style::Point(symbol), Placed::Point(p)) if points_shown.first() == Some(&true) => {
                    let name = l.cell.features[index].attribute("OBJNAM");
                    enc_symbols::symbol(layer, layer.view.to_screen(*p), symbol, labels, name);
                }
                // an area's symbol (a traffic lane's arrow) at the centroid of its outline, where
                // its cell speaks for that place
                (Style::Point(symbol), Placed::Area { rings, .. }) if points_shown.first() != Some(&false) => {
                    let Some(middle) = rings.first().and_then(|r| centroid(r)) else { continue };
                    enc_symbols::symbol(layer, layer.view.to_screen(middle), symbol, false, None);
                }
                _ => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geo::LatLon;

    #[test]
    fn the_scale_readout_says_when_the_chart_is_overscale() {
        let cell = Arc::new(Cell::open(&crate::core::enc::tests::cell_path()).unwrap());
        let enc = EncChart::new(Arc::new(CellSet::one(cell)));
        let annapolis_roads = LatLon::new(38.95, -76.42);
        let at = |scale: f64| enc.scale_text(annapolis_roads, scale * 0.000_28);
        assert_eq!(at(40_000.0).as_deref(), Some("CHART 1:40 000 OVERSCALE ×2.0"));
        assert_eq!(at(80_000.0).as_deref(), Some("CHART 1:80 000"));
        assert_eq!(at(1_250_000.0).as_deref(), Some("CHART 1:1 250 000"));
        assert_eq!(enc.scale_text(LatLon::new(37.0, -76.0), 11.2), None, "off the cell");
    }

    /// The centroid of an L-shaped lane is its area's, not its corners' mean.
    #[test]
    fn an_areas_symbol_goes_at_its_centroid() {
        let p = |e: f64, n: f64| EastNorth::new(e, n);
        let square = [p(0.0, 0.0), p(2.0, 0.0), p(2.0, 2.0), p(0.0, 2.0), p(0.0, 0.0)];
        assert_eq!(centroid(&square), Some(p(1.0, 1.0)));
        // an L of three unit squares: (0..2 × 0..1) and (0..1 × 1..2)
        let l = [p(0.0, 0.0), p(2.0, 0.0), p(2.0, 1.0), p(1.0, 1.0), p(1.0, 2.0), p(0.0, 2.0), p(0.0, 0.0)];
        let c = centroid(&l).unwrap();
        assert!((c.east_m - 5.0 / 6.0).abs() < 1e-12 && (c.north_m - 5.0 / 6.0).abs() < 1e-12, "{c:?}");
        assert_eq!(centroid(&[p(1.0, 1.0)]), None);
    }
}
