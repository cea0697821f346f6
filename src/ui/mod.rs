//! The desktop display: eframe/egui on wgpu.
//!
//! [`LookoutApp`] owns a [`Drill`] (simulator + engine), advances it by the frame time × the
//! chosen speed, and draws the engine's `Picture`: the chart (land mesh triangulated once,
//! coastline, route and its safe-width corridor), the radar layer on the GPU
//! ([`radar_layer`]), range rings, the sweep line and own ship. Panels send `Command`s; the
//! app applies them once per frame, after drawing. It starts without a wgpu render state too
//! (logic-only UI tests): the radar layer is then simply not drawn.

pub mod palette;
pub mod radar_layer;
pub mod targets;
pub mod view;

use crate::core::chart::Mesh;
use crate::core::drill::Drill;
use crate::core::engine::{Picture, PositionSource};
use crate::core::geo::{EastNorth, NM_M};
use crate::core::sensors::Command;
use crate::core::sim::Scenario;
use eframe::egui_wgpu;
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Shape, Stroke, vec2};
use palette::{DAY, NIGHT, Palette};
use radar_layer::{PpiResources, PpiUniforms, RadarUploads};
use std::path::Path;
use view::ChartView;

/// Range scales (NM) and their ring intervals (NM), after IEC 62388.
pub const RANGE_SCALES: [(f64, f64); 6] = [(0.75, 0.25), (1.5, 0.25), (3.0, 0.5), (6.0, 1.0), (12.0, 2.0), (24.0, 4.0)];
/// Simulation speeds offered.
pub const SPEEDS: [f64; 7] = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
/// True and COG/SOG vector time, minutes.
pub const VECTOR_MIN: f64 = 6.0;

/// Opens the window on a scenario.
pub fn run(scenario: &Path, start_min: f64, history: Option<&Path>) -> anyhow::Result<()> {
    run_recording(scenario, start_min, history, None, false)
}

