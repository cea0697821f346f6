//! The panels, one file each (egui's demo layout): a function of the Picture (and what the app
//! shows it with) that pushes commands, never changing anything itself.

pub mod ais;
pub mod alerts;
pub mod chart_settings;
pub mod help;
pub mod inspector;
pub mod instructor;
pub mod route_monitor;
pub mod sources;
pub mod status_bar;
pub mod targets;
pub mod tools;
pub mod top_bar;
pub mod transport;

use super::palette::Palette;
use crate::core::picture::Picture;
use crate::core::sensors::{Command, UtcTime};
use crate::core::truth::DrillFault;

/// UI-side actions, applied once after the frame is drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum UiCommand {
    /// A command for the session's engine.
    Engine(Command),
    SetPaused(bool),
    SetSpeed(f64),
    SetRangeScale(usize),
    Zoom(f64),
    CentreOnOwnShip,
    TogglePalette,
    ToggleRadar,
    /// Replay: the next event (and any at the same instant).
    StepEvent,
    /// Replay: to the end of the radar scan.
    StepScan,
    /// Replay: to this time.
    Seek(UtcTime),
    /// Choose a recording (voyage database, capture, NMEA log) with a file dialog and replay it.
    OpenVoyage,
    /// Instructor: inject a GNSS fault into the drill now.
    InjectFault(DrillFault),
    /// Instructor: end every GNSS fault now.
    EndFaults,
    /// Live: read the spokes of a radar found on the network.
    AddRadar(crate::core::radar::receive::FoundRadar),
    /// A key of the display's keyboard.
    Key(crate::ui::tools::KeyAction),
    /// Load a view file chosen with a file dialog.
    LoadView,
    /// Save the view to a file chosen with a file dialog.
    SaveView,
    /// Forget the echo trails gathered so far.
    ClearTrails,
    /// Open or close the developer's inspector.
    ToggleInspector,
    /// The inspector is open but the picture has no inspection (a replay sought back to before
    /// it was opened): switch the reasons on again, re-running the scans just before.
    InspectAgain,
    /// Replay: save the recording up to now and the picture as a regression test.
    SaveMoment,
}

/// The right-hand panel: route monitor, alerts, targets, AIS.
pub fn side_panel_ui(ui: &mut egui::Ui, pic: &Picture, s: &mut targets::TargetSettings, pal: &Palette, cmds: &mut Vec<Command>, flash_on: bool) {
    route_monitor::ui(ui, pic, pal, cmds);
    alerts::ui(ui, pic, pal, cmds, flash_on);
    targets::ui(ui, pic, s, pal, cmds);
    ais::ui(ui, pic, s, pal);
}
