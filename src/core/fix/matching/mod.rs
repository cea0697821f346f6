//! Matching the current radar image against a reference one (seed 000 Ph2-C).
//!
//! The score is the Jaccard index of eq. 3, S / (A + B − S): A the echo pixels of the
//! reference under the window, B those of the window, S those of both. The window (the current
//! image) is laid on the reference with its centre `(dx, dy)` pixels from the reference's
//! centre (x east, y south, as images are stored).
//!
//! Two searches:
//! - [`ordered_search`], the paper's: from the reference centre towards the estimated
//!   position, left/right first and then up/down, to the edge of the comparison area, then the
//!   other way; it stops at the first offset whose score reaches the match threshold (where the
//!   navigator would press Confirm).
//! - [`exhaustive_search`]: every offset of the comparison area, coarse to fine on images
//!   halved twice (an echo pixel survives halving), keeping the best distinct peaks of each
//!   level for the next, and over a small heading error (±3° by default, because the gyro
//!   and the reference frame's heading may disagree). It reports the best offset, its score, the
//!   runner-up (the best peak at least `min_separation_px` away) and the coarse score map.
//!   In parts: the images it runs on (`pyramid.rs`), the coarse scan and the refinement level
//!   by level (`exhaustive.rs`), and the polish at full resolution (`polish.rs`).

mod exhaustive;
mod polish;
mod pyramid;

pub use exhaustive::exhaustive_search;

use super::image::BinaryImage;
use serde::Serialize;
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum MatchError {
    #[error("the current image has no echoes: nothing to match")]
    EmptyCurrent,
    #[error("the reference image has no echoes: nothing to match against")]
    EmptyReference,
    #[error("the current image is {cw}×{ch} px, the reference {rw}×{rh}: the window must fit inside the reference")]
    WindowTooLarge { cw: usize, ch: usize, rw: usize, rh: usize },
    #[error("search range {0} px: expected 1 … 2048")]
    BadRange(usize),
}

/// One evaluated placement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Candidate {
    pub dx_px: i32,
    pub dy_px: i32,
    pub heading_deg: f64,
    pub jaccard: f64,
}

/// Scores over the comparison area at one resolution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScoreMap {
    /// Pixels of the full-resolution image per map cell.
    pub step_px: usize,
    /// The map covers offsets −half … +half cells in each axis.
    pub half: i32,
    pub values: Vec<f32>,
}

