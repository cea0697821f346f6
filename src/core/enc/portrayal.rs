//! How each feature of an ENC is shown: the S-52 presentation, simplified where honest.
//!
//! [`portray`] gives every feature its style for the mariner's settings ([`Mariner`]): an area
//! fill, a line, a point symbol or soundings, with its display category (base, standard, other)
//! and whether it lies under the radar echoes or over them. The colours are S-52's colour
//! tokens ([`ChartColour`]); the display looks them up in its day, dusk or night table.
//!
//! What follows S-52 and what is simplified:
//! - Depth areas are shaded by S-52's SEABED01 rule from DRVAL1/DRVAL2 and the shallow, safety
//!   and deep contours, in four shades or two.
//! - The **safety contour** is drawn bold along the depth areas' edges that part water at least
//!   as deep as the mariner's safety contour from shallower water, land or no data (S-52
//!   DEPARE03: [`safety_edges`]), so it runs round a dredged channel as well, where a chart has
//!   no contour line. The value it stands for is the mariner's or, when the chart has no contour
//!   of that value, the next deeper one (S-52 10.5.5).
//! - A wreck, rock or obstruction with less water over it than the safety contour, lying in water
//!   deeper than it, is an **isolated danger** (S-52 UDWHAZ05), shown in the base display.
//! - Soundings at or shallower than the safety depth are emphasised (S-52 SNDFRM04's colours).
//! - Symbols are drawn by the display from the kind given here (buoy shape and colours, light
//!   colour and sector, danger kind), not from S-52's symbol library.
//! - Traffic separation: the separation zone filled, the separation line bold, the scheme's
//!   boundary dashed, a lane part's direction (ORIENT) an arrow at the middle of its outline (not
//!   S-52's placement inside the area). The NOAA cell here has no scheme: tested on parts made
//!   in the tests.

use super::seabed::{Seabed, SeabedIndex};
use super::{Cell, Feature, Geometry};
use crate::core::geo::LatLon;
use serde::{Deserialize, Serialize};

/// S-52 colour tokens the chart is drawn with.
#[allow(clippy::upper_case_acronyms)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum ChartColour {
    /// No data: outside the cell's coverage.
    NODTA,
    /// Intertidal (drying) area.
    DEPIT,
    /// Very shallow: shallower than the shallow contour.
    DEPVS,
    /// Medium shallow: from the shallow contour to the safety contour.
    DEPMS,
    /// Medium deep: from the safety contour to the deep contour.
    DEPMD,
    /// Deep water.
    DEPDW,
    LANDA,
    /// Built-up land.
    LANDF,
    /// Coastline and shoreline constructions.
    CSTLN,
    /// Depth contours.
    DEPCN,
    /// The safety contour.
    DEPSC,
    /// Soundings deeper than the safety depth…
    SNDG1,
    /// … and at or shallower than it.
    SNDG2,
    CHBLK,
    CHGRD,
    CHGRF,
    CHWHT,
    CHRED,
    CHGRN,
    CHYLW,
    /// Magenta: restricted areas, cables, the isolated danger.
    CHMGD,
    CHMGF,
    CHBRN,
    LITRD,
    LITGN,
    LITYW,
    /// Traffic separation schemes.
    TRFCD,
}

impl ChartColour {
    pub const ALL: [ChartColour; 27] = {
        use ChartColour::*;
        [
            NODTA, DEPIT, DEPVS, DEPMS, DEPMD, DEPDW, LANDA, LANDF, CSTLN, DEPCN, DEPSC, SNDG1, SNDG2, CHBLK, CHGRD, CHGRF, CHWHT, CHRED, CHGRN, CHYLW, CHMGD,
            CHMGF, CHBRN, LITRD, LITGN, LITYW, TRFCD,
        ]
    };
}

/// S-52's display categories: what the navigator chooses to see.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisplayCategory {
    /// Never removed: land, coastline, the safety contour, isolated dangers, traffic schemes.
    Base,
    /// The base with aids to navigation, lights, fairways, restricted areas, dredged areas.
    #[default]
    Standard,
    /// Everything: soundings, other contours, cables, every wreck and obstruction.
    All,
}

