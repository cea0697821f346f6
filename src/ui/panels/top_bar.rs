//! The top bar: play/pause and speed, range scale and zoom, centre on own ship, orientation,
//! radar on/off, palette, the messages' language.

use super::UiCommand;
use crate::core::monitor::Language;
use crate::core::picture::{Picture, RadarFrame};
use crate::core::sensors::Command;
use crate::ui::app::LookoutApp;
use crate::ui::{Mode, RANGE_SCALES, SPEEDS};

pub fn ui(app: &LookoutApp, ui: &mut egui::Ui, pic: &Picture, cmds: &mut Vec<UiCommand>) {
    // wrapped: on a narrow window the last controls go to a second row, never off the edge
    ui.horizontal_wrapped(|ui| {
        let label = if app.paused { "Play" } else { "Pause" };
        if ui.button(label).clicked() {
            cmds.push(UiCommand::SetPaused(!app.paused));
        }
        let speeds: &[f64] = if matches!(app.mode, Mode::Replay { .. }) {
            &crate::core::replay::SPEEDS
        } else {
            &SPEEDS
        };
        egui::ComboBox::from_label("Speed").selected_text(format!("×{}", app.speed)).show_ui(ui, |ui| {
            for &s in speeds {
                if ui.selectable_label(app.speed == s, format!("×{s}")).clicked() {
                    cmds.push(UiCommand::SetSpeed(s));
                }
            }
        });
        if !app.paused && app.achieved_speed < 0.8 * app.speed && app.fixed_step_s.is_none() {
            ui.colored_label(app.palette.warning, format!("(running ×{:.0})", app.achieved_speed));
        }
        ui.separator();
        egui::ComboBox::from_label("Range")
            .selected_text(format!("{} NM", RANGE_SCALES[app.range_idx].range_nm))
            .show_ui(ui, |ui| {
                for (i, r) in RANGE_SCALES.iter().enumerate() {
                    if ui.selectable_label(app.range_idx == i, format!("{} NM", r.range_nm)).clicked() {
                        cmds.push(UiCommand::SetRangeScale(i));
                    }
                }
            });
        if ui.button("−").on_hover_text("Zoom out").clicked() {
            cmds.push(UiCommand::Zoom(1.0 / 1.5));
        }
        if ui.button("+").on_hover_text("Zoom in").clicked() {
            cmds.push(UiCommand::Zoom(1.5));
        }
        if ui.add_enabled(!app.follow, egui::Button::new("Centre own ship")).clicked() {
            cmds.push(UiCommand::CentreOnOwnShip);
        }
        ui.separator();
        orientation_button(app, ui, pic, cmds);
        if ui.button(if app.show_radar { "Radar: On" } else { "Radar: Off" }).clicked() {
            cmds.push(UiCommand::ToggleRadar);
        }
        if ui
            .button(format!("Palette: {}", app.palette.name))
            .on_hover_text("Day, dusk, night (P)")
            .clicked()
        {
            cmds.push(UiCommand::TogglePalette);
        }
        if !matches!(app.mode, Mode::Replay { .. })
            && ui
                .button("Open…")
                .on_hover_text("Replay a voyage database, a network capture or an NMEA log")
                .clicked()
        {
            cmds.push(UiCommand::OpenVoyage);
        }
        let korean = pic.language == Language::Korean;
        // the label names the language it switches to, in that language
        if ui.button(if korean { "Messages: 한국어" } else { "Messages: English" }).clicked() {
            cmds.push(UiCommand::Engine(Command::SetLanguage { korean: !korean }));
        }
        if ui
            .selectable_label(app.inspector.open, "Inspector")
            .on_hover_text("Why the tracker and the plot extractor did what they did in the last scan")
            .clicked()
        {
            cmds.push(UiCommand::ToggleInspector);
        }
    });
}

/// The orientation and motion shown (and why the chosen one cannot be); a click turns to the next.
fn orientation_button(app: &LookoutApp, ui: &mut egui::Ui, pic: &Picture, cmds: &mut Vec<UiCommand>) {
    let plane = crate::ui::chart::display_plane(pic);
    let text = match crate::ui::chart::own_frame(pic, plane) {
        Some(f) => app.orientation_text(pic, &f),
        None if pic.radar.frame == RadarFrame::HeadUpRelative => "HEAD UP — no heading".into(),
        None => "NORTH UP — no position".into(),
    };
    if ui
        .button(text)
        .on_hover_text("Orientation: north up, head up, course up (O); motion (M)")
        .clicked()
    {
        cmds.push(UiCommand::Key(crate::ui::tools::KeyAction::Orientation));
    }
}
