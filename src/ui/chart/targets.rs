//! Radar and AIS targets on the chart.
//!
//! Radar targets after IEC 62288: a target in initial acquisition (its first minute, before its
//! vector is valid) is a broken circle, a tracked target a full circle with its vector, a lost target a circle crossed out, a dangerous target
//! (CPA and TCPA inside the limits) red, thicker, and flashing until it is no longer dangerous.
//! Vectors are true or relative, of 3, 6, 12 or 30 minutes; past positions are dots.
//!
//! AIS targets: a triangle pointing along the heading (COG without one) with a dashed COG/SOG
//! vector; an aid to navigation a diamond, a base station a square; a lost target crossed out; a
//! dangerous one red, flashing bold/thin. A target associated with a radar track is labelled
//! with both.
//!
//! The relative-position view draws each target where a receiver of the nearby-ships message
//! (seed 001, the default profile) would put it — the decoded position and its quantisation
//! cell, which the Picture carries — so the trade-off of the format can be seen against the
//! tracked position.

use super::labels::LabelRank;
use super::{Layer, relative_velocity};
use crate::core::ais::{AisClass, AisContact};
use crate::core::ata::TrackStatus;
use crate::core::geo::{EastNorth, KN_MS};
use crate::core::picture::{Picture, Target};
use crate::core::radar::trails::TrailReference;
use crate::ui::panels::targets::TargetSettings;
use crate::ui::target_trails::TargetTrails;
use egui::{Align2, FontId, Painter, Pos2, Shape, Stroke, vec2};

fn dashed_circle(painter: &Painter, c: Pos2, r: f32, stroke: Stroke) {
    for k in 0..4 {
        let a0 = k as f32 * std::f32::consts::FRAC_PI_2 + 0.25;
        let pts: Vec<Pos2> = (0..=6)
            .map(|i| a0 + i as f32 * (std::f32::consts::FRAC_PI_2 - 0.5) / 6.0)
            .map(|a| c + vec2(a.cos(), a.sin()) * r)
            .collect();
        painter.add(Shape::line(pts, stroke));
    }
}

fn cross(painter: &Painter, c: Pos2, stroke: Stroke) {
    painter.line_segment([c + vec2(-9.0, -9.0), c + vec2(9.0, 9.0)], stroke);
    painter.line_segment([c + vec2(-9.0, 9.0), c + vec2(9.0, -9.0)], stroke);
}

/// Target trails as shown: the display's store, how long, true or relative.
pub struct Trails<'a> {
    pub store: &'a TargetTrails,
    pub span_s: f64,
    pub reference: TrailReference,
}

/// Draws every shown radar target (`own`: own ship's place and velocity in the frame).
pub fn draw_targets(layer: &Layer<'_>, pic: &Picture, own: (EastNorth, EastNorth), s: &TargetSettings, trails: Option<Trails<'_>>, flash_on: bool) {
    let (v, pal, painter) = (&layer.view, &layer.pal, layer.painter);
    let (own, own_velocity) = own;
    for t in &pic.targets.targets {
        let tr = &t.track;
        let c = v.to_screen(tr.position);
        let colour = if t.dangerous { pal.danger } else { pal.own_ship };
        // a dangerous target flashes between bold and thin; it never disappears
        let width = if t.dangerous && flash_on { 3.5 } else { 1.5 };
        match (&trails, pic.time) {
            // the trail: every scan's place over the trail's length
            (Some(trails), Some(now)) => {
                for p in trails.store.trail(tr.id, now, trails.span_s, trails.reference, own) {
                    painter.circle_filled(v.to_screen(p), 1.5, colour.gamma_multiply(0.6));
                }
            }
            // past positions: a dot each 30 s or so, up to 8
            _ => {
                let step = (t.past.len() / 8).max(12).min(t.past.len().max(1));
                for p in t.past.iter().rev().step_by(step).skip(1).take(8) {
                    painter.circle_filled(v.to_screen(*p), 1.8, colour.gamma_multiply(0.7));
                }
            }
        }
        match tr.status {
            TrackStatus::Tentative => dashed_circle(painter, c, 8.0, Stroke::new(width, colour)),
            TrackStatus::Firm if !t.vector_valid => dashed_circle(painter, c, 8.0, Stroke::new(width, colour)),
            TrackStatus::Firm => {
                painter.circle_stroke(c, 7.0, Stroke::new(width, colour));
                let vel = if s.relative_shown(pic) {
                    relative_velocity(pic.radar.frame, tr.velocity, own_velocity)
                } else {
                    tr.velocity
                };
                let tip = v.to_screen(tr.position + vel * (s.vector_min * 60.0));
                painter.line_segment([c, tip], Stroke::new(width, colour));
            }
            TrackStatus::Lost => {
                painter.circle_stroke(c, 7.0, Stroke::new(width, pal.warning));
                cross(painter, c, Stroke::new(width, pal.warning));
            }
        }
        let rank = if t.dangerous { LabelRank::Dangerous } else { LabelRank::Target };
        layer.labels.want(
            rank,
            c + vec2(9.0, 6.0),
            Align2::LEFT_TOP,
            format!("{}", tr.id),
            FontId::monospace(11.0),
            colour,
        );
        if s.relpos_view {
            relpos_cell(layer, own, t, pic);
        }
    }
}

