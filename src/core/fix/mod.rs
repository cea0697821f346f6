//! The radar fix (seed 000 Ph2): when GNSS cannot be trusted, find the ship's position by
//! matching the current radar picture against geo-referenced radar pictures of earlier voyages.
//!
//! - [`image`]: bit-packed north-up binary images;
//! - [`matching`]: the Jaccard index (eq. 3), the paper's ordered search and an exhaustive
//!   coarse-to-fine search with a small heading-error search;
//! - [`capture_frame`]: the current radar picture (the engine's north-up polar image) as a
//!   binary image around the antenna (Ph2-A);
//! - [`FrameRecorder`]: geo-referenced frames taken while GNSS is trusted (the library, Ph2-B);
//! - [`RadarLibrary`] and [`select_reference`]: the earlier voyages' frames in memory and the
//!   one to match against;
//! - [`session`]: the radar fix as the navigator runs it (start, propose, next, confirm).
//!
//! Nothing here reads a database or knows the engine: the store loads a [`RadarLibrary`], and
//! the caller hands [`FrameRecorder`] the picture.

pub mod image;
pub mod matching;
pub mod session;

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

/// Scale, size and echo threshold of the library's frames and of the pictures matched
/// against them.
pub const FRAME_METRES_PER_PX: f64 = 10.0;
/// 1100 px at 10 m/px: the whole 3 NM picture.
pub const FRAME_SIDE_PX: usize = 1100;
/// Echo level (of 255) that counts as an echo in a frame: land and ships, not most clutter.
pub const FRAME_THRESHOLD: u8 = 140;

/// Takes geo-referenced radar frames while GNSS is trusted (seed 000 Ph2-B's library): from
/// `first_at`, every `every_s` seconds it captures the picture, again one sweep later, and
/// keeps the echoes present in both (land, not sea clutter).
#[derive(Debug, Clone)]
pub struct FrameRecorder {
    pub every_s: f64,
    pub sweep_s: f64,
    next: crate::core::sensors::UtcTime,
    first: Option<(crate::core::sensors::UtcTime, BinaryImage)>,
}

/// A geo-referenced frame ready to store.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub time: crate::core::sensors::UtcTime,
    /// Own ship's trusted position: the frame's centre.
    pub centre: crate::core::geo::LatLon,
    pub cog_deg: f64,
    pub image: BinaryImage,
}

/// Own ship when a frame may be taken: GNSS trusted, with its position and course.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrustedShip {
    pub position: crate::core::geo::LatLon,
    pub cog_deg: f64,
}

impl FrameRecorder {
    pub fn new(first_at: crate::core::sensors::UtcTime, every_s: f64, sweep_s: f64) -> Self {
        FrameRecorder {
            // a zero period would never let the schedule move on
            every_s: every_s.max(1.0),
            sweep_s,
            next: first_at,
            first: None,
        }
    }

    /// Whether the radar must run at `at`: from a full sweep (and a margin) before the next
    /// frame until its second picture — a simulator can leave the video off otherwise.
    pub fn radar_wanted(&self, at: crate::core::sensors::UtcTime) -> bool {
        self.first.is_some() || at >= self.next.plus_seconds(-(self.sweep_s + 0.5))
    }

    /// Looks at the picture at `now`: `ship` is own ship when GNSS is trusted and the radar has
    /// sent spokes (else `None`, and a half-taken frame is dropped). Returns a frame when one
    /// is complete.
    pub fn observe(&mut self, now: crate::core::sensors::UtcTime, ship: Option<TrustedShip>, radar: &PolarImage) -> Option<Frame> {
        let Some(ship) = ship else {
            self.first = None;
            return None;
        };
        let capture = || capture_frame(radar, FRAME_METRES_PER_PX, FRAME_SIDE_PX, FRAME_THRESHOLD);
        if let Some((t0, first)) = &self.first {
            if now.seconds_since(*t0) >= self.sweep_s {
                let image = first.and(&capture());
                self.first = None;
                return Some(Frame {
                    time: now,
                    centre: ship.position,
                    cog_deg: ship.cog_deg,
                    image,
                });
            }
            return None;
        }
        if now >= self.next {
            while self.next <= now {
                self.next = self.next.plus_seconds(self.every_s);
            }
            self.first = Some((now, capture()));
        }
        None
    }
}

/// One frame of the library: where and when it was taken, and its image.
#[derive(Debug, Clone, PartialEq)]
pub struct LibraryFrame {
    pub meta: FrameMeta,
    pub image: std::sync::Arc<BinaryImage>,
}

