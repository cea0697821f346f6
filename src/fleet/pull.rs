//! `lookout library pull`: the voyages of a route from the server into a local voyage database,
//! the ship's own library for when it is offline.
//!
//! The voyages of a route are those that departed within [`DEPARTURE_RADIUS_M`] of its first
//! waypoint and ended within [`PASSED_RADIUS_M`] of the route (a voyage that was stopped
//! early ends on it too). With `near`, only those whose track passed within the radius of the
//! place, and only the radar frames centred within it. The file is written beside its place and
//! renamed into it, so an interrupted pull leaves the old cache as it was.

use super::push::{NAV_COLUMNS, STEP_COLUMNS};
use super::query::{DEPARTURE_RADIUS_M, PASSED_RADIUS_M};
use super::{FleetError, Server, schema};
use crate::core::geo::LatLon;
use crate::core::route::Route;
use crate::core::voyage::VoyageDb;
use postgres::types::Type;
use rusqlite::types::Value;
use std::path::Path;

/// What a pull brought.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PullReport {
    pub voyages: usize,
    pub nav_samples: usize,
    pub monitor_steps: usize,
    pub radar_frames: usize,
}

/// A place and a radius, metres.
#[derive(Debug, Clone, Copy)]
pub struct Near {
    pub centre: LatLon,
    pub radius_m: f64,
}

fn line_wkt(route: &Route) -> String {
    let coords: Vec<String> = route
        .waypoints
        .iter()
        .map(|w| format!("{} {}", w.position.lon_deg, w.position.lat_deg))
        .collect();
    if coords.len() == 1 {
        return format!("SRID=4326;POINT({})", coords[0]);
    }
    format!("SRID=4326;LINESTRING({})", coords.join(","))
}

/// One column of a server row as SQLite takes it.
fn value(row: &postgres::Row, k: usize) -> Value {
    let t = row.columns()[k].type_();
    let v = if *t == Type::FLOAT8 {
        row.get::<_, Option<f64>>(k).map(Value::Real)
    } else if *t == Type::INT8 {
        row.get::<_, Option<i64>>(k).map(Value::Integer)
    } else if *t == Type::INT4 {
        row.get::<_, Option<i32>>(k).map(|i| Value::Integer(i as i64))
    } else if *t == Type::BOOL {
        row.get::<_, Option<bool>>(k).map(|b| Value::Integer(b as i64))
    } else if *t == Type::BYTEA {
        row.get::<_, Option<Vec<u8>>>(k).map(Value::Blob)
    } else {
        row.get::<_, Option<String>>(k).map(Value::Text)
    };
    v.unwrap_or(Value::Null)
}

fn insert_rows(tx: &rusqlite::Transaction, table: &str, cols: &str, voyage_id: i64, rows: &[postgres::Row]) -> rusqlite::Result<()> {
    let n = cols.split(',').count();
    let marks: Vec<String> = (0..=n).map(|k| format!("?{}", k + 1)).collect();
    let mut st = tx.prepare(&format!("INSERT INTO {table} (voyage_id, {cols}) VALUES ({})", marks.join(", ")))?;
    for r in rows {
        let mut vals = vec![Value::Integer(voyage_id)];
        vals.extend((0..n).map(|k| value(r, k)));
        st.execute(rusqlite::params_from_iter(vals))?;
    }
    Ok(())
}

/// Why a voyage could not be pulled: the server's side or the local file's.
enum Pulled {
    Server(FleetError),
    Local(rusqlite::Error),
}

