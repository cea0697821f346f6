//! The chart's settings (S-52's mariner's settings): the safety contour, the shallow and deep
//! contours, two or four depth shades, and the display category. Shown where there is an ENC.
//!
//! The safety contour is own ship's: where the session's route monitor checks the chart
//! (anti-grounding), changing it is a command to the engine, recorded like the others, and the
//! chart is shaded by the engine's value; elsewhere it is a display setting of the view.

use super::UiCommand;
use crate::core::enc::portrayal::{DisplayCategory, Mariner};
use crate::core::picture::Picture;
use crate::core::sensors::Command;

/// The settings the chart is drawn with: the view's, with the engine's safety contour.
pub fn shown(view: &Mariner, pic: &Picture) -> Mariner {
    match pic.monitor.as_ref().and_then(|m| m.safety_contour_m) {
        Some(s) => Mariner {
            safety_contour_m: s,
            safety_depth_m: s,
            shallow_contour_m: view.shallow_contour_m.min(s),
            deep_contour_m: view.deep_contour_m.max(s),
            ..*view
        },
        None => *view,
    }
}

/// The settings, then what `more` adds (the pick report).
pub fn ui(ui: &mut egui::Ui, v: &mut Mariner, pic: &Picture, cmds: &mut Vec<UiCommand>, more: impl FnOnce(&mut egui::Ui)) {
    egui::CollapsingHeader::new("Chart").default_open(false).show(ui, |ui| {
        let engine_safety = pic.monitor.as_ref().and_then(|m| m.safety_contour_m);
        let mut safety = engine_safety.unwrap_or(v.safety_contour_m);
        ui.horizontal(|ui| {
            ui.label("Safety contour");
            let r = ui.add(egui::DragValue::new(&mut safety).range(0.5..=50.0).speed(0.1).suffix(" m"));
            if r.changed() {
                match engine_safety {
                    Some(_) => cmds.push(UiCommand::Engine(Command::SetSafetyContour { safety_contour_m: safety })),
                    None => {
                        v.safety_contour_m = safety;
                        v.safety_depth_m = safety;
                    }
                }
                v.shallow_contour_m = v.shallow_contour_m.min(safety);
                v.deep_contour_m = v.deep_contour_m.max(safety);
            }
            if engine_safety.is_some() {
                ui.label("(anti-grounding)")
                    .on_hover_text("Own ship's draught and under-keel clearance: the route monitor checks the predicted track against it");
            }
        });
        ui.horizontal(|ui| {
            ui.label("Shallow");
            ui.add(egui::DragValue::new(&mut v.shallow_contour_m).range(0.0..=safety).speed(0.1).suffix(" m"));
            ui.label("Deep");
            ui.add(egui::DragValue::new(&mut v.deep_contour_m).range(safety..=100.0).speed(0.5).suffix(" m"));
        });
        ui.horizontal(|ui| {
            ui.selectable_value(&mut v.four_shades, false, "Two shades");
            ui.selectable_value(&mut v.four_shades, true, "Four shades");
        });
        ui.horizontal(|ui| {
            for (c, name) in [
                (DisplayCategory::Base, "Base"),
                (DisplayCategory::Standard, "Standard"),
                (DisplayCategory::All, "All"),
            ] {
                ui.selectable_value(&mut v.category, c, name);
            }
        });
        more(ui);
    });
}

/// What a chart object is called, for the common classes (else its acronym).
fn class_name(acronym: &str) -> &str {
    match acronym {
        "DEPARE" => "Depth area",
        "DRGARE" => "Dredged area",
        "DEPCNT" => "Depth contour",
        "SOUNDG" => "Soundings",
        "LNDARE" => "Land area",
        "COALNE" => "Coastline",
        "SLCONS" => "Shoreline construction",
        "BOYLAT" => "Lateral buoy",
        "BOYCAR" => "Cardinal buoy",
        "BOYSPP" => "Special purpose buoy",
        "BOYSAW" => "Safe water buoy",
        "BCNLAT" => "Lateral beacon",
        "BCNSPP" => "Special purpose beacon",
        "LIGHTS" => "Light",
        "WRECKS" => "Wreck",
        "OBSTRN" => "Obstruction",
        "UWTROC" => "Underwater rock",
        "RESARE" => "Restricted area",
        "ACHARE" => "Anchorage area",
        "FAIRWY" => "Fairway",
        "CBLARE" => "Cable area",
        "PIPARE" => "Pipeline area",
        "SEAARE" => "Sea area",
        "BRIDGE" => "Bridge",
        "PILPNT" => "Pile",
        "LNDMRK" => "Landmark",
        "M_QUAL" => "Data quality",
        _ => acronym,
    }
}

/// The pick report: a click on the chart lists the ENC's objects there.
pub fn pick_ui(ui: &mut egui::Ui, t: &mut crate::ui::tools::ToolState, cells: &crate::core::enc::cell_set::CellSet) {
    ui.checkbox(&mut t.chart_pick, "Click the chart: what is there (pick report)");
    let Some((at, picked)) = &t.picked else { return };
    ui.label(format!(
        "At {} {}: {} chart objects",
        crate::ui::fmt_lat(at.lat_deg),
        crate::ui::fmt_lon(at.lon_deg),
        picked.len()
    ));
    for &(c, i) in picked.iter().take(12) {
        let Some(cell) = cells.cells().get(c) else { continue };
        let Some(f) = cell.features.get(i) else { continue };
        let name = f.attribute("OBJNAM").map(|n| format!(" \"{n}\"")).unwrap_or_default();
        egui::CollapsingHeader::new(format!("{} ({}){name}", class_name(&f.acronym), f.acronym))
            .id_salt(("pick", c, f.id))
            .show(ui, |ui| {
                if f.acronym == "LIGHTS" {
                    ui.label(crate::core::enc::portrayal::light_description(f));
                }
                for (k, v) in f.attributes.iter().filter(|(k, _)| !matches!(k.as_str(), "SORDAT" | "SORIND" | "OBJNAM")) {
                    let words = crate::core::enc::portrayal::attribute_in_words(k, v).map_or(String::new(), |w| format!(" ({w})"));
                    ui.label(egui::RichText::new(format!("{k} = {v}{words}")).small());
                }
                ui.label(egui::RichText::new(format!("{} record {}", cell.info.name, f.id)).small().weak());
            });
    }
}
