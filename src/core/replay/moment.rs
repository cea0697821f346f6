//! "Save this moment as a test" (issue 17): the recording up to now, written as a small voyage
//! database of its own by replaying it again with a recorder on, and the Picture at this moment
//! beside it. A bug found in a replay becomes a regression test in `tests/regressions/` with one
//! line: `moment!(name)` replays the saved voyage to the same moment and asks for the same
//! picture (`tests/regressions.rs`).
//!
//! The directory holds `voyage.db`, `picture.json` (the Picture, as `lookout` serialises it) and
//! `moment.toml` (the moment, seconds from the start, and where it came from).

use super::Replay;
use crate::core::session::{NavSampling, RecorderSink};
use crate::core::voyage::VoyageDb;
use anyhow::{Context, Result, bail};
use std::path::Path;

/// The moment's description, `moment.toml`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Moment {
    /// Seconds from the recording's first input.
    pub at_s: f64,
    /// The recording it was cut from, and its voyage.
    pub from: String,
    pub voyage: i64,
}

impl Replay {
    /// The voyage database being replayed.
    pub fn file(&self) -> &Path {
        self.source.db.file()
    }

    /// Where the inspector's button saves this moment: in `root` (`tests/regressions/` under the
    /// working directory, by default), named after the voyage and the time.
    pub fn moment_dir_in(&self, root: &Path) -> std::path::PathBuf {
        let mapped: String = self
            .info()
            .name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { ' ' })
            .collect();
        // a Rust identifier, as `moment!(name)` needs
        let name = mapped.split_whitespace().collect::<Vec<_>>().join("_");
        let at_s = self.time().seconds_since(self.span().0).max(0.0);
        let name = if name.starts_with(|c: char| c.is_ascii_alphabetic()) {
            name
        } else {
            format!("voyage_{name}")
        };
        root.join(format!("{name}_{at_s:.0}s"))
    }

    /// Writes the recording up to this replay's time, and the picture now, into `dir` (made if
    /// it is not there; one that already holds a moment is refused, not overwritten).
    pub fn save_moment(&self, source: &Path, dir: &Path) -> Result<Moment> {
        if dir.join("moment.toml").exists() {
            bail!("{}: already holds a saved moment (choose another name)", dir.display());
        }
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        let (first, _) = self.span();
        let now = self.time();
        let info = self.info().clone();
        let mut again = Replay::open(source, Some(info.id))?;
        // a scenario inside this directory tree is kept relative, so the test runs on any clone
        let scenario = self.source.scenario.as_ref().map(|p| {
            let cwd = std::env::current_dir().unwrap_or_default();
            p.strip_prefix(&cwd).unwrap_or(p).display().to_string()
        });
        let db_path = dir.join("voyage.db");
        let mut rec = VoyageDb::create(&db_path)?.into_recorder(&info.name, &info.kind, scenario.as_deref(), first)?;
        rec.record_spokes(true);
        again.add_sink(Box::new(RecorderSink::new(rec, NavSampling::EverySecond)));
        again.advance_to(now)?;
        again.finish()?;
        // the inspector's reasons are the developer's view, not what the moment is about
        let mut picture = self.picture();
        picture.inspection = None;
        let json = serde_json::to_string_pretty(&picture)?;
        std::fs::write(dir.join("picture.json"), json).with_context(|| format!("{}: cannot write picture.json", dir.display()))?;
        let moment = Moment {
            at_s: now.seconds_since(first),
            from: source.display().to_string(),
            voyage: info.id,
        };
        std::fs::write(dir.join("moment.toml"), toml::to_string(&moment)?).with_context(|| format!("{}: cannot write moment.toml", dir.display()))?;
        Ok(moment)
    }
}

/// Replays the moment saved in `dir` and returns its picture now and the one saved, both as JSON
/// values (what a regression test compares).
pub fn replay_moment(dir: &Path) -> Result<(serde_json::Value, serde_json::Value)> {
    let text = std::fs::read_to_string(dir.join("moment.toml")).with_context(|| format!("{}: no moment.toml", dir.display()))?;
    let moment: Moment = toml::from_str(&text).with_context(|| format!("{}/moment.toml", dir.display()))?;
    let mut r = Replay::open(&dir.join("voyage.db"), None)?;
    let at = r.span().0.plus_seconds(moment.at_s);
    r.advance_to(at)?;
    // through text, as the saved one was (a float read back is within an ulp of the written)
    let mut picture = r.picture();
    picture.inspection = None;
    let now: serde_json::Value = serde_json::from_str(&serde_json::to_string(&picture)?)?;
    let saved_text = std::fs::read_to_string(dir.join("picture.json")).with_context(|| format!("{}: no picture.json", dir.display()))?;
    let saved: serde_json::Value = serde_json::from_str(&saved_text).with_context(|| format!("{}/picture.json", dir.display()))?;
    Ok((now, saved))
}