/// The mariner's chart settings (S-52 10.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Mariner {
    /// From own ship's draught, squat and under-keel clearance, metres.
    pub safety_contour_m: f64,
    /// Soundings at or shallower than this are emphasised, metres.
    pub safety_depth_m: f64,
    pub shallow_contour_m: f64,
    pub deep_contour_m: f64,
    /// Four depth shades (else two: shallower and deeper than the safety contour).
    pub four_shades: bool,
    pub category: DisplayCategory,
}

impl Default for Mariner {
    fn default() -> Self {
        Mariner {
            safety_contour_m: 5.0,
            safety_depth_m: 5.0,
            shallow_contour_m: 2.0,
            deep_contour_m: 10.0,
            four_shades: true,
            category: DisplayCategory::Standard,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum BuoyShape {
    /// Nun (conical): a triangle.
    Conical,
    Can,
    Spherical,
    Pillar,
    Spar,
    Other,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum DangerKind {
    Wreck,
    Rock,
    Obstruction,
}

/// A point feature's symbol.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Symbol {
    /// Colours top to bottom (COLOUR); a cardinal mark's quadrant (N, E, S, W) when it is one.
    Buoy {
        shape: BuoyShape,
        colours: Vec<ChartColour>,
        cardinal: Option<char>,
    },
    Beacon {
        colours: Vec<ChartColour>,
        cardinal: Option<char>,
    },
    /// The flare in the light's colour; a sector's limits (bearings from seaward, degrees) and
    /// the light's description ("Fl(2) G 5s").
    Light {
        colour: ChartColour,
        sector_deg: Option<(f64, f64)>,
        description: String,
    },
    /// A wreck, rock or obstruction; `isolated` when it is a danger to this ship in water
    /// otherwise deep enough.
    Danger {
        kind: DangerKind,
        isolated: bool,
        depth_m: Option<f64>,
    },
    /// Landmarks, piles, platforms, mooring facilities: a small square.
    Mark,
    /// A traffic lane's direction of traffic (ORIENT, degrees true), at the middle of its area;
    /// `None` where the chart gives none.
    TrafficDirection {
        orient_deg: Option<f64>,
    },
}

/// How one feature is drawn.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Style {
    Area {
        fill: Option<ChartColour>,
        edge: Option<(ChartColour, f32, Dash)>,
    },
    Line {
        colour: ChartColour,
        width_px: f32,
        dash: Dash,
    },
    Point(Symbol),
    /// Each sounding and whether it is at or shallower than the safety depth.
    Soundings(Vec<(LatLon, f64, bool)>),
}

/// A feature's style with where it goes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Portrayed {
    /// Index into the cell's features.
    pub index: usize,
    pub style: Style,
    pub category: DisplayCategory,
    /// Drawn over the radar echoes (symbols, soundings), else under them (areas, lines).
    pub over_radar: bool,
    /// The feature's SCAMIN: not drawn at a display scale smaller than 1:SCAMIN.
    pub scamin: Option<f64>,
}

/// The portrayal of a cell for one set of mariner's settings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Portrayal {
    /// Bottom to top: areas, lines, soundings, symbols; the safety contour goes over the lines.
    pub items: Vec<Portrayed>,
    /// The chart's contour the drawn safety contour follows where the natural depth areas meet
    /// (the mariner's, or the next deeper one the chart has), metres.
    pub safety_contour_m: Option<f64>,
    /// The safety contour as S-52 draws it, indices into [`Cell::area_edges`].
    pub safety_edges: Vec<usize>,
}

/// S-57's `COLOUR` codes (attribute 75): the name, a light's letter on the chart, and the
/// colour a mark of it is drawn in.
const COLOUR_CODES: [(&str, &str, &str, ChartColour); 13] = {
    use ChartColour::*;
    [
        ("1", "white", "W", CHWHT),
        ("2", "black", "", CHBLK),
        ("3", "red", "R", CHRED),
        ("4", "green", "G", CHGRN),
        ("5", "blue", "Bu", CHGRD),
        ("6", "yellow", "Y", CHYLW),
        ("7", "grey", "", CHGRD),
        ("8", "brown", "", CHBRN),
        ("9", "amber", "Am", CHYLW),
        ("10", "violet", "Vi", CHMGD),
        ("11", "orange", "Or", CHYLW),
        ("12", "magenta", "", CHMGD),
        ("13", "pink", "", CHMGD),
    ]
};

