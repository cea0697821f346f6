//! The exhaustive search (seed 000 Ph2-C ③–⑤: the Jaccard index of eq. 3 at every offset of
//! the comparison area, though not in the paper's order), coarse to fine:
//! the coarsest level of the [`Pyramid`] scores every offset at every heading error; the best
//! distinct peaks, whatever their heading, are refined level by level with the window turned at
//! that level's resolution; the [`polish`](super::polish) settles the answer at full resolution.

use super::polish::{best_two_places, full_resolution_fallback, polish, within_range};
use super::pyramid::Pyramid;
use super::{Candidate, MatchConfig, MatchError, MatchResult, ScoreMap, check, jaccard_at, peaks, places};
use crate::core::fix::image::BinaryImage;

/// Every offset within ±`search_px` of `start`, coarse to fine, at each heading error.
///
/// The reference is cut to the comparison area (window plus the search range) and halved
/// `levels` times once. The coarse level scores every offset at every heading (the window
/// turned at coarse resolution, which is cheap); the best distinct peaks, whatever their
/// heading, are refined level by level with the window turned at that level's resolution.
pub fn exhaustive_search(window: &BinaryImage, reference: &BinaryImage, start: (i32, i32), cfg: &MatchConfig) -> Result<MatchResult, MatchError> {
    check(window, reference, cfg)?;
    let mut pyramid = Pyramid::new(window, reference, start, cfg);
    let (coarse, score_map) = coarse_scan(&mut pyramid, cfg);
    let mut evaluated = coarse.len();
    let seeds = seed_set(
        coarse,
        cfg.keep_coarse * cfg.headings_deg.len().max(1),
        cfg.keep_coarse,
        separation_at(cfg, pyramid.top),
    );
    let refined = refine(&mut pyramid, cfg, seeds, &mut evaluated);
    let mut inside = within_range(refined, start, cfg.search_px as i32);
    polish(&mut pyramid, cfg, start, &mut inside, &mut evaluated);
    let ranked = best_two_places(inside, cfg);
    // every refined peak ran past the search range: the start itself, scored
    let first = ranked.first().copied().unwrap_or_else(|| Candidate {
        dx_px: start.0,
        dy_px: start.1,
        heading_deg: 0.0,
        jaccard: jaccard_at(window, reference, start.0, start.1),
    });
    let (best, ranked) = if first.jaccard < cfg.full_search_below {
        full_resolution_fallback(window, reference, start, cfg, first, ranked, &mut evaluated)
    } else {
        (first, ranked)
    };
    Ok(MatchResult {
        best,
        runner_up: ranked.get(1).copied(),
        evaluated,
        score_map,
    })
}

/// Every offset of the coarsest level at every heading error (offsets in coarse pixels from
/// the start), and the score map of the heading that scored highest.
fn coarse_scan(pyramid: &mut Pyramid, cfg: &MatchConfig) -> (Vec<Candidate>, Option<ScoreMap>) {
    let (top, scale) = (pyramid.top, pyramid.scale);
    let half = (cfg.search_px as i32 + scale - 1) / scale;
    let side = (2 * half + 1) as usize;
    let mut scored = Vec::with_capacity(side * side * cfg.headings_deg.len());
    let mut best_map: Option<(f64, ScoreMap)> = None;
    for (hi, &heading_deg) in cfg.headings_deg.iter().enumerate() {
        let (w, r) = pyramid.images(hi, top);
        let mut values = vec![0f32; side * side];
        for dy in -half..=half {
            for dx in -half..=half {
                let jaccard = jaccard_at(w, r, dx, dy);
                values[((dy + half) as usize) * side + (dx + half) as usize] = jaccard as f32;
                scored.push(Candidate {
                    dx_px: dx,
                    dy_px: dy,
                    heading_deg,
                    jaccard,
                });
            }
        }
        let m = values.iter().cloned().fold(0f32, f32::max) as f64;
        if best_map.as_ref().is_none_or(|(b, _)| m > *b) {
            best_map = Some((
                m,
                ScoreMap {
                    step_px: scale as usize,
                    half,
                    values,
                },
            ));
        }
    }
    (scored, best_map.map(|(_, m)| m))
}

