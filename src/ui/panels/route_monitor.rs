//! The route monitor (seed 000 Ph1): the green "safe" indication or what to check, the steps,
//! the navigator's restart, the way back into the corridor, and the radar fix (Ph2), which the
//! navigator may start whatever the monitor says.

use super::super::palette::Palette;
use super::targets::schedule_text;
use crate::core::geo::{NM_M, haversine_m};
use crate::core::monitor::{Status, StepResult};
use crate::core::picture::{Picture, RadarFixPicture};
use crate::core::sensors::Command;

pub fn ui(ui: &mut egui::Ui, pic: &Picture, pal: &Palette, cmds: &mut Vec<Command>) {
    let Some(m) = &pic.monitor else {
        // no planned route (a capture, a live session): the radar fix is still at hand
        if pic.has_radar_library || pic.radar_fix.is_some() {
            ui.heading("Position by radar");
            radar_fix_ui(ui, pic, cmds);
        }
        return;
    };
    ui.heading("Route monitor");
    let Some(r) = &m.last else {
        ui.label("waiting for a position");
        return;
    };
    let (text, colour) = match r.status {
        Status::Safe => ("SAFE", pal.safe_heading),
        Status::Check => ("CHECK", pal.alert_warning),
    };
    ui.horizontal(|ui| {
        ui.colored_label(colour, egui::RichText::new(text.to_string()).strong().size(16.0));
        if ui.small_button("Restart detection").clicked() {
            cmds.push(Command::RestartMonitor);
        }
    });
    steps_ui(ui, r, m.has_history);
    route_check_ui(ui, m, pal);
    if let Some(fleet) = &m.fleet_library {
        // a server that stopped answering leaves Step B without earlier voyages: say so
        let text = egui::RichText::new(format!("B from the {fleet}")).small();
        if fleet.contains("not answering") {
            ui.colored_label(egui::Color32::from_rgb(230, 140, 0), text);
        } else {
            ui.label(text.weak());
        }
    }
    ui.label(r.message_text(m.language));
    if let Some(g) = &r.guidance {
        ui.colored_label(
            pal.alert_warning,
            format!(
                "Back to the corridor: {:03.0}° {:.0} m; next waypoint {:03.0}° {:.2} NM",
                g.to_corridor_deg,
                g.to_corridor_m,
                g.to_next_waypoint_deg,
                g.to_next_waypoint_m / NM_M
            ),
        );
    }
    radar_fix_ui(ui, pic, cmds);
    ui.separator();
}

fn steps_ui(ui: &mut egui::Ui, r: &StepResult, has_history: bool) {
    let mark = |ok: Option<bool>| match ok {
        Some(true) => "ok  ",
        Some(false) => "FAIL",
        None => "-   ",
    };
    egui::Grid::new("monitor_steps").num_columns(2).show(ui, |ui| {
        ui.label("A  safe width");
        // rounded first: -0.4 m is "+0 m", not "-0 m"
        let xtd_m = r.route.map_or(0.0, |p| p.xtd_m).round() + 0.0;
        ui.label(format!("{} XTD {xtd_m:+.0} m", mark(Some(r.in_safe_width))));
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
            None if has_history => "-    no earlier voyage at this time".into(),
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
}

fn radar_fix_ui(ui: &mut egui::Ui, pic: &Picture, cmds: &mut Vec<Command>) {
    ui.horizontal(|ui| match &pic.radar_fix {
        None => {
            if ui.add_enabled(pic.has_radar_library, egui::Button::new("Radar fix")).clicked() {
                cmds.push(Command::StartRadarFix);
            }
            if !pic.has_radar_library {
                ui.label("(no radar library)");
            }
        }
        Some(RadarFixPicture::Capturing { .. }) => {
            ui.label("Radar fix: taking the picture…");
            if ui.small_button("Cancel fix").clicked() {
                cmds.push(Command::CancelRadarFix);
            }
        }
        Some(RadarFixPicture::Proposed(p)) => {
            ui.label(format!(
                "Fix {}/{}: match {:.0} %, {:.0} m from DR",
                p.index + 1,
                p.candidates,
                p.jaccard * 100.0,
                haversine_m(p.estimate, p.position)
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
}

/// The planned route against the chart (IEC 61174's route check), where the session has an ENC:
/// clear only when nothing is met and everything was checked (a leg off the chart, or a chart
/// not read whole, is said, not passed as clear).
fn route_check_ui(ui: &mut egui::Ui, m: &crate::core::picture::MonitorPicture, pal: &Palette) {
    let (Some(check), Some(safety)) = (&m.route_check, m.safety_contour_m) else {
        return;
    };
    if check.clear() {
        ui.label(
            egui::RichText::new(format!(
                "Route check at {safety:.1} m: no leg or corridor meets the safety contour, land or a danger"
            ))
            .small(),
        );
        return;
    }
    let found = &check.crossings;
    let heading = match (found.len(), check.uncharted.is_empty() && check.chart_problems.is_empty()) {
        (0, _) => format!("Route check at {safety:.1} m: nothing met where checked, but not all of it was"),
        (n, true) => format!("Route check at {safety:.1} m: {n} hazards on the route"),
        (n, false) => format!("Route check at {safety:.1} m: {n} hazards, and not all of the route checked"),
    };
    ui.colored_label(pal.alert_warning, heading);
    for u in check.uncharted.iter().take(2) {
        let at = format!("{} {}", crate::ui::fmt_lat(u.first.lat_deg), crate::ui::fmt_lon(u.first.lon_deg));
        let nm = u.outside_m / crate::core::geo::NM_M;
        ui.label(
            egui::RichText::new(format!(
                "leg {}: {nm:.2} NM of its track or corridor off the chart from {at}: not checked",
                u.leg
            ))
            .small(),
        );
    }
    if let Some(first) = check.chart_problems.first() {
        let n = check.chart_problems.len();
        let problems = if n == 1 { "1 problem".to_string() } else { format!("{n} problems") };
        ui.label(egui::RichText::new(format!("the chart was not read whole ({problems}, the first: {first}): not fully checked")).small());
    }
    for c in found.iter().take(4) {
        let what = c.kind.describe();
        let by = if c.on_track { "track" } else { "corridor" };
        ui.label(
            egui::RichText::new(format!(
                "leg {}: the {by} meets {what}: {} at {} {}",
                c.leg,
                c.what,
                crate::ui::fmt_lat(c.position.lat_deg),
                crate::ui::fmt_lon(c.position.lon_deg)
            ))
            .small(),
        );
    }
    if found.len() > 4 {
        ui.label(egui::RichText::new(format!("… and {} more (lookout route check lists them all)", found.len() - 4)).small());
    }
}