fn colour_code(code: &str) -> Option<&'static (&'static str, &'static str, &'static str, ChartColour)> {
    COLOUR_CODES.iter().find(|c| c.0 == code.trim())
}

/// The chart's colour for a `COLOUR` code.
fn colour_of(code: &str) -> ChartColour {
    colour_code(code).map_or(ChartColour::CHGRD, |c| c.3)
}

/// S-57's `LITCHR` codes: the chart's abbreviation and the words.
const LIGHT_CHARACTERS: [(&str, &str, &str); 10] = [
    ("1", "F", "fixed"),
    ("2", "Fl", "flashing"),
    ("3", "LFl", "long-flashing"),
    ("4", "Q", "quick"),
    ("5", "VQ", "very quick"),
    ("6", "UQ", "ultra quick"),
    ("7", "Iso", "isophase"),
    ("8", "Oc", "occulting"),
    ("9", "IQ", "interrupted quick"),
    ("12", "Mo", "Morse code"),
];

fn colours(f: &Feature) -> Vec<ChartColour> {
    f.attribute("COLOUR").map_or_else(Vec::new, |c| c.split(',').map(colour_of).collect())
}

/// S-52 SEABED01: the shade of a depth area from its depth range.
pub fn depth_shade(drval1_m: Option<f64>, drval2_m: Option<f64>, m: &Mariner) -> ChartColour {
    let d1 = drval1_m.unwrap_or(-1.0);
    let d2 = drval2_m.unwrap_or(d1 + 0.01);
    let at_least = |c: f64| d1 >= c && d2 > c;
    let mut colour = ChartColour::DEPIT;
    if d1 >= 0.0 && d2 > 0.0 {
        colour = ChartColour::DEPVS;
    }
    if m.four_shades {
        if at_least(m.shallow_contour_m) {
            colour = ChartColour::DEPMS;
        }
        if at_least(m.safety_contour_m) {
            colour = ChartColour::DEPMD;
        }
        if at_least(m.deep_contour_m) {
            colour = ChartColour::DEPDW;
        }
    } else if at_least(m.safety_contour_m) {
        colour = ChartColour::DEPDW;
    }
    colour
}

/// The contour value S-52 takes as the safety contour: the mariner's, or the next deeper one
/// the chart has.
pub fn safety_contour_of(cell: &Cell, m: &Mariner) -> Option<f64> {
    cell.of_class("DEPCNT")
        .filter_map(|f| f.number("VALDCO"))
        .filter(|v| *v >= m.safety_contour_m - 1e-6)
        .min_by(f64::total_cmp)
}

/// S-52's safety contour (DEPARE03): the edges between a depth area at least as deep as the
/// mariner's safety contour and what is not — a shallower area, land, an unsurveyed area, or
/// no area at all — leaving out the cell's limit. Not the DEPCNT lines: a chart has none where
/// a dredged channel meets the natural bottom, and that is where ships go. Indices into
/// [`Cell::area_edges`].
pub fn safety_edges(cell: &Cell, safety_contour_m: f64) -> Vec<usize> {
    let safe = |i: usize| {
        let f = &cell.features[i];
        matches!(f.acronym.as_str(), "DEPARE" | "DRGARE") && f.number("DRVAL1").is_some_and(|d| d >= safety_contour_m)
    };
    let contour = |e: &crate::core::enc::AreaEdge| {
        let safe_sides = e.areas.iter().filter(|&&i| safe(i)).count();
        !e.cell_limit && safe_sides > 0 && (safe_sides < e.areas.len() || e.areas.len() == 1)
    };
    (0..cell.area_edges.len()).filter(|&i| contour(&cell.area_edges[i])).collect()
}

/// The cardinal quadrant of CATCAM (1 north … 4 west).
fn cardinal(f: &Feature) -> Option<char> {
    f.attribute("CATCAM").and_then(|c| match c.trim() {
        "1" => Some('N'),
        "2" => Some('E'),
        "3" => Some('S'),
        "4" => Some('W'),
        _ => None,
    })
}