/// From the coarsest level down to full resolution: each seed's 2×2 finer pixels and one
/// around them, at the seed's heading; the best kept as the next level's seeds.
fn refine(pyramid: &mut Pyramid, cfg: &MatchConfig, mut seeds: Vec<Candidate>, evaluated: &mut usize) -> Vec<Candidate> {
    for level in (0..pyramid.top).rev() {
        let mut next = Vec::new();
        for c in &seeds {
            let hi = heading_index(cfg, c.heading_deg);
            let (w, r) = pyramid.images(hi, level);
            // a coarse pixel covers 2×2 finer ones; look one pixel around them too
            for dy in -1..=2 {
                for dx in -1..=2 {
                    let (x, y) = (2 * c.dx_px + dx, 2 * c.dy_px + dy);
                    next.push(Candidate {
                        dx_px: x,
                        dy_px: y,
                        heading_deg: cfg.headings_deg[hi],
                        jaccard: jaccard_at(w, r, x, y),
                    });
                }
            }
        }
        *evaluated += next.len();
        seeds = seed_set(next, cfg.keep, cfg.keep.div_ceil(2).max(2), separation_at(cfg, level));
    }
    seeds
}

/// The best `keep` peaks per heading, and the best `distinct` places `separation_px` apart
/// whatever their heading (so that a runner-up survives beside a strong peak).
fn seed_set(scored: Vec<Candidate>, keep: usize, distinct: usize, separation_px: i32) -> Vec<Candidate> {
    let mut seeds = peaks(scored.clone(), keep, 1);
    for p in places(scored, distinct, separation_px) {
        if !seeds.contains(&p) {
            seeds.push(p);
        }
    }
    seeds
}

/// The runner-up's separation in the pixels of `level`.
fn separation_at(cfg: &MatchConfig, level: usize) -> i32 {
    (cfg.min_separation_px >> level).max(1)
}

/// Index of a heading error among those tried.
fn heading_index(cfg: &MatchConfig, heading_deg: f64) -> usize {
    cfg.headings_deg.iter().position(|&x| x == heading_deg).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reference with a few bars, and the window cut from it `truth` px from its centre.
    fn bars(truth: (i32, i32)) -> (BinaryImage, BinaryImage) {
        let mut reference = BinaryImage::new(600, 600);
        for (x0, y0, len, across) in [(150, 200, 120, false), (330, 260, 90, true), (260, 380, 150, false), (200, 250, 60, true)] {
            for k in 0..len {
                let (x, y) = if across { (x0, y0 + k) } else { (x0 + k, y0) };
                for t in 0..4 {
                    if across {
                        reference.set(x + t, y, true)
                    } else {
                        reference.set(x, y + t, true)
                    }
                }
            }
        }
        let window = reference.crop(300 + truth.0 as isize - 110, 300 + truth.1 as isize - 110, 220, 220);
        (reference, window)
    }

    #[test]
    fn the_coarse_scan_peaks_at_the_coarse_cell_of_the_answer_and_maps_its_heading() {
        let truth = (24, -16);
        let (reference, window) = bars(truth);
        let cfg = MatchConfig {
            search_px: 40,
            ..MatchConfig::default()
        };
        let mut pyramid = Pyramid::new(&window, &reference, (0, 0), &cfg);
        assert_eq!(pyramid.scale, 2);
        let (scored, map) = coarse_scan(&mut pyramid, &cfg);
        let map = map.expect("headings were tried");
        assert_eq!((map.step_px, map.half, scored.len()), (2, 20, 41 * 41 * 7));
        let best = scored.iter().copied().min_by(super::super::rank).expect("scored");
        assert_eq!((best.dx_px, best.dy_px, best.heading_deg, best.jaccard), (12, -8, 0.0, 1.0));
        assert_eq!(map.at(12, -8), 1.0);
    }

    #[test]
    fn seeds_keep_a_distinct_runner_up_beside_a_strong_peak() {
        let c = |dx_px, jaccard| Candidate {
            dx_px,
            dy_px: 0,
            heading_deg: 0.0,
            jaccard,
        };
        // a broad peak at 0 and a weaker one 10 px off
        let scored = vec![c(0, 0.9), c(1, 0.85), c(2, 0.8), c(10, 0.5), c(3, 0.7)];
        assert_eq!(seed_set(scored.clone(), 1, 1, 5), vec![c(0, 0.9)]);
        assert_eq!(seed_set(scored.clone(), 1, 2, 5), vec![c(0, 0.9), c(10, 0.5)], "the other place survives");
        // peaks per heading need only be a pixel apart
        assert_eq!(seed_set(scored, 2, 2, 5), vec![c(0, 0.9), c(2, 0.8), c(10, 0.5)]);
    }
}
