//! The `lookout` command: the GUI by default, and headless verbs.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use lookout::core::drill::Drill;
use lookout::core::nmea::{NmeaData, parse_line};
use lookout::core::sensors::SensorEvent;
use lookout::core::sim::Scenario;
use lookout::core::voyage::VoyageDb;
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "lookout", version, about = "Radar and chart display for navigators (not certified for navigation)")]
struct Cli {
    #[command(subcommand)]
    command: Option<Verb>,
}

#[derive(Subcommand)]
enum Verb {
    /// Open the chart and radar display (the default: the built-in Incheon–Deokjeokdo drill).
    Gui {
        /// Scenario file (TOML); default: the built-in drill.
        #[arg(long)]
        scenario: Option<PathBuf>,
    },
    /// Simulate a scenario headless and record it, with ground truth, into a voyage database.
    Sim {
        #[arg(long)]
        scenario: PathBuf,
        /// Minutes of voyage to simulate.
        #[arg(long)]
        minutes: f64,
        /// Voyage database (SQLite) to write; a new voyage is added if it exists.
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command.unwrap_or(Verb::Gui { scenario: None }) {
        Verb::Gui { scenario } => lookout::ui::run(&scenario.unwrap_or_else(lookout::demo_scenario)),
        Verb::Sim { scenario, minutes, out } => sim(&scenario, minutes, &out),
    };
    if let Err(e) = result {
        eprintln!("lookout: {e:#}");
        std::process::exit(2);
    }
}

fn sim(scenario: &PathBuf, minutes: f64, out: &PathBuf) -> Result<()> {
    if !(minutes > 0.0 && minutes <= 24.0 * 60.0) {
        anyhow::bail!("--minutes {minutes}: expected a number of minutes in (0, 1440]");
    }
    let sc = Scenario::load(scenario)?;
    let name = sc.name.clone();
    let start = sc.start;
    let mut drill = Drill::new(sc);
    let mut db = VoyageDb::create(out)?;
    let mut rec = db.start_voyage(&name, "sim", Some(&scenario.display().to_string()), start)?;
    let total_s = (minutes * 60.0).round() as u64;
    let mut failure = None;
    let mut last_pct = u64::MAX;
    for s in 0..total_s {
        drill.advance_with(1.0, |ev, engine| {
            if failure.is_some() {
                return;
            }
            let mut r = rec.event(ev);
            if let SensorEvent::Nmea { line, .. } = ev {
                if let Ok(p) = parse_line(line) {
                    if matches!(&p.data, NmeaData::Fix(f) if f.sentence == "RMC") {
                        r = r.and_then(|_| rec.nav_sample(&engine.picture()));
                    }
                }
            }
            if let Err(e) = r {
                failure = Some(e);
            }
        });
        if let Some(e) = failure.take() {
            return Err(e).context("recording the voyage");
        }
        for t in drill.sim_mut().take_truth() {
            rec.truth(&t)?;
        }
        let pct = (s + 1) * 100 / total_s;
        if pct / 10 != last_pct / 10 {
            eprint!("\rsimulating {name}: {pct:3}%");
            last_pct = pct;
        }
        if drill.sim().finished() {
            eprint!("\rown ship arrived after {:.1} min", drill.elapsed_s() / 60.0);
            break;
        }
    }
    eprintln!();
    let id = rec.voyage_id;
    rec.finish()?;
    let pic = drill.engine().picture();
    println!(
        "voyage {id}: {:.1} min, {} NMEA lines ({} bad), {} radar spokes, {} nav samples -> {}",
        drill.elapsed_s() / 60.0,
        pic.input.nmea_lines,
        pic.input.nmea_errors,
        pic.input.spokes,
        db.count("nav_samples", id)?,
        out.display()
    );
    Ok(())
}
