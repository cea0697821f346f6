//! One cell's meshes for the GPU (`ui::enc_layer`): its filled areas' triangles and its lines'
//! segment quadrangles in the plane, built once per plane, and each vertex's packed style,
//! built anew only when a feature's style or visibility changed.

use super::enc::{FeatureGeom, Placed};
use crate::core::enc::portrayal::{ChartColour, Dash, Mariner, Portrayal, Style, shown};
use crate::core::geo::EastNorth;
use crate::ui::enc_layer::{EncCallback, EncUniforms, GpuMesh, HIDDEN, Pass, VertexStyles, line_style};
use std::sync::Arc;

/// Each cell's GPU buffers' name, and each new mesh's and style set's.
pub fn next_generation() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// A mesh with, for each vertex, the slot whose style it takes, and the slots' styles as last
/// sent.
struct Styled {
    mesh: Arc<GpuMesh>,
    slot_of_vertex: Vec<u32>,
    slot_styles: Vec<u32>,
    styles: Arc<VertexStyles>,
}

impl Styled {
    fn new(vertices: Vec<f32>, floats_per_vertex: usize, indices: Vec<u32>, slot_of_vertex: Vec<u32>) -> Styled {
        Styled {
            mesh: Arc::new(GpuMesh {
                generation: next_generation(),
                vertex_count: vertices.len() / floats_per_vertex,
                vertices,
                indices,
            }),
            slot_of_vertex,
            slot_styles: Vec::new(),
            styles: Arc::new(VertexStyles {
                generation: 0,
                styles: Vec::new(),
            }),
        }
    }

    /// The styles per vertex anew when a slot's changed.
    fn follow(&mut self, slot_styles: Vec<u32>) {
        if slot_styles != self.slot_styles || self.styles.styles.len() != self.slot_of_vertex.len() {
            let styles = self
                .slot_of_vertex
                .iter()
                .map(|&s| slot_styles.get(s as usize).copied().unwrap_or(HIDDEN))
                .collect();
            self.styles = Arc::new(VertexStyles {
                generation: next_generation(),
                styles,
            });
            self.slot_styles = slot_styles;
        }
    }
}

/// A cell's areas and lines for the GPU. The lines' slots are the features, then the edges of
/// the skin of the earth (for the safety contour).
pub struct GpuCell {
    pub id: u64,
    /// The meshes are those of the plane the features are placed in now.
    pub built: bool,
    areas: Styled,
    lines: Styled,
}

fn dash_code(d: Dash) -> u32 {
    match d {
        Dash::Solid => 0,
        Dash::Dashed => 1,
        Dash::Dotted => 2,
    }
}

/// Each segment of `points` as a quadrangle: `[east, north, normal east, normal north, side,
/// along]` at each corner, two triangles.
fn add_polyline(points: &[EastNorth], slot: u32, vertices: &mut Vec<f32>, indices: &mut Vec<u32>, slots: &mut Vec<u32>) {
    let mut along_m = 0.0;
    for w in points.windows(2) {
        let d = w[1] - w[0];
        let len = d.norm_m();
        if len < 1e-6 {
            continue;
        }
        let n = EastNorth::new(-d.north_m / len, d.east_m / len);
        let base = (vertices.len() / 6) as u32;
        for (p, along) in [(w[0], along_m), (w[1], along_m + len)] {
            for side in [-1.0, 1.0] {
                vertices.extend([p.east_m as f32, p.north_m as f32, n.east_m as f32, n.north_m as f32, side, along as f32]);
                slots.push(slot);
            }
        }
        indices.extend([base, base + 1, base + 2, base + 1, base + 3, base + 2]);
        along_m += len;
    }
}

impl GpuCell {
    pub fn empty() -> GpuCell {
        GpuCell {
            id: next_generation(),
            built: false,
            areas: Styled::new(Vec::new(), 2, Vec::new(), Vec::new()),
            lines: Styled::new(Vec::new(), 6, Vec::new(), Vec::new()),
        }
    }

