//! `lookout replay`: the whole engine over a recorded voyage, and its Step D report.

use anyhow::{Context, Result};
use lookout::core::replay::Replay;
use lookout::core::session::{NavSampling, RecorderSink, TracksCsvSink};
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// Voyage database.
    pub db: PathBuf,
    /// Voyage id (default: the last voyage in the file).
    #[arg(long)]
    pub voyage: Option<i64>,
    /// Markdown report to write.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Every scan's tracks as CSV, the columns of `lookout track --out` (time_s from the start).
    #[arg(long)]
    pub tracks: Option<PathBuf>,
}

pub fn run(a: ReplayArgs) -> Result<()> {
    replay(&a.db, a.voyage, a.report.as_deref(), a.tracks.as_deref())
}

fn replay(db: &Path, voyage: Option<i64>, report: Option<&Path>, tracks: Option<&Path>) -> Result<()> {
    let mut r = Replay::open(db, voyage)?;
    if let Some(p) = tracks {
        let file = std::fs::File::create(p).with_context(|| format!("{}: cannot create", p.display()))?;
        r.add_sink(Box::new(TracksCsvSink::new(std::io::BufWriter::new(file), r.span().0)?));
    }
    for n in r.notes() {
        eprintln!("lookout: note: {n}");
    }
    let (first, last) = r.span();
    let info = r.info().clone();
    // The run's monitor steps and alert changes go into a scratch database for the report.
    let scratch = ScratchFile::new();
    let rec = VoyageDb::create(&scratch.0)?.into_recorder(&info.name, &format!("replay of {}", info.kind), None, first)?;
    let id = rec.voyage_id;
    r.add_sink(Box::new(RecorderSink::new(rec, NavSampling::EverySecond).without_input()));
    let (mut firm_tracks, mut shown_firm) = (std::collections::BTreeSet::new(), std::collections::BTreeSet::new());
    let mut approaches = lookout::core::ais::Approaches::default();
    let total_s = last.seconds_since(first).max(1e-6);
    let mut t = first;
    let mut last_pct = u64::MAX;
    while t <= last {
        t = t.plus_seconds(1.0);
        r.advance_to(t)?;
        // every firm track the tracker holds (the tracks file's), and those of them shown (in
        // the acquisition zone, or acquired by hand)
        let firm = |s| s == lookout::core::ata::TrackStatus::Firm;
        firm_tracks.extend(r.engine().tracker().tracks().iter().filter(|tr| firm(tr.status)).map(|tr| tr.id));
        let pic = r.picture();
        shown_firm.extend(pic.targets.targets.iter().filter(|tg| firm(tg.track.status)).map(|tg| tg.track.id));
        approaches.observe(t, &pic.ais);
        let pct = (t.seconds_since(first) / total_s * 100.0).min(100.0) as u64;
        if pct / 5 != last_pct / 5 {
            super::progress(format_args!("replaying {}: {pct:3}%", info.name));
            last_pct = pct;
        }
    }
    super::progress_end();
    r.finish().context("collecting the replay's monitor steps")?;
    let pic = r.picture();
    let summary = format!(
        "replayed voyage {} ({}), {:.1} min: {} NMEA lines ({} not understood), {} radar spokes, {} scans, {} targets tracked firm ({} of them shown), {} alert changes",
        info.id,
        info.kind,
        total_s / 60.0,
        pic.input.nmea_lines,
        pic.input.nmea_errors,
        pic.input.spokes,
        pic.targets.scans,
        firm_tracks.len(),
        shown_firm.len(),
        r.engine().alert_next_seq()
    );
    println!("{summary}");
    if let Some(out) = report {
        let (md, _) = lookout::core::report::voyage_report(&VoyageDb::open_read_only(&scratch.0)?, id)?;
        let ais = approaches.markdown(pic.ais.len(), &pic.ais_stats);
        let text = format!(
            "<!-- lookout replay {} -->\n\nReplay of `{}`: {summary}.\n\n{md}{ais}",
            db.display(),
            db.display()
        );
        std::fs::write(out, text).with_context(|| format!("{}: cannot write", out.display()))?;
        eprintln!("report -> {}", out.display());
    }
    Ok(())
}

/// A voyage database in the temporary directory, removed when dropped.
struct ScratchFile(PathBuf);

impl ScratchFile {
    fn new() -> Self {
        ScratchFile(std::env::temp_dir().join(format!("lookout-replay-{}.db", std::process::id())))
    }
}

impl Drop for ScratchFile {
    fn drop(&mut self) {
        for ext in ["", "-wal", "-shm"] {
            let _ = std::fs::remove_file(format!("{}{ext}", self.0.display()));
        }
    }
}
