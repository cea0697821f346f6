//! `lookout report`: the Step D report of a recorded voyage.

use anyhow::{Context, Result};
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Voyage database.
    pub db: PathBuf,
    /// Voyage id (default: the last voyage in the file).
    #[arg(long)]
    pub voyage: Option<i64>,
    /// Markdown report to write.
    #[arg(long)]
    pub out: PathBuf,
    /// CSV of the same situations and alerts.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

pub fn run(a: ReportArgs) -> Result<()> {
    report(&a.db, a.voyage, &a.out, a.csv.as_deref())
}

fn report(db: &Path, voyage: Option<i64>, out: &Path, csv: Option<&Path>) -> Result<()> {
    let vdb = VoyageDb::open_read_only(db)?;
    let id = vdb.voyage_or_last(voyage)?;
    let (md, table) = lookout::core::report::voyage_report(&vdb, id)?;
    std::fs::write(out, md).with_context(|| format!("{}: cannot write", out.display()))?;
    if let Some(c) = csv {
        std::fs::write(c, table).with_context(|| format!("{}: cannot write", c.display()))?;
    }
    eprintln!("report of voyage {id} -> {}", out.display());
    Ok(())
}
