//! Radar video: what a pulse radar would return along one spoke.
//!
//! For each spoke at true bearing θ from the antenna:
//! - **receiver noise**: exponentially distributed power around `noise_level` in every cell;
//! - **sea clutter**: mean falling off as (r₀/r)³ beyond a few hundred metres, stronger upwind,
//!   with exponential (speckle) fluctuation cell to cell;
//! - **land**: three rays (centre and ±⅓ beam width) are marched through the [`LandMask`];
//!   the first land met paints strongly and fades with depth (the face toward the antenna),
//!   everything behind it is in shadow — no sea clutter, no targets — and land further on is
//!   painted weaker, as hills behind a shore are;
//! - **targets**: each ship is an extended reflector of its length and beam at its aspect,
//!   spread in azimuth by the two-way Gaussian beam pattern and in range by the pulse length,
//!   with a scan-to-scan fluctuation (Swerling I-like) and amplitude growing with ship length.
//!
//! - **the radar's own processing**: sea clutter (automatic, or the navigator's manual level),
//!   gain, rain differentiation and 4-bit output, as a Navico radar sends its spokes, so a
//!   recording stores exactly what the radar sent.
//!
//! Random numbers come from a xorshift generator seeded by the scenario, so a drill's video is
//! the same every time. Exponential variates are drawn from a 256-entry table: the video must
//! run at ≥ 50× real time on one core (see BENCHMARKS.md).

use crate::core::chart::LandMask;
use crate::core::geo::{EastNorth, wrap_180};
use crate::core::radar::controls::{PictureControls, SeaControl};
use std::collections::VecDeque;

/// One ship as the radar sees it at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reflector {
    pub position: EastNorth,
    pub heading_deg: f64,
    pub length_m: f64,
    pub beam_m: f64,
    /// Scan-to-scan fluctuation factor, 0 … 1.
    pub fluctuation: f64,
}

/// Settings of the video generator.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoSettings {
    pub cells: usize,
    pub range_m: f64,
    pub beam_width_deg: f64,
    pub pulse_length_m: f64,
    pub sea_clutter: f64,
    pub wind_from_deg: f64,
    pub noise_level: f64,
}

pub use crate::core::rng::FastRng;

/// One land ray: echo strength per cell and whether the cell is in shadow.
#[derive(Debug, Clone)]
struct Ray {
    bearing_index: i64,
    echo: Vec<f32>,
    shadow: Vec<bool>,
}

/// Generates spokes.
#[derive(Debug, Clone)]
pub struct VideoGenerator {
    settings: VideoSettings,
    rng: FastRng,
    /// Random bits not yet used by [`Self::exp`].
    bits: u64,
    bits_left: u32,
    exp_table: [f32; 256],
    clutter_mean: Vec<f32>,
    /// Land echo by depth into the land, in cells.
    depth_echo: Vec<f32>,
    land_echo: Vec<f32>,
    /// Recent land rays, by quantised bearing: a spoke's beam-width sides are its neighbours'
    /// centre rays, so each spoke marches one new ray, not three.
    rays: VecDeque<Ray>,
    /// The navigator's gain, sea and rain, acting in this radar's processing.
    controls: PictureControls,
    /// The spoke before the rain differentiator (a scratch buffer).
    raw: Vec<u8>,
}

/// Bearing quantum of the land rays: one spoke of a 2048-spoke radar.
const RAY_STEP_DEG: f64 = 360.0 / 2048.0;

impl VideoGenerator {
    pub fn new(settings: VideoSettings, seed: u64) -> Self {
        let mut exp_table = [0f32; 256];
        for (i, e) in exp_table.iter_mut().enumerate() {
            *e = -((i as f64 + 0.5) / 256.0).ln() as f32;
        }
        let n = settings.cells;
        let mut g = Self {
            settings,
            rng: FastRng::new(seed),
            bits: 0,
            bits_left: 0,
            exp_table,
            clutter_mean: vec![0.0; n],
            depth_echo: vec![0.0; n + 1],
            land_echo: vec![0.0; n],
            rays: VecDeque::new(),
            controls: PictureControls::default(),
            raw: Vec::new(),
        };
        g.set_range(g.settings.range_m);
        g
    }

    /// Gain, sea and rain as the navigator set them.
    pub fn set_controls(&mut self, controls: PictureControls) {
        self.controls = controls;
    }

    pub fn settings(&self) -> &VideoSettings {
        &self.settings
    }

    pub fn set_range(&mut self, range_m: f64) {
        self.settings.range_m = range_m;
        self.rays.clear();
        let dr = range_m / self.settings.cells as f64;
        // After the radar's sensitivity-time control, clutter is a speckle of bounded mean close
        // in that falls off as r^-3, reaching about 1 km at sea state 3.
        let r0 = 300.0 + 1500.0 * self.settings.sea_clutter;
        for (j, m) in self.clutter_mean.iter_mut().enumerate() {
            let r = (j as f64 + 0.5) * dr;
            let v = if r < 30.0 { 0.0 } else { 60.0 * self.settings.sea_clutter * (r0 / r).powi(3) };
            *m = v.min(60.0) as f32;
        }
        // the face toward the antenna paints strongly and fades over a few hundred metres
        for (k, e) in self.depth_echo.iter_mut().enumerate() {
            *e = (40.0 + 200.0 * (-((k as f64 + 1.0) * dr / 350.0)).exp()) as f32;
        }
    }

