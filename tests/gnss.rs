//! GNSS integrity on the demo drill with the trainer's faults (seed 000 Ph2 starts here), and on
//! real NMEA logs.

use crate::util::{demo_scenario, root};
use lookout::core::drill::Drill;
use lookout::core::engine::{Engine, PositionSource};
use lookout::core::sensors::{SensorEvent, UtcTime};
use lookout::core::sim::Scenario;
use lookout::core::truth::GnssFault;

/// Sails the drill without radar; returns the alerts raised (time since start, key) and the
/// worst distance between the engine's position and the truth while dead reckoning.
fn sail(seed: u64, faults: Vec<GnssFault>, minutes: f64) -> (Vec<(f64, String)>, f64, usize) {
    sail_eddies(seed, faults, minutes, None)
}

/// [`sail`] with the stream's eddies set to `eddy_fraction` of the rate (`None`: the scenario's).
fn sail_eddies(seed: u64, faults: Vec<GnssFault>, minutes: f64, eddy_fraction: Option<f64>) -> (Vec<(f64, String)>, f64, usize) {
    let mut sc = Scenario::load(&demo_scenario()).unwrap();
    sc.seed = seed;
    if let Some(e) = eddy_fraction {
        sc.eddy_fraction = e;
    }
    sc.gnss_faults = faults;
    let start = sc.start;
    let plane = sc.plane;
    let mut d = Drill::new(sc);
    d.sim_mut().set_radar(false);
    let (mut raised, mut seq, mut worst_dr, mut dr_seconds) = (Vec::new(), 0, 0.0f64, 0);
    for _ in 0..(minutes * 60.0) as usize {
        d.run(1.0);
        for e in d.engine().alert_events_since(seq) {
            seq = e.seq + 1;
            if e.what == "raised" && e.key.is_gnss() {
                raised.push((e.time.seconds_since(start), e.key.to_string()));
            }
        }
        let pic = d.engine().picture();
        if pic.own_ship.source == PositionSource::DeadReckoning {
            let truth = d.sim().truth().own.position;
            worst_dr = worst_dr.max((plane.to_local(pic.own_ship.position.unwrap()) - truth).norm_m());
            dr_seconds += 1;
        }
    }
    (raised, worst_dr, dr_seconds)
}

#[test]
fn jamming_raises_the_alarm_within_five_seconds_and_dead_reckons() {
    for seed in [1, 2, 3] {
        let (raised, worst_dr_m, dr_s) = sail(seed, vec![GnssFault::jamming(20.0, 20.0)], 41.0);
        let lost = raised.iter().find(|(_, k)| k == "gnss:lost").expect("loss alarm");
        assert!((1200.0..=1205.0).contains(&lost.0), "seed {seed}: alarm at {:.1} s", lost.0);
        // the jamming signature (C/N0 falling on every satellite) comes before the loss of lock
        let jam = raised.iter().find(|(_, k)| k == "gnss:jamming").expect("jamming warning");
        assert!(
            (1200.0..=lost.0).contains(&jam.0),
            "seed {seed}: jamming warning at {:.1} s, loss at {:.1} s",
            jam.0,
            lost.0
        );
        assert!(raised.iter().all(|(t, _)| *t >= 1200.0), "seed {seed}: alarm before the jamming: {raised:?}");
        assert!(dr_s >= 1195, "dead reckoning for {dr_s} s");
        eprintln!(
            "seed {seed}: jamming warning {:.1} s, loss alarm {:.1} s after jamming began; DR error after 20 min {worst_dr_m:.0} m",
            jam.0 - 1200.0,
            lost.0 - 1200.0
        );
    }
}

/// The demo drill with seed `seed`, GNSS jammed from minute 20 for 20 minutes and the sensor
/// `faults`, sailed without radar to the start of the jamming; and its plane.
fn jammed_from_minute_20(seed: u64, faults: Vec<lookout::core::truth::SensorFault>) -> (Drill, lookout::core::geo::LocalPlane) {
    let mut sc = Scenario::load(&demo_scenario()).unwrap();
    sc.seed = seed;
    sc.gnss_faults = vec![GnssFault::jamming(20.0, 20.0)];
    sc.sensor_faults = faults;
    let plane = sc.plane;
    let mut d = Drill::new(sc);
    d.sim_mut().set_radar(false);
    d.run(20.0 * 60.0);
    (d, plane)
}

