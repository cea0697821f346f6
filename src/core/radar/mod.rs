//! The radar picture: spokes written into a north-up polar image.
//!
//! [`PolarImage`] holds one row per azimuth count (true bearing, north-up) and one column per
//! range cell, plus each row's last write time (for afterglow) and a write serial, so a display
//! can upload only the rows written since it last looked ([`PolarImage::rows_written_since`]).
//! A spoke is rotated from the bow to true north with the heading it carries (or the engine's
//! heading when it carries none) and resampled to the image's range cells.
//!
//! Plot extraction ([`plots`]) reads the spokes as they arrive; the tracker lives in `ata`.
//!
//! The radars' own formats are pure parsers, one module per brand ([`navico`], [`garmin`],
//! [`raymarine`]); [`brand`] says which of them a datagram belongs to and names the radar.
//! Each brand's spokes become the engine's [`Spoke`] through a `to_spoke(time)`; [`receive`]
//! decodes any brand's datagrams as they arrive and finds the radars a network announces.

pub mod brand;
#[cfg(test)]
pub(crate) mod captures;
pub mod controls;
pub mod garmin;
pub mod navico;
pub mod plots;
pub mod raymarine;
pub mod receive;
pub mod stationary;
pub mod trails;
pub mod yaw;

use crate::core::sensors::{Spoke, UtcTime};

/// Default image size: Navico and the simulator send 2048 spokes of up to 1024 cells.
/// (Garmin xHD sends 1440 a revolution, a Quantum 250, an RD 2048; see the brands' modules.)
pub const SPOKES_PER_REV: usize = 2048;
pub const RANGE_CELLS: usize = 1024;

/// North-up polar radar image.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarImage {
    pub spokes: usize,
    pub cells: usize,
    /// Range of the last cell's far edge, metres.
    pub range_m: f64,
    /// `spokes × cells` echo strengths, row = true azimuth count.
    pub data: Vec<u8>,
    /// Time each row was last written.
    pub row_time: Vec<UtcTime>,
    /// Serial of each row's last write (0 = never).
    pub row_serial: Vec<u64>,
    /// Serial of the latest write.
    pub serial: u64,
    /// True azimuth count of the latest spoke (the sweep line).
    pub sweep_row: usize,
    /// Rows are bearings relative to the bow (no heading known), not true bearings.
    pub head_up: bool,
    /// The rows the last spoke was written into: first row and how many.
    pub last_write: (usize, usize),
}

impl PolarImage {
    pub fn new(spokes: usize, cells: usize, range_m: f64) -> Self {
        Self {
            spokes,
            cells,
            range_m,
            data: vec![0; spokes * cells],
            row_time: vec![UtcTime(i64::MIN); spokes],
            row_serial: vec![0; spokes],
            serial: 0,
            sweep_row: 0,
            head_up: false,
            last_write: (0, 0),
        }
    }

    /// Clears the picture (after a range change, as a real radar does).
    pub fn clear(&mut self, range_m: f64) {
        self.range_m = range_m;
        self.data.fill(0);
        self.row_time.fill(UtcTime(i64::MIN));
        self.serial += 1;
        self.row_serial.fill(self.serial);
    }

    /// Writes a spoke; `fallback_heading_deg` is used when the spoke has no heading. With no
    /// heading at all the spoke is written at its bearing relative to the bow: the image is then
    /// head up ([`Self::head_up`]), and it is cleared whenever it turns from one to the other.
    /// Returns the row written.
    pub fn write_spoke(&mut self, spoke: &Spoke, fallback_heading_deg: Option<f64>) -> Option<usize> {
        if spoke.samples.is_empty() || spoke.spokes_per_rev == 0 || spoke.range_m.is_nan() || spoke.range_m <= 0.0 {
            return None;
        }
        let heading = spoke.heading_deg.map(f64::from).filter(|h| h.is_finite()).or(fallback_heading_deg);
        if (spoke.range_m as f64 - self.range_m).abs() > 0.5 || heading.is_none() != self.head_up {
            self.clear(spoke.range_m as f64);
            self.head_up = heading.is_none();
        }
        let heading = heading.unwrap_or(0.0);
        let rel = spoke.angle_rel_bow as f64 / spoke.spokes_per_rev as f64;
        let true_frac = (rel + heading / 360.0).rem_euclid(1.0);
        let row = ((true_frac * self.spokes as f64).round() as usize) % self.spokes;
        // A spoke covers the rows up to the next spoke's when the radar sends fewer spokes than
        // the image has (Garmin 1440, Raymarine Quantum 250), so no row is left empty.
        let per_row = self.spokes as f64 / spoke.spokes_per_rev as f64;
        let at = |a: f64| ((a * per_row) + heading / 360.0 * self.spokes as f64).round() as i64;
        let a = spoke.angle_rel_bow as f64;
        let rows_per_spoke = (at(a + 1.0) - at(a)).max(1) as usize;
        let n = spoke.samples.len();
        for k in 0..rows_per_spoke {
            let r = (row + k) % self.spokes;
            let dst = &mut self.data[r * self.cells..(r + 1) * self.cells];
            if n == self.cells {
                dst.copy_from_slice(&spoke.samples);
            } else {
                for (i, d) in dst.iter_mut().enumerate() {
                    *d = spoke.samples[(i * n / self.cells).min(n - 1)];
                }
            }
            self.serial += 1;
            self.row_serial[r] = self.serial;
            self.row_time[r] = spoke.time;
        }
        self.sweep_row = row;
        self.last_write = (row, rows_per_spoke);
        Some(row)
    }

