//! The radar operator's tools (IMO MSC.192(79) §5.4–5.6, tested by IEC 62388): electronic
//! bearing lines (EBL), variable range markers (VRM), parallel index lines, the picture's
//! orientation and motion, bow crossing and the trial manoeuvre, and the view file that keeps the
//! navigator's choices.
//!
//! Everything here is geometry in the frame the display draws in: the chart's local plane (north
//! up) when own ship's position and heading are known, otherwise the radar's own frame around the
//! antenna (north up with a heading, bow up without one). The display only turns these points
//! into pixels; the numbers the navigator reads come from here, so they are tested here.

pub mod encounter;
pub mod view_file;

#[cfg(test)]
mod tests;

use crate::core::geo::{EastNorth, LatLon, LocalPlane, NM_M, wrap_180, wrap_360};
use crate::core::time::UtcTime;
use serde::{Deserialize, Serialize};

/// Which way is up on the display.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Orientation {
    #[default]
    NorthUp,
    HeadUp,
    CourseUp,
}

impl Orientation {
    pub const ALL: [Orientation; 3] = [Orientation::NorthUp, Orientation::HeadUp, Orientation::CourseUp];

    /// The name a radar shows for it.
    pub fn label(self) -> &'static str {
        match self {
            Orientation::NorthUp => "NORTH UP",
            Orientation::HeadUp => "HEAD UP",
            Orientation::CourseUp => "COURSE UP",
        }
    }

    pub fn next(self) -> Orientation {
        match self {
            Orientation::NorthUp => Orientation::HeadUp,
            Orientation::HeadUp => Orientation::CourseUp,
            Orientation::CourseUp => Orientation::NorthUp,
        }
    }
}

/// Whether own ship stays put on the screen (relative motion) or moves over a still chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Motion {
    #[default]
    Relative,
    True,
}

/// Whether a bearing is counted from north or from the bow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BearingRef {
    #[default]
    True,
    Relative,
}

impl BearingRef {
    /// "T" or "R" after a bearing.
    pub fn suffix(self) -> &'static str {
        match self {
            BearingRef::True => "T",
            BearingRef::Relative => "R",
        }
    }
}

/// Where an EBL or a VRM is centred.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Origin {
    /// On own ship's antenna.
    #[default]
    OwnShip,
    /// Offset from own ship and carried along with it.
    Carried { east_m: f64, north_m: f64 },
    /// Fixed on the ground (a chart position): own ship moves away from it.
    Ground { lat_deg: f64, lon_deg: f64 },
}

impl Origin {
    /// The origin in the display's frame. A ground-fixed origin needs the chart's plane; in the
    /// radar's own frame (no position) it cannot be placed, and `None` says so.
    pub fn point(&self, own: EastNorth, plane: Option<&LocalPlane>) -> Option<EastNorth> {
        match *self {
            Origin::OwnShip => Some(own),
            Origin::Carried { east_m, north_m } => Some(own + EastNorth::new(east_m, north_m)),
            Origin::Ground { lat_deg, lon_deg } => plane.map(|p| p.to_local(LatLon::new(lat_deg, lon_deg))),
        }
    }

    pub fn is_own_ship(&self) -> bool {
        matches!(self, Origin::OwnShip)
    }
}

/// An electronic bearing line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ebl {
    #[serde(default = "yes")]
    pub on: bool,
    /// In `reference`: from north, or from the bow.
    pub bearing_deg: f64,
    #[serde(default)]
    pub reference: BearingRef,
    #[serde(default)]
    pub origin: Origin,
}

/// A variable range marker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vrm {
    #[serde(default = "yes")]
    pub on: bool,
    pub range_nm: f64,
    #[serde(default)]
    pub origin: Origin,
}

/// A parallel index line: a line at `bearing_deg` (true) passing `offset_nm` abeam of own ship —
/// to starboard of the line's direction when positive — carried with own ship.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParallelIndex {
    #[serde(default = "yes")]
    pub on: bool,
    pub bearing_deg: f64,
    pub offset_nm: f64,
}

fn yes() -> bool {
    true
}

/// Own ship as the tools need it, in the display's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnFrame {
    /// The antenna.
    pub position: EastNorth,
    /// The bow's direction in the frame: the heading in a north-up frame, 0 in the radar's bow-up
    /// frame, `None` when a north-up frame has no heading.
    pub bow_deg: Option<f64>,
    /// The frame's bearings are true (north up); false in the radar's bow-up frame.
    pub north_up: bool,
}

