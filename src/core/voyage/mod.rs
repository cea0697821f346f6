//! The voyage database: one SQLite file holding one or many voyages.
//!
//! Tables (schema version 3, `schema.sql`):
//! - `voyages` — one row per voyage: name, kind (`sim`, `import`, `live`), scenario, start/end,
//!   whether it is a reference voyage for the library of earlier voyages;
//! - `nav_samples` — the navigation data kinds of seed 000 Table 4 as the engine saw them:
//!   time, lat, lon, COG, SOG, heading, roll/pitch/yaw and acceleration (NULL where no sensor
//!   gives them), with the position source and fix quality;
//! - `nmea_raw` — every NMEA line as received, with its receive time;
//! - `radar_spokes` — radar spokes as received, in batches of up to [`SPOKES_PER_BATCH`]
//!   (an eighth of a revolution, or half a second), deflate-compressed; samples that are all
//!   4-bit values (Navico, the simulator) are stored
//!   packed two per byte, others at 8 bits, so decoding gives back exactly what was recorded;
//! - `injected_faults` — GNSS faults the instructor injected during a drill (for the debrief);
//! - `commands` — the navigator's commands (acquire, acknowledge, radar fix …) with their time,
//!   as JSON, so a replay does what the navigator did;
//! - `truth_own_ship`, `truth_targets` — ground truth of simulated voyages;
//! - `monitor_steps` — each route-monitor step (seed 000 Ph1 A–D): position, cross-track
//!   distance, each step's result, status and message;
//! - `alert_events` — every change of every alert (bridge alert management), with position;
//! - `radar_frames` — geo-referenced radar frames (seed 000 Ph2-B): north-up, binarised and
//!   bit-packed, with own ship's trusted position (the centre), COG, metres per pixel and time.
//!
//! The file is in WAL mode and the recorder commits once per second of voyage time, so a crash
//! loses at most the last second and another process can read a voyage while it is written.
//! Times are microseconds since the Unix epoch (`time_us`).

//!
//! - [`VoyageDb`] opens or creates a file (this module);
//! - reading voyages, events, tracks, frames, steps and alerts: `read.rs`;
//! - [`Recorder`] writes one voyage: `recorder.rs`;
//! - the radar spoke batches' codec: [`spokes`].
//!
//! The store knows the types it keeps (events, alerts, monitor steps, frames, the truth of a
//! simulated voyage) but neither the engine nor the simulator.

mod read;
mod recorder;
pub mod spokes;
mod timeline;

pub use read::{AlertRow, MonitorRow, inflate_frame_image};
pub use recorder::Recorder;
pub use spokes::{BATCH_SPAN_S, SPOKES_PER_BATCH, decode_spoke_batch, encode_spoke_batch};
pub use timeline::{MarkKind, TimelineMark};

use crate::core::sensors::UtcTime;
use rusqlite::{Connection, OpenFlags, params};
use std::path::{Path, PathBuf};
use thiserror::Error;

const SCHEMA: &str = include_str!("schema.sql");

#[derive(Debug, Error)]
pub enum VoyageError {
    #[error("{file}: {source}")]
    Sqlite { file: PathBuf, source: rusqlite::Error },
    #[error("{file}: the voyage database is damaged ({why}); it is left as it is (a recording's -wal file, if there is one, holds its last second)")]
    Damaged { file: PathBuf, why: String },
    #[error("{file}: not a Lookout voyage database ({why})")]
    NotAVoyageDb { file: PathBuf, why: String },
    #[error("{file}: no voyage {voyage} ({held})")]
    NoSuchVoyage { file: PathBuf, voyage: i64, held: String },
    #[error("{file}: no such file")]
    NoFile { file: PathBuf },
    #[error("{file}: the voyage database holds no voyage yet")]
    NoVoyage { file: PathBuf },
    #[error("{file}: cannot open or create it (does its folder exist, and may it be written?)")]
    CannotOpen { file: PathBuf },
}

/// SQLite's file header: a file that does not start so is no database at all.
pub const SQLITE_HEADER: &[u8; 16] = b"SQLite format 3\0";

/// Whether `path` is there and empty or SQLite, and an error when it is there but no SQLite file: said plainly
/// before SQLite says "file is not a database" as if it were a damaged one (and so that a
/// capture or a log given as the database is not written over).
fn sqlite_or_new(path: &Path) -> Result<FileState, VoyageError> {
    let mut head = [0u8; 16];
    match std::fs::File::open(path).and_then(|mut f| std::io::Read::read(&mut f, &mut head)) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(FileState::Missing),
        // a new database SQLite has not written yet (a recording just started) is empty
        Ok(0) => Ok(FileState::Empty),
        Ok(n) if n < 16 || head != *SQLITE_HEADER => Err(VoyageError::NotAVoyageDb {
            file: path.to_path_buf(),
            why: "not an SQLite file: a capture or an NMEA log is read by `lookout import` or `lookout gui --replay`".into(),
        }),
        // an unreadable file is SQLite's to name
        _ => Ok(FileState::Sqlite),
    }
}

/// What [`sqlite_or_new`] found at a database's path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FileState {
    Missing,
    Empty,
    Sqlite,
}

