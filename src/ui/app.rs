//! The app: its mode, the view and the navigator's display settings; each frame it advances
//! the session, draws the panels and the chart, then applies the commands they gave.

use super::chart::{ChartGeometry, FixTextures};
use super::import_job::ImportJob;
use super::palette::{DAY, Palette};
use super::panels::{self, UiCommand};
use super::radar_layer::{PpiResources, RadarUploads};
use super::tools::ToolState;
use super::view::ChartView;
use super::{RANGE_SCALES, install_hangul_font, mode::Mode};
use crate::core::drill::Drill;
use crate::core::geo::{EastNorth, NM_M};
use crate::core::picture::Picture;
use crate::core::radar_tools::{CourseUp, view_file::ViewSettings};
use crate::core::replay::Replay;
use crate::core::sensors::Command;
use crate::live::LiveSession;
use egui::{Pos2, Rect, vec2};
use std::path::Path;

/// Seconds of a replay the inspector re-runs when it opens (48 scans of a 2.5 s radar): enough
/// for a track's birth, confirmation and first misses to be in its history.
pub const INSPECT_RERUN_S: f64 = 120.0;

pub struct LookoutApp {
    pub mode: Mode,
    pub(super) view: ChartView,
    pub(super) range_idx: usize,
    pub paused: bool,
    /// Live and paused: the picture as it was when paused (the session goes on underneath,
    /// taking and recording what arrives).
    held: Option<Picture>,
    pub speed: f64,
    pub(super) follow: bool,
    pub(super) palette: Palette,
    pub(super) radar: Option<RadarUploads>,
    /// Radar overlay shown (the navigator can switch it off to read the chart).
    pub show_radar: bool,
    pub target_settings: panels::targets::TargetSettings,
    pub(super) geometry: ChartGeometry,
    /// Wall-clock cost of the last advance, seconds, and the sim seconds it covered.
    last_cost: (f64, f64),
    pub achieved_speed: f64,
    /// When set, each frame advances exactly this many simulated seconds (tests).
    pub fixed_step_s: Option<f64>,
    /// Commands from clicks on the chart, applied after the frame.
    pub(super) clicked: Vec<Command>,
    /// The radar-fix overlay's textures (current picture blue, earlier voyage's yellow).
    pub(super) fix_textures: Option<FixTextures>,
    /// Why the session's recording (or another sink) stopped.
    pub(super) recording_error: Option<String>,
    /// The recorded or live radar's range the scale was last set for.
    radar_range_shown_m: Option<f64>,
    /// A capture or log being imported to be replayed.
    importing: Option<ImportJob>,
    /// Why the last recording could not be opened, until the navigator dismisses it.
    pub(super) open_error: Option<String>,
    /// The navigator's display choices: orientation, motion, palette, markers (the view file).
    pub view_settings: ViewSettings,
    pub(super) course_up: CourseUp,
    /// The operator's tools between frames.
    pub tools: ToolState,
    /// Where echoes have been (the trails), and the frame they were gathered in.
    pub trails: crate::core::radar::trails::EchoTrails,
    /// The frame the trails were gathered in and the latest time they took.
    pub(super) trails_frame: Option<(crate::core::picture::RadarFrame, Option<crate::core::sensors::UtcTime>)>,
    /// The tracks' frame at the last frame drawn and the engine's count of changes of it.
    pub(super) shown_frame: Option<(crate::core::picture::RadarFrame, u32)>,
    /// Where the shown targets and own ship have been (their trails).
    pub(super) target_trails: super::target_trails::TargetTrails,
    /// A first run's library of earlier voyages, being built behind the drill.
    pub library_job: Option<crate::core::drill::LibraryJob>,
    /// The echo threshold per range cell the display draws over, and the controls and time it
    /// was worked out for.
    pub(super) display_thresholds: (Vec<u8>, Option<(crate::core::radar::controls::PictureControls, f64, f64)>),
    /// The developer's inspector.
    pub inspector: panels::inspector::InspectorState,
}