impl OwnFrame {
    /// A bearing in the frame from a bearing in `reference`; `None` when that cannot be known
    /// (a relative bearing with no heading, or a true one in the bow-up frame).
    pub fn frame_bearing(&self, bearing_deg: f64, reference: BearingRef) -> Option<f64> {
        match (reference, self.north_up) {
            (BearingRef::True, true) => Some(wrap_360(bearing_deg)),
            (BearingRef::Relative, _) => self.bow_deg.map(|b| wrap_360(b + bearing_deg)),
            (BearingRef::True, false) => None,
        }
    }

    /// A bearing in the frame as the navigator reads it in `reference`.
    pub fn reading(&self, frame_bearing_deg: f64, reference: BearingRef) -> Option<f64> {
        match (reference, self.north_up) {
            (BearingRef::True, true) => Some(wrap_360(frame_bearing_deg)),
            (BearingRef::Relative, _) => self.bow_deg.map(|b| wrap_360(frame_bearing_deg - b)),
            (BearingRef::True, false) => None,
        }
    }

    /// The reference an EBL can be drawn in: relative in the bow-up frame, whatever was asked.
    pub fn usable_reference(&self, wanted: BearingRef) -> BearingRef {
        if self.north_up { wanted } else { BearingRef::Relative }
    }
}

/// Range and bearing (in the frame) from `from` to `to`.
pub fn range_bearing(from: EastNorth, to: EastNorth) -> (f64, f64) {
    let d = to - from;
    (d.norm_m(), d.bearing_deg())
}

impl Ebl {
    pub fn new(bearing_deg: f64) -> Ebl {
        Ebl {
            on: true,
            bearing_deg,
            reference: BearingRef::True,
            origin: Origin::OwnShip,
        }
    }

    /// The line from its origin out to `length_m`, in the frame; `None` when it cannot be drawn.
    pub fn segment(&self, own: &OwnFrame, plane: Option<&LocalPlane>, length_m: f64) -> Option<(EastNorth, EastNorth)> {
        let reference = own.usable_reference(self.reference);
        let b = own.frame_bearing(self.bearing_deg, reference)?;
        let o = self.origin.point(own.position, plane)?;
        Some((o, o + EastNorth::from_polar(length_m, b)))
    }

    /// Points the EBL at `target` (a drag or a typed cursor position): its bearing from its
    /// origin, in its reference.
    pub fn point_at(&mut self, target: EastNorth, own: &OwnFrame, plane: Option<&LocalPlane>) {
        let reference = own.usable_reference(self.reference);
        let Some(o) = self.origin.point(own.position, plane) else { return };
        if (target - o).norm_m() < 1e-6 {
            return;
        }
        if let Some(r) = own.reading((target - o).bearing_deg(), reference) {
            // 359.96 rounds to 360.0, which reads 000.0: keep it inside [0, 360)
            self.bearing_deg = wrap_360(round_to(r, 0.1)) % 360.0;
            self.reference = reference;
        }
    }

    /// Turns the EBL by `deg`, to the nearest 0.1° (the keyboard's step).
    pub fn turn(&mut self, deg: f64) {
        self.bearing_deg = wrap_360(round_to(self.bearing_deg + deg, 0.1)) % 360.0;
    }

    /// "EBL1 123.4° T"
    pub fn readout(&self, n: usize, own: &OwnFrame) -> String {
        let reference = own.usable_reference(self.reference);
        if own.frame_bearing(self.bearing_deg, reference).is_none() {
            return format!("EBL{n} ---.-° (no heading)");
        }
        format!("EBL{n} {:05.1}° {}", wrap_360(self.bearing_deg), reference.suffix())
    }
}

impl Vrm {
    pub fn new(range_nm: f64) -> Vrm {
        Vrm {
            on: true,
            range_nm,
            origin: Origin::OwnShip,
        }
    }

    pub fn radius_m(&self) -> f64 {
        self.range_nm * NM_M
    }

    /// Sets the VRM's range to reach `target` from its origin.
    pub fn reach(&mut self, target: EastNorth, own: &OwnFrame, plane: Option<&LocalPlane>) {
        if let Some(o) = self.origin.point(own.position, plane) {
            self.range_nm = round_to((target - o).norm_m() / NM_M, 0.001).clamp(0.001, 96.0);
        }
    }

