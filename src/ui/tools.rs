//! The operator's tools as the display holds them between frames: which EBL or VRM the keyboard
//! moves, what the mouse grabbed, the cursor, the selected target, the trial manoeuvre, and the
//! keyboard itself. The geometry and every number the navigator reads come from
//! `core::radar_tools`.

use crate::core::geo::EastNorth;
use crate::core::radar_tools::encounter::TrialManoeuvre;
use crate::core::radar_tools::view_file::{MAX_EBL, MAX_VRM, ViewSettings};
use crate::core::radar_tools::{Ebl, OwnFrame, Vrm};

/// One of the four markers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tool {
    Ebl(usize),
    Vrm(usize),
}

impl Tool {
    pub fn label(self) -> String {
        match self {
            Tool::Ebl(i) => format!("EBL{}", i + 1),
            Tool::Vrm(i) => format!("VRM{}", i + 1),
        }
    }
}

/// What a click on the chart picked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Selected {
    Track(u32),
    Ais(u32),
}

/// The trial manoeuvre the navigator is setting up, before it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialDraft {
    pub course_deg: f64,
    pub speed_kn: f64,
    pub delay_min: f64,
}

impl Default for TrialDraft {
    fn default() -> Self {
        TrialDraft {
            course_deg: 0.0,
            speed_kn: 10.0,
            delay_min: 2.0,
        }
    }
}

/// The tools' state between frames.
#[derive(Debug, Clone, Default)]
pub struct ToolState {
    /// The marker the keyboard moves and a right click sets.
    pub active: Option<Tool>,
    /// The marker being dragged.
    pub grab: Option<Tool>,
    /// The pointer over the chart, in the display's frame.
    pub cursor: Option<EastNorth>,
    pub selected: Option<Selected>,
    pub trial: Option<TrialManoeuvre>,
    pub trial_draft: TrialDraft,
    /// The heading line is hidden while its key is held.
    pub heading_line_hidden: bool,
    pub help_open: bool,
    /// The next click on the chart places the active marker's origin (carried or ground-fixed).
    pub placing_origin: Option<bool>,
    /// A click on the chart reports the ENC's objects there (ECDIS's pick report) instead of
    /// acquiring a target.
    pub chart_pick: bool,
    /// The last pick report: where, and the features there (indices into the cell).
    /// Where, and what: (cell, feature) indices into the cell set.
    pub picked: Option<(crate::core::geo::LatLon, Vec<(usize, usize)>)>,
}

/// A keyboard action (the "?" window lists them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KeyAction {
    RangeUp,
    RangeDown,
    SelectEbl,
    SelectVrm,
    /// Moves the active marker: degrees for an EBL, NM for a VRM (×10 with shift).
    Nudge(f64),
    Acknowledge,
    Orientation,
    ResetCourseUp,
    Motion,
    Palette,
    Rings,
    Help,
    TrialToggle,
}

/// Every key the display takes, as the help lists them.
pub const KEYS: [(&str, &str); 14] = [
    ("Page Up / Page Down", "range scale up / down"),
    ("E", "select EBL1, EBL2 (again: next)"),
    ("V", "select VRM1, VRM2 (again: next)"),
    ("arrow keys", "move the selected EBL (0.1°) or VRM (0.01 NM); shift ×10"),
    ("right click", "put the selected EBL/VRM on the cursor"),
    ("drag an EBL or VRM", "move it with the mouse"),
    ("A", "acknowledge the newest alert"),
    ("O", "orientation: north up, head up, course up"),
    ("C", "course up: reset to the present heading"),
    ("M", "motion: relative or true"),
    ("P", "palette: day, dusk, night"),
    ("R", "range rings on / off"),
    ("H (hold)", "hide the heading line while held"),
    ("T / ?", "trial manoeuvre on / off; this help"),
];

