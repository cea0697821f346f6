//! `lookout monitor`: route monitoring (seed 000 Ph1 A–D) of a file of fixes.

use anyhow::{Context, Result};
use lookout::core::library::load_history;
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum HistoryArea {
    Quadrilateral,
    Band,
}

#[derive(Debug, clap::Args)]
pub struct MonitorArgs {
    /// Route (RTZ 1.0/1.1/1.2, or GPX `rte`).
    #[arg(long)]
    pub route: PathBuf,
    #[arg(long)]
    pub fixes: PathBuf,
    /// Library of earlier voyages: a voyage database with reference voyages, and/or a fleet
    /// library's URL (postgresql://user@host/db; the database is asked first).
    #[arg(long)]
    pub history: Vec<String>,
    #[arg(long)]
    pub out: PathBuf,
    /// Coastline (GeoJSON) that sets the look-ahead horizon; default: the bundled one.
    #[arg(long)]
    pub coast: Option<PathBuf>,
    /// A fixed look-ahead horizon, minutes, instead of 5/15/30 by distance to the coast.
    #[arg(long)]
    pub horizon_min: Option<f64>,
    /// The Step B area: the paper's quadrilateral or Lookout's route band.
    #[arg(long, value_enum, default_value = "band")]
    pub history_area: HistoryArea,
    /// Step B: earlier positions within ± this many seconds of the same elapsed time.
    #[arg(long, default_value_t = 60.0)]
    pub history_window_s: f64,
    /// Messages in Korean.
    #[arg(long)]
    pub korean: bool,
}

pub fn run(a: MonitorArgs) -> Result<()> {
    monitor(
        &a.route,
        &a.fixes,
        &super::HistoryChoice::parse(&a.history)?,
        &a.out,
        a.coast.as_deref(),
        a.horizon_min,
        a.history_area,
        a.history_window_s,
        a.korean,
    )
}

#[allow(clippy::too_many_arguments)]
fn monitor(
    route: &Path,
    fixes: &Path,
    history: &super::HistoryChoice,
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
    let mut routes = lookout::core::route::read_routes(route)?;
    if routes.len() > 1 {
        eprintln!(
            "lookout: note: {} holds {} routes; the first, '{}', is monitored",
            route.display(),
            routes.len(),
            routes[0].name
        );
    }
    let route = std::sync::Arc::new(routes.swap_remove(0));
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
        if coast.is_none() && !near_coastline(&coastline, &route) {
            eprintln!(
                "lookout: note: the route is far from the bundled coastline ({}), and no --coast was given: the distance to the coast is unknown, so the look-ahead is the coastal one everywhere (give --coast or --horizon-min)",
                coast_file.display()
            );
        } else {
            m = m.with_coast(coast_distance(&coastline, &route));
        }
    }
    if let Some(fleet) = history.fleet()? {
        m = m.with_history_source(fleet.history);
    }
    if let Some(h) = &history.file {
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

/// Whether a waypoint of the route lies within half a degree of the coastline's extent.
fn near_coastline(coastline: &lookout::core::chart::Coastline, route: &lookout::core::route::Route) -> bool {
    let points = coastline.polygons.iter().flat_map(|p| p.rings.iter().flatten());
    let (mut s, mut w, mut n, mut e) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in points {
        (s, w, n, e) = (s.min(p.lat_deg), w.min(p.lon_deg), n.max(p.lat_deg), e.max(p.lon_deg));
    }
    let margin = 0.5;
    route.waypoints.iter().any(|wp| {
        let p = wp.position;
        (s - margin..=n + margin).contains(&p.lat_deg) && (w - margin..=e + margin).contains(&p.lon_deg)
    })
}

/// The distance to the coast around the route (rasterised at 20 m, looked up at 100 m).
fn coast_distance(coastline: &lookout::core::chart::Coastline, route: &lookout::core::route::Route) -> std::sync::Arc<lookout::core::chart::CoastDistance> {
    let plane = lookout::core::geo::LocalPlane::new(route.waypoints[route.waypoints.len() / 2].position);
    let mask = lookout::core::chart::LandMask::new(coastline, &plane, 20.0);
    std::sync::Arc::new(lookout::core::chart::CoastDistance::new(&mask, plane, 100.0))
}
