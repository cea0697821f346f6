//! The chart view: the navigator's pan, zoom and click, then the layers, bottom to top —
//! land and coastline, the route and its corridor, the route monitor's areas, the radar fix's
//! overlay, the radar sweep (GPU) with its rings, own ship, radar and AIS targets.
//!
//! The view turns for head up and course up and follows own ship in relative motion, or lets it
//! cross the screen in true motion; every layer draws through the same view, so the picture,
//! the chart, the targets and the tools turn and move together.
//!
//! Each layer is a function of the Picture and a [`Layer`] (painter, view, plane, palette) in a
//! file of its own; nothing here changes the session.

mod enc;
mod enc_gpu;
mod enc_symbols;
mod fix;
mod inspect;
mod labels;
mod land;
mod monitor;
mod own_ship;
mod radar;
mod route;
mod targets;
mod tools;

pub use enc::EncChart;
pub use fix::FixTextures;
pub use land::ChartGeometry;
pub use tools::trial_targets;

use super::RANGE_SCALES;
use super::app::LookoutApp;
use super::palette::Palette;
use super::tools::{Selected, Tool};
use super::view::ChartView;
use super::view::true_motion_reset;
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane, NM_M};
use crate::core::picture::{Picture, RadarFrame};
use crate::core::radar::trails::TrailReference;
use crate::core::radar_tools::{Motion, Orientation, Origin, OwnFrame, shown_orientation, up_bearing};
use crate::core::sensors::Command;
use egui::{Align2, FontId, Painter, Pos2, Sense, vec2};

/// The plane positions are drawn in: the picture's, or, before it has one (no chart, no
/// position yet), any — nothing is placed in it then.
pub fn display_plane(pic: &Picture) -> LocalPlane {
    pic.plane.unwrap_or_else(|| LocalPlane::new(LatLon::new(0.0, 0.0)))
}

/// Own ship in the display's frame: on the chart when the picture has a position and heading,
/// else the antenna at the origin of the radar's own frame.
pub fn own_frame(pic: &Picture, plane: LocalPlane) -> Option<OwnFrame> {
    let (position, bow_deg) = match pic.radar.frame {
        RadarFrame::Chart => (pic.own_ship.position.map(|p| plane.to_local(p))?, pic.own_ship.heading_deg),
        RadarFrame::NorthUpRelative => (EastNorth::default(), pic.own_ship.heading_deg),
        RadarFrame::HeadUpRelative => (EastNorth::default(), Some(0.0)),
    };
    Some(OwnFrame {
        position,
        bow_deg,
        north_up: pic.radar.frame != RadarFrame::HeadUpRelative,
    })
}

/// Own ship's velocity over the ground, as the vectors use it (zero when unknown).
pub fn own_velocity(pic: &Picture) -> EastNorth {
    EastNorth::from_polar(pic.own_ship.sog_kn.unwrap_or(0.0) * KN_MS, pic.own_ship.cog_deg.unwrap_or(0.0))
}

/// A radar target's velocity relative to own ship. In the radar's own frame (no position or no
/// heading) the tracks' velocities already are relative: own ship's motion is not taken off again.
pub fn relative_velocity(frame: RadarFrame, track_velocity: EastNorth, own_velocity: EastNorth) -> EastNorth {
    if frame.motion_relative() {
        track_velocity
    } else {
        track_velocity - own_velocity
    }
}

/// "R " before a course or speed that is relative to own ship (the radar's own frame), and a
/// bearing relative to the bow when there is no heading; nothing when it is true.
pub fn relative_prefix(frame: RadarFrame, bearing: bool) -> &'static str {
    let relative = if bearing { frame.bearings_relative() } else { frame.motion_relative() };
    if relative { "R " } else { "" }
}

/// The shown radar target or AIS target drawn within 14 points of `at`, the nearest.
fn target_at(pic: &Picture, view: &ChartView, at: Pos2, plane: LocalPlane, on_chart: bool) -> Option<Selected> {
    let radar = pic
        .targets
        .targets
        .iter()
        .map(|t| (view.to_screen(t.track.position).distance(at), Selected::Track(t.track.id)));
    let ais = pic.ais.iter().filter(|_| on_chart).filter_map(|a| {
        a.position
            .map(|p| (view.to_screen(plane.to_local(p)).distance(at), Selected::Ais(a.target.mmsi)))
    });
    radar.chain(ais).filter(|(d, _)| *d < 14.0).min_by(|a, b| a.0.total_cmp(&b.0)).map(|(_, s)| s)
}

