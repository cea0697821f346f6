//! `lookout library push`: voyages from a voyage database to the server.
//!
//! Each voyage goes in one transaction (its row, navigation samples, monitor steps, radar frames
//! with their footprints and images), so a server that goes away mid-push keeps nothing of it,
//! and a push again completes it. A voyage's id on the server (`uid`) is a hash of its kind,
//! name, scenario and start, the same in any copy of the file on any ship; its `digest` hashes
//! everything pushed, so pushing the same voyage again changes nothing and a voyage that has
//! grown since (a recording that went on) replaces the old one. Concurrent pushes of the same
//! voyage wait for each other on an advisory lock of its uid.

use super::{FleetError, Server, schema};
use crate::core::geo::{EastNorth, LatLon, LocalPlane};
use crate::core::library::fnv1a;
use crate::core::voyage::{VoyageDb, VoyageError};
use rusqlite::types::Value;
use std::fmt::Write as _;
use std::io::Write as _;

/// The columns pushed and pulled as they are, in both databases.
pub const NAV_COLUMNS: &str =
    "time_us, lat, lon, cog_deg, sog_kn, heading_deg, roll_deg, pitch_deg, yaw_rate_deg_s, acc_x_ms2, acc_y_ms2, acc_z_ms2, source, quality";
pub const STEP_COLUMNS: &str = "time_us, lat, lon, cog_deg, sog_kn, xtd_m, in_safe_width, eta_ok, schedule_offset_s, in_history_area, lookahead_ok, leaves_in_s, horizon_s, status, message";

/// What a push did with a voyage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pushed {
    New,
    /// The server had it, exactly.
    Unchanged,
    /// The server had an older state of it (fewer samples): replaced.
    Replaced,
}

#[derive(Debug, Clone)]
pub struct PushReport {
    pub local_id: i64,
    pub name: String,
    pub uid: String,
    pub outcome: Pushed,
    pub nav_samples: usize,
    pub monitor_steps: usize,
    pub radar_frames: usize,
}

/// One frame as stored.
#[derive(Debug, Clone)]
pub(crate) struct FrameRow {
    pub time_us: i64,
    pub centre: LatLon,
    pub cog_deg: f64,
    pub metres_per_px: f64,
    pub width: i64,
    pub height: i64,
    pub bits_deflate: Vec<u8>,
}

/// One voyage as read from a voyage database, ready to send.
#[derive(Debug, Clone)]
pub(crate) struct VoyageRows {
    pub local_id: i64,
    pub name: String,
    pub kind: String,
    pub scenario: Option<String>,
    pub started_us: i64,
    pub ended_us: Option<i64>,
    pub is_reference: bool,
    /// COPY text lines, [`NAV_COLUMNS`] after the voyage id.
    pub nav_copy: String,
    pub nav_rows: usize,
    pub step_copy: String,
    pub step_rows: usize,
    /// The GNSS fixes the history area uses (as `core::library::load_history` takes them).
    pub fixes: Vec<(i64, LatLon)>,
    pub frames: Vec<FrameRow>,
}

/// 128 bits of two FNV-1a hashes: ample against chance, and nothing here defends against an
/// adversary (the server's roles do).
fn hash128(parts: &[&[u8]]) -> String {
    let (mut a, mut b) = (0xcbf2_9ce4_8422_2325u64, 0x6c62_272e_07bb_0142u64);
    for p in parts {
        a = fnv1a(p, a);
        b = fnv1a(p, b);
        a = fnv1a(&[0xff], a);
        b = fnv1a(&[0xfe], b);
    }
    format!("{a:016x}{b:016x}")
}

impl VoyageRows {
    pub fn uid(&self) -> String {
        let started = self.started_us.to_string();
        hash128(&[
            self.kind.as_bytes(),
            self.name.as_bytes(),
            self.scenario.as_deref().unwrap_or("").as_bytes(),
            started.as_bytes(),
        ])
    }

