//! The ENC's point symbols, drawn at a fixed size on the screen as ECDIS draws them: buoys by
//! shape and colour (with a cardinal mark's topmark), beacons, lights (the flare, a sector's
//! arc and legs), dangers (the isolated-danger symbol in magenta), landmarks and soundings.
//! Simplified from S-52's symbol library: the shapes a navigator reads, not its exact drawings.

use super::Layer;
use crate::core::enc::portrayal::{BuoyShape, ChartColour, DangerKind, Symbol};
use crate::ui::chart_colours::colour;
use egui::{Align2, Color32, FontId, Pos2, Shape, Stroke, pos2, vec2};

fn c(layer: &Layer<'_>, token: ChartColour) -> Color32 {
    colour(&layer.pal.chart, token)
}

/// A sounding: whole metres, the decimetres smaller and lower beside them (S-52's figures),
/// black at or shallower than the safety depth, grey deeper.
pub fn sounding(layer: &Layer<'_>, at: Pos2, depth_m: f64, shallow: bool) {
    let ink = c(layer, if shallow { ChartColour::SNDG2 } else { ChartColour::SNDG1 });
    // in decimetres first, so 4.96 m is 5.0, not 4 and 10; a drying height is underlined
    let dm = (depth_m.abs() * 10.0).round() as i64;
    let (whole, tenths) = (dm / 10, dm % 10);
    let r = layer
        .painter
        .text(at, Align2::CENTER_CENTER, format!("{whole}"), FontId::proportional(11.0), ink);
    if depth_m < 0.0 {
        layer.painter.line_segment([r.left_bottom(), r.right_bottom()], egui::Stroke::new(1.0, ink));
    }
    if tenths > 0 && whole < 31 {
        layer.painter.text(
            pos2(r.right(), r.bottom() - 2.0),
            Align2::LEFT_CENTER,
            format!("{tenths}"),
            FontId::proportional(8.0),
            ink,
        );
    }
}

/// A cardinal topmark above `top`: two cones, points up (N), down (S), apart (E) or together (W).
fn topmark(layer: &Layer<'_>, top: Pos2, quadrant: char) {
    let ink = c(layer, ChartColour::CHBLK);
    let cone = |base_y: f32, up: bool| {
        let tip = if up { base_y - 4.0 } else { base_y + 4.0 };
        Shape::convex_polygon(vec![pos2(top.x - 3.0, base_y), pos2(top.x + 3.0, base_y), pos2(top.x, tip)], ink, Stroke::NONE)
    };
    let (upper, lower) = match quadrant {
        'N' => (true, true),
        'S' => (false, false),
        'E' => (true, false),
        _ => (false, true),
    };
    let y = top.y - 2.0;
    layer.painter.add(cone(if upper { y - 5.0 } else { y - 9.0 }, upper));
    layer.painter.add(cone(if lower { y } else { y - 4.0 }, lower));
}

fn buoy(layer: &Layer<'_>, at: Pos2, shape: BuoyShape, colours: &[ChartColour], cardinal: Option<char>) {
    let fill = colours.first().map_or(c(layer, ChartColour::CHGRD), |t| c(layer, *t));
    let band = colours.get(1).map(|t| c(layer, *t));
    let edge = Stroke::new(1.0, c(layer, ChartColour::CHBLK));
    let p = layer.painter;
    // the buoy stands on its position: the symbol's base there, leaning as S-52's do not
    let top = match shape {
        BuoyShape::Conical => {
            p.add(Shape::convex_polygon(
                vec![pos2(at.x - 5.0, at.y), pos2(at.x + 5.0, at.y), pos2(at.x, at.y - 10.0)],
                fill,
                edge,
            ));
            at.y - 10.0
        }
        BuoyShape::Can => {
            let r = egui::Rect::from_min_max(pos2(at.x - 4.5, at.y - 8.0), pos2(at.x + 4.5, at.y));
            p.rect_filled(r, 0.0, fill);
            if let Some(b) = band {
                p.rect_filled(egui::Rect::from_min_max(pos2(r.left(), r.center().y), r.max), 0.0, b);
            }
            p.rect_stroke(r, 0.0, edge, egui::StrokeKind::Middle);
            r.top()
        }
        BuoyShape::Pillar | BuoyShape::Spar => {
            let w = if shape == BuoyShape::Pillar { 3.5 } else { 1.8 };
            let r = egui::Rect::from_min_max(pos2(at.x - w, at.y - 12.0), pos2(at.x + w, at.y));
            p.rect_filled(r, 0.0, fill);
            if let Some(b) = band {
                p.rect_filled(egui::Rect::from_min_max(pos2(r.left(), r.center().y), r.max), 0.0, b);
            }
            p.rect_stroke(r, 0.0, edge, egui::StrokeKind::Middle);
            r.top()
        }
        BuoyShape::Spherical | BuoyShape::Other => {
            p.circle(pos2(at.x, at.y - 4.5), 4.5, fill, edge);
            at.y - 9.0
        }
    };
    // the position itself: a small circle at the base, as on the chart
    p.circle_stroke(at, 2.0, edge);
    if let Some(q) = cardinal {
        topmark(layer, pos2(at.x, top), q);
    }
}