impl AsRef<FrameMeta> for LibraryFrame {
    fn as_ref(&self) -> &FrameMeta {
        &self.meta
    }
}

impl AsRef<FrameMeta> for FrameMeta {
    fn as_ref(&self) -> &FrameMeta {
        self
    }
}

/// The geo-referenced radar library in memory.
#[derive(Debug, Clone, Default)]
pub struct RadarLibrary {
    pub frames: Vec<LibraryFrame>,
}

impl RadarLibrary {
    /// Scale of the frames (all frames are recorded alike).
    pub fn metres_per_px(&self) -> f64 {
        self.frames.first().map_or(FRAME_METRES_PER_PX, |f| f.meta.metres_per_px)
    }

    /// Side of the frames, pixels.
    pub fn side_px(&self) -> usize {
        self.frames.first().map_or(FRAME_SIDE_PX, |f| f.image.width)
    }

    /// The frame to match against near `estimate` on `cog_deg` ([`select_reference`]).
    pub fn select(&self, estimate: crate::core::geo::LatLon, cog_deg: f64, tolerance_m: f64, max_distance_m: f64) -> Option<&LibraryFrame> {
        select_reference(&self.frames, estimate, cog_deg, tolerance_m, max_distance_m)
    }
}

/// Where the radar fix finds the frame to match against: the ship's own library in memory
/// ([`RadarLibrary`]), a fleet's library on a server (`lookout::fleet`), or both in turn
/// ([`FrameSources`]).
pub trait FrameSource: std::fmt::Debug + Send + Sync {
    /// Scale of the frames, metres per pixel.
    fn metres_per_px(&self) -> f64;
    /// Side of the frames, pixels.
    fn side_px(&self) -> usize;
    /// The frame [`select_reference`] picks near `estimate` on `cog_deg`; an error when the
    /// library cannot be read (a server gone away).
    fn select_frame(&self, estimate: crate::core::geo::LatLon, cog_deg: f64, tolerance_m: f64, max_distance_m: f64) -> Result<Option<LibraryFrame>, String>;
}

impl FrameSource for RadarLibrary {
    fn metres_per_px(&self) -> f64 {
        RadarLibrary::metres_per_px(self)
    }

    fn side_px(&self) -> usize {
        RadarLibrary::side_px(self)
    }

    fn select_frame(&self, estimate: crate::core::geo::LatLon, cog_deg: f64, tolerance_m: f64, max_distance_m: f64) -> Result<Option<LibraryFrame>, String> {
        Ok(self.select(estimate, cog_deg, tolerance_m, max_distance_m).cloned())
    }
}

/// Libraries asked in turn (the ship's own first): the first that has a frame near the
/// estimate gives it. All are recorded alike, so the first one's scale is theirs.
#[derive(Debug, Clone)]
pub struct FrameSources(pub Vec<std::sync::Arc<dyn FrameSource>>);

impl FrameSource for FrameSources {
    fn metres_per_px(&self) -> f64 {
        self.0.first().map_or(FRAME_METRES_PER_PX, |s| s.metres_per_px())
    }

    fn side_px(&self) -> usize {
        self.0.first().map_or(FRAME_SIDE_PX, |s| s.side_px())
    }

    fn select_frame(&self, estimate: crate::core::geo::LatLon, cog_deg: f64, tolerance_m: f64, max_distance_m: f64) -> Result<Option<LibraryFrame>, String> {
        let mut failed = None;
        for s in &self.0 {
            match s.select_frame(estimate, cog_deg, tolerance_m, max_distance_m) {
                Ok(Some(f)) => return Ok(Some(f)),
                Ok(None) => {}
                Err(e) => failed = Some(e),
            }
        }
        failed.map_or(Ok(None), Err)
    }
}

/// A geo-referenced radar frame of the library, without its image (Ph2-B).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrameMeta {
    /// Row id in the voyage database.
    pub id: i64,
    pub voyage_id: i64,
    pub time: crate::core::sensors::UtcTime,
    /// Own ship's (trusted GNSS) position when the frame was taken: the frame's centre.
    pub centre: crate::core::geo::LatLon,
    pub cog_deg: f64,
    pub metres_per_px: f64,
}

