//! Plot extraction: echoes in the spokes become [`Plot`]s for the tracker.
//!
//! Spokes are taken one at a time as they arrive, each with its own time, true bearing and
//! antenna position (own ship moves during a sweep):
//! 1. **threshold**: each spoke is first averaged with its neighbours over
//!    [`ExtractorConfig::azimuth_integration`] spokes centred on it (video integration: sea
//!    clutter decorrelates from spoke to spoke while a ship fills the beam width; centred, so the
//!    bearing is not biased — at the cost of one spoke of delay), then cell-averaging CFAR along the
//!    spoke (greatest-of, so a clutter edge does not lower it) — a cell is a hit when the integrated video exceeds
//!    [`ExtractorConfig::cfar_factor`] × the mean of the cells around it (guard cells excluded)
//!    and [`ExtractorConfig::min_level`], so sea clutter, strong close in, and receiver noise do
//!    not become plots while a ship in them still does; and every spoke of the window must reach
//!    `min_level` there (binary integration): a ship fills the beam, while the sparse speckle a
//!    radar's own sea-clutter control leaves (Navico's video, the simulator's) is in one spoke,
//!    and the CFAR, whose mean is then near zero, cannot tell them apart;
//! 2. **connected components**: runs of hits along range, joined to the runs of the previous
//!    spoke they overlap (range × azimuth, through north);
//! 3. **centre of gravity** (seed 002 eq. 26–27): when a component has no continuation in the
//!    next spoke it is closed; its range and bearing are the echo-strength-weighted means
//!    Rcc = ΣR·X/ΣX, Bcc = ΣB·X/ΣX, and so are its time and antenna position;
//! 4. **rejection**: a component larger than a ship ([`ExtractorConfig::max_extent_m`]), smaller
//!    than one ([`ExtractorConfig::min_cells`], fewer than three spokes), in the main bang
//!    ([`ExtractorConfig::main_bang_pulses`]), or centred on charted land gives no plot.

use crate::core::ata::Plot;
use crate::core::ata::measurement::PULSE_FRACTION_OF_RANGE;
use crate::core::chart::LandMask;
use crate::core::geo::{EastNorth, wrap_180};
use crate::core::sensors::UtcTime;
use std::sync::Arc;

#[derive(Debug, Clone)]
pub struct ExtractorConfig {
    /// Spokes averaged in azimuth before thresholding.
    pub azimuth_integration: usize,
    /// Range averaged on each side of the cell under test, metres.
    pub cfar_window_m: f64,
    /// Guard range on each side, left out of the average, metres: larger than a ship's echo, or
    /// a long ship raises its own threshold and hides itself.
    pub cfar_guard_m: f64,
    pub cfar_factor: f32,
    pub min_level: u8,
    /// Components whose range or cross-range extent exceeds this are not ships.
    pub max_extent_m: f64,
    pub min_cells: u32,
    /// Components within this many pulse lengths of the antenna are the main bang, own ship.
    pub main_bang_pulses: f64,
    /// Charted land: components centred on it give no plot.
    pub land: Option<Arc<LandMask>>,
}

impl Default for ExtractorConfig {
    fn default() -> Self {
        Self {
            azimuth_integration: 3,
            cfar_window_m: 300.0,
            cfar_guard_m: 200.0,
            cfar_factor: 3.5,
            min_level: 70,
            max_extent_m: 450.0,
            min_cells: 6,
            main_bang_pulses: 2.0,
            land: None,
        }
    }
}

#[derive(Debug, Clone, Default)]
struct Blob {
    sum_x: f64,
    sum_xr: f64,
    sum_xb: f64,
    sum_xt: f64,
    sum_xe: f64,
    sum_xn: f64,
    min_r: f64,
    max_r: f64,
    min_b: f64,
    max_b: f64,
    /// Bearing of the first spoke, for unwrapping through north.
    b_ref: f64,
    cells: u32,
    peak: u8,
    t_ref: i64,
    alive: bool,
}