/// An attribute's value in words, for the pick report, where it is a code the navigator
/// would otherwise look up (COLOUR 3,1 → "red, white").
pub fn attribute_in_words(acronym: &str, value: &str) -> Option<String> {
    let words = |table: &[(&str, &str)]| {
        let named: Vec<&str> = value
            .split(',')
            .filter_map(|v| table.iter().find(|(k, _)| *k == v.trim()).map(|(_, n)| *n))
            .collect();
        (!named.is_empty()).then(|| named.join(", "))
    };
    match acronym {
        "COLOUR" => words(&COLOUR_CODES.map(|c| (c.0, c.1))),
        "BOYSHP" => words(&[
            ("1", "conical (nun)"),
            ("2", "can"),
            ("3", "spherical"),
            ("4", "pillar"),
            ("5", "spar"),
            ("6", "barrel"),
            ("7", "super-buoy"),
        ]),
        "CATLAM" => words(&[
            ("1", "port-hand"),
            ("2", "starboard-hand"),
            ("3", "preferred channel to starboard"),
            ("4", "preferred channel to port"),
        ]),
        "CATCAM" => words(&[("1", "north"), ("2", "east"), ("3", "south"), ("4", "west")]),
        "LITCHR" => words(&LIGHT_CHARACTERS.map(|c| (c.0, c.2))),
        _ => None,
    }
}

