//! The chart view: the navigator's pan, zoom and click, then the layers, bottom to top —
//! land and coastline, the route and its corridor, the route monitor's areas, the radar fix's
//! overlay, the radar sweep (GPU) with its rings, own ship, radar and AIS targets.
//!
//! Each layer is a function of the Picture and a [`Layer`] (painter, view, plane, palette) in a
//! file of its own; nothing here changes the session.

mod fix;
mod land;
mod monitor;
mod own_ship;
mod radar;
mod route;
mod targets;

pub use fix::FixTextures;
pub use land::ChartGeometry;

use super::RANGE_SCALES;
use super::app::LookoutApp;
use super::palette::Palette;
use super::view::ChartView;
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane, NM_M};
use crate::core::picture::Picture;
use crate::core::sensors::Command;
use egui::{Align2, FontId, Painter, Pos2, Sense, vec2};

/// What every layer draws with.
pub struct Layer<'a> {
    pub painter: &'a Painter,
    pub view: ChartView,
    pub plane: LocalPlane,
    pub pal: Palette,
}

impl Layer<'_> {
    /// A position on the screen.
    pub fn screen(&self, p: LatLon) -> Pos2 {
        self.view.to_screen(self.plane.to_local(p))
    }
}

impl LookoutApp {
    /// Pan, zoom and click; then every layer.
    pub(super) fn chart_ui(&mut self, ui: &mut egui::Ui, pic: &Picture) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        let first_frame = self.view.rect.width() as i32 == 800 && self.view.rect.min == Pos2::ZERO;
        self.view.rect = rect;
        if first_frame {
            self.view.fit_radius(RANGE_SCALES[self.range_idx].range_nm * NM_M);
        }
        // no plane until there is a chart or a position: nothing is drawn in it then
        let plane = pic.plane.unwrap_or_else(|| LocalPlane::new(LatLon::new(0.0, 0.0)));
        let on_chart = pic.radar.frame.on_chart();
        // the radar's own frame (no position or no heading): the antenna at the origin
        let own = if on_chart {
            pic.own_ship.position.map(|p| plane.to_local(p))
        } else {
            Some(EastNorth::default())
        };
        self.navigate(ui, &resp, rect, plane, on_chart);
        if self.follow {
            if let Some(p) = own {
                self.view.centre = p;
            }
        }
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, self.palette.sea);
        let layer = Layer {
            painter: &painter,
            view: self.view,
            plane,
            pal: self.palette,
        };
        if on_chart {
            land::draw(&layer, &self.geometry);
            if let Some(chart) = &pic.chart {
                route::draw(&layer, chart);
            }
            monitor::draw(&layer, pic);
            fix::draw(&layer, pic, ui.ctx(), &mut self.fix_textures);
        }
        let range = RANGE_SCALES[self.range_idx];
        if let Some(own) = own {
            let antenna = layer.view.to_screen(own);
            if let (Some(uploads), true) = (self.radar.as_mut(), self.show_radar) {
                radar::sweep(&layer, pic, antenna, rect, uploads);
            }
            radar::rings(&layer, pic, own, antenna, range);
            own_ship::draw(&layer, pic, own, antenna, range.range_nm);
            let own_v = EastNorth::from_polar(pic.own_ship.sog_kn.unwrap_or(0.0) * KN_MS, pic.own_ship.cog_deg.unwrap_or(0.0));
            let flash_on = (ui.input(|i| i.time) * 2.0) as i64 % 2 == 0 || self.fixed_step_s.is_some();
            targets::draw_targets(&layer, pic, own, own_v, &self.target_settings, flash_on);
            targets::draw_ais(&layer, pic, own_v, &self.target_settings, flash_on);
        }
        self.footer(&layer, pic, rect);
    }

    fn navigate(&mut self, ui: &egui::Ui, resp: &egui::Response, rect: egui::Rect, plane: LocalPlane, on_chart: bool) {
        if resp.dragged() {
            self.view.pan(resp.drag_delta());
            self.follow = false;
        }
        if resp.clicked() {
            if let Some(at) = resp.interact_pointer_pos() {
                let p = self.view.to_plane(at);
                self.clicked.push(if on_chart {
                    Command::AcquireAt { position: plane.to_latlon(p) }
                } else {
                    Command::AcquireAtOffset {
                        east_m: p.east_m,
                        north_m: p.north_m,
                    }
                });
            }
        }
        if resp.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let f = (scroll as f64 / 300.0).exp() * zoom as f64;
            if (f - 1.0).abs() > 1e-4 {
                let at = ui.input(|i| i.pointer.hover_pos()).unwrap_or(rect.center());
                self.view.zoom_at(f, at);
            }
        }
    }

    fn footer(&self, layer: &Layer<'_>, pic: &Picture, rect: egui::Rect) {
        if self.radar.is_none() {
            layer.painter.text(
                rect.left_bottom() + vec2(8.0, -8.0),
                Align2::LEFT_BOTTOM,
                "radar layer needs the wgpu renderer",
                FontId::proportional(12.0),
                layer.pal.warning,
            );
        }
        let credit = match &pic.chart {
            Some(c) if pic.radar.frame.on_chart() => c.attribution.as_str(),
            Some(_) => "Chart not drawn: the radar has no heading or no position · not for navigation",
            None => "No chart for this voyage · not for navigation",
        };
        layer.painter.text(
            rect.right_bottom() + vec2(-6.0, -4.0),
            Align2::RIGHT_BOTTOM,
            credit,
            FontId::proportional(10.0),
            layer.pal.text,
        );
    }
}