    pub fn digest(&self) -> String {
        let head = format!("{:?}|{}|{}", self.ended_us, self.is_reference, self.frames.len());
        let mut parts: Vec<&[u8]> = vec![head.as_bytes(), self.nav_copy.as_bytes(), self.step_copy.as_bytes()];
        let frame_heads: Vec<String> = self
            .frames
            .iter()
            .map(|f| format!("{}|{:?}|{}|{}|{}|{}", f.time_us, f.centre, f.cog_deg, f.metres_per_px, f.width, f.height))
            .collect();
        for (f, h) in self.frames.iter().zip(&frame_heads) {
            parts.push(h.as_bytes());
            parts.push(&f.bits_deflate);
        }
        hash128(&parts)
    }
}

/// One value in COPY's text format.
fn copy_value(out: &mut String, v: &Value) {
    match v {
        Value::Null => out.push_str("\\N"),
        Value::Integer(i) => {
            let _ = write!(out, "{i}");
        }
        Value::Real(r) if r.is_nan() => out.push_str("NaN"),
        Value::Real(r) if r.is_infinite() => out.push_str(if *r > 0.0 { "Infinity" } else { "-Infinity" }),
        // Rust's shortest round-trip decimal: the server parses back the same double
        Value::Real(r) => {
            let _ = write!(out, "{r}");
        }
        Value::Text(t) => {
            for c in t.chars() {
                match c {
                    '\\' => out.push_str("\\\\"),
                    '\t' => out.push_str("\\t"),
                    '\n' => out.push_str("\\n"),
                    '\r' => out.push_str("\\r"),
                    c => out.push(c),
                }
            }
        }
        Value::Blob(_) => out.push_str("\\N"),
    }
}

/// A table's rows of one voyage as COPY text (columns `cols`), and how many.
fn copy_rows(db: &VoyageDb, table: &str, cols: &str, id: i64) -> Result<(String, usize), VoyageError> {
    let (conn, err) = (db.connection(), &db.err());
    let mut st = conn
        .prepare(&format!("SELECT {cols} FROM {table} WHERE voyage_id = ?1 ORDER BY time_us, rowid"))
        .map_err(err)?;
    let n = st.column_count();
    let mut rows = st.query([id]).map_err(err)?;
    let (mut out, mut count) = (String::new(), 0);
    while let Some(r) = rows.next().map_err(err)? {
        for k in 0..n {
            out.push('\t');
            copy_value(&mut out, &r.get::<_, Value>(k).map_err(err)?);
        }
        out.push('\n');
        count += 1;
    }
    Ok((out, count))
}

/// Reads one voyage's rows.
pub(crate) fn read_voyage(db: &VoyageDb, id: i64) -> Result<VoyageRows, VoyageError> {
    let head = db
        .connection()
        .query_row(
            "SELECT name, kind, scenario, started_us, ended_us, is_reference FROM voyages WHERE id = ?1",
            [id],
            |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?, r.get::<_, i64>(5)? != 0)),
        )
        .map_err(db.err())?;
    let (nav_copy, nav_rows) = copy_rows(db, "nav_samples", NAV_COLUMNS, id)?;
    let (step_copy, step_rows) = copy_rows(db, "monitor_steps", STEP_COLUMNS, id)?;
    let (conn, err) = (db.connection(), &db.err());
    let fixes = conn
        .prepare("SELECT time_us, lat, lon FROM nav_samples WHERE voyage_id = ?1 AND source = 'GNSS' AND lat IS NOT NULL AND lon IS NOT NULL ORDER BY time_us")
        .map_err(err)?
        .query_map([id], |r| Ok((r.get(0)?, LatLon::new(r.get(1)?, r.get(2)?))))
        .map_err(err)?
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    let frames = conn
        .prepare("SELECT time_us, lat, lon, cog_deg, metres_per_px, width, height, bits_deflate FROM radar_frames WHERE voyage_id = ?1 ORDER BY rowid")
        .map_err(err)?
        .query_map([id], |r| {
            Ok(FrameRow {
                time_us: r.get(0)?,
                centre: LatLon::new(r.get(1)?, r.get(2)?),
                cog_deg: r.get(3)?,
                metres_per_px: r.get(4)?,
                width: r.get(5)?,
                height: r.get(6)?,
                bits_deflate: r.get(7)?,
            })
        })
        .map_err(err)?
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    let (name, kind, scenario, started_us, ended_us, is_reference) = head;
    Ok(VoyageRows {
        local_id: id,
        name,
        kind,
        scenario,
        started_us,
        ended_us,
        is_reference,
        nav_copy,
        nav_rows,
        step_copy,
        step_rows,
        fixes,
        frames,
    })
}