    /// The meshes of a cell placed in a plane: `geoms` its features, `edges` its area edges.
    pub fn build(&mut self, geoms: &[FeatureGeom], edges: &[Vec<EastNorth>]) {
        let (mut vertices, mut indices, mut slots) = (Vec::new(), Vec::new(), Vec::new());
        for (f, g) in geoms.iter().enumerate() {
            let Placed::Area { vertices: v, indices: tri, .. } = &g.placed else {
                continue;
            };
            let base = (vertices.len() / 2) as u32;
            vertices.extend(v.iter().flat_map(|p| [p.east_m as f32, p.north_m as f32]));
            slots.extend(std::iter::repeat_n(f as u32, v.len()));
            indices.extend(tri.iter().map(|i| base + i));
        }
        self.areas = Styled::new(vertices, 2, indices, slots);
        let (mut vertices, mut indices, mut slots) = (Vec::new(), Vec::new(), Vec::new());
        for (f, g) in geoms.iter().enumerate() {
            let parts = match &g.placed {
                Placed::Lines(parts) => parts,
                Placed::Area { rings, .. } => rings,
                _ => continue,
            };
            for part in parts {
                add_polyline(part, f as u32, &mut vertices, &mut indices, &mut slots);
            }
        }
        for (e, points) in edges.iter().enumerate() {
            add_polyline(points, (geoms.len() + e) as u32, &mut vertices, &mut indices, &mut slots);
        }
        self.lines = Styled::new(vertices, 6, indices, slots);
        self.built = true;
    }

    /// Each feature's fill and line style at the display's scale (1:`display_scale`), and the
    /// safety contour's edges.
    pub fn follow(&mut self, portrayal: &Portrayal, features: usize, edges: usize, m: &Mariner, display_scale: f64) {
        let mut fills = vec![HIDDEN; features];
        let mut lines = vec![HIDDEN; features + edges];
        for p in portrayal.items.iter().filter(|p| p.index < features && shown(p, m.category, display_scale)) {
            match p.style {
                Style::Area { fill, edge } => {
                    if let Some(c) = fill {
                        fills[p.index] = c as u32;
                    }
                    if let Some((c, w, dash)) = edge {
                        lines[p.index] = line_style(c as u32, w, dash_code(dash));
                    }
                }
                Style::Line { colour, width_px, dash } => lines[p.index] = line_style(colour as u32, width_px, dash_code(dash)),
                _ => {}
            }
        }
        for &e in portrayal.safety_edges.iter().filter(|&&e| e < edges) {
            lines[features + e] = line_style(ChartColour::DEPSC as u32, 2.5, 0);
        }
        self.areas.follow(fills);
        self.lines.follow(lines);
    }

    /// The two draws of this frame: areas, then lines.
    pub fn callbacks(&self, view: &crate::ui::view::ChartView, table: &crate::ui::chart_colours::ChartTable) -> [EncCallback; 2] {
        let mut palette = [[0.0f32; 4]; 32];
        for (slot, c) in palette.iter_mut().zip(table.iter()) {
            *slot = c.to_array().map(|k| k as f32 / 255.0);
        }
        let uniforms = EncUniforms {
            rect_centre_pt: [view.rect.center().x, view.rect.center().y],
            rect_min_pt: [view.rect.min.x, view.rect.min.y],
            rect_size_pt: [view.rect.width(), view.rect.height()],
            view_centre_m: [view.centre.east_m as f32, view.centre.north_m as f32],
            points_per_metre: (1.0 / view.metres_per_point) as f32,
            up_rad: view.up_deg.to_radians() as f32,
            _pad: [0.0; 2],
            palette,
        };
        let cb = |pass, s: &Styled| EncCallback {
            layer_id: self.id,
            pass,
            mesh: s.mesh.clone(),
            styles: s.styles.clone(),
            uniforms,
        };
        [cb(Pass::Areas, &self.areas), cb(Pass::Lines, &self.lines)]
    }
}
