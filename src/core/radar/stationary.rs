//! The stationary-echo map: which parts of the picture hold still, scan after scan, and which
//! plots lie in a large or elongated still area — land, a quay, a pier — and are not targets.
//!
//! Charted land is rejected by the plot extractor's land mask; a recording or a live radar from
//! anywhere has no chart, and a chart is never complete (a new pier, a moored barge line). Land
//! seen through CFAR breaks up into many small hits along its edges, each the size of a boat, so
//! the extractor's size test alone passes them (mayara #11: "ARPA picks up countless targets on
//! land"). What tells them apart is that land does not move and is large:
//! - every cell of the polar picture keeps a count of the consecutive sweeps it has held an echo
//!   ([`StationaryEchoes::update_rows`]), up to [`MAX_STILL_SWEEPS`];
//! - a cell is *still* once it has held an echo for [`STILL_AFTER_SWEEPS`] sweeps running;
//! - still cells are gathered into blocks of about 10 m by 1°, so that gaps between a pier's
//!   piles or the boats along it are bridged;
//! - a plot is *land-like* when the connected still area around it is longer than
//!   [`LandLikeRule::max_extent_m`] in range or across it, or longer than
//!   [`LandLikeRule::elongated_min_m`] and more than [`LandLikeRule::max_aspect`] times as long as
//!   it is wide.
//!
//! A moored boat or a buoy is still but small, and stays a plot (a stationary track); a ship
//! under way leaves its cells, and sea clutter and rain flicker, so neither is still. The map is
//! in the picture's own frame (true or relative bearing, the image's range cells) and is cleared
//! with it. It knows nothing of tracks.

use super::PolarImage;
use crate::core::ata::Plot;

/// Consecutive sweeps with an echo after which a cell is still.
pub const STILL_AFTER_SWEEPS: u8 = 2;
/// The count saturates here; a miss takes two off, so a cell that flickers is never still.
pub const MAX_STILL_SWEEPS: u8 = 8;
/// A flood fill looks at this many blocks at most (a plot in a coastline stops early anyway).
const MAX_FILL_CELLS: usize = 40_000;

/// When a still area is land rather than a moored vessel. Extents are measured less what any
/// echo spreads by: the beam width across and the pulse length along (a ship 12 km off spans a
/// few degrees and a few hundred metres of range whatever its size).
#[derive(Debug, Clone, PartialEq)]
pub struct LandLikeRule {
    /// Echo level (of 255) that counts as an echo in a cell.
    pub echo_level: u8,
    /// A still area longer than this, or than this fraction of the range scale (a 400 m ship is
    /// not moored in a marina seen at ¼ NM), is land.
    pub max_extent_m: f64,
    pub max_extent_fraction_of_range: f64,
    /// A still area at least this long (and this fraction of the range scale: a pier is not
    /// resolved at 24 NM) …
    pub elongated_min_m: f64,
    pub elongated_fraction_of_range: f64,
    /// … and more than this many times as long as wide is a pier or a quay.
    pub max_aspect: f64,
    /// The widest beam a small-craft radar has (the 4G's 5.2°, a HALO20's 4.9°), with a margin.
    pub beam_width_deg: f64,
    /// The pulse's length as a fraction of the range scale (Navico: about 10 m at ½ NM to
    /// 150 m at 24 NM).
    pub pulse_fraction_of_range: f64,
}

impl Default for LandLikeRule {
    fn default() -> Self {
        LandLikeRule {
            echo_level: 70,
            max_extent_m: 450.0,
            max_extent_fraction_of_range: 0.3,
            elongated_min_m: 40.0,
            elongated_fraction_of_range: 0.03,
            max_aspect: 6.0,
            beam_width_deg: 6.0,
            pulse_fraction_of_range: 0.006,
        }
    }
}

/// The map.
#[derive(Debug, Clone, Default)]
pub struct StationaryEchoes {
    pub rule: LandLikeRule,
    rows: usize,
    cells: usize,
    /// The picture it was built for: a range or orientation change starts it again.
    range_m: f64,
    head_up: bool,
    sweeps: Vec<u8>,
    /// The still cells in blocks of [`BRIDGE_ROWS`] × `block_cells`, so that an area broken by
    /// gaps smaller than a block (between a pier's piles, or the boats moored along it) is one.
    blocks: Vec<bool>,
    block_cells: usize,
}

