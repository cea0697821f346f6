//! The first run's library of earlier voyages, built on a thread of its own so the window opens
//! at once: [`open_drill_at_once`] gives the drill without it and a [`LibraryJob`] whose
//! progress the display shows; the display attaches the library when it is ready. Until then the
//! route monitor's history area and the radar fix say they have no library, as they do for a
//! voyage without one.

use super::{Drill, DrillSetup, open_drill};
use crate::core::fix::RadarLibrary;
use crate::core::library::{LibrarySpread, cache_dir, default_library, library_path};
use crate::core::monitor::HistoryLibrary;
use crate::core::sim::Scenario;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError, channel};

/// What the thread sends.
enum Message {
    Progress(usize, usize),
    Done(Result<(PathBuf, HistoryLibrary, RadarLibrary), String>),
}

/// A library being built.
pub struct LibraryJob {
    rx: Receiver<Message>,
    /// Reference voyages simulated so far, of how many.
    pub done: usize,
    pub total: usize,
}

/// The library, ready.
pub struct BuiltLibrary {
    pub path: PathBuf,
    pub history: HistoryLibrary,
    pub radar: RadarLibrary,
}

/// What builds a library on the job's thread: it reports `(done, total)` as it goes.
pub type LibraryBuild = Box<dyn FnOnce(&mut dyn FnMut(usize, usize)) -> anyhow::Result<(PathBuf, HistoryLibrary, RadarLibrary)> + Send>;

impl LibraryJob {
    /// The demo's library of `sc`, built into the cache.
    fn start(sc: Scenario) -> LibraryJob {
        LibraryJob::spawn(Box::new(move |progress| {
            default_library(&sc, &LibrarySpread::default(), &cache_dir(), progress)
        }))
    }

    /// Runs `build` on a thread of its own.
    pub fn spawn(build: LibraryBuild) -> LibraryJob {
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let progress = tx.clone();
            let result = build(&mut |d, t| {
                let _ = progress.send(Message::Progress(d, t));
            })
            .map_err(|e| format!("{e:#}"));
            let _ = tx.send(Message::Done(result));
        });
        LibraryJob { rx, done: 0, total: 0 }
    }

    /// The library once it is ready (or why it could not be built); `None` while building.
    pub fn poll(&mut self) -> Option<Result<BuiltLibrary, String>> {
        loop {
            match self.rx.try_recv() {
                Ok(Message::Progress(d, t)) => (self.done, self.total) = (d, t),
                Ok(Message::Done(r)) => return Some(r.map(|(path, history, radar)| BuiltLibrary { path, history, radar })),
                Err(TryRecvError::Empty) => return None,
                Err(TryRecvError::Disconnected) => return Some(Err("the library's builder stopped".into())),
            }
        }
    }
}

impl Drill {
    /// Takes a library of earlier voyages built after the drill started.
    pub fn attach_library(&mut self, library: BuiltLibrary) {
        if let Some(m) = self.engine_mut().monitor_mut() {
            *m = m.clone().with_history(library.history);
        }
        if !library.radar.frames.is_empty() {
            self.engine_mut().set_radar_library(Arc::new(library.radar));
        }
    }
}

/// The drill at once. When the demo's library has yet to be built (the first run) it is built
/// behind the drill and returned as a job; a library named in the setup, or already built, is
/// opened now. A drill that starts later than its beginning or is recorded is opened with its
/// library (built first, `progress`), so that what it does from its first second is what it
/// would do on any later run, and what a replay of its recording does.
pub fn open_drill_at_once(setup: &DrillSetup, progress: impl FnMut(usize, usize), notice: impl FnMut(String)) -> anyhow::Result<(Drill, Option<LibraryJob>)> {
    let sc = Scenario::load(&setup.scenario)?;
    let built = library_path(&sc, &LibrarySpread::default(), &cache_dir()).exists();
    if setup.history.is_some() || setup.fleet.is_some() || built || setup.start_min > 0.0 || setup.record.is_some() {
        return Ok((open_drill(setup, progress, notice)?, None));
    }
    let job = LibraryJob::start(sc.clone());
    Ok((Drill::new(sc), Some(job)))
}
