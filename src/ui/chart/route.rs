//! The planned route: its safe-width corridor (leg rectangles and waypoint circles), the legs
//! and the waypoints with their names.

use super::Layer;
use crate::core::picture::SessionChart;
use egui::{Align2, FontId, Pos2, Shape, Stroke, vec2};

pub fn draw(layer: &Layer<'_>, chart: &SessionChart) {
    let (v, pal, painter) = (&layer.view, &layer.pal, layer.painter);
    for leg in &chart.corridor.legs {
        let pts: Vec<Pos2> = leg.corners().iter().map(|p| v.to_screen(*p)).collect();
        painter.add(Shape::convex_polygon(pts, pal.corridor_fill, Stroke::new(1.0, pal.corridor_edge)));
    }
    for (c, r) in &chart.corridor.circles {
        painter.circle(
            v.to_screen(*c),
            (*r / v.metres_per_point) as f32,
            pal.corridor_fill,
            Stroke::new(1.0, pal.corridor_edge),
        );
    }
    let waypoints = &chart.route.waypoints;
    let wps: Vec<Pos2> = waypoints.iter().map(|w| layer.screen(w.position)).collect();
    painter.add(Shape::line(wps.clone(), Stroke::new(2.0, pal.route)));
    for (w, s) in waypoints.iter().zip(&wps) {
        painter.circle_stroke(*s, 5.0, Stroke::new(1.5, pal.route));
        layer.labels.want(
            super::labels::LabelRank::Waypoint,
            *s + vec2(8.0, -8.0),
            Align2::LEFT_BOTTOM,
            format!("{} {}", w.id, w.name),
            FontId::proportional(11.0),
            pal.route,
        );
    }
}