/// A database error, told apart when it means the file itself is damaged.
pub(crate) fn sqlite_error(file: &Path, source: rusqlite::Error) -> VoyageError {
    match source.sqlite_error_code() {
        Some(rusqlite::ErrorCode::DatabaseCorrupt) | Some(rusqlite::ErrorCode::NotADatabase) => VoyageError::Damaged {
            file: file.to_path_buf(),
            why: source.to_string(),
        },
        Some(rusqlite::ErrorCode::CannotOpen) => VoyageError::CannotOpen { file: file.to_path_buf() },
        _ => VoyageError::Sqlite {
            file: file.to_path_buf(),
            source,
        },
    }
}

/// An open voyage database.
pub struct VoyageDb {
    conn: Connection,
    file: PathBuf,
}

/// A voyage row.
#[derive(Debug, Clone, PartialEq)]
pub struct VoyageInfo {
    pub id: i64,
    pub name: String,
    pub kind: String,
    pub started: UtcTime,
    pub ended: Option<UtcTime>,
}

impl VoyageDb {
    /// A SQLite error as this file's (a damaged file said as such).
    pub(crate) fn err(&self) -> impl Fn(rusqlite::Error) -> VoyageError + '_ {
        |source| sqlite_error(&self.file, source)
    }

    /// Creates (or opens for writing) a database, in WAL mode, with the schema.
    pub fn create(path: &Path) -> Result<Self, VoyageError> {
        let file = path.to_path_buf();
        sqlite_or_new(path)?;
        let conn = Connection::open(path).map_err(|source| sqlite_error(&file, source))?;
        let db = VoyageDb { conn, file };
        db.conn.pragma_update(None, "journal_mode", "WAL").map_err(db.err())?;
        db.conn.pragma_update(None, "synchronous", "NORMAL").map_err(db.err())?;
        db.conn.execute_batch(SCHEMA).map_err(db.err())?;
        db.conn
            .execute("INSERT OR REPLACE INTO meta(key, value) VALUES ('schema_version', '3')", [])
            .map_err(db.err())?;
        Ok(db)
    }

    /// Opens an existing database read-only, checking that it is one of ours.
    pub fn open_read_only(path: &Path) -> Result<Self, VoyageError> {
        let file = path.to_path_buf();
        match sqlite_or_new(path)? {
            FileState::Missing => return Err(VoyageError::NoFile { file }),
            FileState::Empty => {
                return Err(VoyageError::NotAVoyageDb {
                    file,
                    why: "the file is empty".into(),
                });
            }
            FileState::Sqlite => {}
        }
        let conn = Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_ONLY).map_err(|source| sqlite_error(&file, source))?;
        let db = VoyageDb { conn, file };
        let v: Result<String, _> = db.conn.query_row("SELECT value FROM meta WHERE key = 'schema_version'", [], |r| r.get(0));
        match v {
            Ok(_) => Ok(db),
            Err(e) => match sqlite_error(&db.file, e) {
                damaged @ VoyageError::Damaged { .. } => Err(damaged),
                other => Err(VoyageError::NotAVoyageDb {
                    file: db.file.clone(),
                    why: match other {
                        VoyageError::Sqlite { source, .. } => source.to_string(),
                        o => o.to_string(),
                    },
                }),
            },
        }
    }

    /// The connection, for the fleet library's exchange of whole voyages (`lookout::fleet`).
    pub(crate) fn connection(&self) -> &Connection {
        &self.conn
    }

    /// … and for writing a pulled library in one transaction.
    pub(crate) fn connection_mut(&mut self) -> &mut Connection {
        &mut self.conn
    }

    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Whether the file has this table (files from older versions lack the newer ones).
    pub fn has_table(&self, name: &str) -> Result<bool, VoyageError> {
        let n: i64 = self
            .conn
            .query_row("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?1", [name], |r| r.get(0))
            .map_err(self.err())?;
        Ok(n > 0)
    }

    /// Folds the write-ahead log into the file and leaves one self-contained file (for a
    /// finished library that is copied or moved).
    pub fn checkpoint(&mut self) -> Result<(), VoyageError> {
        self.conn.pragma_update(None, "journal_mode", "DELETE").map_err(self.err())
    }

    /// Starts a voyage and returns a recorder for it.
    pub fn start_voyage(&mut self, name: &str, kind: &str, scenario: Option<&str>, started: UtcTime) -> Result<Recorder<&mut VoyageDb>, VoyageError> {
        let (voyage_id, started) = self.insert_voyage(name, kind, scenario, started)?;
        Ok(Recorder::new(self, voyage_id, started))
    }

    /// [`Self::start_voyage`], the recorder owning the database (for a session's sink); the
    /// database comes back from [`Recorder::finish`].
    pub fn into_recorder(mut self, name: &str, kind: &str, scenario: Option<&str>, started: UtcTime) -> Result<Recorder<VoyageDb>, VoyageError> {
        let (voyage_id, started) = self.insert_voyage(name, kind, scenario, started)?;
        Ok(Recorder::new(self, voyage_id, started))
    }

    fn insert_voyage(&mut self, name: &str, kind: &str, scenario: Option<&str>, started: UtcTime) -> Result<(i64, UtcTime), VoyageError> {
        self.conn
            .execute(
                "INSERT INTO voyages(name, kind, scenario, started_us) VALUES (?1, ?2, ?3, ?4)",
                params![name, kind, scenario, started.0],
            )
            .map_err(self.err())?;
        let voyage_id = self.conn.last_insert_rowid();
        self.conn.execute_batch("BEGIN").map_err(self.err())?;
        Ok((voyage_id, started))
    }
}