/// The jamming drill over 20 seeds (each with its own gyro, log and sea noise; the same tide):
/// how far dead reckoning is off after 16 minutes, and whether the 95 % circle the display draws
/// holds the truth in 95 % of the seconds of dead reckoning.
#[test]
fn jamming_drill_dead_reckoning_is_honest_over_20_seeds() {
    let (mut at_16_min, mut inside, mut seconds, mut circle_at_16) = (Vec::new(), 0usize, 0usize, Vec::new());
    for seed in 0..20u64 {
        let (mut d, plane) = jammed_from_minute_20(7000 + seed, Vec::new());
        for s in 1..=(20 * 60) {
            d.run(1.0);
            let pic = d.engine().picture();
            let o = &pic.own_ship;
            if o.source != PositionSource::DeadReckoning {
                continue;
            }
            let err = (plane.to_local(o.position.unwrap()) - d.sim().truth().own.position).norm_m();
            let r95 = 2.448 * o.dr_sigma_m.expect("a DR position has its uncertainty");
            seconds += 1;
            inside += (err <= r95) as usize;
            if s == 16 * 60 {
                at_16_min.push(err);
                circle_at_16.push(r95);
            }
        }
    }
    let sorted = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.iter().map(|e| e.round() as i64).collect::<Vec<_>>()
    };
    let share = inside as f64 / seconds as f64;
    eprintln!("DR error after 16 min of jamming (m, 20 seeds, sorted): {:?}", sorted(&mut at_16_min));
    eprintln!("95 % circle radius then (m, sorted): {:?}", sorted(&mut circle_at_16));
    eprintln!("truth inside the 95 % circle in {:.1} % of {seconds} s of dead reckoning", 100.0 * share);
    assert_eq!(at_16_min.len(), 20);
    // the sea is as hard as Gyeonggi Bay's (a spring ebb turning, eddies, leeway, gyro and log
    // errors): hundreds of metres after a quarter of an hour, as a navigator meets it there
    assert!(at_16_min[10] > 100.0, "median DR error {:.0} m: the drill's sea is too kind", at_16_min[10]);
    assert!(share >= 0.95, "the 95 % circle held the truth in only {:.1} % of the seconds", 100.0 * share);
}

#[test]
fn a_25_nm_jump_is_flagged_on_the_first_bad_fix() {
    // 25 NM inland (north-east, over the mainland), as in the Black Sea 2017 incident
    let f = GnssFault::jump(20.0, 10.0, 33_000.0, 33_000.0);
    let (raised, _, dr_s) = sail(4, vec![f], 22.0);
    let jump = raised.iter().find(|(_, k)| k == "gnss:jump").expect("jump alarm");
    assert!((1200.0..1201.0).contains(&jump.0), "{raised:?}");
    assert!(dr_s >= 119, "the spoofed track is not believed: {dr_s} s of DR");
}

/// In the atlas's smooth stream (no eddies), a pull that starts two minutes after the turn at WP2
/// (while the turn's change is still being learned), in mid-voyage and near the end.
#[test]
fn a_slow_drift_of_0_2_kn_is_flagged_within_five_minutes_in_smooth_water() {
    for at_min in [20.0, 45.0, 100.0] {
        let f = GnssFault::drift(at_min, 15.0, 0.2, 300.0);
        let (raised, _, _) = sail_eddies(5, vec![f], at_min + 7.0, Some(0.0));
        let drift = raised.iter().find(|(_, k)| k == "gnss:drift").expect("drift alarm");
        let after_s = drift.0 - at_min * 60.0;
        assert!((0.0..=300.0).contains(&after_s), "pull from minute {at_min}: {raised:?}");
        eprintln!("0.2 kn drift from minute {at_min} flagged {after_s:.0} s after it began");
    }
}

