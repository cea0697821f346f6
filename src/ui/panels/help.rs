//! The "?" window: every key the display takes.

use crate::ui::tools::KEYS;

pub fn window(ui: &mut egui::Ui, open: &mut bool) {
    egui::Window::new("Keys").open(open).collapsible(false).resizable(false).show(ui.ctx(), |ui| {
        egui::Grid::new("keys").num_columns(2).striped(true).show(ui, |ui| {
            for (key, what) in KEYS {
                ui.monospace(key);
                ui.label(what);
                ui.end_row();
            }
        });
    });
}
