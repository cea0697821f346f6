//! The trainer's drill debrief (seed 000 Ph2, issue: GNSS failure drills): from a recorded drill
//! (`lookout sim`, `gui --record`) — when each GNSS fault began, how long until the alarm, how
//! long until the navigator confirmed a radar fix, how far each fix and the dead reckoning before
//! it were from the truth — and a plot of the true, GNSS, dead-reckoned and radar-fixed tracks.
//!
//! Faults come from the drill's scenario file (as recorded with the voyage); alarms from the
//! recorded alert changes; fixes from the recorded commands and navigation samples; the truth
//! from the simulator's ground truth. Nothing here runs the engine again.

use crate::core::geo::{LatLon, distance_m};
use crate::core::sensors::{Command, UtcTime};
use crate::core::sim::Scenario;
use crate::core::voyage::{AlertRow, VoyageDb, VoyageError, VoyageInfo};
use std::fmt::Write as _;
use std::path::Path;

/// One fault of the drill and how the bridge met it.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultOutcome {
    pub kind: String,
    pub start: UtcTime,
    pub end: UtcTime,
    /// The alerts it must raise, by their key's start ("gnss", "sensor:heading"); `None` for a
    /// fault no alert tells (a log reading low, a stronger stream).
    pub alarm_key: Option<&'static str>,
    /// The first such alert raised at or after the fault began.
    pub alarm: Option<(UtcTime, String)>,
}

/// One confirmed radar fix.
#[derive(Debug, Clone, PartialEq)]
pub struct FixOutcome {
    pub started: Option<UtcTime>,
    pub confirmed: UtcTime,
    /// The fixed position's distance from the truth.
    pub error_m: Option<f64>,
    /// The dead-reckoned position's distance from the truth just before.
    pub dr_error_before_m: Option<f64>,
}

/// Everything the debrief says.
#[derive(Debug, Clone, PartialEq)]
pub struct Debrief {
    pub voyage: VoyageInfo,
    pub faults: Vec<FaultOutcome>,
    pub fixes: Vec<FixOutcome>,
    /// Largest distance of a dead-reckoned position from the truth.
    pub dr_error_max_m: Option<f64>,
    pub track: Vec<(UtcTime, LatLon, String)>,
    pub truth: Vec<(UtcTime, LatLon)>,
    /// The drill's chart: its land and the planned route's corridor (from its scenario).
    pub chart: Option<DrillChart>,
    pub notes: Vec<String>,
}

/// What the debrief's plot draws under the tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct DrillChart {
    pub coastline: std::sync::Arc<crate::core::chart::Coastline>,
    /// The corridor's legs, each as its four corners.
    pub corridor: Vec<[LatLon; 4]>,
}

impl DrillChart {
    fn of(sc: &Scenario) -> DrillChart {
        DrillChart {
            coastline: sc.coastline.clone(),
            corridor: sc.corridor.legs.iter().map(|l| l.corners().map(|c| sc.plane.to_latlon(c))).collect(),
        }
    }
}

impl Debrief {
    /// Each recorded position's distance from the truth: (time, metres, source).
    pub fn errors(&self) -> Vec<(UtcTime, f64, &str)> {
        self.track
            .iter()
            .filter_map(|(t, p, s)| truth_at(&self.truth, *t).map(|q| (*t, distance_m(*p, q), s.as_str())))
            .collect()
    }
}

fn truth_at(truth: &[(UtcTime, LatLon)], t: UtcTime) -> Option<LatLon> {
    let i = truth.partition_point(|(tt, _)| *tt < t);
    let after = truth.get(i);
    let before = i.checked_sub(1).and_then(|j| truth.get(j));
    match (before, after) {
        (Some(a), Some(b)) if b.0 > a.0 && b.0.seconds_since(a.0) <= 10.0 => {
            let k = t.seconds_since(a.0) / b.0.seconds_since(a.0);
            Some(LatLon::new(
                a.1.lat_deg + (b.1.lat_deg - a.1.lat_deg) * k,
                a.1.lon_deg + (b.1.lon_deg - a.1.lon_deg) * k,
            ))
        }
        // no truth either side close by: the nearest sample within 5 s
        _ => [before, after]
            .into_iter()
            .flatten()
            .min_by(|p, q| t.seconds_since(p.0).abs().total_cmp(&t.seconds_since(q.0).abs()))
            .filter(|p| t.seconds_since(p.0).abs() <= 5.0)
            .map(|p| p.1),
    }
}