    #[inline]
    fn exp(&mut self) -> f32 {
        if self.bits_left == 0 {
            self.bits = self.rng.next_u64();
            self.bits_left = 8;
        }
        let i = (self.bits & 0xFF) as usize;
        self.bits >>= 8;
        self.bits_left -= 1;
        self.exp_table[i]
    }

    /// Marches one ray through the land mask.
    fn march(&self, land: &LandMask, from: EastNorth, bearing_index: i64) -> Ray {
        let n = self.settings.cells;
        let dr = self.settings.range_m / n as f64;
        let (s, c) = (bearing_index as f64 * RAY_STEP_DEG).to_radians().sin_cos();
        let inv = 1.0 / land.cell_m;
        let (dx, dy) = (dr * s * inv, dr * c * inv);
        let mut cx = (from.east_m - land.min.east_m) * inv + 0.5 * dx;
        let mut cy = (from.north_m - land.min.north_m) * inv + 0.5 * dy;
        let mut ray = Ray {
            bearing_index,
            echo: vec![0.0; n],
            shadow: vec![false; n],
        };
        let (mut in_land, mut shadowed, mut depth, mut face_gain) = (false, false, 0usize, 1.0f32);
        for j in 0..n {
            let is_land = land.is_land_cell(cx, cy);
            cx += dx;
            cy += dy;
            if is_land && !in_land {
                depth = 0;
                face_gain = if shadowed { 0.55 } else { 1.0 };
            }
            if !is_land && in_land {
                shadowed = true;
            }
            in_land = is_land;
            if is_land {
                ray.echo[j] = face_gain * self.depth_echo[depth.min(n)];
                depth += 1;
            }
            ray.shadow[j] = shadowed || is_land;
        }
        ray
    }

    fn ray(&mut self, land: &LandMask, from: EastNorth, bearing_index: i64) -> usize {
        let b = bearing_index.rem_euclid(2048);
        if let Some(i) = self.rays.iter().position(|r| r.bearing_index == b) {
            return i;
        }
        let r = self.march(land, from, b);
        if self.rays.len() >= 16 {
            self.rays.pop_front();
        }
        self.rays.push_back(r);
        self.rays.len() - 1
    }

    /// One spoke of `cells` samples at true `bearing_deg` from `antenna`.
    pub fn spoke(&mut self, land: &LandMask, antenna: EastNorth, bearing_deg: f64, reflectors: &[Reflector], out: &mut Vec<u8>) {
        out.clear();
        out.resize(self.settings.cells, 0);
        let ic = self.land_rays(land, antenna, bearing_deg);
        // sea clutter, stronger upwind
        let upwind = (1.0 + 0.6 * (bearing_deg - self.settings.wind_from_deg).to_radians().cos()) as f32;
        self.noise_and_clutter(ic, upwind, out);
        self.paint_targets(reflectors, antenna, bearing_deg, ic, out);
        self.radar_processing(ic, upwind, out);
    }

    /// Fills `land_echo` for the spoke and returns the index of its centre ray. The centre ray
    /// decides the shadow; the rays a third of a beam width either side (neighbouring spokes'
    /// centre rays, cached) widen the coast as the beam does.
    fn land_rays(&mut self, land: &LandMask, antenna: EastNorth, bearing_deg: f64) -> usize {
        let centre = (bearing_deg / RAY_STEP_DEG).round() as i64;
        let side = ((self.settings.beam_width_deg / 3.0) / RAY_STEP_DEG).round().max(1.0) as i64;
        let (ic, il, ir) = (
            self.ray(land, antenna, centre),
            self.ray(land, antenna, centre - side),
            self.ray(land, antenna, centre + side),
        );
        // the cache may have evicted a ray while adding the next: look them up again
        let (ic, il, ir) = {
            let find = |b: i64| self.rays.iter().position(|r| r.bearing_index == b.rem_euclid(2048));
            (find(centre).unwrap_or(ic), find(centre - side).unwrap_or(il), find(centre + side).unwrap_or(ir))
        };
        let (c, l, r) = (&self.rays[ic], &self.rays[il], &self.rays[ir]);
        for j in 0..self.settings.cells {
            self.land_echo[j] = c.echo[j].max(0.7 * l.echo[j]).max(0.7 * r.echo[j]);
        }
        ic
    }

    /// Receiver noise and sea clutter (none in the shadow of land), under the land's echo.
    fn noise_and_clutter(&mut self, ic: usize, upwind: f32, out: &mut [u8]) {
        let noise = self.settings.noise_level as f32;
        for j in 0..self.settings.cells {
            let clutter = if self.rays[ic].shadow[j] {
                0.0
            } else {
                self.clutter_mean[j] * upwind * self.exp()
            };
            // land is the same terrain from one pulse to the next: it does not speckle as the sea does
            let v = noise * self.exp() + clutter;
            out[j] = v.max(self.land_echo[j]).min(255.0) as u8;
        }
    }

