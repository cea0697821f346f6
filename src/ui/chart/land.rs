//! Land (triangulated once per chart) and the coastline; or, where the session is on an ENC
//! (or the navigator opened one), the ENC layer instead.

use super::Layer;
use crate::core::chart::Mesh;
use crate::core::enc::cell_set::CellSet;
use crate::core::geo::EastNorth;
use crate::core::picture::SessionChart;
use egui::{Shape, Stroke};
use std::sync::Arc;

/// The chart's land mesh and coastline rings (with their bounding boxes) in the chart's plane,
/// built once for the session's chart.
#[derive(Default)]
pub struct ChartGeometry {
    chart: Option<Arc<SessionChart>>,
    land: Mesh,
    rings: Vec<(Vec<EastNorth>, (EastNorth, EastNorth))>,
    /// The ENC shown: the session chart's with the cells the navigator opened.
    pub enc: Option<super::enc::EncChart>,
    /// Its areas moved to the screen on the CPU each frame even where the GPU could keep them
    /// (the two paths compared in the tests).
    pub enc_on_cpu: bool,
    opened: Option<Arc<CellSet>>,
}

impl ChartGeometry {
    pub fn for_chart(chart: Option<&Arc<SessionChart>>) -> Self {
        Self::with_enc(chart, None)
    }

    /// The chart's geometry, with the cells `opened` beside the session's own ENC (or alone).
    pub fn with_enc(chart: Option<&Arc<SessionChart>>, opened: Option<Arc<CellSet>>) -> Self {
        // the cells opened join the session's own, each place drawn from the largest scale
        let session = chart.and_then(|c| c.enc.clone());
        let shown = match (session, &opened) {
            (None, opened) => opened.clone(),
            (Some(cell), None) => Some(Arc::new(CellSet::one(cell))),
            (Some(cell), Some(more)) => {
                let mut cells = more.cells().to_vec();
                cells.retain(|c| c.info.name != cell.info.name);
                cells.push(cell);
                Some(Arc::new(CellSet::new(cells)))
            }
        };
        let enc = shown.map(super::enc::EncChart::new);
        // with an ENC drawn, its own areas are the land: the coastline is not triangulated
        let Some(c) = chart.filter(|_| enc.is_none()) else {
            return ChartGeometry {
                chart: chart.cloned(),
                enc,
                opened,
                ..Self::default()
            };
        };
        let land = c.coastline.triangulate(&c.plane);
        let rings = c
            .coastline
            .rings_in_plane(&c.plane)
            .into_iter()
            .map(|r| {
                let lo = r.iter().fold(EastNorth::new(f64::MAX, f64::MAX), |a, p| {
                    EastNorth::new(a.east_m.min(p.east_m), a.north_m.min(p.north_m))
                });
                let hi = r.iter().fold(EastNorth::new(f64::MIN, f64::MIN), |a, p| {
                    EastNorth::new(a.east_m.max(p.east_m), a.north_m.max(p.north_m))
                });
                (r, (lo, hi))
            })
            .collect();
        ChartGeometry {
            chart: Some(c.clone()),
            land,
            rings,
            enc,
            enc_on_cpu: false,
            opened,
        }
    }

    /// Shows `cells` (the ENC the navigator opened) with the session's own.
    pub fn open_enc(&mut self, cells: Arc<CellSet>) {
        let on_cpu = self.enc_on_cpu;
        *self = Self::with_enc(self.chart.as_ref(), Some(cells));
        self.enc_on_cpu = on_cpu;
    }

    /// Rebuilt when the session's chart is another (a replay of another voyage was opened).
    pub fn follow_chart(&mut self, chart: Option<&Arc<SessionChart>>) {
        let same = match (&self.chart, chart) {
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            (None, None) => true,
            _ => false,
        };
        if !same {
            let on_cpu = self.enc_on_cpu;
            *self = Self::with_enc(chart, self.opened.take());
            self.enc_on_cpu = on_cpu;
        }
    }
}

pub fn draw(layer: &Layer<'_>, g: &ChartGeometry) {
    let (v, pal, painter) = (&layer.view, &layer.pal, layer.painter);
    let mut mesh = egui::Mesh::default();
    mesh.vertices.reserve(g.land.vertices.len());
    for p in &g.land.vertices {
        mesh.colored_vertex(v.to_screen(*p), pal.land);
    }
    mesh.indices.extend_from_slice(&g.land.indices);
    painter.add(Shape::mesh(mesh));
    let (vis_lo, vis_hi) = v.visible_bounds();
    for (ring, (lo, hi)) in &g.rings {
        if hi.east_m < vis_lo.east_m || lo.east_m > vis_hi.east_m || hi.north_m < vis_lo.north_m || lo.north_m > vis_hi.north_m {
            continue;
        }
        painter.add(Shape::line(ring.iter().map(|p| v.to_screen(*p)).collect(), Stroke::new(1.0, pal.coastline)));
    }
}
