//! The chart view: which part of the display's plane is on screen, at what scale, turned so that
//! `up_deg` (north up, head up or course up) points to the top, and where own ship sits on it in
//! relative and true motion.

use crate::core::geo::EastNorth;
use egui::{Pos2, Rect, Vec2, vec2};

/// A view of the local plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartView {
    /// Plane point at the centre of the chart rectangle.
    pub centre: EastNorth,
    pub metres_per_point: f64,
    pub rect: Rect,
    /// The frame bearing at the top of the screen, degrees (0: north up).
    pub up_deg: f64,
}

impl ChartView {
    pub fn new(centre: EastNorth, metres_per_point: f64, rect: Rect) -> ChartView {
        ChartView {
            centre,
            metres_per_point,
            rect,
            up_deg: 0.0,
        }
    }

    /// A plane vector as a screen vector (y down).
    pub fn to_screen_vec(&self, d: EastNorth) -> Vec2 {
        let (s, c) = self.up_deg.to_radians().sin_cos();
        let k = 1.0 / self.metres_per_point;
        let x = d.east_m * c - d.north_m * s;
        let up = d.east_m * s + d.north_m * c;
        vec2((x * k) as f32, (-up * k) as f32)
    }

    /// A screen vector (y down) as a plane vector.
    pub fn to_plane_vec(&self, v: Vec2) -> EastNorth {
        let (s, c) = self.up_deg.to_radians().sin_cos();
        let (x, up) = (v.x as f64 * self.metres_per_point, -v.y as f64 * self.metres_per_point);
        EastNorth::new(x * c + up * s, -x * s + up * c)
    }

    pub fn to_screen(&self, p: EastNorth) -> Pos2 {
        self.rect.center() + self.to_screen_vec(p - self.centre)
    }

    pub fn to_plane(&self, s: Pos2) -> EastNorth {
        self.centre + self.to_plane_vec(s - self.rect.center())
    }

    /// A frame bearing as a screen angle from straight up, clockwise, radians.
    pub fn screen_angle(&self, bearing_deg: f64) -> f32 {
        (bearing_deg - self.up_deg).to_radians() as f32
    }

    /// Moves the view by a screen drag.
    pub fn pan(&mut self, delta: Vec2) {
        self.centre = self.centre + self.to_plane_vec(-delta);
    }

    /// Zooms by `factor` (> 1 zooms in) keeping the plane point under `at` fixed.
    pub fn zoom_at(&mut self, factor: f64, at: Pos2) {
        let before = self.to_plane(at);
        self.metres_per_point = (self.metres_per_point / factor).clamp(0.5, 2000.0);
        let after = self.to_plane(at);
        self.centre = self.centre + (before - after);
    }

    /// Sets the scale so that `radius_m` fills most of the shorter side.
    pub fn fit_radius(&mut self, radius_m: f64) {
        self.metres_per_point = radius_m / (self.radius_points() as f64 * 0.92);
    }

    /// Half the shorter side, points: the radius the off-centring is a fraction of.
    pub fn radius_points(&self) -> f32 {
        0.5 * self.rect.width().min(self.rect.height()).max(50.0)
    }

    /// Centres the view so that plane point `p` is drawn at `at`.
    pub fn place(&mut self, p: EastNorth, at: Pos2) {
        self.centre = p - self.to_plane_vec(at - self.rect.center());
    }

    /// Own ship's screen place for an off-centring of `fraction` of the radius (right, up).
    pub fn off_centre_point(&self, fraction: [f64; 2]) -> Pos2 {
        let r = self.radius_points();
        self.rect.center() + vec2(fraction[0] as f32 * r, -fraction[1] as f32 * r)
    }

    /// The plane's bounding box of what is on screen (for culling).
    pub fn visible_bounds(&self) -> (EastNorth, EastNorth) {
        let r = self.rect;
        let corners = [r.left_top(), r.right_top(), r.left_bottom(), r.right_bottom()].map(|c| self.to_plane(c));
        let lo = corners.iter().fold(EastNorth::new(f64::MAX, f64::MAX), |a, p| {
            EastNorth::new(a.east_m.min(p.east_m), a.north_m.min(p.north_m))
        });
        let hi = corners.iter().fold(EastNorth::new(f64::MIN, f64::MIN), |a, p| {
            EastNorth::new(a.east_m.max(p.east_m), a.north_m.max(p.north_m))
        });
        (lo, hi)
    }
}