/// Rows (azimuth) in a block: 1° of a 2048-spoke picture.
const BRIDGE_ROWS: usize = 6;
/// A block spans this much range at least (gaps narrower than this are bridged).
const BRIDGE_M: f64 = 10.0;

impl StationaryEchoes {
    /// Counts the sweeps with an echo in the rows `first..first + count` of `image` (as just
    /// written); starts again when the picture changed scale, size or orientation.
    pub fn update_rows(&mut self, image: &PolarImage, first: usize, count: usize) {
        if self.rows != image.spokes || self.cells != image.cells || self.range_m != image.range_m || self.head_up != image.head_up {
            self.rows = image.spokes;
            self.cells = image.cells;
            self.range_m = image.range_m;
            self.head_up = image.head_up;
            self.sweeps = vec![0; image.spokes * image.cells];
            self.block_cells = ((BRIDGE_M / (image.range_m / image.cells as f64)).round() as usize).max(1);
            self.blocks.clear();
        }
        for k in 0..count {
            let r = (first + k) % self.rows;
            let counts = &mut self.sweeps[r * self.cells..(r + 1) * self.cells];
            for (n, &x) in counts.iter_mut().zip(image.row(r)) {
                *n = if x >= self.rule.echo_level {
                    (*n + 1).min(MAX_STILL_SWEEPS)
                } else {
                    n.saturating_sub(2)
                };
            }
        }
    }

    fn still(&self, row: usize, cell: usize) -> bool {
        self.sweeps[row * self.cells + cell] >= STILL_AFTER_SWEEPS
    }

    fn block_shape(&self) -> (usize, usize) {
        (self.rows.div_ceil(BRIDGE_ROWS), self.cells.div_ceil(self.block_cells.max(1)))
    }

    /// Gathers the still cells into blocks; once a scan, before [`Self::is_land_like`].
    pub fn end_of_scan(&mut self) {
        let (brows, bcells) = self.block_shape();
        self.blocks.clear();
        self.blocks.resize(brows * bcells, false);
        for r in 0..self.rows {
            for c in 0..self.cells {
                if self.still(r, c) {
                    self.blocks[(r / BRIDGE_ROWS) * bcells + c / self.block_cells] = true;
                }
            }
        }
    }

    /// Still cells and still blocks (for the developer's view).
    pub fn counts(&self) -> (usize, usize) {
        let cells = (0..self.rows).map(|r| (0..self.cells).filter(|&c| self.still(r, c)).count()).sum();
        (cells, self.blocks.iter().filter(|b| **b).count())
    }

    /// The block of a bearing (in the picture's frame) and range; `None` beyond the picture.
    fn block_of(&self, bearing_deg: f64, range_m: f64) -> Option<(usize, usize)> {
        if self.rows == 0 || self.blocks.is_empty() || !(0.0..self.range_m).contains(&range_m) {
            return None;
        }
        let row = ((bearing_deg.rem_euclid(360.0) / 360.0 * self.rows as f64).round() as usize) % self.rows;
        let cell = ((range_m / self.range_m * self.cells as f64) as usize).min(self.cells - 1);
        Some((row / BRIDGE_ROWS, cell / self.block_cells))
    }

    /// The plot's echo has held still (its block is still): a moored boat, a buoy, or land.
    pub fn is_still(&self, plot: &Plot) -> bool {
        let (_, bcells) = self.block_shape();
        self.block_of(plot.bearing_deg, plot.range_m).is_some_and(|(r, c)| self.blocks[r * bcells + c])
    }

    /// The plot lies in a large or elongated still area (as the blocks stood at the last
    /// [`Self::end_of_scan`]).
    pub fn is_land_like(&self, plot: &Plot) -> bool {
        let Some(seed) = self.block_of(plot.bearing_deg, plot.range_m) else {
            return false;
        };
        let (brows, bcells) = self.block_shape();
        // the still block nearest the plot's centre, within its own extent
        let reach = ((plot.range_extent_m * 0.5) / self.block_m()).ceil() as usize;
        let Some(seed) = (0..=reach)
            .flat_map(|d| [seed.1.saturating_sub(d), (seed.1 + d).min(bcells - 1)])
            .map(|c| (seed.0, c))
            .find(|&(r, c)| self.blocks[r * bcells + c])
        else {
            return false;
        };
        let Some(shape) = self.still_area(seed, brows, bcells) else { return true };
        let rule = &self.rule;
        let scale_min_m = rule.elongated_min_m.max(rule.elongated_fraction_of_range * self.range_m);
        let large_m = rule.max_extent_m.min(rule.max_extent_fraction_of_range * self.range_m);
        shape.length_m > large_m || (shape.length_m >= scale_min_m && shape.length_m > rule.max_aspect * shape.width_m.max(self.block_m()))
    }

