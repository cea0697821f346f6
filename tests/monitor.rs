//! Route monitoring on simulated voyages with ground truth (seed 000 Ph1 A–D): a ship drifting
//! out of its corridor, early and late ships, and the area earlier voyages kept to.

use crate::util::demo_scenario;
use lookout::core::drill::Drill;
use lookout::core::geo::LatLon;
use lookout::core::library::{LibrarySpread, load_history, record_voyage, reference_scenario};
use lookout::core::monitor::{Fix, HistoryLibrary, HistoryMethod, Monitor, MonitorConfig, RouteIndex, StepResult};
use lookout::core::sensors::UtcTime;
use lookout::core::sim::{Scenario, SteeringFaultSpec};
use lookout::core::voyage::VoyageDb;
use std::sync::{Arc, OnceLock};

fn demo() -> Scenario {
    Scenario::load(&demo_scenario()).unwrap()
}

/// Runs a drill without radar for `minutes`, returning each monitor step, the true positions
/// (one per GNSS fix) and the alerts raised (time, key).
pub(crate) fn sail(sc: Scenario, minutes: f64) -> (Vec<StepResult>, Vec<(UtcTime, LatLon)>, Vec<(UtcTime, String)>) {
    let mut d = Drill::new(sc);
    d.sim_mut().set_radar(false);
    let truth_log = crate::util::TruthLog::default();
    d.add_sink(Box::new(truth_log.clone()));
    let (mut steps, mut raised) = (Vec::new(), Vec::new());
    let mut seq = 0;
    for _ in 0..(minutes * 60.0) as usize {
        d.run(1.0);
        for e in d.engine().alert_events_since(seq) {
            seq = e.seq + 1;
            if e.what == "raised" {
                raised.push((e.time, e.key.to_string()));
            }
        }
        if let Some(r) = d.engine().picture().monitor.and_then(|m| m.last) {
            if steps.last().is_none_or(|l: &StepResult| l.fix.time < r.fix.time) {
                steps.push(r);
            }
        }
    }
    let truth = truth_log.take().into_iter().map(|t| (t.time, t.own_latlon)).collect();
    (steps, truth, raised)
}

#[test]
fn a_drifting_ship_is_flagged_at_the_edge_and_predicted_minutes_before() {
    let mut sc = demo();
    // a precise receiver, so "within one fix" is about the monitor and not GNSS noise
    sc.gnss.sigma_m = 0.3;
    sc.gnss.white_m = 0.1;
    // on the open-water leg (WP4 → WP5, 0.4 NM each side) the autopilot holds 8° off the leg
    sc.own_ship.steering_fault = Some(SteeringFaultSpec {
        at_min: 53.0,
        course_offset_deg: 8.0,
    });
    let index = RouteIndex::new(&sc.route);
    let (steps, truth, raised) = sail(sc, 75.0);
    let crossed = truth
        .iter()
        .find(|(t, p)| t.seconds_since(truth[0].0) > 53.0 * 60.0 && !index.contains(*p))
        .map(|(t, _)| *t)
        .expect("the ship leaves the corridor");
    let flagged = steps.iter().find(|r| !r.in_safe_width).expect("flagged").fix.time;
    let late_s = flagged.seconds_since(crossed);
    assert!((-1.0..=1.0).contains(&late_s), "flagged {late_s:+.1} s after the true crossing");
    // no alert before the fault (a step or two in a turn may point the prediction off the new
    // leg; the look-ahead alert's persistence is for that)
    let fault = truth[0].0.plus_seconds(53.0 * 60.0);
    let before: Vec<_> = raised.iter().filter(|(t, _)| *t < fault).collect();
    assert!(before.is_empty(), "false alerts before the fault: {before:?}");
    let steps_flagged = steps.iter().filter(|r| r.fix.time < fault && r.status.as_str() != "safe").count();
    // and the alerts after it are the route's: safe width and look-ahead
    assert!(
        raised.iter().any(|(_, k)| k == "route:lookahead") && raised.iter().any(|(_, k)| k == "route:safe_width"),
        "{raised:?}"
    );
    // the look-ahead saw it coming: predicted for 20 s running (the alert's persistence) at least
    // 5 min before the crossing
    let mut run = 0;
    let mut predicted = None;
    for r in steps.iter().filter(|r| r.fix.time >= fault) {
        run = if !r.lookahead.ok && r.in_safe_width { run + 1 } else { 0 };
        if run == 20 {
            predicted = Some(r.fix.time);
            break;
        }
    }
    let ahead_s = crossed.seconds_since(predicted.expect("look-ahead flagged"));
    assert!(ahead_s >= 5.0 * 60.0, "look-ahead alert only {:.1} min before", ahead_s / 60.0);
    eprintln!(
        "drift: flagged {late_s:+.1} s from the true crossing; look-ahead alert {:.1} min before; {steps_flagged} single steps flagged before the fault, no alert",
        ahead_s / 60.0
    );
}