/// In the drill's eddying water the current filter must follow the eddies, or they would read as
/// a pull, and a 0.2 kn pull is within the sea's own change over a minute. With the sea's
/// wander judged per metre sailed from the measurements (`core::current::walk`), and what the
/// filter learned from a doubted step undone (`core::gnss::step`), most pulls are found within
/// 5 minutes: 27 of 30 on seeds 1–6 from minutes 20, 30, 45, 70 and 100, 26 of 30 on seeds
/// 7–12 (17 and 20 without the undoing; 24 and 26 before a change of velocity opened the rate,
/// `core::gnss::turn`). Here 16 of them (15 found, 13 before the rate's opening), of which at
/// least 14 must be.
#[test]
fn a_slow_drift_of_0_2_kn_is_mostly_flagged_within_five_minutes_in_eddying_water() {
    let mut found = Vec::new();
    for at_min in [20.0, 45.0, 70.0, 100.0] {
        for seed in 1..=4 {
            let f = GnssFault::drift(at_min, 15.0, 0.2, 300.0);
            let (raised, _, _) = sail_eddies(seed, vec![f], at_min + 6.0, None);
            let first = raised.iter().find(|(_, k)| k == "gnss:drift").map(|(t, _)| t - at_min * 60.0);
            if first.is_some_and(|s| (0.0..=300.0).contains(&s)) {
                found.push((at_min, seed));
            }
        }
    }
    eprintln!("0.2 kn pulls in eddying water found within 5 min: {} of 16 {found:?}", found.len());
    assert!(found.len() >= 14, "only {} of 16 pulls found within 5 min: {found:?}", found.len());
}

/// The whole voyage, berth to berth (125 min), in the drill's sea — tide, eddies, wind, the
/// instruments' errors — on 24 seeds, no fault: no GNSS alarm at all. Seeds 17 and 27 raised a
/// false drift alarm after WP2 (the speed raised from 5.7 to 9.9 kn during the turn, and the log's
/// scale was not learned there), and 46 of seeds 1–200 did before; seed 2 raised one until the
/// rate of change learned before WP2 was opened at the change of velocity (its own test below);
/// none of seeds 1–400 does now.
#[test]
fn the_whole_voyage_raises_no_gnss_alarm_on_any_of_24_seeds() {
    for seed in (7..=237).step_by(10) {
        let (raised, _, dr_s) = sail(seed, Vec::new(), 125.0);
        assert!(raised.is_empty() && dr_s == 0, "seed {seed}: {raised:?}, {dr_s} s of dead reckoning");
    }
}

/// Seed 2 raised a false drift alarm at 22.1 min, after WP2's turn and speed-up from 5.3 to
/// 9.6 kn in the eddies: the rate of change of the current learned on the leg before lagged the
/// new leg's (`core::gnss::turn`).
#[test]
fn the_new_leg_after_wp2_raises_no_gnss_alarm_on_seed_2() {
    let (raised, _, dr_s) = sail(2, Vec::new(), 26.0);
    assert!(raised.is_empty() && dr_s == 0, "{raised:?}, {dr_s} s of dead reckoning");
}

#[test]
fn meaconing_is_flagged() {
    let f = GnssFault::meaconing(20.0, 10.0, 30.0);
    let (raised, _, _) = sail(6, vec![f], 21.0);
    assert!(raised.iter().any(|(t, k)| k == "gnss:jump" && (1200.0..1202.0).contains(t)), "{raised:?}");
}

#[test]
fn a_normal_drill_raises_no_gnss_alarm() {
    let (raised, _, dr_s) = sail(7, vec![], 30.0);
    assert!(raised.is_empty(), "{raised:?}");
    assert_eq!(dr_s, 0);
}

/// Every real NMEA log in tests/data/nmea (gzip too): no spoofing, jump, drift, on-land or degraded alarm. Times come from the logs'
/// own RMC/GGA fields (the logs carry no receive times); a receiver that reports no fix (the
/// Hemisphere log's GGA quality 0) is a loss, and only there.
#[test]
fn real_nmea_logs_raise_no_spoofing_alarm() {
    let mut seen = 0;
    for (name, text) in crate::util::real_nmea_logs() {
        seen += 1;
        let mut engine = Engine::default();
        let mut raised = Vec::new();
        let mut seq = 0;
        // each line at the log's own time of day, where a fix gives one
        for l in crate::util::timed_lines(&text) {
            engine.handle(&SensorEvent::Nmea { time: l.time, line: l.line });
            for e in engine.alert_events_since(seq) {
                seq = e.seq + 1;
                if e.what == "raised" {
                    raised.push(e.key.to_string());
                }
            }
        }
        let spoofing: Vec<&String> = raised
            .iter()
            .filter(|k| ["gnss:jump", "gnss:drift", "gnss:on_land", "gnss:jamming"].contains(&k.as_str()))
            .collect();
        eprintln!("{name}: alerts {raised:?}");
        assert!(spoofing.is_empty(), "{name}: {spoofing:?}");
        // "00" satellites beside a fix is a count not reported (gofree-merrimac, hemi)
        assert!(!raised.iter().any(|k| k == "gnss:degraded"), "{name}: degraded alarm: {raised:?}");
        if name != "hemi.log" {
            assert!(!raised.iter().any(|k| k == "gnss:lost"), "{name}: loss alarm on a log with fixes");
        }
    }
    assert!(seen >= 9, "{seen} logs");
}