    /// Moves the VRM out by `nm` (in when negative), to the nearest 0.01 NM, never under 0.01.
    pub fn extend(&mut self, nm: f64) {
        self.range_nm = round_to(self.range_nm + nm, 0.01).clamp(0.01, 96.0);
    }

    /// "VRM1 1.25 NM"
    pub fn readout(&self, n: usize) -> String {
        format!("VRM{n} {:.2} NM", self.range_nm)
    }
}

impl ParallelIndex {
    /// The line through the frame, `half_length_m` either side of its point abeam of own ship.
    pub fn segment(&self, own: EastNorth, half_length_m: f64) -> (EastNorth, EastNorth) {
        let abeam = own + EastNorth::from_polar(self.offset_nm * NM_M, self.bearing_deg + 90.0);
        let along = EastNorth::from_polar(half_length_m, self.bearing_deg);
        (abeam + along * -1.0, abeam + along)
    }

    /// Signed distance of `p` from the line, metres, positive to starboard of its direction: how
    /// far a charted mark is from the index line (0 when the echo sits on it).
    pub fn offset_of(&self, own: EastNorth, p: EastNorth) -> f64 {
        let d = p - own;
        let (s, c) = self.bearing_deg.to_radians().sin_cos();
        // the starboard normal of the direction (sin b, cos b) is (cos b, −sin b)
        d.east_m * c - d.north_m * s - self.offset_nm * NM_M
    }
}

/// Course-up's reference course: set when course-up is chosen, and set again when the ship has
/// steadied on a new course, so the picture does not turn with every yaw but does follow a
/// course alteration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CourseUp {
    pub reference_deg: Option<f64>,
    /// Since when the heading has held within [`CourseUp::STEADY_DEG`], and what it was then.
    steady_since: Option<(UtcTime, f64)>,
}

impl CourseUp {
    /// A heading that has held within this for [`CourseUp::STEADY_S`] is a steadied course.
    pub const STEADY_DEG: f64 = 2.0;
    pub const STEADY_S: f64 = 20.0;
    /// A steadied course this far from the reference resets it.
    pub const RESET_DEG: f64 = 5.0;

    /// The reference now (on the navigator's command too).
    pub fn reset(&mut self, heading_deg: Option<f64>) {
        self.reference_deg = heading_deg.map(wrap_360);
    }

    /// Takes the heading at `now`; returns true when the reference was reset.
    pub fn update(&mut self, now: UtcTime, heading_deg: Option<f64>) -> bool {
        let Some(h) = heading_deg else { return false };
        let Some(reference) = self.reference_deg else {
            self.reset(Some(h));
            return true;
        };
        match self.steady_since {
            Some((_, h0)) if wrap_180(h - h0).abs() <= Self::STEADY_DEG => {}
            _ => self.steady_since = Some((now, h)),
        }
        let (since, _) = self.steady_since.unwrap_or((now, h));
        if now.seconds_since(since) >= Self::STEADY_S && wrap_180(h - reference).abs() > Self::RESET_DEG {
            self.reset(Some(h));
            self.steady_since = Some((now, h));
            return true;
        }
        false
    }
}

/// The frame bearing at the top of the display for `orientation`: 0 where the frame cannot be
/// turned that way (no heading; the bow-up frame is head up already).
pub fn up_bearing(orientation: Orientation, own: &OwnFrame, course_up: &CourseUp) -> f64 {
    if !own.north_up {
        return 0.0;
    }
    match orientation {
        Orientation::NorthUp => 0.0,
        Orientation::HeadUp => own.bow_deg.unwrap_or(0.0),
        Orientation::CourseUp => course_up.reference_deg.or(own.bow_deg).unwrap_or(0.0),
    }
}

/// The orientation actually shown, given what was chosen and what the frame allows.
pub fn shown_orientation(chosen: Orientation, own: &OwnFrame) -> Orientation {
    if !own.north_up {
        Orientation::HeadUp
    } else if own.bow_deg.is_none() {
        Orientation::NorthUp
    } else {
        chosen
    }
}

/// `v` to the nearest multiple of `step`.
pub fn round_to(v: f64, step: f64) -> f64 {
    (v / step).round() * step
}
