//! `lookout chart …`: what an S-57 ENC cell holds once its updates are applied.
//!
//! - `chart summary CELL.000`: edition and update, scale, extent, features by class, notes.
//! - `chart info CELL.000`: CSV `class,count`, the feature records of each object class.
//! - `chart depth CELL.000 [MORE.000 …] --points P.csv`: for each `lat,lon` row, CSV
//!   `lat,lon,area,drval1_m,drval2_m` — `area` is `depth` (the DEPARE or DRGARE holding it),
//!   `land` or `none`. Given several cells, the largest scale whose coverage holds the point
//!   answers, named in one more column, `cell`.
//!
//! What the reader skipped goes to stderr as `lookout: note: …`, so stdout stays CSV.

use anyhow::{Context, Result, bail};
use lookout::core::enc::Cell;
use lookout::core::enc::cell_set::CellSet;
use lookout::core::enc::seabed::Seabed;
use lookout::core::geo::LatLon;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct ChartArgs {
    #[command(subcommand)]
    pub what: ChartVerb,
}

#[derive(Debug, clap::Subcommand)]
pub enum ChartVerb {
    /// Edition, update, scale, extent and features by class, for reading.
    Summary(CellArg),
    /// CSV class,count: the feature records of each object class after the updates.
    Info(CellArg),
    /// CSV lat,lon,area,drval1_m,drval2_m for each lat,lon row of --points (and cell, given
    /// several cells).
    Depth(DepthArgs),
}

#[derive(Debug, clap::Args)]
pub struct CellArg {
    /// The base cell (…000); its updates (.001, .002 …) beside it are applied in order.
    pub cell: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct DepthArgs {
    /// The base cells (…000); each one's updates beside it are applied in order. Where cells
    /// overlap, the largest scale answers.
    #[arg(required = true, num_args = 1..)]
    pub cells: Vec<PathBuf>,
    /// CSV with columns lat,lon (degrees).
    #[arg(long)]
    pub points: PathBuf,
}

use super::open_enc as open;

fn by_class(c: &Cell) -> BTreeMap<&str, usize> {
    let mut by_class: BTreeMap<&str, usize> = BTreeMap::new();
    for f in &c.features {
        *by_class.entry(f.acronym.as_str()).or_default() += 1;
    }
    by_class
}

pub fn run(a: ChartArgs) -> Result<()> {
    match a.what {
        ChartVerb::Summary(a) => summary(&a.cell),
        ChartVerb::Info(a) => {
            let c = open(&a.cell)?;
            println!("class,count");
            for (class, n) in by_class(&c) {
                println!("{class},{n}");
            }
            Ok(())
        }
        ChartVerb::Depth(a) => depth(&a),
    }
}

fn summary(path: &Path) -> Result<()> {
    use lookout::core::enc::cache::{Source, open_telling};
    let t0 = std::time::Instant::now();
    let (c, source) = open_telling(path, &lookout::core::enc::cache::default_dir()).with_context(|| format!("reading the ENC {}", path.display()))?;
    let took_ms = t0.elapsed().as_secs_f64() * 1e3;
    for n in &c.notes {
        eprintln!("lookout: note: {n}");
    }
    let how = match source {
        Source::Parsed(Ok(_)) | Source::Process => "read",
        Source::Parsed(Err(why)) => {
            eprintln!("lookout: note: the parsed chart is not cached: {why}");
            "read"
        }
        Source::Disk(_) => "taken from the chart cache",
    };
    println!(
        "{}: edition {} update {} of {} (1:{}), {} files {how} in {took_ms:.0} ms",
        c.info.name,
        c.info.edition,
        c.info.update,
        c.info.issue_date,
        c.info.compilation_scale,
        c.files.len()
    );
    if let Some((sw, ne)) = c.bounds() {
        println!("extent {sw:.4} … {ne:.4}");
    }
    println!("{} features:", c.features.len());
    for (class, n) in by_class(&c) {
        println!("  {class:8} {n}");
    }
    Ok(())
}

fn depth(a: &DepthArgs) -> Result<()> {
    let (table, cols) = lookout::core::csvutil::read_table(&a.points, &["lat", "lon"])?;
    let mut points = Vec::with_capacity(table.rows.len());
    for row in &table.rows {
        let p = LatLon::new(table.num(row, cols[0])?, table.num(row, cols[1])?);
        if !p.is_valid() {
            bail!("{}:{}: a position is out of range", table.file, row.0);
        }
        points.push(p);
    }
    let cells = a.cells.iter().map(|c| open(c)).collect::<Result<Vec<_>>>()?;
    let set = CellSet::new(cells);
    let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v}"));
    let several = set.cells().len() > 1;
    println!("lat,lon,area,drval1_m,drval2_m{}", if several { ",cell" } else { "" });
    for p in points {
        let (i, seabed) = set.seabed_at(p);
        let (area, d1, d2) = match seabed {
            Seabed::Depth { drval1_m, drval2_m, .. } => ("depth", num(drval1_m), num(drval2_m)),
            Seabed::Land { .. } => ("land", String::new(), String::new()),
            Seabed::None => ("none", String::new(), String::new()),
        };
        let cell = match (several, i) {
            (false, _) => String::new(),
            (true, i) => format!(",{}", i.map_or("", |i| set.cells()[i].info.name.as_str())),
        };
        println!("{},{},{area},{d1},{d2}{cell}", p.lat_deg, p.lon_deg);
    }
    Ok(())
}
