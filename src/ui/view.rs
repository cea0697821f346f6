//! The chart view: which part of the local plane is on screen, at what scale.

use crate::core::geo::EastNorth;
use egui::{Pos2, Rect, Vec2, pos2};

/// North-up view of the local plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChartView {
    /// Plane point at the centre of the chart rectangle.
    pub centre: EastNorth,
    pub metres_per_point: f64,
    pub rect: Rect,
}

impl ChartView {
    pub fn to_screen(&self, p: EastNorth) -> Pos2 {
        let c = self.rect.center();
        let k = 1.0 / self.metres_per_point;
        pos2(
            c.x + ((p.east_m - self.centre.east_m) * k) as f32,
            c.y - ((p.north_m - self.centre.north_m) * k) as f32,
        )
    }

    pub fn to_plane(&self, s: Pos2) -> EastNorth {
        let c = self.rect.center();
        EastNorth::new(
            self.centre.east_m + (s.x - c.x) as f64 * self.metres_per_point,
            self.centre.north_m - (s.y - c.y) as f64 * self.metres_per_point,
        )
    }

    /// Moves the view by a screen drag.
    pub fn pan(&mut self, delta: Vec2) {
        self.centre = EastNorth::new(
            self.centre.east_m - delta.x as f64 * self.metres_per_point,
            self.centre.north_m + delta.y as f64 * self.metres_per_point,
        );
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
        let half = 0.5 * self.rect.width().min(self.rect.height()).max(50.0) as f64;
        self.metres_per_point = radius_m / (half * 0.92);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn screen_and_plane_round_trip_and_zoom_keeps_the_point() {
        let mut v = ChartView {
            centre: EastNorth::new(100.0, 200.0),
            metres_per_point: 10.0,
            rect: Rect::from_min_size(pos2(0.0, 0.0), egui::vec2(800.0, 600.0)),
        };
        let p = EastNorth::new(1100.0, -300.0);
        let s = v.to_screen(p);
        assert_eq!(s, pos2(500.0, 350.0));
        assert!((v.to_plane(s) - p).norm_m() < 1e-6);
        v.zoom_at(2.0, s);
        assert!((v.to_plane(s) - p).norm_m() < 1e-3);
        assert_eq!(v.metres_per_point, 5.0);
    }
}
