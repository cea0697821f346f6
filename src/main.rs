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
        /// Start this many minutes into the drill (the simulation runs ahead without radar).
        #[arg(long, default_value_t = 0.0)]
        start_min: f64,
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
    }) {
        Verb::Gui { scenario, start_min } => lookout::ui::run(&scenario.unwrap_or_else(lookout::demo_scenario), start_min),
        Verb::Sim { scenario, minutes, out } => sim(&scenario, minutes, &out),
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