    /// The ships' echoes over what is already in `out`; a ship in the shadow of land (centre ray
    /// `ic`) is hidden.
    fn paint_targets(&mut self, reflectors: &[Reflector], antenna: EastNorth, bearing_deg: f64, ic: usize, out: &mut [u8]) {
        let n = self.settings.cells;
        let dr = self.settings.range_m / n as f64;
        let bw = self.settings.beam_width_deg;
        for t in reflectors {
            let rel = t.position - antenna;
            let range = rel.norm_m();
            if range < 1.0 || range > self.settings.range_m + t.length_m {
                continue;
            }
            let bearing = rel.bearing_deg();
            let aspect = (t.heading_deg - bearing).to_radians();
            let (sa, ca) = (aspect.sin().abs(), aspect.cos().abs());
            let half_across = 0.5 * (t.length_m * sa + t.beam_m * ca);
            let ang_half = (half_across / range).atan().to_degrees();
            let off = (wrap_180(bearing_deg - bearing).abs() - ang_half).max(0.0);
            // two-way Gaussian beam, −3 dB at half the beam width each way
            let gain = (-2.0 * 2.773 * (off / bw).powi(2)).exp();
            if gain < 0.02 {
                continue;
            }
            let half_along = 0.5 * (t.length_m * ca + t.beam_m * sa) + 0.5 * self.settings.pulse_length_m;
            let j0 = (((range - half_along) / dr).floor().max(0.0)) as usize;
            let j1 = (((range + half_along) / dr).ceil() as usize).min(n);
            let centre_cell = ((range / dr) as usize).min(n - 1);
            if self.rays[ic].shadow[centre_cell] {
                continue;
            }
            let amp = (110.0 + 140.0 * (t.length_m / 120.0).min(1.0).sqrt()) * (0.55 + 0.45 * t.fluctuation) * gain;
            for (j, o) in out.iter_mut().enumerate().take(j1).skip(j0) {
                let r = (j as f64 + 0.5) * dr;
                let edge = ((half_along - (r - range).abs()) / (0.5 * self.settings.pulse_length_m).max(dr)).clamp(0.0, 1.0);
                let v = (amp * (0.3 + 0.7 * edge)) as f32 * (0.9 + 0.1 * self.exp().min(1.0));
                *o = (*o as f32).max(v).min(255.0) as u8;
            }
        }
    }

    /// What the radar itself does before it sends the spoke, as a Navico radar does: automatic
    /// sea clutter drops a cell under SEA_AUTO_FACTOR × the clutter mean there (in the
    /// heaviest clutter close in upwind all but a saturated echo: a sparse speckle, and a weak
    /// ship goes with the clutter, as on a real radar), gain
    /// drops a cell under GAIN_FLOOR (the light speckle of noise a navigator leaves), and the
    /// video goes out at 4 bits (0, 17, … 255).
    fn radar_processing(&mut self, ic: usize, upwind: f32, out: &mut [u8]) {
        let gain_floor = self.controls.gain_floor(GAIN_FLOOR);
        let rain = self.controls.rain_cells();
        let mut raw = std::mem::take(&mut self.raw);
        if rain > 0 {
            raw.clear();
            raw.extend_from_slice(out);
        }
        let shadow = &self.rays[ic].shadow;
        // a manual level follows the clutter's curve with range, not the wind
        let (sea_factor, wind) = match self.controls.sea {
            SeaControl::Auto => (SEA_AUTO_FACTOR, upwind),
            SeaControl::Manual { level } => (SEA_MANUAL_FACTOR * (level / 100.0) as f32, 1.0),
        };
        for (j, o) in out.iter_mut().enumerate() {
            let sea = if shadow[j] {
                0.0
            } else {
                (sea_factor * self.clutter_mean[j] * wind).min(255.0)
            };
            // rain (differentiation): what rises above the cells just before it
            let v = if rain > 0 && j > 0 {
                let lo = j.saturating_sub(rain);
                let mean = raw[lo..j].iter().map(|&x| x as f32).sum::<f32>() / (j - lo) as f32;
                (raw[j] as f32 - mean).max(0.0) * 1.5
            } else {
                *o as f32
            };
            *o = if v < gain_floor.max(sea) { 0 } else { (v.min(255.0) as u8) / 17 * 17 };
        }
        self.raw = raw;
    }
}

/// Automatic sea clutter: a cell must exceed this many times the local clutter mean.
const SEA_AUTO_FACTOR: f32 = 3.0;
/// Manual sea clutter at level 100: this many times the clutter mean (at 50, the automatic's
/// factor in calm air).
const SEA_MANUAL_FACTOR: f32 = 6.0;
/// The gain's threshold, echo units: noise and weak clutter under it are not sent.
const GAIN_FLOOR: f32 = 68.0;