fn point_wkt(p: LatLon) -> String {
    format!("SRID=4326;POINT({} {})", p.lon_deg, p.lat_deg)
}

/// The voyage's track for the spatial index: its fixes, one in `n` so that no more than
/// about a thousand are kept (ten seconds apart at the usual 1 Hz for a three-hour voyage), and
/// the last.
fn track_wkt(fixes: &[(i64, LatLon)]) -> Option<String> {
    let valid: Vec<LatLon> = fixes.iter().map(|f| f.1).filter(|p| p.is_valid()).collect();
    let first = *valid.first()?;
    let step = valid.len().div_ceil(1000).max(1);
    let mut pts: Vec<LatLon> = valid.iter().copied().step_by(step).collect();
    let last = *valid.last().expect("one at least");
    if pts.len() < 2 || pts.last() != Some(&last) {
        pts.push(if pts.len() < 2 && last == first {
            LatLon::new(first.lat_deg + 1e-9, first.lon_deg)
        } else {
            last
        });
    }
    let coords: Vec<String> = pts.iter().map(|p| format!("{} {}", p.lon_deg, p.lat_deg)).collect();
    Some(format!("SRID=4326;LINESTRING({})", coords.join(",")))
}

/// The square a north-up frame covers.
pub(crate) fn footprint_wkt(f: &FrameRow) -> String {
    let plane = LocalPlane::new(f.centre);
    let (hw, hh) = (f.width as f64 * f.metres_per_px / 2.0, f.height as f64 * f.metres_per_px / 2.0);
    let corners = [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh), (-hw, -hh)];
    let coords: Vec<String> = corners
        .iter()
        .map(|&(e, n)| {
            let p = plane.to_latlon(EastNorth::new(e, n));
            format!("{} {}", p.lon_deg, p.lat_deg)
        })
        .collect();
    format!("SRID=4326;POLYGON(({}))", coords.join(","))
}

/// The fixes a minute to a row ([`FIX_MINUTE_US`] since the first), as COPY lines after the
/// voyage id: `minute`, then the fixes packed as `lookout.fix_minutes` keeps them (hex bytea).
fn fix_minutes_copy(v: &VoyageRows) -> String {
    let Some(&(t0, _)) = v.fixes.first() else { return String::new() };
    let mut out = String::new();
    let mut k = 0;
    while k < v.fixes.len() {
        let minute = (v.fixes[k].0 - t0).div_euclid(FIX_MINUTE_US);
        let end = v.fixes[k..]
            .iter()
            .position(|f| (f.0 - t0).div_euclid(FIX_MINUTE_US) != minute)
            .map_or(v.fixes.len(), |n| k + n);
        let _ = write!(out, "\t{minute}\t\\\\x");
        for (t, p) in &v.fixes[k..end] {
            for b in t.to_be_bytes().iter().chain(&p.lat_deg.to_be_bytes()).chain(&p.lon_deg.to_be_bytes()) {
                let _ = write!(out, "{b:02x}");
            }
        }
        out.push('\n');
        k = end;
    }
    out
}

/// The fixes of a `lookout.fix_minutes` row, `(time_us, position)`; `None` if it is not whole.
pub(crate) fn unpack_fixes(bytes: &[u8]) -> Option<Vec<(i64, LatLon)>> {
    if !bytes.len().is_multiple_of(24) {
        return None;
    }
    let word = |c: &[u8]| <[u8; 8]>::try_from(c).expect("eight bytes");
    Some(
        bytes
            .chunks_exact(24)
            .map(|c| {
                let t = i64::from_be_bytes(word(&c[..8]));
                (t, LatLon::new(f64::from_be_bytes(word(&c[8..16])), f64::from_be_bytes(word(&c[16..24]))))
            })
            .collect(),
    )
}

/// The span of a row of `lookout.fix_minutes`.
pub(crate) const FIX_MINUTE_US: i64 = 60_000_000;

