//! A capture or NMEA log opened from the window: imported into a voyage database on a thread of
//! its own while the display goes on with what it shows, then replayed.

use crate::core::replay::{ImportProgress, voyage_for};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// An import under way.
pub struct ImportJob {
    /// The recording being imported.
    pub recording: PathBuf,
    progress: Arc<Mutex<Option<ImportProgress>>>,
    handle: Option<JoinHandle<Result<PathBuf, String>>>,
}

impl ImportJob {
    /// Starts importing `recording` (a voyage database comes back at once, as it is).
    pub fn start(recording: &Path, ctx: egui::Context) -> Self {
        let progress = Arc::new(Mutex::new(None));
        let shared = Arc::clone(&progress);
        let path = recording.to_path_buf();
        let handle = std::thread::spawn(move || {
            let mut last_repaint = std::time::Instant::now();
            let res = voyage_for(&path, |p| {
                if let Ok(mut slot) = shared.lock() {
                    *slot = Some(p);
                }
                // the window shows the progress while the navigator does nothing
                if last_repaint.elapsed().as_millis() > 100 {
                    ctx.request_repaint();
                    last_repaint = std::time::Instant::now();
                }
            });
            ctx.request_repaint();
            res.map_err(|e| e.to_string())
        });
        ImportJob {
            recording: recording.to_path_buf(),
            progress,
            handle: Some(handle),
        }
    }

    /// How far it has got (`None` before the first datagram).
    pub fn progress(&self) -> Option<ImportProgress> {
        self.progress.lock().ok().and_then(|p| *p)
    }

    /// The voyage database once the import has ended, or why it failed; `None` while it runs.
    pub fn finished(&mut self) -> Option<Result<PathBuf, String>> {
        if !self.handle.as_ref()?.is_finished() {
            return None;
        }
        let handle = self.handle.take()?;
        Some(
            handle
                .join()
                .unwrap_or_else(|_| Err(format!("{}: the import stopped unexpectedly", self.recording.display()))),
        )
    }

    /// One line for the progress window.
    pub fn describe(&self) -> String {
        match self.progress() {
            None => "reading…".into(),
            Some(ImportProgress::Reading { datagrams }) => format!("reading: {datagrams} datagrams"),
            Some(ImportProgress::Writing { done, total }) => format!("writing the voyage: {done} of {total} events"),
        }
    }

    /// The fraction done while writing (reading has no known end).
    pub fn fraction(&self) -> Option<f32> {
        match self.progress()? {
            ImportProgress::Writing { done, total } if total > 0 => Some(done as f32 / total as f32),
            _ => None,
        }
    }
}
