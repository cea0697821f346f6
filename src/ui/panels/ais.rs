//! AIS targets, nearest first (or soonest CPA first when sorting by TCPA), the 20 nearest.

use super::super::palette::Palette;
use super::targets::TargetSettings;
use crate::core::geo::NM_M;
use crate::core::picture::{AisContact, Picture};

/// Moving against own ship fast enough for its TCPA to mean something.
fn closing(a: &AisContact) -> bool {
    a.rel_speed_kn.is_some_and(|v| v >= crate::core::picture::MIN_CLOSING_KN)
}

/// The list's order by TCPA: closing ships soonest first, then those opening, then those not
/// moving against own ship, nearest first.
fn tcpa_order(a: &AisContact) -> f64 {
    match (a.tcpa_s, closing(a)) {
        (Some(t), true) if t >= 0.0 => t,
        (Some(t), true) => 1e9 - t,
        _ => 3e9 + a.range_m.unwrap_or(1e9),
    }
}

/// AIS targets, nearest first (or soonest CPA first when sorting by TCPA), the 20 nearest.
pub fn ui(ui: &mut egui::Ui, pic: &Picture, s: &TargetSettings, pal: &Palette) {
    if pic.ais.is_empty() {
        return;
    }
    ui.separator();
    ui.heading(format!("AIS ({})", pic.ais.len()));
    let mut rows: Vec<_> = pic.ais.iter().filter(|a| a.position.is_some()).collect();
    if s.sort_by_tcpa {
        rows.sort_by(|a, b| tcpa_order(a).total_cmp(&tcpa_order(b)));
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
            let tcpa = match a.tcpa_s {
                Some(_) if !closing(a) => "—".into(),
                Some(t) if t >= 0.0 => format!("{:.1}", t / 60.0),
                Some(_) => "past".into(),
                None => "--".into(),
            };
            cell(ui, tcpa);
            ui.end_row();
        }
    });
    if pic.ais_stats.errors > 0 {
        ui.label(format!("AIS: {} sentences, {} not decoded", pic.ais_stats.sentences, pic.ais_stats.errors));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(tcpa_min: f64, rel_speed_kn: f64, range_nm: f64) -> AisContact {
        AisContact {
            target: crate::core::ais::AisTarget::heard(1, crate::core::ais::AisClass::A, crate::core::sensors::UtcTime::from_seconds(0.0)),
            position: None,
            range_m: Some(range_nm * NM_M),
            bearing_deg: None,
            cpa_m: None,
            tcpa_s: Some(tcpa_min * 60.0),
            rel_speed_kn: Some(rel_speed_kn),
            lost: false,
            dangerous: false,
            track: None,
        }
    }

    /// By TCPA, a ship closing in 20 min comes before one opening, and both before a moored
    /// ship 0.3 NM off whose "3.2 min" was GNSS noise at rest (the GoFree log put such ships at
    /// the top of the list).
    #[test]
    fn ships_not_moving_against_own_ship_come_last_by_tcpa() {
        let (moored, opening, closing) = (contact(3.2, 0.1, 0.3), contact(-5.0, 9.0, 2.0), contact(20.0, 12.0, 4.0));
        assert!(tcpa_order(&closing) < tcpa_order(&opening) && tcpa_order(&opening) < tcpa_order(&moored));
        assert!(
            tcpa_order(&moored) < tcpa_order(&contact(1.0, 0.2, 0.5)),
            "nearest first among those not moving"
        );
    }
}