/// Own ship's track as the engine makes it from the recording's sentences, a sample a second:
/// for a voyage that keeps none (an imported log or capture), so its debrief still has a track.
pub fn replayed_track(path: &std::path::Path, voyage_id: i64) -> anyhow::Result<Vec<(UtcTime, LatLon, String)>> {
    // own ship's track is the sentences': the radar's spokes would only cost time
    let mut replay = crate::core::replay::Replay::open(path, Some(voyage_id))?.without_radar();
    let (first, last) = replay.span();
    let mut track = Vec::new();
    let mut t = first;
    while t <= last {
        t = t.plus_seconds(1.0);
        replay.advance_to(t)?;
        let own = replay.picture().own_ship;
        if let Some(p) = own.position {
            track.push((t, p, own.source.label().to_string()));
        }
    }
    Ok(track)
}

/// The debrief of voyage `voyage_id`.
pub fn debrief(db: &VoyageDb, voyage_id: i64) -> Result<Debrief, VoyageError> {
    let voyage = db.voyage(voyage_id)?;
    let mut notes = Vec::new();
    let truth = db.truth_track(voyage_id)?;
    if truth.is_empty() {
        notes.push("no ground truth in this voyage (not a simulated drill): errors cannot be given".into());
    }
    let track = db.nav_track(voyage_id)?;
    let alerts = db.alert_events(voyage_id)?;
    let (mut faults, chart) = planned_faults(db, voyage_id, &alerts, &mut notes)?;
    // faults the instructor injected during the drill
    for (t, f) in db.injected_faults(voyage_id)? {
        faults.push(FaultOutcome {
            kind: format!("{} (injected)", f.name().replace('_', " ")),
            start: t,
            end: t.plus_seconds(f.duration_min() * 60.0),
            // a GNSS fault's alarm, a failed sensor's; a sea or log error raises none
            alarm_key: f.alarm(),
            alarm: f.alarm().and_then(|key| first_alarm(&alerts, key, t)),
        });
    }
    faults.sort_by_key(|f| f.start);
    let fixes = fix_outcomes(&db.commands(voyage_id)?, &track, &truth);
    let dr_error_max_m = track
        .iter()
        .filter(|(_, _, s)| s == "DR")
        .filter_map(|(t, p, _)| truth_at(&truth, *t).map(|q| distance_m(*p, q)))
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
    Ok(Debrief {
        voyage,
        faults,
        fixes,
        dr_error_max_m,
        track,
        truth,
        chart,
        notes,
    })
}

/// The first alert whose key starts with `key` raised at or after `t`: its time and text.
fn first_alarm(alerts: &[AlertRow], key: &str, t: UtcTime) -> Option<(UtcTime, String)> {
    alerts
        .iter()
        .filter(|a| a.key.starts_with(key) && a.what == "raised" && a.time >= t)
        .min_by_key(|a| a.time)
        .map(|a| (a.time, a.text.clone()))
}

/// The faults the drill's scenario planned, each with the alarm it raised, and its chart.
fn planned_faults(db: &VoyageDb, voyage_id: i64, alerts: &[AlertRow], notes: &mut Vec<String>) -> Result<(Vec<FaultOutcome>, Option<DrillChart>), VoyageError> {
    let Some(path) = db.scenario_of(voyage_id)? else {
        notes.push("no scenario recorded with the voyage: its planned fault times are unknown".into());
        return Ok((Vec::new(), None));
    };
    let sc = match Scenario::load(Path::new(&path)) {
        Ok(sc) => sc,
        Err(e) => {
            notes.push(format!("the drill's scenario could not be read ({e}): its fault times are unknown"));
            return Ok((Vec::new(), None));
        }
    };
    // the log's, the gyro's and the sea's faults are shown with their times, and a failed
    // sensor's alert
    let faults = crate::core::truth::fault_windows(sc.start, &sc.gnss_faults, &sc.sensor_faults)
        .into_iter()
        .map(|w| FaultOutcome {
            alarm_key: w.alarm,
            alarm: w.alarm.and_then(|key| first_alarm(alerts, key, w.start)),
            kind: w.name,
            start: w.start,
            end: w.end,
        })
        .collect();
    Ok((faults, Some(DrillChart::of(&sc))))
}