/// Echoes from this strength leave a trail: well above the display's threshold (35), so that
/// sea clutter, a different speckle every scan, does not fill the screen with trails in a few
/// minutes while ships and land do leave them.
const TRAIL_THRESHOLD: u8 = 128;

/// What every layer draws with.
pub struct Layer<'a> {
    pub painter: &'a Painter,
    /// For the readouts drawn as labels over the chart.
    pub ctx: Option<&'a egui::Context>,
    pub view: ChartView,
    pub plane: LocalPlane,
    pub pal: Palette,
    /// Labels the layers ask for, placed together at the end (`labels.rs`).
    pub labels: labels::Labels,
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
        let plane = display_plane(pic);
        let on_chart = pic.radar.frame.on_chart();
        let frame = own_frame(pic, plane);
        self.frame_changed(pic);
        if let Some(f) = &frame {
            self.orient_and_place(pic, f);
        }
        self.navigate(ui, &resp, plane, on_chart, frame.as_ref());
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, self.palette.sea);
        let layer = Layer {
            painter: &painter,
            ctx: Some(ui.ctx()),
            view: self.view,
            plane,
            pal: self.palette,
            labels: labels::Labels::default(),
        };
        if on_chart {
            match self.geometry.enc.as_mut() {
                Some(enc) => {
                    let mariner = crate::ui::panels::chart_settings::shown(&self.view_settings.chart, pic);
                    enc.on_gpu = self.radar.is_some() && !self.geometry.enc_on_cpu;
                    enc.follow(plane, &mariner, enc::scale_of(self.view.metres_per_point));
                    enc::draw_under(&layer, enc, &mariner);
                }
                None => land::draw(&layer, &self.geometry),
            }
            if let Some(chart) = &pic.chart {
                route::draw(&layer, chart);
            }
            monitor::draw(&layer, pic);
            fix::draw(&layer, pic, ui.ctx(), &mut self.fix_textures);
        }
        let range = RANGE_SCALES[self.range_idx];
        if let Some(f) = frame {
            self.own_layers(ui, &layer, pic, f, range);
        }
        layer.labels.paint(&painter);
        self.footer(&layer, pic, rect);
    }

    /// The radar, rings, own ship, targets and the operator's tools, around own ship.
    fn own_layers(&mut self, ui: &egui::Ui, layer: &Layer<'_>, pic: &Picture, f: OwnFrame, range: crate::ui::RangeScale) {
        let own = f.position;
        let antenna = layer.view.to_screen(own);
        self.update_display_controls(pic);
        self.follow_trails(pic, own);
        let trails = self.trail_span_s().map(|span_s| radar::TrailsShown {
            grid: &self.trails,
            span_s,
            own,
        });
        let rain_cells = if self.controls_in_radar() {
            0
        } else {
            self.view_settings.controls.rain_cells()
        };
        if let (Some(uploads), true) = (self.radar.as_mut(), self.show_radar) {
            let controls = radar::DisplayControls {
                thresholds: &self.display_thresholds.0,
                rain_cells,
            };
            radar::sweep(layer, pic, antenna, uploads, trails, controls);
        }
        if let (Some(enc), true) = (&self.geometry.enc, pic.radar.frame.on_chart()) {
            enc::draw_over(layer, enc, &crate::ui::panels::chart_settings::shown(&self.view_settings.chart, pic));
        }
        radar::rings(layer, pic, own, antenna, range, self.view_settings.range_rings);
        let shown = own_ship::Shown {
            heading_line: !self.tools.heading_line_hidden,
            bow_deg: f.bow_deg,
        };
        own_ship::draw(layer, pic, own, antenna, range.range_nm, shown);
        let own_v = own_velocity(pic);
        let flash_on = self.flash_on(ui);
        self.target_trails.follow(pic, own);
        let trails = self.trail_span_s().map(|span_s| targets::Trails {
            store: &self.target_trails,
            span_s,
            reference: self.view_settings.trails,
        });
        targets::draw_targets(layer, pic, (own, own_v), &self.target_settings, trails, flash_on);
        targets::draw_ais(layer, &pic.ais, pic.radar.frame.on_chart(), own_v, &self.target_settings, flash_on);
        if let (true, Some(ins)) = (self.inspector.open, pic.inspection.as_ref()) {
            inspect::draw(layer, ins, self.inspector.selected);
        }
        let input = tools::ToolsInput {
            pic,
            settings: &self.view_settings,
            state: &self.tools,
            own: f,
            own_velocity: own_v,
            range_m: range.range_nm * NM_M,
            vector_min: self.target_settings.vector_min,
        };
        tools::draw(layer, &input);
        let mut status: Vec<String> = self
            .view_settings
            .range_rings
            .then(|| crate::ui::tools::ring_text(range.ring_nm))
            .into_iter()
            .collect();
        if let Some(span_s) = self.trail_span_s() {
            // in the radar's own frame own ship never moves: every trail there is relative
            let true_trails = self.view_settings.trails == TrailReference::True && pic.radar.frame.on_chart();
            let reference = if true_trails { "T" } else { "R" };
            let length = if span_s > 1e8 {
                "continuous".to_string()
            } else {
                format!("{} min", span_s / 60.0)
            };
            status.push(format!("TRAILS {length} {reference}"));
        }
        let at = if self.controls_in_radar() { "in the radar" } else { "on the display" };
        status.push(format!("{} ({at})", self.view_settings.controls.describe()));
        if let (Some(enc), true) = (&self.geometry.enc, pic.radar.frame.on_chart()) {
            status.extend(enc.scale_text(layer.plane.to_latlon(own), layer.view.metres_per_point));
        }
        tools::readouts(layer, &input, &self.orientation_text(pic, &f), &status);
    }

    /// Heading or position came or went: the engine moved the tracks into the new frame (the
    /// selected target is still the same track), and the target trails and the markers carried
    /// with own ship move with them; but the view's centre (chart-plane metres or metres from
    /// the antenna) and, off the chart, a trial manoeuvre (true motion) belong to the old one.
    fn frame_changed(&mut self, pic: &Picture) {
        let now = (pic.radar.frame, pic.radar.frame_changes);
        let Some(seen) = self.shown_frame.replace(now) else { return };
        if seen == now {
            return;
        }
        match pic.radar.last_frame_change.filter(|_| now.1 == seen.1 + 1) {
            Some(change) => {
                self.target_trails.reframe(&change);
                self.view_settings.turn_carried_origins(change.turn_deg);
            }
            // a seek, another recording, changes missed between two frames, or a turn that
            // cannot be told: the trails start again
            None => self.target_trails.clear(),
        }
        if seen.0 == now.0 {
            return;
        }
        self.follow = true;
        if !pic.radar.frame.on_chart() {
            self.tools.trial = None;
        }
    }

    /// The echo trails take the rows written since the last frame; a new reference or frame
    /// (true ↔ relative, chart ↔ the radar's own) starts them again.
    /// A seek back, or another recording, starts them again too.
    fn follow_trails(&mut self, pic: &Picture, own: EastNorth) {
        let frame = pic.radar.frame;
        let back_in_time = matches!((self.trails_frame, pic.time), (Some((_, Some(seen))), Some(now)) if now < seen);
        if self.trails.reference != self.view_settings.trails || self.trails_frame.map(|f| f.0) != Some(frame) || back_in_time {
            self.trails.restart(self.view_settings.trails, pic.radar.range_m);
            // the target trails are moved with a change of frame (above), and drawn in either
            // reference from the same places
            if back_in_time {
                self.target_trails.clear();
            }
        }
        self.trails_frame = Some((frame, pic.time));
        let thresholds: Vec<u8> = self.display_thresholds.0.iter().map(|&t| t.max(TRAIL_THRESHOLD)).collect();
        self.trails.follow(&pic.radar_image, own, &thresholds);
    }

    /// Gain, sea and rain act in the simulated radar itself; on a recording or a live radar, on
    /// the display.
    pub(super) fn controls_in_radar(&self) -> bool {
        matches!(self.mode, crate::ui::Mode::Drill { .. })
    }

    /// The threshold per range cell the sweep and the trails draw over: the display's own in a
    /// drill (the radar applied the controls), else the controls' — worked out again when they
    /// or the radar's range change (and each second besides).
    fn update_display_controls(&mut self, pic: &Picture) {
        let image = &pic.radar_image;
        let controls = self.view_settings.controls;
        let now_s = pic.time.map_or(0.0, |t| t.seconds());
        let (thresholds, key) = &self.display_thresholds;
        let stale = match key {
            Some((c, at, range_m)) => *c != controls || (now_s - at).abs() >= 1.0 || thresholds.len() != image.cells || *range_m != image.range_m,
            None => true,
        };
        if !stale {
            return;
        }
        let thresholds = if self.controls_in_radar() {
            vec![crate::core::radar::controls::DISPLAY_THRESHOLD as u8; image.cells]
        } else {
            controls.display_thresholds(image)
        };
        self.display_thresholds = (thresholds, Some((controls, now_s, image.range_m)));
    }

    /// Where target `id` has been over the last `span_s`, in the display's frame (tests look at
    /// the trails as they are drawn).
    pub fn target_trail(&self, id: u32, span_s: f64) -> Vec<EastNorth> {
        let pic = self.picture();
        let Some(now) = pic.time else { return Vec::new() };
        self.target_trails.trail(id, now, span_s, TrailReference::True, EastNorth::default())
    }

    /// How long echo trails last, seconds, when they are shown.
    pub(super) fn trail_span_s(&self) -> Option<f64> {
        match self.view_settings.echo_trails_min {
            m if m < 0.0 => Some(1e9),
            m if m > 0.0 => Some(m * 60.0),
            _ => None,
        }
    }

    /// "HEAD UP  TRUE MOTION", and why when the chosen one cannot be shown.
    pub(super) fn orientation_text(&self, pic: &Picture, f: &OwnFrame) -> String {
        let shown = shown_orientation(self.view_settings.orientation, f);
        let motion = match self.effective_motion(pic) {
            Motion::True => "TRUE MOTION",
            Motion::Relative => "RELATIVE MOTION",
        };
        let why = match pic.radar.frame {
            RadarFrame::HeadUpRelative => " — no heading",
            RadarFrame::NorthUpRelative => " — no position",
            RadarFrame::Chart if shown != self.view_settings.orientation => " — no heading",
            RadarFrame::Chart => "",
        };
        format!("{}  {motion}{why}", shown.label())
    }

    /// True motion needs the ground: the chart's frame.
    pub(super) fn effective_motion(&self, pic: &Picture) -> Motion {
        if pic.radar.frame.on_chart() {
            self.view_settings.motion
        } else {
            Motion::Relative
        }
    }

    /// Turns the view for the orientation (about own ship, so it does not jump) and keeps own
    /// ship where the motion mode puts it.
    fn orient_and_place(&mut self, pic: &Picture, f: &OwnFrame) {
        let shown = shown_orientation(self.view_settings.orientation, f);
        if shown == Orientation::CourseUp {
            if let Some(t) = pic.time {
                self.course_up.update(t, f.bow_deg);
            }
        }
        let up = up_bearing(shown, f, &self.course_up);
        if (up - self.view.up_deg).abs() > 1e-9 {
            let at = self.view.to_screen(f.position);
            self.view.up_deg = up;
            self.view.place(f.position, at);
        }
        if !self.follow {
            return;
        }
        match self.effective_motion(pic) {
            Motion::Relative => {
                let at = self.view.off_centre_point(self.view_settings.off_centre);
                self.view.place(f.position, at);
            }
            Motion::True => {
                if let Some(c) = true_motion_reset(&self.view, f.position, pic.own_ship.cog_deg.or(f.bow_deg)) {
                    self.view.centre = c;
                }
            }
        }
    }

    fn navigate(&mut self, ui: &egui::Ui, resp: &egui::Response, plane: LocalPlane, on_chart: bool, frame: Option<&OwnFrame>) {
        let chart_plane = on_chart.then_some(&plane);
        let range_m = RANGE_SCALES[self.range_idx].range_nm * NM_M;
        let tolerance_m = 8.0 * self.view.metres_per_point;
        self.tools.cursor = resp.hover_pos().or(resp.interact_pointer_pos()).map(|p| self.view.to_plane(p));
        if resp.drag_started() {
            // where the button went down: the drag starts a few points further on
            let at = ui
                .input(|i| i.pointer.press_origin())
                .or(resp.interact_pointer_pos())
                .map(|p| self.view.to_plane(p));
            self.tools.grab = at
                .zip(frame)
                .and_then(|(p, f)| crate::ui::tools::marker_near(p, &self.view_settings, f, chart_plane, range_m, tolerance_m));
            if self.tools.grab.is_some() {
                self.tools.active = self.tools.grab;
            }
        }
        if resp.drag_stopped() {
            self.tools.grab = None;
        }
        if resp.dragged() {
            match (self.tools.grab, self.tools.cursor, frame) {
                (Some(t), Some(p), Some(f)) => self.set_marker(t, p, f, chart_plane),
                _ => {
                    self.view.pan(resp.drag_delta());
                    self.follow = false;
                }
            }
        }
        if resp.secondary_clicked() {
            if let (Some(t), Some(p), Some(f)) = (self.tools.active, self.tools.cursor, frame) {
                self.set_marker(t, p, f, chart_plane);
            }
        }
        if resp.clicked() {
            if let (Some(at), Some(f)) = (resp.interact_pointer_pos(), frame) {
                self.click(at, f, plane, on_chart);
            }
        }
        if resp.hovered() {
            let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            let f = (scroll as f64 / 300.0).exp() * zoom as f64;
            if (f - 1.0).abs() > 1e-4 {
                let at = ui.input(|i| i.pointer.hover_pos()).unwrap_or(self.view.rect.center());
                self.view.zoom_at(f, at);
            }
        }
    }

    /// A marker put on the cursor (dragged, or a right click).
    fn set_marker(&mut self, t: Tool, p: EastNorth, f: &OwnFrame, plane: Option<&LocalPlane>) {
        crate::ui::tools::ensure(t, &mut self.view_settings, f, RANGE_SCALES[self.range_idx].range_nm);
        match t {
            Tool::Ebl(i) => self.view_settings.ebl[i].point_at(p, f, plane),
            Tool::Vrm(i) => self.view_settings.vrm[i].reach(p, f, plane),
        }
    }

    /// A click: places a marker's origin when asked to, selects the target under the pointer,
    /// or else acquires the echo there.
    fn click(&mut self, at: Pos2, f: &OwnFrame, plane: LocalPlane, on_chart: bool) {
        let p = self.view.to_plane(at);
        if let (Some(ground), Some(t)) = (self.tools.placing_origin.take(), self.tools.active) {
            let origin = if ground && on_chart {
                let ll = plane.to_latlon(p);
                Origin::Ground {
                    lat_deg: ll.lat_deg,
                    lon_deg: ll.lon_deg,
                }
            } else {
                let d = p - f.position;
                Origin::Carried {
                    east_m: d.east_m,
                    north_m: d.north_m,
                }
            };
            match t {
                Tool::Ebl(i) => self.view_settings.ebl[i].origin = origin,
                Tool::Vrm(i) => self.view_settings.vrm[i].origin = origin,
            }
            return;
        }
        if let (true, Some(enc), true) = (self.tools.chart_pick, &self.geometry.enc, on_chart) {
            let here = plane.to_latlon(p);
            self.tools.picked = Some((here, enc.set.features_at(here, 8.0 * self.view.metres_per_point)));
            return;
        }
        let pic = self.picture();
        if let Some(sel) = target_at(&pic, &self.view, at, plane, on_chart) {
            self.tools.selected = Some(sel);
            return;
        }
        self.tools.selected = None;
        self.clicked.push(if on_chart {
            Command::AcquireAt { position: plane.to_latlon(p) }
        } else {
            Command::AcquireAtOffset {
                east_m: p.east_m,
                north_m: p.north_m,
            }
        });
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn own_motion_is_taken_off_only_where_the_tracks_are_true() {
        let (target, own) = (EastNorth::new(3.0, 4.0), EastNorth::new(1.0, -2.0));
        assert_eq!(relative_velocity(RadarFrame::Chart, target, own), EastNorth::new(2.0, 6.0));
        for frame in [RadarFrame::NorthUpRelative, RadarFrame::HeadUpRelative] {
            assert_eq!(relative_velocity(frame, target, own), target, "{frame:?}: already relative");
        }
        assert_eq!(relative_prefix(RadarFrame::Chart, true), "");
        assert_eq!(relative_prefix(RadarFrame::NorthUpRelative, true), "", "north up: bearings are true");
        assert_eq!(relative_prefix(RadarFrame::NorthUpRelative, false), "R ");
        assert_eq!(relative_prefix(RadarFrame::HeadUpRelative, true), "R ");
    }
}
