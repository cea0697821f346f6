//! `lookout library`: a library of earlier voyages, simulated (`lookout library --scenario …`),
//! and a fleet's library on a server (`push`, `pull`).

use super::{progress_bar, progress_end};
use anyhow::Result;
use lookout::core::sim::Scenario;
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct LibraryArgs {
    #[command(subcommand)]
    pub action: Option<Action>,
    /// Scenario whose route the reference voyages sail.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    #[arg(long, default_value_t = 10)]
    pub voyages: usize,
    /// Stop each voyage after this many minutes (default: the whole route).
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Voyage database to write the reference voyages into.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Instead of simulating: take the radar frames of a real recording (a voyage database,
    /// or a capture or log, imported first) into --out, while its GNSS was trusted.
    #[arg(long, conflicts_with = "scenario")]
    pub frames_from: Option<PathBuf>,
    /// With --frames-from: the voyage (default: the last).
    #[arg(long, requires = "frames_from")]
    pub voyage: Option<i64>,
    /// With --frames-from: a frame this often, seconds.
    #[arg(long, default_value_t = 30.0)]
    pub frames_every_s: f64,
}

#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Send voyages (navigation samples, monitor steps, radar frames) to a fleet library; a voyage pushed again changes nothing.
    Push(PushArgs),
    /// Fill a local voyage database with a route's voyages from a fleet library, for when the ship is offline.
    Pull(PullArgs),
}

#[derive(Debug, clap::Args)]
pub struct PushArgs {
    /// Voyage database to push from.
    pub db: PathBuf,
    /// Only this voyage (default: every voyage in the file).
    #[arg(long)]
    pub voyage: Option<i64>,
    /// The fleet library, postgresql://user@host[:port]/database (default: $LOOKOUT_LIBRARY_URL); the password from PGPASSWORD or ~/.pgpass.
    #[arg(long)]
    pub to: Option<String>,
}

#[derive(Debug, clap::Args)]
pub struct PullArgs {
    /// The fleet library (default: $LOOKOUT_LIBRARY_URL).
    #[arg(long)]
    pub from: Option<String>,
    /// The route (RTZ or GPX) whose voyages to take.
    #[arg(long)]
    pub route: PathBuf,
    /// Only voyages that passed within --radius-nm of LAT,LON, and the radar frames there.
    #[arg(long, requires = "radius_nm")]
    pub near: Option<String>,
    #[arg(long, requires = "near")]
    pub radius_nm: Option<f64>,
    /// Voyage database to write (replaced whole).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: LibraryArgs) -> Result<()> {
    match a.action {
        Some(Action::Push(p)) => push(p),
        Some(Action::Pull(p)) => pull(p),
        None if a.frames_from.is_some() => frames_from(&a),
        None => {
            let (Some(scenario), Some(out)) = (a.scenario.as_deref(), a.out.as_deref()) else {
                anyhow::bail!("library: give --scenario S.toml --out H.db to simulate a library, or `library push` / `library pull` for a fleet's");
            };
            library(scenario, a.voyages, a.minutes, out)
        }
    }
}

fn library(scenario: &Path, voyages: usize, minutes: Option<f64>, out: &Path) -> Result<()> {
    use lookout::core::library::{LibrarySpread, simulate_reference_voyages};
    if !(1..=1000).contains(&voyages) {
        anyhow::bail!("--voyages {voyages}: expected 1 … 1000");
    }
    if let Some(m) = minutes.filter(|m| !(*m > 0.0 && *m <= 24.0 * 60.0)) {
        anyhow::bail!("--minutes {m}: expected a number of minutes in (0, 1440]");
    }
    let sc = Scenario::load(scenario)?;
    let mut db = VoyageDb::create(out)?;
    let spread = LibrarySpread {
        voyages,
        minutes,
        ..LibrarySpread::default()
    };
    simulate_reference_voyages(&sc, &spread, &mut db, |done, total| progress_bar("sailing reference voyages", done, total))?;
    progress_end();
    println!("{voyages} reference voyages of {} -> {}", sc.name, out.display());
    Ok(())
}

fn frames_from(a: &LibraryArgs) -> Result<()> {
    let (Some(recording), Some(out)) = (a.frames_from.as_deref(), a.out.as_deref()) else {
        anyhow::bail!("library --frames-from R: give --out L.db too");
    };
    if !(5.0..=3600.0).contains(&a.frames_every_s) {
        anyhow::bail!("--frames-every-s {}: expected 5 … 3600 seconds", a.frames_every_s);
    }
    let db = lookout::core::replay::voyage_for(recording, |_| {})?;
    let (id, frames) = lookout::core::library::frames_from_recording(&db, a.voyage, out, a.frames_every_s)?;
    println!("voyage {id}: {frames} radar frames of {} -> {}", recording.display(), out.display());
    if frames == 0 {
        println!("  note: no frame was taken: the recording needs a radar, a trusted GNSS position and a heading for at least two sweeps");
    }
    Ok(())
}

fn push(a: PushArgs) -> Result<()> {
    use lookout::fleet::push::Pushed;
    let server = lookout::fleet::Server::parse(&lookout::fleet::resolve_url(a.to.as_deref())?)?;
    let mut db = VoyageDb::open_read_only(&a.db)?;
    let reports = lookout::fleet::push::push(&server, &mut db, a.voyage, |d, t| progress_bar("pushing voyages", d, t))?;
    progress_end();
    for r in &reports {
        let what = match r.outcome {
            Pushed::New => "pushed",
            Pushed::Unchanged => "already there, unchanged",
            Pushed::Replaced => "replaced its older state",
        };
        println!(
            "voyage {} '{}' ({}): {what} ({} navigation samples, {} monitor steps, {} radar frames)",
            r.local_id, r.name, r.uid, r.nav_samples, r.monitor_steps, r.radar_frames
        );
        if r.nav_samples == 0 {
            println!(
                "  note: voyage {} has no navigation samples, so it gives the history area nothing (an `import` keeps a recording's sentences only; `live --record` and `gui --record` keep the samples)",
                r.local_id
            );
        }
    }
    println!("{} voyages -> {}", reports.len(), server.at);
    Ok(())
}

fn pull(a: PullArgs) -> Result<()> {
    let server = lookout::fleet::Server::parse(&lookout::fleet::resolve_url(a.from.as_deref())?)?;
    let route = lookout::core::route::read_route(&a.route)?;
    let near = match (a.near.as_deref(), a.radius_nm) {
        (Some(s), Some(r)) => {
            let bad = || anyhow::anyhow!("--near {s}: expected LAT,LON in degrees, e.g. 37.25,126.40");
            let (la, lo) = s.split_once(',').ok_or_else(bad)?;
            let centre = lookout::core::geo::LatLon::new(la.trim().parse().map_err(|_| bad())?, lo.trim().parse().map_err(|_| bad())?);
            anyhow::ensure!(centre.is_valid(), bad());
            anyhow::ensure!(r > 0.0 && r <= 500.0, "--radius-nm {r}: expected (0, 500] nautical miles");
            Some(lookout::fleet::pull::Near {
                centre,
                radius_m: r * lookout::core::geo::NM_M,
            })
        }
        _ => None,
    };
    let r = lookout::fleet::pull::pull(&server, &route, near, &a.out)?;
    println!(
        "{} voyages of {} ({} navigation samples, {} monitor steps, {} radar frames) from {} -> {}",
        r.voyages,
        route.name,
        r.nav_samples,
        r.monitor_steps,
        r.radar_frames,
        server.at,
        a.out.display()
    );
    Ok(())
}
