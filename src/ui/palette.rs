//! Colour palettes after S-52's day, dusk and night colour tables (IEC 62288: the night palette
//! keeps night vision), and the brightness control over them.
//!
//! Every colour the display draws is here. By day the chart is light; at dusk and at night the
//! background is dark, and at night every colour — alerts, echoes, panels and text included — is
//! dim, so nothing lights the bridge. Echoes are one colour in every palette, never coloured by
//! strength. [`Palette::for_view`] applies the brightness on top; [`visuals`] gives the panels the
//! same table.

use crate::core::radar_tools::view_file::PaletteName;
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
    /// EBL, VRM and their readouts: the mariner's orange.
    pub tool: Color32,
    /// Parallel index lines.
    pub index_line: Color32,
    /// Panels' background and text.
    pub panel: Color32,
    pub panel_text: Color32,
    /// The ENC's colours (S-52 tokens).
    pub chart: crate::ui::chart_colours::ChartTable,
}

impl Palette {
    /// The palette of `name` at `brightness` (0.2 … 1).
    pub fn for_view(name: PaletteName, brightness: f64) -> Palette {
        let base = match name {
            PaletteName::Day => DAY,
            PaletteName::Dusk => DUSK,
            PaletteName::Night => NIGHT,
        };
        let k = brightness.clamp(0.2, 1.0) as f32;
        if k >= 0.999 {
            return base;
        }
        base.dimmed(k)
    }

    fn dimmed(self, k: f32) -> Palette {
        let d = |c: Color32| {
            let [r, g, b, a] = c.to_srgba_unmultiplied();
            let f = |v: u8| (v as f32 * k).round() as u8;
            Color32::from_rgba_unmultiplied(f(r), f(g), f(b), a)
        };
        let [r, g, b, a] = self.echo;
        Palette {
            sea: d(self.sea),
            land: d(self.land),
            coastline: d(self.coastline),
            corridor_fill: d(self.corridor_fill),
            corridor_edge: d(self.corridor_edge),
            history_area: d(self.history_area),
            lookahead: d(self.lookahead),
            route: d(self.route),
            rings: d(self.rings),
            own_ship: d(self.own_ship),
            text: d(self.text),
            echo: [r * k, g * k, b * k, a],
            sweep: d(self.sweep),
            warning: d(self.warning),
            danger: d(self.danger),
            alert_warning: d(self.alert_warning),
            alert_caution: d(self.alert_caution),
            safe: d(self.safe),
            safe_heading: d(self.safe_heading),
            no_position: d(self.no_position),
            radar_fix: d(self.radar_fix),
            fix_window: d(self.fix_window),
            fix_candidate: d(self.fix_candidate),
            fix_current: d(self.fix_current),
            fix_reference: d(self.fix_reference),
            ais: d(self.ais),
            relpos: d(self.relpos),
            recording: d(self.recording),
            tool: d(self.tool),
            index_line: d(self.index_line),
            panel: d(self.panel),
            panel_text: d(self.panel_text),
            chart: self.chart.map(d),
            ..self
        }
    }

    /// The palette is a dark one (dusk, night).
    pub fn dark(&self) -> bool {
        self.name != "Day"
    }
}

/// The panels' look for `pal`: egui's light or dark style, with the palette's panel colours.
pub fn visuals(pal: &Palette) -> egui::Visuals {
    let mut v = if pal.dark() { egui::Visuals::dark() } else { egui::Visuals::light() };
    if pal.dark() {
        v.panel_fill = pal.panel;
        v.window_fill = pal.panel;
        v.extreme_bg_color = pal.sea;
        v.faint_bg_color = pal.panel;
        v.override_text_color = Some(pal.panel_text);
        for w in [
            &mut v.widgets.noninteractive,
            &mut v.widgets.inactive,
            &mut v.widgets.hovered,
            &mut v.widgets.active,
            &mut v.widgets.open,
        ] {
            w.bg_fill = w.bg_fill.linear_multiply(if pal.name == "Night" { 0.35 } else { 0.8 });
            w.weak_bg_fill = w.weak_bg_fill.linear_multiply(if pal.name == "Night" { 0.35 } else { 0.8 });
            w.fg_stroke.color = pal.panel_text;
        }
        v.selection.bg_fill = pal.rings;
    }
    v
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
    tool: Color32::from_rgb(230, 120, 0),
    index_line: Color32::from_rgb(0, 120, 160),
    panel: Color32::from_rgb(248, 248, 248),
    panel_text: Color32::from_rgb(60, 60, 60),
    chart: crate::ui::chart_colours::DAY,
};

/// Dusk: a dark background with colours a little softer than by day.
pub const DUSK: Palette = Palette {
    name: "Dusk",
    sea: Color32::from_rgb(18, 28, 48),
    land: Color32::from_rgb(70, 60, 35),
    coastline: Color32::from_rgb(150, 130, 90),
    corridor_fill: Color32::from_rgba_premultiplied(0, 40, 0, 40),
    corridor_edge: Color32::from_rgb(40, 140, 60),
    history_area: Color32::from_rgb(150, 80, 190),
    lookahead: Color32::from_rgb(80, 130, 210),
    route: Color32::from_rgb(210, 70, 30),
    rings: Color32::from_rgb(110, 125, 150),
    own_ship: Color32::from_rgb(220, 220, 200),
    text: Color32::from_rgb(200, 200, 180),
    echo: [0.95, 0.55, 0.0, 1.0],
    sweep: Color32::from_rgba_premultiplied(90, 55, 0, 140),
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
    ais: Color32::from_rgb(40, 170, 80),
    relpos: Color32::from_rgb(180, 80, 200),
    recording: RECORDING,
    tool: Color32::from_rgb(240, 130, 0),
    index_line: Color32::from_rgb(40, 160, 200),
    panel: Color32::from_rgb(32, 36, 44),
    panel_text: Color32::from_rgb(200, 200, 190),
    chart: crate::ui::chart_colours::DUSK,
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
    own_ship: Color32::from_rgb(120, 120, 105),
    text: Color32::from_rgb(105, 100, 85),
    echo: [0.55, 0.32, 0.0, 0.9],
    sweep: Color32::from_rgba_premultiplied(40, 24, 0, 110),
    warning: Color32::from_rgb(140, 75, 0),
    danger: Color32::from_rgb(150, 20, 20),
    alert_warning: Color32::from_rgb(140, 80, 0),
    alert_caution: Color32::from_rgb(130, 120, 0),
    safe: Color32::from_rgb(25, 95, 35),
    safe_heading: Color32::from_rgb(25, 100, 35),
    no_position: Color32::from_rgb(150, 20, 20),
    radar_fix: Color32::from_rgb(40, 70, 140),
    fix_window: Color32::from_rgb(30, 55, 140),
    fix_candidate: Color32::from_rgb(140, 120, 0),
    fix_current: Color32::from_rgba_unmultiplied_const(0, 45, 160, 200),
    fix_reference: Color32::from_rgba_unmultiplied_const(150, 140, 0, 200),
    ais: Color32::from_rgb(15, 85, 40),
    relpos: Color32::from_rgb(90, 25, 100),
    recording: Color32::from_rgb(130, 20, 20),
    tool: Color32::from_rgb(150, 80, 0),
    index_line: Color32::from_rgb(20, 80, 100),
    panel: Color32::from_rgb(4, 6, 10),
    panel_text: Color32::from_rgb(105, 100, 85),
    chart: crate::ui::chart_colours::NIGHT,
};
