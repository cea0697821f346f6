//! Target trails: where each shown target (and own ship) has been, kept by the display for as
//! long as the trails are set to (30 s … 12 min, continuous up to an hour), drawn true (where the
//! target was on the ground) or relative (where it was from own ship, as relative motion shows
//! it). The tracker keeps only its last plots; the trails are the display's.

use crate::core::ata::FrameChange;
use crate::core::geo::EastNorth;
use crate::core::picture::Picture;
use crate::core::radar::trails::TrailReference;
use crate::core::sensors::UtcTime;
use std::collections::{BTreeMap, VecDeque};

/// The longest a continuous trail is kept, seconds.
pub const CONTINUOUS_S: f64 = 3600.0;

#[derive(Debug, Clone, Default)]
pub struct TargetTrails {
    targets: BTreeMap<u32, VecDeque<(UtcTime, EastNorth)>>,
    own: VecDeque<(UtcTime, EastNorth)>,
}

fn keep(trail: &mut VecDeque<(UtcTime, EastNorth)>, t: UtcTime, p: EastNorth) {
    if trail.back().is_none_or(|(last, _)| *last < t) {
        trail.push_back((t, p));
    }
    while trail.front().is_some_and(|(first, _)| t.seconds_since(*first) > CONTINUOUS_S) {
        trail.pop_front();
    }
}

impl TargetTrails {
    /// Takes this frame's targets and own ship (in the display's frame).
    pub fn follow(&mut self, pic: &Picture, own: EastNorth) {
        let Some(now) = pic.time else { return };
        keep(&mut self.own, now, own);
        for t in &pic.targets.targets {
            keep(self.targets.entry(t.track.id).or_default(), t.track.time, t.track.position);
        }
        self.targets.retain(|id, _| pic.targets.targets.iter().any(|t| t.track.id == *id));
    }

    /// The trails moved into the tracks' new frame, as the tracks were (own ship's too: off the
    /// chart it stays at the antenna).
    pub fn reframe(&mut self, change: &FrameChange) {
        for trail in self.targets.values_mut().chain(std::iter::once(&mut self.own)) {
            for (t, p) in trail.iter_mut() {
                *p = change.place(*t, *p);
            }
        }
    }

    pub fn clear(&mut self) {
        self.targets.clear();
        self.own.clear();
    }

    /// Own ship's place at `t` (the nearest kept sample).
    fn own_at(&self, t: UtcTime) -> Option<EastNorth> {
        let i = self.own.partition_point(|(s, _)| *s < t);
        [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|k| self.own.get(k))
            .min_by(|a, b| a.0.seconds_since(t).abs().total_cmp(&b.0.seconds_since(t).abs()))
            .map(|(_, p)| *p)
    }

    /// Target `id`'s trail over the last `span_s` before `now`, as points in the frame: true, or
    /// relative (each past place moved by what own ship has moved since, so it is drawn where
    /// it was from own ship).
    pub fn trail(&self, id: u32, now: UtcTime, span_s: f64, reference: TrailReference, own_now: EastNorth) -> Vec<EastNorth> {
        let Some(trail) = self.targets.get(&id) else { return Vec::new() };
        trail
            .iter()
            .filter(|(t, _)| now.seconds_since(*t) <= span_s)
            .filter_map(|(t, p)| match reference {
                TrailReference::True => Some(*p),
                TrailReference::Relative => self.own_at(*t).map(|o| own_now + (*p - o)),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn true_trails_are_where_it_was_and_relative_ones_where_it_was_from_own_ship() {
        let t0 = UtcTime::from_seconds(1_780_000_000.0);
        let mut trails = TargetTrails::default();
        // own ship north at 5 m/s, the target still at (1000, 1000)
        for k in 0..100 {
            let t = t0.plus_seconds(k as f64 * 2.5);
            keep(&mut trails.own, t, EastNorth::new(0.0, 5.0 * 2.5 * k as f64));
            keep(trails.targets.entry(7).or_default(), t, EastNorth::new(1000.0, 1000.0));
        }
        let now = t0.plus_seconds(99.0 * 2.5);
        let own_now = EastNorth::new(0.0, 5.0 * 2.5 * 99.0);
        let tr = trails.trail(7, now, 60.0, TrailReference::True, own_now);
        assert_eq!(tr.len(), 25, "a minute of 2.5 s scans");
        assert!(
            tr.iter().all(|p| (*p - EastNorth::new(1000.0, 1000.0)).norm_m() < 1e-9),
            "a still target: its true trail is a point"
        );
        let rel = trails.trail(7, now, 60.0, TrailReference::Relative, own_now);
        // relative: it was further north of own ship's place a minute ago: drawn ahead of it, a
        // line 300 m long along own ship's course
        let (first, last) = (rel[0], *rel.last().unwrap());
        assert!((last - EastNorth::new(1000.0, 1000.0)).norm_m() < 1e-9);
        assert!(
            ((first - last).north_m - 5.0 * 2.5 * 24.0).abs() < 1e-6 && (first - last).east_m.abs() < 1e-9,
            "{first:?} {last:?}"
        );
    }

    /// Going from the radar's own frame onto the chart: a still target's trail, gathered head
    /// up while own ship steamed north at 5 m/s on 090° (the bow east), is a point on the chart
    /// afterwards, where the target is.
    #[test]
    fn trails_move_into_the_new_frame_with_the_tracks() {
        use crate::core::ata::OwnMotion;
        let t0 = UtcTime::from_seconds(1_780_000_000.0);
        let mut trails = TargetTrails::default();
        // head up: the target (1000 m east, 1000 m north of own ship's place at t0 on the
        // chart) is off the port bow, coming nearer along the bow-up frame's x axis
        for k in 0..10 {
            let t = t0.plus_seconds(k as f64 * 2.5);
            let moved_m = 12.5 * k as f64;
            keep(&mut trails.own, t, EastNorth::default());
            keep(trails.targets.entry(7).or_default(), t, EastNorth::new(-1000.0 + moved_m, 1000.0));
        }
        let at = t0.plus_seconds(9.0 * 2.5);
        let own_at = OwnMotion {
            position: EastNorth::new(0.0, 12.5 * 9.0),
            velocity: EastNorth::new(0.0, 5.0),
        };
        trails.reframe(&FrameChange {
            at,
            turn_deg: 90.0,
            own_before: OwnMotion::default(),
            own_after: own_at,
        });
        let tr = trails.trail(7, at, 60.0, TrailReference::True, own_at.position);
        assert_eq!(tr.len(), 10);
        for p in &tr {
            assert!((*p - EastNorth::new(1000.0, 1000.0)).norm_m() < 1e-6, "{p:?}");
        }
        let own = trails.own_at(t0).unwrap();
        assert!(own.norm_m() < 1e-6, "own ship's trail on the chart too: {own:?}");
    }
}