/// Sends one voyage in one transaction.
pub(crate) fn push_rows(client: &mut postgres::Client, at: &str, v: &VoyageRows) -> Result<Pushed, FleetError> {
    let (uid, digest) = (v.uid(), v.digest());
    let sql = |what: &str| {
        FleetError::sql(
            at,
            format!("pushing voyage {} '{}': {what} (nothing of it was kept; push again)", v.local_id, v.name),
        )
    };
    let mut tx = client.transaction().map_err(sql("starting"))?;
    tx.execute("SELECT pg_advisory_xact_lock(hashtextextended($1, 0))", &[&uid])
        .map_err(sql("waiting for another push of it"))?;
    let mut outcome = Pushed::New;
    if let Some(row) = tx
        .query_opt("SELECT id, digest FROM lookout.voyages WHERE uid = $1", &[&uid])
        .map_err(sql("looking it up"))?
    {
        if row.get::<_, String>(1) == digest {
            tx.commit().map_err(sql("committing"))?;
            return Ok(Pushed::Unchanged);
        }
        tx.execute("DELETE FROM lookout.voyages WHERE id = $1", &[&row.get::<_, i64>(0)])
            .map_err(sql("replacing its older state"))?;
        outcome = Pushed::Replaced;
    }
    let first_fix_us = v.fixes.first().map(|f| f.0);
    let departure = v.fixes.iter().map(|f| f.1).find(LatLon::is_valid).map(point_wkt);
    let id: i64 = tx
        .query_one(
            "INSERT INTO lookout.voyages (uid, digest, name, kind, scenario, started_us, ended_us, is_reference, first_fix_us, departure, track) \
             VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, ST_GeogFromText($10), ST_GeogFromText($11)) RETURNING id",
            &[
                &uid,
                &digest,
                &v.name,
                &v.kind,
                &v.scenario,
                &v.started_us,
                &v.ended_us,
                &v.is_reference,
                &first_fix_us,
                &departure,
                &track_wkt(&v.fixes),
            ],
        )
        .map_err(sql("writing its row"))?
        .get(0);
    send_rows(&mut tx, at, id, v)?;
    tx.commit().map_err(sql("committing"))?;
    Ok(outcome)
}

/// The voyage's rows (samples, steps, minutes of fixes by COPY; frames and their images) under
/// its new server `id`, in the push's transaction.
fn send_rows(tx: &mut postgres::Transaction, at: &str, id: i64, v: &VoyageRows) -> Result<(), FleetError> {
    let sql = |what: &str| {
        FleetError::sql(
            at,
            format!("pushing voyage {} '{}': {what} (nothing of it was kept; push again)", v.local_id, v.name),
        )
    };
    let minutes = fix_minutes_copy(v);
    for (table, cols, text) in [
        ("nav_samples", NAV_COLUMNS, &v.nav_copy),
        ("monitor_steps", STEP_COLUMNS, &v.step_copy),
        ("fix_minutes", "minute, fixes", &minutes),
    ] {
        let prefix = id.to_string();
        let mut w = tx
            .copy_in(&format!("COPY lookout.{table} (voyage_id, {cols}) FROM STDIN"))
            .map_err(sql(table))?;
        let mut buf = Vec::with_capacity(text.len() + text.len() / 8);
        for line in text.lines() {
            buf.extend_from_slice(prefix.as_bytes());
            buf.extend_from_slice(line.as_bytes());
            buf.push(b'\n');
        }
        w.write_all(&buf).map_err(|e| FleetError::Library {
            at: at.into(),
            why: format!("pushing voyage {} '{}': {table}: {e} (nothing of it was kept; push again)", v.local_id, v.name),
        })?;
        w.finish().map_err(sql(table))?;
    }
    for f in &v.frames {
        let (w, h) = (f.width as i32, f.height as i32);
        let fid: i64 = tx
            .query_one(
                "INSERT INTO lookout.radar_frames (voyage_id, time_us, lat, lon, cog_deg, metres_per_px, width, height, is_reference, centre, footprint) \
                 VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, ST_GeogFromText($10), ST_GeogFromText($11)) RETURNING id",
                &[
                    &id,
                    &f.time_us,
                    &f.centre.lat_deg,
                    &f.centre.lon_deg,
                    &f.cog_deg,
                    &f.metres_per_px,
                    &w,
                    &h,
                    &v.is_reference,
                    &point_wkt(f.centre),
                    &footprint_wkt(f),
                ],
            )
            .map_err(sql("radar frames"))?
            .get(0);
        tx.execute(
            "INSERT INTO lookout.radar_frame_images (frame_id, bits_deflate) VALUES ($1, $2)",
            &[&fid, &f.bits_deflate],
        )
        .map_err(sql("radar frame images"))?;
    }
    Ok(())
}

