//! `lookout track`: the ATA tracker over a file of plots.

use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct TrackArgs {
    #[arg(long)]
    pub plots: PathBuf,
    /// Own ship in the same local plane (absent: stationary at the origin).
    #[arg(long)]
    pub own: Option<PathBuf>,
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: TrackArgs) -> Result<()> {
    track(&a.plots, a.own.as_deref(), &a.out)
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
