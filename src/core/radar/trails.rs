//! Echo trails: where echoes have been over the last minutes, drawn as a fading afterglow
//! behind them (MSC.192(79) §5.30: trails of 30 s to 12 min and continuous, true or relative,
//! kept when the orientation or the range scale changes).
//!
//! [`EchoTrails`] is a square grid in the display's frame (metres, north up) holding, per cell,
//! the last second an echo above the threshold was seen there. It is fed with the polar image's
//! rows as they are written. *True* trails are fixed on the ground: the grid stays where it is
//! and own ship moves over it (it is re-centred by whole cells when own ship nears its edge), so a
//! still echo leaves no trail and a ship's trail is its track. *Relative* trails are fixed to
//! own ship: the antenna stays at the centre, so land drawn while own ship moves leaves a trail
//! too, as on a radar in relative motion. The grid has a row serial as the polar image has, so a
//! display uploads only what changed.

use super::PolarImage;
use crate::core::geo::EastNorth;
use crate::core::time::UtcTime;

/// Trails fixed on the ground (true) or to own ship (relative).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrailReference {
    #[default]
    True,
    Relative,
}

/// The grid's side in cells.
pub const TRAIL_CELLS: usize = 1024;
/// A cell holds whole seconds in 16 bits: after this long the epoch moves on by
/// [`REBASE_BY_S`], and trails older than that are dropped (a continuous trail keeps 8 hours).
const REBASE_AFTER_S: f64 = 60_000.0;
const REBASE_BY_S: u16 = 30_000;
/// True trails re-centre when own ship is this fraction of the range from the grid's centre.
const RECENTRE_FRACTION: f64 = 1.0 / 16.0;

#[derive(Debug, Clone, PartialEq)]
pub struct EchoTrails {
    pub reference: TrailReference,
    /// Side of the grid, cells; the grid is the radar's circle (twice the range across). True
    /// trails re-centre on own ship every sixteenth of the range, so they reach 15/16 of the
    /// range ahead.
    pub cells: usize,
    pub cell_m: f64,
    /// The frame point at the grid's centre.
    pub centre: EastNorth,
    /// Per cell (row-major, row 0 north): 1 + the last second since `epoch` an echo was there;
    /// 0 never.
    pub seen: Vec<u16>,
    pub epoch: Option<UtcTime>,
    pub row_serial: Vec<u64>,
    pub serial: u64,
    /// The polar image's serial read up to.
    image_serial: u64,
}

impl EchoTrails {
    pub fn new(reference: TrailReference, range_m: f64) -> EchoTrails {
        EchoTrails {
            reference,
            cells: TRAIL_CELLS,
            cell_m: 2.0 * range_m / TRAIL_CELLS as f64,
            centre: EastNorth::default(),
            seen: vec![0; TRAIL_CELLS * TRAIL_CELLS],
            epoch: None,
            row_serial: vec![1; TRAIL_CELLS],
            serial: 1,
            image_serial: 0,
        }
    }

    /// Moves the epoch on by `by` seconds, dropping what is older.
    fn rebase(&mut self, by: u16) {
        for v in &mut self.seen {
            *v = if *v > by { *v - by } else { 0 };
        }
        self.epoch = self.epoch.map(|e| e.plus_seconds(by as f64));
        self.touch_all();
    }

    /// A new grid for `reference` and `range_m`, in place: its serial goes on from this one's, so
    /// a display that uploaded this grid uploads all of the new one.
    pub fn restart(&mut self, reference: TrailReference, range_m: f64) {
        let serial = self.serial;
        *self = EchoTrails::new(reference, range_m);
        self.serial = serial + 1;
        self.row_serial.fill(self.serial);
    }

    /// Forgets every trail (the navigator's "clear trails").
    pub fn clear(&mut self) {
        self.seen.fill(0);
        self.touch_all();
    }

    fn touch_all(&mut self) {
        self.serial += 1;
        self.row_serial.fill(self.serial);
    }

    /// Seconds since the trails' epoch at `t`.
    pub fn seconds(&self, t: UtcTime) -> f64 {
        self.epoch.map_or(0.0, |e| t.seconds_since(e))
    }

    /// The cell holding frame point `p`, if inside the grid.
    pub fn cell_of(&self, p: EastNorth) -> Option<(usize, usize)> {
        let half = self.cells as f64 / 2.0;
        let x = ((p.east_m - self.centre.east_m) / self.cell_m + half).floor();
        let y = (half - (p.north_m - self.centre.north_m) / self.cell_m).floor();
        let n = self.cells as f64;
        (x >= 0.0 && y >= 0.0 && x < n && y < n).then_some((x as usize, y as usize))
    }

    /// How long ago, seconds, an echo was last seen at `p` (at `now`), if ever.
    pub fn age_s(&self, p: EastNorth, now: UtcTime) -> Option<f64> {
        let (x, y) = self.cell_of(p)?;
        let v = self.seen[y * self.cells + x];
        (v > 0).then(|| self.seconds(now) - (v - 1) as f64)
    }

