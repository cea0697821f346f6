//! The `lookout` command: the GUI by default, and headless verbs.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use lookout::core::drill::Drill;
use lookout::core::library::load_history;
use lookout::core::sim::Scenario;
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(name = "lookout", version, about = "Radar and chart display for navigators (not certified for navigation)")]
struct Cli {
    #[command(subcommand)]
    command: Option<Verb>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum HistoryArea {
    Quadrilateral,
    Band,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MatchMethod {
    Exhaustive,
    Ordered,
}

#[derive(Subcommand)]
enum Verb {
    /// Open the chart and radar display (the default: the built-in Incheon–Deokjeokdo drill).
    Gui {
        /// Scenario file (TOML); default: the built-in drill.
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Start this many minutes into the drill (the simulation runs ahead without radar).
        #[arg(long, default_value_t = 0.0)]
        start_min: f64,
        /// Library of earlier voyages (voyage database); default: the demo's, built on first run.
        #[arg(long)]
        history: Option<PathBuf>,
        /// Replay a recorded voyage (voyage database) instead, with a transport bar.
        #[arg(long, conflicts_with_all = ["scenario", "start_min", "history"])]
        replay: Option<PathBuf>,
        /// With --replay: the voyage id (default: the last in the file).
        #[arg(long, requires = "replay")]
        voyage: Option<i64>,
        /// Record every input and command of the session into this voyage database.
        #[arg(long, conflicts_with = "replay")]
        record: Option<PathBuf>,
        /// Open the instructor's window too: GNSS faults injected into the drill, out of the trainee's view.
        #[arg(long, conflicts_with_all = ["replay", "live"])]
        instructor: bool,
        /// Live sensors instead (a config file naming the sources and outputs; see `lookout live`).
        #[arg(long, conflicts_with_all = ["replay", "scenario", "record"])]
        live: Option<PathBuf>,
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
        /// Library of earlier voyages for route monitoring Step B (a voyage database).
        #[arg(long)]
        history: Option<PathBuf>,
        /// Store a geo-referenced radar frame this often while GNSS is trusted (0: none).
        #[arg(long, default_value_t = 30.0)]
        frames_every_s: f64,
    },
    /// Route monitoring (seed 000 Ph1 A–D) of fixes X.csv (time_utc,lat,lon,cog_deg,sog_kn); one A.csv row per fix.
    Monitor {
        /// Route (RTZ 1.0/1.1/1.2).
        #[arg(long)]
        route: PathBuf,
        #[arg(long)]
        fixes: PathBuf,
        /// Library of earlier voyages (a voyage database with reference voyages).
        #[arg(long)]
        history: Option<PathBuf>,
        #[arg(long)]
        out: PathBuf,
        /// Coastline (GeoJSON) that sets the look-ahead horizon; default: the bundled one.
        #[arg(long)]
        coast: Option<PathBuf>,
        /// A fixed look-ahead horizon, minutes, instead of 5/15/30 by distance to the coast.
        #[arg(long)]
        horizon_min: Option<f64>,
        /// The Step B area: the paper's quadrilateral or Lookout's route band.
        #[arg(long, value_enum, default_value = "band")]
        history_area: HistoryArea,
        /// Step B: earlier positions within ± this many seconds of the same elapsed time.
        #[arg(long, default_value_t = 60.0)]
        history_window_s: f64,
        /// Messages in Korean.
        #[arg(long)]
        korean: bool,
    },
    /// Radar fix (seed 000 Ph2-C): where the current radar image lies in the reference image.
    Match {
        /// Current radar image (PNG; echo = opaque and bright, e.g. blue on transparent).
        #[arg(long)]
        current: PathBuf,
        /// Reference radar image of an earlier voyage, north up, same scale.
        #[arg(long)]
        reference: PathBuf,
        #[arg(long)]
        metres_per_pixel: f64,
        /// Where the search starts (the estimated position), metres east/north of the reference centre.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        start_dx_m: f64,
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        start_dy_m: f64,
        /// Search ± this many metres around the start.
        #[arg(long, default_value_t = 1000.0)]
        search_m: f64,
        /// exhaustive (coarse to fine, ±3° heading) or the paper's ordered search.
        #[arg(long, value_enum, default_value = "exhaustive")]
        method: MatchMethod,
        /// Write the coarse score map as a PNG.
        #[arg(long)]
        score_map: Option<PathBuf>,
    },
    /// Build a library of earlier voyages by sailing a scenario's route again with realistic spread.
    Library {
        #[arg(long)]
        scenario: PathBuf,
        #[arg(long, default_value_t = 10)]
        voyages: usize,
        /// Stop each voyage after this many minutes (default: the whole route).
        #[arg(long)]
        minutes: Option<f64>,
        /// Voyage database to write the reference voyages into.
        #[arg(long)]
        out: PathBuf,
    },
    /// The voyage report (Step D): every situation and alert of a recorded voyage, Markdown and CSV.
    Report {
        /// Voyage database.
        db: PathBuf,
        /// Voyage id (default: the last voyage in the file).
        #[arg(long)]
        voyage: Option<i64>,
        /// Markdown report to write.
        #[arg(long)]
        out: PathBuf,
        /// CSV of the same situations and alerts.
        #[arg(long)]
        csv: Option<PathBuf>,
    },
    /// Import a real recording (a network capture or an NMEA 0183 log) into a voyage database.
    Import {
        /// pcap or pcapng capture (optionally .gz): Navico BR24/3G/4G/HALO spokes and NMEA on UDP.
        #[arg(long, conflicts_with = "nmea", required_unless_present = "nmea")]
        pcap: Option<PathBuf>,
        /// NMEA 0183 log (optionally .gz), with or without TAG-block times.
        #[arg(long)]
        nmea: Option<PathBuf>,
        /// Voyage database to write; a new voyage is added if it exists.
        #[arg(long)]
        out: PathBuf,
        /// For a log with times of day but no date, or no time at all: when it starts (ISO 8601).
        #[arg(long)]
        start: Option<String>,
        /// Voyage name (default: the file name).
        #[arg(long)]
        name: Option<String>,
    },
    /// Run the engine on live sensors (NMEA over UDP/TCP/serial, IEC 61162-450, Navico spokes) and send TTM/TLL/OSD/ALF.
    Live {
        /// Config file (TOML) naming the sources and outputs.
        config: PathBuf,
        /// Stop after this many seconds (default: run until interrupted).
        #[arg(long)]
        seconds: Option<f64>,
        /// Record every input into this voyage database.
        #[arg(long)]
        record: Option<PathBuf>,
    },
    /// Run the whole engine over a recorded voyage and write the Step-D report.
    Replay {
        /// Voyage database.
        db: PathBuf,
        /// Voyage id (default: the last voyage in the file).
        #[arg(long)]
        voyage: Option<i64>,
        /// Markdown report to write.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// The trainer's drill debrief: time to alarm, time to a confirmed radar fix, each fix's error, the tracks plotted.
    Debrief {
        /// Voyage database of the drill (`lookout sim` or `gui --record`).
        db: PathBuf,
        /// Voyage id (default: the last voyage in the file).
        #[arg(long)]
        voyage: Option<i64>,
        /// Markdown debrief to write.
        #[arg(long)]
        out: PathBuf,
        /// The true, GNSS, dead-reckoned and radar-fixed tracks as a PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Track plots (ATA): P.csv scan,time_s,range_m,bearing_deg[,amplitude]; O.csv time_s,x_m,y_m,hdg_deg.
    Track {
        #[arg(long)]
        plots: PathBuf,
        /// Own ship in the same local plane (absent: stationary at the origin).
        #[arg(long)]
        own: Option<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// The relative-position format of seed 001: MSE table, codes for given targets, plot.
    Relpos {
        /// Largest range sent, metres.
        #[arg(long, default_value_t = 1000.0)]
        dmax: f64,
        /// Distance bits M.
        #[arg(long, default_value_t = 8)]
        range_bits: u32,
        /// Bearing bits N.
        #[arg(long, default_value_t = 8)]
        bearing_bits: u32,
        /// Total bits K (checked against M + N when given).
        #[arg(long)]
        bits: Option<u32>,
        /// Ratio α of the look-up table (eq. 1), > 1.
        #[arg(long, default_value_t = lookout::core::relpos::study::FIG3_ALPHA)]
        alpha: f64,
        /// CSV with own_lat,own_lon,lat,lon rows: print their codes and decoded positions.
        #[arg(long)]
        targets: Option<PathBuf>,
        /// Write the MSE curves as a PNG.
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Monte-Carlo targets per radius.
        #[arg(long, default_value_t = 200_000)]
        samples: usize,
        /// Print the whole study (best α, Lloyd–Max, message capacity) as Markdown instead.
        #[arg(long)]
        study: bool,
        /// With --study: AIS tracks (CSV: Time,MMSI,Latitude_degrees,Longitude_degrees,COG_degrees,SOG_knots) for the real-range case.
        #[arg(long)]
        ais: Option<PathBuf>,
    },
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command.unwrap_or(Verb::Gui {
        scenario: None,
        start_min: 0.0,
        history: None,
        replay: None,
        voyage: None,
        record: None,
        live: None,
        instructor: false,
    }) {
        Verb::Gui { replay: Some(db), voyage, .. } => lookout::ui::run_replay(&db, voyage),
        Verb::Gui { live: Some(cfg), .. } => lookout::ui::run_live(&cfg),
        Verb::Gui {
            scenario,
            start_min,
            history,
            record,
            instructor,
            ..
        } => lookout::ui::run_recording(
            &scenario.unwrap_or_else(lookout::demo_scenario),
            start_min,
            history.as_deref(),
            record.as_deref(),
            instructor,
        ),
        Verb::Sim {
            scenario,
            minutes,
            out,
            history,
            frames_every_s,
        } => sim(&scenario, minutes, &out, history.as_deref(), frames_every_s),
        Verb::Monitor {
            route,
            fixes,
            history,
            out,
            coast,
            horizon_min,
            history_area,
            history_window_s,
            korean,
        } => monitor(
            &route,
            &fixes,
            history.as_deref(),
            &out,
            coast.as_deref(),
            horizon_min,
            history_area,
            history_window_s,
            korean,
        ),
        Verb::Match {
            current,
            reference,
            metres_per_pixel,
            start_dx_m,
            start_dy_m,
            search_m,
            method,
            score_map,
        } => match_images(
            &current,
            &reference,
            metres_per_pixel,
            (start_dx_m, start_dy_m),
            search_m,
            method,
            score_map.as_deref(),
        ),
        Verb::Library {
            scenario,
            voyages,
            minutes,
            out,
        } => library(&scenario, voyages, minutes, &out),
        Verb::Report { db, voyage, out, csv } => report(&db, voyage, &out, csv.as_deref()),
        Verb::Import { pcap, nmea, out, start, name } => import(pcap.as_deref(), nmea.as_deref(), &out, start.as_deref(), name),
        Verb::Replay { db, voyage, report } => replay(&db, voyage, report.as_deref()),
        Verb::Live { config, seconds, record } => live(&config, seconds, record.as_deref()),
        Verb::Debrief { db, voyage, out, plot } => debrief(&db, voyage, &out, plot.as_deref()),
        Verb::Track { plots, own, out } => track(&plots, own.as_deref(), &out),
        Verb::Relpos {
            study: true,
            dmax,
            samples,
            ais,
            plot,
            ..
        } => relpos_study(dmax, samples, ais.as_deref(), plot.as_deref()),
        Verb::Relpos {
            dmax,
            range_bits,
            bearing_bits,
            bits,
            alpha,
            targets,
            plot,
            samples,
            ..
        } => relpos(dmax, range_bits, bearing_bits, bits, alpha, targets.as_deref(), plot.as_deref(), samples),
    };
    if let Err(e) = result {
        eprintln!("lookout: {e:#}");
        std::process::exit(2);
    }
}

fn sim(scenario: &PathBuf, minutes: f64, out: &PathBuf, history: Option<&Path>, frames_every_s: f64) -> Result<()> {
    if !(minutes > 0.0 && minutes <= 24.0 * 60.0) {
        anyhow::bail!("--minutes {minutes}: expected a number of minutes in (0, 1440]");
    }
    if !(frames_every_s == 0.0 || (5.0..=3600.0).contains(&frames_every_s)) {
        anyhow::bail!("--frames-every-s {frames_every_s}: expected 0 (none) or 5 … 3600 seconds");
    }
    let sc = Scenario::load(scenario)?;
    let name = sc.name.clone();
    let start = sc.start;
    let mut drill = Drill::new(sc);
    if let Some(h) = history {
        drill = drill.with_history(load_history(&VoyageDb::open_read_only(h)?)?);
    }
    let sweep_s = 60.0 / drill.scenario().radar.rpm;
    // the first frame once a whole sweep is on the picture
    let mut frames = (frames_every_s > 0.0).then(|| lookout::core::fix::FrameRecorder::new(start.plus_seconds(sweep_s.ceil()), frames_every_s, sweep_s));
    let mut db = VoyageDb::create(out)?;
    let mut rec = db.start_voyage(&name, "sim", Some(&scenario.display().to_string()), start)?;
    rec.record_spokes(true);
    let total_s = (minutes * 60.0).round() as u64;
    let mut failure = None;
    let mut last_pct = u64::MAX;
    for s in 0..total_s {
        drill.advance_with(1.0, |ev, engine| {
            if failure.is_none() {
                failure = rec.event(ev).and_then(|_| rec.observe(ev, engine)).err();
            }
        });
        if let Some(e) = failure.take() {
            return Err(e).context("recording the voyage");
        }
        for t in drill.sim_mut().take_truth() {
            rec.truth(&t)?;
        }
        if let Some(fr) = frames.as_mut() {
            if let Some((t, centre, cog, image)) = fr.observe(drill.engine()) {
                rec.radar_frame(t, centre, cog, lookout::core::fix::FRAME_METRES_PER_PX, &image)?;
            }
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

#[allow(clippy::too_many_arguments)]
fn monitor(
    route: &Path,
    fixes: &Path,
    history: Option<&Path>,
    out: &Path,
    coast: Option<&Path>,
    horizon_min: Option<f64>,
    area: HistoryArea,
    window_s: f64,
    korean: bool,
) -> Result<()> {
    use lookout::core::monitor::report::{STEP_CSV_HEADER, read_fixes, step_csv_row};
    use lookout::core::monitor::{HistoryMethod, Language, Monitor, MonitorConfig};
    use std::io::Write;
    if !(window_s > 0.0 && window_s <= 3600.0) {
        anyhow::bail!("--history-window-s {window_s}: expected seconds in (0, 3600]");
    }
    if let Some(h) = horizon_min.filter(|h| !(*h > 0.0 && *h <= 120.0)) {
        anyhow::bail!("--horizon-min {h}: expected minutes in (0, 120]");
    }
    let route = std::sync::Arc::new(lookout::core::route::read_rtz(route)?);
    let fixes = read_fixes(fixes)?;
    let config = MonitorConfig {
        history_window_s: window_s,
        history_method: match area {
            HistoryArea::Quadrilateral => HistoryMethod::Quadrilateral,
            HistoryArea::Band => HistoryMethod::RouteBand,
        },
        horizon_override_min: horizon_min,
        ..MonitorConfig::default()
    };
    let mut m = Monitor::new(route.clone(), config);
    // the coastline sets the horizon; it is rasterised around the route
    let coast_file = coast
        .map(Path::to_path_buf)
        .unwrap_or_else(|| lookout::assets_dir().join("coast/incheon_coast_kostat2018.geojson"));
    if horizon_min.is_none() {
        let coastline = lookout::core::chart::Coastline::read_geojson(&coast_file)?;
        let plane = lookout::core::geo::LocalPlane::new(route.waypoints[route.waypoints.len() / 2].position);
        let mask = lookout::core::chart::LandMask::new(&coastline, &plane, 20.0);
        m = m.with_coast(std::sync::Arc::new(lookout::core::chart::CoastDistance::new(&mask, plane, 100.0)));
    }
    if let Some(h) = history {
        let lib = load_history(&VoyageDb::open_read_only(h)?)?;
        if lib.voyages.is_empty() {
            anyhow::bail!("{}: no reference voyages in this database", h.display());
        }
        m = m.with_history(lib);
    }
    let lang = if korean { Language::Korean } else { Language::English };
    let file = std::fs::File::create(out).with_context(|| format!("{}: cannot create", out.display()))?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "{STEP_CSV_HEADER}")?;
    let mut check = 0;
    for f in &fixes {
        let r = m.step(*f);
        check += (r.status.as_str() == "check") as usize;
        writeln!(w, "{}", step_csv_row(&r, lang))?;
    }
    w.flush()?;
    eprintln!("{} fixes, {check} to check -> {}", fixes.len(), out.display());
    Ok(())
}

fn match_images(current: &Path, reference: &Path, mpp: f64, start_m: (f64, f64), search_m: f64, method: MatchMethod, map: Option<&Path>) -> Result<()> {
    use lookout::core::fix::image::BinaryImage;
    use lookout::core::fix::matching::{MatchConfig, exhaustive_search, ordered_search};
    if !(mpp > 0.0 && mpp <= 1000.0) {
        anyhow::bail!("--metres-per-pixel {mpp}: expected (0, 1000]");
    }
    if !(start_m.0.is_finite() && start_m.1.is_finite()) {
        anyhow::bail!("--start-dx-m/--start-dy-m: expected numbers of metres");
    }
    let search_px = (search_m / mpp).round();
    if !(1.0..=2048.0).contains(&search_px) {
        anyhow::bail!("--search-m {search_m}: at {mpp} m/px that is {search_px} px; expected 1 … 2048 px");
    }
    let cur = BinaryImage::read(current)?;
    let refi = BinaryImage::read(reference)?;
    // image y grows south
    let start = ((start_m.0 / mpp).round() as i32, (-start_m.1 / mpp).round() as i32);
    let cfg = MatchConfig {
        search_px: search_px as usize,
        ..MatchConfig::default()
    };
    let r = match method {
        MatchMethod::Exhaustive => exhaustive_search(&cur, &refi, start, &cfg),
        MatchMethod::Ordered => ordered_search(&cur, &refi, (0, 0), start, &cfg),
    }
    .map_err(|e| anyhow::anyhow!("{} against {}: {e}", current.display(), reference.display()))?;
    println!("dx_m,dy_m,jaccard,candidates,heading_deg,runner_up_dx_m,runner_up_dy_m,runner_up_jaccard");
    let ru = r.runner_up;
    println!(
        "{:.1},{:.1},{:.4},{},{:.1},{},{},{}",
        r.best.dx_px as f64 * mpp,
        -r.best.dy_px as f64 * mpp,
        r.best.jaccard,
        r.evaluated,
        r.best.heading_deg,
        ru.map(|c| format!("{:.1}", c.dx_px as f64 * mpp)).unwrap_or_default(),
        ru.map(|c| format!("{:.1}", -c.dy_px as f64 * mpp)).unwrap_or_default(),
        ru.map(|c| format!("{:.4}", c.jaccard)).unwrap_or_default(),
    );
    if let (Some(path), Some(m)) = (map, &r.score_map) {
        let side = m.side() as u32;
        let img = image::GrayImage::from_fn(side, side, |x, y| image::Luma([(m.at(x as i32 - m.half, y as i32 - m.half) * 255.0) as u8]));
        img.save(path).with_context(|| format!("{}: cannot write the score map", path.display()))?;
    }
    Ok(())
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
    eprintln!();
    println!("{voyages} reference voyages of {} -> {}", sc.name, out.display());
    Ok(())
}

fn import(pcap: Option<&Path>, nmea: Option<&Path>, out: &Path, start: Option<&str>, name: Option<String>) -> Result<()> {
    use lookout::core::import::{import_nmea_log, import_pcap, write_voyage};
    let start = match start {
        Some(s) => Some(
            lookout::core::sensors::UtcTime::parse_iso(s)
                .ok_or_else(|| anyhow::anyhow!("--start '{s}': expected an ISO 8601 time such as 2024-06-01T08:00:00Z"))?,
        ),
        None => None,
    };
    let (file, imported) = match (pcap, nmea) {
        (Some(p), _) => (p, import_pcap(p, |n| eprint!("\rreading {}: {n} datagrams", p.display()))?),
        (None, Some(n)) => (n, import_nmea_log(n, start)?),
        (None, None) => anyhow::bail!("give --pcap F or --nmea F"),
    };
    eprint!("\r");
    let name = name.unwrap_or_else(|| file.file_name().map(|f| f.to_string_lossy().to_string()).unwrap_or_default());
    let mut db = VoyageDb::create(out)?;
    let id = write_voyage(&mut db, &name, &imported, |done, total| progress_bar("writing", done, total))?;
    eprintln!();
    print!("{}", imported.report.summary());
    println!("voyage {id}: {} events -> {}", imported.events.len(), out.display());
    Ok(())
}

fn live(config: &Path, seconds: Option<f64>, record: Option<&Path>) -> Result<()> {
    use lookout::live::{Live, LiveConfig, NmeaOutput};
    let cfg = LiveConfig::load(config)?;
    let live = Live::start(&cfg)?;
    let mut out = NmeaOutput::open(&cfg.outputs)?;
    eprintln!("live: {} -> {} output(s)", live.names.join(", "), cfg.outputs.len());
    let mut db = match record {
        Some(p) => Some(VoyageDb::create(p)?),
        None => None,
    };
    let mut rec = match db.as_mut() {
        Some(db) => {
            let mut r = db.start_voyage("live", "live", None, lookout::core::sensors::UtcTime::from_chrono(chrono::Utc::now()))?;
            r.record_spokes(true);
            Some(r)
        }
        None => None,
    };
    let mut engine = lookout::core::engine::Engine::default();
    let started = std::time::Instant::now();
    let mut last_status = std::time::Instant::now();
    while seconds.is_none_or(|s| started.elapsed().as_secs_f64() < s) {
        for ev in live.take(std::time::Duration::from_millis(100), 8192) {
            engine.handle(&ev);
            if let Some(r) = rec.as_mut() {
                r.event(&ev)?;
                r.observe(&ev, &engine)?;
            }
        }
        out.send(&engine);
        if last_status.elapsed().as_secs_f64() >= 10.0 {
            last_status = std::time::Instant::now();
            let pic = engine.picture();
            eprintln!(
                "live: {} events ({} dropped), {} NMEA, {} spokes, {} targets, {} AIS, {} sentences out",
                live.received.load(std::sync::atomic::Ordering::Relaxed),
                live.dropped.load(std::sync::atomic::Ordering::Relaxed),
                pic.input.nmea_lines,
                pic.input.spokes,
                pic.targets.targets.len(),
                pic.ais.len(),
                out.sent
            );
        }
    }
    if let Some(r) = rec {
        r.finish()?;
    }
    let pic = engine.picture();
    println!(
        "live: {} NMEA lines ({} not understood), {} spokes, {} sentences sent",
        pic.input.nmea_lines, pic.input.nmea_errors, pic.input.spokes, out.sent
    );
    Ok(())
}

fn replay(db: &Path, voyage: Option<i64>, report: Option<&Path>) -> Result<()> {
    use lookout::core::replay::Replay;
    use std::fmt::Write as _;
    let mut r = Replay::open(db, voyage)?;
    for n in &r.notes {
        eprintln!("lookout: note: {n}");
    }
    let (first, last) = r.span();
    let info = r.info().clone();
    // The run's monitor steps and alert changes go into a scratch database for the report.
    let mut scratch = VoyageDb::create(Path::new(":memory:"))?;
    let mut rec = scratch.start_voyage(&info.name, &format!("replay of {}", info.kind), None, first)?;
    let mut failure = None;
    let mut firm_tracks = std::collections::BTreeSet::new();
    let total_s = last.seconds_since(first).max(1e-6);
    let mut t = first;
    let mut last_pct = u64::MAX;
    while t <= last {
        t = t.plus_seconds(1.0);
        r.advance_observed(t, &mut |ev, engine| {
            if failure.is_none() {
                failure = rec.observe(ev, engine).err();
            }
        })?;
        for tg in &r.picture().targets.targets {
            if tg.track.status == lookout::core::ata::TrackStatus::Firm {
                firm_tracks.insert(tg.track.id);
            }
        }
        let pct = (t.seconds_since(first) / total_s * 100.0).min(100.0) as u64;
        if pct / 5 != last_pct / 5 {
            eprint!("\rreplaying {}: {pct:3}%", info.name);
            last_pct = pct;
        }
    }
    eprintln!();
    if let Some(e) = failure {
        return Err(e).context("collecting the replay's monitor steps");
    }
    let id = rec.voyage_id;
    rec.finish()?;
    let pic = r.picture();
    let summary = format!(
        "replayed voyage {} ({}), {:.1} min: {} NMEA lines ({} not understood), {} radar spokes, {} scans, {} targets tracked firm, {} alert changes",
        info.id,
        info.kind,
        total_s / 60.0,
        pic.input.nmea_lines,
        pic.input.nmea_errors,
        pic.input.spokes,
        pic.targets.scans,
        firm_tracks.len(),
        scratch_alerts(&r)
    );
    println!("{summary}");
    if let Some(out) = report {
        let (md, _) = lookout::core::monitor::report::voyage_report(&scratch, id)?;
        let mut text = String::new();
        let _ = writeln!(text, "<!-- lookout replay {} -->\n", db.display());
        let _ = writeln!(text, "Replay of `{}`: {summary}.\n", db.display());
        text += &md;
        std::fs::write(out, text).with_context(|| format!("{}: cannot write", out.display()))?;
        eprintln!("report -> {}", out.display());
    }
    Ok(())
}

/// Alert changes the replayed engine has made.
fn scratch_alerts(r: &lookout::core::replay::Replay) -> u64 {
    r.engine().alert_next_seq()
}

fn debrief(db: &Path, voyage: Option<i64>, out: &Path, plot: Option<&Path>) -> Result<()> {
    let vdb = VoyageDb::open_read_only(db)?;
    let id = vdb.voyage_or_last(voyage)?;
    let d = lookout::core::debrief::debrief(&vdb, id)?;
    std::fs::write(out, d.markdown()).with_context(|| format!("{}: cannot write", out.display()))?;
    if let Some(p) = plot {
        d.write_plot(p).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    eprintln!("debrief of voyage {id} -> {}", out.display());
    Ok(())
}

fn progress_bar(what: &str, done: usize, total: usize) {
    let width = 30;
    let filled = done * width / total.max(1);
    eprint!("\r{what} [{}{}] {done}/{total}", "#".repeat(filled), " ".repeat(width - filled));
}

fn report(db: &Path, voyage: Option<i64>, out: &Path, csv: Option<&Path>) -> Result<()> {
    let vdb = VoyageDb::open_read_only(db)?;
    let id = vdb.voyage_or_last(voyage)?;
    let (md, table) = lookout::core::monitor::report::voyage_report(&vdb, id)?;
    std::fs::write(out, md).with_context(|| format!("{}: cannot write", out.display()))?;
    if let Some(c) = csv {
        std::fs::write(c, table).with_context(|| format!("{}: cannot write", c.display()))?;
    }
    eprintln!("report of voyage {id} -> {}", out.display());
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn relpos(
    dmax: f64,
    m: u32,
    n: u32,
    k: Option<u32>,
    alpha: f64,
    targets: Option<&std::path::Path>,
    plot: Option<&std::path::Path>,
    samples: usize,
) -> Result<()> {
    use lookout::core::geo::{LatLon, LocalPlane, distance_m, geodesic_inverse};
    use lookout::core::relpos::{LatLonGrid, PolarQuantiser, RelPosFormat, uniform_levels};
    let format = match k {
        Some(k) => RelPosFormat::with_total_bits(k, dmax, m, n, alpha)?,
        None => RelPosFormat::new(dmax, m, n, alpha)?,
    };
    if samples == 0 {
        anyhow::bail!("--samples 0: expected at least one target per radius");
    }
    let half = (m + n) / 2;
    let grid = LatLonGrid { dmax_m: dmax, bits: half };
    let uniform = PolarQuantiser::new(uniform_levels(dmax, m), n, dmax, "polar uniform");
    let table = lookout::core::relpos::study::mse_table(&[&grid, &uniform, &format], dmax, samples, 1);
    println!(
        "# mean square error (m^2) of positions within discs; {samples} targets per radius, seed 1; K = {} (M = {m}, N = {n}), alpha = {alpha}, Dmax = {dmax} m",
        m + n
    );
    println!("radius_m,latlon_{half}+{half}_uniform,polar_uniform,polar_lut");
    for (r, row) in table.radii_m.iter().zip(&table.mse_m2) {
        println!("{r:.0},{:.4},{:.4},{:.4}", row[0], row[1], row[2]);
    }
    if let Some(path) = plot {
        lookout::core::relpos::plot::write_mse_plot(&table, &format!("Relative position, K = {} bits, Dmax = {dmax} m", m + n), path)
            .map_err(|e| anyhow::anyhow!("{}: cannot write the plot: {e}", path.display()))?;
        eprintln!("plot written to {}", path.display());
    }
    if let Some(path) = targets {
        let (table, cols) = lookout::core::csvutil::read_table(path, &["own_lat", "own_lon", "lat", "lon"])?;
        let file = &table.file;
        println!("own_lat,own_lon,lat,lon,range_m,bearing_deg,code,decoded_range_m,decoded_bearing_deg,decoded_lat,decoded_lon,error_m");
        for row in &table.rows {
            let line = row.0;
            let mut v = [0.0f64; 4];
            for (x, &c) in v.iter_mut().zip(&cols) {
                *x = table.num(row, c)?;
            }
            let (own, tgt) = (LatLon::new(v[0], v[1]), LatLon::new(v[2], v[3]));
            if !own.is_valid() || !tgt.is_valid() {
                anyhow::bail!("{file}:{line}: a position is out of range");
            }
            let g = geodesic_inverse(own, tgt);
            match format.encode(g.distance_m, g.initial_bearing_deg) {
                Some(code) => {
                    let (r, b) = format.decode(code);
                    let decoded = LocalPlane::new(own).to_latlon(lookout::core::geo::EastNorth::from_polar(r, b));
                    println!(
                        "{},{},{},{},{:.1},{:.2},{code},{r:.2},{b:.3},{:.7},{:.7},{:.2}",
                        v[0],
                        v[1],
                        v[2],
                        v[3],
                        g.distance_m,
                        g.initial_bearing_deg,
                        decoded.lat_deg,
                        decoded.lon_deg,
                        distance_m(decoded, tgt)
                    );
                }
                None => println!(
                    "{},{},{},{},{:.1},{:.2},,,,,,beyond Dmax",
                    v[0], v[1], v[2], v[3], g.distance_m, g.initial_bearing_deg
                ),
            }
        }
    }
    Ok(())
}

fn relpos_study(dmax: f64, samples: usize, ais: Option<&std::path::Path>, plot: Option<&std::path::Path>) -> Result<()> {
    if !(dmax.is_finite() && dmax > 0.0) || samples == 0 {
        anyhow::bail!("--dmax {dmax} --samples {samples}: expected a positive Dmax and at least one sample");
    }
    let (report, table) = lookout::core::relpos::report::study_report(dmax, samples, ais).map_err(|e| anyhow::anyhow!(e))?;
    print!("{report}");
    if let Some(path) = plot {
        lookout::core::relpos::plot::write_mse_plot(&table, &format!("Seed 001 Fig. 3: K = 16 bits, Dmax = {dmax} m"), path)
            .map_err(|e| anyhow::anyhow!("{}: cannot write the plot: {e}", path.display()))?;
    }
    Ok(())
}

fn track(plots: &std::path::Path, own: Option<&std::path::Path>, out: &std::path::Path) -> Result<()> {
    use lookout::core::ata::csvio::{OwnTrack, read_own, read_plots, track_to_csv};
    let own = match own {
        Some(p) => read_own(p)?,
        None => OwnTrack::default(),
    };
    let scans = read_plots(plots, &own)?;
    let csv = track_to_csv(&scans, &own, lookout::core::ata::TrackerConfig::default());
    std::fs::write(out, &csv).with_context(|| format!("{}: cannot write", out.display()))?;
    eprintln!("{} scans tracked, {} track rows -> {}", scans.len(), csv.lines().count() - 1, out.display());
    Ok(())
}
