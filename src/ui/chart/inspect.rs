//! The developer's inspector on the chart: the scan's plots (small squares) and the echoes that
//! gave none (crosses; dots for those smaller than a ship), and the selected track's gate — the range/bearing window and, for a firm
//! track, the acceleration window around it — with the plots in and near it: the chosen one
//! ringed green, the others orange.

use super::Layer;
use crate::core::ata::inspect::GateView;
use crate::core::geo::EastNorth;
use crate::core::picture::InspectionPicture;
use egui::{Shape, Stroke, vec2};

pub fn draw(layer: &Layer<'_>, ins: &InspectionPicture, selected: Option<u32>) {
    let (v, pal, painter) = (&layer.view, &layer.pal, layer.painter);
    for p in &ins.plots {
        let c = v.to_screen(p.echo.position);
        painter.rect_stroke(
            egui::Rect::from_center_size(c, vec2(5.0, 5.0)),
            0.0,
            Stroke::new(1.0, pal.text),
            egui::StrokeKind::Middle,
        );
    }
    for r in &ins.rejected_plots {
        let c = v.to_screen(r.echo.position);
        if r.reason == crate::core::radar::plots::TOO_SMALL {
            // speckle, hundreds a scan: a dot each, so the crosses of land and of echoes too
            // large stand out
            painter.circle_filled(c, 1.2, pal.alert_caution);
            continue;
        }
        let s = Stroke::new(1.0, pal.alert_caution);
        painter.line_segment([c + vec2(-3.0, -3.0), c + vec2(3.0, 3.0)], s);
        painter.line_segment([c + vec2(-3.0, 3.0), c + vec2(3.0, -3.0)], s);
    }
    let track = selected.and_then(|id| ins.tracks.iter().find(|t| t.id == id)).or(ins.tracks.first());
    let Some(now) = track.and_then(|t| t.now.as_ref()) else {
        return;
    };
    if let Some(g) = &now.gate {
        painter.add(Shape::closed_line(window(layer, g, 1.0), Stroke::new(1.5, pal.radar_fix)));
        if g.acceleration_window > 1.0 {
            let outline = window(layer, g, g.acceleration_window);
            painter.add(Shape::dashed_line(
                &[outline.as_slice(), &outline[..1]].concat(),
                Stroke::new(1.0, pal.radar_fix),
                6.0,
                4.0,
            ));
        }
    }
    for c in &now.candidates {
        let colour = if c.chosen { pal.safe } else { pal.warning };
        painter.circle_stroke(v.to_screen(c.position), if c.chosen { 7.0 } else { 5.0 }, Stroke::new(2.0, colour));
    }
}

/// The gate's window `k` times its size, as screen points around its edge.
fn window(layer: &Layer<'_>, g: &GateView, k: f64) -> Vec<egui::Pos2> {
    let (r0, r1) = ((g.range_m - k * g.half_range_m).max(0.0), g.range_m + k * g.half_range_m);
    let (b0, b1) = (g.bearing_deg - k * g.half_bearing_deg, g.bearing_deg + k * g.half_bearing_deg);
    let at = |r: f64, b: f64| layer.view.to_screen(g.antenna + EastNorth::from_polar(r, b));
    let n = 12;
    let arc = |r: f64, rev: bool| {
        (0..=n).map(move |i| {
            let f = if rev { (n - i) as f64 } else { i as f64 } / n as f64;
            (r, b0 + (b1 - b0) * f)
        })
    };
    arc(r0, false).chain(arc(r1, true)).map(|(r, b)| at(r, b)).collect()
}