    /// Takes the rows `image` wrote since the last call, with own ship's antenna at `antenna`
    /// in the frame, echoes from `thresholds` (per range cell) up. A new range keeps the trails (re-sampled to
    /// the new cell size); true trails re-centre on own ship when it nears the grid's edge.
    pub fn follow(&mut self, image: &PolarImage, antenna: EastNorth, thresholds: &[u8]) {
        let (Some(&last), true) = (image.row_time.iter().filter(|t| t.0 != i64::MIN).max(), image.serial > 0) else {
            return;
        };
        let mut epoch = *self.epoch.get_or_insert(last);
        if last.seconds_since(epoch) > REBASE_AFTER_S {
            self.rebase(REBASE_BY_S);
            epoch = self.epoch.unwrap_or(last);
        }
        let want_cell_m = 2.0 * image.range_m / self.cells as f64;
        if (want_cell_m - self.cell_m).abs() > 1e-6 * want_cell_m {
            self.resample(want_cell_m);
        }
        match self.reference {
            // what the grid holds is relative to own ship: it moves along unchanged
            TrailReference::Relative => self.centre = antenna,
            TrailReference::True => {
                // the grid is the radar's circle: re-centred well before own ship's move leaves the
                // range ahead of it outside
                if (antenna - self.centre).norm_m() > RECENTRE_FRACTION * 0.5 * self.cells as f64 * self.cell_m || self.image_serial == 0 {
                    self.shift_to(antenna);
                }
            }
        }
        let since = if self.image_serial > image.serial { 0 } else { self.image_serial };
        let serial = self.serial + 1;
        for (first, count) in image.rows_written_since(since) {
            for row in first..first + count {
                let t = image.row_time[row];
                if t.0 == i64::MIN {
                    continue;
                }
                let stamp = (t.seconds_since(epoch).max(0.0) as u32 + 1).min(u16::MAX as u32) as u16;
                self.write_row(image, row, antenna, thresholds, (stamp, serial));
            }
        }
        self.serial = serial;
        self.image_serial = image.serial;
    }

    /// One row of the polar image into the grid, stamped `stamp`, its grid rows marked `serial`.
    fn write_row(&mut self, image: &PolarImage, row: usize, antenna: EastNorth, thresholds: &[u8], (stamp, serial): (u16, u64)) {
        let bearing = row as f64 / image.spokes as f64 * std::f64::consts::TAU;
        let (s, c) = bearing.sin_cos();
        let cell_len = image.range_m / image.cells as f64;
        let data = &image.data[row * image.cells..(row + 1) * image.cells];
        for (i, &v) in data.iter().enumerate() {
            if v < thresholds.get(i).copied().unwrap_or(u8::MAX) {
                continue;
            }
            let r = (i as f64 + 0.5) * cell_len;
            if let Some((x, y)) = self.cell_of(antenna + EastNorth::new(r * s, r * c)) {
                self.seen[y * self.cells + x] = stamp;
                self.row_serial[y] = serial;
            }
        }
    }

    /// Moves the grid's centre to the whole cell nearest `to`, keeping what it holds in place.
    fn shift_to(&mut self, to: EastNorth) {
        let dx = ((to.east_m - self.centre.east_m) / self.cell_m).round() as i64;
        let dy = ((to.north_m - self.centre.north_m) / self.cell_m).round() as i64;
        if dx == 0 && dy == 0 {
            return;
        }
        let n = self.cells as i64;
        let mut moved = vec![0u16; self.seen.len()];
        if dx.abs() < n && dy.abs() < n {
            for y in 0..n {
                // row y of the new grid is row y − dy of the old (north is row 0)
                let oy = y - dy;
                if !(0..n).contains(&oy) {
                    continue;
                }
                for x in 0..n {
                    let ox = x + dx;
                    if (0..n).contains(&ox) {
                        moved[(y * n + x) as usize] = self.seen[(oy * n + ox) as usize];
                    }
                }
            }
        }
        self.seen = moved;
        self.centre = self.centre + EastNorth::new(dx as f64 * self.cell_m, dy as f64 * self.cell_m);
        self.touch_all();
    }

    /// A new cell size (the range changed): every trail kept where it was on the ground. Each
    /// new cell takes the newest of the old cells it covers, or the old cell under its centre
    /// when the new cells are smaller.
    fn resample(&mut self, cell_m: f64) {
        let old = std::mem::replace(&mut self.seen, vec![0; self.cells * self.cells]);
        let old_cell = std::mem::replace(&mut self.cell_m, cell_m);
        let n = self.cells;
        let half = n as f64 / 2.0;
        let old_at = |p: EastNorth| -> Option<u16> {
            let x = ((p.east_m - self.centre.east_m) / old_cell + half).floor();
            let y = (half - (p.north_m - self.centre.north_m) / old_cell).floor();
            (x >= 0.0 && y >= 0.0 && x < n as f64 && y < n as f64).then(|| old[y as usize * n + x as usize])
        };
        let centre_of = |k: usize, size: f64| self.centre + EastNorth::new(((k % n) as f64 + 0.5 - half) * size, (half - (k / n) as f64 - 0.5) * size);
        let mut seen = vec![0u16; n * n];
        if cell_m < old_cell {
            for (k, cell) in seen.iter_mut().enumerate() {
                *cell = old_at(centre_of(k, cell_m)).unwrap_or(0);
            }
        } else {
            for (k, &v) in old.iter().enumerate().filter(|(_, v)| **v > 0) {
                if let Some((nx, ny)) = self.cell_of(centre_of(k, old_cell)) {
                    let cell = &mut seen[ny * n + nx];
                    *cell = (*cell).max(v);
                }
            }
        }
        self.seen = seen;
        self.touch_all();
    }

