//! The monitor's files: the fixes it reads (`time_utc,lat,lon,cog_deg,sog_kn`) and the per-fix
//! result it writes (DESIGN.md's `monitor` contract). The voyage report built from a recorded
//! voyage is `crate::core::report`'s.

use super::{Fix, Language, StepResult};
use crate::core::csvutil::{CsvError, read_table};
use crate::core::geo::LatLon;
use crate::core::sensors::UtcTime;
use std::path::Path;

/// Reads X.csv. A bad row is an error naming file, line and field.
pub fn read_fixes(path: &Path) -> Result<Vec<Fix>, CsvError> {
    let (table, cols) = read_table(path, &["time_utc", "lat", "lon", "cog_deg", "sog_kn"])?;
    let mut fixes: Vec<Fix> = Vec::with_capacity(table.rows.len());
    for row in &table.rows {
        let bad = |what: String| CsvError::Bad {
            file: table.file.clone(),
            line: row.0,
            what,
        };
        let t = row.1.get(cols[0]).map(String::as_str).unwrap_or("");
        let time = UtcTime::parse_iso(t).ok_or_else(|| bad(format!("time_utc: expected an ISO 8601 time, found '{t}'")))?;
        let position = LatLon::new(table.num(row, cols[1])?, table.num(row, cols[2])?);
        if !position.is_valid() {
            return Err(bad(format!("lat/lon {} {}: out of range", position.lat_deg, position.lon_deg)));
        }
        let (cog_deg, sog_kn) = (table.num(row, cols[3])?, table.num(row, cols[4])?);
        if !(0.0..=360.0).contains(&cog_deg) || !(0.0..=100.0).contains(&sog_kn) {
            return Err(bad(format!("cog_deg {cog_deg} / sog_kn {sog_kn}: expected 0 … 360° and 0 … 100 kn")));
        }
        if fixes.last().is_some_and(|f| f.time > time) {
            return Err(bad(format!("time_utc {t} is earlier than the row before")));
        }
        fixes.push(Fix {
            time,
            position,
            cog_deg,
            sog_kn,
        });
    }
    Ok(fixes)
}

pub const STEP_CSV_HEADER: &str = "time_utc,xtd_m,in_safe_width,eta_ok,in_history_area,lookahead_ok,status,message,lat,lon,schedule_offset_s,leaves_in_s,horizon_min,in_quadrilateral,in_band";

fn opt_bool(b: Option<bool>) -> &'static str {
    match b {
        Some(true) => "true",
        Some(false) => "false",
        None => "",
    }
}

pub fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One A.csv row.
pub fn step_csv_row(r: &StepResult, lang: Language) -> String {
    let h = r.history.as_ref();
    format!(
        "{},{},{},{},{},{},{},{},{:.7},{:.7},{},{},{:.0},{},{}",
        r.fix.time.iso(),
        r.route.map(|p| format!("{:.1}", p.xtd_m)).unwrap_or_default(),
        r.in_safe_width,
        opt_bool(r.eta.ok),
        opt_bool(h.map(|h| h.in_area)),
        r.lookahead.ok,
        r.status.as_str(),
        quote(&r.message_text(lang)),
        r.fix.position.lat_deg,
        r.fix.position.lon_deg,
        r.eta.schedule_offset_s.map(|s| format!("{s:.0}")).unwrap_or_default(),
        r.lookahead.leaves_in_s.map(|s| format!("{s:.0}")).unwrap_or_default(),
        r.lookahead.horizon_s / 60.0,
        opt_bool(h.map(|h| h.in_quadrilateral)),
        opt_bool(h.and_then(|h| h.in_band)),
    )
}