/// One voyage (server row `v`) with its samples, steps and frames into the local transaction.
fn pull_voyage(
    c: &mut postgres::Client,
    at: &str,
    tx: &rusqlite::Transaction,
    v: &postgres::Row,
    near: Option<Near>,
    report: &mut PullReport,
) -> Result<(), Pulled> {
    let (nlon, nlat, nr) = near.map_or((0.0, 0.0, -1.0), |n| (n.centre.lon_deg, n.centre.lat_deg, n.radius_m));
    let server_id: i64 = v.get(0);
    tx.execute(
        "INSERT INTO voyages (name, kind, scenario, started_us, ended_us, is_reference) VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
        rusqlite::params![
            v.get::<_, String>(1),
            v.get::<_, String>(2),
            v.get::<_, Option<String>>(3),
            v.get::<_, i64>(4),
            v.get::<_, Option<i64>>(5),
            v.get::<_, bool>(6) as i64
        ],
    )
    .map_err(Pulled::Local)?;
    let local = tx.last_insert_rowid();
    for (table, cols) in [("nav_samples", NAV_COLUMNS), ("monitor_steps", STEP_COLUMNS)] {
        let rows = c
            .query(
                &format!("SELECT {cols} FROM lookout.{table} WHERE voyage_id = $1 ORDER BY time_us"),
                &[&server_id],
            )
            .map_err(|e| Pulled::Server(FleetError::sql(at, table)(e)))?;
        insert_rows(tx, table, cols, local, &rows).map_err(Pulled::Local)?;
        match table {
            "nav_samples" => report.nav_samples += rows.len(),
            _ => report.monitor_steps += rows.len(),
        }
    }
    let frames = c
        .query(
            "SELECT f.time_us, f.lat, f.lon, f.cog_deg, f.metres_per_px, f.width, f.height, i.bits_deflate \
             FROM lookout.radar_frames f JOIN lookout.radar_frame_images i ON i.frame_id = f.id \
             WHERE f.voyage_id = $1 AND ($4::float8 < 0 OR ST_DWithin(f.centre, ST_MakePoint($2, $3)::geography, $4, false)) ORDER BY f.id",
            &[&server_id, &nlon, &nlat, &nr],
        )
        .map_err(|e| Pulled::Server(FleetError::sql(at, "radar frames")(e)))?;
    insert_rows(
        tx,
        "radar_frames",
        "time_us, lat, lon, cog_deg, metres_per_px, width, height, bits_deflate",
        local,
        &frames,
    )
    .map_err(Pulled::Local)?;
    report.radar_frames += frames.len();
    report.voyages += 1;
    Ok(())
}

/// Fills `out` (replaced whole) with the route's voyages from the server.
pub fn pull(server: &Server, route: &Route, near: Option<Near>, out: &Path) -> Result<PullReport, FleetError> {
    let at = server.at.clone();
    let mut c = server.connect()?;
    schema::check(&mut c, &at)?;
    let start = route
        .waypoints
        .first()
        .ok_or_else(|| FleetError::Said(format!("{}: the route has no waypoints", route.name)))?
        .position;
    let (nlon, nlat, nr) = near.map_or((0.0, 0.0, -1.0), |n| (n.centre.lon_deg, n.centre.lat_deg, n.radius_m));
    let voyages = c
        .query(
            "SELECT v.id, v.name, v.kind, v.scenario, v.started_us, v.ended_us, v.is_reference FROM lookout.voyages v \
             WHERE ST_DWithin(v.departure, ST_MakePoint($1, $2)::geography, $3, false) \
               AND ST_DWithin(ST_EndPoint(v.track::geometry)::geography, ST_GeogFromText($4), $5, false) \
               AND ($8::float8 < 0 OR ST_DWithin(v.track, ST_MakePoint($6, $7)::geography, $8, false)) \
             ORDER BY v.id",
            &[
                &start.lon_deg,
                &start.lat_deg,
                &DEPARTURE_RADIUS_M,
                &line_wkt(route),
                &PASSED_RADIUS_M,
                &nlon,
                &nlat,
                &nr,
            ],
        )
        .map_err(FleetError::sql(&at, "the route's voyages"))?;
    let tmp = out.with_extension(format!("pulling-{}", std::process::id()));
    let _ = std::fs::remove_file(&tmp);
    let mut report = PullReport::default();
    {
        let mut db = VoyageDb::create(&tmp)?;
        let file = tmp.clone();
        let lite = |source| FleetError::Voyage(crate::core::voyage::sqlite_error(&file, source));
        let tx = db.connection_mut().transaction().map_err(lite)?;
        for v in &voyages {
            pull_voyage(&mut c, &at, &tx, v, near, &mut report).map_err(|e| match e {
                Pulled::Server(e) => e,
                Pulled::Local(source) => lite(source),
            })?;
        }
        tx.commit().map_err(lite)?;
        db.checkpoint()?;
    }
    std::fs::rename(&tmp, out).map_err(|e| FleetError::Said(format!("{}: cannot move the pulled library into place: {e}", out.display())))?;
    Ok(report)
}