    fn block_m(&self) -> f64 {
        self.block_cells as f64 * self.range_m / self.cells as f64
    }

    /// The connected still blocks around `seed` (8-neighbours, through north) and their shape;
    /// `None` when the area is far larger than any vessel.
    fn still_area(&self, seed: (usize, usize), brows: usize, bcells: usize) -> Option<Shape> {
        let block_m = self.block_m();
        let max_cells_in_range = ((self.rule.max_extent_m + self.rule.pulse_fraction_of_range * self.range_m) / block_m) as usize;
        let mut seen = std::collections::HashSet::new();
        let mut todo = vec![seed];
        seen.insert(seed);
        let (mut min_cell, mut max_cell) = (seed.1, seed.1);
        let mut moments = Moments::default();
        let deg_per_brow = BRIDGE_ROWS as f64 * 360.0 / self.rows as f64;
        while let Some((r, c)) = todo.pop() {
            // past the largest vessel in range already, or simply huge: no need to look further
            if seen.len() > MAX_FILL_CELLS || max_cell - min_cell > max_cells_in_range {
                return None;
            }
            min_cell = min_cell.min(c);
            max_cell = max_cell.max(c);
            let range_m = (c as f64 + 0.5) * block_m;
            let bearing = ((r as f64 + 0.5) * deg_per_brow).to_radians();
            // each block weighs its area, which grows with range
            moments.add(range_m * bearing.sin(), range_m * bearing.cos(), range_m);
            for dr in [brows - 1, 0, 1] {
                for dc in [-1i64, 0, 1] {
                    let (nr, nc) = ((r + dr) % brows, c as i64 + dc);
                    if (dr, dc) == (0, 0) || nc < 0 || nc as usize >= bcells {
                        continue;
                    }
                    let n = (nr, nc as usize);
                    if self.blocks[n.0 * bcells + n.1] && seen.insert(n) {
                        todo.push(n);
                    }
                }
            }
        }
        let rule = &self.rule;
        Some(moments.shape(rule.beam_width_deg.to_radians(), rule.pulse_fraction_of_range * self.range_m))
    }
}

/// Length and width of an area, metres, less the beam's and the pulse's spread.
struct Shape {
    length_m: f64,
    width_m: f64,
}

/// Weighted first and second moments of points in the picture's plane.
#[derive(Default)]
struct Moments {
    w: f64,
    x: f64,
    y: f64,
    xx: f64,
    yy: f64,
    xy: f64,
}

impl Moments {
    fn add(&mut self, x: f64, y: f64, w: f64) {
        self.w += w;
        self.x += w * x;
        self.y += w * y;
        self.xx += w * x * x;
        self.yy += w * y * y;
        self.xy += w * x * y;
    }

