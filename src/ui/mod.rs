//! The desktop display: eframe/egui on wgpu.
//!
//! # Brief overview
//! [`LookoutApp`] holds a [`Mode`] — the drill, a replay or live sensors, each a core session —
//! advances it by the frame time × the chosen speed, and draws its `Picture`:
//! - `chart`: the chart view, drawn by small layers (land, route and corridor, the route
//!   monitor's areas, the radar fix's overlay, the radar on the GPU via [`radar_layer`], own
//!   ship, targets);
//! - `panels`: one file per panel (top bar, status bar, transport, instructor, route monitor,
//!   alerts, targets, AIS), each a function of the Picture that pushes commands.
//!
//! Panels send commands; the app applies them once per frame, after drawing. The UI sees only
//! the Picture, the Commands and the session's API. It starts without a wgpu render state too
//! (logic-only UI tests): the radar layer is then simply not drawn.

mod app;
mod app_view;
mod chart;
pub mod chart_colours;
pub mod enc_layer;
mod import_job;
mod mode;
pub mod palette;
mod panels;
pub mod radar_layer;
mod screenshot;
pub mod target_trails;
pub mod tools;
pub mod view;

pub use app::LookoutApp;
pub use chart::EncChart;
pub use mode::Mode;
pub use screenshot::{Screenshot, ShotSource, screenshot};

use crate::core::drill::{DrillSetup, open_drill_at_once};
use crate::core::radar_tools::view_file::ViewSettings;
use crate::core::replay::Replay;
use std::path::Path;

/// A radar range scale and its ring interval, after IEC 62388.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeScale {
    pub range_nm: f64,
    pub ring_nm: f64,
}

const fn scale(range_nm: f64, ring_nm: f64) -> RangeScale {
    RangeScale { range_nm, ring_nm }
}

/// The range scales offered: IEC 62388's from ¾ NM, and the short ones a small craft's radar
/// has in a marina.
pub const RANGE_SCALES: [RangeScale; 9] = [
    scale(0.125, 0.025),
    scale(0.25, 0.05),
    scale(0.5, 0.1),
    scale(0.75, 0.25),
    scale(1.5, 0.25),
    scale(3.0, 0.5),
    scale(6.0, 1.0),
    scale(12.0, 2.0),
    scale(24.0, 4.0),
];
/// The scale a drill starts on when its radar's range is none of them.
const DEFAULT_RANGE_NM: f64 = 3.0;

/// The range scale that shows a picture reaching `range_m`: the smallest that holds nine
/// tenths of it, or the largest.
pub fn scale_for(range_m: f64) -> usize {
    RANGE_SCALES
        .iter()
        .position(|s| s.range_nm * crate::core::geo::NM_M >= 0.9 * range_m)
        .unwrap_or(RANGE_SCALES.len() - 1)
}
/// What the navigator brings to the display besides the session: a view file, ENC cells.
#[derive(Default)]
pub struct Display {
    pub view: Option<ViewSettings>,
    /// Shown with the session's own ENC, or alone where it has none (a recording, a live feed,
    /// a drill on a coastline).
    pub enc: Option<std::sync::Arc<crate::core::enc::cell_set::CellSet>>,
}

impl Display {
    fn apply(self, app: &mut LookoutApp) {
        if let Some(v) = self.view {
            app.set_view(v);
        }
        if let Some(cells) = self.enc {
            app.open_enc(cells);
        }
    }
}

/// Where the window's storage keeps the navigator's view (as the view file's text).
pub const VIEW_STORAGE_KEY: &str = "lookout.view";
/// Simulation speeds offered.
pub const SPEEDS: [f64; 7] = [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];
/// True and COG/SOG vector time, minutes.
pub const VECTOR_MIN: f64 = 6.0;

fn window_options(title: String) -> eframe::NativeOptions {
    eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 800.0]).with_title(title),
        ..Default::default()
    }
}

/// Opens the window on a drill, with the instructor's window when asked, and on `view` when
/// given (else the navigator's view of the last run).
pub fn run_drill(setup: &DrillSetup, instructor: bool, display: Display) -> anyhow::Result<()> {
    // the window opens at once; a first run's library is built behind it, its progress shown there
    let (drill, library) = open_drill_at_once(
        setup,
        |done, total| {
            eprint!(
                "\rbuilding the library of earlier voyages first (the drill starts later or is recorded) [{}{}] {done}/{total}",
                "#".repeat(done * 20 / total.max(1)),
                " ".repeat(20 - done * 20 / total.max(1))
            );
        },
        |notice| eprintln!("\r{notice}"),
    )?;
    eframe::run_native(
        "Lookout",
        window_options("Lookout — radar and chart".into()),
        Box::new(move |cc| {
            let mut app = LookoutApp::new(cc, drill);
            app.set_instructor(instructor);
            app.library_job = library;
            display.apply(&mut app);
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

/// Opens the window on live sensors (`lookout gui --live L.toml`).
pub fn run_live(config: &Path, display: Display) -> anyhow::Result<()> {
    let cfg = crate::live::LiveConfig::load(config)?;
    let mut live = crate::live::Live::start(&cfg)?.for_display();
    live.start_discovery(cfg.discovery_interface.unwrap_or(std::net::Ipv4Addr::UNSPECIFIED));
    eprintln!("live: {}", live.names.join(", "));
    let mut session = crate::live::live_session(live);
    session.add_sink(Box::new(crate::live::NmeaOutput::open(&cfg.outputs)?));
    crate::live::apply_config(&mut session, &cfg);
    // no chart for a ship anywhere: drawn around own ship once it reports a position
    eframe::run_native(
        "Lookout",
        window_options("Lookout — live".into()),
        Box::new(move |cc| {
            let mut app = LookoutApp::with_live(cc, session);
            display.apply(&mut app);
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))
}

/// Opens the window on a recording (`lookout gui --replay V.db`, or a capture or NMEA log,
/// imported first beside it), paused at its start.
pub fn run_replay(recording: &Path, voyage: Option<i64>, display: Display, radar_frames: Option<&Path>) -> anyhow::Result<()> {
    // redrawn in place on a terminal; a log or a pipe gets only the outcome below
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let db = crate::core::replay::voyage_for(recording, |p| {
        use crate::core::replay::ImportProgress;
        match p {
            _ if !terminal => {}
            ImportProgress::Reading { datagrams } if datagrams % 10_000 == 0 => eprint!("\rimporting {}: {datagrams} datagrams", recording.display()),
            ImportProgress::Writing { done, total } if done % 5_000 == 0 || done == total => {
                eprint!("\rimporting {}: writing {done}/{total} events      ", recording.display())
            }
            _ => {}
        }
    })?;
    if db != recording {
        let said = format!("replaying {} (from {})", db.display(), recording.display());
        if terminal {
            // over the progress line, to its end
            eprintln!("\r{said:<80}");
        } else {
            eprintln!("{said}");
        }
    }
    let mut replay = Replay::open(&db, voyage)?;
    if let Some(lib) = radar_frames {
        let n = replay.use_radar_frames_of(lib)?;
        eprintln!("radar fix library: {n} frames of {}", lib.display());
    }
    for n in replay.notes() {
        eprintln!("lookout: note: {n}");
    }
    eframe::run_native(
        "Lookout",
        window_options(format!("Lookout — replay of {}", db.display())),
        Box::new(move |cc| {
            let mut app = LookoutApp::with_replay(cc, replay);
            app.paused = true;
            display.apply(&mut app);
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
