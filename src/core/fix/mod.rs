//! The radar fix (seed 000 Ph2): when GNSS cannot be trusted, find the ship's position by
//! matching the current radar picture against geo-referenced radar pictures of earlier voyages.
//!
//! - [`image`]: bit-packed north-up binary images;
//! - [`matching`]: the Jaccard index (eq. 3), the paper's ordered search and an exhaustive
//!   coarse-to-fine search with a small heading-error search;
//! - [`capture_frame`]: the current radar picture (the engine's north-up polar image) as a
//!   binary image around the antenna (Ph2-A).

pub mod image;
pub mod matching;

/// How the image window is cut from the current picture (Ph2-C ①).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WindowConfig {
    /// Distance to the third range ring: the window is the square inscribed in that ring.
    pub ring3_m: f64,
    /// Echoes closer than this to own ship are sea clutter and own-ship returns: left out.
    pub clutter_radius_m: f64,
    /// A window holding fewer echo pixels than this fraction is doubled (up to the square
    /// inscribed in the radar's range): open water near the ship has nothing to match.
    pub min_fill: f64,
}

impl Default for WindowConfig {
    fn default() -> Self {
        Self {
            ring3_m: 1.5 * crate::core::geo::NM_M,
            clutter_radius_m: 1000.0,
            min_fill: 0.004,
        }
    }
}

/// The image window from a north-up picture centred on own ship: the square inscribed in the
/// third range ring, grown while it is too empty, with the clutter disc cleared.
pub fn image_window(frame: &BinaryImage, metres_per_px: f64, range_m: f64, cfg: &WindowConfig) -> BinaryImage {
    let max_side = ((range_m * std::f64::consts::SQRT_2 / metres_per_px) as usize)
        .min(frame.width)
        .min(frame.height)
        & !1;
    let mut half_diag_m = cfg.ring3_m;
    loop {
        let side = ((half_diag_m * std::f64::consts::SQRT_2 / metres_per_px) as usize).min(max_side) & !1;
        let (x0, y0) = (frame.width as isize / 2 - side as isize / 2, frame.height as isize / 2 - side as isize / 2);
        let mut w = frame.crop(x0, y0, side, side);
        let r_px = cfg.clutter_radius_m / metres_per_px;
        let c = side as f64 / 2.0;
        let reach = (r_px.ceil() as usize).min(side / 2);
        for y in (side / 2 - reach)..(side / 2 + reach).min(side) {
            for x in (side / 2 - reach)..(side / 2 + reach).min(side) {
                if (x as f64 + 0.5 - c).hypot(y as f64 + 0.5 - c) < r_px {
                    w.set(x, y, false);
                }
            }
        }
        let fill = w.count_ones() as f64 / (side * side).max(1) as f64;
        if fill >= cfg.min_fill || side >= max_side {
            return w;
        }
        half_diag_m *= 2.0;
    }
}

use crate::core::radar::PolarImage;
use image::BinaryImage;

/// The radar picture as a north-up binary image of `side_px`² pixels at `metres_per_px`,
/// centred on the antenna: a pixel is an echo where the polar image's sample at its range and
/// bearing reaches `threshold` (out of 255). Pixels beyond the radar's range are empty.
pub fn capture_frame(radar: &PolarImage, metres_per_px: f64, side_px: usize, threshold: u8) -> BinaryImage {
    let mut out = BinaryImage::new(side_px, side_px);
    let c = side_px as f64 / 2.0;
    for y in 0..side_px {
        let north = (c - (y as f64 + 0.5)) * metres_per_px;
        for x in 0..side_px {
            let east = (x as f64 + 0.5 - c) * metres_per_px;
            let r = east.hypot(north);
            if r >= radar.range_m {
                continue;
            }
            let b = east.atan2(north).to_degrees().rem_euclid(360.0);
            if radar.sample(b, r) >= threshold {
                out.set(x, y, true);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_picture_gives_the_largest_window_and_stops() {
        // an odd largest side once made the growth loop run for ever
        let frame = BinaryImage::new(1101, 1101);
        for range_m in [5556.0, 5000.0, 4999.0] {
            let w = image_window(&frame, 10.0, range_m, &WindowConfig::default());
            assert_eq!(w.width, ((range_m * std::f64::consts::SQRT_2 / 10.0) as usize) & !1);
        }
    }
}