impl LookoutApp {
    /// The app on a drill.
    pub fn new(cc: &eframe::CreationContext<'_>, drill: Drill) -> Self {
        let mode = Mode::Drill {
            session: drill,
            instructor: false,
            injected: Vec::new(),
        };
        Self::with_mode(cc, mode)
    }

    /// The app on a recorded voyage, with the transport bar.
    pub fn with_replay(cc: &eframe::CreationContext<'_>, replay: Replay) -> Self {
        Self::with_mode(cc, Mode::Replay { session: replay, error: None })
    }

    /// The app on live sensors, with no chart.
    pub fn with_live(cc: &eframe::CreationContext<'_>, session: LiveSession) -> Self {
        Self::with_mode(cc, Mode::Live { session, placed: false })
    }

    /// The inspector's own actions: open or close it, save the moment as a test.
    fn inspector_do(&mut self, c: &UiCommand) {
        match c {
            UiCommand::ToggleInspector => {
                self.inspector.open = !self.inspector.open;
                return self.send_inspector();
            }
            UiCommand::InspectAgain => return self.send_inspector(),
            _ => {}
        }
        let Some(r) = self.mode.replay() else { return };
        let root = self.inspector.moments_root.clone().unwrap_or_else(|| "tests/regressions".into());
        let dir = r.moment_dir_in(&root);
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        self.inspector.saved = Some(match r.save_moment(r.file(), &dir) {
            Ok(m) => format!("saved {:.1} s into {}: add moment!({name}); to tests/regressions.rs", m.at_s, dir.display()),
            Err(e) => format!("not saved: {e:#}"),
        });
    }

    /// Opens the developer's inspector, on `track` if one is named.
    pub fn open_inspector(&mut self, track: Option<u32>) {
        self.inspector.open = true;
        self.inspector.selected = track;
        self.send_inspector();
    }

    /// Tells the engine whether the inspector is open. A replay opening it re-runs the last
    /// [`INSPECT_RERUN_S`] with the reasons on, so the histories begin before the moment.
    fn send_inspector(&mut self) {
        let c = self.inspector.command();
        match (self.inspector.open, &mut self.mode) {
            (true, Mode::Replay { session, error }) => *error = session.rerun_with(INSPECT_RERUN_S, &c).err().map(|e| e.to_string()),
            _ => self.mode.session_mut().command(&c),
        }
        if self.held.is_some() {
            // a held live picture takes the inspector's state, or the window would ask again
            self.held = Some(self.mode.session().picture());
        }
    }

    pub fn set_instructor(&mut self, on: bool) {
        if let Mode::Drill { instructor, .. } = &mut self.mode {
            *instructor = on;
        }
    }

    fn with_mode(cc: &eframe::CreationContext<'_>, mode: Mode) -> Self {
        install_hangul_font(&cc.egui_ctx);
        let pic = mode.session().picture();
        let radar = cc.wgpu_render_state.as_ref().map(|rs| {
            PpiResources::install(rs, pic.radar.spokes as u32, pic.radar.cells as u32);
            crate::ui::enc_layer::EncResources::install(rs);
            RadarUploads::new(pic.radar.spokes as u32, pic.radar.cells as u32)
        });
        let range_nm = pic.radar.range_m / NM_M;
        let default_idx = RANGE_SCALES.iter().position(|r| r.range_nm == super::DEFAULT_RANGE_NM).unwrap_or(0);
        let range_idx = RANGE_SCALES.iter().position(|r| (r.range_nm - range_nm).abs() < 1e-6).unwrap_or(default_idx);
        let start = pic
            .chart
            .as_ref()
            .map_or(EastNorth::new(0.0, 0.0), |c| c.plane.to_local(c.route.waypoints[0].position));
        let view = ChartView::new(start, 10.0, Rect::from_min_size(Pos2::ZERO, vec2(800.0, 600.0)));
        let mut app = LookoutApp {
            mode,
            view,
            range_idx,
            paused: false,
            held: None,
            speed: 1.0,
            follow: true,
            palette: DAY,
            radar,
            show_radar: true,
            target_settings: Default::default(),
            geometry: ChartGeometry::for_chart(pic.chart.as_ref()),
            last_cost: (0.0, 0.0),
            achieved_speed: 0.0,
            fixed_step_s: None,
            clicked: Vec::new(),
            fix_textures: None,
            recording_error: None,
            radar_range_shown_m: None,
            importing: None,
            open_error: None,
            view_settings: ViewSettings::default(),
            course_up: CourseUp::default(),
            tools: ToolState::default(),
            trails: crate::core::radar::trails::EchoTrails::new(Default::default(), pic.radar.range_m),
            trails_frame: None,
            shown_frame: None,
            display_thresholds: (Vec::new(), None),
            inspector: Default::default(),
            library_job: None,
            target_trails: Default::default(),
        };
        app.set_range_command();
        if let Some(storage) = cc.storage {
            app.restore(storage);
        }
        app
    }