/// Each confirmed radar fix: when it was started and confirmed, its error and the dead
/// reckoning's error just before it.
fn fix_outcomes(commands: &[(UtcTime, Command)], track: &[(UtcTime, LatLon, String)], truth: &[(UtcTime, LatLon)]) -> Vec<FixOutcome> {
    let mut fixes = Vec::new();
    let mut started = None;
    for (t, c) in commands {
        match c {
            Command::StartRadarFix => started = Some(*t),
            Command::ConfirmRadarFix => {
                let fixed = track.iter().find(|(tt, _, s)| *tt >= *t && s.starts_with("RADAR FIX"));
                let dr = track.iter().rev().find(|(tt, _, s)| *tt <= *t && s == "DR");
                let err = |p: Option<&(UtcTime, LatLon, String)>| p.and_then(|(tt, p, _)| truth_at(truth, *tt).map(|q| distance_m(*p, q)));
                fixes.push(FixOutcome {
                    started: started.take(),
                    confirmed: *t,
                    error_m: err(fixed),
                    dr_error_before_m: err(dr),
                });
            }
            Command::CancelRadarFix => started = None,
            _ => {}
        }
    }
    fixes
}

impl Debrief {
    /// The debrief as Markdown.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        let v = &self.voyage;
        let _ = writeln!(md, "# Drill debrief: {}\n", v.name);
        let _ = writeln!(md, "Voyage {} ({}), from {}.\n", v.id, v.kind, v.started.iso());
        let _ = writeln!(md, "## Faults and alarms\n");
        if self.faults.is_empty() {
            let _ = writeln!(md, "No fault in the drill.\n");
        } else {
            let _ = writeln!(md, "| fault | began | ended | alarm | time to alarm |\n|---|---|---|---|---|");
            for f in &self.faults {
                let (alarm, delay) = match &f.alarm {
                    Some((t, text)) => (text.clone(), format!("{:.1} s", t.seconds_since(f.start))),
                    None if f.alarm_key.is_none() => ("— (no alert tells it)".into(), "—".into()),
                    None => ("none".into(), "—".into()),
                };
                let _ = writeln!(md, "| {} | {} | {} | {alarm} | {delay} |", f.kind, f.start.iso(), f.end.iso());
            }
            md.push('\n');
        }
        let _ = writeln!(md, "## Radar fixes\n");
        if self.fixes.is_empty() {
            let _ = writeln!(md, "No radar fix was confirmed.\n");
        } else {
            let gnss = self.faults.iter().filter(|f| f.alarm_key == Some("gnss"));
            let alarm = gnss.filter_map(|f| f.alarm.as_ref().map(|a| a.0)).min();
            let _ = writeln!(
                md,
                "| confirmed | after the alarm | matching took | fix error | DR error just before |\n|---|---|---|---|---|"
            );
            let m = |v: Option<f64>| v.map(|x| format!("{x:.0} m")).unwrap_or_else(|| "—".into());
            for f in &self.fixes {
                let after = alarm
                    .map(|a| format!("{:.1} min", f.confirmed.seconds_since(a) / 60.0))
                    .unwrap_or_else(|| "—".into());
                let took = f
                    .started
                    .map(|s| format!("{:.1} s", f.confirmed.seconds_since(s)))
                    .unwrap_or_else(|| "—".into());
                let _ = writeln!(
                    md,
                    "| {} | {after} | {took} | {} | {} |",
                    f.confirmed.iso(),
                    m(f.error_m),
                    m(f.dr_error_before_m)
                );
            }
            md.push('\n');
        }
        if let Some(d) = self.dr_error_max_m {
            let _ = writeln!(md, "Largest dead-reckoning error: {d:.0} m.\n");
        }
        let errors = self.errors();
        if !errors.is_empty() {
            let _ = writeln!(
                md,
                "## Position error against the truth\n\n| source | seconds | median | 95 % | largest |\n|---|---|---|---|---|"
            );
            for source in ["GNSS", "DR", "RADAR FIX + DR"] {
                let mut e: Vec<f64> = errors.iter().filter(|e| e.2 == source).map(|e| e.1).collect();
                if e.is_empty() {
                    continue;
                }
                e.sort_by(f64::total_cmp);
                let q = |f: f64| e[((e.len() - 1) as f64 * f).round() as usize];
                let _ = writeln!(md, "| {source} | {} | {:.0} m | {:.0} m | {:.0} m |", e.len(), q(0.5), q(0.95), q(1.0));
            }
            md.push('\n');
        }
        for n in &self.notes {
            let _ = writeln!(md, "Note: {n}.\n");
        }
        md
    }
}

mod plot;
