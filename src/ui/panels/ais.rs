//! AIS targets, nearest first (or soonest CPA first when sorting by TCPA), the 20 nearest.

use super::super::palette::Palette;
use super::targets::TargetSettings;
use crate::core::geo::NM_M;
use crate::core::picture::{AisContact, Picture};

/// AIS targets, nearest first (or soonest CPA first when sorting by TCPA), the 20 nearest.
pub fn ui(ui: &mut egui::Ui, pic: &Picture, s: &TargetSettings, pal: &Palette) {
    if pic.ais.is_empty() {
        return;
    }
    ui.separator();
    ui.heading(format!("AIS ({})", pic.ais.len()));
    let mut rows: Vec<_> = pic.ais.iter().filter(|a| a.position.is_some()).collect();
    if s.sort_by_tcpa {
        let key = |a: &AisContact| match a.tcpa_s {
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
                pal.danger
            } else if a.lost {
                pal.alert_warning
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