    /// The drill's radar takes the range scale; a recorded or live radar is not ours to set, so
    /// there the scale only zooms (and follows the radar's own range, [`Self::follow_radar_range`]).
    pub(super) fn set_range_command(&mut self) {
        if let Mode::Drill { session, .. } = &mut self.mode {
            let range_m = RANGE_SCALES[self.range_idx].range_nm * NM_M;
            session.command(&Command::SetRadarRange { range_m });
        }
    }

    /// A recorded or live radar changed range: the scale that shows its picture, and the view on it.
    fn follow_radar_range(&mut self, pic: &Picture) {
        if matches!(self.mode, Mode::Drill { .. }) || pic.input.spokes == 0 || self.radar_range_shown_m == Some(pic.radar.range_m) {
            return;
        }
        self.radar_range_shown_m = Some(pic.radar.range_m);
        self.range_idx = super::scale_for(pic.radar.range_m);
        self.view.fit_radius(RANGE_SCALES[self.range_idx].range_nm * NM_M);
        self.follow = true;
    }

    /// Replaces the display's session with a recorded voyage.
    pub fn open_replay(&mut self, path: &Path) {
        match Replay::open(path, None) {
            Ok(r) => {
                if let Err(e) = self.mode.finish() {
                    self.recording_error = Some(format!("finishing the recording: {e:#}"));
                }
                self.mode = Mode::Replay { session: r, error: None };
                self.trails_frame = None;
                self.target_trails.clear();
                self.follow = true;
                self.paused = true;
                self.radar_range_shown_m = None;
                self.open_error = None;
            }
            Err(e) => self.open_error = Some(format!("{e:#}")),
        }
    }

    /// Opens any recording: a voyage database at once; a capture or an NMEA log is imported
    /// first (beside it, once) on a thread of its own, with its progress shown, and then replayed.
    pub fn open_recording(&mut self, path: &Path, ctx: &egui::Context) {
        match crate::core::replay::recording_kind(path) {
            Ok(crate::core::replay::RecordingKind::VoyageDb) => self.open_replay(path),
            Ok(_) => {
                self.open_error = None;
                self.importing = Some(ImportJob::start(path, ctx.clone()));
            }
            Err(e) => self.open_error = Some(e.to_string()),
        }
    }

    /// The recording being imported, if any.
    pub fn importing(&self) -> Option<&ImportJob> {
        self.importing.as_ref()
    }

    /// Why the last recording could not be opened.
    pub fn open_error(&self) -> Option<&str> {
        self.open_error.as_deref()
    }

    /// An import that has ended is replayed, or its error shown.
    fn poll_import(&mut self) {
        let Some(done) = self.importing.as_mut().and_then(ImportJob::finished) else {
            return;
        };
        self.importing = None;
        match done {
            Ok(db) => self.open_replay(&db),
            Err(e) => self.open_error = Some(e),
        }
    }

