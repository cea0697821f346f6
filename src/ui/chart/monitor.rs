//! The route monitor's picture: the area earlier voyages kept to (Step B, the paper's
//! quadrilateral, and Lookout's route band dashed) and the look-ahead (Step C) with its
//! predicted positions; where the predicted track meets a hazard of the ENC (anti-grounding),
//! the track in the alarm's colour up to it and the hazard ringed.

use super::Layer;
use crate::core::monitor::StepResult;
use crate::core::picture::Picture;
use egui::{Align2, FontId, Pos2, Rect, Shape, Stroke, vec2};

pub fn draw(layer: &Layer<'_>, pic: &Picture) {
    let Some(m) = &pic.monitor else { return };
    let Some(r) = &m.last else { return };
    let (pal, painter) = (&layer.pal, layer.painter);
    if let Some(h) = &r.history {
        let q: Vec<Pos2> = h.areas.quadrilateral.iter().map(|&c| layer.screen(c)).collect();
        if q.len() >= 3 {
            let mut closed = q.clone();
            closed.push(q[0]);
            painter.add(Shape::line(closed, Stroke::new(1.5, pal.history_area)));
        }
        painter.circle_stroke(layer.screen(h.areas.mid), 3.0, Stroke::new(1.0, pal.history_area));
        if let (Some(_), Some(band)) = (h.areas.band, &m.band_outline) {
            let mut outline: Vec<Pos2> = band.iter().map(|&p| layer.screen(p)).collect();
            if let Some(&first) = outline.first() {
                outline.push(first);
                painter.add(Shape::dashed_line(&outline, Stroke::new(1.5, pal.history_area), 5.0, 4.0));
            }
        }
    }
    lookahead(layer, r);
}

fn lookahead(layer: &Layer<'_>, r: &StepResult) {
    let (pal, painter) = (&layer.pal, layer.painter);
    let from = layer.screen(r.fix.position);
    let to = layer.screen(r.lookahead.predicted_at_horizon);
    let colour = if r.lookahead.ok { pal.lookahead } else { pal.warning };
    if let Some(g) = &r.lookahead.grounding {
        let at = layer.screen(g.position);
        painter.line_segment([from, at], Stroke::new(3.0, pal.danger));
        painter.circle_stroke(at, 9.0, Stroke::new(2.5, pal.danger));
        let what = g.kind.describe();
        layer.labels.want(
            super::labels::LabelRank::Dangerous,
            at + vec2(12.0, -10.0),
            Align2::LEFT_BOTTOM,
            format!("{what} ({}) in {:.1} min", g.what, g.in_s / 60.0),
            FontId::proportional(12.0),
            pal.danger,
        );
    }
    painter.add(Shape::dashed_line(&[from, to], Stroke::new(1.5, colour), 6.0, 4.0));
    painter.circle_stroke(to, 4.0, Stroke::new(1.5, colour));
    layer.labels.want(
        super::labels::LabelRank::Waypoint,
        to + vec2(6.0, 0.0),
        Align2::LEFT_CENTER,
        format!("{:.0} min", r.lookahead.horizon_s / 60.0),
        FontId::proportional(11.0),
        colour,
    );
    if let Some(p) = r.lookahead.predicted_at_next_eta {
        painter.rect_stroke(
            Rect::from_center_size(layer.screen(p), vec2(7.0, 7.0)),
            0.0,
            Stroke::new(1.5, colour),
            egui::StrokeKind::Middle,
        );
    }
    if let Some(t) = r.lookahead.leaves_in_s {
        let f = (t / r.lookahead.horizon_s).clamp(0.0, 1.0) as f32;
        let x = from + (to - from) * f;
        let d = 5.0;
        painter.line_segment([x + vec2(-d, -d), x + vec2(d, d)], Stroke::new(2.5, pal.warning));
        painter.line_segment([x + vec2(-d, d), x + vec2(d, -d)], Stroke::new(2.5, pal.warning));
    }
}
