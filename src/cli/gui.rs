//! `lookout gui` (and `lookout` alone): the display, on the drill, a recording or live sensors.

use anyhow::Result;
use std::path::PathBuf;

#[derive(Debug, Default, clap::Args)]
pub struct GuiArgs {
    /// Scenario file (TOML); default: the built-in drill.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Start this many minutes into the drill (the simulation runs ahead without radar).
    #[arg(long, default_value_t = 0.0)]
    pub start_min: f64,
    /// Library of earlier voyages: a voyage database and/or a fleet library's URL
    /// (postgresql://…; the database is asked first); default: the demo's, built on first run.
    #[arg(long)]
    pub history: Vec<String>,
    /// Replay a recorded voyage instead, with a transport bar: a voyage database, or a capture
    /// (.pcap, .pcapng, gzip) or NMEA log, imported into a database beside it first (with
    /// --history H.db, H.db's radar frames are the radar fix's library, e.g. from
    /// `lookout library --frames-from`).
    #[arg(long, conflicts_with_all = ["scenario", "start_min"])]
    pub replay: Option<PathBuf>,
    /// With --replay: the voyage id (default: the last in the file).
    #[arg(long, requires = "replay")]
    pub voyage: Option<i64>,
    /// Record every input and command of the session into this voyage database.
    #[arg(long, conflicts_with = "replay")]
    pub record: Option<PathBuf>,
    /// Open the instructor's window too: GNSS faults injected into the drill, out of the trainee's view.
    #[arg(long, conflicts_with_all = ["replay", "live"])]
    pub instructor: bool,
    /// Live sensors instead (a config file naming the sources and outputs; see `lookout live`).
    #[arg(long, conflicts_with_all = ["replay", "scenario", "record"])]
    pub live: Option<PathBuf>,
    /// The display's view (TOML: orientation, motion, palette, EBL/VRM, index lines…).
    #[arg(long)]
    pub view: Option<PathBuf>,
    /// An S-57 ENC cell (…000, its updates beside it) drawn under a recording, a live session or
    /// a drill on a coastline (a drill on an ENC has its own); again for more cells, each place
    /// drawn from the largest scale that covers it.
    #[arg(long)]
    pub enc: Vec<PathBuf>,
    /// Render one frame off-screen at the window's size through the same wgpu path, write this PNG, exit.
    #[arg(long, conflicts_with = "live")]
    pub screenshot: Option<PathBuf>,
    /// With --screenshot: seconds to run before the frame (a drill from --start-min; a replay from its start).
    #[arg(long, default_value_t = 10.0, requires = "screenshot")]
    pub run_s: f64,
    /// With --screenshot: the window's size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x800", requires = "screenshot")]
    pub size: String,
    /// With --screenshot: a trial manoeuvre in progress, COURSE_DEG,SPEED_KN,DELAY_MIN (planned at the frame's time less a minute).
    #[arg(long, requires = "screenshot")]
    pub trial: Option<String>,
    /// With --screenshot: the developer's inspector open, on this track (0: the first there is).
    #[arg(long, requires = "screenshot")]
    pub inspector: Option<u32>,
}

pub fn run(a: GuiArgs) -> Result<()> {
    let view = a.view.as_deref().map(lookout::core::radar_tools::view_file::ViewSettings::load).transpose()?;
    let mut cells = Vec::new();
    for path in &a.enc {
        cells.push(anyhow::Context::context(super::open_enc(path), "--enc")?);
    }
    let enc = (!cells.is_empty()).then(|| std::sync::Arc::new(lookout::core::enc::cell_set::CellSet::new(cells)));
    if let Some(out) = &a.screenshot {
        return screenshot(&a, view, enc, out);
    }
    let display = lookout::ui::Display { view, enc };
    match (a.replay, a.live) {
        (Some(db), _) => {
            let history = super::HistoryChoice::parse(&a.history)?;
            if history.fleet()?.is_some() {
                anyhow::bail!("--replay with --history: a voyage database's radar frames only, not a fleet library's URL");
            }
            lookout::ui::run_replay(&db, a.voyage, display, history.file.as_deref())
        }
        (None, Some(cfg)) => lookout::ui::run_live(&cfg, display),
        (None, None) => {
            let history = super::HistoryChoice::parse(&a.history)?;
            let setup = lookout::core::drill::DrillSetup {
                scenario: a.scenario.unwrap_or_else(lookout::demo_scenario),
                start_min: a.start_min,
                fleet: history.fleet()?,
                history: history.file,
                record: a.record,
            };
            lookout::ui::run_drill(&setup, a.instructor, display)
        }
    }
}

fn screenshot(
    a: &GuiArgs,
    view: Option<lookout::core::radar_tools::view_file::ViewSettings>,
    enc: Option<std::sync::Arc<lookout::core::enc::cell_set::CellSet>>,
    out: &std::path::Path,
) -> Result<()> {
    let size = parse_size(&a.size)?;
    let trial = a.trial.as_deref().map(parse_trial).transpose()?;
    let shot = lookout::ui::Screenshot {
        view,
        enc,
        size,
        run_s: a.run_s,
        trial,
        instructor: a.instructor,
        inspector: a.inspector.map(|id| (id > 0).then_some(id)),
    };
    let history = super::HistoryChoice::parse(&a.history)?;
    let source = match &a.replay {
        Some(db) => lookout::ui::ShotSource::Replay(db.clone(), a.voyage),
        None => lookout::ui::ShotSource::Drill(lookout::core::drill::DrillSetup {
            scenario: a.scenario.clone().unwrap_or_else(lookout::demo_scenario),
            start_min: a.start_min,
            fleet: history.fleet()?,
            history: history.file,
            record: None,
        }),
    };
    lookout::ui::screenshot(source, &shot, out)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

fn parse_size(s: &str) -> Result<(f32, f32)> {
    let bad = || anyhow::anyhow!("--size {s}: expected WIDTHxHEIGHT in points, e.g. 1920x1080");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h): (f32, f32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if !(200.0..=8000.0).contains(&w) || !(200.0..=8000.0).contains(&h) {
        return Err(bad());
    }
    Ok((w, h))
}

fn parse_trial(s: &str) -> Result<(f64, f64, f64)> {
    let bad = || anyhow::anyhow!("--trial {s}: expected COURSE_DEG,SPEED_KN,DELAY_MIN, e.g. 060,12,3");
    let v: Vec<f64> = s.split(',').map(|x| x.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    match v[..] {
        [c, sp, d] if (0.0..360.0).contains(&c) && (0.0..=40.0).contains(&sp) && d > 0.0 && d <= 60.0 => Ok((c, sp, d)),
        _ => Err(bad()),
    }
}
