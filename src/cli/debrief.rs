//! `lookout debrief`: the trainer's drill debrief.

use anyhow::{Context, Result};
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct DebriefArgs {
    /// Voyage database of the drill (`lookout sim` or `gui --record`).
    pub db: PathBuf,
    /// Voyage id (default: the last voyage in the file).
    #[arg(long)]
    pub voyage: Option<i64>,
    /// Markdown debrief to write.
    #[arg(long)]
    pub out: PathBuf,
    /// The true, GNSS, dead-reckoned and radar-fixed tracks as a PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn run(a: DebriefArgs) -> Result<()> {
    debrief(&a.db, a.voyage, &a.out, a.plot.as_deref())
}

fn debrief(db: &Path, voyage: Option<i64>, out: &Path, plot: Option<&Path>) -> Result<()> {
    let vdb = VoyageDb::open_read_only(db)?;
    let id = vdb.voyage_or_last(voyage)?;
    let mut d = lookout::core::debrief::debrief(&vdb, id)?;
    if d.track.is_empty() && d.truth.is_empty() {
        d.track = lookout::core::debrief::replayed_track(db, id)?;
        if !d.track.is_empty() {
            d.notes
                .push("the voyage keeps no navigation samples (an import): own ship's track is replayed from its sentences".into());
        }
    }
    std::fs::write(out, d.markdown()).with_context(|| format!("{}: cannot write", out.display()))?;
    if let Some(p) = plot {
        d.write_plot(p).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    eprintln!("debrief of voyage {id} -> {}", out.display());
    Ok(())
}