/// Every real log as `lookout import` times it (the sentences' own times, spread over the lines
/// between; a time that goes back is not used): no GNSS alarm but the Hemisphere receiver's
/// own "no fix". The Humminbird's clock steps back 13 s mid-log while its fixes go on: that
/// is no loss of position (it raised "GNSS position lost" when fixes behind the newest were
/// all taken for a late relay).
#[test]
fn real_nmea_logs_as_imported_raise_no_gnss_alarm() {
    let dir = root().join("tests/data/nmea");
    let mut seen = Vec::new();
    for (name, _) in crate::util::real_nmea_logs() {
        let imported = lookout::core::import::import_nmea_log(&dir.join(&name), None).unwrap();
        let mut engine = Engine::default();
        let (mut raised, mut seq) = (Vec::new(), 0);
        for ev in &imported.events {
            engine.handle(ev);
            for e in engine.alert_events_since(seq) {
                seq = e.seq + 1;
                if e.what == "raised" && e.key.is_gnss() {
                    raised.push(e.key.to_string());
                }
            }
        }
        if name == "hemi.log" {
            raised.retain(|k| k != "gnss:lost");
        }
        assert!(raised.is_empty(), "{name}: {raised:?}");
        seen.push(name);
    }
    assert!(seen.len() >= 9 && seen.iter().any(|n| n == "humminbird-M37.log"), "{seen:?}");
}

/// A real log (a boat under way) with its GPS relayed by an instrument bus: every GPRMC/GPGGA
/// line comes again a second later as IIRMC/IIGGA (the same fix, older when it arrives). The
/// relay is not a new fix: own ship never steps back to a position it has left, no alarm is
/// raised, and the position source named is the GP talker.
#[test]
fn a_fix_relayed_a_second_late_by_a_second_talker_is_not_a_new_fix() {
    let text = std::fs::read_to_string(root().join("tests/data/nmea/bundg_zeus_9.log")).unwrap();
    let relay = |line: &str| -> Option<String> {
        let body = line.strip_prefix("$GP")?.split('*').next()?;
        (body.starts_with("RMC") || body.starts_with("GGA")).then(|| {
            let b = format!("II{body}");
            format!("${b}*{:02X}", lookout::core::nmea::checksum(&b))
        })
    };
    let mut engine = Engine::default();
    // the lines are timed by the GP fixes; those before the first take its time (a clock that
    // jumped from 2020 to the log's day would make the heading and the log look silent)
    let gp_time = |line: &str| match lookout::core::nmea::parse_line(line).map(|p| p.data) {
        Ok(lookout::core::nmea::NmeaData::Fix(f)) if f.talker == "GP" => f
            .time_of_day_s
            .map(|tod| UtcTime::from_seconds(f.date_days.unwrap_or(18262) as f64 * 86400.0 + tod)),
        _ => None,
    };
    let mut t = text.lines().find_map(gp_time).unwrap();
    let mut pending: Vec<(UtcTime, String)> = Vec::new();
    let (mut raised, mut seq) = (Vec::new(), 0);
    let mut positions: Vec<lookout::core::geo::LatLon> = Vec::new();
    let mut stepped_back = 0;
    let mut feed = |engine: &mut Engine, time: UtcTime, line: &str| {
        engine.handle(&SensorEvent::Nmea { time, line: line.to_string() });
        if let Some(p) = engine.picture().own_ship.position {
            if positions.last() != Some(&p) {
                stepped_back += positions.iter().rev().skip(1).take(5).any(|q| *q == p) as usize;
                positions.push(p);
            }
        }
    };
    for line in text.lines() {
        if let Some(ft) = gp_time(line).filter(|ft| *ft > t) {
            t = ft;
        }
        // the relayed lines due by now go first
        while pending.first().is_some_and(|(due, _)| *due <= t) {
            let (due, l) = pending.remove(0);
            feed(&mut engine, due, &l);
        }
        feed(&mut engine, t, line);
        if let Some(r) = relay(line) {
            pending.push((t.plus_seconds(1.0), r));
        }
        for e in engine.alert_events_since(seq) {
            seq = e.seq + 1;
            if e.what == "raised" {
                raised.push(e.key.to_string());
            }
        }
    }
    assert!(positions.len() > 100, "{} positions", positions.len());
    assert_eq!(stepped_back, 0, "own ship stepped back to a position it had left");
    assert!(raised.is_empty(), "alarms from a relayed fix: {raised:?}");
    let own = engine.picture().own_ship;
    assert_eq!(own.gnss_talker.as_deref(), Some("GP"), "{own:?}");
}