/// A light's chart description: character, group, colour, period ("Fl(2) G 5s").
pub fn light_description(f: &Feature) -> String {
    let character = f
        .attribute("LITCHR")
        .and_then(|v| LIGHT_CHARACTERS.iter().find(|c| c.0 == v.trim()))
        .map_or("", |c| c.1);
    let group = f
        .attribute("SIGGRP")
        .map(str::trim) // a single flash's "(1)" is not written on a chart
        .filter(|g| !matches!(*g, "" | "()" | "(1)"))
        .unwrap_or("");
    let colour = f
        .attribute("COLOUR")
        .map(|c| c.split(',').filter_map(colour_code).map(|c| c.2).collect::<String>())
        .unwrap_or_default();
    let period = f.number("SIGPER").map(|p| format!("{p}s")).unwrap_or_default();
    [format!("{character}{group}"), colour, period]
        .into_iter()
        .filter(|s| !s.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// A light's flare: red, green, or S-52's yellow for white and yellow lights; magenta else.
fn light_colour(f: &Feature) -> ChartColour {
    match f.attribute("COLOUR").and_then(|c| c.split(',').next()).map(colour_of) {
        Some(ChartColour::CHRED) => ChartColour::LITRD,
        Some(ChartColour::CHGRN) => ChartColour::LITGN,
        Some(ChartColour::CHWHT | ChartColour::CHYLW) => ChartColour::LITYW,
        _ => ChartColour::CHMGD,
    }
}

fn buoy_shape(f: &Feature) -> BuoyShape {
    match f.attribute("BOYSHP").map(str::trim) {
        Some("1") => BuoyShape::Conical,
        Some("2") => BuoyShape::Can,
        Some("3") => BuoyShape::Spherical,
        Some("4") => BuoyShape::Pillar,
        Some("5") => BuoyShape::Spar,
        _ => BuoyShape::Other,
    }
}

/// Whether a wreck, rock or obstruction is an isolated danger (S-52 UDWHAZ05): less water over
/// it than the safety contour (or unknown), in water otherwise deep enough — the least depth
/// of the depth areas under it, at its position or, for an area, at up to 16 of its vertices.
fn isolated_danger(f: &Feature, seabed: &SeabedIndex, safety_contour_m: f64) -> bool {
    let probes: Vec<LatLon> = match &f.geometry {
        Geometry::Point(p) => vec![*p],
        Geometry::Area(rings) => match rings.first() {
            Some(r) => r.points.iter().step_by(r.points.len().div_ceil(16).max(1)).copied().collect(),
            None => return false,
        },
        _ => return false,
    };
    let around = probes
        .iter()
        .filter_map(|p| match seabed.at(*p) {
            Seabed::Depth { drval1_m, .. } => drval1_m,
            _ => None,
        })
        .min_by(f64::total_cmp);
    let water_deep_enough = around.is_some_and(|d| d >= safety_contour_m);
    water_deep_enough && f.number("VALSOU").is_none_or(|d| d < safety_contour_m)
}

fn category_of_danger(isolated: bool) -> DisplayCategory {
    if isolated { DisplayCategory::Base } else { DisplayCategory::All }
}

/// A point feature's symbol, its category, and over the radar.
fn point_style(f: &Feature, class: &str, safety: f64, seabed: &SeabedIndex) -> Option<(Style, DisplayCategory, bool)> {
    use DisplayCategory::Standard;
    let point = |s: Symbol, c| Some((Style::Point(s), c, true));
    match class {
        "BOYLAT" | "BOYCAR" | "BOYSAW" | "BOYSPP" | "BOYISD" | "BOYSAF" => point(
            Symbol::Buoy {
                shape: buoy_shape(f),
                colours: colours(f),
                cardinal: cardinal(f),
            },
            Standard,
        ),
        "BCNLAT" | "BCNCAR" | "BCNSPP" | "BCNISD" | "BCNSAW" => point(
            Symbol::Beacon {
                colours: colours(f),
                cardinal: cardinal(f),
            },
            Standard,
        ),
        "LIGHTS" => {
            let sector_deg = f.number("SECTR1").zip(f.number("SECTR2"));
            let light = Symbol::Light {
                colour: light_colour(f),
                sector_deg,
                description: light_description(f),
            };
            point(light, Standard)
        }
        "WRECKS" | "UWTROC" | "OBSTRN" => {
            let kind = match class {
                "WRECKS" => DangerKind::Wreck,
                "UWTROC" => DangerKind::Rock,
                _ => DangerKind::Obstruction,
            };
            let isolated = isolated_danger(f, seabed, safety);
            let depth_m = f.number("VALSOU");
            point(Symbol::Danger { kind, isolated, depth_m }, category_of_danger(isolated))
        }
        "LNDMRK" | "PILPNT" | "OFSPLF" | "MORFAC" | "SILTNK" => point(Symbol::Mark, Standard),
        _ => None,
    }
}

/// The style of feature `f`, its category and whether it goes over the radar.
fn style_of(f: &Feature, m: &Mariner, safety: f64, seabed: &SeabedIndex) -> Option<(Style, DisplayCategory, bool)> {
    use ChartColour::*;
    use DisplayCategory::{All, Base, Standard};
    let area = |fill: Option<ChartColour>, edge: Option<(ChartColour, f32, Dash)>| Style::Area { fill, edge };
    let line = |colour, width_px, dash| Style::Line { colour, width_px, dash };
    let (style, category) = match (f.acronym.as_str(), &f.geometry) {
        (_, Geometry::None) => return None,
        ("DEPARE", Geometry::Area(_)) => (area(Some(depth_shade(f.number("DRVAL1"), f.number("DRVAL2"), m)), None), Base),
        ("DRGARE", Geometry::Area(_)) => {
            let fill = depth_shade(f.number("DRVAL1"), f.number("DRVAL2"), m);
            (area(Some(fill), Some((CHGRF, 1.0, Dash::Dashed))), Standard)
        }
        ("LNDARE", Geometry::Area(_)) => (area(Some(LANDA), None), Base),
        ("BUAARE", Geometry::Area(_)) => (area(Some(LANDF), None), Standard),
        ("LAKARE" | "RIVERS", Geometry::Area(_)) => (area(Some(DEPVS), Some((CHGRD, 1.0, Dash::Solid))), Standard),
        ("RESARE" | "CTNARE" | "MIPARE" | "ACHARE" | "DMPGRD" | "MARCUL" | "FSHFAC", Geometry::Area(_)) => {
            (area(None, Some((CHMGD, 1.5, Dash::Dashed))), Standard)
        }
        ("CBLARE" | "PIPARE", Geometry::Area(_)) => (area(None, Some((CHMGD, 1.0, Dash::Dashed))), All),
        // an area obstruction or wreck (a fish haven, a foul area): its limit dotted, in the
        // danger's magenta when it is an isolated danger to this ship
        ("WRECKS" | "UWTROC" | "OBSTRN", Geometry::Area(_)) => {
            let isolated = isolated_danger(f, seabed, safety);
            let edge = if isolated { (CHMGD, 2.0, Dash::Dotted) } else { (CHBLK, 1.0, Dash::Dotted) };
            (area(None, Some(edge)), category_of_danger(isolated))
        }
        ("FAIRWY", Geometry::Area(_)) => (area(None, Some((CHGRD, 1.0, Dash::Dashed))), Standard),
        // traffic separation (S-52 simplified): the separation zone filled, its lines bold, the
        // scheme's limits dashed, each lane's direction an arrow in it
        ("TSEZNE", Geometry::Area(_)) => (area(Some(CHMGF), None), Base),
        ("TSSLPT" | "TSSRON" | "DWRTPT", Geometry::Area(_)) => {
            let orient_deg = f.number("ORIENT");
            return Some((Style::Point(Symbol::TrafficDirection { orient_deg }), Base, true));
        }
        ("TSELNE", Geometry::Line(_)) => (line(TRFCD, 4.0, Dash::Solid), Base),
        ("TSSBND", Geometry::Line(_)) => (line(TRFCD, 2.0, Dash::Dashed), Base),
        ("ISTZNE", Geometry::Area(_)) => (area(None, Some((TRFCD, 2.0, Dash::Dashed))), Base),
        ("COALNE", Geometry::Line(_)) => (line(CSTLN, 1.5, Dash::Solid), Base),
        ("SLCONS" | "BRIDGE" | "DYKCON" | "PONTON", Geometry::Line(_) | Geometry::Area(_)) => (line(CSTLN, 1.5, Dash::Solid), Base),
        // the safety contour is drawn along the depth areas' edges ([`safety_edges`])
        ("DEPCNT", Geometry::Line(_)) => (line(DEPCN, 1.0, Dash::Solid), All),
        ("NAVLNE" | "RECTRC", Geometry::Line(_)) => (line(CHBLK, 1.0, Dash::Dashed), Standard),
        ("CBLSUB" | "CBLOHD" | "PIPSOL", Geometry::Line(_)) => (line(CHMGD, 1.0, Dash::Dotted), All),
        ("SOUNDG", Geometry::Soundings(s)) => {
            let soundings = s.iter().map(|(p, d)| (*p, *d, *d <= m.safety_depth_m)).collect();
            return Some((Style::Soundings(soundings), All, true));
        }
        (class, Geometry::Point(_)) => return point_style(f, class, safety, seabed),
        _ => return None,
    };
    Some((style, category, false))
}

/// Every drawable feature of `cell` with its style for the settings `m`, areas first.
pub fn portray(cell: &Cell, seabed: &SeabedIndex, m: &Mariner) -> Portrayal {
    let safety_contour_m = safety_contour_of(cell, m);
    // S-52 compares the mariner's value (UDWHAZ05, DEPARE03); the line is drawn where the
    // chart's areas cross it
    let safety = m.safety_contour_m;
    let mut items: Vec<Portrayed> = cell
        .features
        .iter()
        .enumerate()
        .filter_map(|(index, f)| {
            let (style, category, over_radar) = style_of(f, m, safety, seabed)?;
            Some(Portrayed {
                index,
                style,
                category,
                over_radar,
                scamin: f.number("SCAMIN"),
            })
        })
        .collect();
    let rank = |p: &Portrayed| match p.style {
        Style::Area { fill: Some(_), .. } => 0,
        Style::Area { fill: None, .. } => 1,
        Style::Line { .. } => 2,
        Style::Soundings(_) => 3,
        Style::Point(_) => 4,
    };
    items.sort_by_key(rank);
    Portrayal {
        items,
        safety_contour_m,
        safety_edges: safety_edges(cell, m.safety_contour_m),
    }
}

/// What the display shows of `p` at the navigator's category and the display's scale
/// (1:`scale`).
pub fn shown(p: &Portrayed, category: DisplayCategory, scale: f64) -> bool {
    p.category <= category && p.scamin.is_none_or(|s| scale <= s)
}

#[cfg(test)]
#[path = "portrayal_tests.rs"]
mod tests;
