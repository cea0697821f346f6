//! The target list: vector time and mode, the relative-position view, the CPA/TCPA limits,
//! automatic acquisition, and each shown target with its range, bearing, course, speed, CPA and
//! TCPA, sorted by TCPA (closing targets first) or by ID, with its cancel button.

use super::super::chart::relative_prefix;
use super::super::palette::Palette;
use crate::core::ata::TrackStatus;
use crate::core::geo::NM_M;
use crate::core::picture::{Picture, Target};
use crate::core::sensors::Command;

pub const VECTOR_TIMES_MIN: [f64; 4] = [3.0, 6.0, 12.0, 30.0];

/// How targets are shown (part of the UI state).
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSettings {
    pub vector_min: f64,
    pub relative_vectors: bool,
    pub sort_by_tcpa: bool,
    pub relpos_view: bool,
}

impl TargetSettings {
    /// Vectors are relative when chosen so, and always in the radar's own frame: with no
    /// position or no heading own ship's motion over the ground is unknown (IEC 62388 shows
    /// true vectors only with a valid heading and speed over the ground).
    pub fn relative_shown(&self, pic: &Picture) -> bool {
        self.relative_vectors || pic.radar.frame.motion_relative()
    }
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

pub fn ui(ui: &mut egui::Ui, pic: &Picture, s: &mut TargetSettings, pal: &Palette, cmds: &mut Vec<Command>) {
    ui.heading("Targets");
    ui.horizontal(|ui| {
        ui.label("Vector");
        for m in VECTOR_TIMES_MIN {
            if ui.selectable_label(s.vector_min == m, format!("{m} min")).clicked() {
                s.vector_min = m;
            }
        }
    });
    ui.horizontal(|ui| vector_mode(ui, pic, s));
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
        // closing targets first, soonest first; opening ones after; those not moving against
        // own ship (a still echo seen from a still ship) last, nearest first
        rows.sort_by(|a, b| {
            let key = |t: &Target| match t.track.tcpa_s {
                _ if t.track.rel_speed_kn < crate::core::picture::MIN_CLOSING_KN => 3e9 + t.track.range_m,
                tcpa if tcpa >= 0.0 => tcpa,
                tcpa => 1e9 - tcpa,
            };
            key(a).total_cmp(&key(b))
        });
    } else {
        rows.sort_by_key(|t| t.track.id);
    }
    egui::Grid::new("target_list").striped(true).num_columns(8).show(ui, |ui| {
        let (rb, rm) = (relative_prefix(pic.radar.frame, true), relative_prefix(pic.radar.frame, false));
        for h in [
            "ID",
            "RNG NM",
            &format!("{rb}BRG"),
            &format!("{rm}CRS"),
            &format!("{rm}SPD kn"),
            "CPA NM",
            "TCPA min",
            "",
        ] {
            ui.strong(h);
        }
        ui.end_row();
        for t in rows {
            target_row(ui, t, pal, cmds);
            ui.end_row();
        }
    });
    ui.label(format!("plots last scan: {} · scans: {}", pic.targets.plots_last_scan, pic.targets.scans));
}

/// True or relative vectors (true only in the chart's frame), and the relative-position view.
fn vector_mode(ui: &mut egui::Ui, pic: &Picture, s: &mut TargetSettings) {
    let on_chart = pic.radar.frame.on_chart();
    let relative = s.relative_shown(pic);
    let true_button = ui
        .add_enabled(on_chart, egui::Button::selectable(!relative, "True"))
        .on_disabled_hover_text("True vectors need own ship's position and heading: the radar's frame is relative");
    if true_button.clicked() {
        s.relative_vectors = false;
    }
    if ui.selectable_label(relative, "Relative").clicked() {
        s.relative_vectors = true;
    }
    ui.checkbox(&mut s.relpos_view, "Relpos view");
}

/// One row of the target list: a target in initial acquisition has no course, speed, CPA or
/// TCPA yet.
fn target_row(ui: &mut egui::Ui, t: &Target, pal: &Palette, cmds: &mut Vec<Command>) {
    let r = &t.track;
    let colour = if t.dangerous { pal.danger } else { ui.visuals().text_color() };
    let cell = |ui: &mut egui::Ui, s: String| ui.colored_label(colour, egui::RichText::new(s).monospace());
    cell(ui, format!("{}{}", r.id, if r.status == TrackStatus::Tentative { "?" } else { "" }));
    cell(ui, format!("{:.2}", r.range_m / NM_M));
    cell(ui, format!("{:05.1}", r.bearing_deg));
    if t.vector_valid {
        cell(ui, format!("{:05.1}", r.course_deg));
        cell(ui, format!("{:.1}", r.speed_kn));
        cell(ui, format!("{:.2}", r.cpa_m / NM_M));
        let tcpa = match r.tcpa_s {
            // not moving against own ship: its TCPA is the plots' jitter
            _ if r.rel_speed_kn < crate::core::picture::MIN_CLOSING_KN => "—".into(),
            t if t >= 0.0 => format!("{:.1}", t / 60.0),
            _ => "past".into(),
        };
        cell(ui, tcpa);
    } else {
        // initial acquisition: course, speed, CPA and TCPA follow after a minute
        for _ in 0..3 {
            cell(ui, "—".into());
        }
        cell(ui, "acq.".into());
    }
    if ui.small_button(format!("Cancel {}", r.id)).clicked() {
        cmds.push(Command::CancelTarget { id: r.id });
    }
}