    /// Rows of the grid changed after `serial`, as contiguous `(first_row, count)` runs.
    pub fn rows_changed_since(&self, serial: u64) -> Vec<(usize, usize)> {
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for (r, s) in self.row_serial.iter().enumerate() {
            if *s > serial {
                match runs.last_mut() {
                    Some((first, count)) if *first + *count == r => *count += 1,
                    _ => runs.push((r, 1)),
                }
            }
        }
        runs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::sensors::Spoke;

    fn spoke(t: UtcTime, angle: u16, echo_at_cell: usize) -> Spoke {
        let mut samples = vec![0u8; 1024];
        for s in &mut samples[echo_at_cell..echo_at_cell + 3] {
            *s = 200;
        }
        Spoke {
            time: t,
            spokes_per_rev: 2048,
            angle_rel_bow: angle,
            heading_deg: Some(0.0),
            range_m: 1852.0f32,
            samples,
        }
    }

    /// A target moving north: true trails keep where it was; the age grows with time; a range
    /// change keeps the trail on the ground; relative trails move with own ship.
    #[test]
    fn true_trails_stay_on_the_ground_and_survive_a_range_change() {
        let t0 = UtcTime::from_seconds(1_780_000_000.0);
        let mut img = PolarImage::new(2048, 1024, 1852.0);
        let mut trails = EchoTrails::new(TrailReference::True, 1852.0);
        let own = EastNorth::new(100.0, 100.0);
        // an echo dead ahead at cell 500 (≈ 905 m), seen at t0; then at cell 600 thirty s later
        img.write_spoke(&spoke(t0, 0, 500), None);
        trails.follow(&img, own, &[100; 1024]);
        img.write_spoke(&spoke(t0.plus_seconds(30.0), 0, 600), None);
        trails.follow(&img, own, &[100; 1024]);
        let now = t0.plus_seconds(40.0);
        let at = |cell: f64| own + EastNorth::new(0.5, (cell + 1.5) * 1852.0 / 1024.0);
        let old = trails.age_s(at(500.0), now).expect("the first echo's place");
        let new = trails.age_s(at(600.0), now).expect("the second's");
        assert!((old - 40.0).abs() <= 1.0 && (new - 10.0).abs() <= 1.0, "{old} {new}");
        assert!(trails.age_s(own + EastNorth::new(300.0, 300.0), now).is_none());
        // own ship moves 500 m east (the grid re-centres): the true trail stays on the ground
        let moved = own + EastNorth::new(500.0, 0.0);
        trails.follow(&img, moved, &[100; 1024]);
        assert!(trails.age_s(at(500.0), now).is_some(), "true trail kept on the ground");
        // a 3 NM range: kept where it was, at the coarser cell size
        let mut wide = PolarImage::new(2048, 1024, 3.0 * 1852.0);
        wide.serial = img.serial + 1;
        wide.row_time[0] = now;
        trails.follow(&wide, moved, &[100; 1024]);
        assert!((trails.cell_m - 6.0 * 1852.0 / 1024.0).abs() < 1e-9);
        assert!(trails.age_s(at(500.0), now).is_some(), "kept across the range change");
        // back to 1 NM: the finer cells all take the trail, none left out between them
        let mut narrow = PolarImage::new(2048, 1024, 1852.0);
        narrow.serial = wide.serial + 1;
        narrow.row_time[0] = now;
        let coarse_cells = trails.seen.iter().filter(|v| **v > 0).count();
        trails.follow(&narrow, moved, &[100; 1024]);
        let fine_cells = trails.seen.iter().filter(|v| **v > 0).count();
        assert!(fine_cells >= 8 * coarse_cells, "{coarse_cells} coarse cells became {fine_cells} fine ones");
        assert!(trails.age_s(at(500.0), now).is_some());
        // relative: the grid moves with own ship, so the trail moves with it
        let mut rel = EchoTrails::new(TrailReference::Relative, 1852.0);
        let mut img2 = PolarImage::new(2048, 1024, 1852.0);
        img2.write_spoke(&spoke(t0, 0, 500), None);
        rel.follow(&img2, own, &[100; 1024]);
        rel.follow(&img2, moved, &[100; 1024]);
        assert!(rel.age_s(at(500.0) + EastNorth::new(500.0, 0.0), now).is_some(), "relative trail carried along");
        assert!(rel.age_s(at(500.0), now).is_none());
        rel.clear();
        assert!(rel.age_s(at(500.0) + EastNorth::new(500.0, 0.0), now).is_none());
    }
}
