//! The view file: the navigator's display choices in TOML, loaded with `gui --view V.toml` and
//! saved from the window, and kept across runs in the window's own storage in the same text.
//!
//! ```toml
//! orientation = "head-up"      # "north-up" | "head-up" | "course-up"
//! motion = "true"              # "relative" | "true"
//! palette = "night"            # "day" | "dusk" | "night"
//! brightness = 0.8             # 0.2 … 1.0
//! range_nm = 3.0               # one of the range scales
//! range_rings = true
//! stern_line = false
//! off_centre = [0.0, -0.5]     # own ship's offset, a fraction of the radius (right, up)
//! vector_min = 6.0
//! relative_vectors = false
//! echo_trails_min = 3.0        # 0 = off; -1 = continuous
//! trails = "true"              # "true" (fixed on the ground) | "relative" (fixed to own ship)
//! controls = { gain = 50.0, sea = { mode = "auto" }, rain = 0.0 }   # sea: { mode = "manual", level = 40.0 }
//! cpa_limit_nm = 0.5
//! tcpa_limit_min = 12.0
//! language = "english"         # "english" | "korean"
//! [[ebl]]
//! bearing_deg = 45.0
//! reference = "relative"       # "true" | "relative"
//! [[vrm]]
//! range_nm = 1.5
//! origin = { kind = "carried", east_m = 500.0, north_m = 0.0 }
//! [[parallel_index]]
//! bearing_deg = 30.0
//! offset_nm = 0.4
//! ```
//!
//! Every key is optional; an unknown key is refused (a misspelt one would otherwise be ignored
//! without a word), and a value outside what a radar allows is named with its key.

use super::{Ebl, Motion, Orientation, ParallelIndex, Vrm};
pub use crate::core::radar::controls::{PictureControls, SeaControl};
pub use crate::core::radar::trails::TrailReference;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Two EBLs and two VRMs (MSC.192(79) §5.4), at least four index lines (§5.5).
pub const MAX_EBL: usize = 2;
pub const MAX_VRM: usize = 2;
pub const MAX_PARALLEL_INDEX: usize = 6;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PaletteName {
    #[default]
    Day,
    Dusk,
    Night,
}

impl PaletteName {
    pub const ALL: [PaletteName; 3] = [PaletteName::Day, PaletteName::Dusk, PaletteName::Night];

    pub fn next(self) -> PaletteName {
        match self {
            PaletteName::Day => PaletteName::Dusk,
            PaletteName::Dusk => PaletteName::Night,
            PaletteName::Night => PaletteName::Day,
        }
    }
}

/// The echo-trail lengths offered, minutes (MSC.192(79): 30 s … 12 min and continuous, −1).
pub const TRAIL_MINUTES: [f64; 7] = [0.5, 1.0, 3.0, 6.0, 12.0, -1.0, 0.0];

/// The messages' language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MessageLanguage {
    English,
    Korean,
}

