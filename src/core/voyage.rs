//! The voyage database: one SQLite file holding one or many voyages.
//!
//! Tables (schema version 3):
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

use crate::core::alerts::AlertEvent;
use crate::core::engine::Picture;
use crate::core::fix::FrameMeta;
use crate::core::fix::image::BinaryImage;
use crate::core::geo::LatLon;
use crate::core::monitor::{Language, StepResult};
use crate::core::sensors::{Command, SensorEvent, Spoke, UtcTime};
use crate::core::sim::TruthSample;
use rusqlite::{Connection, OpenFlags, params};
use std::path::{Path, PathBuf};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum VoyageError {
    #[error("{file}: {source}")]
    Sqlite { file: PathBuf, source: rusqlite::Error },
    #[error(
        "{file}: the voyage database is damaged ({why}); it was opened read-only and left as it is (a recording's -wal file, if there is one, holds its last second)"
    )]
    Damaged { file: PathBuf, why: String },
    #[error("{file}: not a Lookout voyage database ({why})")]
    NotAVoyageDb { file: PathBuf, why: String },
}

/// A database error, told apart when it means the file itself is damaged.
fn sqlite_error(file: &Path, source: rusqlite::Error) -> VoyageError {
    match source.sqlite_error_code() {
        Some(rusqlite::ErrorCode::DatabaseCorrupt) | Some(rusqlite::ErrorCode::NotADatabase) => VoyageError::Damaged {
            file: file.to_path_buf(),
            why: source.to_string(),
        },
        _ => VoyageError::Sqlite {
            file: file.to_path_buf(),
            source,
        },
    }
}