/// Two receivers' fixes of equal quality (GP and GN): the first heard is used until the
/// configured preference names the other; a better fix still beats the preference; and the
/// preference given before the first input is recorded, so the replay chooses the same.
#[test]
fn the_configured_talker_is_preferred_between_fixes_of_equal_quality() {
    use lookout::core::sensors::Command;
    let gga = |talker: &str, s: u32, quality: u32| {
        let b = format!("{talker}GGA,1200{s:02}.00,5310.{:03},N,00516.061,E,{quality},09,0.9,1.0,M,45.0,M,,", 740 + s);
        format!("${b}*{:02X}", lookout::core::nmea::checksum(&b))
    };
    let t0 = UtcTime::parse_iso("2024-05-01T12:00:00Z").unwrap();
    let feed = |engine: &mut Engine, from: u32, to: u32, gp_quality: u32| {
        for s in from..to {
            for (talker, q) in [("GP", gp_quality), ("GN", 1)] {
                let line = gga(talker, s, q);
                engine.handle(&SensorEvent::Nmea {
                    time: t0.plus_seconds(s as f64),
                    line,
                });
            }
        }
    };
    let talker = |engine: &Engine| engine.picture().own_ship.gnss_talker.clone();
    let mut engine = Engine::default();
    feed(&mut engine, 0, 5, 1);
    assert_eq!(talker(&engine).as_deref(), Some("GP"), "the first heard");
    engine.command(&Command::PreferTalkers {
        talkers: vec!["GN".into(), "GP".into()],
    });
    feed(&mut engine, 5, 10, 1);
    assert_eq!(talker(&engine).as_deref(), Some("GN"), "the preferred, at equal quality");
    feed(&mut engine, 10, 15, 2);
    assert_eq!(talker(&engine).as_deref(), Some("GP"), "a differential fix beats the preference");
}

/// A receiver that gives its position in GLL and its velocity in VTG (as the Gulf of Finland
/// log's does), beside a gyro and a log: the drift check has the fix's velocity from the VTG, so
/// a 0.2 kn pull is found within 5 minutes, and without it nothing is raised.
#[test]
fn a_gll_and_vtg_receiver_gets_the_drift_check_too() {
    use lookout::core::geo::{EastNorth, KN_MS, LocalPlane};
    let line = |b: String| format!("${b}*{:02X}", lookout::core::nmea::checksum(&b));
    let dm = |deg: f64, width: usize| {
        let d = deg.abs().floor();
        format!("{:0w$}{:07.4}", d as u32, (deg.abs() - d) * 60.0, w = width)
    };
    let plane = LocalPlane::new(lookout::core::geo::LatLon::new(59.5, 23.5));
    let t0 = UtcTime::parse_iso("2024-06-01T10:00:00Z").unwrap();
    let run = |pull_from_s: Option<u32>| -> Option<f64> {
        let mut engine = Engine::default();
        let mut pos = EastNorth::default();
        let (water, current) = (EastNorth::from_polar(9.0 * KN_MS, 20.0), EastNorth::from_polar(0.4 * KN_MS, 250.0));
        for s in 0..1800u32 {
            let pull = match pull_from_s {
                Some(from) if s >= from => EastNorth::from_polar(0.2 * KN_MS, 160.0),
                _ => EastNorth::default(),
            };
            let v = water + current + pull;
            pos = pos + v;
            let p = plane.to_latlon(pos);
            let time = t0.plus_seconds(s as f64);
            let hms = format!("{:02}{:02}{:02}.00", 10 + s / 3600, (s / 60) % 60, s % 60);
            for l in [
                line("HEHDT,20.0,T".into()),
                line("VWVHW,,T,,M,9.00,N,,K".into()),
                line(format!("GPVTG,{:.1},T,,M,{:.2},N,,K,A", v.bearing_deg(), v.norm_m() / KN_MS)),
                line(format!("GPGLL,{},N,{},E,{hms},A,A", dm(p.lat_deg, 2), dm(p.lon_deg, 3))),
            ] {
                engine.handle(&SensorEvent::Nmea { time, line: l });
                if engine.picture().own_ship.gnss.drift_kn.is_some() {
                    return Some(s as f64);
                }
            }
        }
        None
    };
    assert_eq!(run(None), None, "a drift alarm with nothing pulling");
    let found = run(Some(900)).expect("the pull is found");
    assert!(found - 900.0 <= 300.0, "found {} s after the pull began", found - 900.0);
}