/// Draws every AIS target with a position (`ais`, the picture's, nearest first), on the screen,
/// while the radar's frame is the chart's (`on_chart`).
pub fn draw_ais(layer: &Layer<'_>, ais: &[AisContact], on_chart: bool, own_velocity: EastNorth, s: &TargetSettings, flash_on: bool) {
    // AIS gives latitude and longitude: off the chart's frame there is nowhere to put them
    if !on_chart {
        return;
    }
    let (v, pal, painter) = (&layer.view, &layer.pal, layer.painter);
    for a in ais {
        let Some(p) = a.position else { continue };
        let at = layer.plane.to_local(p);
        let c = v.to_screen(at);
        if !painter.clip_rect().expand(40.0).contains(c) {
            continue;
        }
        let colour = if a.dangerous {
            pal.danger
        } else if a.lost {
            pal.warning
        } else {
            pal.ais
        };
        let width = if a.dangerous && flash_on { 3.5 } else { 1.5 };
        let stroke = Stroke::new(width, colour);
        match a.target.class {
            AisClass::AidToNavigation => {
                painter.add(Shape::closed_line(
                    vec![c + vec2(0.0, -7.0), c + vec2(7.0, 0.0), c + vec2(0.0, 7.0), c + vec2(-7.0, 0.0)],
                    stroke,
                ));
            }
            AisClass::BaseStation => {
                painter.rect_stroke(egui::Rect::from_center_size(c, vec2(11.0, 11.0)), 0.0, stroke, egui::StrokeKind::Middle);
            }
            _ => {
                let dir = v.screen_angle(a.target.heading_deg.or(a.target.cog_deg).unwrap_or(0.0));
                let (f, r) = (vec2(dir.sin(), -dir.cos()), vec2(dir.cos(), dir.sin()));
                let tri = vec![c + f * 11.0, c - f * 6.0 + r * 6.0, c - f * 6.0 - r * 6.0];
                painter.add(Shape::closed_line(tri, stroke));
                if let (Some(sog), Some(cog), false) = (a.target.sog_kn, a.target.cog_deg, a.lost) {
                    let vel = EastNorth::from_polar(sog * KN_MS, cog);
                    let vel = if s.relative_vectors { vel - own_velocity } else { vel };
                    let tip = v.to_screen(at + vel * (s.vector_min * 60.0));
                    painter.add(Shape::dashed_line(&[c, tip], Stroke::new(width, colour), 5.0, 3.0));
                }
            }
        }
        if a.lost {
            cross(painter, c, stroke);
        }
        let label = match (&a.target.name, a.track) {
            (Some(n), Some(id)) => format!("{n} = {id}"),
            (Some(n), None) => n.clone(),
            (None, Some(id)) => format!("{} = {id}", a.target.mmsi),
            (None, None) => format!("{}", a.target.mmsi),
        };
        // the picture lists AIS ships nearest first: the nearest keep their names
        let rank = if a.dangerous { LabelRank::Dangerous } else { LabelRank::Ais };
        layer
            .labels
            .want(rank, c + vec2(9.0, -14.0), Align2::LEFT_TOP, label, FontId::proportional(10.0), colour);
    }
}

