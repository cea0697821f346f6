//! Live sources: what is being read, and the radars on the network that announced themselves,
//! each shown with one click instead of being typed into the config file.

use super::UiCommand;
use crate::live::Live;
use crate::ui::palette::Palette;

pub fn ui(ui: &mut egui::Ui, live: &Live, pal: &Palette, cmds: &mut Vec<UiCommand>) {
    ui.heading("Sources");
    for n in &live.names {
        ui.label(n);
    }
    let found = live.found_radars();
    let new: Vec<_> = found
        .iter()
        .filter(|f| !live.names.iter().any(|n| n.ends_with(&f.spokes.to_string())))
        .collect();
    if !new.is_empty() {
        ui.label("Radars on the network:");
    }
    for f in new {
        ui.horizontal(|ui| {
            ui.label(format!("{} — spokes on {}", f.radar, f.spokes));
            if ui
                .button("Show")
                .on_hover_text("Read this radar's spokes (Lookout does not control the radar)")
                .clicked()
            {
                cmds.push(UiCommand::AddRadar(*f));
            }
        });
    }
    for n in &live.discovery_notes {
        ui.colored_label(pal.warning, n);
    }
    ui.separator();
}