impl ScoreMap {
    pub fn side(&self) -> usize {
        (2 * self.half + 1) as usize
    }
    pub fn at(&self, dx: i32, dy: i32) -> f32 {
        self.values[((dy + self.half) as usize) * self.side() + (dx + self.half) as usize]
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MatchResult {
    pub best: Candidate,
    pub runner_up: Option<Candidate>,
    /// Placements scored (all levels, all headings).
    pub evaluated: usize,
    /// The coarsest level's map for the best heading.
    pub score_map: Option<ScoreMap>,
}

/// Settings of the searches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MatchConfig {
    /// Offsets up to ± this many pixels from the start.
    pub search_px: usize,
    /// Heading errors tried, degrees.
    pub headings_deg: Vec<f64>,
    /// At most this many halvings for the coarse level (fewer for small windows; 0: exhaustive
    /// at full resolution).
    pub levels: usize,
    /// Peaks carried from one level to the next.
    pub keep: usize,
    /// Peaks per heading, and distinct places, taken from the coarse level (where blurred
    /// thin coastlines make the ranking least sure).
    pub keep_coarse: usize,
    /// The runner-up must lie at least this far from the best.
    pub min_separation_px: i32,
    /// The ordered search accepts the first placement scoring this much.
    pub accept_jaccard: f64,
    /// When coarse to fine ends below this score (few, thin echoes blur into blobs at coarse
    /// resolution), every placement is scored at full resolution too.
    pub full_search_below: f64,
    /// A heading error is believed only when it scores better than this over the best placement
    /// with a smaller one: a turned window shifted a little matches nearly as well, and the gyro
    /// is good to about a degree.
    pub heading_prior_jaccard: f64,
}

impl Default for MatchConfig {
    fn default() -> Self {
        Self {
            search_px: 100,
            headings_deg: vec![-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0],
            levels: 3,
            keep: 8,
            keep_coarse: 20,
            min_separation_px: 5,
            accept_jaccard: 0.5,
            full_search_below: 0.3,
            heading_prior_jaccard: 0.01,
        }
    }
}

/// Jaccard index of the window placed with its centre `(dx, dy)` px from the reference centre.
pub fn jaccard_at(window: &BinaryImage, reference: &BinaryImage, dx: i32, dy: i32) -> f64 {
    let x0 = reference.width as isize / 2 + dx as isize - window.width as isize / 2;
    let y0 = reference.height as isize / 2 + dy as isize - window.height as isize / 2;
    let words = window.words_per_row();
    // the last window word holds only the window's remaining columns
    let last_mask = if window.width % 64 == 0 {
        u64::MAX
    } else {
        (1u64 << (window.width % 64)) - 1
    };
    let inside = x0 >= 0 && y0 >= 0 && x0 as usize + window.width <= reference.width && y0 as usize + window.height <= reference.height;
    let (mut s, mut u) = (0u64, 0u64);
    if inside {
        // the common case, without bounds per word: one shift for the whole placement
        let (wi, sh) = (x0 as usize / 64, (x0 % 64) as u32);
        for r in 0..window.height {
            let b = window.row(r);
            let a = reference.row(y0 as usize + r);
            for k in 0..words {
                let lo = a[wi + k];
                let mut aw = if sh == 0 {
                    lo
                } else {
                    (lo >> sh) | (a.get(wi + k + 1).copied().unwrap_or(0) << (64 - sh))
                };
                if k + 1 == words {
                    aw &= last_mask;
                }
                s += (aw & b[k]).count_ones() as u64;
                u += (aw | b[k]).count_ones() as u64;
            }
        }
    } else {
        for r in 0..window.height {
            let y = y0 + r as isize;
            let row = window.row(r);
            if y < 0 || y as usize >= reference.height {
                u += row.iter().map(|w| w.count_ones() as u64).sum::<u64>();
                continue;
            }
            for (k, &b) in row.iter().enumerate() {
                let mut a = reference.word_at(x0 + 64 * k as isize, y as usize);
                if k + 1 == words {
                    a &= last_mask;
                }
                s += (a & b).count_ones() as u64;
                u += (a | b).count_ones() as u64;
            }
        }
    }
    if u == 0 { 0.0 } else { s as f64 / u as f64 }
}

fn check(window: &BinaryImage, reference: &BinaryImage, cfg: &MatchConfig) -> Result<(), MatchError> {
    if window.count_ones() == 0 {
        return Err(MatchError::EmptyCurrent);
    }
    if reference.count_ones() == 0 {
        return Err(MatchError::EmptyReference);
    }
    if window.width > reference.width || window.height > reference.height {
        return Err(MatchError::WindowTooLarge {
            cw: window.width,
            ch: window.height,
            rw: reference.width,
            rh: reference.height,
        });
    }
    if !(1..=2048).contains(&cfg.search_px) {
        return Err(MatchError::BadRange(cfg.search_px));
    }
    Ok(())
}

/// The paper's ordered search from `start` (px) towards `estimate` (px).
pub fn ordered_search(
    window: &BinaryImage,
    reference: &BinaryImage,
    start: (i32, i32),
    estimate: (i32, i32),
    cfg: &MatchConfig,
) -> Result<MatchResult, MatchError> {
    check(window, reference, cfg)?;
    let s = cfg.search_px as i32;
    let toward = |d: i32| if d < 0 { -1 } else { 1 };
    let (sx, sy) = (toward(estimate.0 - start.0), toward(estimate.1 - start.1));
    // rows toward the estimate first, then back the other way from the recorded edge
    let rows = (0..=s).map(|k| k * sy).chain((1..=s).map(|k| -k * sy));
    let mut best: Option<Candidate> = None;
    let mut evaluated = 0;
    for dy in rows {
        let cols = (0..=s).map(|k| k * sx).chain((1..=s).map(|k| -k * sx));
        for dx in cols {
            let c = Candidate {
                dx_px: start.0 + dx,
                dy_px: start.1 + dy,
                heading_deg: 0.0,
                jaccard: jaccard_at(window, reference, start.0 + dx, start.1 + dy),
            };
            evaluated += 1;
            if best.is_none_or(|b| c.jaccard > b.jaccard) {
                best = Some(c);
            }
            if c.jaccard >= cfg.accept_jaccard {
                return Ok(MatchResult {
                    best: c,
                    runner_up: None,
                    evaluated,
                    score_map: None,
                });
            }
        }
    }
    Ok(MatchResult {
        best: best.expect("at least the start is scored"),
        runner_up: None,
        evaluated,
        score_map: None,
    })
}

/// Best first; ties go to the smaller heading error, then to the placement nearer the start
/// (offsets here are relative to it).
fn rank(a: &Candidate, b: &Candidate) -> std::cmp::Ordering {
    b.jaccard
        .total_cmp(&a.jaccard)
        .then(a.heading_deg.abs().total_cmp(&b.heading_deg.abs()))
        .then((a.dx_px.abs() + a.dy_px.abs()).cmp(&(b.dx_px.abs() + b.dy_px.abs())))
}

/// Best distinct places (whatever the heading), best first.
fn places(mut cands: Vec<Candidate>, keep: usize, sep: i32) -> Vec<Candidate> {
    cands.sort_by(rank);
    let mut out: Vec<Candidate> = Vec::new();
    for c in cands {
        if out.iter().all(|p| (p.dx_px - c.dx_px).abs() > sep || (p.dy_px - c.dy_px).abs() > sep) {
            out.push(c);
            if out.len() == keep {
                break;
            }
        }
    }
    out
}

/// Best distinct peaks of a scored set, best first.
fn peaks(mut cands: Vec<Candidate>, keep: usize, sep: i32) -> Vec<Candidate> {
    cands.sort_by(rank);
    let mut out: Vec<Candidate> = Vec::new();
    for c in cands {
        if out
            .iter()
            .all(|p| p.heading_deg != c.heading_deg || (p.dx_px - c.dx_px).abs() > sep || (p.dy_px - c.dy_px).abs() > sep)
        {
            out.push(c);
            if out.len() == keep {
                break;
            }
        }
    }
    out
}

/// Every offset at full resolution, one heading: the reference the coarse-to-fine search is
/// checked against.
pub fn brute_force(window: &BinaryImage, reference: &BinaryImage, start: (i32, i32), search_px: i32) -> Candidate {
    let mut best = Candidate {
        dx_px: start.0,
        dy_px: start.1,
        heading_deg: 0.0,
        jaccard: -1.0,
    };
    for dy in -search_px..=search_px {
        for dx in -search_px..=search_px {
            let j = jaccard_at(window, reference, start.0 + dx, start.1 + dy);
            if j > best.jaccard {
                best = Candidate {
                    dx_px: start.0 + dx,
                    dy_px: start.1 + dy,
                    heading_deg: 0.0,
                    jaccard: j,
                };
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// An island-like reference: blobs of random size.
    fn coastline_image(seed: u64, w: usize, h: usize) -> BinaryImage {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut im = BinaryImage::new(w, h);
        for _ in 0..40 {
            let (cx, cy, r) = (rng.random_range(0..w) as f64, rng.random_range(0..h) as f64, rng.random_range(3.0..18.0));
            for y in 0..h {
                for x in 0..w {
                    if ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt() < r {
                        im.set(x, y, true);
                    }
                }
            }
        }
        im
    }

    #[test]
    fn jaccard_by_hand() {
        let mut a = BinaryImage::new(10, 10);
        let mut b = BinaryImage::new(10, 10);
        for x in 0..4 {
            a.set(x, 5, true);
        }
        for x in 2..6 {
            b.set(x, 5, true);
        }
        // S = 2 (x = 2, 3), A = 4, B = 4: 2 / (4 + 4 − 2)
        assert!((jaccard_at(&b, &a, 0, 0) - 2.0 / 6.0).abs() < 1e-12);
        // shifted by −2 px the window lies exactly on the reference's line
        assert_eq!(jaccard_at(&b, &a, -2, 0), 1.0);
    }

    #[test]
    fn both_searches_find_a_known_shift_and_heading() {
        let reference = coastline_image(7, 400, 400);
        // the current image is the reference around a point 37 px east, 22 px south of its centre
        let truth: (i32, i32) = (37, 22);
        let window = reference.crop(200 + truth.0 as isize - 98, 200 + truth.1 as isize - 98, 196, 196);
        let cfg = MatchConfig::default();
        let ex = exhaustive_search(&window, &reference, (0, 0), &cfg).unwrap();
        assert_eq!((ex.best.dx_px, ex.best.dy_px), truth, "{ex:?}");
        assert_eq!(ex.best.jaccard, 1.0);
        assert_eq!(ex.best.heading_deg, 0.0);
        assert!(ex.runner_up.unwrap().jaccard < 0.9);
        assert_eq!(brute_force(&window, &reference, (0, 0), 60).dx_px, truth.0);
        let ord = ordered_search(
            &window,
            &reference,
            (0, 0),
            (30, 30),
            &MatchConfig {
                accept_jaccard: 0.95,
                ..cfg.clone()
            },
        )
        .unwrap();
        assert_eq!((ord.best.dx_px, ord.best.dy_px), truth);
        // a heading error of 2°: found, and the right heading picked
        let turned = window.rotated(-2.0);
        let ex = exhaustive_search(&turned, &reference, (0, 0), &cfg).unwrap();
        assert!((ex.best.dx_px - truth.0).abs() <= 1 && (ex.best.dy_px - truth.1).abs() <= 1, "{:?}", ex.best);
        assert_eq!(ex.best.heading_deg, 2.0);
    }

    #[test]
    fn bad_images_get_clear_errors() {
        let reference = coastline_image(3, 200, 200);
        let empty = BinaryImage::new(50, 50);
        let cfg = MatchConfig::default();
        assert_eq!(exhaustive_search(&empty, &reference, (0, 0), &cfg).unwrap_err(), MatchError::EmptyCurrent);
        assert_eq!(
            exhaustive_search(&reference.crop(0, 0, 50, 50), &empty, (0, 0), &cfg).unwrap_err(),
            MatchError::EmptyReference
        );
        let big = coastline_image(4, 300, 300);
        assert!(matches!(
            exhaustive_search(&big, &reference, (0, 0), &cfg),
            Err(MatchError::WindowTooLarge { .. })
        ));
        // all ones against all ones: a perfect but meaningless score everywhere, no panic
        let mut ones = BinaryImage::new(60, 60);
        let mut ref_ones = BinaryImage::new(200, 200);
        for y in 0..200 {
            for x in 0..200 {
                ref_ones.set(x, y, true);
                ones.set(x % 60, y % 60, true);
            }
        }
        let r = exhaustive_search(&ones, &ref_ones, (0, 0), &MatchConfig { search_px: 20, ..cfg }).unwrap();
        assert_eq!(r.best.jaccard, 1.0, "{:?}", (r.best, r.runner_up));
        assert!(
            r.runner_up.is_some_and(|c| c.jaccard == 1.0),
            "an all-ones image has no distinct peak: the runner-up ties"
        );
    }
}