/// Seed 000 Ph2-B ②: of the frames whose centre is near the estimated position, the one whose
/// COG is closest to the current COG (the same island looks different from another side).
/// "Near" is within `tolerance_m` of the nearest frame; none farther than `max_distance_m`.
pub fn select_reference<F: AsRef<FrameMeta>>(
    frames: &[F],
    estimate: crate::core::geo::LatLon,
    cog_deg: f64,
    tolerance_m: f64,
    max_distance_m: f64,
) -> Option<&F> {
    let d = |f: &F| crate::core::geo::haversine_m(f.as_ref().centre, estimate);
    let nearest = frames.iter().map(d).fold(f64::INFINITY, f64::min);
    if nearest > max_distance_m {
        return None;
    }
    frames.iter().filter(|f| d(f) <= nearest + tolerance_m).min_by(|a, b| {
        let da = crate::core::geo::wrap_180(a.as_ref().cog_deg - cog_deg).abs();
        let db = crate::core::geo::wrap_180(b.as_ref().cog_deg - cog_deg).abs();
        da.total_cmp(&db).then(d(a).total_cmp(&d(b)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A library that cannot be read.
    #[derive(Debug)]
    struct Gone;

    impl FrameSource for Gone {
        fn metres_per_px(&self) -> f64 {
            FRAME_METRES_PER_PX
        }
        fn side_px(&self) -> usize {
            FRAME_SIDE_PX
        }
        fn select_frame(&self, _: crate::core::geo::LatLon, _: f64, _: f64, _: f64) -> Result<Option<LibraryFrame>, String> {
            Err("gone".into())
        }
    }

    #[test]
    fn the_own_frames_are_asked_first_and_a_library_gone_is_said_only_when_none_has_a_frame() {
        use crate::core::geo::LatLon;
        let here = LatLon::new(37.3, 126.4);
        let frame = |id: i64, centre: LatLon| LibraryFrame {
            meta: FrameMeta {
                id,
                voyage_id: 1,
                time: crate::core::sensors::UtcTime(0),
                centre,
                cog_deg: 0.0,
                metres_per_px: 10.0,
            },
            image: std::sync::Arc::new(image::BinaryImage::new(8, 8)),
        };
        let own: std::sync::Arc<dyn FrameSource> = std::sync::Arc::new(RadarLibrary { frames: vec![frame(7, here)] });
        let far: std::sync::Arc<dyn FrameSource> = std::sync::Arc::new(RadarLibrary {
            frames: vec![frame(9, LatLon::new(38.0, 126.4))],
        });
        let both = FrameSources(vec![own.clone(), std::sync::Arc::new(Gone)]);
        assert_eq!(both.select_frame(here, 0.0, 300.0, 3000.0).unwrap().unwrap().meta.id, 7);
        // the own library has nothing near: the other is asked, and it cannot be read
        let neither = FrameSources(vec![far, std::sync::Arc::new(Gone)]);
        assert_eq!(neither.select_frame(here, 0.0, 300.0, 3000.0), Err("gone".into()));
        assert_eq!(FrameSources(vec![own]).select_frame(LatLon::new(10.0, 10.0), 0.0, 300.0, 3000.0), Ok(None));
    }

    #[test]
    fn reference_is_the_nearest_frame_with_the_closest_course() {
        use crate::core::geo::{EastNorth, LatLon, LocalPlane};
        let plane = LocalPlane::new(LatLon::new(37.3, 126.4));
        let f = |id: i64, e: f64, n: f64, cog: f64| FrameMeta {
            id,
            voyage_id: 1,
            time: crate::core::sensors::UtcTime(0),
            centre: plane.to_latlon(EastNorth::new(e, n)),
            cog_deg: cog,
            metres_per_px: 10.0,
        };
        let frames = vec![
            f(1, 0.0, 0.0, 30.0),
            f(2, 100.0, 0.0, 210.0),
            f(3, 2000.0, 0.0, 212.0),
            f(4, 50.0, 120.0, 205.0),
        ];
        let at = plane.to_latlon(EastNorth::new(20.0, 10.0));
        // frames 1, 2 and 4 are near; of them 2 sails the current course
        assert_eq!(select_reference(&frames, at, 211.0, 300.0, 5000.0).unwrap().id, 2);
        assert_eq!(select_reference(&frames, at, 31.0, 300.0, 5000.0).unwrap().id, 1);
        assert!(select_reference(&frames, plane.to_latlon(EastNorth::new(30_000.0, 0.0)), 0.0, 300.0, 5000.0).is_none());
        assert!(select_reference::<FrameMeta>(&[], at, 0.0, 300.0, 5000.0).is_none());
    }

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