    /// Rows written after `serial`, as contiguous `(first_row, count)` runs.
    pub fn rows_written_since(&self, serial: u64) -> Vec<(usize, usize)> {
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for (r, &s) in self.row_serial.iter().enumerate() {
            if s > serial {
                match runs.last_mut() {
                    Some((start, count)) if *start + *count == r => *count += 1,
                    _ => runs.push((r, 1)),
                }
            }
        }
        runs
    }

    pub fn row(&self, r: usize) -> &[u8] {
        &self.data[r * self.cells..(r + 1) * self.cells]
    }

    /// Echo strength at a true bearing and range, nearest cell; 0 outside the image.
    pub fn sample(&self, bearing_deg: f64, range_m: f64) -> u8 {
        if range_m < 0.0 || range_m >= self.range_m {
            return 0;
        }
        let row = ((bearing_deg.rem_euclid(360.0) / 360.0 * self.spokes as f64).round() as usize) % self.spokes;
        let cell = ((range_m / self.range_m * self.cells as f64) as usize).min(self.cells - 1);
        self.data[row * self.cells + cell]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spoke(angle: u16, heading: Option<f32>, fill: u8) -> Spoke {
        Spoke {
            time: UtcTime(1),
            spokes_per_rev: 2048,
            angle_rel_bow: angle,
            heading_deg: heading,
            range_m: 1000.0,
            samples: vec![fill; 512],
        }
    }

    #[test]
    fn spokes_are_rotated_to_north_and_resampled() {
        let mut img = PolarImage::new(2048, 1024, 1000.0);
        // bow + 90° relative on heading 90° = true 180°
        let row = img.write_spoke(&spoke(512, Some(90.0), 7), None).unwrap();
        assert_eq!(row, 1024);
        assert_eq!(img.row(1024), &[7u8; 1024][..]);
        assert_eq!(img.sample(180.0, 999.0), 7);
        assert_eq!(img.sample(0.0, 500.0), 0);
        // no heading on the spoke: the engine's heading is used
        assert_eq!(img.write_spoke(&spoke(0, None, 3), Some(45.0)), Some(256));
        assert_eq!(img.rows_written_since(0), vec![(256, 1), (1024, 1)]);
        let s = img.serial;
        assert!(img.rows_written_since(s).is_empty());
        assert!(!img.head_up);
        // none at all: head up, at the bearing relative to the bow, on a cleared picture
        assert_eq!(img.write_spoke(&spoke(512, None, 5), None), Some(512));
        assert!(img.head_up);
        assert_eq!((img.sample(90.0, 500.0), img.sample(180.0, 999.0)), (5, 0));
        // and back to north up, cleared again, when a heading comes
        img.write_spoke(&spoke(0, Some(10.0), 2), None);
        assert!(!img.head_up && img.sample(90.0, 500.0) == 0);
    }

    #[test]
    fn a_radar_with_fewer_spokes_leaves_no_row_empty() {
        for spokes_per_rev in [250u16, 720, 1440, 2048] {
            let mut img = PolarImage::new(2048, 64, 1000.0);
            for angle in 0..spokes_per_rev {
                let mut s = spoke(angle, Some(33.3), 9);
                s.spokes_per_rev = spokes_per_rev;
                s.samples = vec![9; 64];
                img.write_spoke(&s, None);
            }
            let empty = (0..2048).filter(|&r| img.row(r)[0] == 0).count();
            assert_eq!(empty, 0, "{spokes_per_rev} spokes a revolution left {empty} rows empty");
        }
    }

    #[test]
    fn range_change_clears_the_picture() {
        let mut img = PolarImage::new(2048, 1024, 1000.0);
        img.write_spoke(&spoke(0, Some(0.0), 9), None);
        let mut s = spoke(10, Some(0.0), 1);
        s.range_m = 2000.0;
        img.write_spoke(&s, None);
        assert_eq!(img.range_m, 2000.0);
        assert_eq!(img.row(0)[0], 0);
    }
}
