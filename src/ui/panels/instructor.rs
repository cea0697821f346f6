//! The instructor's window: GNSS faults as the trainer's drills need them, in a window of its
//! own so the trainee's display never shows them.

use super::UiCommand;
use crate::core::drill::Drill;
use crate::core::geo::NM_M;
use crate::core::truth::{DrillFault, GnssFault, SensorFault, SensorFaultKind};

/// Shows the instructor's window (a viewport of its own, or a window inside the only one);
/// returns what the instructor asked for.
pub fn window(ui: &egui::Ui, drill: &Drill, injected: &[DrillFault], recording: bool) -> Vec<UiCommand> {
    let mut cmds = Vec::new();
    ui.ctx().show_viewport_immediate(
        egui::ViewportId::from_hash_of("instructor"),
        egui::ViewportBuilder::default()
            .with_title("Lookout — instructor")
            .with_inner_size([440.0, 520.0]),
        |ui, class| {
            if class == egui::ViewportClass::EmbeddedWindow {
                // a backend with one window (tests): shown as a window inside it
                egui::Window::new("Instructor window").show(ui.ctx(), |ui| contents(ui, drill, injected, recording, &mut cmds));
            } else {
                egui::CentralPanel::default().show(ui, |ui| contents(ui, drill, injected, recording, &mut cmds));
            }
        },
    );
    cmds
}

fn contents(ui: &mut egui::Ui, drill: &Drill, injected: &[DrillFault], recording: bool, cmds: &mut Vec<UiCommand>) {
    ui.heading("Instructor");
    ui.label(format!(
        "Drill T+{:.1} min. The trainee's display does not show this window.",
        drill.elapsed_s() / 60.0
    ));
    ui.label(sea_now(drill));
    let gnss = |f: GnssFault| UiCommand::InjectFault(DrillFault::Gnss(f));
    let sensor = |k: SensorFaultKind, minutes: f64| UiCommand::InjectFault(DrillFault::Sensor(SensorFault::new(k, 0.0, minutes)));
    ui.label("GNSS");
    if ui.button("Jam GNSS (10 min)").clicked() {
        cmds.push(gnss(GnssFault::jamming(0.0, 10.0)));
    }
    if ui.button("Spoof: jump 25 NM inland").clicked() {
        // east, onto the Korean mainland, as the Black Sea 2017 positions moved inland
        cmds.push(gnss(GnssFault::jump(0.0, 10.0, 25.0 * NM_M, 0.0)));
    }
    if ui.button("Spoof: drift 0.2 kn to the north").clicked() {
        cmds.push(gnss(GnssFault::drift(0.0, 10.0, 0.2, 0.0)));
    }
    if ui.button("Meaconing (30 s delay)").clicked() {
        cmds.push(gnss(GnssFault::meaconing(0.0, 10.0, 30.0)));
    }
    ui.label("Sensors and sea (on top of the GNSS faults)");
    if ui.button("Speed log fails (10 min)").clicked() {
        cmds.push(sensor(SensorFaultKind::LogFailed, 10.0));
    }
    if ui.button("Speed log reads 10 % low (20 min)").clicked() {
        cmds.push(sensor(SensorFaultKind::LogLow { percent: 10.0 }, 20.0));
    }
    if ui.button("Gyro drifts 0.2°/min (20 min)").clicked() {
        cmds.push(sensor(SensorFaultKind::GyroDrift { deg_per_min: 0.2 }, 20.0));
    }
    if ui.button("Gyro fails (2 min)").clicked() {
        cmds.push(sensor(SensorFaultKind::GyroFailed, 2.0));
    }
    if ui.button("Stream 50 % stronger than predicted (30 min)").clicked() {
        cmds.push(sensor(SensorFaultKind::StreamStronger { factor: 1.5 }, 30.0));
    }
    if ui.button("End all faults").clicked() {
        cmds.push(UiCommand::EndFaults);
    }
    ui.separator();
    let now_min = drill.elapsed_s() / 60.0;
    for f in injected {
        let left = f.at_min() + f.duration_min() - now_min;
        let state = if left > 0.0 { format!("active, {left:.1} min left") } else { "ended".into() };
        ui.label(format!("{} from T+{:.1} min: {state}", f.name().replace('_', " "), f.at_min()));
    }
    if !recording {
        ui.label("Not recording: start with --record V.db for the debrief (lookout debrief).");
    }
}

/// What the trainer knows of the sea and the trainee does not: the stream at own ship now, the
/// instruments' errors, and the next high or low water at the reference port.
fn sea_now(drill: &Drill) -> String {
    let sim = drill.sim();
    let stream = sim.stream_at(sim.truth().own.position);
    // what the log reads against the true speed, its faults included
    let log = sim.speed_log();
    let mut s = format!(
        "Stream at own ship {:03.0}° {:.1} kn · gyro {:+.1}° · log reads {:+.1} %",
        stream.bearing_deg(),
        stream.norm_m() / crate::core::geo::KN_MS,
        sim.gyro_error_deg(),
        100.0 * ((1.0 + log.scale_error) * log.fault_factor - 1.0)
    );
    if let Some(port) = drill.scenario().tide_atlas.as_ref().and_then(|a| a.ports.first()) {
        if let Some((t, h, high)) = port.turning_points(drill.time(), 13.0).first() {
            s += &format!("\n{} {} {} UTC ({h:+.1} m)", if *high { "HW" } else { "LW" }, port.name, &t.iso()[11..16]);
        }
    }
    s
}
