//! The radar fix (seed 000 Ph2-D) on the chart: while a fix is proposed, the earlier voyage's
//! frame (yellow) and over it the current picture's window (blue) placed where the match puts
//! it, transparent where no echo; the search window and the candidate; and outside the safe
//! width, the arrow back into the corridor.

use super::Layer;
use crate::core::fix::image::BinaryImage;
use crate::core::geo::{EastNorth, LatLon};
use crate::core::picture::{OverlayKey, Picture, RadarFixOverlay, RadarFixPicture};
use egui::{Align2, Color32, FontId, Pos2, Stroke, vec2};

/// The overlay's two textures and which proposal they show (uploaded once per proposal).
pub struct FixTextures {
    key: OverlayKey,
    reference: egui::TextureHandle,
    current: egui::TextureHandle,
}

pub fn draw(layer: &Layer<'_>, pic: &Picture, ctx: &egui::Context, textures: &mut Option<FixTextures>) {
    match &pic.radar_fix_overlay {
        Some(im) => overlay(layer, im, ctx, textures),
        None => *textures = None,
    }
    let (pal, painter) = (&layer.pal, layer.painter);
    if let Some(RadarFixPicture::Proposed(p)) = &pic.radar_fix {
        let c = layer.screen(p.position);
        painter.add(egui::Shape::closed_line(
            square(layer, p.position, p.window_m).to_vec(),
            Stroke::new(1.5, pal.fix_window),
        ));
        let d = 8.0;
        painter.line_segment([c + vec2(-d, 0.0), c + vec2(d, 0.0)], Stroke::new(3.0, pal.fix_candidate));
        painter.line_segment([c + vec2(0.0, -d), c + vec2(0.0, d)], Stroke::new(3.0, pal.fix_candidate));
    }
    if let (Some(r), Some(own_p)) = (pic.monitor.as_ref().and_then(|m| m.last.as_ref()), pic.own_ship.position) {
        if let Some(g) = &r.guidance {
            let from = layer.screen(own_p);
            let to = layer.screen(g.corridor_point);
            painter.arrow(from, to - from, Stroke::new(3.0, pal.warning));
            painter.text(
                to + vec2(6.0, 6.0),
                Align2::LEFT_TOP,
                format!("{:03.0}° {:.0} m", g.to_corridor_deg, g.to_corridor_m),
                FontId::proportional(13.0),
                pal.warning,
            );
        }
    }
}

fn overlay(layer: &Layer<'_>, im: &RadarFixOverlay, ctx: &egui::Context, textures: &mut Option<FixTextures>) {
    if textures.as_ref().is_none_or(|t| t.key != im.key) {
        let pal = &layer.pal;
        *textures = Some(FixTextures {
            key: im.key,
            reference: ctx.load_texture(
                "radar-fix-reference",
                binary_to_colour(&im.reference, pal.fix_reference),
                egui::TextureOptions::NEAREST,
            ),
            current: ctx.load_texture(
                "radar-fix-current",
                binary_to_colour(&im.current, pal.fix_current),
                egui::TextureOptions::NEAREST,
            ),
        });
    }
    let Some(t) = textures else { return };
    let placed: [(LatLon, f64, &egui::TextureHandle); 2] = [
        (im.reference_centre, im.reference.width as f64 * im.metres_per_px, &t.reference),
        (im.current_centre, im.current.width as f64 * im.metres_per_px, &t.current),
    ];
    for (centre, side_m, tex) in placed {
        // north-up images, turned with the view (head up, course up)
        let corners = square(layer, centre, side_m);
        let mut mesh = egui::Mesh::with_texture(tex.id());
        for (p, uv) in corners
            .iter()
            .zip([Pos2::new(0.0, 0.0), Pos2::new(1.0, 0.0), Pos2::new(1.0, 1.0), Pos2::new(0.0, 1.0)])
        {
            mesh.vertices.push(egui::epaint::Vertex {
                pos: *p,
                uv,
                color: Color32::WHITE,
            });
        }
        mesh.indices.extend_from_slice(&[0, 1, 2, 0, 2, 3]);
        layer.painter.add(egui::Shape::mesh(mesh));
    }
}

/// The screen corners of a north-up square of `side_m` around `centre`: north-west, north-east,
/// south-east, south-west.
fn square(layer: &Layer<'_>, centre: LatLon, side_m: f64) -> [Pos2; 4] {
    let c = layer.plane.to_local(centre);
    let h = side_m / 2.0;
    [(-h, h), (h, h), (h, -h), (-h, -h)].map(|(e, n)| layer.view.to_screen(c + EastNorth::new(e, n)))
}

/// A binary radar image as a texture: `on` where there is an echo, transparent elsewhere.
fn binary_to_colour(im: &BinaryImage, on: Color32) -> egui::ColorImage {
    let mut px = vec![Color32::TRANSPARENT; im.width * im.height];
    for y in 0..im.height {
        for x in 0..im.width {
            if im.get(x, y) {
                px[y * im.width + x] = on;
            }
        }
    }
    egui::ColorImage {
        size: [im.width, im.height],
        pixels: px,
        source_size: egui::vec2(im.width as f32, im.height as f32),
    }
}
