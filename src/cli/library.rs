//! `lookout library`: a library of earlier voyages, simulated.

use super::progress_bar;
use anyhow::Result;
use lookout::core::sim::Scenario;
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct LibraryArgs {
    #[arg(long)]
    pub scenario: PathBuf,
    #[arg(long, default_value_t = 10)]
    pub voyages: usize,
    /// Stop each voyage after this many minutes (default: the whole route).
    #[arg(long)]
    pub minutes: Option<f64>,
    /// Voyage database to write the reference voyages into.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: LibraryArgs) -> Result<()> {
    library(&a.scenario, a.voyages, a.minutes, &a.out)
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
