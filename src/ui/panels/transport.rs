//! The replay's transport bar: the voyage, Open…, step one event or one scan, the seek slider
//! and a typed time.

use super::UiCommand;
use crate::core::replay::Replay;
use crate::ui::palette::Palette;

pub fn ui(r: &Replay, error: Option<&str>, pal: &Palette, ui: &mut egui::Ui, cmds: &mut Vec<UiCommand>) {
    let (first, last) = r.span();
    ui.horizontal(|ui| {
        ui.label(egui::RichText::new("REPLAY").strong());
        ui.label(format!("{} ({})", r.info().name, r.info().kind));
        if ui.button("Open…").clicked() {
            cmds.push(UiCommand::OpenVoyage);
        }
        ui.separator();
        if ui.button("Step event").on_hover_text("The next recorded event").clicked() {
            cmds.push(UiCommand::StepEvent);
        }
        if ui.button("Step scan").on_hover_text("To the end of the radar scan").clicked() {
            cmds.push(UiCommand::StepScan);
        }
        let total_s = last.seconds_since(first).max(1e-3);
        let mut at_s = r.time().seconds_since(first).clamp(0.0, total_s);
        let slider = egui::Slider::new(&mut at_s, 0.0..=total_s).show_value(false).text(format!(
            "{:.1} / {:.1} s",
            r.time().seconds_since(first).clamp(0.0, total_s),
            total_s
        ));
        if ui.add(slider).changed() {
            cmds.push(UiCommand::Seek(first.plus_seconds(at_s)));
        }
        // or straight to a time: seconds from the start, typed or dragged
        let mut go_s = r.time().seconds_since(first).clamp(0.0, total_s);
        let go = ui.add(egui::DragValue::new(&mut go_s).range(0.0..=total_s).speed(1.0).prefix("go to ").suffix(" s"));
        if go.changed() {
            cmds.push(UiCommand::Seek(first.plus_seconds(go_s)));
        }
        if let Some(e) = error {
            ui.colored_label(pal.warning, e);
        }
    });
}
