//! Tracked targets on the chart and in the target list.
//!
//! Symbols after IEC 62288: an acquiring (tentative) target is a broken circle, a tracked
//! target a full circle with its vector, a lost target a circle crossed out, a dangerous target
//! (CPA and TCPA inside the limits) red, thicker, and flashing until it is no longer dangerous.
//! Vectors are true or relative, of 3, 6, 12 or 30 minutes; past positions are dots.
//!
//! The relative-position view draws each target where a receiver of the nearby-ships message
//! (seed 001, the default profile) would put it — the decoded position and its quantisation
//! cell — so the trade-off of the format can be seen against the tracked position.

use super::palette::Palette;
use super::view::ChartView;
use crate::core::alerts::{AlertState, Priority};
use crate::core::ata::TrackStatus;
use crate::core::engine::{Picture, Target};
use crate::core::geo::{EastNorth, NM_M};
use crate::core::relpos::RelPosFormat;
use crate::core::sensors::Command;
use egui::{Align2, Color32, FontId, Painter, Pos2, Shape, Stroke, vec2};

pub const VECTOR_TIMES_MIN: [f64; 4] = [3.0, 6.0, 12.0, 30.0];

/// How targets are shown (part of the UI state).
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSettings {
    pub vector_min: f64,
    pub relative_vectors: bool,
    pub sort_by_tcpa: bool,
    pub relpos_view: bool,
}

impl Default for TargetSettings {
    fn default() -> Self {
        Self {
            vector_min: 6.0,
            relative_vectors: false,
            sort_by_tcpa: true,
            relpos_view: false,
        }
    }
}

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

/// Draws every shown target.
pub fn draw_targets(
    painter: &Painter,
    v: &ChartView,
    pic: &Picture,
    own: EastNorth,
    own_velocity: EastNorth,
    s: &TargetSettings,
    pal: &Palette,
    flash_on: bool,
) {
    for t in &pic.targets.targets {
        let tr = &t.track;
        let c = v.to_screen(tr.position);
        let colour = if t.dangerous { Color32::from_rgb(230, 30, 30) } else { pal.own_ship };
        // a dangerous target flashes between bold and thin; it never disappears
        let width = if t.dangerous && flash_on {
            3.5
        } else if t.dangerous {
            1.5
        } else {
            1.5
        };
        // past positions: a dot each 30 s or so, up to 8
        let step = (t.past.len() / 8).max(12).min(t.past.len().max(1));
        for p in t.past.iter().rev().step_by(step).skip(1).take(8) {
            painter.circle_filled(v.to_screen(*p), 1.8, colour.gamma_multiply(0.7));
        }
        match tr.status {
            TrackStatus::Tentative => dashed_circle(painter, c, 8.0, Stroke::new(width, colour)),
            TrackStatus::Firm => {
                painter.circle_stroke(c, 7.0, Stroke::new(width, colour));
                let vel = if s.relative_vectors { tr.velocity - own_velocity } else { tr.velocity };
                let tip = v.to_screen(tr.position + vel * (s.vector_min * 60.0));
                painter.line_segment([c, tip], Stroke::new(width, colour));
            }
            TrackStatus::Lost => {
                painter.circle_stroke(c, 7.0, Stroke::new(width, pal.warning));
                painter.line_segment([c + vec2(-9.0, -9.0), c + vec2(9.0, 9.0)], Stroke::new(width, pal.warning));
                painter.line_segment([c + vec2(-9.0, 9.0), c + vec2(9.0, -9.0)], Stroke::new(width, pal.warning));
            }
        }
        painter.text(c + vec2(9.0, 6.0), Align2::LEFT_TOP, format!("{}", tr.id), FontId::monospace(11.0), colour);
        if s.relpos_view {
            draw_relpos_cell(painter, v, own, t);
        }
    }
}