const SCHEMA: &str = r#"
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS voyages (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL,
    kind TEXT NOT NULL,
    scenario TEXT,
    started_us INTEGER NOT NULL,
    ended_us INTEGER,
    is_reference INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE IF NOT EXISTS nav_samples (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL, lon REAL, cog_deg REAL, sog_kn REAL, heading_deg REAL,
    roll_deg REAL, pitch_deg REAL, yaw_rate_deg_s REAL,
    acc_x_ms2 REAL, acc_y_ms2 REAL, acc_z_ms2 REAL,
    source TEXT NOT NULL, quality TEXT
);
CREATE INDEX IF NOT EXISTS nav_samples_time ON nav_samples(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS nmea_raw (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    line TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS nmea_raw_time ON nmea_raw(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS truth_own_ship (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, heading_deg REAL NOT NULL, cog_deg REAL NOT NULL,
    sog_kn REAL NOT NULL, speed_through_water_kn REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS truth_targets (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    target_id INTEGER NOT NULL, name TEXT NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, course_deg REAL NOT NULL, speed_kn REAL NOT NULL,
    length_m REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS monitor_steps (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, cog_deg REAL NOT NULL, sog_kn REAL NOT NULL,
    xtd_m REAL, in_safe_width INTEGER NOT NULL, eta_ok INTEGER, schedule_offset_s REAL,
    in_history_area INTEGER, lookahead_ok INTEGER NOT NULL, leaves_in_s REAL, horizon_s REAL NOT NULL,
    status TEXT NOT NULL, message TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS monitor_steps_time ON monitor_steps(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS alert_events (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    seq INTEGER NOT NULL,
    time_us INTEGER NOT NULL,
    key TEXT NOT NULL, priority TEXT NOT NULL, state TEXT NOT NULL, what TEXT NOT NULL, text TEXT NOT NULL,
    lat REAL, lon REAL
);
CREATE TABLE IF NOT EXISTS radar_frames (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, cog_deg REAL NOT NULL, metres_per_px REAL NOT NULL,
    width INTEGER NOT NULL, height INTEGER NOT NULL,
    bits_deflate BLOB NOT NULL
);
CREATE INDEX IF NOT EXISTS radar_frames_pos ON radar_frames(lat, lon);
CREATE TABLE IF NOT EXISTS radar_spokes (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    spokes INTEGER NOT NULL,
    batch_deflate BLOB NOT NULL
);
CREATE INDEX IF NOT EXISTS radar_spokes_time ON radar_spokes(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS injected_faults (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    fault_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS commands (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    command_json TEXT NOT NULL
);
"#;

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
    fn err(&self) -> impl Fn(rusqlite::Error) -> VoyageError + '_ {
        |source| sqlite_error(&self.file, source)
    }

    /// Creates (or opens for writing) a database, in WAL mode, with the schema.
    pub fn create(path: &Path) -> Result<Self, VoyageError> {
        let file = path.to_path_buf();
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

    pub fn voyages(&self) -> Result<Vec<VoyageInfo>, VoyageError> {
        let mut st = self
            .conn
            .prepare("SELECT id, name, kind, started_us, ended_us FROM voyages ORDER BY id")
            .map_err(self.err())?;
        let rows = st
            .query_map([], |r| {
                Ok(VoyageInfo {
                    id: r.get(0)?,
                    name: r.get(1)?,
                    kind: r.get(2)?,
                    started: UtcTime(r.get(3)?),
                    ended: r.get::<_, Option<i64>>(4)?.map(UtcTime),
                })
            })
            .map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    /// Number of rows of `table` for a voyage (for reports and tests).
    pub fn count(&self, table: &str, voyage_id: i64) -> Result<i64, VoyageError> {
        let allowed = [
            "nav_samples",
            "nmea_raw",
            "truth_own_ship",
            "truth_targets",
            "monitor_steps",
            "alert_events",
            "radar_frames",
        ];
        if !allowed.contains(&table) {
            return Err(VoyageError::NotAVoyageDb {
                file: self.file.clone(),
                why: format!("no table {table}"),
            });
        }
        self.conn
            .query_row(&format!("SELECT COUNT(*) FROM {table} WHERE voyage_id = ?1"), [voyage_id], |r| r.get(0))
            .map_err(self.err())
    }

    /// Raw NMEA lines of a voyage, in order.
    pub fn nmea_lines(&self, voyage_id: i64) -> Result<Vec<(UtcTime, String)>, VoyageError> {
        let mut st = self
            .conn
            .prepare("SELECT time_us, line FROM nmea_raw WHERE voyage_id = ?1 ORDER BY rowid")
            .map_err(self.err())?;
        let rows = st.query_map([voyage_id], |r| Ok((UtcTime(r.get(0)?), r.get(1)?))).map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The navigator's recorded commands, in order.
    pub fn commands(&self, voyage_id: i64) -> Result<Vec<(UtcTime, Command)>, VoyageError> {
        if !self.has_table("commands")? {
            return Ok(Vec::new());
        }
        let mut st = self
            .conn
            .prepare("SELECT rowid, time_us, command_json FROM commands WHERE voyage_id = ?1 ORDER BY time_us, rowid")
            .map_err(self.err())?;
        let rows = st
            .query_map([voyage_id], |r| Ok((r.get::<_, i64>(0)?, r.get::<_, i64>(1)?, r.get::<_, String>(2)?)))
            .map_err(self.err())?;
        let mut out = Vec::new();
        for r in rows {
            let (rowid, t, json) = r.map_err(self.err())?;
            let c: Command = serde_json::from_str(&json).map_err(|e| VoyageError::NotAVoyageDb {
                file: self.file.clone(),
                why: format!("commands row {rowid}: '{json}' is not a command: {e}"),
            })?;
            out.push((UtcTime(t), c));
        }
        Ok(out)
    }

    /// Whether the file has this table (files from older versions lack the newer ones).
    pub fn has_table(&self, name: &str) -> Result<bool, VoyageError> {
        let n: i64 = self
            .conn
            .query_row("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?1", [name], |r| r.get(0))
            .map_err(self.err())?;
        Ok(n > 0)
    }

    /// GNSS faults the instructor injected, with the scenario's fault description (JSON).
    pub fn injected_faults(&self, voyage_id: i64) -> Result<Vec<(UtcTime, crate::core::truth::GnssFault)>, VoyageError> {
        if !self.has_table("injected_faults")? {
            return Ok(Vec::new());
        }
        let mut st = self
            .conn
            .prepare("SELECT time_us, fault_json FROM injected_faults WHERE voyage_id = ?1 ORDER BY time_us")
            .map_err(self.err())?;
        let rows = st
            .query_map([voyage_id], |r| Ok((r.get::<_, i64>(0)?, r.get::<_, String>(1)?)))
            .map_err(self.err())?;
        let mut out = Vec::new();
        for r in rows {
            let (t, json) = r.map_err(self.err())?;
            let f = serde_json::from_str(&json).map_err(|e| VoyageError::NotAVoyageDb {
                file: self.file.clone(),
                why: format!("injected fault '{json}': {e}"),
            })?;
            out.push((UtcTime(t), f));
        }
        Ok(out)
    }

    /// `voyage` when given, else the last voyage in the file.
    pub fn voyage_or_last(&self, voyage: Option<i64>) -> Result<i64, VoyageError> {
        match voyage {
            Some(id) => Ok(id),
            None => self.voyages()?.last().map(|v| v.id).ok_or_else(|| VoyageError::NotAVoyageDb {
                file: self.file.clone(),
                why: "it holds no voyage".into(),
            }),
        }
    }

    /// The voyage row of `voyage_id`.
    pub fn voyage(&self, voyage_id: i64) -> Result<VoyageInfo, VoyageError> {
        self.voyages()?
            .into_iter()
            .find(|v| v.id == voyage_id)
            .ok_or_else(|| VoyageError::NotAVoyageDb {
                file: self.file.clone(),
                why: format!("no voyage {voyage_id}"),
            })
    }

    /// The scenario a simulated voyage was run from, as recorded.
    pub fn scenario_of(&self, voyage_id: i64) -> Result<Option<String>, VoyageError> {
        self.conn
            .query_row("SELECT scenario FROM voyages WHERE id = ?1", [voyage_id], |r| r.get(0))
            .map_err(self.err())
    }

    /// The first and last input event times of a voyage.
    pub fn input_span(&self, voyage_id: i64) -> Result<Option<(UtcTime, UtcTime)>, VoyageError> {
        if !self.has_table("radar_spokes")? {
            let (a, b): (Option<i64>, Option<i64>) = self
                .conn
                .query_row("SELECT MIN(time_us), MAX(time_us) FROM nmea_raw WHERE voyage_id = ?1", [voyage_id], |r| {
                    Ok((r.get(0)?, r.get(1)?))
                })
                .map_err(self.err())?;
            return Ok(a.zip(b).map(|(a, b)| (UtcTime(a), UtcTime(b))));
        }
        let q = "SELECT (SELECT MIN(time_us) FROM nmea_raw WHERE voyage_id = ?1), (SELECT MAX(time_us) FROM nmea_raw WHERE voyage_id = ?1),
                        (SELECT MIN(time_us) FROM radar_spokes WHERE voyage_id = ?1), (SELECT MAX(time_us) FROM radar_spokes WHERE voyage_id = ?1)";
        let (nmea_first, nmea_last, batch_first, batch_last): (Option<i64>, Option<i64>, Option<i64>, Option<i64>) = self
            .conn
            .query_row(q, [voyage_id], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
            .map_err(self.err())?;
        // The last batch's own last spoke ends the radar's part.
        let spoke_last = match batch_last {
            Some(t) => self.events_between(voyage_id, UtcTime(t), UtcTime(i64::MAX))?.last().map(|e| e.time().0),
            None => None,
        };
        let first = [nmea_first, batch_first].into_iter().flatten().min();
        let last = [nmea_last, spoke_last].into_iter().flatten().max();
        Ok(first.zip(last).map(|(a, b)| (UtcTime(a), UtcTime(b))))
    }

    /// The recorded input events with `from <= time < to`, in time order (at equal times NMEA
    /// lines before spokes, each table in recording order), as the engine received them.
    pub fn events_between(&self, voyage_id: i64, from: UtcTime, to: UtcTime) -> Result<Vec<SensorEvent>, VoyageError> {
        let mut out: Vec<SensorEvent> = Vec::new();
        {
            let mut st = self
                .conn
                .prepare_cached("SELECT time_us, line FROM nmea_raw WHERE voyage_id = ?1 AND time_us >= ?2 AND time_us < ?3 ORDER BY time_us, rowid")
                .map_err(self.err())?;
            let rows = st
                .query_map(params![voyage_id, from.0, to.0], |r| {
                    Ok(SensorEvent::Nmea {
                        time: UtcTime(r.get(0)?),
                        line: r.get(1)?,
                    })
                })
                .map_err(self.err())?;
            for r in rows {
                out.push(r.map_err(self.err())?);
            }
        }
        let lines = out.len();
        if self.has_table("radar_spokes")? {
            // A batch spans well under BATCH_SPAN_S, so one starting that much earlier may reach in.
            let mut st = self
                .conn
                .prepare_cached(
                    "SELECT rowid, time_us, batch_deflate FROM radar_spokes WHERE voyage_id = ?1 AND time_us >= ?2 AND time_us < ?3 ORDER BY time_us, rowid",
                )
                .map_err(self.err())?;
            let from_batch = from.0.saturating_sub((BATCH_SPAN_S * 2e6) as i64);
            let mut rows = st.query(params![voyage_id, from_batch, to.0]).map_err(self.err())?;
            while let Some(r) = rows.next().map_err(self.err())? {
                let rowid: i64 = r.get(0).map_err(self.err())?;
                let t: i64 = r.get(1).map_err(self.err())?;
                let blob: Vec<u8> = r.get(2).map_err(self.err())?;
                let spokes = decode_spoke_batch(UtcTime(t), &blob).map_err(|why| VoyageError::NotAVoyageDb {
                    file: self.file.clone(),
                    why: format!("radar_spokes row {rowid}: {why}"),
                })?;
                out.extend(spokes.into_iter().filter(|s| s.time >= from && s.time < to).map(SensorEvent::Radar));
            }
        }
        // Both runs are sorted; a stable sort keeps lines before spokes at equal times.
        let spokes_sorted = out[lines..].windows(2).all(|w| w[0].time() <= w[1].time());
        if !spokes_sorted {
            out[lines..].sort_by_key(|e| e.time());
        }
        out.sort_by_key(|e| e.time());
        Ok(out)
    }

    /// Folds the write-ahead log into the file and leaves one self-contained file (for a
    /// finished library that is copied or moved).
    pub fn checkpoint(&mut self) -> Result<(), VoyageError> {
        self.conn.pragma_update(None, "journal_mode", "DELETE").map_err(self.err())
    }

    /// Marks a voyage as a reference voyage (part of the library of earlier voyages).
    pub fn set_reference(&mut self, voyage_id: i64, reference: bool) -> Result<(), VoyageError> {
        self.conn
            .execute("UPDATE voyages SET is_reference = ?1 WHERE id = ?2", params![reference as i64, voyage_id])
            .map_err(self.err())?;
        Ok(())
    }

    /// The GNSS positions of every reference voyage: name, then (time, position) in time order.
    pub fn reference_tracks(&self) -> Result<Vec<(String, Vec<(UtcTime, LatLon)>)>, VoyageError> {
        let mut st = self
            .conn
            .prepare("SELECT id, name FROM voyages WHERE is_reference = 1 ORDER BY id")
            .map_err(self.err())?;
        let voyages: Vec<(i64, String)> = st
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
            .map_err(self.err())?
            .collect::<Result<_, _>>()
            .map_err(self.err())?;
        let mut st = self
            .conn
            .prepare(
                "SELECT time_us, lat, lon FROM nav_samples WHERE voyage_id = ?1 AND source = 'GNSS' AND lat IS NOT NULL AND lon IS NOT NULL ORDER BY time_us",
            )
            .map_err(self.err())?;
        let mut out = Vec::new();
        for (id, name) in voyages {
            let fixes = st
                .query_map([id], |r| Ok((UtcTime(r.get(0)?), LatLon::new(r.get(1)?, r.get(2)?))))
                .map_err(self.err())?
                .collect::<Result<_, _>>()
                .map_err(self.err())?;
            out.push((name, fixes));
        }
        Ok(out)
    }

    /// Own ship's recorded positions with their source (`GNSS`, `DR`, `RADAR FIX + DR`).
    pub fn nav_track(&self, voyage_id: i64) -> Result<Vec<(UtcTime, LatLon, String)>, VoyageError> {
        let mut st = self
            .conn
            .prepare("SELECT time_us, lat, lon, source FROM nav_samples WHERE voyage_id = ?1 AND lat IS NOT NULL AND lon IS NOT NULL ORDER BY time_us")
            .map_err(self.err())?;
        let rows = st
            .query_map([voyage_id], |r| Ok((UtcTime(r.get(0)?), LatLon::new(r.get(1)?, r.get(2)?), r.get(3)?)))
            .map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    /// Own ship's true track (simulated voyages).
    pub fn truth_track(&self, voyage_id: i64) -> Result<Vec<(UtcTime, LatLon)>, VoyageError> {
        let mut st = self
            .conn
            .prepare("SELECT time_us, lat, lon FROM truth_own_ship WHERE voyage_id = ?1 ORDER BY time_us")
            .map_err(self.err())?;
        let rows = st
            .query_map([voyage_id], |r| Ok((UtcTime(r.get(0)?), LatLon::new(r.get(1)?, r.get(2)?))))
            .map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    /// The GNSS fixes of a voyage as the engine recorded them (time, position, COG, SOG).
    pub fn nav_fixes(&self, voyage_id: i64) -> Result<Vec<(UtcTime, LatLon, Option<f64>, Option<f64>)>, VoyageError> {
        let mut st = self
            .conn
            .prepare("SELECT time_us, lat, lon, cog_deg, sog_kn FROM nav_samples WHERE voyage_id = ?1 AND lat IS NOT NULL AND lon IS NOT NULL ORDER BY time_us")
            .map_err(self.err())?;
        let rows = st
            .query_map([voyage_id], |r| {
                Ok((UtcTime(r.get(0)?), LatLon::new(r.get(1)?, r.get(2)?), r.get(3)?, r.get(4)?))
            })
            .map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    /// Every geo-referenced radar frame of the reference voyages (or of all voyages when there
    /// are no reference voyages), without their images.
    pub fn radar_frame_index(&self) -> Result<Vec<FrameMeta>, VoyageError> {
        let mut st = self
            .conn
            .prepare(
                "SELECT f.rowid, f.voyage_id, f.time_us, f.lat, f.lon, f.cog_deg, f.metres_per_px FROM radar_frames f JOIN voyages v ON v.id = f.voyage_id \
                 WHERE v.is_reference = 1 OR NOT EXISTS (SELECT 1 FROM voyages WHERE is_reference = 1) ORDER BY f.rowid",
            )
            .map_err(self.err())?;
        let rows = st
            .query_map([], |r| {
                Ok(FrameMeta {
                    id: r.get(0)?,
                    voyage_id: r.get(1)?,
                    time: UtcTime(r.get(2)?),
                    centre: LatLon::new(r.get(3)?, r.get(4)?),
                    cog_deg: r.get(5)?,
                    metres_per_px: r.get(6)?,
                })
            })
            .map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    /// The image of one radar frame; a damaged one is an error naming the file and the frame.
    pub fn radar_frame_image(&self, id: i64) -> Result<BinaryImage, VoyageError> {
        let (w, h, bits): (i64, i64, Vec<u8>) = self
            .conn
            .query_row("SELECT width, height, bits_deflate FROM radar_frames WHERE rowid = ?1", [id], |r| {
                Ok((r.get(0)?, r.get(1)?, r.get(2)?))
            })
            .map_err(self.err())?;
        let bits = {
            use std::io::Read;
            let mut out = Vec::new();
            // a bomb cannot grow past the largest image there is
            let limit = (crate::core::fix::image::MAX_SIDE * crate::core::fix::image::MAX_SIDE / 8 + 8) as u64;
            flate2::read::DeflateDecoder::new(&bits[..])
                .take(limit)
                .read_to_end(&mut out)
                .map_err(|e| VoyageError::NotAVoyageDb {
                    file: self.file.clone(),
                    why: format!("radar frame {id}: the image data does not inflate: {e}"),
                })?;
            out
        };
        BinaryImage::from_bytes(w.max(0) as usize, h.max(0) as usize, &bits, &format!("radar frame {id}")).map_err(|e| VoyageError::NotAVoyageDb {
            file: self.file.clone(),
            why: e.to_string(),
        })
    }

    /// The recorded monitor steps of a voyage, in time order.
    pub fn monitor_steps(&self, voyage_id: i64) -> Result<Vec<MonitorRow>, VoyageError> {
        let mut st = self
            .conn
            .prepare(
                "SELECT time_us, lat, lon, cog_deg, sog_kn, xtd_m, in_safe_width, eta_ok, schedule_offset_s, in_history_area, \
                 lookahead_ok, leaves_in_s, horizon_s, status, message FROM monitor_steps WHERE voyage_id = ?1 ORDER BY time_us, rowid",
            )
            .map_err(self.err())?;
        let rows = st
            .query_map([voyage_id], |r| {
                Ok(MonitorRow {
                    time: UtcTime(r.get(0)?),
                    position: LatLon::new(r.get(1)?, r.get(2)?),
                    cog_deg: r.get(3)?,
                    sog_kn: r.get(4)?,
                    xtd_m: r.get(5)?,
                    in_safe_width: r.get(6)?,
                    eta_ok: r.get(7)?,
                    schedule_offset_s: r.get(8)?,
                    in_history_area: r.get(9)?,
                    lookahead_ok: r.get(10)?,
                    leaves_in_s: r.get(11)?,
                    horizon_s: r.get(12)?,
                    status: r.get(13)?,
                    message: r.get(14)?,
                })
            })
            .map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    /// The recorded alert changes of a voyage, in order.
    pub fn alert_events(&self, voyage_id: i64) -> Result<Vec<AlertRow>, VoyageError> {
        let mut st = self
            .conn
            .prepare("SELECT seq, time_us, key, priority, state, what, text, lat, lon FROM alert_events WHERE voyage_id = ?1 ORDER BY seq")
            .map_err(self.err())?;
        let rows = st
            .query_map([voyage_id], |r| {
                Ok(AlertRow {
                    seq: r.get(0)?,
                    time: UtcTime(r.get(1)?),
                    key: r.get(2)?,
                    priority: r.get(3)?,
                    state: r.get(4)?,
                    what: r.get(5)?,
                    text: r.get(6)?,
                    position: match (r.get::<_, Option<f64>>(7)?, r.get::<_, Option<f64>>(8)?) {
                        (Some(a), Some(b)) => Some(LatLon::new(a, b)),
                        _ => None,
                    },
                })
            })
            .map_err(self.err())?;
        rows.collect::<Result<_, _>>().map_err(self.err())
    }

    /// Starts a voyage and returns a recorder for it.
    pub fn start_voyage(&mut self, name: &str, kind: &str, scenario: Option<&str>, started: UtcTime) -> Result<Recorder<'_>, VoyageError> {
        self.conn
            .execute(
                "INSERT INTO voyages(name, kind, scenario, started_us) VALUES (?1, ?2, ?3, ?4)",
                params![name, kind, scenario, started.0],
            )
            .map_err(self.err())?;
        let voyage_id = self.conn.last_insert_rowid();
        self.conn.execute_batch("BEGIN").map_err(self.err())?;
        Ok(Recorder {
            db: self,
            voyage_id,
            last_commit: started,
            last_time: started,
            record_spokes: false,
            observed: Observed::default(),
            pending_spokes: Vec::new(),
            spokes_written: 0,
        })
    }
}

/// One recorded monitor step.
#[derive(Debug, Clone, PartialEq)]
pub struct MonitorRow {
    pub time: UtcTime,
    pub position: LatLon,
    pub cog_deg: f64,
    pub sog_kn: f64,
    pub xtd_m: Option<f64>,
    pub in_safe_width: bool,
    pub eta_ok: Option<bool>,
    pub schedule_offset_s: Option<f64>,
    pub in_history_area: Option<bool>,
    pub lookahead_ok: bool,
    pub leaves_in_s: Option<f64>,
    pub horizon_s: f64,
    pub status: String,
    pub message: String,
}

/// One recorded alert change.
#[derive(Debug, Clone, PartialEq)]
pub struct AlertRow {
    pub seq: i64,
    pub time: UtcTime,
    pub key: String,
    pub priority: String,
    pub state: String,
    pub what: String,
    pub text: String,
    pub position: Option<LatLon>,
}

/// What [`Recorder::observe`] has written so far.
#[derive(Debug, Clone, Default)]
struct Observed {
    last_nav: Option<UtcTime>,
    last_step: Option<UtcTime>,
    alert_seq: u64,
}

/// Writes one voyage; commits once per second of voyage time.
pub struct Recorder<'a> {
    db: &'a mut VoyageDb,
    pub voyage_id: i64,
    last_commit: UtcTime,
    last_time: UtcTime,
    record_spokes: bool,
    observed: Observed,
    pending_spokes: Vec<Spoke>,
    spokes_written: u64,
}

/// Spokes stored in one `radar_spokes` row at most: an eighth of a 2048-spoke revolution, enough
/// for deflate to find the echoes a spoke shares with its neighbours.
pub const SPOKES_PER_BATCH: usize = 256;
/// A batch is written once its first spoke is this old, whatever its size.
pub const BATCH_SPAN_S: f64 = 0.5;

/// Encodes spokes (times relative to the first) and deflates them, exactly as received: at 4 bits
/// when every sample is a multiple of 17 (a Navico radar's and the simulator's), else at 8.
pub fn encode_spoke_batch(spokes: &[Spoke]) -> Vec<u8> {
    use std::io::Write;
    let t0 = spokes.first().map_or(0, |s| s.time.0);
    let mut raw = Vec::with_capacity(spokes.len() * 600);
    for s in spokes {
        raw.extend_from_slice(&((s.time.0 - t0) as u32).to_le_bytes());
        raw.extend_from_slice(&s.spokes_per_rev.to_le_bytes());
        raw.extend_from_slice(&s.angle_rel_bow.to_le_bytes());
        raw.extend_from_slice(&s.heading_deg.unwrap_or(f32::NAN).to_bits().to_le_bytes());
        raw.extend_from_slice(&s.range_m.to_bits().to_le_bytes());
        raw.extend_from_slice(&(s.samples.len() as u16).to_le_bytes());
        // 4-bit echoes arrive scaled to 0…255 in steps of 17: keep them at 4 bits.
        let four_bit = s.samples.iter().all(|v| v % 17 == 0);
        raw.push(if four_bit { 4 } else { 8 });
        if four_bit {
            let nibble = |v: u8| v / 17;
            for pair in s.samples.chunks(2) {
                let lo = nibble(pair[0]);
                let hi = pair.get(1).map_or(0, |&v| nibble(v));
                raw.push(lo | (hi << 4));
            }
        } else {
            raw.extend_from_slice(&s.samples);
        }
    }
    let mut z = flate2::write::DeflateEncoder::new(Vec::with_capacity(raw.len() / 4), flate2::Compression::default());
    z.write_all(&raw).and_then(|_| z.finish()).expect("deflate into memory")
}

/// Inverse of [`encode_spoke_batch`]; says what is wrong with a damaged blob.
pub fn decode_spoke_batch(t0: UtcTime, blob: &[u8]) -> Result<Vec<Spoke>, String> {
    use std::io::Read;
    let mut raw = Vec::new();
    flate2::read::DeflateDecoder::new(blob)
        .take(64 << 20)
        .read_to_end(&mut raw)
        .map_err(|e| format!("spoke batch does not inflate: {e}"))?;
    let mut out = Vec::new();
    let mut i = 0usize;
    let take = |i: &mut usize, n: usize| -> Result<&[u8], String> {
        let s = raw.get(*i..*i + n).ok_or_else(|| format!("spoke batch cut short at byte {}", *i))?;
        *i += n;
        Ok(s)
    };
    while i < raw.len() {
        let dt = u32::from_le_bytes(take(&mut i, 4)?.try_into().unwrap_or_default());
        let per_rev = u16::from_le_bytes(take(&mut i, 2)?.try_into().unwrap_or_default());
        let angle = u16::from_le_bytes(take(&mut i, 2)?.try_into().unwrap_or_default());
        let heading = f32::from_bits(u32::from_le_bytes(take(&mut i, 4)?.try_into().unwrap_or_default()));
        let range_m = f32::from_bits(u32::from_le_bytes(take(&mut i, 4)?.try_into().unwrap_or_default()));
        let n = u16::from_le_bytes(take(&mut i, 2)?.try_into().unwrap_or_default()) as usize;
        let depth = take(&mut i, 1)?[0];
        let samples = match depth {
            4 => {
                let packed = take(&mut i, n.div_ceil(2))?;
                let mut v = Vec::with_capacity(n);
                for b in packed {
                    v.push((b & 15) * 17);
                    v.push((b >> 4) * 17);
                }
                v.truncate(n);
                v
            }
            8 => take(&mut i, n)?.to_vec(),
            d => return Err(format!("spoke batch: sample depth {d}, expected 4 or 8")),
        };
        if per_rev == 0 || angle >= per_rev {
            return Err(format!("spoke batch: angle {angle} of {per_rev} per revolution"));
        }
        out.push(Spoke {
            time: UtcTime(t0.0 + dt as i64),
            spokes_per_rev: per_rev,
            angle_rel_bow: angle,
            heading_deg: (!heading.is_nan()).then_some(heading),
            range_m,
            samples,
        });
    }
    Ok(out)
}

impl Recorder<'_> {
    fn err(&self) -> impl Fn(rusqlite::Error) -> VoyageError + '_ {
        |source| sqlite_error(&self.db.file, source)
    }

    /// Records radar spokes too (off by default: a library of voyages needs only their frames).
    pub fn record_spokes(&mut self, on: bool) {
        self.record_spokes = on;
    }

    /// Spokes written so far.
    pub fn spokes_written(&self) -> u64 {
        self.spokes_written + self.pending_spokes.len() as u64
    }

    fn flush_spokes(&mut self) -> Result<(), VoyageError> {
        if self.pending_spokes.is_empty() {
            return Ok(());
        }
        let blob = encode_spoke_batch(&self.pending_spokes);
        {
            let mut st = self
                .db
                .conn
                .prepare_cached("INSERT INTO radar_spokes(voyage_id, time_us, spokes, batch_deflate) VALUES (?1, ?2, ?3, ?4)")
                .map_err(self.err())?;
            st.execute(params![self.voyage_id, self.pending_spokes[0].time.0, self.pending_spokes.len() as i64, blob])
                .map_err(self.err())?;
        }
        self.spokes_written += self.pending_spokes.len() as u64;
        self.pending_spokes.clear();
        Ok(())
    }

    fn tick(&mut self, t: UtcTime) -> Result<(), VoyageError> {
        self.last_time = self.last_time.max(t);
        if t.seconds_since(self.last_commit) >= 1.0 {
            self.flush_spokes()?;
            self.db.conn.execute_batch("COMMIT; BEGIN").map_err(self.err())?;
            self.last_commit = t;
        }
        Ok(())
    }

    /// Records an input event (NMEA lines always; radar spokes when [`Self::record_spokes`]).
    pub fn event(&mut self, ev: &SensorEvent) -> Result<(), VoyageError> {
        if let SensorEvent::Radar(s) = ev {
            if self.record_spokes {
                if self
                    .pending_spokes
                    .first()
                    .is_some_and(|f| s.time.seconds_since(f.time) >= BATCH_SPAN_S || s.time < f.time)
                {
                    self.flush_spokes()?;
                }
                self.pending_spokes.push(s.clone());
                if self.pending_spokes.len() >= SPOKES_PER_BATCH {
                    self.flush_spokes()?;
                }
            }
        }
        if let SensorEvent::Nmea { time, line } = ev {
            let mut st = self
                .db
                .conn
                .prepare_cached("INSERT INTO nmea_raw(voyage_id, time_us, line) VALUES (?1, ?2, ?3)")
                .map_err(self.err())?;
            st.execute(params![self.voyage_id, time.0, line]).map_err(self.err())?;
        }
        self.tick(ev.time())
    }

    /// Records what the engine made of an event it has just taken: a navigation sample each
    /// second of voyage time (whatever the position source, so dead reckoning and radar fixes are
    /// kept too), each route-monitor step and every alert change. The recorder of `lookout sim`,
    /// `lookout replay` and `gui --record` alike.
    pub fn observe(&mut self, ev: &SensorEvent, engine: &crate::core::engine::Engine) -> Result<(), VoyageError> {
        let t = ev.time();
        if self.observed.last_nav.is_none_or(|l| t.seconds_since(l) >= 1.0) {
            self.observed.last_nav = Some(t);
            self.nav_sample(&engine.picture())?;
        }
        if let Some(step) = engine.last_monitor_step() {
            if self.observed.last_step != Some(step.fix.time) {
                self.observed.last_step = Some(step.fix.time);
                self.monitor_step(step, engine.picture_language())?;
            }
        }
        if engine.alert_next_seq() > self.observed.alert_seq {
            let events = engine.alert_events_since(self.observed.alert_seq);
            self.observed.alert_seq = engine.alert_next_seq();
            self.alert_events(&events, engine.own_position())?;
        }
        Ok(())
    }

    /// Records a GNSS fault the instructor injected at `time`.
    pub fn injected_fault(&mut self, time: UtcTime, f: &crate::core::truth::GnssFault) -> Result<(), VoyageError> {
        let json = serde_json::to_string(f).unwrap_or_default();
        self.db
            .conn
            .execute(
                "INSERT INTO injected_faults(voyage_id, time_us, fault_json) VALUES (?1, ?2, ?3)",
                params![self.voyage_id, time.0, json],
            )
            .map_err(self.err())?;
        self.tick(time)
    }

    /// Records a navigator's command at `time` (the engine's time when it was given).
    pub fn command(&mut self, time: UtcTime, c: &Command) -> Result<(), VoyageError> {
        let json = serde_json::to_string(c).unwrap_or_default();
        {
            let mut st = self
                .db
                .conn
                .prepare_cached("INSERT INTO commands(voyage_id, time_us, command_json) VALUES (?1, ?2, ?3)")
                .map_err(self.err())?;
            st.execute(params![self.voyage_id, time.0, json]).map_err(self.err())?;
        }
        self.tick(time)
    }

    /// Records the engine's navigation state.
    pub fn nav_sample(&mut self, pic: &Picture) -> Result<(), VoyageError> {
        let Some(t) = pic.time else { return Ok(()) };
        let o = &pic.own_ship;
        let mut st = self
            .db
            .conn
            .prepare_cached("INSERT INTO nav_samples(voyage_id, time_us, lat, lon, cog_deg, sog_kn, heading_deg, source, quality) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")
            .map_err(self.err())?;
        st.execute(params![
            self.voyage_id,
            t.0,
            o.position.map(|p| p.lat_deg),
            o.position.map(|p| p.lon_deg),
            o.cog_deg,
            o.sog_kn,
            o.heading_deg,
            o.source.label(),
            o.fix_quality.map(|q| format!("{q:?}")),
        ])
        .map_err(|source| VoyageError::Sqlite {
            file: self.db.file.clone(),
            source,
        })?;
        drop(st);
        self.tick(t)
    }

    /// Records ground truth.
    pub fn truth(&mut self, s: &TruthSample) -> Result<(), VoyageError> {
        {
            let mut st = self
                .db
                .conn
                .prepare_cached("INSERT INTO truth_own_ship(voyage_id, time_us, lat, lon, heading_deg, cog_deg, sog_kn, speed_through_water_kn) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)")
                .map_err(self.err())?;
            st.execute(params![
                self.voyage_id,
                s.time.0,
                s.own_latlon.lat_deg,
                s.own_latlon.lon_deg,
                s.own.heading_deg,
                s.own.cog_deg(),
                s.own.sog_kn(),
                s.own.speed_ms / crate::core::geo::KN_MS
            ])
            .map_err(self.err())?;
            let mut st = self
                .db
                .conn
                .prepare_cached("INSERT INTO truth_targets(voyage_id, time_us, target_id, name, lat, lon, course_deg, speed_kn, length_m) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")
                .map_err(self.err())?;
            for (t, ll) in &s.targets {
                st.execute(params![
                    self.voyage_id,
                    s.time.0,
                    t.id,
                    t.name,
                    ll.lat_deg,
                    ll.lon_deg,
                    t.course_deg,
                    t.speed_kn,
                    t.length_m
                ])
                .map_err(self.err())?;
            }
        }
        self.tick(s.time)
    }

    /// Records a route-monitor step.
    pub fn monitor_step(&mut self, r: &StepResult, lang: Language) -> Result<(), VoyageError> {
        {
            let mut st = self
                .db
                .conn
                .prepare_cached(
                    "INSERT INTO monitor_steps(voyage_id, time_us, lat, lon, cog_deg, sog_kn, xtd_m, in_safe_width, eta_ok, schedule_offset_s, \
                     in_history_area, lookahead_ok, leaves_in_s, horizon_s, status, message) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)",
                )
                .map_err(self.err())?;
            st.execute(params![
                self.voyage_id,
                r.fix.time.0,
                r.fix.position.lat_deg,
                r.fix.position.lon_deg,
                r.fix.cog_deg,
                r.fix.sog_kn,
                r.route.map(|p| p.xtd_m),
                r.in_safe_width,
                r.eta.ok,
                r.eta.schedule_offset_s,
                r.history.as_ref().map(|h| h.in_area),
                r.lookahead.ok,
                r.lookahead.leaves_in_s,
                r.lookahead.horizon_s,
                r.status.as_str(),
                r.message_text(lang),
            ])
            .map_err(self.err())?;
        }
        self.tick(r.fix.time)
    }

    /// Records alert changes, each with own ship's position at the time.
    pub fn alert_events(&mut self, events: &[AlertEvent], position: Option<LatLon>) -> Result<(), VoyageError> {
        let mut last = None;
        {
            let mut st = self
                .db
                .conn
                .prepare_cached("INSERT INTO alert_events(voyage_id, seq, time_us, key, priority, state, what, text, lat, lon) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)")
                .map_err(self.err())?;
            for e in events {
                st.execute(params![
                    self.voyage_id,
                    e.seq as i64,
                    e.time.0,
                    e.key,
                    format!("{:?}", e.priority),
                    e.state.letter().to_string(),
                    e.what,
                    e.text,
                    position.map(|p| p.lat_deg),
                    position.map(|p| p.lon_deg),
                ])
                .map_err(self.err())?;
                last = Some(e.time);
            }
        }
        match last {
            Some(t) => self.tick(t),
            None => Ok(()),
        }
    }

    /// Records a geo-referenced radar frame.
    pub fn radar_frame(&mut self, time: UtcTime, centre: LatLon, cog_deg: f64, metres_per_px: f64, image: &BinaryImage) -> Result<(), VoyageError> {
        {
            let mut st = self
                .db
                .conn
                .prepare_cached("INSERT INTO radar_frames(voyage_id, time_us, lat, lon, cog_deg, metres_per_px, width, height, bits_deflate) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)")
                .map_err(self.err())?;
            st.execute(params![
                self.voyage_id,
                time.0,
                centre.lat_deg,
                centre.lon_deg,
                cog_deg,
                metres_per_px,
                image.width as i64,
                image.height as i64,
                {
                    use std::io::Write;
                    let mut z = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::fast());
                    z.write_all(&image.to_bytes()).and_then(|_| z.finish()).expect("deflate into memory")
                }
            ])
            .map_err(self.err())?;
        }
        self.tick(time)
    }

    /// Ends the voyage and commits.
    pub fn finish(mut self) -> Result<(), VoyageError> {
        self.flush_spokes()?;
        self.db
            .conn
            .execute("UPDATE voyages SET ended_us = ?1 WHERE id = ?2", params![self.last_time.0, self.voyage_id])
            .map_err(self.err())?;
        self.db.conn.execute_batch("COMMIT").map_err(self.err())
    }
}
