//! The polish of the exhaustive search: the refined peaks settled at full resolution, into the
//! best placement and a runner-up (seed 000 Ph2-C ⑥: the navigator confirms the match, and
//! sees what else nearly matched).
//!
//! ±2 px around the best two places, at their heading error, its neighbours and none: the
//! coarse grid's phase (which depends on the start) must not decide the answer. Then the
//! heading prior (a turned window shifted a little matches nearly as well, and the gyro is good
//! to about a degree, so the smallest heading error that scores nearly the best wins), the
//! runner-up as another place, and — where coarse to fine ended low, as few thin echoes blurred
//! into blobs at coarse resolution do — every placement at full resolution.

use super::pyramid::Pyramid;
use super::{Candidate, MatchConfig, brute_force, jaccard_at, places, rank};
use crate::core::fix::image::BinaryImage;

/// Polish around this many places.
const POLISHED_PLACES: usize = 2;

/// ±this many pixels around each place.
const POLISH_PX: i32 = 2;

/// Heading errors this close to a place's are tried there too.
const NEIGHBOUR_HEADING_DEG: f64 = 1.0;

/// The refined peaks within ±`search_px` of the start, as offsets from the reference centre.
pub(super) fn within_range(refined: Vec<Candidate>, start: (i32, i32), search_px: i32) -> Vec<Candidate> {
    refined
        .into_iter()
        .filter(|c| c.dx_px.abs() <= search_px && c.dy_px.abs() <= search_px)
        .map(|c| Candidate {
            dx_px: c.dx_px + start.0,
            dy_px: c.dy_px + start.1,
            ..c
        })
        .collect()
}

/// Adds to `inside` the full-resolution placements around its best places.
pub(super) fn polish(pyramid: &mut Pyramid, cfg: &MatchConfig, start: (i32, i32), inside: &mut Vec<Candidate>, evaluated: &mut usize) {
    let s = cfg.search_px as i32;
    inside.sort_by(rank);
    for c in places(inside.clone(), POLISHED_PLACES, cfg.min_separation_px) {
        for (hi, &h) in cfg.headings_deg.iter().enumerate() {
            if (h - c.heading_deg).abs() > NEIGHBOUR_HEADING_DEG + 1e-9 && h != 0.0 {
                continue;
            }
            let (w, r) = pyramid.images(hi, 0);
            for dy in -POLISH_PX..=POLISH_PX {
                for dx in -POLISH_PX..=POLISH_PX {
                    let (x, y) = (c.dx_px - start.0 + dx, c.dy_px - start.1 + dy);
                    if x.abs() > s || y.abs() > s {
                        continue;
                    }
                    inside.push(Candidate {
                        dx_px: x + start.0,
                        dy_px: y + start.1,
                        heading_deg: h,
                        jaccard: jaccard_at(w, r, x, y),
                    });
                    *evaluated += 1;
                }
            }
        }
    }
}

/// The best placement, the smallest heading error among those scoring nearly the best first,
/// and the runner-up: another place, not the same place at another heading.
pub(super) fn best_two_places(mut inside: Vec<Candidate>, cfg: &MatchConfig) -> Vec<Candidate> {
    inside.sort_by(rank);
    inside.dedup();
    if let Some(top) = inside.first().map(|c| c.jaccard) {
        if let Some(k) = inside
            .iter()
            .enumerate()
            .filter(|(_, c)| c.jaccard >= top - cfg.heading_prior_jaccard)
            .min_by(|(_, a), (_, b)| a.heading_deg.abs().total_cmp(&b.heading_deg.abs()).then(rank(a, b)))
            .map(|(k, _)| k)
        {
            let c = inside.remove(k);
            inside.insert(0, c);
        }
    }
    let mut ranked: Vec<Candidate> = Vec::new();
    for c in inside {
        if ranked.iter().all(|p| apart(p, &c, cfg.min_separation_px)) {
            ranked.push(c);
        }
        if ranked.len() == 2 {
            break;
        }
    }
    ranked
}

/// Every placement at full resolution and no heading error, for a search that ended with
/// `best` below [`MatchConfig::full_search_below`]: the better of the two is the answer, and
/// `ranked` (best first, then the runner-up) is brought up to date.
pub(super) fn full_resolution_fallback(
    window: &BinaryImage,
    reference: &BinaryImage,
    start: (i32, i32),
    cfg: &MatchConfig,
    best: Candidate,
    mut ranked: Vec<Candidate>,
    evaluated: &mut usize,
) -> (Candidate, Vec<Candidate>) {
    let s = cfg.search_px as i32;
    let full = brute_force(window, reference, start, s);
    *evaluated += (2 * s as usize + 1).pow(2);
    if full.jaccard <= best.jaccard {
        return (best, ranked);
    }
    match ranked.first_mut() {
        // the same place found better: the runner-up stands
        Some(first) if !apart(&full, &best, cfg.min_separation_px) => *first = full,
        // another place: the old best is now the runner-up
        _ => {
            ranked.insert(0, full);
            ranked.truncate(2);
        }
    }
    (full, ranked)
}

