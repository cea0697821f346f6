//! Colour palettes: day and night (IEC 62288 asks for palettes that keep night vision).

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
}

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
};
