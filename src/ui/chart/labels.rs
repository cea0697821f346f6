//! Labels over the chart that do not hide one another.
//!
//! In a harbour every moored ship's AIS name lay on its neighbours', over the range rings' own
//! labels and the radar targets' numbers: a pile no one could read (the GoFree log at
//! Harlingen, 158 ships within 3 NM). The layers now ask for their labels, and once all have, the
//! labels are placed in order of what matters — a dangerous target's first, then the radar
//! targets', the route's waypoints, the range rings', and the AIS ships' nearest first — each only where it hides no
//! label placed before it. The symbols are all drawn; only the words give way, as an ECDIS
//! declutters its text.

use egui::{Align2, Color32, FontId, Painter, Pos2, Rect};
use std::cell::RefCell;

/// What a label names, in the order labels are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LabelRank {
    /// A dangerous target's (radar or AIS).
    Dangerous,
    /// A radar target's number, the dead-reckoning circle's size.
    Target,
    /// A route's waypoint, the look-ahead's horizon.
    Waypoint,
    /// A range ring's distance.
    Ring,
    /// An AIS ship's name or MMSI (asked for nearest first).
    Ais,
}

struct Wanted {
    rank: LabelRank,
    at: Pos2,
    align: Align2,
    text: String,
    font: FontId,
    colour: Color32,
}

/// The labels the layers want, placed at the end.
#[derive(Default)]
pub struct Labels {
    wanted: RefCell<Vec<Wanted>>,
}

impl Labels {
    /// A label of `text` anchored at `at` by `align`.
    pub fn want(&self, rank: LabelRank, at: Pos2, align: Align2, text: String, font: FontId, colour: Color32) {
        self.wanted.borrow_mut().push(Wanted {
            rank,
            at,
            align,
            text,
            font,
            colour,
        });
    }

    /// Paints every label that hides none placed before it; how many gave way.
    pub fn paint(&self, painter: &Painter) -> usize {
        let wanted = std::mem::take(&mut *self.wanted.borrow_mut());
        let laid: Vec<_> = wanted
            .iter()
            .map(|w| {
                let galley = painter.layout_no_wrap(w.text.clone(), w.font.clone(), w.colour);
                let rect = w.align.anchor_size(w.at, galley.size());
                (galley, rect)
            })
            .collect();
        let keep = declutter(&wanted.iter().zip(&laid).map(|(w, (_, r))| (w.rank, *r)).collect::<Vec<_>>());
        for ((w, (galley, rect)), kept) in wanted.iter().zip(laid).zip(&keep) {
            if *kept {
                painter.galley(rect.min, galley, w.colour);
            }
        }
        keep.iter().filter(|k| !**k).count()
    }
}

/// Which labels to keep: in rank order (the order asked within a rank), each that overlaps none
/// kept before it (touching is no overlap).
pub fn declutter(labels: &[(LabelRank, Rect)]) -> Vec<bool> {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by_key(|&i| labels[i].0);
    let mut keep = vec![false; labels.len()];
    let mut kept: Vec<Rect> = Vec::new();
    for i in order {
        let r = labels[i].1.shrink(0.5);
        if !kept.iter().any(|k| k.intersects(r)) {
            kept.push(r);
            keep[i] = true;
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f32, y: f32) -> Rect {
        Rect::from_min_size(Pos2::new(x, y), egui::vec2(40.0, 12.0))
    }

    /// Ten AIS names on one spot keep one; a ring label there keeps its place before them, and a
    /// dangerous target's before all; labels apart all stay.
    #[test]
    fn labels_give_way_in_rank_order_and_only_where_they_overlap() {
        let mut labels: Vec<(LabelRank, Rect)> = (0..10).map(|k| (LabelRank::Ais, at(100.0 + k as f32, 100.0))).collect();
        labels.push((LabelRank::Ring, at(120.0, 105.0)));
        labels.push((LabelRank::Ais, at(300.0, 100.0)));
        let keep = declutter(&labels);
        assert_eq!(keep.iter().filter(|k| **k).count(), 2, "{keep:?}");
        assert!(keep[10] && keep[11], "the ring's label and the AIS name apart: {keep:?}");
        labels.push((LabelRank::Dangerous, at(125.0, 100.0)));
        let keep = declutter(&labels);
        assert!(keep[12] && !keep[10] && keep[11], "{keep:?}");
        // touching edges are no overlap
        assert_eq!(declutter(&[(LabelRank::Ais, at(0.0, 0.0)), (LabelRank::Ais, at(40.0, 0.0))]), [true, true]);
    }
}