/// AIS targets (IEC 62288): a triangle pointing along the heading (COG without one) with a
/// dashed COG/SOG vector; an aid to navigation a diamond, a base station a square; a lost target
/// crossed out; a dangerous one red, flashing bold/thin. A target associated with a radar track
/// is labelled with both.
pub fn draw_ais(
    painter: &Painter,
    v: &ChartView,
    pic: &Picture,
    to_plane: &dyn Fn(crate::core::geo::LatLon) -> EastNorth,
    own_velocity: EastNorth,
    s: &TargetSettings,
    pal: &Palette,
    flash_on: bool,
) {
    use crate::core::ais::AisClass;
    let base = Color32::from_rgb(20, 140, 60);
    for a in &pic.ais {
        let Some(p) = a.position else { continue };
        let at = to_plane(p);
        let c = v.to_screen(at);
        if !painter.clip_rect().expand(40.0).contains(c) {
            continue;
        }
        let colour = if a.dangerous {
            Color32::from_rgb(230, 30, 30)
        } else if a.lost {
            pal.warning
        } else {
            base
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
                let dir = a.target.heading_deg.or(a.target.cog_deg).unwrap_or(0.0).to_radians() as f32;
                let (f, r) = (vec2(dir.sin(), -dir.cos()), vec2(dir.cos(), dir.sin()));
                let tri = vec![c + f * 11.0, c - f * 6.0 + r * 6.0, c - f * 6.0 - r * 6.0];
                painter.add(Shape::closed_line(tri, stroke));
                if let (Some(sog), Some(cog), false) = (a.target.sog_kn, a.target.cog_deg, a.lost) {
                    let vel = EastNorth::from_polar(sog * crate::core::geo::KN_MS, cog);
                    let vel = if s.relative_vectors { vel - own_velocity } else { vel };
                    let tip = v.to_screen(at + vel * (s.vector_min * 60.0));
                    painter.add(Shape::dashed_line(&[c, tip], Stroke::new(width, colour), 5.0, 3.0));
                }
            }
        }
        if a.lost {
            painter.line_segment([c + vec2(-9.0, -9.0), c + vec2(9.0, 9.0)], stroke);
            painter.line_segment([c + vec2(-9.0, 9.0), c + vec2(9.0, -9.0)], stroke);
        }
        let label = match (&a.target.name, a.track) {
            (Some(n), Some(id)) => format!("{n} = {id}"),
            (Some(n), None) => n.clone(),
            (None, Some(id)) => format!("{} = {id}", a.target.mmsi),
            (None, None) => format!("{}", a.target.mmsi),
        };
        painter.text(c + vec2(9.0, -14.0), Align2::LEFT_TOP, label, FontId::proportional(10.0), colour);
    }
}

/// The decoded position of a target in the nearby-ships message and its quantisation cell.
fn draw_relpos_cell(painter: &Painter, v: &ChartView, own: EastNorth, t: &Target) {
    let f = crate::core::relpos::message::default_format();
    let rel = t.track.position - own;
    let colour = Color32::from_rgb(150, 40, 170);
    let Some(code) = f.encode(rel.norm_m(), rel.bearing_deg()) else {
        painter.text(
            v.to_screen(t.track.position) + vec2(9.0, -16.0),
            Align2::LEFT_TOP,
            "beyond Dmax",
            FontId::proportional(10.0),
            colour,
        );
        return;
    };
    let (r, b) = f.decode(code);
    let (lo, hi) = cell_bounds(&f, r);
    let half = 0.5 * f.quantiser().bearing_step_deg();
    let mut pts: Vec<Pos2> = (0..=8)
        .map(|k| v.to_screen(own + EastNorth::from_polar(lo, b - half + 2.0 * half * k as f64 / 8.0)))
        .collect();
    pts.extend(
        (0..=8)
            .rev()
            .map(|k| v.to_screen(own + EastNorth::from_polar(hi, b - half + 2.0 * half * k as f64 / 8.0))),
    );
    pts.push(pts[0]);
    painter.add(Shape::line(pts, Stroke::new(1.0, colour)));
    let d = v.to_screen(own + EastNorth::from_polar(r, b));
    painter.add(Shape::convex_polygon(
        vec![d + vec2(0.0, -4.0), d + vec2(4.0, 0.0), d + vec2(0.0, 4.0), d + vec2(-4.0, 0.0)],
        colour,
        Stroke::NONE,
    ));
}

/// The range interval decoded to level `r`: halfway to the neighbouring levels.
pub fn cell_bounds(f: &RelPosFormat, r: f64) -> (f64, f64) {
    let l = f.levels_m();
    let i = l.iter().position(|&a| a == r).unwrap_or(0);
    let lo = if i == 0 { 0.0 } else { 0.5 * (l[i - 1] + l[i]) };
    let hi = if i + 1 < l.len() { 0.5 * (l[i] + l[i + 1]) } else { l[i] };
    (lo, hi)
}