#[test]
fn early_and_late_ships_trip_the_eta_check() {
    for (offset_min, name) in [(-20.0, "early"), (0.0, "on time"), (20.0, "late")] {
        let mut sc = demo();
        sc.start = sc.start.plus_seconds(offset_min * 60.0);
        let (steps, _, raised) = sail(sc, 45.0);
        let tripped = steps.iter().filter(|r| r.eta.ok == Some(false)).count();
        let offsets: Vec<f64> = steps.iter().filter_map(|r| r.eta.schedule_offset_s).collect();
        let mean_offset_min = offsets.iter().sum::<f64>() / offsets.len() as f64 / 60.0;
        eprintln!(
            "{name}: ETA check tripped on {tripped} of {} fixes; mean schedule offset {mean_offset_min:+.1} min",
            steps.len()
        );
        if offset_min == 0.0 {
            assert_eq!(tripped, 0, "an on-time ship tripped the ETA check");
            assert!(raised.is_empty(), "alerts on a normal voyage: {raised:?}");
            assert!(mean_offset_min.abs() < 1.5, "{mean_offset_min}");
        } else {
            assert!(tripped > steps.len() / 4, "{name}: tripped only {tripped} of {}", steps.len());
            assert!((mean_offset_min - offset_min).abs() < 2.0, "{name}: offset {mean_offset_min}");
            // the message says by how much
            let r = steps.iter().find(|r| r.eta.ok == Some(false)).unwrap();
            assert!(r.message_text(Default::default()).contains(if offset_min < 0.0 { "early" } else { "late" }));
            assert!(raised.iter().any(|(_, k)| k == "route:eta"), "{raised:?}");
        }
    }
}

const HISTORY_MINUTES: f64 = 60.0;

/// Ten normal voyages and one 300 m off the usual track, recorded to a database.
fn voyages() -> &'static (tempfile::TempDir, Vec<Vec<(f64, LatLon)>>, Vec<(f64, LatLon)>) {
    static V: OnceLock<(tempfile::TempDir, Vec<Vec<(f64, LatLon)>>, Vec<(f64, LatLon)>)> = OnceLock::new();
    V.get_or_init(|| {
        let sc = demo();
        let dir = tempfile::tempdir().unwrap();
        let mut db = VoyageDb::create(&dir.path().join("library.db")).unwrap();
        let spread = LibrarySpread::default();
        for k in 0..10 {
            record_voyage(reference_scenario(&sc, &spread, k), &mut db, "sim", true, Some(HISTORY_MINUTES)).unwrap();
        }
        let mut off = reference_scenario(&sc, &spread, 10);
        off.own_ship.track_offset_m = 300.0;
        let off_id = record_voyage(off, &mut db, "sim", false, Some(HISTORY_MINUTES)).unwrap();
        let lib = load_history(&db).unwrap();
        assert_eq!(lib.voyages.len(), 10);
        let normal = lib
            .voyages
            .iter()
            .map(|v| {
                v.elapsed_s
                    .iter()
                    .cloned()
                    .zip(v.lat_deg.iter().zip(&v.lon_deg).map(|(a, b)| LatLon::new(*a, *b)))
                    .collect()
            })
            .collect();
        db.set_reference(off_id, true).unwrap();
        let all = load_history(&db).unwrap();
        let v = &all.voyages[10];
        let deviating = v
            .elapsed_s
            .iter()
            .cloned()
            .zip(v.lat_deg.iter().zip(&v.lon_deg).map(|(a, b)| LatLon::new(*a, *b)))
            .collect();
        (dir, normal, deviating)
    })
}