fn beacon(layer: &Layer<'_>, at: Pos2, colours: &[ChartColour], cardinal: Option<char>) {
    let fill = colours.first().map_or(c(layer, ChartColour::CHBLK), |t| c(layer, *t));
    let edge = Stroke::new(1.0, c(layer, ChartColour::CHBLK));
    layer.painter.line_segment([at, pos2(at.x, at.y - 12.0)], Stroke::new(2.0, fill));
    layer.painter.line_segment([pos2(at.x - 4.0, at.y), pos2(at.x + 4.0, at.y)], edge);
    layer
        .painter
        .rect_filled(egui::Rect::from_center_size(pos2(at.x, at.y - 12.0), vec2(5.0, 5.0)), 0.0, fill);
    if let Some(q) = cardinal {
        topmark(layer, pos2(at.x, at.y - 15.0), q);
    }
}

/// The flare, leaning at 135° from the light as S-52's LIGHTS flare does; a sector's arc at
/// 40 points in the light's colour and its limits dashed (bearings from seaward, so the arc
/// lies the other way round from them).
fn light(layer: &Layer<'_>, at: Pos2, token: ChartColour, sector_deg: Option<(f64, f64)>) {
    let ink = c(layer, token);
    let dir = |bearing_deg: f64| {
        let a = layer.view.screen_angle(bearing_deg);
        vec2(a.sin(), -a.cos())
    };
    match sector_deg {
        None => {
            let d = vec2(std::f32::consts::FRAC_1_SQRT_2, std::f32::consts::FRAC_1_SQRT_2);
            let n = vec2(-d.y, d.x);
            let flare = vec![at + d * 3.0, at + d * 9.0 + n * 3.0, at + d * 16.0, at + d * 9.0 - n * 3.0];
            layer
                .painter
                .add(Shape::convex_polygon(flare, ink, Stroke::new(0.8, c(layer, ChartColour::CHBLK))));
        }
        Some((from, to)) => {
            let (a, mut b) = (from + 180.0, to + 180.0);
            if b < a {
                b += 360.0;
            }
            let arc: Vec<Pos2> = (0..=32).map(|k| at + dir(a + (b - a) * k as f64 / 32.0) * 40.0).collect();
            layer.painter.add(Shape::line(arc, Stroke::new(3.0, ink)));
            for leg in [a, b] {
                layer.painter.extend(Shape::dashed_line(
                    &[at, at + dir(leg) * 60.0],
                    Stroke::new(0.8, c(layer, ChartColour::CHBLK)),
                    5.0,
                    4.0,
                ));
            }
        }
    }
}