/// The navigator's display choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ViewSettings {
    pub orientation: Orientation,
    pub motion: Motion,
    pub palette: PaletteName,
    pub brightness: f64,
    /// The range scale, when the view sets one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range_nm: Option<f64>,
    pub range_rings: bool,
    pub stern_line: bool,
    /// Own ship's place on the screen as a fraction of the radius, right and up.
    pub off_centre: [f64; 2],
    pub vector_min: f64,
    pub relative_vectors: bool,
    /// Echo trails: minutes kept, 0 off, −1 continuous.
    pub echo_trails_min: f64,
    /// Echo and target trails true (on the ground) or relative (to own ship).
    pub trails: TrailReference,
    /// Gain, sea and rain clutter.
    pub controls: PictureControls,
    /// The CPA and TCPA limits that make a target dangerous, when the view sets them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cpa_limit_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tcpa_limit_min: Option<f64>,
    /// The language of the alerts' and the route monitor's messages, when the view sets it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub language: Option<MessageLanguage>,
    pub ebl: Vec<Ebl>,
    pub vrm: Vec<Vrm>,
    pub parallel_index: Vec<ParallelIndex>,
    /// The ENC's settings: safety, shallow and deep contours, shades, display category.
    pub chart: crate::core::enc::portrayal::Mariner,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            orientation: Orientation::NorthUp,
            motion: Motion::Relative,
            palette: PaletteName::Day,
            brightness: 1.0,
            range_nm: None,
            range_rings: true,
            stern_line: false,
            off_centre: [0.0, 0.0],
            vector_min: 6.0,
            relative_vectors: false,
            echo_trails_min: 0.0,
            trails: TrailReference::True,
            controls: PictureControls::default(),
            cpa_limit_nm: None,
            tcpa_limit_min: None,
            language: None,
            ebl: Vec::new(),
            vrm: Vec::new(),
            parallel_index: Vec::new(),
            chart: Default::default(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ViewFileError {
    #[error("cannot read the view file {path}: {source}")]
    Read { path: String, source: std::io::Error },
    #[error("view file {path}: {message}")]
    Syntax { path: String, message: String },
    #[error("view file {path}: {key} = {value}: {expected}")]
    Value {
        path: String,
        key: String,
        value: String,
        expected: &'static str,
    },
    #[error("cannot write the view file {path}: {source}")]
    Write { path: String, source: std::io::Error },
}

impl ViewSettings {
    /// The markers' origins carried with own ship, turned with the frame they are kept in when
    /// it turns `turn_deg` clockwise (a heading that comes to a head-up picture, or goes): an
    /// offset ahead becomes one along the heading, and the other way.
    pub fn turn_carried_origins(&mut self, turn_deg: f64) {
        let origins = self.ebl.iter_mut().map(|e| &mut e.origin).chain(self.vrm.iter_mut().map(|v| &mut v.origin));
        for o in origins {
            if let super::Origin::Carried { east_m, north_m } = o {
                let turned = crate::core::geo::EastNorth::new(*east_m, *north_m).turned_deg(turn_deg);
                (*east_m, *north_m) = (turned.east_m, turned.north_m);
            }
        }
    }

    /// Reads a view file.
    pub fn load(path: &Path) -> Result<ViewSettings, ViewFileError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ViewFileError::Read { path: name.clone(), source })?;
        ViewSettings::parse(&text, &name)
    }

    /// Reads a view file's text; `name` is what errors call it.
    pub fn parse(text: &str, name: &str) -> Result<ViewSettings, ViewFileError> {
        let v: ViewSettings = toml::from_str(text).map_err(|e| ViewFileError::Syntax {
            path: name.into(),
            message: e.to_string().trim().replace('\n', " "),
        })?;
        v.check(name)?;
        Ok(v)
    }

    /// The view file's text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    pub fn save(&self, path: &Path) -> Result<(), ViewFileError> {
        std::fs::write(path, self.to_toml()).map_err(|source| ViewFileError::Write {
            path: path.display().to_string(),
            source,
        })
    }

    fn check(&self, name: &str) -> Result<(), ViewFileError> {
        let bad = |key: String, value: f64, expected| {
            Err(ViewFileError::Value {
                path: name.into(),
                key,
                value: format!("{value}"),
                expected,
            })
        };
        let count = |key: &str, n: usize, max: usize| -> Result<(), ViewFileError> {
            if n > max {
                return bad(format!("[[{key}]]"), n as f64, "more than the display has (2 EBLs, 2 VRMs, 6 index lines)");
            }
            Ok(())
        };
        count("ebl", self.ebl.len(), MAX_EBL)?;
        count("vrm", self.vrm.len(), MAX_VRM)?;
        count("parallel_index", self.parallel_index.len(), MAX_PARALLEL_INDEX)?;
        if let Some(c) = self.cpa_limit_nm.filter(|c| !(c.is_finite() && (0.0..=5.0).contains(c))) {
            return bad("cpa_limit_nm".into(), c, "expected 0 … 5 NM");
        }
        if let Some(t) = self.tcpa_limit_min.filter(|t| !(t.is_finite() && (0.0..=60.0).contains(t))) {
            return bad("tcpa_limit_min".into(), t, "expected 0 … 60 minutes");
        }
        let c = &self.controls;
        let sea = match c.sea {
            SeaControl::Auto => 0.0,
            SeaControl::Manual { level } => level,
        };
        for (key, v) in [("controls.gain", c.gain), ("controls.sea.level", sea), ("controls.rain", c.rain)] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return bad(key.into(), v, "expected 0 … 100");
            }
        }
        let m = &self.chart;
        for (key, v) in [
            ("chart.safety_contour_m", m.safety_contour_m),
            ("chart.safety_depth_m", m.safety_depth_m),
            ("chart.shallow_contour_m", m.shallow_contour_m),
            ("chart.deep_contour_m", m.deep_contour_m),
        ] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return bad(key.into(), v, "expected 0 … 100 m");
            }
        }
        if !(m.shallow_contour_m <= m.safety_contour_m && m.safety_contour_m <= m.deep_contour_m) {
            return bad(
                "chart.safety_contour_m".into(),
                m.safety_contour_m,
                "expected between the shallow and the deep contour",
            );
        }
        if !(0.2..=1.0).contains(&self.brightness) {
            return bad("brightness".into(), self.brightness, "expected 0.2 … 1.0");
        }
        if let Some(r) = self.range_nm.filter(|r| !(r.is_finite() && *r > 0.0 && *r <= 24.0)) {
            return bad("range_nm".into(), r, "expected a range scale over 0 and up to 24 NM");
        }
        if self.off_centre.iter().any(|f| !(f.is_finite() && f.abs() <= 0.75)) || self.off_centre[0].hypot(self.off_centre[1]) > 0.75 + 1e-9 {
            return bad(
                "off_centre".into(),
                self.off_centre[0].hypot(self.off_centre[1]),
                "expected up to 0.75 of the radius",
            );
        }
        if !(self.vector_min.is_finite() && self.vector_min > 0.0 && self.vector_min <= 60.0) {
            return bad("vector_min".into(), self.vector_min, "expected over 0 and up to 60 minutes");
        }
        if !(self.echo_trails_min == -1.0 || (0.0..=12.0).contains(&self.echo_trails_min)) {
            return bad(
                "echo_trails_min".into(),
                self.echo_trails_min,
                "expected 0 (off), up to 12 minutes, or -1 (continuous)",
            );
        }
        self.check_markers(&bad)
    }

    /// The EBLs', VRMs' and index lines' values.
    fn check_markers(&self, bad: &dyn Fn(String, f64, &'static str) -> Result<(), ViewFileError>) -> Result<(), ViewFileError> {
        let origins = self.ebl.iter().map(|e| ("ebl", e.origin)).chain(self.vrm.iter().map(|v| ("vrm", v.origin)));
        for (key, o) in origins {
            match o {
                super::Origin::Ground { lat_deg, lon_deg } if !crate::core::geo::LatLon::new(lat_deg, lon_deg).is_valid() => {
                    return bad(format!("{key}.origin.lat_deg"), lat_deg, "expected a latitude and longitude on the earth");
                }
                super::Origin::Carried { east_m, north_m } if !(east_m.is_finite() && north_m.is_finite() && east_m.hypot(north_m) < 200_000.0) => {
                    return bad(format!("{key}.origin.east_m"), east_m, "expected an offset under 200 km");
                }
                _ => {}
            }
        }
        for (i, e) in self.ebl.iter().enumerate() {
            if !e.bearing_deg.is_finite() || !(0.0..360.0).contains(&e.bearing_deg) {
                return bad(format!("ebl[{i}].bearing_deg"), e.bearing_deg, "expected 0 ≤ bearing < 360");
            }
        }
        for (i, v) in self.vrm.iter().enumerate() {
            if !(v.range_nm.is_finite() && v.range_nm > 0.0 && v.range_nm <= 96.0) {
                return bad(format!("vrm[{i}].range_nm"), v.range_nm, "expected over 0 and up to 96 NM");
            }
        }
        for (i, p) in self.parallel_index.iter().enumerate() {
            if !p.bearing_deg.is_finite() || !(0.0..360.0).contains(&p.bearing_deg) {
                return bad(format!("parallel_index[{i}].bearing_deg"), p.bearing_deg, "expected 0 ≤ bearing < 360");
            }
            if !(p.offset_nm.is_finite() && p.offset_nm.abs() <= 96.0) {
                return bad(format!("parallel_index[{i}].offset_nm"), p.offset_nm, "expected within ±96 NM");
            }
        }
        Ok(())
    }
}
