//! The replay's transport bar: the voyage, Open…, step one event or one scan, the seek slider
//! with the timeline's marks on it (alerts, faults, radar-fix steps, route-monitor states,
//! commands: a click seeks there), and a typed time.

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
        // wide enough for the timeline's marks to be told apart
        ui.spacing_mut().slider_width = 420.0;
        let slid = ui.add(slider);
        if slid.changed() {
            cmds.push(UiCommand::Seek(first.plus_seconds(at_s)));
        }
        marks(r, slid.rect, pal, ui, cmds);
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

/// The timeline's marks as ticks along the slider's rail: hover for what happened, click to go
/// there. Marks closer than two points are one tick (the first).
fn marks(r: &Replay, slider: egui::Rect, pal: &Palette, ui: &mut egui::Ui, cmds: &mut Vec<UiCommand>) {
    use crate::core::replay::MarkKind;
    let (first, last) = r.span();
    let total_s = last.seconds_since(first).max(1e-3);
    // the rail is the slider's rect less its handle's radius at each end
    let rail = slider.shrink2(egui::vec2(slider.height() / 2.0, 0.0));
    let mut last_x = f32::NEG_INFINITY;
    for (i, m) in r.timeline().iter().enumerate() {
        let x = rail.left() + rail.width() * (m.time.seconds_since(first) / total_s).clamp(0.0, 1.0) as f32;
        if x - last_x < 2.0 {
            continue;
        }
        last_x = x;
        let colour = match m.kind {
            MarkKind::Alert => pal.danger,
            MarkKind::Fault => pal.warning,
            MarkKind::RadarFix => pal.radar_fix,
            MarkKind::Monitor => pal.safe,
            MarkKind::Command => pal.text,
        };
        let tick = egui::Rect::from_center_size(egui::pos2(x, rail.bottom() - 2.0), egui::vec2(3.0, 7.0));
        let text = format!("{:.1} s · {}", m.time.seconds_since(first), m.text);
        let resp = ui.interact(tick.expand(2.0), ui.scope_id().with(("timeline_mark", i)), egui::Sense::click());
        resp.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, &text));
        ui.painter().rect_filled(tick, 1.0, colour);
        if resp.on_hover_text(&text).clicked() {
            // just past it: the event the mark was recorded at is replayed too
            cmds.push(UiCommand::Seek(crate::core::sensors::UtcTime(m.time.0 + 1)));
        }
    }
}