/// [`run`], recording every input and command of the session into `record` (a voyage database).
pub fn run_recording(scenario: &Path, start_min: f64, history: Option<&Path>, record: Option<&Path>, instructor: bool) -> anyhow::Result<()> {
    let sc = Scenario::load(scenario)?;
    let scenario_name = scenario.display().to_string();
    let (library, radar_library) = match history {
        Some(h) => {
            let db = crate::core::voyage::VoyageDb::open_read_only(h)?;
            (crate::core::library::load_history(&db)?, crate::core::fix::RadarLibrary::load(&db)?)
        }
        None => {
            let spread = crate::core::library::LibrarySpread::default();
            let dir = crate::core::library::cache_dir();
            let (path, lib, radar) = crate::core::library::default_library(&sc, &spread, &dir, |done, total| {
                eprint!(
                    "\rfirst run: building the library of earlier voyages [{}{}] {done}/{total}",
                    "#".repeat(done * 20 / total),
                    " ".repeat(20 - done * 20 / total)
                );
            })?;
            eprintln!(
                "\rlibrary of earlier voyages: {} ({} voyages, {} radar frames)                    ",
                path.display(),
                lib.voyages.len(),
                radar.frames.len()
            );
            (lib, radar)
        }
    };
    let mut drill = Drill::new(sc).with_history(library);
    if !radar_library.frames.is_empty() {
        drill = drill.with_radar_library(std::sync::Arc::new(radar_library));
    }
    if start_min > 0.0 {
        drill.fast_forward(start_min * 60.0);
    }
    let recording = match record {
        Some(path) => {
            // The recording lives as long as the window; the voyage is finished when it closes.
            let db: &'static mut crate::core::voyage::VoyageDb = Box::leak(Box::new(crate::core::voyage::VoyageDb::create(path)?));
            let name = drill.scenario().name.clone();
            let mut rec = db.start_voyage(&name, "gui", Some(&scenario_name), drill.time())?;
            rec.record_spokes(true);
            eprintln!("recording the session into {}", path.display());
            Some(rec)
        }
        None => None,
    };
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 800.0])
            .with_title("Lookout — radar and chart"),
        ..Default::default()
    };
    eframe::run_native(
        "Lookout",
        options,
        Box::new(move |cc| {
            let mut app = LookoutApp::new(cc, drill);
            app.recording = recording;
            app.instructor = instructor;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

/// A live session: the sources, the engine they feed and the NMEA output.
pub struct LiveSession {
    pub live: crate::live::Live,
    pub engine: crate::core::engine::Engine,
    pub output: crate::live::NmeaOutput,
    /// The chart's plane has been put at own ship's first position.
    placed: bool,
}

impl LiveSession {
    pub fn new(live: crate::live::Live, output: crate::live::NmeaOutput) -> Self {
        LiveSession {
            live,
            engine: crate::core::engine::Engine::default(),
            output,
            placed: false,
        }
    }
}

impl LookoutApp {
    /// The app on live sensors, with no chart.
    pub fn with_live(cc: &eframe::CreationContext<'_>, drill: Drill, session: LiveSession) -> Self {
        let mut app = LookoutApp::with_replay(cc, drill, None);
        app.geometry = chart_geometry(app.drill.scenario(), &app.plane, false);
        app.scenario_geometry = false;
        app.live = Some(session);
        let range_m = RANGE_SCALES[app.range_idx].0 * NM_M;
        app.engine_command(&Command::SetRadarRange { range_m });
        app
    }
}

/// Opens the window on live sensors (`lookout gui --live L.toml`).
pub fn run_live(config: &Path) -> anyhow::Result<()> {
    let cfg = crate::live::LiveConfig::load(config)?;
    let live = crate::live::Live::start(&cfg)?;
    eprintln!("live: {}", live.names.join(", "));
    let output = crate::live::NmeaOutput::open(&cfg.outputs)?;
    let drill = Drill::new(Scenario::load(&crate::demo_scenario())?);
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]).with_title("Lookout — live"),
        ..Default::default()
    };
    let session = LiveSession::new(live, output);
    // no chart for a ship anywhere: drawn around own ship once it reports a position
    eframe::run_native("Lookout", options, Box::new(move |cc| Ok(Box::new(LookoutApp::with_live(cc, drill, session)))))
        .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

/// Opens the window on a recorded voyage (`lookout gui --replay V.db`), paused at its start.
pub fn run_replay(db: &Path, voyage: Option<i64>) -> anyhow::Result<()> {
    let replay = crate::core::replay::Replay::open(db, voyage)?;
    for n in &replay.notes {
        eprintln!("lookout: note: {n}");
    }
    // The chart: the voyage's own scenario, or (for an import) none; the drill is never run.
    let sc = match replay.scenario.as_ref() {
        Some(p) => Scenario::load(p)?,
        None => Scenario::load(&crate::demo_scenario())?,
    };
    let drill = Drill::new(sc);
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 800.0])
            .with_title(format!("Lookout — replay of {}", db.display())),
        ..Default::default()
    };
    eframe::run_native(
        "Lookout",
        options,
        Box::new(move |cc| {
            let mut app = LookoutApp::with_replay(cc, drill, Some(replay));
            app.paused = true;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

/// NanumGothicCoding (SIL OFL 1.1, `assets/fonts/`) as the last fallback of both families, so
/// Korean messages render; Latin text keeps egui's fonts.
fn install_hangul_font(ctx: &egui::Context) {
    use egui::epaint::text::{FontInsert, FontPriority, InsertFontFamily};
    static NANUM: &[u8] = include_bytes!("../../assets/fonts/NanumGothicCoding.ttf");
    ctx.add_font(FontInsert::new(
        "NanumGothicCoding",
        egui::FontData::from_static(NANUM),
        [egui::FontFamily::Proportional, egui::FontFamily::Monospace]
            .into_iter()
            .map(|family| InsertFontFamily {
                family,
                priority: FontPriority::Lowest,
            })
            .collect(),
    ));
}

/// UI-side actions, applied once after the frame is drawn.
#[derive(Debug, Clone, PartialEq)]
enum UiCommand {
    Engine(Command),
    SetPaused(bool),
    SetSpeed(f64),
    SetRangeScale(usize),
    Zoom(f64),
    CentreOnOwnShip,
    TogglePalette,
    ToggleRadar,
    /// Replay: the next event (and any at the same instant).
    StepEvent,
    /// Replay: to the end of the radar scan.
    StepScan,
    /// Replay: to this time.
    Seek(crate::core::sensors::UtcTime),
    /// Replay: choose a voyage database with a file dialog.
    OpenVoyage,
    /// Instructor: inject a GNSS fault into the drill now.
    InjectFault(crate::core::truth::GnssFault),
    /// Instructor: end every GNSS fault now.
    EndFaults,
}

struct ChartGeometry {
    land: Mesh,
    rings: Vec<(Vec<EastNorth>, (EastNorth, EastNorth))>,
}

pub struct LookoutApp {
    pub drill: Drill,
    view: ChartView,
    range_idx: usize,
    pub paused: bool,
    pub speed: f64,
    follow: bool,
    palette: Palette,
    radar: Option<RadarUploads>,
    /// Radar overlay shown (the navigator can switch it off to read the chart).
    pub show_radar: bool,
    pub target_settings: targets::TargetSettings,
    geometry: ChartGeometry,
    /// Wall-clock cost of the last advance, seconds, and the sim seconds it covered.
    last_cost: (f64, f64),
    pub achieved_speed: f64,
    /// When set, each frame advances exactly this many simulated seconds (tests).
    pub fixed_step_s: Option<f64>,
    /// Commands from clicks on the chart, applied after the frame.
    clicked: Vec<Command>,
    /// A recorded voyage being replayed instead of the drill (`gui --replay`).
    pub replay: Option<crate::core::replay::Replay>,
    /// The plane the chart is drawn in.
    plane: crate::core::geo::LocalPlane,
    /// The scenario's coastline and route belong to this voyage (false for a replayed import).
    scenario_geometry: bool,
    /// Why the last replay action failed, shown in the transport bar.
    replay_error: Option<String>,
    /// Live sensors (`gui --live`): their engine and NMEA output.
    pub live: Option<LiveSession>,
    /// The instructor's window (`gui --instructor`): GNSS faults injected into the drill, in a
    /// window of its own so the trainee's display never shows them.
    pub instructor: bool,
    /// Faults injected so far (for the instructor's window).
    pub injected: Vec<crate::core::truth::GnssFault>,
    /// The radar-fix overlay's textures (current picture blue, earlier voyage's yellow), and
    /// which proposal they show.
    fix_textures: Option<((i64, crate::core::sensors::UtcTime, usize), egui::TextureHandle, egui::TextureHandle)>,
    /// The session's recording (`gui --record`): every input event and command.
    pub recording: Option<crate::core::voyage::Recorder<'static>>,
    recording_error: Option<String>,
}

impl LookoutApp {
    pub fn new(cc: &eframe::CreationContext<'_>, drill: Drill) -> Self {
        Self::with_replay(cc, drill, None)
    }

    /// A replay of a recorded voyage; `drill` gives the chart when the voyage came from its
    /// scenario, and is never run.
    pub fn with_replay(cc: &eframe::CreationContext<'_>, drill: Drill, replay: Option<crate::core::replay::Replay>) -> Self {
        install_hangul_font(&cc.egui_ctx);
        let scenario_geometry = replay.as_ref().is_none_or(|r| r.scenario.is_some());
        let own_plane = replay
            .as_ref()
            .filter(|_| !scenario_geometry)
            .and_then(|r| r.first_position().ok().flatten())
            .map(crate::core::geo::LocalPlane::new);
        let sc = drill.scenario();
        let radar = cc.wgpu_render_state.as_ref().map(|rs| {
            PpiResources::install(rs, sc.radar.spokes as u32, sc.radar.cells as u32);
            RadarUploads::default()
        });
        let plane = own_plane.unwrap_or(sc.plane);
        let geometry = chart_geometry(sc, &plane, scenario_geometry);
        let range_idx = RANGE_SCALES.iter().position(|(r, _)| (*r - sc.radar.range_nm).abs() < 1e-6).unwrap_or(2);
        let start = if scenario_geometry {
            plane.to_local(sc.route.waypoints[0].position)
        } else {
            EastNorth::new(0.0, 0.0)
        };
        let view = ChartView {
            centre: start,
            metres_per_point: 10.0,
            rect: Rect::from_min_size(Pos2::ZERO, vec2(800.0, 600.0)),
        };
        let mut app = LookoutApp {
            drill,
            view,
            range_idx,
            paused: false,
            speed: 1.0,
            follow: true,
            palette: DAY,
            radar,
            show_radar: true,
            target_settings: targets::TargetSettings::default(),
            geometry,
            last_cost: (0.0, 0.0),
            achieved_speed: 0.0,
            fixed_step_s: None,
            clicked: Vec::new(),
            replay,
            plane,
            scenario_geometry,
            replay_error: None,
            recording: None,
            recording_error: None,
            live: None,
            fix_textures: None,
            instructor: false,
            injected: Vec::new(),
        };
        let range_m = RANGE_SCALES[app.range_idx].0 * NM_M;
        app.engine_command(&Command::SetRadarRange { range_m });
        app
    }

    /// Replaces the replayed voyage (the chart follows when the new one has its own scenario).
    pub fn open_replay(&mut self, path: &Path) {
        match crate::core::replay::Replay::open(path, None) {
            Ok(r) => {
                if let Some(sc) = r.scenario.as_ref().and_then(|p| Scenario::load(p).ok()) {
                    self.plane = sc.plane;
                    self.geometry = chart_geometry(&sc, &self.plane, true);
                    self.scenario_geometry = true;
                    self.drill = Drill::new(sc);
                } else {
                    if let Some(p) = r.first_position().ok().flatten() {
                        self.plane = crate::core::geo::LocalPlane::new(p);
                    }
                    self.geometry = ChartGeometry {
                        land: Mesh::default(),
                        rings: Vec::new(),
                    };
                    self.scenario_geometry = false;
                }
                self.replay = Some(r);
                self.replay_error = None;
                self.follow = true;
                self.paused = true;
                let range_m = RANGE_SCALES[self.range_idx].0 * NM_M;
                self.engine_command(&Command::SetRadarRange { range_m });
            }
            Err(e) => self.replay_error = Some(e.to_string()),
        }
    }

    /// The instructor's controls: GNSS faults as the trainer's drills need them.
    fn instructor_ui(&self, ui: &mut egui::Ui, cmds: &mut Vec<UiCommand>) {
        use crate::core::truth::GnssFault;
        ui.heading("Instructor");
        ui.label(format!(
            "Drill T+{:.1} min. The trainee's display does not show this window.",
            self.drill.elapsed_s() / 60.0
        ));
        if ui.button("Jam GNSS (10 min)").clicked() {
            cmds.push(UiCommand::InjectFault(GnssFault::jamming(0.0, 10.0)));
        }
        if ui.button("Spoof: jump 25 NM inland").clicked() {
            // east, onto the Korean mainland, as the Black Sea 2017 positions moved inland
            cmds.push(UiCommand::InjectFault(GnssFault::jump(0.0, 10.0, 25.0 * NM_M, 0.0)));
        }
        if ui.button("Spoof: drift 0.2 kn to the north").clicked() {
            cmds.push(UiCommand::InjectFault(GnssFault::drift(0.0, 10.0, 0.2, 0.0)));
        }
        if ui.button("Meaconing (30 s delay)").clicked() {
            cmds.push(UiCommand::InjectFault(GnssFault::meaconing(0.0, 10.0, 30.0)));
        }
        if ui.button("End all faults").clicked() {
            cmds.push(UiCommand::EndFaults);
        }
        ui.separator();
        let now_min = self.drill.elapsed_s() / 60.0;
        for f in &self.injected {
            let left = f.at_min + f.duration_min - now_min;
            let state = if left > 0.0 { format!("active, {left:.1} min left") } else { "ended".into() };
            ui.label(format!("{} from T+{:.1} min: {state}", f.kind.name(), f.at_min));
        }
        if self.recording.is_none() {
            ui.label("Not recording: start with --record V.db for the debrief (lookout debrief).");
        }
    }

    fn transport_ui(&self, ui: &mut egui::Ui, cmds: &mut Vec<UiCommand>) {
        let Some(r) = &self.replay else { return };
        let (first, last) = r.span();
        ui.horizontal(|ui| {
            ui.label(egui::RichText::new("REPLAY").strong());
            ui.label(format!("{} ({})", r.info().name, r.info().kind));
            if ui.button("Open…").clicked() {
                cmds.push(UiCommand::OpenVoyage);
            }
            ui.separator();
            if ui.button("Step event").on_hover_text("The next recorded event").clicked() {
                cmds.push(UiCommand::StepEvent);
            }
            if ui.button("Step scan").on_hover_text("To the end of the radar scan").clicked() {
                cmds.push(UiCommand::StepScan);
            }
            let total_s = last.seconds_since(first).max(1e-3);
            let mut at_s = r.time().seconds_since(first).clamp(0.0, total_s);
            let slider = egui::Slider::new(&mut at_s, 0.0..=total_s).show_value(false).text(format!(
                "{:.1} / {:.1} s",
                r.time().seconds_since(first).clamp(0.0, total_s),
                total_s
            ));
            if ui.add(slider).changed() {
                cmds.push(UiCommand::Seek(first.plus_seconds(at_s)));
            }
            // or straight to a time: seconds from the start, typed or dragged
            let mut go_s = r.time().seconds_since(first).clamp(0.0, total_s);
            let go = ui.add(egui::DragValue::new(&mut go_s).range(0.0..=total_s).speed(1.0).prefix("go to ").suffix(" s"));
            if go.changed() {
                cmds.push(UiCommand::Seek(first.plus_seconds(go_s)));
            }
            if let Some(e) = &self.replay_error {
                ui.colored_label(self.palette.warning, e);
            }
        });
    }

    /// The engine shown: live, the replay's, or the drill's.
    pub fn engine(&self) -> &crate::core::engine::Engine {
        match (&self.live, &self.replay) {
            (Some(l), _) => &l.engine,
            (None, Some(r)) => r.engine(),
            (None, None) => self.drill.engine(),
        }
    }

    fn engine_command(&mut self, c: &Command) {
        if let Some(l) = self.live.as_mut() {
            l.engine.command(c);
            return;
        }
        match self.replay.as_mut() {
            Some(r) => r.command(c),
            None => {
                self.drill.command(c);
                if let (Some(rec), Some(t)) = (self.recording.as_mut(), self.drill.engine().picture().time) {
                    if let Err(e) = rec.command(t, c) {
                        self.recording_error = Some(format!("recording stopped: {e}"));
                        self.recording = None;
                    }
                }
            }
        }
    }

    fn replay_do(&mut self, f: impl FnOnce(&mut crate::core::replay::Replay) -> Result<(), crate::core::voyage::VoyageError>) {
        if let Some(r) = self.replay.as_mut() {
            self.replay_error = f(r).err().map(|e| e.to_string());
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

    /// Where own ship (the antenna) is drawn, in points.
    pub fn own_ship_on_screen(&self) -> Option<Pos2> {
        let p = self.picture().own_ship.position?;
        Some(self.view.to_screen(self.plane.to_local(p)))
    }

    pub fn picture(&self) -> Picture {
        self.engine().picture()
    }

    fn step_simulation(&mut self, frame_dt: f64) {
        if let Some(l) = self.live.as_mut() {
            // live: take what arrived (bounded per frame so drawing keeps up), send what is due
            for ev in l.live.take(std::time::Duration::from_millis(0), 50_000) {
                l.engine.handle(&ev);
            }
            l.output.send(&l.engine);
            if !self.scenario_geometry && !l.placed {
                if let Some(p) = l.engine.picture().own_ship.position {
                    self.plane = crate::core::geo::LocalPlane::new(p);
                    l.placed = true;
                    self.follow = true;
                }
            }
            self.achieved_speed = 1.0;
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
        if self.replay.is_some() {
            self.replay_do(|r| r.advance_to(r.time().plus_seconds(dt)));
            if self.replay.as_ref().is_some_and(|r| r.at_end()) {
                self.paused = true;
            }
        } else if let Some(rec) = self.recording.as_mut() {
            let mut failed = None;
            self.drill.advance_with(dt, |ev, engine| {
                if failed.is_none() {
                    failed = rec.event(ev).and_then(|_| rec.observe(ev, engine)).err();
                }
            });
            // the trainer's debrief compares with the truth
            for t in self.drill.sim_mut().take_truth() {
                if failed.is_none() {
                    failed = rec.truth(&t).err();
                }
            }
            if let Some(e) = failed {
                self.recording_error = Some(format!("recording stopped: {e}"));
                self.recording = None;
            }
        } else {
            self.drill.advance(dt);
        }
        self.last_cost = (t0.elapsed().as_secs_f64(), dt);
        if frame_dt > 0.0 {
            let inst = dt / frame_dt.min(0.1).max(1e-3);
            self.achieved_speed = 0.9 * self.achieved_speed + 0.1 * inst;
        }
    }

    fn apply(&mut self, cmds: Vec<UiCommand>) {
        for c in cmds {
            match c {
                UiCommand::Engine(c) => self.engine_command(&c),
                UiCommand::SetPaused(p) => self.paused = p,
                UiCommand::SetSpeed(s) => self.speed = s,
                UiCommand::SetRangeScale(i) => {
                    self.range_idx = i.min(RANGE_SCALES.len() - 1);
                    let range_m = RANGE_SCALES[self.range_idx].0 * NM_M;
                    self.engine_command(&Command::SetRadarRange { range_m });
                    self.view.fit_radius(range_m);
                    self.follow = true;
                }
                UiCommand::Zoom(f) => {
                    let c = self.view.rect.center();
                    self.view.zoom_at(f, c);
                }
                UiCommand::CentreOnOwnShip => self.follow = true,
                UiCommand::TogglePalette => self.palette = if self.palette.name == "Day" { NIGHT } else { DAY },
                UiCommand::ToggleRadar => self.show_radar = !self.show_radar,
                UiCommand::StepEvent => {
                    self.paused = true;
                    self.replay_do(|r| r.step_event().map(|_| ()));
                }
                UiCommand::StepScan => {
                    self.paused = true;
                    self.replay_do(|r| r.step_scan().map(|_| ()));
                }
                UiCommand::Seek(t) => self.replay_do(|r| r.seek(t)),
                UiCommand::InjectFault(f) => {
                    if self.replay.is_none() && self.live.is_none() {
                        let set = self.drill.inject_gnss_fault(f);
                        if let Some(rec) = self.recording.as_mut() {
                            if let Err(e) = rec.injected_fault(self.drill.time(), &set) {
                                self.recording_error = Some(format!("recording stopped: {e}"));
                                self.recording = None;
                            }
                        }
                        self.injected.push(set);
                    }
                }
                UiCommand::EndFaults => {
                    self.drill.end_gnss_faults();
                    let now_min = self.drill.elapsed_s() / 60.0;
                    for f in &mut self.injected {
                        f.duration_min = f.duration_min.min((now_min - f.at_min).max(0.0));
                    }
                }
                UiCommand::OpenVoyage => {
                    if let Some(path) = rfd::FileDialog::new().add_filter("Voyage database", &["db", "sqlite"]).pick_file() {
                        self.open_replay(&path);
                    }
                }
            }
        }
    }

    fn top_bar_ui(&self, ui: &mut egui::Ui, cmds: &mut Vec<UiCommand>) {
        ui.horizontal(|ui| {
            let label = if self.paused { "Play" } else { "Pause" };
            if ui.button(label).clicked() {
                cmds.push(UiCommand::SetPaused(!self.paused));
            }
            let speeds: &[f64] = if self.replay.is_some() { &crate::core::replay::SPEEDS } else { &SPEEDS };
            egui::ComboBox::from_label("Speed").selected_text(format!("×{}", self.speed)).show_ui(ui, |ui| {
                for &s in speeds {
                    if ui.selectable_label(self.speed == s, format!("×{s}")).clicked() {
                        cmds.push(UiCommand::SetSpeed(s));
                    }
                }
            });
            if !self.paused && self.achieved_speed < 0.8 * self.speed && self.fixed_step_s.is_none() {
                ui.colored_label(self.palette.warning, format!("(running ×{:.0})", self.achieved_speed));
            }
            ui.separator();
            egui::ComboBox::from_label("Range")
                .selected_text(format!("{} NM", RANGE_SCALES[self.range_idx].0))
                .show_ui(ui, |ui| {
                    for (i, (r, _)) in RANGE_SCALES.iter().enumerate() {
                        if ui.selectable_label(self.range_idx == i, format!("{r} NM")).clicked() {
                            cmds.push(UiCommand::SetRangeScale(i));
                        }
                    }
                });
            if ui.button("−").on_hover_text("Zoom out").clicked() {
                cmds.push(UiCommand::Zoom(1.0 / 1.5));
            }
            if ui.button("+").on_hover_text("Zoom in").clicked() {
                cmds.push(UiCommand::Zoom(1.5));
            }
            if ui.add_enabled(!self.follow, egui::Button::new("Centre own ship")).clicked() {
                cmds.push(UiCommand::CentreOnOwnShip);
            }
            ui.separator();
            ui.label("NORTH UP");
            if ui.button(if self.show_radar { "Radar: On" } else { "Radar: Off" }).clicked() {
                cmds.push(UiCommand::ToggleRadar);
            }
            if ui.button(format!("Palette: {}", self.palette.name)).clicked() {
                cmds.push(UiCommand::TogglePalette);
            }
            let korean = self.engine().picture_language() == crate::core::monitor::Language::Korean;
            // the label names the language it switches to, in that language
            if ui.button(if korean { "Messages: 한국어" } else { "Messages: English" }).clicked() {
                cmds.push(UiCommand::Engine(Command::SetLanguage { korean: !korean }));
            }
        });
    }

    fn status_bar_ui(&self, ui: &mut egui::Ui, pic: &Picture) {
        let o = &pic.own_ship;
        let deg = |v: Option<f64>| v.map(|v| format!("{v:05.1}°")).unwrap_or_else(|| "---.-°".into());
        ui.horizontal(|ui| {
            let utc = pic
                .time
                .map(|t| t.to_chrono().format("%Y-%m-%d %H:%M:%S UTC").to_string())
                .unwrap_or_else(|| "--".into());
            ui.monospace(utc);
            ui.separator();
            ui.monospace(
                o.position
                    .map(|p| format!("{} {}", fmt_lat(p.lat_deg), fmt_lon(p.lon_deg)))
                    .unwrap_or_else(|| "no position".into()),
            );
            ui.separator();
            ui.monospace(format!(
                "COG {}  SOG {}",
                deg(o.cog_deg),
                o.sog_kn.map(|v| format!("{v:4.1} kn")).unwrap_or_else(|| "--.- kn".into())
            ));
            ui.separator();
            ui.monospace(format!("HDG {}", deg(o.heading_deg)));
            ui.separator();
            let (text, colour) = match o.source {
                PositionSource::Gnss => ("POS GNSS", Color32::from_rgb(40, 160, 60)),
                PositionSource::DeadReckoning => ("POS DR", self.palette.warning),
                PositionSource::RadarFix => ("POS RADAR FIX + DR", Color32::from_rgb(60, 120, 230)),
                PositionSource::None => ("NO POSITION", Color32::RED),
            };
            ui.colored_label(colour, egui::RichText::new(text).monospace().strong());
            ui.separator();
            match &self.replay {
                Some(r) => ui.monospace(format!("REPLAY T+{:.1} min", r.time().seconds_since(r.span().0).max(0.0) / 60.0)),
                None => ui.monospace(format!("T+{:.0} min", self.drill.elapsed_s() / 60.0)),
            };
            if let Some(rec) = &self.recording {
                ui.colored_label(
                    Color32::from_rgb(200, 30, 30),
                    egui::RichText::new(format!("● REC {} spokes", rec.spokes_written())).monospace(),
                )
                .on_hover_text("Every input and command of this session is being recorded (gui --record)");
            }
            if let Some(e) = &self.recording_error {
                ui.colored_label(self.palette.warning, e);
            }
            if let Some(r) = pic.monitor.as_ref().and_then(|m| m.last.as_ref()) {
                ui.separator();
                let next = r
                    .route
                    .and_then(|p| self.drill.scenario().route.waypoints.get(p.leg))
                    .filter(|_| self.scenario_geometry);
                if let (Some(off), Some(w)) = (r.eta.schedule_offset_s, next) {
                    let c = if r.eta.ok == Some(false) {
                        self.palette.warning
                    } else {
                        ui.visuals().text_color()
                    };
                    ui.colored_label(c, egui::RichText::new(format!("ETA {}: {}", w.name, targets::schedule_text(off))).monospace());
                    ui.separator();
                }
                let (text, colour) = match r.status {
                    crate::core::monitor::Status::Safe => ("SAFE", Color32::from_rgb(40, 160, 60)),
                    crate::core::monitor::Status::Check => ("CHECK ROUTE", self.palette.warning),
                };
                ui.colored_label(colour, egui::RichText::new(text).monospace().strong());
            }
        });
    }

    fn chart_ui(&mut self, ui: &mut egui::Ui, pic: &Picture) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        let first_frame = self.view.rect.width() as i32 == 800 && self.view.rect.min == Pos2::ZERO;
        self.view.rect = rect;
        if first_frame {
            self.view.fit_radius(RANGE_SCALES[self.range_idx].0 * NM_M);
        }
        let plane = self.plane;
        let own = pic.own_ship.position.map(|p| plane.to_local(p));
        if resp.dragged() {
            self.view.pan(resp.drag_delta());
            self.follow = false;
        }
        if resp.clicked() {
            if let Some(at) = resp.interact_pointer_pos() {
                let p = self.plane.to_latlon(self.view.to_plane(at));
                self.clicked.push(Command::AcquireAt { position: p });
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
        if self.follow {
            if let Some(p) = own {
                self.view.centre = p;
            }
        }
        let v = self.view;
        let pal = self.palette;
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, pal.sea);

        // land, triangulated once
        let mut mesh = egui::Mesh::default();
        mesh.vertices.reserve(self.geometry.land.vertices.len());
        for p in &self.geometry.land.vertices {
            mesh.colored_vertex(v.to_screen(*p), pal.land);
        }
        mesh.indices.extend_from_slice(&self.geometry.land.indices);
        painter.add(Shape::mesh(mesh));
        let vis_lo = v.to_plane(rect.left_bottom());
        let vis_hi = v.to_plane(rect.right_top());
        for (ring, (lo, hi)) in &self.geometry.rings {
            if hi.east_m < vis_lo.east_m || lo.east_m > vis_hi.east_m || hi.north_m < vis_lo.north_m || lo.north_m > vis_hi.north_m {
                continue;
            }
            painter.add(Shape::line(ring.iter().map(|p| v.to_screen(*p)).collect(), Stroke::new(1.0, pal.coastline)));
        }

        // corridor and route (a replayed import has none)
        let sc = self.drill.scenario();
        let (legs, circles, waypoints) = if self.scenario_geometry {
            (&sc.corridor.legs[..], &sc.corridor.circles[..], &sc.route.waypoints[..])
        } else {
            (&[][..], &[][..], &[][..])
        };
        for leg in legs {
            let pts: Vec<Pos2> = leg.corners().iter().map(|p| v.to_screen(*p)).collect();
            painter.add(Shape::convex_polygon(pts, pal.corridor_fill, Stroke::new(1.0, pal.corridor_edge)));
        }
        for (c, r) in circles {
            painter.circle(
                v.to_screen(*c),
                (*r / v.metres_per_point) as f32,
                pal.corridor_fill,
                Stroke::new(1.0, pal.corridor_edge),
            );
        }
        let wps: Vec<Pos2> = waypoints.iter().map(|w| v.to_screen(plane.to_local(w.position))).collect();
        painter.add(Shape::line(wps.clone(), Stroke::new(2.0, pal.route)));
        for (w, s) in waypoints.iter().zip(&wps) {
            painter.circle_stroke(*s, 5.0, Stroke::new(1.5, pal.route));
            painter.text(
                *s + vec2(8.0, -8.0),
                Align2::LEFT_BOTTOM,
                format!("{} {}", w.id, w.name),
                FontId::proportional(11.0),
                pal.route,
            );
        }

        // the area earlier voyages kept to (Step B, the paper's quadrilateral) and the look-ahead
        if let Some(r) = pic.monitor.as_ref().and_then(|m| m.last.as_ref()) {
            if let Some(h) = &r.history {
                let q: Vec<Pos2> = h.areas.quadrilateral.iter().map(|&c| v.to_screen(plane.to_local(c))).collect();
                if q.len() >= 3 {
                    let mut closed = q.clone();
                    closed.push(q[0]);
                    painter.add(Shape::line(closed, Stroke::new(1.5, pal.history_area)));
                }
                painter.circle_stroke(v.to_screen(plane.to_local(h.areas.mid)), 3.0, Stroke::new(1.0, pal.history_area));
                // Lookout's route band, dashed
                if let (Some(b), Some(m)) = (h.areas.band, self.engine().monitor()) {
                    let mut outline: Vec<Pos2> = m
                        .index()
                        .band_outline(b.along_m, b.xtd_m, 50.0)
                        .into_iter()
                        .map(|p| v.to_screen(plane.to_local(p)))
                        .collect();
                    if let Some(&first) = outline.first() {
                        outline.push(first);
                        painter.add(Shape::dashed_line(&outline, Stroke::new(1.5, pal.history_area), 5.0, 4.0));
                    }
                }
            }
            let from = v.to_screen(plane.to_local(r.fix.position));
            let to = v.to_screen(plane.to_local(r.lookahead.predicted_at_horizon));
            let colour = if r.lookahead.ok { pal.lookahead } else { self.palette.warning };
            painter.add(Shape::dashed_line(&[from, to], Stroke::new(1.5, colour), 6.0, 4.0));
            painter.circle_stroke(to, 4.0, Stroke::new(1.5, colour));
            painter.text(
                to + vec2(6.0, 0.0),
                Align2::LEFT_CENTER,
                format!("{:.0} min", r.lookahead.horizon_s / 60.0),
                FontId::proportional(11.0),
                colour,
            );
            if let Some(p) = r.lookahead.predicted_at_next_eta {
                let s = v.to_screen(plane.to_local(p));
                painter.rect_stroke(
                    Rect::from_center_size(s, vec2(7.0, 7.0)),
                    0.0,
                    Stroke::new(1.5, colour),
                    egui::StrokeKind::Middle,
                );
            }
            if let Some(t) = r.lookahead.leaves_in_s {
                let f = (t / r.lookahead.horizon_s).clamp(0.0, 1.0) as f32;
                let x = from + (to - from) * f;
                let d = 5.0;
                painter.line_segment([x + vec2(-d, -d), x + vec2(d, d)], Stroke::new(2.5, self.palette.warning));
                painter.line_segment([x + vec2(-d, d), x + vec2(d, -d)], Stroke::new(2.5, self.palette.warning));
            }
        }

        // the radar fix proposal: the earlier voyage's frame (yellow) and, over it, the current
        // picture's window (blue) placed where the match puts it; transparent where no echo
        let overlay = {
            let engine = match (&self.live, &self.replay) {
                (Some(l), _) => &l.engine,
                (None, Some(r)) => r.engine(),
                (None, None) => self.drill.engine(),
            };
            engine.radar_fix_images().map(|im| {
                let fresh = self.fix_textures.as_ref().is_none_or(|(k, _, _)| *k != im.key);
                let textures = fresh.then(|| {
                    let ctx = ui.ctx();
                    (
                        ctx.load_texture(
                            "radar-fix-reference",
                            binary_to_colour(im.reference, Color32::from_rgba_unmultiplied(250, 235, 0, 210)),
                            egui::TextureOptions::NEAREST,
                        ),
                        ctx.load_texture(
                            "radar-fix-current",
                            binary_to_colour(im.current, Color32::from_rgba_unmultiplied(0, 70, 255, 210)),
                            egui::TextureOptions::NEAREST,
                        ),
                    )
                });
                (
                    im.key,
                    textures,
                    (im.reference_centre, im.reference.width as f64 * im.metres_per_px),
                    (im.current_centre, im.current.width as f64 * im.metres_per_px),
                )
            })
        };
        match overlay {
            Some((key, textures, reference, current)) => {
                if let Some((r, c)) = textures {
                    self.fix_textures = Some((key, r, c));
                }
                if let Some((_, rt, ct)) = &self.fix_textures {
                    let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
                    for ((centre, side_m), tex) in [(reference, rt), (current, ct)] {
                        let c = v.to_screen(plane.to_local(centre));
                        let half = (side_m / 2.0 / v.metres_per_point) as f32;
                        painter.image(tex.id(), Rect::from_center_size(c, vec2(2.0 * half, 2.0 * half)), uv, Color32::WHITE);
                    }
                }
            }
            None => self.fix_textures = None,
        }
        if let Some(crate::core::engine::RadarFixPicture::Proposed { position, window_m, .. }) = &pic.radar_fix {
            let c = v.to_screen(plane.to_local(*position));
            let half = (window_m / 2.0 / v.metres_per_point) as f32;
            painter.rect_stroke(
                Rect::from_center_size(c, vec2(2.0 * half, 2.0 * half)),
                0.0,
                Stroke::new(1.5, Color32::from_rgb(40, 90, 230)),
                egui::StrokeKind::Middle,
            );
            let d = 8.0;
            painter.line_segment([c + vec2(-d, 0.0), c + vec2(d, 0.0)], Stroke::new(3.0, Color32::from_rgb(230, 200, 0)));
            painter.line_segment([c + vec2(0.0, -d), c + vec2(0.0, d)], Stroke::new(3.0, Color32::from_rgb(230, 200, 0)));
        }
        if let (Some(r), Some(own_p)) = (pic.monitor.as_ref().and_then(|m| m.last.as_ref()), pic.own_ship.position) {
            if let Some(g) = &r.guidance {
                let from = v.to_screen(plane.to_local(own_p));
                let to = v.to_screen(plane.to_local(g.corridor_point));
                painter.arrow(from, to - from, Stroke::new(3.0, self.palette.warning));
                painter.text(
                    to + vec2(6.0, 6.0),
                    Align2::LEFT_TOP,
                    format!("{:03.0}° {:.0} m", g.to_corridor_deg, g.to_corridor_m),
                    FontId::proportional(13.0),
                    self.palette.warning,
                );
            }
        }

        let (range_nm, ring_nm) = RANGE_SCALES[self.range_idx];
        if let Some(own) = own {
            let antenna = v.to_screen(own);
            // the radar sweep, on the GPU
            if let (Some(uploads), Some(now), true) = (self.radar.as_mut(), pic.time, self.show_radar) {
                let u = PpiUniforms {
                    rect_min: [rect.min.x, rect.min.y],
                    rect_size: [rect.width(), rect.height()],
                    antenna: [antenna.x, antenna.y],
                    metres_per_point: v.metres_per_point as f32,
                    range_m: pic.radar.range_m as f32,
                    now_s: 0.0,
                    afterglow_s: 2.0,
                    threshold: 35.0 / 255.0,
                    spokes: 0.0,
                    cells: 0.0,
                    max_age_s: 7.5,
                    _pad: [0.0; 2],
                    colour: pal.echo,
                };
                let engine = match (&self.live, &self.replay) {
                    (Some(l), _) => &l.engine,
                    (None, Some(r)) => r.engine(),
                    (None, None) => self.drill.engine(),
                };
                let cb = uploads.callback(engine.radar_image(), u, now);
                painter.add(egui_wgpu::Callback::new_paint_callback(rect, cb));
            }
            // sweep line
            let sweep = EastNorth::from_polar(pic.radar.range_m, pic.radar.sweep_bearing_deg);
            painter.line_segment([antenna, v.to_screen(own + sweep)], Stroke::new(1.5, pal.sweep));
            // range rings with labels
            let mut k = 1;
            while (k as f64) * ring_nm <= range_nm + 1e-9 {
                let r_nm = k as f64 * ring_nm;
                let r = (r_nm * NM_M / v.metres_per_point) as f32;
                painter.circle_stroke(antenna, r, Stroke::new(1.0, pal.rings));
                painter.text(
                    antenna + vec2(r * 0.7071 + 3.0, -r * 0.7071 - 3.0),
                    Align2::LEFT_BOTTOM,
                    format!("{r_nm}"),
                    FontId::monospace(11.0),
                    pal.rings,
                );
                k += 1;
            }
            // dead reckoning: the 95 % uncertainty circle around the estimated position
            if let Some(sigma) = pic.own_ship.dr_sigma_m {
                let r = (2.45 * sigma / v.metres_per_point) as f32;
                painter.circle_stroke(antenna, r, Stroke::new(2.0, self.palette.warning));
                painter.text(
                    antenna + vec2(r * 0.7071 + 4.0, r * 0.7071 + 4.0),
                    Align2::LEFT_TOP,
                    format!("DR ±{:.0} m (95 %)", 2.45 * sigma),
                    FontId::proportional(12.0),
                    self.palette.warning,
                );
            }
            // own ship: heading line to the range edge, COG/SOG vector, symbol
            if let Some(h) = pic.own_ship.heading_deg {
                painter.line_segment(
                    [antenna, v.to_screen(own + EastNorth::from_polar(range_nm * NM_M, h))],
                    Stroke::new(1.0, pal.own_ship),
                );
            }
            if let (Some(c), Some(s)) = (pic.own_ship.cog_deg, pic.own_ship.sog_kn) {
                let len = s * NM_M * VECTOR_MIN / 60.0;
                let tip = v.to_screen(own + EastNorth::from_polar(len, c));
                painter.line_segment([antenna, tip], Stroke::new(2.0, pal.own_ship));
                for m in 1..VECTOR_MIN as i32 {
                    let p = v.to_screen(own + EastNorth::from_polar(len * m as f64 / VECTOR_MIN, c));
                    painter.circle_filled(p, 1.5, pal.own_ship);
                }
            }
            let len_pt = (self.drill.scenario().own_ship.length_m / v.metres_per_point) as f32;
            if len_pt > 12.0 {
                // to scale: a ship outline along the heading
                let h = pic.own_ship.heading_deg.unwrap_or(0.0);
                let l = self.drill.scenario().own_ship.length_m;
                let b = l / 5.0;
                let hull = [
                    (0.0, 0.5 * l),
                    (0.5 * b, 0.2 * l),
                    (0.5 * b, -0.5 * l),
                    (-0.5 * b, -0.5 * l),
                    (-0.5 * b, 0.2 * l),
                ];
                let (s, c) = h.to_radians().sin_cos();
                let pts = hull
                    .iter()
                    .map(|(x, y)| v.to_screen(own + EastNorth::new(x * c + y * s, -x * s + y * c)))
                    .collect();
                painter.add(Shape::convex_polygon(pts, Color32::TRANSPARENT, Stroke::new(1.5, pal.own_ship)));
            } else {
                painter.circle_stroke(antenna, 6.0, Stroke::new(1.5, pal.own_ship));
                painter.circle_stroke(antenna, 11.0, Stroke::new(1.0, pal.own_ship));
            }
        }
        if let Some(own) = own {
            let own_v = EastNorth::from_polar(
                pic.own_ship.sog_kn.unwrap_or(0.0) * crate::core::geo::KN_MS,
                pic.own_ship.cog_deg.unwrap_or(0.0),
            );
            let flash_on = (ui.input(|i| i.time) * 2.0) as i64 % 2 == 0 || self.fixed_step_s.is_some();
            targets::draw_targets(&painter, &v, pic, own, own_v, &self.target_settings, &pal, flash_on);
            let plane = self.plane;
            targets::draw_ais(&painter, &v, pic, &|p| plane.to_local(p), own_v, &self.target_settings, &pal, flash_on);
        }
        if self.radar.is_none() {
            painter.text(
                rect.left_bottom() + vec2(8.0, -8.0),
                Align2::LEFT_BOTTOM,
                "radar layer needs the wgpu renderer",
                FontId::proportional(12.0),
                pal.warning,
            );
        }
        painter.text(
            rect.right_bottom() + vec2(-6.0, -4.0),
            Align2::RIGHT_BOTTOM,
            if self.scenario_geometry {
                "Coastline: Statistics Korea (SGIS) 2018 · not for navigation"
            } else {
                "No chart for this voyage · not for navigation"
            },
            FontId::proportional(10.0),
            pal.text,
        );
    }
}

/// A binary radar image as a texture: `on` where there is an echo, transparent elsewhere.
fn binary_to_colour(im: &crate::core::fix::image::BinaryImage, on: Color32) -> egui::ColorImage {
    let mut px = vec![Color32::TRANSPARENT; im.width * im.height];
    for y in 0..im.height {
        for x in 0..im.width {
            if im.get(x, y) {
                px[y * im.width + x] = on;
            }
        }
    }
    egui::ColorImage {
        size: [im.width, im.height],
        pixels: px,
        source_size: egui::vec2(im.width as f32, im.height as f32),
    }
}

/// The chart's land mesh and coastline rings in `plane` (none for a voyage from elsewhere).
fn chart_geometry(sc: &Scenario, plane: &crate::core::geo::LocalPlane, with_coast: bool) -> ChartGeometry {
    if !with_coast {
        return ChartGeometry {
            land: Mesh::default(),
            rings: Vec::new(),
        };
    }
    let land = sc.coastline.triangulate(plane);
    let rings = sc
        .coastline
        .rings_in_plane(plane)
        .into_iter()
        .map(|r| {
            let lo = r.iter().fold(EastNorth::new(f64::MAX, f64::MAX), |a, p| {
                EastNorth::new(a.east_m.min(p.east_m), a.north_m.min(p.north_m))
            });
            let hi = r.iter().fold(EastNorth::new(f64::MIN, f64::MIN), |a, p| {
                EastNorth::new(a.east_m.max(p.east_m), a.north_m.max(p.north_m))
            });
            (r, (lo, hi))
        })
        .collect();
    ChartGeometry { land, rings }
}

/// 37°26.520′N
pub fn fmt_lat(lat: f64) -> String {
    let a = lat.abs();
    format!("{:02}°{:06.3}′{}", a.trunc() as u32, a.fract() * 60.0, if lat >= 0.0 { 'N' } else { 'S' })
}

/// 126°35.220′E
pub fn fmt_lon(lon: f64) -> String {
    let a = lon.abs();
    format!("{:03}°{:06.3}′{}", a.trunc() as u32, a.fract() * 60.0, if lon >= 0.0 { 'E' } else { 'W' })
}

impl Drop for LookoutApp {
    fn drop(&mut self) {
        if let Some(rec) = self.recording.take() {
            if let Err(e) = rec.finish() {
                eprintln!("lookout: finishing the recording: {e}");
            }
        }
    }
}

impl eframe::App for LookoutApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let dt = ui.input(|i| i.stable_dt) as f64;
        self.step_simulation(dt);
        let pic = self.picture();
        let mut cmds = Vec::new();
        egui::Panel::top("controls").show(ui, |ui| self.top_bar_ui(ui, &mut cmds));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar_ui(ui, &pic));
        if self.replay.is_some() {
            egui::Panel::bottom("transport").show(ui, |ui| self.transport_ui(ui, &mut cmds));
        }
        if self.instructor && self.replay.is_none() && self.live.is_none() {
            let mut inst = Vec::new();
            ui.ctx().show_viewport_immediate(
                egui::ViewportId::from_hash_of("instructor"),
                egui::ViewportBuilder::default()
                    .with_title("Lookout — instructor")
                    .with_inner_size([380.0, 320.0]),
                |ui, class| {
                    if class == egui::ViewportClass::EmbeddedWindow {
                        // a backend with one window (tests): shown as a window inside it
                        egui::Window::new("Instructor window").show(ui.ctx(), |ui| self.instructor_ui(ui, &mut inst));
                    } else {
                        egui::CentralPanel::default().show(ui, |ui| self.instructor_ui(ui, &mut inst));
                    }
                },
            );
            cmds.extend(inst);
        }
        let flash_on = (ui.input(|i| i.time) * 2.0) as i64 % 2 == 0 || self.fixed_step_s.is_some();
        let mut engine_cmds = Vec::new();
        egui::Panel::right("targets").default_size(360.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                targets::target_list_ui(ui, &pic, &mut self.target_settings, &mut engine_cmds, flash_on)
            });
        });
        cmds.extend(engine_cmds.into_iter().map(UiCommand::Engine));
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.chart_ui(ui, &pic));
        cmds.extend(std::mem::take(&mut self.clicked).into_iter().map(UiCommand::Engine));
        self.apply(cmds);
        if !self.paused {
            ui.ctx().request_repaint();
        }
    }
}