/// The target list with the alerts above it; pushes Commands.
/// The route monitor (seed 000 Ph1): the green "safe" indication or what to check, the steps,
/// and the navigator's restart.
pub fn route_monitor_ui(ui: &mut egui::Ui, pic: &Picture, cmds: &mut Vec<Command>) {
    let Some(m) = &pic.monitor else { return };
    ui.heading("Route monitor");
    let Some(r) = &m.last else {
        ui.label("waiting for a position");
        return;
    };
    let (text, colour) = match r.status {
        crate::core::monitor::Status::Safe => ("SAFE", Color32::from_rgb(40, 170, 60)),
        crate::core::monitor::Status::Check => ("CHECK", Color32::from_rgb(230, 130, 0)),
    };
    ui.horizontal(|ui| {
        ui.colored_label(colour, egui::RichText::new(text.to_string()).strong().size(16.0));
        if ui.small_button("Restart detection").clicked() {
            cmds.push(Command::RestartMonitor);
        }
    });
    let mark = |ok: Option<bool>| match ok {
        Some(true) => "ok  ",
        Some(false) => "FAIL",
        None => "-   ",
    };
    egui::Grid::new("monitor_steps").num_columns(2).show(ui, |ui| {
        ui.label("A  safe width");
        ui.label(format!("{} XTD {:+.0} m", mark(Some(r.in_safe_width)), r.route.map_or(0.0, |p| p.xtd_m)));
        ui.end_row();
        ui.label("A  ETA window");
        ui.label(format!(
            "{} {}",
            mark(r.eta.ok),
            r.eta.schedule_offset_s.map(schedule_text).unwrap_or_else(|| "no schedule".into())
        ));
        ui.end_row();
        ui.label("B  history area");
        ui.label(match &r.history {
            Some(h) => format!("{} {} voyages", mark(Some(h.in_area)), h.areas.voyages),
            None if m.has_history => "-    no earlier voyage at this time".into(),
            None => "-    no library".into(),
        });
        ui.end_row();
        ui.label("C  look-ahead");
        ui.label(format!(
            "{} {:.0} min{}",
            mark(Some(r.lookahead.ok)),
            r.lookahead.horizon_s / 60.0,
            r.lookahead.leaves_in_s.map(|s| format!(", leaves in {:.1} min", s / 60.0)).unwrap_or_default()
        ));
        ui.end_row();
    });
    ui.label(r.message_text(m.language));
    if let Some(g) = &r.guidance {
        ui.colored_label(
            Color32::from_rgb(230, 130, 0),
            format!(
                "Back to the corridor: {:03.0}° {:.0} m; next waypoint {:03.0}° {:.2} NM",
                g.to_corridor_deg,
                g.to_corridor_m,
                g.to_next_waypoint_deg,
                g.to_next_waypoint_m / crate::core::geo::NM_M
            ),
        );
    }
    // seed 000 Ph2: the navigator may start the radar fix whatever the monitor says
    ui.horizontal(|ui| match &pic.radar_fix {
        None => {
            if ui.add_enabled(pic.has_radar_library, egui::Button::new("Radar fix")).clicked() {
                cmds.push(Command::StartRadarFix);
            }
            if !pic.has_radar_library {
                ui.label("(no radar library)");
            }
        }
        Some(crate::core::engine::RadarFixPicture::Capturing { .. }) => {
            ui.label("Radar fix: taking the picture…");
            if ui.small_button("Cancel fix").clicked() {
                cmds.push(Command::CancelRadarFix);
            }
        }
        Some(crate::core::engine::RadarFixPicture::Proposed {
            estimate,
            position,
            jaccard,
            index,
            candidates,
            ..
        }) => {
            ui.label(format!(
                "Fix {}/{candidates}: match {:.0} %, {:.0} m from DR",
                index + 1,
                jaccard * 100.0,
                crate::core::geo::haversine_m(*estimate, *position)
            ));
            if ui.button("Confirm").clicked() {
                cmds.push(Command::ConfirmRadarFix);
            }
            if ui.small_button("Next").clicked() {
                cmds.push(Command::NextRadarFix);
            }
            if ui.small_button("Reject").clicked() {
                cmds.push(Command::CancelRadarFix);
            }
        }
    });
    ui.separator();
}

/// "2.3 min late" / "1.0 min early" / "on time".
pub fn schedule_text(offset_s: f64) -> String {
    if offset_s.abs() < 30.0 {
        "on time".into()
    } else if offset_s > 0.0 {
        format!("{:.1} min late", offset_s / 60.0)
    } else {
        format!("{:.1} min early", -offset_s / 60.0)
    }
}

