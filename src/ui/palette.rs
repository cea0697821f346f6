//! Colour palettes: day and night (IEC 62288 asks for palettes that keep night vision).
//!
//! Every colour the display draws is here. The alert, target and radar-fix colours are the same
//! in both palettes for now: they are the ones the display always had.

use egui::Color32;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Palette {
    pub name: &'static str,
    pub sea: Color32,
    pub land: Color32,
    pub coastline: Color32,
    pub corridor_fill: Color32,
    pub corridor_edge: Color32,
    /// Step B's area earlier voyages kept to.
    pub history_area: Color32,
    /// Step C's predicted track.
    pub lookahead: Color32,
    pub route: Color32,
    pub rings: Color32,
    pub own_ship: Color32,
    pub text: Color32,
    /// Radar echo colour (straight alpha).
    pub echo: [f32; 4],
    pub sweep: Color32,
    pub warning: Color32,
    /// A dangerous target, an alarm.
    pub danger: Color32,
    /// Text of a warning alert, a check the navigator must make, a refused command.
    pub alert_warning: Color32,
    pub alert_caution: Color32,
    /// The GNSS position source and the status bar's SAFE …
    pub safe: Color32,
    /// … and the route monitor panel's large SAFE, a shade lighter.
    pub safe_heading: Color32,
    /// "NO POSITION".
    pub no_position: Color32,
    /// The radar fix's position source and search window, its candidate, and the overlay's
    /// current picture (blue) and earlier voyage's frame (yellow).
    pub radar_fix: Color32,
    pub fix_window: Color32,
    pub fix_candidate: Color32,
    pub fix_current: Color32,
    pub fix_reference: Color32,
    /// AIS targets.
    pub ais: Color32,
    /// The relative-position view's decoded cell.
    pub relpos: Color32,
    /// "● REC".
    pub recording: Color32,
}

/// The colours both palettes share (see the module doc).
const DANGER: Color32 = Color32::from_rgb(230, 30, 30);
const ALERT_WARNING: Color32 = Color32::from_rgb(230, 130, 0);
const ALERT_CAUTION: Color32 = Color32::from_rgb(220, 200, 0);
const SAFE: Color32 = Color32::from_rgb(40, 160, 60);
const SAFE_HEADING: Color32 = Color32::from_rgb(40, 170, 60);
const RADAR_FIX: Color32 = Color32::from_rgb(60, 120, 230);
const FIX_WINDOW: Color32 = Color32::from_rgb(40, 90, 230);
const FIX_CANDIDATE: Color32 = Color32::from_rgb(230, 200, 0);
const FIX_CURRENT: Color32 = Color32::from_rgba_unmultiplied_const(0, 70, 255, 210);
const FIX_REFERENCE: Color32 = Color32::from_rgba_unmultiplied_const(250, 235, 0, 210);
const AIS: Color32 = Color32::from_rgb(20, 140, 60);
const RELPOS: Color32 = Color32::from_rgb(150, 40, 170);
const RECORDING: Color32 = Color32::from_rgb(200, 30, 30);

pub const DAY: Palette = Palette {
    name: "Day",
    sea: Color32::from_rgb(201, 229, 240),
    land: Color32::from_rgb(222, 203, 150),
    coastline: Color32::from_rgb(90, 80, 60),
    corridor_fill: Color32::from_rgba_premultiplied(20, 45, 20, 28),
    corridor_edge: Color32::from_rgb(40, 140, 60),
    history_area: Color32::from_rgb(150, 60, 200),
    lookahead: Color32::from_rgb(20, 110, 200),
    route: Color32::from_rgb(220, 60, 20),
    rings: Color32::from_rgb(70, 90, 110),
    own_ship: Color32::from_rgb(10, 10, 10),
    text: Color32::from_rgb(20, 30, 40),
    echo: [0.95, 0.42, 0.0, 1.0],
    sweep: Color32::from_rgba_premultiplied(120, 70, 0, 160),
    warning: Color32::from_rgb(230, 130, 0),
    danger: DANGER,
    alert_warning: ALERT_WARNING,
    alert_caution: ALERT_CAUTION,
    safe: SAFE,
    safe_heading: SAFE_HEADING,
    no_position: Color32::RED,
    radar_fix: RADAR_FIX,
    fix_window: FIX_WINDOW,
    fix_candidate: FIX_CANDIDATE,
    fix_current: FIX_CURRENT,
    fix_reference: FIX_REFERENCE,
    ais: AIS,
    relpos: RELPOS,
    recording: RECORDING,
};

pub const NIGHT: Palette = Palette {
    name: "Night",
    sea: Color32::from_rgb(6, 10, 22),
    land: Color32::from_rgb(38, 32, 18),
    coastline: Color32::from_rgb(110, 95, 60),
    corridor_fill: Color32::from_rgba_premultiplied(0, 30, 0, 40),
    corridor_edge: Color32::from_rgb(30, 100, 40),
    history_area: Color32::from_rgb(120, 60, 150),
    lookahead: Color32::from_rgb(60, 90, 150),
    route: Color32::from_rgb(150, 50, 20),
    rings: Color32::from_rgb(60, 70, 90),
    own_ship: Color32::from_rgb(170, 170, 150),
    text: Color32::from_rgb(150, 150, 130),
    echo: [0.85, 0.5, 0.0, 0.9],
    sweep: Color32::from_rgba_premultiplied(60, 35, 0, 120),
    warning: Color32::from_rgb(200, 110, 0),
    danger: DANGER,
    alert_warning: ALERT_WARNING,
    alert_caution: ALERT_CAUTION,
    safe: SAFE,
    safe_heading: SAFE_HEADING,
    no_position: Color32::RED,
    radar_fix: RADAR_FIX,
    fix_window: FIX_WINDOW,
    fix_candidate: FIX_CANDIDATE,
    fix_current: FIX_CURRENT,
    fix_reference: FIX_REFERENCE,
    ais: AIS,
    relpos: RELPOS,
    recording: RECORDING,
};