fn danger(layer: &Layer<'_>, at: Pos2, kind: DangerKind, isolated: bool, depth_m: Option<f64>) {
    let p = layer.painter;
    if isolated {
        // S-52's ISODGR01: a magenta circle with a cross, whatever the kind
        let ink = c(layer, ChartColour::CHMGD);
        p.circle_stroke(at, 7.0, Stroke::new(2.0, ink));
        for d in [vec2(4.0, 4.0), vec2(4.0, -4.0)] {
            p.line_segment([at - d, at + d], Stroke::new(2.0, ink));
        }
        return;
    }
    let ink = c(layer, ChartColour::CHBLK);
    let s = Stroke::new(1.2, ink);
    match kind {
        DangerKind::Wreck => {
            p.line_segment([at - vec2(7.0, 0.0), at + vec2(7.0, 0.0)], s);
            for x in [-3.5, 0.0, 3.5] {
                p.line_segment([at + vec2(x, -3.0), at + vec2(x, 3.0)], s);
            }
        }
        DangerKind::Rock => {
            for d in [vec2(4.0, 0.0), vec2(0.0, 4.0), vec2(3.0, 3.0), vec2(3.0, -3.0)] {
                p.line_segment([at - d, at + d], s);
            }
        }
        DangerKind::Obstruction => {
            p.extend(Shape::dotted_line(
                &(0..=16)
                    .map(|k| at + vec2((k as f32 / 16.0 * std::f32::consts::TAU).cos(), (k as f32 / 16.0 * std::f32::consts::TAU).sin()) * 6.0)
                    .collect::<Vec<_>>(),
                ink,
                2.5,
                0.8,
            ));
        }
    }
    if let Some(d) = depth_m {
        sounding(layer, at + vec2(0.0, 11.0), d, true);
    }
}

/// The symbol of a point feature at `at`; with `labels`, its name (and a light's description)
/// beside it.
pub fn symbol(layer: &Layer<'_>, at: Pos2, s: &Symbol, labels: bool, name: Option<&str>) {
    match s {
        Symbol::Buoy { shape, colours, cardinal } => buoy(layer, at, *shape, colours, *cardinal),
        Symbol::Beacon { colours, cardinal } => beacon(layer, at, colours, *cardinal),
        Symbol::Light {
            colour: token,
            sector_deg,
            description,
        } => {
            light(layer, at, *token, *sector_deg);
            if labels {
                layer.painter.text(
                    at + vec2(10.0, 10.0),
                    Align2::LEFT_TOP,
                    description,
                    FontId::proportional(10.0),
                    c(layer, ChartColour::CHBLK),
                );
            }
            return;
        }
        Symbol::Danger { kind, isolated, depth_m } => danger(layer, at, *kind, *isolated, *depth_m),
        Symbol::TrafficDirection { orient_deg } => traffic_arrow(layer, at, *orient_deg),
        Symbol::Mark => {
            let r = egui::Rect::from_center_size(at, vec2(5.0, 5.0));
            layer
                .painter
                .rect_stroke(r, 0.0, Stroke::new(1.2, c(layer, ChartColour::CHBLK)), egui::StrokeKind::Middle);
        }
    }
    if let (true, Some(name)) = (labels, name) {
        layer.painter.text(
            at + vec2(8.0, -6.0),
            Align2::LEFT_BOTTOM,
            name,
            FontId::proportional(10.0),
            c(layer, ChartColour::CHBLK),
        );
    }
}

/// A traffic lane's arrow, 24 points long, pointing the way traffic goes; a lane of no given
/// direction gets its outline of a double-headed one.
fn traffic_arrow(layer: &Layer<'_>, at: Pos2, orient_deg: Option<f64>) {
    let stroke = Stroke::new(2.0, c(layer, ChartColour::TRFCD));
    let angle = orient_deg.map_or(0.0, |b| layer.view.screen_angle(b));
    let (s, co) = angle.sin_cos();
    // screen direction of the bearing: up is −y
    let along = vec2(s, -co);
    let across = vec2(co, s);
    let (tail, head) = (at - along * 12.0, at + along * 12.0);
    layer.painter.line_segment([tail, head], stroke);
    let heads: &[(Pos2, f32)] = if orient_deg.is_some() { &[(head, 1.0)] } else { &[(head, 1.0), (tail, -1.0)] };
    for &(tip, way) in heads {
        let back = tip - along * (6.0 * way);
        layer.painter.line_segment([tip, back + across * 4.0], stroke);
        layer.painter.line_segment([tip, back - across * 4.0], stroke);
    }
}
