//! The alert list (bridge alert management): each active alert, most important first, with its
//! acknowledge and silence buttons; unacknowledged alarms and warnings flash. The last refused
//! command is shown under them.

use super::super::palette::Palette;
use crate::core::alerts::{AlertState, Priority};
use crate::core::picture::Picture;
use crate::core::sensors::Command;

pub fn ui(ui: &mut egui::Ui, pic: &Picture, pal: &Palette, cmds: &mut Vec<Command>, flash_on: bool) {
    ui.heading("Alerts");
    if pic.alerts.is_empty() {
        ui.label("none");
    }
    for a in &pic.alerts {
        let (word, base) = match a.priority {
            Priority::EmergencyAlarm => ("EMERGENCY", pal.danger),
            Priority::Alarm => ("ALARM", pal.danger),
            Priority::Warning => ("WARNING", pal.alert_warning),
            Priority::Caution => ("CAUTION", pal.alert_caution),
        };
        let colour = if a.state == AlertState::ActiveUnacknowledged && !flash_on {
            base.gamma_multiply(0.45)
        } else {
            base
        };
        ui.colored_label(
            colour,
            egui::RichText::new(format!("{word} {} [{}] {}", a.raised.to_chrono().format("%H:%M:%S"), a.state.letter(), a.text)).strong(),
        );
        ui.horizontal(|ui| {
            let ackable = matches!(
                a.state,
                AlertState::ActiveUnacknowledged | AlertState::ActiveSilenced | AlertState::RectifiedUnacknowledged
            ) && a.priority != Priority::Caution;
            if ackable && ui.small_button(format!("Acknowledge {}", a.key)).clicked() {
                cmds.push(Command::AcknowledgeAlert { key: a.key });
            }
            let silenceable = a.state == AlertState::ActiveUnacknowledged && !matches!(a.priority, Priority::Caution | Priority::EmergencyAlarm);
            if silenceable && ui.small_button(format!("Silence {}", a.key)).clicked() {
                cmds.push(Command::SilenceAlert { key: a.key });
            }
        });
    }
    if let Some(r) = &pic.refused {
        ui.colored_label(pal.alert_warning, r);
    }
    ui.separator();
}