/// Pushes the voyages of `db` (all, or `only`) to the server, migrating its schema first when
/// it is older (or absent). `progress(done, total)` after each voyage.
pub fn push(server: &Server, db: &VoyageDb, only: Option<i64>, mut progress: impl FnMut(usize, usize)) -> Result<Vec<PushReport>, FleetError> {
    let ids = match only {
        Some(id) => vec![db.voyage(id)?.id],
        None => db.voyages()?.into_iter().map(|v| v.id).collect(),
    };
    let mut client = server.connect()?;
    if schema::server_version(&mut client, &server.at)? != schema::SCHEMA_VERSION {
        schema::migrate(&mut client, &server.at)?;
    }
    let mut out = Vec::new();
    for (k, id) in ids.iter().enumerate() {
        let rows = read_voyage(db, *id)?;
        let outcome = push_rows(&mut client, &server.at, &rows)?;
        out.push(PushReport {
            local_id: *id,
            name: rows.name.clone(),
            uid: rows.uid(),
            outcome,
            nav_samples: rows.nav_rows,
            monitor_steps: rows.step_rows,
            radar_frames: rows.frames.len(),
        });
        progress(k + 1, ids.len());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn voyage(fixes: Vec<(i64, LatLon)>) -> VoyageRows {
        VoyageRows {
            local_id: 1,
            name: "v".into(),
            kind: "sim".into(),
            scenario: None,
            started_us: 0,
            ended_us: None,
            is_reference: true,
            nav_copy: String::new(),
            nav_rows: 0,
            step_copy: String::new(),
            step_rows: 0,
            fixes,
            frames: Vec::new(),
        }
    }

    #[test]
    fn a_minute_of_fixes_packs_and_unpacks_to_the_same_bits() {
        let t0 = 1_780_000_000_123_456i64;
        let fixes: Vec<(i64, LatLon)> = (0..150)
            .map(|k| (t0 + k * 1_000_003, LatLon::new(37.1 + k as f64 * 1e-7, 126.3 - k as f64 / 3.0e6)))
            .collect();
        let copy = fix_minutes_copy(&voyage(fixes.clone()));
        let lines: Vec<&str> = copy.lines().collect();
        assert_eq!(lines.len(), 3, "150 s of fixes span minutes 0, 1 and 2");
        let mut back = Vec::new();
        for (k, l) in lines.iter().enumerate() {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!((f[0], f[1]), ("", k.to_string().as_str()));
            let hex = f[2].strip_prefix("\\\\x").unwrap();
            let bytes: Vec<u8> = (0..hex.len()).step_by(2).map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap()).collect();
            back.extend(unpack_fixes(&bytes).unwrap());
        }
        assert_eq!(back.len(), fixes.len());
        for (a, b) in back.iter().zip(&fixes) {
            assert!(a.0 == b.0 && a.1.lat_deg.to_bits() == b.1.lat_deg.to_bits() && a.1.lon_deg.to_bits() == b.1.lon_deg.to_bits());
        }
        // what the server sends is checked, not trusted
        assert!(unpack_fixes(&[0u8; 25]).is_none());
        assert_eq!(unpack_fixes(&[]).unwrap().len(), 0);
        assert_eq!(fix_minutes_copy(&voyage(Vec::new())), "");
    }

    #[test]
    fn the_same_voyage_has_the_same_uid_anywhere_and_a_changed_one_another_digest() {
        let a = voyage(vec![(0, LatLon::new(37.0, 126.0))]);
        let mut b = a.clone();
        b.local_id = 7;
        assert_eq!((a.uid(), a.digest()), (b.uid(), b.digest()));
        b.nav_copy.push_str("\t1\n");
        assert_eq!(a.uid(), b.uid());
        assert_ne!(a.digest(), b.digest());
        let mut c = a.clone();
        c.started_us += 1;
        assert_ne!(a.uid(), c.uid());
    }
}
