//! The voyage report (seed 000 Ph1 Step D): every situation and alert of a recorded voyage, from
//! the voyage database, as Markdown and CSV.

use crate::core::geo::LatLon;
use crate::core::monitor::report::quote;
use crate::core::voyage::{AlertRow, MonitorRow, VoyageDb, VoyageError, VoyageInfo};
use std::fmt::Write;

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
    let info = db.voyage(voyage_id)?;
    let rows = db.monitor_steps(voyage_id)?;
    let alerts = db.alert_events(voyage_id)?;
    let sits = situations(&rows);
    let mut md = String::new();
    header_md(&mut md, &info);
    monitoring_md(&mut md, &rows);
    situations_md(&mut md, &sits, rows.len());
    alerts_md(&mut md, &alerts);
    Ok((md, report_csv(&sits, &alerts)))
}

fn header_md(md: &mut String, info: &VoyageInfo) {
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
}

fn monitoring_md(md: &mut String, rows: &[MonitorRow]) {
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
}

fn situations_md(md: &mut String, sits: &[Situation<'_>], fixes: usize) {
    let _ = writeln!(md, "## Situations\n");
    if fixes == 0 {
        let _ = writeln!(md, "None: no fix was monitored.\n");
    } else if sits.is_empty() {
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
}

fn alerts_md(md: &mut String, alerts: &[AlertRow]) {
    let _ = writeln!(md, "## Alerts (bridge alert management)\n");
    if alerts.is_empty() {
        let _ = writeln!(md, "None.");
    } else {
        let _ = writeln!(
            md,
            "| time | alert | priority | state | change | position | text |\n|---|---|---|---|---|---|---|"
        );
        for a in alerts {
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
}

fn report_csv(sits: &[Situation<'_>], alerts: &[AlertRow]) -> String {
    let mut csv = String::from("record,time_utc,end_utc,lat,lon,item,priority,state,detail\n");
    for s in sits {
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
    for a in alerts {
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
    csv
}