/// Fraction of a voyage's fixes (after the first 5 minutes, leaving the pier) that Step B puts
/// outside the area built from `library`.
fn outside_fraction(route: &Arc<lookout::core::route::Route>, library: HistoryLibrary, method: HistoryMethod, fixes: &[(f64, LatLon)]) -> f64 {
    let mut m = Monitor::new(
        route.clone(),
        MonitorConfig {
            history_method: method,
            ..MonitorConfig::default()
        },
    )
    .with_history(library);
    let t0 = UtcTime::parse_iso("2026-06-01T00:30:00Z").unwrap();
    m.set_departure(t0);
    let mut n = 0;
    let mut out = 0;
    // the library ends at HISTORY_MINUTES: near its end the window would reach past it
    for &(t, p) in fixes.iter().filter(|(t, _)| (300.0..=HISTORY_MINUTES * 60.0 - 60.0).contains(t)) {
        let r = m.step(Fix {
            time: t0.plus_seconds(t),
            position: p,
            cog_deg: 0.0,
            sog_kn: 0.0,
        });
        let h = r.history.expect("history at this time");
        n += 1;
        out += !h.in_area as usize;
    }
    out as f64 / n as f64
}

/// The paper's quadrilateral against Lookout's route band, on the same ten voyages: each normal
/// voyage against a library of the other nine, and the 300 m voyage against all ten.
#[test]
fn history_area_flags_the_300_m_voyage_and_not_the_normal_ones() {
    let (_dir, normal, deviating) = voyages();
    let route = demo().route.clone();
    let library_without = |skip: Option<usize>| {
        let mut lib = HistoryLibrary::default();
        for (k, v) in normal.iter().enumerate().filter(|(k, _)| Some(*k) != skip) {
            lib.push(&format!("v{k}"), v.iter().cloned());
        }
        lib
    };
    let mut table =
        String::from("| area | normal voyages: fixes outside (worst voyage) | normal voyages flagged | 300 m voyage: fixes outside |\n|---|---|---|---|\n");
    for method in [HistoryMethod::Quadrilateral, HistoryMethod::RouteBand] {
        let normal_out: Vec<f64> = (0..normal.len())
            .map(|k| outside_fraction(&route, library_without(Some(k)), method, &normal[k]))
            .collect();
        let mean = normal_out.iter().sum::<f64>() / normal_out.len() as f64;
        let worst = normal_out.iter().cloned().fold(0.0, f64::max);
        let flagged = normal_out.iter().filter(|&&f| f > 0.0).count();
        let dev = outside_fraction(&route, library_without(None), method, deviating);
        table += &format!(
            "| {method:?} | {:.1} % ({:.1} %) | {flagged} of {} | {:.1} % |\n",
            mean * 100.0,
            worst * 100.0,
            normal.len(),
            dev * 100.0
        );
        if method == HistoryMethod::RouteBand {
            assert_eq!(flagged, 0, "route band flags normal voyages: {normal_out:?}");
            assert!(dev > 0.9, "route band misses the 300 m voyage: {:.1} % outside", dev * 100.0);
        } else {
            // the paper's area catches the deviating voyage too, at the cost of false alarms
            assert!(dev > 0.9, "quadrilateral misses the 300 m voyage: {:.1} %", dev * 100.0);
        }
    }
    eprintln!("{table}");
}