/// A spoke waiting in the integration window.
#[derive(Debug, Clone, Default)]
struct Queued {
    samples: Vec<u8>,
    bearing_deg: f64,
    time: UtcTime,
    antenna: EastNorth,
    metres_per_cell: f64,
    spokes_per_rev: u16,
}

#[derive(Debug, Clone, Copy)]
struct Run {
    start: usize,
    end: usize,
    blob: usize,
}

/// Streaming plot extractor.
#[derive(Debug, Clone)]
pub struct PlotExtractor {
    pub config: ExtractorConfig,
    blobs: Vec<Blob>,
    free: Vec<usize>,
    prev: Vec<Run>,
    cur: Vec<Run>,
    hits: Vec<bool>,
    prefix: Vec<u32>,
    bearing_step_deg: f64,
    /// Slots of merged blobs, freed once no run points at them.
    forwarded: Vec<usize>,
    /// The last spokes' samples, for azimuth integration.
    recent: std::collections::VecDeque<Queued>,
    integrated: Vec<u16>,
    /// How many of the integrated spokes reach `min_level` in each cell.
    present: Vec<u8>,
    spokes_summed: u32,
    /// The main bang's reach at this range scale, metres.
    main_bang_m: f64,
    /// Components that gave no plot, and why, when inspecting (see [`Self::set_inspecting`]).
    rejected: Option<Vec<RejectedPlot>>,
    /// When inspecting: the bearing whose spoke is traced, and the last trace of it.
    trace: Option<(f64, Option<SpokeTrace>)>,
}

/// One judged spoke cell by cell, for the inspector's threshold plot: the integrated video, the
/// threshold it had to pass, and why each cell did or did not become a hit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpokeTrace {
    pub bearing_deg: f64,
    pub time: UtcTime,
    pub metres_per_cell: f64,
    /// The window's mean video per cell (the integrated sum over the spokes summed).
    pub video: Vec<f32>,
    /// The level a cell had to pass: the CFAR threshold or `min_level`, whichever is higher.
    pub threshold: Vec<f32>,
    pub hit: Vec<bool>,
    /// Over the threshold, but not at `min_level` in every spoke of the window (binary
    /// integration: speckle).
    pub not_in_every_spoke: Vec<bool>,
}

/// A component that gave no plot: where it was (as the plot it would have been) and why not.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RejectedPlot {
    pub plot: Plot,
    pub reason: &'static str,
}

/// Why most rejected components are: speckle, too small for a ship.
pub const TOO_SMALL: &str = "smaller than a ship (too few cells or spokes)";

/// Rejected components kept per scan at most (a scan of speckle has thousands of small ones).
pub const REJECTED_PER_SCAN: usize = 2000;

impl PlotExtractor {
    /// Whether charted land lies within `within_m` of `at` (`None` without a chart). Piers and
    /// quays are built out from the shore; out in a fairway, a long echo that seems to hold
    /// still is a ship end-on, overlapping itself from scan to scan.
    pub fn near_charted_land(&self, at: EastNorth, within_m: f64) -> Option<bool> {
        Some(self.config.land.as_ref()?.land_within(at, within_m))
    }

    pub fn new(config: ExtractorConfig) -> Self {
        Self {
            config,
            blobs: Vec::new(),
            free: Vec::new(),
            prev: Vec::new(),
            cur: Vec::new(),
            hits: Vec::new(),
            prefix: Vec::new(),
            bearing_step_deg: 360.0 / 2048.0,
            forwarded: Vec::new(),
            recent: std::collections::VecDeque::new(),
            integrated: Vec::new(),
            present: Vec::new(),
            spokes_summed: 1,
            main_bang_m: 0.0,
            rejected: None,
            trace: None,
        }
    }

    /// Keeps the components that give no plot, with the reason, until [`Self::take_rejected`]
    /// (for the inspector; off, closing a component costs one test more).
    pub fn set_inspecting(&mut self, on: bool) {
        if on != self.rejected.is_some() {
            self.rejected = on.then(Vec::new);
            self.trace = None;
        }
    }

