//! Own ship: the 95 % circle while dead reckoning, the heading line to the range edge, the
//! COG/SOG vector with minute marks, and the symbol (to scale when zoomed in).

use super::Layer;
use crate::core::geo::{EastNorth, NM_M};
use crate::core::picture::Picture;
use crate::ui::VECTOR_MIN;
use egui::{Align2, Color32, FontId, Pos2, Shape, Stroke, vec2};

/// What the navigator chose to see of own ship.
#[derive(Debug, Clone, Copy)]
pub struct Shown {
    /// Off only while its key is held (IEC 62388: the heading line may be hidden temporarily).
    pub heading_line: bool,
    /// The bow in the display's frame.
    pub bow_deg: Option<f64>,
}

pub fn draw(layer: &Layer<'_>, pic: &Picture, own: EastNorth, antenna: Pos2, range_nm: f64, shown: Shown) {
    let (pal, painter, v) = (&layer.pal, layer.painter, &layer.view);
    if let Some(sigma) = pic.own_ship.dr_sigma_m {
        let r = (2.45 * sigma / v.metres_per_point) as f32;
        painter.circle_stroke(antenna, r, Stroke::new(2.0, pal.warning));
        layer.labels.want(
            super::labels::LabelRank::Target,
            antenna + vec2(r * 0.7071 + 4.0, r * 0.7071 + 4.0),
            Align2::LEFT_TOP,
            format!("DR ±{:.0} m (95 %)", 2.45 * sigma),
            FontId::proportional(12.0),
            pal.warning,
        );
    }
    // in the radar's bow-up frame (no heading) the heading line is the bow's, straight up
    if let (Some(h), true) = (shown.bow_deg, shown.heading_line) {
        painter.line_segment(
            [antenna, v.to_screen(own + EastNorth::from_polar(range_nm * NM_M, h))],
            Stroke::new(1.0, pal.own_ship),
        );
    }
    // a course over the ground has no direction in the bow-up frame: its heading is unknown
    let bow_up = pic.radar.frame == crate::core::picture::RadarFrame::HeadUpRelative;
    if let (Some(c), Some(s), false) = (pic.own_ship.cog_deg, pic.own_ship.sog_kn, bow_up) {
        let len = s * NM_M * VECTOR_MIN / 60.0;
        let tip = v.to_screen(own + EastNorth::from_polar(len, c));
        painter.line_segment([antenna, tip], Stroke::new(2.0, pal.own_ship));
        for m in 1..VECTOR_MIN as i32 {
            let p = v.to_screen(own + EastNorth::from_polar(len * m as f64 / VECTOR_MIN, c));
            painter.circle_filled(p, 1.5, pal.own_ship);
        }
    }
    let length_m = pic.chart.as_ref().map(|c| c.own_ship_length_m);
    match length_m.filter(|l| (l / v.metres_per_point) as f32 > 12.0) {
        Some(l) => hull(layer, shown.bow_deg.unwrap_or(0.0), own, l),
        None => {
            painter.circle_stroke(antenna, 6.0, Stroke::new(1.5, pal.own_ship));
            painter.circle_stroke(antenna, 11.0, Stroke::new(1.0, pal.own_ship));
        }
    }
}

/// To scale: a ship outline along the heading.
fn hull(layer: &Layer<'_>, heading_deg: f64, own: EastNorth, l: f64) {
    let b = l / 5.0;
    let outline = [
        (0.0, 0.5 * l),
        (0.5 * b, 0.2 * l),
        (0.5 * b, -0.5 * l),
        (-0.5 * b, -0.5 * l),
        (-0.5 * b, 0.2 * l),
    ];
    let (s, c) = heading_deg.to_radians().sin_cos();
    let pts = outline
        .iter()
        .map(|(x, y)| layer.view.to_screen(own + EastNorth::new(x * c + y * s, -x * s + y * c)))
        .collect();
    layer
        .painter
        .add(Shape::convex_polygon(pts, Color32::TRANSPARENT, Stroke::new(1.5, layer.pal.own_ship)));
}
