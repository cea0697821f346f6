//! Reading a voyage database: voyages, recorded input, tracks, frames, monitor steps, alerts.

use super::{
    VoyageDb, VoyageError, VoyageInfo,
    spokes::{BATCH_SPAN_S, decode_spoke_batch},
};
use crate::core::fix::image::BinaryImage;
use crate::core::fix::{FrameMeta, LibraryFrame, RadarLibrary};
use crate::core::geo::LatLon;
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use rusqlite::params;

impl VoyageDb {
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

    /// Faults the instructor injected (GNSS and the other sensors), as recorded (JSON).
    pub fn injected_faults(&self, voyage_id: i64) -> Result<Vec<(UtcTime, crate::core::truth::DrillFault)>, VoyageError> {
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
            None => self
                .voyages()?
                .last()
                .map(|v| v.id)
                .ok_or_else(|| VoyageError::NoVoyage { file: self.file.clone() }),
        }
    }

    /// The voyage row of `voyage_id`.
    pub fn voyage(&self, voyage_id: i64) -> Result<VoyageInfo, VoyageError> {
        let voyages = self.voyages()?;
        let held = match &voyages[..] {
            [] => "it holds none".to_string(),
            [one] => format!("it holds voyage {}", one.id),
            many => format!("it holds voyages {} to {}", many[0].id, many[many.len() - 1].id),
        };
        voyages.into_iter().find(|v| v.id == voyage_id).ok_or_else(|| VoyageError::NoSuchVoyage {
            file: self.file.clone(),
            voyage: voyage_id,
            held,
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
        self.events_between_of(voyage_id, from, to, true)
    }

    /// [`Self::events_between`], with the radar's spokes or without them (not even read: own
    /// ship's track from a long capture needs only its sentences).
    pub fn events_between_of(&self, voyage_id: i64, from: UtcTime, to: UtcTime, radar: bool) -> Result<Vec<SensorEvent>, VoyageError> {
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
        if radar && self.has_table("radar_spokes")? {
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
        inflate_frame_image(w, h, &bits, &format!("radar frame {id}")).map_err(|why| VoyageError::NotAVoyageDb { file: self.file.clone(), why })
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

    /// Every frame of the reference voyages (or of all voyages when none is one), with its
    /// image, as the radar fix's library.
    pub fn radar_library(&self) -> Result<RadarLibrary, VoyageError> {
        let frames = self
            .radar_frame_index()?
            .into_iter()
            .map(|meta| {
                let image = std::sync::Arc::new(self.radar_frame_image(meta.id)?);
                Ok(LibraryFrame { meta, image })
            })
            .collect::<Result<_, VoyageError>>()?;
        Ok(RadarLibrary { frames })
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

/// A stored frame image (`bits_deflate`, `width` × `height`) as a [`BinaryImage`]; a damaged one
/// is an error naming `what`.
pub fn inflate_frame_image(width: i64, height: i64, bits_deflate: &[u8], what: &str) -> Result<BinaryImage, String> {
    use std::io::Read;
    let mut out = Vec::new();
    // a bomb cannot grow past the largest image there is
    let limit = (crate::core::fix::image::MAX_SIDE * crate::core::fix::image::MAX_SIDE / 8 + 8) as u64;
    flate2::read::DeflateDecoder::new(bits_deflate)
        .take(limit)
        .read_to_end(&mut out)
        .map_err(|e| format!("{what}: the image data does not inflate: {e}"))?;
    BinaryImage::from_bytes(width.max(0) as usize, height.max(0) as usize, &out, what).map_err(|e| e.to_string())
}
