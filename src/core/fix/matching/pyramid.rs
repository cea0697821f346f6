//! The images the exhaustive search runs on (seed 000 Ph2-C ⑤'s comparison area, made fast):
//! the reference cut to the comparison area (the window plus the search range) and halved a few
//! times, and the window halved as often and turned to each heading error when first asked for.
//! An echo pixel survives halving (a coarse pixel is set where any of its four is), so thin
//! coastlines stay in the coarse images.

use super::MatchConfig;
use crate::core::fix::image::BinaryImage;

/// Halvings stop while the window is at least this many pixels across: coarser, thin
/// coastlines blur into blobs that match anywhere.
const MIN_COARSE_WINDOW_PX: usize = 90;

pub(super) struct Pyramid<'a> {
    cfg: &'a MatchConfig,
    /// The coarsest level (0 = full resolution).
    pub(super) top: usize,
    /// Full-resolution pixels per pixel of the coarsest level.
    pub(super) scale: i32,
    /// The comparison area, level by level, centred on the start.
    references: Vec<BinaryImage>,
    /// The window, level by level, as captured.
    windows: Vec<BinaryImage>,
    /// `turned[heading][level]`: the window turned by that heading error, once needed.
    turned: Vec<Vec<Option<BinaryImage>>>,
}

impl<'a> Pyramid<'a> {
    pub(super) fn new(window: &BinaryImage, reference: &BinaryImage, start: (i32, i32), cfg: &'a MatchConfig) -> Pyramid<'a> {
        let top = coarse_levels(window, cfg.levels);
        let scale = 1i32 << top;
        let mut references = vec![comparison_area(window, reference, start, cfg.search_px, scale)];
        let mut windows = vec![window.clone()];
        for level in 0..top {
            references.push(references[level].downsample2());
            windows.push(windows[level].downsample2());
        }
        Pyramid {
            cfg,
            top,
            scale,
            references,
            windows,
            turned: vec![vec![None; top + 1]; cfg.headings_deg.len()],
        }
    }

    /// The window turned by heading error `heading` (an index into the headings tried) and the
    /// comparison area, at `level`.
    pub(super) fn images(&mut self, heading: usize, level: usize) -> (&BinaryImage, &BinaryImage) {
        let turned = self.turned[heading][level].get_or_insert_with(|| self.windows[level].rotated(self.cfg.headings_deg[heading]));
        (turned, &self.references[level])
    }
}

/// How many times to halve (at most `max_levels`): while the window stays about 100 px across.
fn coarse_levels(window: &BinaryImage, max_levels: usize) -> usize {
    let mut levels = 0;
    while levels < max_levels && window.width.min(window.height) >> (levels + 1) >= MIN_COARSE_WINDOW_PX {
        levels += 1;
    }
    levels
}

/// The part of the reference any placement can touch, centred on the start; its sides a
/// multiple of the coarse `scale` (with two coarse pixels of margin each way).
fn comparison_area(window: &BinaryImage, reference: &BinaryImage, start: (i32, i32), search_px: usize, scale: i32) -> BinaryImage {
    let round_up = |v: usize| v.div_ceil(scale as usize) * scale as usize;
    let (aw, ah) = (
        round_up(window.width + 2 * search_px + 4 * scale as usize),
        round_up(window.height + 2 * search_px + 4 * scale as usize),
    );
    reference.crop(
        reference.width as isize / 2 + start.0 as isize - aw as isize / 2,
        reference.height as isize / 2 + start.1 as isize - ah as isize / 2,
        aw,
        ah,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_while_the_window_stays_about_100_px_across() {
        let levels_for = |side: usize, max_levels: usize| coarse_levels(&BinaryImage::new(side, side + 40), max_levels);
        assert_eq!(levels_for(196, 3), 1, "98 px after one halving, 49 after two");
        assert_eq!(levels_for(720, 3), 3, "at most the configured number");
        assert_eq!(levels_for(720, 2), 2);
        assert_eq!(levels_for(150, 3), 0, "a small window is searched at full resolution");
    }

    #[test]
    fn the_comparison_area_is_centred_on_the_start_and_sized_by_the_range() {
        let mut reference = BinaryImage::new(400, 300);
        // a mark where the start (30 px east, 10 px north of the centre) falls
        reference.set(230, 140, true);
        let window = BinaryImage::new(100, 80);
        let area = comparison_area(&window, &reference, (30, -10), 20, 4);
        assert_eq!((area.width, area.height), (156, 136));
        assert!(area.get(78, 68), "the start lies at the area's centre");
        assert_eq!(area.count_ones(), 1);
    }

    #[test]
    fn each_level_halves_and_a_turned_window_is_made_once() {
        let cfg = MatchConfig {
            headings_deg: vec![-2.0, 0.0, 2.0],
            ..MatchConfig::default()
        };
        let mut window = BinaryImage::new(400, 400);
        for x in 100..300 {
            window.set(x, 200, true);
        }
        let reference = BinaryImage::new(1000, 1000);
        let mut pyramid = Pyramid::new(&window, &reference, (0, 0), &cfg);
        assert_eq!((pyramid.top, pyramid.scale), (2, 4));
        let (w, r) = pyramid.images(1, 2);
        assert_eq!((w.width, r.width), (100, (400 + 200 + 16) / 4));
        assert_eq!(w, &window.downsample2().downsample2().rotated(0.0));
        let turned = pyramid.images(0, 0).0.clone();
        assert_eq!(turned, window.rotated(-2.0));
        assert_eq!(pyramid.turned.iter().flatten().filter(|w| w.is_some()).count(), 2);
    }
}