/// The trainer's sensor and sea faults on top of jamming (5 seeds each, jammed from minute 20,
/// the fault from minute 22): each moves the dead-reckoned position after 16 minutes away from
/// where jamming alone leaves it (the fault reaches the bridge's sensors), and a failed log is
/// noticed (no log speed shown) and allowed for in the 95 % circle.
#[test]
fn sensor_faults_on_top_of_jamming_reach_dead_reckoning() {
    use lookout::core::geo::EastNorth;
    use lookout::core::truth::{SensorFault, SensorFaultKind};
    // per seed: the DR position after 16 min; and the share of DR seconds inside the circle
    let run = |fault: Option<SensorFaultKind>| {
        let (mut at_16, mut inside, mut seconds, mut log_shown) = (Vec::new(), 0usize, 0usize, false);
        for seed in 0..5u64 {
            let faults = fault.iter().map(|k| SensorFault::new(*k, 22.0, 30.0)).collect();
            let (mut d, plane) = jammed_from_minute_20(8000 + seed, faults);
            for s in 1..=(16 * 60) {
                d.run(1.0);
                let pic = d.engine().picture();
                let o = &pic.own_ship;
                let p = plane.to_local(o.position.unwrap());
                seconds += 1;
                inside += ((p - d.sim().truth().own.position).norm_m() <= 2.448 * o.dr_sigma_m.unwrap_or(0.0)) as usize;
                if s == 16 * 60 {
                    at_16.push(p);
                    log_shown |= o.water_speed_kn.is_some();
                }
            }
        }
        (at_16, inside as f64 / seconds as f64, log_shown)
    };
    let (base, base_inside, _) = run(None);
    eprintln!("jamming alone: inside the 95 % circle {:.1} %", 100.0 * base_inside);
    for (name, kind, at_least_m) in [
        ("log failed", SensorFaultKind::LogFailed, 0.0),
        ("log 10 % low", SensorFaultKind::LogLow { percent: 10.0 }, 300.0),
        ("gyro drifting 0.2°/min", SensorFaultKind::GyroDrift { deg_per_min: 0.2 }, 60.0),
        ("stream 1.5× the atlas's", SensorFaultKind::StreamStronger { factor: 1.5 }, 60.0),
    ] {
        let (at_16, share, log_shown) = run(Some(kind));
        let mut moved: Vec<f64> = at_16.iter().zip(&base).map(|(a, b): (&EastNorth, &EastNorth)| (*a - *b).norm_m()).collect();
        moved.sort_by(f64::total_cmp);
        eprintln!(
            "+ {name}: DR moved {:.0}–{:.0} m from jamming alone's; inside the 95 % circle {:.1} %",
            moved[0],
            moved[4],
            100.0 * share
        );
        assert!(moved[0] >= at_least_m, "{name}: DR moved only {:.0} m", moved[0]);
        if kind == SensorFaultKind::LogFailed {
            assert!(!log_shown, "a failed log's speed is still shown");
            assert!(share >= 0.95, "{name}: the circle held the truth in {:.1} %", 100.0 * share);
        }
    }
}