    /// The import's progress, or why opening failed, in a small window over the chart.
    fn open_windows(&mut self, ui: &mut egui::Ui) {
        if let Some(job) = &self.importing {
            let name = job.recording.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            egui::Window::new("Importing").collapsible(false).resizable(false).show(ui.ctx(), |ui| {
                ui.label(format!("{name}: {}", job.describe()));
                match job.fraction() {
                    Some(f) => ui.add(egui::ProgressBar::new(f).show_percentage()),
                    None => ui.add(egui::Spinner::new()),
                };
                ui.label("Kept beside the recording; opened at once next time.");
            });
        }
        let mut dismissed = false;
        if let Some(e) = &self.open_error {
            egui::Window::new("Cannot open the recording")
                .collapsible(false)
                .resizable(false)
                .show(ui.ctx(), |ui| {
                    ui.colored_label(self.palette.warning, e);
                    dismissed = ui.button("OK").clicked();
                });
        }
        if dismissed {
            self.open_error = None;
        }
    }

    /// The chart scale now, metres per point.
    pub fn metres_per_point(&self) -> f64 {
        self.view.metres_per_point
    }

    /// The chart area, in points.
    pub fn chart_rect(&self) -> Rect {
        self.view.rect
    }

    /// A screen point in the display's frame (the chart's plane, or the radar's own).
    pub fn view_to_plane(&self, at: Pos2) -> EastNorth {
        self.view.to_plane(at)
    }

    /// Where a point of the display's frame is drawn, in points.
    pub fn view_to_screen(&self, p: EastNorth) -> Pos2 {
        self.view.to_screen(p)
    }

    /// Where own ship (the antenna) is drawn, in points.
    pub fn own_ship_on_screen(&self) -> Option<Pos2> {
        let pic = self.picture();
        let p = pic.own_ship.position?;
        Some(self.view.to_screen(pic.plane?.to_local(p)))
    }

    /// The drill, when the window runs one (tests compare the display with its truth).
    pub fn drill(&self) -> Option<&Drill> {
        match &self.mode {
            Mode::Drill { session, .. } => Some(session),
            _ => None,
        }
    }

    pub fn picture(&self) -> Picture {
        match &self.held {
            Some(held) if self.paused => held.clone(),
            _ => self.mode.session().picture(),
        }
    }

