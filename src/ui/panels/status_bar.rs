//! The status bar: time, position, COG/SOG, heading, the position's source, the session's time,
//! the recording, and the route monitor's ETA and SAFE indication.

use super::targets::schedule_text;
use crate::core::monitor::Status;
use crate::core::picture::{Picture, PositionSource};
use crate::ui::app::LookoutApp;
use crate::ui::{Mode, fmt_lat, fmt_lon};

pub fn ui(app: &LookoutApp, ui: &mut egui::Ui, pic: &Picture) {
    let o = &pic.own_ship;
    let pal = &app.palette;
    let deg = |v: Option<f64>| v.map(|v| format!("{v:05.1}°")).unwrap_or_else(|| "---.-°".into());
    ui.horizontal(|ui| {
        let utc = pic
            .time
            .map(|t| t.to_chrono().format("%Y-%m-%d %H:%M:%S UTC").to_string())
            .unwrap_or_else(|| "--".into());
        ui.monospace(utc);
        ui.separator();
        ui.monospace(
            o.position
                .map(|p| format!("{} {}", fmt_lat(p.lat_deg), fmt_lon(p.lon_deg)))
                .unwrap_or_else(|| "no position".into()),
        );
        ui.separator();
        ui.monospace(format!(
            "COG {}  SOG {}",
            deg(o.cog_deg),
            o.sog_kn.map(|v| format!("{v:4.1} kn")).unwrap_or_else(|| "--.- kn".into())
        ));
        ui.separator();
        ui.monospace(format!("HDG {}", deg(o.heading_deg)));
        if let Some(swing) = pic.radar.swing_deg {
            // no heading, at rest: the boat's swing read from the echoes, which steadies the tracks
            let swing = if swing.abs() < 0.05 { 0.0 } else { swing };
            ui.monospace(format!("SWING {swing:+.1}°"))
                .on_hover_text("No heading: the boat's swing at rest, read from the echoes; the tracks are steadied by it");
        }
        ui.separator();
        let (text, colour) = match o.source {
            PositionSource::Gnss => ("POS GNSS", pal.safe),
            PositionSource::DeadReckoning => ("POS DR", pal.warning),
            PositionSource::RadarFix => ("POS RADAR FIX + DR", pal.radar_fix),
            PositionSource::None => ("NO POSITION", pal.no_position),
        };
        let response = ui.colored_label(colour, egui::RichText::new(text).monospace().strong());
        if let Some(talker) = o.gnss_talker.as_deref().filter(|_| o.source == PositionSource::Gnss) {
            // which receiver the position comes from, when more than one talker sends fixes
            response.on_hover_text(format!(
                "Position from the {talker} talker; other talkers' fixes are not used while it is heard"
            ));
            ui.monospace(talker);
        }
        ui.separator();
        session_ui(app, ui);
        route_ui(app, ui, pic);
    });
}

/// The session's time and what its sinks say (the recording).
fn session_ui(app: &LookoutApp, ui: &mut egui::Ui) {
    let pal = &app.palette;
    match &app.mode {
        Mode::Replay { session, .. } => ui.monospace(format!("REPLAY T+{:.1} min", session.time().seconds_since(session.span().0).max(0.0) / 60.0)),
        Mode::Drill { session, .. } => ui.monospace(format!("T+{:.0} min", session.elapsed_s() / 60.0)),
        Mode::Live { .. } => ui.monospace("LIVE"),
    };
    for line in app.mode.session().status() {
        ui.colored_label(pal.recording, egui::RichText::new(line).monospace())
            .on_hover_text("Every input and command of this session is being recorded (gui --record)");
    }
    if let Some(e) = &app.recording_error {
        ui.colored_label(pal.warning, e);
    }
}

fn route_ui(app: &LookoutApp, ui: &mut egui::Ui, pic: &Picture) {
    let pal = &app.palette;
    let Some(r) = pic.monitor.as_ref().and_then(|m| m.last.as_ref()) else {
        return;
    };
    ui.separator();
    let next = r.route.and_then(|p| pic.chart.as_ref().and_then(|c| c.route.waypoints.get(p.leg).cloned()));
    if let (Some(off), Some(w)) = (r.eta.schedule_offset_s, next) {
        let c = if r.eta.ok == Some(false) { pal.warning } else { ui.visuals().text_color() };
        ui.colored_label(c, egui::RichText::new(format!("ETA {}: {}", w.name, schedule_text(off))).monospace());
        ui.separator();
    }
    let (text, colour) = match r.status {
        Status::Safe => ("SAFE", pal.safe),
        Status::Check => ("CHECK ROUTE", pal.warning),
    };
    ui.colored_label(colour, egui::RichText::new(text).monospace().strong());
}