/// The decoded position of a target in the nearby-ships message and its quantisation cell.
fn relpos_cell(layer: &Layer<'_>, own: EastNorth, t: &Target, pic: &Picture) {
    let (v, painter, colour) = (&layer.view, layer.painter, layer.pal.relpos);
    let Some(cell) = pic.relpos.iter().find(|r| r.track == t.track.id).and_then(|r| r.cell) else {
        painter.text(
            v.to_screen(t.track.position) + vec2(9.0, -16.0),
            Align2::LEFT_TOP,
            "beyond Dmax",
            FontId::proportional(10.0),
            colour,
        );
        return;
    };
    let (b, half) = (cell.bearing_deg, cell.bearing_half_width_deg);
    let arc = |r: f64, k: i32| v.to_screen(own + EastNorth::from_polar(r, b - half + 2.0 * half * k as f64 / 8.0));
    let mut pts: Vec<Pos2> = (0..=8).map(|k| arc(cell.range_lo_m, k)).collect();
    pts.extend((0..=8).rev().map(|k| arc(cell.range_hi_m, k)));
    pts.push(pts[0]);
    painter.add(Shape::line(pts, Stroke::new(1.0, colour)));
    let d = v.to_screen(own + EastNorth::from_polar(cell.range_m, b));
    painter.add(Shape::convex_polygon(
        vec![d + vec2(0.0, -4.0), d + vec2(4.0, 0.0), d + vec2(0.0, 4.0), d + vec2(-4.0, 0.0)],
        colour,
        Stroke::NONE,
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geo::{LatLon, LocalPlane};

    /// Forty moored ships within 300 m, as at Harlingen, drawn into a real egui frame: the names
    /// painted do not overlap, some gave way, and the nearest ship's name is among those kept.
    #[test]
    fn a_crowded_harbour_s_ais_names_do_not_pile_up() {
        let plane = LocalPlane::new(LatLon::new(53.17, 5.42));
        let contacts: Vec<AisContact> = (0..40)
            .map(|k| {
                let at = EastNorth::from_polar(30.0 + 7.0 * k as f64, 40.0 + 13.0 * k as f64);
                AisContact {
                    target: crate::core::ais::AisTarget {
                        name: Some(format!("SHIP {k}")),
                        position: Some(plane.to_latlon(at)),
                        cog_deg: Some(0.0),
                        sog_kn: Some(0.0),
                        ..crate::core::ais::AisTarget::heard(244_000_000 + k, AisClass::A, crate::core::sensors::UtcTime::from_seconds(0.0))
                    },
                    position: Some(plane.to_latlon(at)),
                    range_m: Some(at.norm_m()),
                    bearing_deg: Some(at.bearing_deg()),
                    cpa_m: None,
                    tcpa_s: None,
                    rel_speed_kn: None,
                    lost: false,
                    dangerous: false,
                    track: None,
                }
            })
            .collect();
        let ctx = egui::Context::default();
        let screen = egui::Rect::from_min_size(Pos2::ZERO, vec2(800.0, 600.0));
        let mut gave_way = 0;
        let mut out = ctx.run_ui(
            egui::RawInput {
                screen_rect: Some(screen),
                ..Default::default()
            },
            |ui| {
                let painter = ui.ctx().layer_painter(egui::LayerId::background());
                let layer = Layer {
                    painter: &painter,
                    ctx: None,
                    view: crate::ui::view::ChartView::new(EastNorth::default(), 1.0, screen),
                    plane,
                    pal: crate::ui::palette::DAY,
                    labels: Default::default(),
                };
                draw_ais(&layer, &contacts, true, EastNorth::default(), &TargetSettings::default(), false);
                gave_way = layer.labels.paint(&painter);
            },
        );
        let texts: Vec<(String, egui::Rect)> = out
            .shapes
            .iter()
            .filter_map(|c| match &c.shape {
                Shape::Text(t) => Some((t.galley.text().to_string(), t.visual_bounding_rect())),
                _ => None,
            })
            .collect();
        // the font atlas this frame made is for a renderer, which a test has not
        out.textures_delta.clear();
        assert!(gave_way > 0 && texts.len() + gave_way == 40, "{} painted, {gave_way} gave way", texts.len());
        for (i, a) in texts.iter().enumerate() {
            for b in &texts[i + 1..] {
                assert!(!a.1.shrink(0.5).intersects(b.1.shrink(0.5)), "{a:?} over {b:?}");
            }
        }
        assert!(texts.iter().any(|(t, _)| t == "SHIP 0"), "the nearest ship's name");
    }
}
