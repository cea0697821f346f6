//! The safe-width corridor of a route in a local plane.
//!
//! Each leg is a straight segment in the [`LocalPlane`] (on legs of a few nautical miles the
//! rhumb line, the great circle and the plane's straight line differ by centimetres). Its
//! rectangle reaches `starboardXTD` to the right of the direction of travel and `portsideXTD`
//! to the left. Each waypoint has a circle so the corridor has no gap on the outside of a turn;
//! its radius is the larger half-width of the narrower adjacent leg, so the circle never reaches
//! further out than the corridor of either leg next to it does.

use super::Route;
use crate::core::geo::{EastNorth, LocalPlane};

/// One leg's rectangle.
#[derive(Debug, Clone, PartialEq)]
pub struct LegBox {
    pub from: EastNorth,
    pub to: EastNorth,
    pub starboard_m: f64,
    pub port_m: f64,
}

/// Where a point lies relative to one leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegOffset {
    /// Index of the leg's end waypoint (leg `i` runs from waypoint `i-1` to `i`).
    pub leg: usize,
    /// Cross-track distance, metres, positive to starboard of the leg's direction.
    pub xtd_m: f64,
    /// Fraction along the leg of the point's foot (unclamped).
    pub along: f64,
}

impl LegBox {
    fn len_dir(&self) -> (f64, EastNorth) {
        let d = self.to - self.from;
        let l = d.norm_m();
        (l, if l > 0.0 { d * (1.0 / l) } else { EastNorth::new(0.0, 1.0) })
    }

    /// Offset of `p` from this leg's line.
    pub fn offset(&self, p: EastNorth, leg: usize) -> LegOffset {
        let (l, u) = self.len_dir();
        let r = p - self.from;
        let along_m = r.east_m * u.east_m + r.north_m * u.north_m;
        // starboard is to the right of travel: (u.north, -u.east)
        let xtd_m = r.east_m * u.north_m - r.north_m * u.east_m;
        LegOffset {
            leg,
            xtd_m,
            along: if l > 0.0 { along_m / l } else { 0.0 },
        }
    }

    pub fn contains(&self, p: EastNorth) -> bool {
        let o = self.offset(p, 0);
        (0.0..=1.0).contains(&o.along) && o.xtd_m <= self.starboard_m && -o.xtd_m <= self.port_m
    }

    /// Corners in order: from-port, to-port, to-starboard, from-starboard.
    pub fn corners(&self) -> [EastNorth; 4] {
        let (_, u) = self.len_dir();
        let stbd = EastNorth::new(u.north_m, -u.east_m);
        [
            self.from + stbd * -self.port_m,
            self.to + stbd * -self.port_m,
            self.to + stbd * self.starboard_m,
            self.from + stbd * self.starboard_m,
        ]
    }
}

/// The radius of waypoint `i`'s circle from the legs' (starboard, port) half-widths: the larger
/// half-width of the narrower adjacent leg (0 without legs).
pub fn waypoint_circle_m(legs: &[(f64, f64)], i: usize) -> f64 {
    let adjacent = [i.checked_sub(1).and_then(|j| legs.get(j)), legs.get(i)];
    let r = adjacent.into_iter().flatten().map(|(s, p)| s.max(*p)).fold(f64::INFINITY, f64::min);
    if r.is_finite() { r } else { 0.0 }
}

/// The corridor of a whole route.
#[derive(Debug, Clone, PartialEq)]
pub struct Corridor {
    pub legs: Vec<LegBox>,
    /// Waypoint centres and circle radii, metres.
    pub circles: Vec<(EastNorth, f64)>,
}

impl Corridor {
    pub fn new(route: &Route, plane: &LocalPlane) -> Self {
        let pts: Vec<EastNorth> = route.waypoints.iter().map(|w| plane.to_local(w.position)).collect();
        let legs: Vec<LegBox> = (1..pts.len())
            .map(|i| {
                let (s, p) = route.leg_xtd_m(i);
                LegBox {
                    from: pts[i - 1],
                    to: pts[i],
                    starboard_m: s,
                    port_m: p,
                }
            })
            .collect();
        let circles = pts
            .iter()
            .enumerate()
            .map(|(i, &c)| (c, waypoint_circle_m(&legs.iter().map(|l| (l.starboard_m, l.port_m)).collect::<Vec<_>>(), i)))
            .collect();
        Corridor { legs, circles }
    }

    pub fn contains(&self, p: EastNorth) -> bool {
        self.legs.iter().any(|l| l.contains(p)) || self.circles.iter().any(|(c, r)| (p - *c).norm_m() <= *r)
    }

    /// The offset from the nearest leg (by distance to the segment).
    pub fn nearest_leg(&self, p: EastNorth) -> Option<LegOffset> {
        self.legs
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let o = l.offset(p, i + 1);
                let t = o.along.clamp(0.0, 1.0);
                let foot = l.from + (l.to - l.from) * t;
                ((p - foot).norm_m(), o)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, o)| o)
    }
}