    /// When inspecting, trace the spoke nearest `bearing_deg` from now on (see [`SpokeTrace`]).
    pub fn trace_spoke(&mut self, bearing_deg: f64) {
        if self.rejected.is_some() {
            let last = self.trace.take().and_then(|t| t.1);
            self.trace = Some((bearing_deg.rem_euclid(360.0), last));
        }
    }

    /// The last traced spoke, if any.
    pub fn spoke_trace(&self) -> Option<&SpokeTrace> {
        self.trace.as_ref()?.1.as_ref()
    }

    /// The components rejected since the last call (none when not inspecting).
    pub fn take_rejected(&mut self) -> Vec<RejectedPlot> {
        self.rejected.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// A closed component's centre of gravity (eq. 26–27) and extent.
    fn plot_of(&self, bl: &Blob) -> Plot {
        Plot {
            time: UtcTime(bl.t_ref + (bl.sum_xt / bl.sum_x * 1e6).round() as i64),
            range_m: bl.sum_xr / bl.sum_x,
            bearing_deg: (bl.sum_xb / bl.sum_x).rem_euclid(360.0),
            amplitude: bl.peak as f64,
            range_extent_m: bl.max_r - bl.min_r,
            bearing_extent_deg: bl.max_b - bl.min_b + self.bearing_step_deg,
            antenna: EastNorth::new(bl.sum_xe / bl.sum_x, bl.sum_xn / bl.sum_x),
            still: false,
        }
    }

    fn reject(&mut self, plot: Plot, reason: &'static str) {
        if let Some(r) = self.rejected.as_mut().filter(|r| r.len() < REJECTED_PER_SCAN) {
            r.push(RejectedPlot { plot, reason });
        }
    }

    fn alloc(&mut self, b: Blob) -> usize {
        if let Some(i) = self.free.pop() {
            self.blobs[i] = b;
            i
        } else {
            self.blobs.push(b);
            self.blobs.len() - 1
        }
    }

    fn find(&self, mut i: usize) -> usize {
        // merged blobs point on through `t_ref` < 0 as -(target + 1)
        while self.blobs[i].t_ref < 0 && !self.blobs[i].alive {
            i = (-self.blobs[i].t_ref - 1) as usize;
        }
        i
    }

    /// Takes one spoke; closed components are appended to `out` as plots. The spoke judged is the
    /// middle one of the integration window, so plots come one spoke late.
    pub fn push_spoke(
        &mut self,
        samples: &[u8],
        bearing_deg: f64,
        time: UtcTime,
        antenna: EastNorth,
        metres_per_cell: f64,
        spokes_per_rev: u16,
        out: &mut Vec<Plot>,
    ) {
        let k = self.config.azimuth_integration.max(1);
        // the range changed (cells of another size): what was integrated and joined so far is
        // in the old cells, so it is dropped and extraction starts again at the new scale
        if self
            .recent
            .back()
            .is_some_and(|r| (r.metres_per_cell - metres_per_cell).abs() > 0.01 * metres_per_cell)
        {
            *self = PlotExtractor::new(self.config.clone());
        }
        if self.recent.front().is_some_and(|r| r.samples.len() != samples.len()) {
            self.recent.clear();
        }
        self.main_bang_m = self.config.main_bang_pulses * PULSE_FRACTION_OF_RANGE * metres_per_cell * samples.len() as f64;
        let mut slot = if self.recent.len() >= k {
            self.recent.pop_front().unwrap_or_default()
        } else {
            Queued::default()
        };
        slot.samples.clear();
        slot.samples.extend_from_slice(samples);
        (slot.bearing_deg, slot.time, slot.antenna, slot.metres_per_cell, slot.spokes_per_rev) = (bearing_deg, time, antenna, metres_per_cell, spokes_per_rev);
        self.recent.push_back(slot);
        let n = samples.len();
        self.integrated.clear();
        self.integrated.resize(n, 0);
        self.present.clear();
        self.present.resize(n, 0);
        let level = self.config.min_level;
        for r in &self.recent {
            for ((a, p), &x) in self.integrated.iter_mut().zip(self.present.iter_mut()).zip(&r.samples) {
                *a += x as u16;
                *p += (x >= level) as u8;
            }
        }
        // the integrated video stays a sum of `m` spokes; thresholds are scaled by `m` instead
        // of dividing every cell
        self.spokes_summed = self.recent.len() as u32;
        // judged only once the window is full, so every spoke is judged once and alike
        if self.recent.len() < k {
            return;
        }
        let mid = self.recent.len() / 2;
        let q = std::mem::take(&mut self.recent[mid]);
        self.judge(&q, out);
        self.recent[mid] = q;
    }

    fn judge(&mut self, q: &Queued, out: &mut Vec<Plot>) {
        self.bearing_step_deg = 360.0 / q.spokes_per_rev.max(1) as f64;
        self.threshold(q.samples.len(), q.metres_per_cell);
        if let Some((b, _)) = self.trace {
            if wrap_180(q.bearing_deg - b).abs() <= self.bearing_step_deg / 2.0 {
                let t = self.trace_of(q);
                self.trace = Some((b, Some(t)));
            }
        }
        self.join_runs(q);
        self.close_ended(out);
    }

    /// 1. The cells of the integrated spoke that are hits (`hits`): over the CFAR threshold, and
    /// at `min_level` in every spoke of the window.
    fn threshold(&mut self, n: usize, metres_per_cell: f64) {
        self.prefix.clear();
        self.prefix.push(0);
        let mut acc = 0u32;
        for &s in &self.integrated {
            acc += s as u32;
            self.prefix.push(acc);
        }
        self.hits.clear();
        self.hits.resize(n, false);
        let cells = |m: f64| (m / metres_per_cell.max(1e-3)).round().max(1.0) as usize;
        let (w, g) = (cells(self.config.cfar_window_m), cells(self.config.cfar_guard_m));
        let min_sum = self.config.min_level as u32 * self.spokes_summed;
        for j in 0..n {
            let x = self.integrated[j] as u32;
            // binary integration too: a ship fills the beam, so it is in every spoke of the window;
            // a speckle of clutter that passed the radar's own sea-clutter control is in one
            if x < min_sum || (self.present[j] as u32) < self.spokes_summed {
                continue;
            }
            self.hits[j] = x as f32 > self.config.cfar_factor * self.cfar_mean(j, n, w, g);
        }
    }

    /// The CFAR's mean around cell `j` of `n` (windows of `w` cells beyond guards of `g`).
    fn cfar_mean(&self, j: usize, n: usize, w: usize, g: usize) -> f32 {
        let lo_a = j.saturating_sub(g + w);
        let lo_b = j.saturating_sub(g);
        let hi_a = (j + g + 1).min(n);
        let hi_b = (j + g + 1 + w).min(n);
        let mean_of = |a: usize, b: usize| {
            if b > a {
                (self.prefix[b] - self.prefix[a]) as f32 / (b - a) as f32
            } else {
                0.0
            }
        };
        // greatest-of: the larger of the near and far windows' means, so the edge of a clutter
        // patch does not lower the threshold
        mean_of(lo_a, lo_b).max(mean_of(hi_a, hi_b))
    }

    /// The judged spoke `q` cell by cell (after [`Self::threshold`]).
    fn trace_of(&self, q: &Queued) -> SpokeTrace {
        let n = q.samples.len();
        let cells = |m: f64| (m / q.metres_per_cell.max(1e-3)).round().max(1.0) as usize;
        let (w, g) = (cells(self.config.cfar_window_m), cells(self.config.cfar_guard_m));
        let m = self.spokes_summed.max(1) as f32;
        let min = self.config.min_level as f32;
        let threshold: Vec<f32> = (0..n).map(|j| (self.config.cfar_factor * self.cfar_mean(j, n, w, g) / m).max(min)).collect();
        let video: Vec<f32> = self.integrated.iter().map(|&x| x as f32 / m).collect();
        let not_in_every_spoke = (0..n)
            .map(|j| video[j] > threshold[j] && (self.present[j] as u32) < self.spokes_summed)
            .collect();
        SpokeTrace {
            bearing_deg: q.bearing_deg,
            time: q.time,
            metres_per_cell: q.metres_per_cell,
            video,
            threshold,
            hit: self.hits.clone(),
            not_in_every_spoke,
        }
    }

    /// 2. Runs of hits along the spoke (`cur`), each added to the blob of the previous spoke's
    /// runs it overlaps (those blobs merged into one), or to a new blob.
    fn join_runs(&mut self, q: &Queued) {
        let n = q.samples.len();
        self.cur.clear();
        let mut j = 0;
        while j < n {
            if !self.hits[j] {
                j += 1;
                continue;
            }
            let start = j;
            while j < n && self.hits[j] {
                j += 1;
            }
            let end = j;
            let b = self.blob_for_run(start, end, q);
            self.add_run(b, start, end, q);
            self.cur.push(Run { start, end, blob: b });
        }
    }

    /// The blob the run `start..end` belongs to: that of the previous spoke's runs it overlaps,
    /// merging them when it joins several, or a new one.
    fn blob_for_run(&mut self, start: usize, end: usize, q: &Queued) -> usize {
        let mut blob: Option<usize> = None;
        for k in 0..self.prev.len() {
            let p = self.prev[k];
            if p.start < end && start < p.end {
                let b = self.find(p.blob);
                match blob {
                    None => blob = Some(b),
                    Some(a) if a != b => {
                        self.merge(a, b);
                    }
                    _ => {}
                }
            }
        }
        match blob {
            Some(b) => b,
            None => self.alloc(Blob {
                min_r: f64::MAX,
                max_r: f64::MIN,
                min_b: f64::MAX,
                max_b: f64::MIN,
                b_ref: q.bearing_deg,
                t_ref: q.time.0,
                alive: true,
                ..Blob::default()
            }),
        }
    }

    /// Adds the run's echo to blob `b`'s sums (bearing unwrapped about the blob's first, so a
    /// blob through north keeps one bearing) and extent.
    fn add_run(&mut self, b: usize, start: usize, end: usize, q: &Queued) {
        let metres_per_cell = q.metres_per_cell;
        let bl = &mut self.blobs[b];
        let bu = bl.b_ref + wrap_180(q.bearing_deg - bl.b_ref);
        let dt = (q.time.0 - bl.t_ref) as f64 * 1e-6;
        for (c, &x) in q.samples.iter().enumerate().take(end).skip(start) {
            let x = x as f64;
            let r = (c as f64 + 0.5) * metres_per_cell;
            bl.sum_x += x;
            bl.sum_xr += x * r;
            bl.sum_xb += x * bu;
            bl.sum_xt += x * dt;
            bl.sum_xe += x * q.antenna.east_m;
            bl.sum_xn += x * q.antenna.north_m;
            bl.peak = bl.peak.max(x as u8);
        }
        bl.min_r = bl.min_r.min(start as f64 * metres_per_cell);
        bl.max_r = bl.max_r.max(end as f64 * metres_per_cell);
        bl.min_b = bl.min_b.min(bu);
        bl.max_b = bl.max_b.max(bu);
        bl.cells += (end - start) as u32;
    }

    /// 3. Blobs of the previous spoke that did not continue in this one are closed (into `out`
    /// as plots); this spoke's runs become the previous spoke's, and merged blobs' slots are freed.
    fn close_ended(&mut self, out: &mut Vec<Plot>) {
        let mut continued: Vec<usize> = self.cur.iter().map(|r| self.find(r.blob)).collect();
        continued.sort_unstable();
        let prev = std::mem::take(&mut self.prev);
        let mut closed: Vec<usize> = prev.iter().map(|r| self.find(r.blob)).filter(|b| continued.binary_search(b).is_err()).collect();
        closed.sort_unstable();
        closed.dedup();
        for b in closed {
            self.close(b, out);
        }
        self.prev = prev;
        self.prev.clear();
        for r in &self.cur {
            let b = self.find(r.blob);
            self.prev.push(Run { blob: b, ..*r });
        }
        for f in std::mem::take(&mut self.forwarded) {
            self.blobs[f] = Blob::default();
            self.free.push(f);
        }
    }

    /// Blob slots in use (for tests of boundedness).
    pub fn live_blobs(&self) -> usize {
        self.blobs.len() - self.free.len()
    }

    fn merge(&mut self, into: usize, from: usize) {
        let f = std::mem::take(&mut self.blobs[from]);
        let t = &mut self.blobs[into];
        let shift_b = wrap_180(f.b_ref - t.b_ref);
        let shift_t = (f.t_ref - t.t_ref) as f64 * 1e-6;
        t.sum_xb += f.sum_xb + (shift_b + t.b_ref - f.b_ref) * f.sum_x;
        t.sum_xt += f.sum_xt + shift_t * f.sum_x;
        t.sum_x += f.sum_x;
        t.sum_xr += f.sum_xr;
        t.sum_xe += f.sum_xe;
        t.sum_xn += f.sum_xn;
        t.min_r = t.min_r.min(f.min_r);
        t.max_r = t.max_r.max(f.max_r);
        t.min_b = t.min_b.min(f.min_b + shift_b + t.b_ref - f.b_ref);
        t.max_b = t.max_b.max(f.max_b + shift_b + t.b_ref - f.b_ref);
        t.cells += f.cells;
        t.peak = t.peak.max(f.peak);
        // leave a forwarding pointer until no run refers to `from`
        self.blobs[from] = Blob {
            t_ref: -(into as i64) - 1,
            alive: false,
            ..Blob::default()
        };
        self.forwarded.push(from);
    }

    fn close(&mut self, b: usize, out: &mut Vec<Plot>) {
        let bl = std::mem::take(&mut self.blobs[b]);
        self.free.push(b);
        let spokes = ((bl.max_b - bl.min_b) / self.bearing_step_deg).round() as u32 + 1;
        if bl.sum_x <= 0.0 {
            return;
        }
        if bl.cells < self.config.min_cells || spokes < 3 {
            // most components are these (speckle): their plot is worked out only when inspecting
            if self.rejected.is_some() {
                self.reject(self.plot_of(&bl), TOO_SMALL);
            }
            return;
        }
        let plot = self.plot_of(&bl);
        let (range_m, range_extent_m, bearing_extent_deg) = (plot.range_m, plot.range_extent_m, plot.bearing_extent_deg);
        let cross_m = range_m * bearing_extent_deg.to_radians();
        if range_extent_m > self.config.max_extent_m || cross_m > self.config.max_extent_m + range_m * 3.0f64.to_radians() {
            return self.reject(plot, "larger than a ship");
        }
        if bl.min_r < self.main_bang_m {
            return self.reject(plot, "in the main bang");
        }
        if let Some(why) = self
            .config
            .land
            .as_deref()
            .and_then(|land| charted_land_verdict(land, plot.antenna, plot.range_m, plot.bearing_deg))
        {
            return self.reject(plot, why);
        }
        out.push(plot);
    }
}

/// Why a plot at `range_m` on `bearing_deg` from `antenna` is charted land's echo, if it is:
/// - on charted land;
/// - the face of a coast: up to 100 m short of land along the beam, where the centre of
///   gravity of a shore echo falls (pulse length and beam width);
/// - just behind a thin charted structure — a pier, a bridge's deck, a breakwater, no more
///   than 60 m of land along the beam with water again behind it — up to 60 m past it, where
///   the pulse smears its echo. Behind a coast or an island the plot is kept: a ship there is
///   a ship.
pub fn charted_land_verdict(land: &LandMask, antenna: EastNorth, range_m: f64, bearing_deg: f64) -> Option<&'static str> {
    let at = |k: i32| land.is_land(antenna + EastNorth::from_polar(range_m + 20.0 * k as f64, bearing_deg));
    if at(0) {
        return Some("on charted land");
    }
    if (1..=5).any(at) {
        return Some("the face of a coast");
    }
    let thin_behind = (1..=3).any(|k| at(-k) && (k + 1..=k + 3).any(|j| !at(-j)));
    thin_behind.then_some("behind a charted structure")
}

#[cfg(test)]
#[path = "plots_tests.rs"]
mod tests;