/// Whether two placements are distinct places.
fn apart(a: &Candidate, b: &Candidate, min_separation_px: i32) -> bool {
    (a.dx_px - b.dx_px).abs() > min_separation_px || (a.dy_px - b.dy_px).abs() > min_separation_px
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(dx_px: i32, dy_px: i32, heading_deg: f64, jaccard: f64) -> Candidate {
        Candidate {
            dx_px,
            dy_px,
            heading_deg,
            jaccard,
        }
    }

    #[test]
    fn the_smallest_heading_error_scoring_nearly_the_best_goes_first() {
        let cfg = MatchConfig::default();
        let ranked = best_two_places(vec![at(10, 10, 2.0, 0.805), at(11, 10, 0.0, 0.8), at(30, 10, 0.0, 0.6)], &cfg);
        assert_eq!(ranked, vec![at(11, 10, 0.0, 0.8), at(30, 10, 0.0, 0.6)], "the 2° placement is the same place");
        let clearly_turned = best_two_places(vec![at(10, 10, 2.0, 0.9), at(11, 10, 0.0, 0.8)], &cfg);
        assert_eq!(clearly_turned, vec![at(10, 10, 2.0, 0.9)]);
    }

    #[test]
    fn polishing_stays_in_the_search_range_and_tries_the_neighbouring_headings() {
        let cfg = MatchConfig {
            search_px: 10,
            headings_deg: vec![-2.0, -1.0, 0.0, 1.0, 3.0],
            ..MatchConfig::default()
        };
        let mut image = BinaryImage::new(200, 200);
        image.set(100, 100, true);
        let window = image.crop(50, 50, 100, 100);
        let mut pyramid = Pyramid::new(&window, &image, (0, 0), &cfg);
        // one place at the edge of the range, at heading 1°
        let mut inside = vec![at(10, 0, 1.0, 0.5)];
        let mut evaluated = 0;
        polish(&mut pyramid, &cfg, (0, 0), &mut inside, &mut evaluated);
        // 3 columns × 5 rows inside the range, at 0°, 1° (not −2°, −1° or 3°)
        assert_eq!(evaluated, 3 * 5 * 2);
        assert_eq!(inside.len(), 1 + evaluated);
        assert!(inside.iter().all(|c| c.dx_px <= 10 && (c.heading_deg == 0.0 || c.heading_deg == 1.0)));
    }

    #[test]
    fn the_fallback_replaces_the_same_place_or_demotes_another() {
        let mut reference = BinaryImage::new(200, 200);
        for x in 80..120 {
            reference.set(x, 100, true);
        }
        // the window holds the line 5 px east of the reference centre
        let window = reference.crop(55, 50, 100, 100);
        let cfg = MatchConfig {
            search_px: 12,
            ..MatchConfig::default()
        };
        let mut evaluated = 0;
        let near = at(4, 0, 1.0, 0.2);
        let (best, ranked) = full_resolution_fallback(&window, &reference, (0, 0), &cfg, near, vec![near, at(-9, 0, 0.0, 0.1)], &mut evaluated);
        assert_eq!((best.dx_px, best.dy_px, best.jaccard), (5, 0, 1.0));
        assert_eq!(ranked, vec![best, at(-9, 0, 0.0, 0.1)]);
        assert_eq!(evaluated, 25 * 25);
        let far = at(-10, 0, 0.0, 0.2);
        let (_, ranked) = full_resolution_fallback(&window, &reference, (0, 0), &cfg, far, vec![far, at(-3, 0, 0.0, 0.1)], &mut evaluated);
        assert_eq!(ranked, vec![best, far]);
        let (_, ranked) = full_resolution_fallback(&window, &reference, (0, 0), &cfg, far, Vec::new(), &mut evaluated);
        assert_eq!(ranked, vec![best], "nothing refined: the full search's answer alone");
        let (_, ranked) = full_resolution_fallback(&window, &reference, (0, 0), &cfg, near, Vec::new(), &mut evaluated);
        assert_eq!(ranked, vec![best]);
    }
}
