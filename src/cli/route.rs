//! `lookout route check`: a route's legs and corridors against an ENC (IEC 61174's route check):
//! each place a leg, or its corridor, meets an area shallower than the safety depth, land, or an
//! isolated danger, with its position; each part of a leg no chart covers (not checked); and
//! each leg charted by a cell that was not read whole (cut short, records skipped, updates
//! missing: not fully checked). Exit status 1 when there is any.

use anyhow::{Result, bail};
use lookout::core::enc::cell_set::CellSet;
use lookout::core::enc::route_check::HazardKind;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RouteArgs {
    #[command(subcommand)]
    pub what: RouteVerb,
}

#[derive(Debug, clap::Subcommand)]
pub enum RouteVerb {
    /// Check a route against an ENC cell for a ship of this draught and under-keel clearance.
    Check(CheckArgs),
}

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The route (RTZ, or a GPX route as OpenCPN exports it).
    #[arg(long)]
    pub route: PathBuf,
    /// An ENC cell (…000), its updates beside it applied; again for more cells, where the
    /// largest scale speaks for the place it covers.
    #[arg(long, required = true)]
    pub enc: Vec<PathBuf>,
    /// Own ship's draught, metres.
    #[arg(long)]
    pub draught_m: f64,
    /// The under-keel clearance wanted, metres.
    #[arg(long, default_value_t = 1.0)]
    pub ukc_m: f64,
    /// Own ship's beam, metres: a hazard within half of it from the track is on the track.
    #[arg(long, default_value_t = 0.0)]
    pub beam_m: f64,
}

pub fn run(a: RouteArgs) -> Result<()> {
    let RouteVerb::Check(a) = a.what;
    // the largest ships draw about 25 m and are 62 m in the beam
    for (name, v, most) in [("--draught-m", a.draught_m, 50.0), ("--ukc-m", a.ukc_m, 50.0), ("--beam-m", a.beam_m, 100.0)] {
        if !(v.is_finite() && (0.0..=most).contains(&v)) {
            bail!("{name} {v}: expected metres from 0 to {most}");
        }
    }
    let routes = lookout::core::route::read_routes(&a.route)?;
    let mut cells = Vec::new();
    for path in &a.enc {
        cells.push(super::open_enc(path)?);
    }
    let set = CellSet::new(cells);
    let mut any = false;
    for (i, route) in routes.iter().enumerate() {
        if routes.len() > 1 {
            println!("{}route {} of {} in {}:", if i > 0 { "\n" } else { "" }, i + 1, routes.len(), a.route.display());
        }
        any |= check(&set, route, &a);
    }
    if !any {
        return Ok(());
    }
    // found hazards are the answer, not a failure of the command: status 1, as grep's "no match"
    use std::io::Write;
    std::io::stdout().flush()?;
    std::process::exit(1)
}

/// Checks one route and says what was found; true when anything was (a hazard, a part no chart
/// covers, a cell not read whole).
fn check(set: &CellSet, route: &lookout::core::route::Route, a: &CheckArgs) -> bool {
    let safety = a.draught_m + a.ukc_m;
    let found = set.check_route(route, safety, a.beam_m);
    let charts: Vec<String> = set
        .cells()
        .iter()
        .map(|c| format!("{} edition {} update {}", c.info.name, c.info.edition, c.info.update))
        .collect();
    let legs = route.waypoints.len().saturating_sub(1);
    println!(
        "{} ({legs} {}) against {}, safety depth {safety:.1} m ({:.1} m draught + {:.1} m under the keel):",
        route.name,
        if legs == 1 { "leg" } else { "legs" },
        charts.join(", "),
        a.draught_m,
        a.ukc_m
    );
    let uncharted_m = print_uncharted(set, route);
    let uncharted = uncharted_m > 0.0;
    let damaged = print_damaged(set, route);
    if found.is_empty() {
        let elsewhere = match (uncharted, damaged) {
            (false, false) => "",
            (true, false) => "where the charts cover it, ",
            (_, true) => "in what the charts hold, ",
        };
        // (the parts off the chart are measured as the spherical length is)
        let length_m: f64 = route
            .waypoints
            .windows(2)
            .map(|w| lookout::core::geo::haversine_m(w[0].position, w[1].position))
            .sum();
        if uncharted_m >= 0.999 * length_m {
            println!("no part of the route lies on the charts given: nothing of it was checked");
        } else {
            println!("{elsewhere}no leg or corridor meets land, an area shallower than {safety:.1} m or a danger");
        }
        if !uncharted && !damaged {
            return false;
        }
    }
    for c in &found {
        let kind = match c.kind {
            HazardKind::Shallow => "shallower than the safety depth",
            HazardKind::Land => "land",
            HazardKind::Danger => "danger",
        };
        let from = &route.waypoints[c.leg - 1].name;
        let to = &route.waypoints[c.leg].name;
        println!(
            "leg {} ({from} → {to}): {} meets {kind}: {} ({} feature {}) at {}",
            c.leg,
            if c.on_track { "the track" } else { "the corridor" },
            c.what,
            c.cell,
            c.feature,
            c.position
        );
    }
    true
}

/// Each leg part no chart covers, as not checked; how long they are in all, metres.
fn print_uncharted(set: &CellSet, route: &lookout::core::route::Route) -> f64 {
    let uncharted = set.uncharted_legs(route);
    for u in &uncharted {
        let from = &route.waypoints[u.leg - 1].name;
        let to = &route.waypoints[u.leg].name;
        println!(
            "leg {} ({from} → {to}): {:.2} NM of it (its track or its corridor) lies outside the charts' coverage, from {}: not checked",
            u.leg,
            u.outside_m / lookout::core::geo::NM_M,
            u.first
        );
    }
    uncharted.iter().map(|u| u.outside_m).sum()
}

/// Each cell not read whole (cut short, records skipped, updates missing) that charts a leg: it
/// may lack the very hazard on the route. Whether there is any.
fn print_damaged(set: &CellSet, route: &lookout::core::route::Route) -> bool {
    let mut damaged = false;
    for (i, cell) in set.cells().iter().enumerate() {
        let legs = set.legs_charted_by(i, route);
        if cell.notes.is_empty() || legs.is_empty() {
            continue;
        }
        damaged = true;
        let legs: Vec<String> = legs.iter().map(usize::to_string).collect();
        println!(
            "{} was not read whole ({} problem{}, the first: {}): leg{} {} not fully checked",
            cell.info.name,
            cell.notes.len(),
            if cell.notes.len() == 1 { "" } else { "s" },
            cell.notes[0],
            if legs.len() == 1 { "" } else { "s" },
            legs.join(", ")
        );
    }
    damaged
}
