//! The monitor's files: the fixes it reads (`time_utc,lat,lon,cog_deg,sog_kn`), the per-fix
//! result it writes (DESIGN.md's `monitor` contract), and the voyage report (Step D: every
//! situation of a voyage, from the voyage database, as Markdown and CSV).

use super::{Fix, Language, StepResult};
use crate::core::csvutil::{CsvError, read_table};
use crate::core::geo::LatLon;
use crate::core::sensors::UtcTime;
use crate::core::voyage::{MonitorRow, VoyageDb, VoyageError};
use std::fmt::Write;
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

fn quote(s: &str) -> String {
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

/// Which steps failed on a recorded fix.
fn failed_steps(r: &MonitorRow) -> String {
    let mut v = Vec::new();
    if !r.in_safe_width {
        v.push("safe width");
    }
    if r.eta_ok == Some(false) {
        v.push("ETA");
    }
    if r.in_history_area == Some(false) {
        v.push("history");
    }
    if !r.lookahead_ok && r.in_safe_width {
        v.push("look-ahead");
    }
    v.join(", ")
}

/// A run of fixes with the same failed steps.
struct Situation<'a> {
    first: &'a MonitorRow,
    last: &'a MonitorRow,
    failed: String,
    max_xtd_m: f64,
    fixes: usize,
}

fn situations(rows: &[MonitorRow]) -> Vec<Situation<'_>> {
    let mut out: Vec<Situation> = Vec::new();
    for r in rows {
        let f = failed_steps(r);
        if f.is_empty() {
            continue;
        }
        let xtd = r.xtd_m.unwrap_or(0.0).abs();
        // one situation continues while the same steps fail on consecutive fixes (≤ 5 s apart)
        match out.last_mut() {
            Some(s) if s.failed == f && r.time.seconds_since(s.last.time) <= 5.0 => {
                s.last = r;
                s.max_xtd_m = s.max_xtd_m.max(xtd);
                s.fixes += 1;
            }
            _ => out.push(Situation {
                first: r,
                last: r,
                failed: f,
                max_xtd_m: xtd,
                fixes: 1,
            }),
        }
    }
    out
}

fn pos(p: LatLon) -> String {
    format!("{:.5} {:.5}", p.lat_deg, p.lon_deg)
}

/// The Step D report of one voyage: Markdown and CSV.
pub fn voyage_report(db: &VoyageDb, voyage_id: i64) -> Result<(String, String), VoyageError> {
    let info = db.voyages()?.into_iter().find(|v| v.id == voyage_id).ok_or_else(|| VoyageError::NotAVoyageDb {
        file: db.file().to_path_buf(),
        why: format!("no voyage {voyage_id}"),
    })?;
    let rows = db.monitor_steps(voyage_id)?;
    let alerts = db.alert_events(voyage_id)?;
    let sits = situations(&rows);
    let mut md = String::new();
    let end = info.ended.unwrap_or(info.started);
    let _ = writeln!(md, "# Voyage report: {}\n", info.name);
    let _ = writeln!(
        md,
        "Voyage {} ({}), {} to {} ({:.1} min).\n",
        info.id,
        info.kind,
        info.started.iso(),
        end.iso(),
        end.seconds_since(info.started) / 60.0
    );
    let safe = rows.iter().filter(|r| r.status == "safe").count();
    let _ = writeln!(md, "## Route monitoring (seed 000 Ph1)\n");
    if rows.is_empty() {
        let _ = writeln!(md, "No monitor steps were recorded (no route, or no position).\n");
    } else {
        let pct = |n: usize| 100.0 * n as f64 / rows.len() as f64;
        let count = |f: &dyn Fn(&MonitorRow) -> bool| rows.iter().filter(|r| f(r)).count();
        let (sw, eta, hist, la) = (
            count(&|r| !r.in_safe_width),
            count(&|r| r.eta_ok == Some(false)),
            count(&|r| r.in_history_area == Some(false)),
            count(&|r| !r.lookahead_ok && r.in_safe_width),
        );
        let with_history = count(&|r| r.in_history_area.is_some());
        let _ = writeln!(md, "{} fixes, {:.1} % safe.\n", rows.len(), pct(safe));
        let _ = writeln!(md, "| step | fixes failing | share |\n|---|---|---|");
        let _ = writeln!(md, "| A: safe width | {sw} | {:.1} % |", pct(sw));
        let _ = writeln!(md, "| A: ETA window | {eta} | {:.1} % |", pct(eta));
        if with_history > 0 {
            let _ = writeln!(md, "| B: history area | {hist} | {:.1} % |", pct(hist));
        } else {
            let _ = writeln!(md, "| B: history area | no library | |");
        }
        let _ = writeln!(md, "| C: look-ahead | {la} | {:.1} % |\n", pct(la));
        let max_xtd = rows.iter().filter_map(|r| r.xtd_m).map(f64::abs).fold(0.0, f64::max);
        let _ = writeln!(md, "Largest cross-track distance: {max_xtd:.0} m.\n");
    }
    let _ = writeln!(md, "## Situations\n");
    if sits.is_empty() {
        let _ = writeln!(md, "None: every fix was safe.\n");
    } else {
        let _ = writeln!(
            md,
            "| # | from | to | duration | position | largest XTD | failed | message |\n|---|---|---|---|---|---|---|---|"
        );
        for (i, s) in sits.iter().enumerate() {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.0} s | {} | {:.0} m | {} | {} |",
                i + 1,
                s.first.time.iso(),
                s.last.time.iso(),
                s.last.time.seconds_since(s.first.time) + 1.0,
                pos(s.first.position),
                s.max_xtd_m,
                s.failed,
                s.first.message.replace('|', "/")
            );
        }
        md.push('\n');
    }
    let _ = writeln!(md, "## Alerts (bridge alert management)\n");
    if alerts.is_empty() {
        let _ = writeln!(md, "None.");
    } else {
        let _ = writeln!(
            md,
            "| time | alert | priority | state | change | position | text |\n|---|---|---|---|---|---|---|"
        );
        for a in &alerts {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} |",
                a.time.iso(),
                a.key,
                a.priority,
                a.state,
                a.what,
                a.position.map(pos).unwrap_or_default(),
                a.text.replace('|', "/")
            );
        }
    }
    let mut csv = String::from("record,time_utc,end_utc,lat,lon,item,priority,state,detail\n");
    for s in &sits {
        let _ = writeln!(
            csv,
            "situation,{},{},{:.7},{:.7},{},,,{}",
            s.first.time.iso(),
            s.last.time.iso(),
            s.first.position.lat_deg,
            s.first.position.lon_deg,
            quote(&s.failed),
            quote(&format!("{} fixes; largest XTD {:.0} m; {}", s.fixes, s.max_xtd_m, s.first.message))
        );
    }
    for a in &alerts {
        let _ = writeln!(
            csv,
            "alert,{},,{},{},{},{},{},{}",
            a.time.iso(),
            a.position.map(|p| format!("{:.7}", p.lat_deg)).unwrap_or_default(),
            a.position.map(|p| format!("{:.7}", p.lon_deg)).unwrap_or_default(),
            quote(&a.key),
            a.priority,
            a.state,
            quote(&format!("{}: {}", a.what, a.text))
        );
    }
    Ok((md, csv))
}
