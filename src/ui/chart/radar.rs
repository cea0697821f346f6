//! The radar on the chart: the sweep on the GPU (the polar image through `shaders/ppi.wgsl`),
//! the sweep line, and the range rings with their labels.

use super::Layer;
use crate::core::geo::{EastNorth, NM_M};
use crate::core::picture::Picture;
use crate::core::radar::trails::EchoTrails;
use crate::ui::RangeScale;
use crate::ui::radar_layer::{PpiUniforms, RadarUploads};
use eframe::egui_wgpu;
use egui::{Align2, FontId, Pos2, Stroke, vec2};

/// Echo trails as the sweep draws them: the grid, how long they last (seconds; very long is
/// continuous), and own ship's antenna in the frame.
pub struct TrailsShown<'a> {
    pub grid: &'a EchoTrails,
    pub span_s: f64,
    pub own: EastNorth,
}

/// Where gain, sea and rain act on the display: the threshold per range cell and the rain
/// differentiator's length (the simulated radar's are applied before its spokes are sent).
pub struct DisplayControls<'a> {
    pub thresholds: &'a [u8],
    pub rain_cells: usize,
}

/// The radar image drawn around the antenna, with its echo trails when shown.
pub fn sweep(layer: &Layer<'_>, pic: &Picture, antenna: Pos2, uploads: &mut RadarUploads, trails: Option<TrailsShown<'_>>, controls: DisplayControls<'_>) {
    let rect = layer.view.rect;
    let Some(now) = pic.time else { return };
    let u = PpiUniforms {
        rect_min: [rect.min.x, rect.min.y],
        rect_size: [rect.width(), rect.height()],
        antenna: [antenna.x, antenna.y],
        metres_per_point: layer.view.metres_per_point as f32,
        range_m: pic.radar.range_m as f32,
        now_s: 0.0,
        afterglow_s: 2.0,
        rain_cells: controls.rain_cells as f32,
        spokes: 0.0,
        cells: 0.0,
        max_age_s: 7.5,
        up_rad: layer.view.up_deg.to_radians() as f32,
        _pad: 0.0,
        colour: layer.pal.echo,
        trail_offset: trails.as_ref().map_or([0.0; 2], |t| {
            let d = t.grid.centre - t.own;
            [d.east_m as f32, d.north_m as f32]
        }),
        trail_span_s: trails.as_ref().map_or(0.0, |t| t.span_s as f32),
        ..bytemuck::Zeroable::zeroed()
    };
    let cb = uploads.callback(&pic.radar_image, u, now, trails.map(|t| t.grid), controls.thresholds);
    layer.painter.add(egui_wgpu::Callback::new_paint_callback(rect, cb));
}

/// The sweep line and, when on, the range rings of the range scale.
pub fn rings(layer: &Layer<'_>, pic: &Picture, own: EastNorth, antenna: Pos2, range: RangeScale, rings_on: bool) {
    let (pal, painter, v) = (&layer.pal, layer.painter, &layer.view);
    if pic.radar.sweeping(pic.time) {
        let sweep = EastNorth::from_polar(pic.radar.range_m, pic.radar.sweep_bearing_deg);
        painter.line_segment([antenna, v.to_screen(own + sweep)], Stroke::new(1.5, pal.sweep));
    }
    if !rings_on {
        return;
    }
    let mut k = 1;
    while (k as f64) * range.ring_nm <= range.range_nm + 1e-9 {
        // to a thousandth: 0.3, not 0.30000000000000004
        let r_nm = (k as f64 * range.ring_nm * 1000.0).round() / 1000.0;
        let r = (r_nm * NM_M / v.metres_per_point) as f32;
        painter.circle_stroke(antenna, r, Stroke::new(1.0, pal.rings));
        layer.labels.want(
            super::labels::LabelRank::Ring,
            antenna + vec2(r * 0.7071 + 3.0, -r * 0.7071 - 3.0),
            Align2::LEFT_BOTTOM,
            format!("{r_nm}"),
            FontId::monospace(11.0),
            pal.rings,
        );
        k += 1;
    }
}
