//! `lookout inspect`: the developer's inspector headless — the replay run to a moment with the
//! reasons switched on, and what the inspector's panels show printed as JSON.

use anyhow::{Context, Result, bail};
use lookout::core::picture::{InspectedPlot, InspectedRejection, InspectedTrack};
use lookout::core::replay::Replay;
use lookout::core::sensors::Command;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// Voyage database.
    pub db: PathBuf,
    /// Voyage id (default: the last voyage in the file).
    #[arg(long)]
    pub voyage: Option<i64>,
    /// Seconds from the recording's first input.
    #[arg(long)]
    pub at: f64,
    /// Only this track (its history too, when it is already gone).
    #[arg(long)]
    pub track: Option<u32>,
    /// Trace the spoke at this bearing (degrees, in the picture's frame), not through the track.
    #[arg(long)]
    pub spoke_deg: Option<f64>,
    /// Also save this moment as a regression test into this directory (voyage.db, picture.json,
    /// moment.toml; add `moment!(name);` to tests/regressions.rs for tests/regressions/name).
    #[arg(long)]
    pub save_moment: Option<PathBuf>,
}

/// What is printed: the inspector's picture at the moment, and the alerts active then.
#[derive(serde::Serialize)]
struct Inspected<'a> {
    time_s: f64,
    scan: u32,
    scan_time_s: f64,
    frame: lookout::core::picture::RadarFrame,
    tracks: Vec<&'a InspectedTrack>,
    plots: &'a [InspectedPlot],
    rejected_plots: &'a [InspectedRejection],
    spoke: Option<&'a lookout::core::radar::plots::SpokeTrace>,
    radar_fix: Option<&'a lookout::core::fix::session::FixInspection>,
    alerts: &'a [lookout::core::alerts::Alert],
}

pub fn run(a: InspectArgs) -> Result<()> {
    if !(a.at.is_finite() && a.at >= 0.0) {
        bail!("--at {}: expected seconds from the recording's start, 0 or more", a.at);
    }
    let mut r = Replay::open(&a.db, a.voyage)?;
    for n in r.notes() {
        eprintln!("lookout: note: {n}");
    }
    let (first, last) = r.span();
    let span_s = last.seconds_since(first);
    if a.at > span_s {
        bail!("--at {}: the recording is {span_s:.1} s long", a.at);
    }
    if let Some(b) = a.spoke_deg {
        if !(b.is_finite() && (0.0..360.0).contains(&b)) {
            bail!("--spoke-deg {b}: expected a bearing from 0 up to 360 degrees");
        }
    }
    r.command(&Command::Inspect { on: true, track: a.track });
    r.command(&Command::TraceSpoke { bearing_deg: a.spoke_deg });
    let at = first.plus_seconds(a.at);
    r.advance_to(at).with_context(|| format!("{}: replaying to {} s", a.db.display(), a.at))?;
    let picture = r.picture();
    let Some(ins) = picture.inspection.as_ref() else {
        bail!("{}: no radar scan ended in the first {} s: nothing to inspect", a.db.display(), a.at);
    };
    let tracks: Vec<&InspectedTrack> = ins.tracks.iter().filter(|t| a.track.is_none_or(|id| t.id == id)).collect();
    if let (Some(id), true) = (a.track, tracks.is_empty()) {
        bail!("{}: no track {id} by {} s (none made, or forgotten)", a.db.display(), a.at);
    }
    let out = Inspected {
        time_s: a.at,
        scan: ins.scan,
        scan_time_s: ins.time.seconds_since(first),
        frame: ins.frame,
        tracks,
        plots: &ins.plots,
        rejected_plots: &ins.rejected_plots,
        spoke: ins.spoke.as_ref(),
        radar_fix: ins.radar_fix.as_ref(),
        alerts: &picture.alerts,
    };
    if let Some(dir) = &a.save_moment {
        let m = r.save_moment(&a.db, dir)?;
        eprintln!("saved the moment at {:.3} s into {}", m.at_s, dir.display());
    }
    use std::io::Write;
    match writeln!(std::io::stdout().lock(), "{}", serde_json::to_string_pretty(&out)?) {
        // read by `head` or a pager that has seen enough
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("writing the inspection"),
    }
}