pub fn target_list_ui(ui: &mut egui::Ui, pic: &Picture, s: &mut TargetSettings, cmds: &mut Vec<Command>, flash_on: bool) {
    route_monitor_ui(ui, pic, cmds);
    ui.heading("Alerts");
    if pic.alerts.is_empty() {
        ui.label("none");
    }
    for a in &pic.alerts {
        let (word, base) = match a.priority {
            Priority::EmergencyAlarm => ("EMERGENCY", Color32::from_rgb(230, 30, 30)),
            Priority::Alarm => ("ALARM", Color32::from_rgb(230, 30, 30)),
            Priority::Warning => ("WARNING", Color32::from_rgb(230, 130, 0)),
            Priority::Caution => ("CAUTION", Color32::from_rgb(220, 200, 0)),
        };
        // unacknowledged alarms and warnings flash
        let colour = if a.state == AlertState::ActiveUnacknowledged && !flash_on {
            base.gamma_multiply(0.45)
        } else {
            base
        };
        ui.colored_label(
            colour,
            egui::RichText::new(format!("{word} {} [{}] {}", a.raised.to_chrono().format("%H:%M:%S"), a.state.letter(), a.text)).strong(),
        );
        ui.horizontal(|ui| {
            let ackable = matches!(
                a.state,
                AlertState::ActiveUnacknowledged | AlertState::ActiveSilenced | AlertState::RectifiedUnacknowledged
            ) && a.priority != Priority::Caution;
            if ackable && ui.small_button(format!("Acknowledge {}", a.key)).clicked() {
                cmds.push(Command::AcknowledgeAlert { key: a.key.clone() });
            }
            let silenceable = a.state == AlertState::ActiveUnacknowledged && !matches!(a.priority, Priority::Caution | Priority::EmergencyAlarm);
            if silenceable && ui.small_button(format!("Silence {}", a.key)).clicked() {
                cmds.push(Command::SilenceAlert { key: a.key.clone() });
            }
        });
    }
    if let Some(r) = &pic.refused {
        ui.colored_label(Color32::from_rgb(230, 130, 0), r);
    }
    ui.separator();
    ui.heading("Targets");
    ui.horizontal(|ui| {
        ui.label("Vector");
        for m in VECTOR_TIMES_MIN {
            if ui.selectable_label(s.vector_min == m, format!("{m} min")).clicked() {
                s.vector_min = m;
            }
        }
    });
    ui.horizontal(|ui| {
        if ui.selectable_label(!s.relative_vectors, "True").clicked() {
            s.relative_vectors = false;
        }
        if ui.selectable_label(s.relative_vectors, "Relative").clicked() {
            s.relative_vectors = true;
        }
        ui.checkbox(&mut s.relpos_view, "Relpos view");
    });
    ui.horizontal(|ui| {
        let mut cpa_nm = pic.targets.cpa_limit_m / NM_M;
        let mut tcpa_min = pic.targets.tcpa_limit_s / 60.0;
        let a = ui.add(egui::DragValue::new(&mut cpa_nm).range(0.0..=5.0).speed(0.05).prefix("CPA ").suffix(" NM"));
        let b = ui.add(egui::DragValue::new(&mut tcpa_min).range(0.0..=60.0).speed(0.5).prefix("TCPA ").suffix(" min"));
        if a.changed() || b.changed() {
            cmds.push(Command::SetCpaLimits {
                cpa_m: cpa_nm * NM_M,
                tcpa_s: tcpa_min * 60.0,
            });
        }
    });
    let mut guard = pic.targets.guard_zone_m.is_some();
    if ui.checkbox(&mut guard, "Automatic acquisition (guard zone 0.05–6 NM)").changed() {
        cmds.push(Command::SetGuardZone {
            zone_m: guard.then_some((0.05 * NM_M, 6.0 * NM_M)),
        });
    }
    ui.horizontal(|ui| {
        ui.label("Sort");
        if ui.selectable_label(s.sort_by_tcpa, "by TCPA").clicked() {
            s.sort_by_tcpa = true;
        }
        if ui.selectable_label(!s.sort_by_tcpa, "by ID").clicked() {
            s.sort_by_tcpa = false;
        }
    });
    let mut rows: Vec<&Target> = pic.targets.targets.iter().collect();
    if s.sort_by_tcpa {
        // closing targets first, soonest first; opening ones after
        rows.sort_by(|a, b| {
            let key = |t: &Target| if t.track.tcpa_s >= 0.0 { t.track.tcpa_s } else { 1e9 - t.track.tcpa_s };
            key(a).total_cmp(&key(b))
        });
    } else {
        rows.sort_by_key(|t| t.track.id);
    }
    egui::Grid::new("target_list").striped(true).num_columns(8).show(ui, |ui| {
        for h in ["ID", "RNG NM", "BRG", "CRS", "SPD kn", "CPA NM", "TCPA min", ""] {
            ui.strong(h);
        }
        ui.end_row();
        for t in rows {
            let r = &t.track;
            let colour = if t.dangerous {
                Color32::from_rgb(230, 30, 30)
            } else {
                ui.visuals().text_color()
            };
            let cell = |ui: &mut egui::Ui, s: String| ui.colored_label(colour, egui::RichText::new(s).monospace());
            cell(ui, format!("{}{}", r.id, if r.status == TrackStatus::Tentative { "?" } else { "" }));
            cell(ui, format!("{:.2}", r.range_m / NM_M));
            cell(ui, format!("{:05.1}", r.bearing_deg));
            cell(ui, format!("{:05.1}", r.course_deg));
            cell(ui, format!("{:.1}", r.speed_kn));
            cell(ui, format!("{:.2}", r.cpa_m / NM_M));
            cell(ui, if r.tcpa_s >= 0.0 { format!("{:.1}", r.tcpa_s / 60.0) } else { "past".into() });
            if ui.small_button(format!("Cancel {}", r.id)).clicked() {
                cmds.push(Command::CancelTarget { id: r.id });
            }
            ui.end_row();
        }
    });
    ui.label(format!("plots last scan: {} · scans: {}", pic.targets.plots_last_scan, pic.targets.scans));
    ais_list_ui(ui, pic, s);
}