/// True motion: own ship moves over a still picture until it reaches
/// [`TRUE_MOTION_RESET_FRACTION`] of the radius from the centre; the picture then resets so that
/// own ship is that far from the centre on the side it came from (astern along its course), and
/// crosses the screen again.
pub const TRUE_MOTION_RESET_FRACTION: f64 = 0.75;

/// Where true motion puts the view: `None` to leave it, or the new centre after a reset (also
/// when the view is first put on own ship and it is off the screen).
pub fn true_motion_reset(view: &ChartView, own: EastNorth, course_deg: Option<f64>) -> Option<EastNorth> {
    let r = view.radius_points();
    let off = view.to_screen(own) - view.rect.center();
    if off.length() <= TRUE_MOTION_RESET_FRACTION as f32 * r {
        return None;
    }
    let astern = view.screen_angle(course_deg.unwrap_or(view.up_deg) + 180.0);
    let at = view.rect.center() + vec2(astern.sin(), -astern.cos()) * (TRUE_MOTION_RESET_FRACTION as f32 * r * 0.98);
    let mut v = *view;
    v.place(own, at);
    Some(v.centre)
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::pos2;

    fn view() -> ChartView {
        ChartView::new(
            EastNorth::new(100.0, 200.0),
            10.0,
            Rect::from_min_size(pos2(0.0, 0.0), egui::vec2(800.0, 600.0)),
        )
    }

    #[test]
    fn screen_and_plane_round_trip_and_zoom_keeps_the_point() {
        let mut v = view();
        let p = EastNorth::new(1100.0, -300.0);
        let s = v.to_screen(p);
        assert_eq!(s, pos2(500.0, 350.0));
        assert!((v.to_plane(s) - p).norm_m() < 1e-6);
        v.zoom_at(2.0, s);
        assert!((v.to_plane(s) - p).norm_m() < 1e-3);
        assert_eq!(v.metres_per_point, 5.0);
    }

    /// Head up on 090: east is up, north is to the left; a bearing's screen angle is the bearing
    /// less the heading; the round trip and the pan hold turned too.
    #[test]
    fn a_turned_view_puts_the_up_bearing_at_the_top() {
        let mut v = view();
        v.up_deg = 90.0;
        let c = v.rect.center();
        let east = v.to_screen(v.centre + EastNorth::new(1000.0, 0.0));
        assert!((east - (c + vec2(0.0, -100.0))).length() < 1e-3, "{east:?}");
        let north = v.to_screen(v.centre + EastNorth::new(0.0, 1000.0));
        assert!((north - (c + vec2(-100.0, 0.0))).length() < 1e-3, "{north:?}");
        for up in [0.0, 37.5, 90.0, 200.0, 359.0] {
            v.up_deg = up;
            let p = EastNorth::new(-1234.0, 987.0);
            assert!((v.to_plane(v.to_screen(p)) - p).norm_m() < 1e-3);
            let at = v.to_screen(v.centre + EastNorth::from_polar(1000.0, 123.0));
            let a = v.screen_angle(123.0);
            assert!((at - (c + vec2(a.sin(), -a.cos()) * 100.0)).length() < 1e-3);
            let before = v.to_plane(pos2(10.0, 10.0));
            v.pan(vec2(30.0, -20.0));
            assert!((v.to_plane(pos2(40.0, -10.0)) - before).norm_m() < 1e-3, "the dragged point follows the mouse");
        }
    }

    #[test]
    fn own_ship_is_placed_off_centre_and_true_motion_resets_astern() {
        let mut v = view();
        v.up_deg = 30.0;
        let own = EastNorth::new(5000.0, 5000.0);
        let at = v.off_centre_point([0.0, -0.5]);
        v.place(own, at);
        assert!((v.to_screen(own) - at).length() < 1e-3);
        assert!(true_motion_reset(&v, own, Some(30.0)).is_none(), "half the radius: no reset");
        // steaming on 030 (straight up here) to 80 % of the radius: reset to 75 % astern
        let ahead = own + EastNorth::from_polar(0.8 * 300.0 * 10.0, 30.0) + EastNorth::from_polar(0.5 * 300.0 * 10.0, 30.0);
        let c = true_motion_reset(&v, ahead, Some(30.0)).expect("reset at the edge");
        v.centre = c;
        let s = v.to_screen(ahead) - v.rect.center();
        assert!(
            (s.length() - 0.735 * 300.0).abs() < 1.0 && s.y > 0.0 && s.x.abs() < 1.0,
            "{s:?}: astern, below the centre"
        );
    }
}