    /// Pauses or plays. A live session cannot stop its sensors: pausing holds the display.
    fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
        self.held = (paused && matches!(self.mode, Mode::Live { .. })).then(|| self.mode.session().picture());
    }

    fn step(&mut self, frame_dt: f64) {
        if let Mode::Live { session, placed } = &mut self.mode {
            // live: take what arrived (bounded per frame so drawing keeps up), send what is due
            let _ = session.advance(0.0);
            if !*placed && session.picture().own_ship.position.is_some() {
                *placed = true;
                self.follow = true;
            }
            self.achieved_speed = 1.0;
            self.take_sink_failure();
            return;
        }
        if self.paused {
            self.achieved_speed = 0.0;
            return;
        }
        let wanted = self.fixed_step_s.unwrap_or(frame_dt.min(0.1) * self.speed);
        // keep the display responsive: never spend much more than 40 ms of a frame simulating
        let (cost, covered) = self.last_cost;
        let affordable = if self.fixed_step_s.is_none() && cost > 0.04 && covered > 0.0 {
            covered * 0.04 / cost
        } else {
            f64::INFINITY
        };
        let dt = wanted.min(affordable.max(0.01));
        let t0 = std::time::Instant::now();
        match &mut self.mode {
            Mode::Replay { session, error } => {
                *error = session.advance_to(session.time().plus_seconds(dt)).err().map(|e| e.to_string());
                if session.at_end() {
                    self.paused = true;
                }
            }
            Mode::Drill { session, .. } => session.run(dt),
            Mode::Live { .. } => {}
        }
        self.take_sink_failure();
        self.last_cost = (t0.elapsed().as_secs_f64(), dt);
        if frame_dt > 0.0 {
            let inst = dt / frame_dt.min(0.1).max(1e-3);
            self.achieved_speed = 0.9 * self.achieved_speed + 0.1 * inst;
        }
    }

    /// Dangerous targets and unacknowledged alerts flash twice a second; tests step the clock
    /// and see them on.
    pub(super) fn flash_on(&self, ui: &egui::Ui) -> bool {
        (ui.input(|i| i.time) * 2.0) as i64 % 2 == 0 || self.fixed_step_s.is_some()
    }

    fn take_sink_failure(&mut self) {
        if let Some(e) = self.mode.session_mut().take_failure() {
            self.recording_error = Some(e);
        }
    }

    fn replay_do(&mut self, f: impl FnOnce(&mut Replay) -> anyhow::Result<()>) {
        if let Mode::Replay { session, error } = &mut self.mode {
            *error = f(session).err().map(|e| e.to_string());
        }
    }

    fn seek(&mut self, t: crate::core::sensors::UtcTime) {
        self.replay_do(|r| r.seek(t));
        if !self.inspector.open {
            // a keyframe taken while it was open would bring its reasons back
            self.send_inspector();
        }
    }

    fn apply(&mut self, cmds: Vec<UiCommand>, ctx: &egui::Context) {
        for c in cmds {
            match c {
                UiCommand::Engine(c) => {
                    self.mode.session_mut().command(&c);
                    self.take_sink_failure();
                }
                UiCommand::SetPaused(p) => self.set_paused(p),
                UiCommand::SetSpeed(s) => self.speed = s,
                UiCommand::SetRangeScale(i) => self.set_range_scale(i),
                UiCommand::Zoom(f) => {
                    let c = self.view.rect.center();
                    self.view.zoom_at(f, c);
                }
                UiCommand::CentreOnOwnShip => self.follow = true,
                UiCommand::TogglePalette => self.view_settings.palette = self.view_settings.palette.next(),
                UiCommand::Key(k) => self.key(k),
                UiCommand::LoadView | UiCommand::SaveView => self.view_file_dialog(c == UiCommand::LoadView),
                UiCommand::ToggleRadar => self.show_radar = !self.show_radar,
                UiCommand::ToggleInspector | UiCommand::InspectAgain | UiCommand::SaveMoment => self.inspector_do(&c),
                UiCommand::ClearTrails => {
                    self.trails.clear();
                    self.target_trails.clear();
                }
                UiCommand::StepEvent => {
                    self.paused = true;
                    self.replay_do(|r| r.step_event().map(|_| ()));
                }
                UiCommand::StepScan => {
                    self.paused = true;
                    self.replay_do(|r| r.step_scan().map(|_| ()));
                }
                UiCommand::Seek(t) => self.seek(t),
                UiCommand::InjectFault(f) => {
                    if let Mode::Drill { session, injected, .. } = &mut self.mode {
                        injected.push(session.inject_fault(f));
                    }
                    self.take_sink_failure();
                }
                UiCommand::EndFaults => {
                    if let Mode::Drill { session, injected, .. } = &mut self.mode {
                        session.end_faults();
                        let now_min = session.elapsed_s() / 60.0;
                        for f in injected.iter_mut() {
                            f.end_at(now_min);
                        }
                    }
                }
                UiCommand::AddRadar(found) => {
                    if let Mode::Live { session, .. } = &mut self.mode {
                        let source = crate::live::Source::Radar {
                            brand: found.maker,
                            group: std::net::SocketAddr::V4(found.spokes),
                            interface: session.source.discovery_interface,
                        };
                        if let Err(e) = session.source.add_source(&source) {
                            self.open_error = Some(format!("{}: {e:#}", found.radar));
                        }
                    }
                }
                UiCommand::OpenVoyage => {
                    let picked = rfd::FileDialog::new()
                        .add_filter(
                            "Recording (voyage, capture, NMEA log)",
                            &["db", "sqlite", "pcap", "pcapng", "cap", "gz", "log", "nmea", "txt"],
                        )
                        .add_filter("All files", &["*"])
                        .pick_file();
                    if let Some(path) = picked {
                        self.open_recording(&path, ctx);
                    }
                }
            }
        }
    }

    /// The radar texture fits the picture's image (a replay of another radar, a new session).
    fn fit_radar_texture(&mut self, frame: &eframe::Frame, pic: &Picture) {
        let (Some(uploads), Some(rs)) = (self.radar.as_mut(), frame.wgpu_render_state()) else {
            return;
        };
        let size = (pic.radar.spokes as u32, pic.radar.cells as u32);
        if uploads.size() != size {
            PpiResources::install(rs, size.0, size.1);
            *uploads = RadarUploads::new(size.0, size.1);
        }
    }
}