/// AIS targets, nearest first (or soonest CPA first when sorting by TCPA), the 20 nearest.
fn ais_list_ui(ui: &mut egui::Ui, pic: &Picture, s: &TargetSettings) {
    if pic.ais.is_empty() {
        return;
    }
    ui.separator();
    ui.heading(format!("AIS ({})", pic.ais.len()));
    let mut rows: Vec<_> = pic.ais.iter().filter(|a| a.position.is_some()).collect();
    if s.sort_by_tcpa {
        let key = |a: &crate::core::engine::AisContact| match a.tcpa_s {
            Some(t) if t >= 0.0 => t,
            Some(t) => 1e9 - t,
            None => 2e9,
        };
        rows.sort_by(|a, b| key(a).total_cmp(&key(b)));
    }
    egui::Grid::new("ais_list").striped(true).num_columns(7).show(ui, |ui| {
        for h in ["MMSI / name", "RNG NM", "BRG", "COG", "SOG kn", "CPA NM", "TCPA min"] {
            ui.strong(h);
        }
        ui.end_row();
        for a in rows.into_iter().take(20) {
            let colour = if a.dangerous {
                Color32::from_rgb(230, 30, 30)
            } else if a.lost {
                Color32::from_rgb(230, 130, 0)
            } else {
                ui.visuals().text_color()
            };
            let cell = |ui: &mut egui::Ui, s: String| ui.colored_label(colour, egui::RichText::new(s).monospace());
            let name = a.target.name.clone().unwrap_or_else(|| a.target.mmsi.to_string());
            cell(ui, format!("{}{}", name, if a.lost { " (lost)" } else { "" }));
            let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or_else(|| "--".into());
            cell(ui, opt(a.range_m, &|r| format!("{:.2}", r / NM_M)));
            cell(ui, opt(a.bearing_deg, &|b| format!("{b:05.1}")));
            cell(ui, opt(a.target.cog_deg, &|c| format!("{c:05.1}")));
            cell(ui, opt(a.target.sog_kn, &|v| format!("{v:.1}")));
            cell(ui, opt(a.cpa_m, &|c| format!("{:.2}", c / NM_M)));
            cell(ui, opt(a.tcpa_s, &|t| if t >= 0.0 { format!("{:.1}", t / 60.0) } else { "past".into() }));
            ui.end_row();
        }
    });
    if pic.ais_stats.errors > 0 {
        ui.label(format!("AIS: {} sentences, {} not decoded", pic.ais_stats.sentences, pic.ais_stats.errors));
    }
}
