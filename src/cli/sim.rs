//! `lookout sim`: a scenario simulated headless and recorded, with ground truth.

use anyhow::{Context, Result};
use lookout::core::drill::Drill;
use lookout::core::fix::FrameRecorder;
use lookout::core::library::load_history;
use lookout::core::session::{NavSampling, RecorderSink};
use lookout::core::sim::Scenario;
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct SimArgs {
    #[arg(long)]
    pub scenario: PathBuf,
    /// Minutes of voyage to simulate.
    #[arg(long)]
    pub minutes: f64,
    /// Voyage database (SQLite) to write; a new voyage is added if it exists.
    #[arg(long)]
    pub out: PathBuf,
    /// Library of earlier voyages for route monitoring Step B and the radar fix: a voyage
    /// database and/or a fleet library's URL (postgresql://…; the database is asked first).
    #[arg(long)]
    pub history: Vec<String>,
    /// Store a geo-referenced radar frame this often while GNSS is trusted (0: none).
    #[arg(long, default_value_t = 30.0)]
    pub frames_every_s: f64,
}

pub fn run(a: SimArgs) -> Result<()> {
    sim(&a.scenario, a.minutes, &a.out, &super::HistoryChoice::parse(&a.history)?, a.frames_every_s)
}

fn sim(scenario: &Path, minutes: f64, out: &Path, history: &super::HistoryChoice, frames_every_s: f64) -> Result<()> {
    if !(minutes > 0.0 && minutes <= 24.0 * 60.0) {
        anyhow::bail!("--minutes {minutes}: expected a number of minutes in (0, 1440]");
    }
    if !(frames_every_s == 0.0 || (5.0..=3600.0).contains(&frames_every_s)) {
        anyhow::bail!("--frames-every-s {frames_every_s}: expected 0 (none) or 5 … 3600 seconds");
    }
    let sc = Scenario::load(scenario)?;
    let (name, start) = (sc.name.clone(), sc.start);
    let sweep_s = 60.0 / sc.radar.rpm;
    let mut drill = Drill::new(sc);
    let (own_history, radar) = match &history.file {
        Some(h) => {
            let db = VoyageDb::open_read_only(h)?;
            (Some(load_history(&db)?), db.radar_library()?)
        }
        None => (None, lookout::core::fix::RadarLibrary::default()),
    };
    drill = drill.with_libraries(own_history, radar, history.fleet()?);
    if frames_every_s > 0.0 {
        // the first frame once a whole sweep is on the picture
        drill.record_frames(FrameRecorder::new(start.plus_seconds(sweep_s.ceil()), frames_every_s, sweep_s));
    }
    let mut rec = VoyageDb::create(out)?.into_recorder(&name, "sim", Some(&scenario.display().to_string()), start)?;
    rec.record_spokes(true);
    let id = rec.voyage_id;
    drill.add_sink(Box::new(RecorderSink::new(rec, NavSampling::EverySecond)));
    let total_s = (minutes * 60.0).round() as u64;
    let mut last_pct = u64::MAX;
    for s in 0..total_s {
        drill.run(1.0);
        if let Some(e) = drill.take_failure() {
            return Err(anyhow::anyhow!(e)).context("recording the voyage");
        }
        let pct = (s + 1) * 100 / total_s;
        if pct / 10 != last_pct / 10 {
            super::progress(format_args!("simulating {name}: {pct:3}%"));
            last_pct = pct;
        }
        if drill.sim().finished() {
            break;
        }
    }
    super::progress_end();
    if drill.sim().finished() {
        eprintln!("own ship arrived after {:.1} min", drill.elapsed_s() / 60.0);
    }
    drill.finish().context("recording the voyage")?;
    let pic = drill.picture();
    let db = VoyageDb::open_read_only(out)?;
    println!(
        "voyage {id}: {:.1} min, {} NMEA lines ({} bad), {} radar spokes, {} nav samples, {} monitor steps, {} alert changes, {} radar frames -> {}",
        drill.elapsed_s() / 60.0,
        pic.input.nmea_lines,
        pic.input.nmea_errors,
        pic.input.spokes,
        db.count("nav_samples", id)?,
        db.count("monitor_steps", id)?,
        db.count("alert_events", id)?,
        db.count("radar_frames", id)?,
        out.display()
    );
    Ok(())
}