impl Drop for LookoutApp {
    fn drop(&mut self) {
        if let Err(e) = self.mode.finish() {
            eprintln!("lookout: finishing the recording: {e:#}");
        }
    }
}

impl eframe::App for LookoutApp {
    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        storage.set_string(super::VIEW_STORAGE_KEY, self.view().to_toml());
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let dt = ui.input(|i| i.stable_dt) as f64;
        self.palette = Palette::for_view(self.view_settings.palette, self.view_settings.brightness);
        ui.ctx().set_visuals(super::palette::visuals(&self.palette));
        self.poll_import();
        self.poll_library();
        self.step(dt);
        let pic = self.picture();
        self.fit_radar_texture(frame, &pic);
        self.follow_radar_range(&pic);
        self.geometry.follow_chart(pic.chart.as_ref());
        let mut cmds = Vec::new();
        if !ui.ctx().egui_wants_keyboard_input() {
            let keys = ui.input(|i| super::tools::read_keys(i, &mut self.tools));
            cmds.extend(keys.into_iter().map(UiCommand::Key));
        }
        egui::Panel::top("controls").show(ui, |ui| panels::top_bar::ui(self, ui, &pic, &mut cmds));
        egui::Panel::bottom("status").show(ui, |ui| panels::status_bar::ui(self, ui, &pic));
        if let Some(r) = self.mode.replay() {
            let error = match &self.mode {
                Mode::Replay { error, .. } => error.as_deref(),
                _ => None,
            };
            egui::Panel::bottom("transport").show(ui, |ui| panels::transport::ui(r, error, &self.palette, ui, &mut cmds));
        }
        if let Mode::Drill {
            session,
            instructor: true,
            injected,
        } = &self.mode
        {
            cmds.extend(panels::instructor::window(ui, session, injected, !session.status().is_empty()));
        }
        let flash_on = self.flash_on(ui);
        let mut engine_cmds = Vec::new();
        let pal = self.palette;
        egui::Panel::right("targets").default_size(360.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                if let Mode::Live { session, .. } = &self.mode {
                    panels::sources::ui(ui, &session.source, &pal, &mut cmds);
                }
                let plane = crate::ui::chart::display_plane(&pic);
                let cx = panels::tools::ToolsContext {
                    pic: &pic,
                    own: super::chart::own_frame(&pic, plane),
                    range_nm: RANGE_SCALES[self.range_idx].range_nm,
                    pal: &pal,
                    own_velocity: super::chart::own_velocity(&pic),
                    enc: self.geometry.enc.as_ref().map(|e| &*e.set),
                };
                panels::tools::ui(ui, &mut self.view_settings, &mut self.tools, &cx, &mut cmds);
                panels::side_panel_ui(ui, &pic, &mut self.target_settings, &pal, &mut engine_cmds, flash_on)
            });
        });
        cmds.extend(engine_cmds.into_iter().map(UiCommand::Engine));
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.chart_ui(ui, &pic));
        cmds.extend(std::mem::take(&mut self.clicked).into_iter().map(UiCommand::Engine));
        if self.view_settings.controls != pic.radar.controls {
            // the simulated radar applies them; the engine records and shows them
            cmds.push(UiCommand::Engine(Command::SetPictureControls {
                controls: self.view_settings.controls,
            }));
        }
        let replaying = self.mode.replay().is_some();
        panels::inspector::window(ui.ctx(), &pic, replaying, &mut self.inspector, &pal, &mut cmds);
        self.apply(cmds, ui.ctx());
        self.open_windows(ui);
        self.library_window(ui);
        super::panels::help::window(ui, &mut self.tools.help_open);
        if !self.paused {
            ui.ctx().request_repaint();
        }
    }
}