    /// Along the line of sight to the centroid (u) and across it (v), the spreads less what a
    /// point echo spreads by (a uniform beam of `beam_rad` across, a pulse of `pulse_m` along),
    /// then the principal axes: a uniform bar of length L has variance L²/12 along it.
    fn shape(&self, beam_rad: f64, pulse_m: f64) -> Shape {
        let w = self.w.max(f64::MIN_POSITIVE);
        let (mx, my) = (self.x / w, self.y / w);
        let (cxx, cyy, cxy) = (self.xx / w - mx * mx, self.yy / w - my * my, self.xy / w - mx * my);
        let r = mx.hypot(my).max(1e-6);
        let (su, cu) = (mx / r, my / r);
        // rotate into (u along the line of sight, v across it)
        let var_u = cxx * su * su + 2.0 * cxy * su * cu + cyy * cu * cu;
        let var_v = cxx * cu * cu - 2.0 * cxy * su * cu + cyy * su * su;
        let cov_uv = (cyy - cxx) * su * cu + cxy * (su * su - cu * cu);
        let var_u = (var_u - pulse_m * pulse_m / 12.0).max(0.0);
        let var_v = (var_v - (beam_rad * r).powi(2) / 12.0).max(0.0);
        let (t, d) = (var_u + var_v, var_u * var_v - cov_uv * cov_uv);
        let disc = (t * t / 4.0 - d).max(0.0).sqrt();
        let (l1, l2) = ((t / 2.0 + disc).max(0.0), (t / 2.0 - disc).max(0.0));
        Shape {
            length_m: (12.0 * l1).sqrt(),
            width_m: (12.0 * l2).sqrt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::geo::EastNorth;
    use crate::core::sensors::{Spoke, UtcTime};

    /// A picture of 2048 × 512 cells over 2048 m (4 m cells): a coast (rows 0…300 beyond 1600 m),
    /// a pier (rows 1000…1004, 800…1100 m), a moored boat (rows 1500…1509, 600…620 m), and,
    /// in one sweep only, a ship.
    fn sweep(img: &mut PolarImage, map: &mut StationaryEchoes, k: i64, ship_row: Option<usize>) {
        for row in 0..2048u16 {
            let r = row as usize;
            let mut samples = vec![0u8; 512];
            if r <= 300 {
                samples[400..].fill(200);
            }
            if (1000..=1004).contains(&r) {
                samples[200..275].fill(200);
            }
            if (1500..=1509).contains(&r) {
                samples[150..155].fill(200);
            }
            if ship_row.is_some_and(|s| (s..s + 10).contains(&r)) {
                samples[300..305].fill(200);
            }
            let s = Spoke {
                time: UtcTime(k),
                spokes_per_rev: 2048,
                angle_rel_bow: row,
                heading_deg: Some(0.0),
                range_m: 2048.0,
                samples,
            };
            let at = img.write_spoke(&s, None).unwrap();
            map.update_rows(img, at, 1);
        }
    }

    fn plot(row: f64, range_m: f64, extent_m: f64) -> Plot {
        let mut p = Plot::measured(UtcTime(0), range_m, row * 360.0 / 2048.0, EastNorth::default());
        p.range_extent_m = extent_m;
        p
    }

    #[test]
    fn land_and_a_pier_are_land_like_a_moored_boat_and_a_passing_ship_are_not() {
        let mut img = PolarImage::new(2048, 512, 2048.0);
        let mut map = StationaryEchoes::default();
        sweep(&mut img, &mut map, 0, None);
        map.end_of_scan();
        // after one sweep nothing is still yet
        assert!(!map.is_land_like(&plot(150.0, 1700.0, 20.0)));
        sweep(&mut img, &mut map, 1, Some(700));
        sweep(&mut img, &mut map, 2, Some(720));
        map.end_of_scan();
        assert!(map.is_land_like(&plot(150.0, 1700.0, 20.0)), "the coast");
        assert!(map.is_land_like(&plot(1002.0, 950.0, 20.0)), "the pier: 300 m long, 8 m wide");
        assert!(!map.is_land_like(&plot(1504.5, 610.0, 20.0)), "the moored boat");
        assert!(!map.is_land_like(&plot(725.0, 1210.0, 20.0)), "the ship moved on");
        assert!(!map.is_land_like(&plot(1800.0, 1000.0, 20.0)), "open water");
    }

    #[test]
    fn a_flickering_echo_is_never_still_and_a_new_picture_starts_again() {
        let mut img = PolarImage::new(64, 64, 640.0);
        let mut map = StationaryEchoes::default();
        for k in 0..20 {
            let s = Spoke {
                time: UtcTime(k),
                spokes_per_rev: 64,
                angle_rel_bow: 5,
                heading_deg: Some(0.0),
                range_m: 640.0,
                samples: vec![if k % 2 == 0 { 200 } else { 0 }; 64],
            };
            let at = img.write_spoke(&s, None).unwrap();
            map.update_rows(&img, at, 1);
            assert!(!map.still(at, 10), "sweep {k}");
        }
        let mut s = Spoke {
            time: UtcTime(30),
            spokes_per_rev: 64,
            angle_rel_bow: 5,
            heading_deg: Some(0.0),
            range_m: 640.0,
            samples: vec![200; 64],
        };
        for _ in 0..3 {
            let at = img.write_spoke(&s, None).unwrap();
            map.update_rows(&img, at, 1);
        }
        assert!(map.still(5, 10));
        s.range_m = 1280.0;
        let at = img.write_spoke(&s, None).unwrap();
        map.update_rows(&img, at, 1);
        assert!(!map.still(5, 10), "a range change starts the count again");
    }
}