/// This frame's key presses as actions; `heading_line_hidden` follows the held key.
pub fn read_keys(input: &egui::InputState, tools: &mut ToolState) -> Vec<KeyAction> {
    use egui::Key;
    tools.heading_line_hidden = input.key_down(Key::H);
    let step = if input.modifiers.shift { 10.0 } else { 1.0 };
    let mut out = Vec::new();
    for (key, action) in [
        (Key::PageUp, KeyAction::RangeUp),
        (Key::PageDown, KeyAction::RangeDown),
        (Key::E, KeyAction::SelectEbl),
        (Key::V, KeyAction::SelectVrm),
        (Key::ArrowRight, KeyAction::Nudge(step)),
        (Key::ArrowUp, KeyAction::Nudge(step)),
        (Key::ArrowLeft, KeyAction::Nudge(-step)),
        (Key::ArrowDown, KeyAction::Nudge(-step)),
        (Key::A, KeyAction::Acknowledge),
        (Key::O, KeyAction::Orientation),
        (Key::C, KeyAction::ResetCourseUp),
        (Key::M, KeyAction::Motion),
        (Key::P, KeyAction::Palette),
        (Key::R, KeyAction::Rings),
        (Key::T, KeyAction::TrialToggle),
        (Key::Questionmark, KeyAction::Help),
    ] {
        if input.key_pressed(key) {
            out.push(action);
        }
    }
    out
}

impl ToolState {
    /// E or V: the first of its kind, or the next one; a marker not yet made is made.
    pub fn select(&mut self, ebl: bool, v: &mut ViewSettings, own: &OwnFrame, range_nm: f64) {
        let next = match (self.active, ebl) {
            (Some(Tool::Ebl(i)), true) => Tool::Ebl((i + 1) % MAX_EBL),
            (Some(Tool::Vrm(i)), false) => Tool::Vrm((i + 1) % MAX_VRM),
            (_, true) => Tool::Ebl(0),
            (_, false) => Tool::Vrm(0),
        };
        ensure(next, v, own, range_nm);
        self.active = Some(next);
    }

    /// The arrow keys on the active marker.
    pub fn nudge(&self, steps: f64, v: &mut ViewSettings) {
        match self.active {
            Some(Tool::Ebl(i)) => {
                if let Some(e) = v.ebl.get_mut(i) {
                    e.turn(0.1 * steps);
                    e.on = true;
                }
            }
            Some(Tool::Vrm(i)) => {
                if let Some(m) = v.vrm.get_mut(i) {
                    m.extend(0.01 * steps);
                    m.on = true;
                }
            }
            None => {}
        }
    }
}

/// Makes marker `t` (and those before it) if the view has none yet: an EBL on the bow, a VRM at
/// half the range.
pub fn ensure(t: Tool, v: &mut ViewSettings, own: &OwnFrame, range_nm: f64) {
    match t {
        Tool::Ebl(i) => {
            while v.ebl.len() <= i {
                let b = own.bow_deg.unwrap_or(0.0) + 30.0 * v.ebl.len() as f64;
                v.ebl.push(Ebl::new(crate::core::geo::wrap_360(b.round())));
            }
            v.ebl[i].on = true;
        }
        Tool::Vrm(i) => {
            while v.vrm.len() <= i {
                let r = range_nm * if v.vrm.is_empty() { 0.5 } else { 0.25 };
                v.vrm.push(Vrm::new(crate::core::radar_tools::round_to(r, 0.01)));
            }
            v.vrm[i].on = true;
        }
    }
}

/// The marker within `tolerance_m` of `p`, if any: the VRM whose ring or the EBL whose line
/// passes there.
pub fn marker_near(
    p: EastNorth,
    v: &ViewSettings,
    own: &OwnFrame,
    plane: Option<&crate::core::geo::LocalPlane>,
    range_m: f64,
    tolerance_m: f64,
) -> Option<Tool> {
    for (i, m) in v.vrm.iter().enumerate().filter(|(_, m)| m.on) {
        if let Some(o) = m.origin.point(own.position, plane) {
            if ((p - o).norm_m() - m.radius_m()).abs() < tolerance_m {
                return Some(Tool::Vrm(i));
            }
        }
    }
    for (i, e) in v.ebl.iter().enumerate().filter(|(_, e)| e.on) {
        if let Some((a, b)) = e.segment(own, plane, range_m) {
            let d = b - a;
            let t = ((p - a).east_m * d.east_m + (p - a).north_m * d.north_m) / (d.east_m.powi(2) + d.north_m.powi(2)).max(1e-9);
            if (0.05..=1.0).contains(&t) && (p - (a + d * t)).norm_m() < tolerance_m {
                return Some(Tool::Ebl(i));
            }
        }
    }
    None
}

/// "RINGS 0.5 NM": the ring spacing as the display shows it.
pub fn ring_text(ring_nm: f64) -> String {
    format!("RINGS {ring_nm} NM")
}
