use super::*;
use crate::core::geo::{NM_M, distance_m};
use std::path::Path;

pub(crate) fn demo() -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/incheon_deokjeokdo.toml")).unwrap()
}

#[test]
fn events_do_not_depend_on_how_often_the_caller_asks() {
    let sc = demo();
    let (mut a, mut b) = (Sim::new(sc.clone()), Sim::new(sc.clone()));
    let (mut ea, mut eb) = (Vec::new(), Vec::new());
    let end = sc.start.plus_seconds(6.0);
    a.run_until(end, &mut ea);
    let mut t = sc.start;
    while t < end {
        t = t.plus_seconds(0.0137).min(end);
        b.run_until(t, &mut eb);
    }
    assert_eq!(ea.len(), eb.len());
    assert!(ea == eb, "same scenario, different stepping, different events");
    // 6 s at 24 rpm = 2.4 revolutions of 2048 spokes
    let spokes = ea.iter().filter(|e| matches!(e, SensorEvent::Radar(_))).count();
    assert_eq!(spokes, 4916);
    assert!(ea.windows(2).all(|w| w[0].time() <= w[1].time()), "events in time order");
}

#[test]
fn own_ship_sails_the_whole_route_inside_its_corridor_and_traffic_stays_off_land() {
    let sc = demo();
    let mut sim = Sim::new(sc.clone());
    sim.set_radar(false);
    let mut ev = Vec::new();
    let mut max_xtd_m: f64 = 0.0;
    let mut t = sc.start;
    let mut visible_samples = 0;
    for _ in 0..(150 * 6) {
        t = t.plus_seconds(10.0);
        ev.clear();
        sim.run_until(t, &mut ev);
        let truth = sim.truth();
        assert!(
            sc.corridor.contains(truth.own.position),
            "own ship left the corridor at {t}: {:?}",
            sc.corridor.nearest_leg(truth.own.position)
        );
        max_xtd_m = max_xtd_m.max(sc.corridor.nearest_leg(truth.own.position).unwrap().xtd_m.abs());
        for (tg, _) in &truth.targets {
            visible_samples += 1;
            assert!(!sc.land.is_land(tg.position), "{} on land at {t}", tg.name);
        }
        if sim.finished() {
            break;
        }
    }
    assert!(sim.finished(), "own ship did not reach Deokjeokdo within 150 min");
    let arrival = t.seconds_since(sc.start) / 60.0;
    let planned = sc.route.waypoints.last().unwrap().eta.unwrap().seconds_since(sc.start) / 60.0;
    assert!((arrival - planned).abs() < 6.0, "arrived after {arrival:.1} min, planned {planned:.1}");
    assert!(max_xtd_m < 120.0, "track keeping off by {max_xtd_m:.0} m");
    assert!(visible_samples > 500);
    let last = sc.route.waypoints.last().unwrap().position;
    assert!(distance_m(sim.truth().own_latlon, last) < 300.0);
}

#[test]
fn gnss_noise_is_realistic_and_within_the_receiver_standard() {
    let sc = demo();
    let mut sim = Sim::new(sc.clone());
    sim.set_radar(false);
    let mut ev = Vec::new();
    sim.run_until(sc.start.plus_seconds(1200.0), &mut ev);
    let truth = sim.take_truth();
    let mut errors: Vec<f64> = Vec::new();
    let fixes: Vec<_> = ev
        .iter()
        .filter_map(|e| match e {
            SensorEvent::Nmea { time, line } if line.contains("GGA") => Some((*time, line.clone())),
            _ => None,
        })
        .collect();
    assert_eq!(fixes.len(), 1201, "GGA at 1 Hz");
    for (t, line) in fixes {
        let nmea::NmeaData::Fix(f) = nmea::parse_line(&line).unwrap().data else {
            panic!()
        };
        let tr = truth.iter().find(|s| s.time == t).unwrap();
        errors.push(distance_m(f.position.unwrap(), tr.own_latlon));
    }
    errors.sort_by(|a, b| a.total_cmp(b));
    let p95 = errors[errors.len() * 95 / 100];
    assert!(p95 < 35.0, "MSC.74(69): 35 m 95 %, got {p95:.1}");
    assert!(p95 > 2.0, "noise should be visible, got {p95:.1}");
}

/// One sweep at minute 5, when the car ferry passes 0.15 NM from own ship, with the radar's
/// controls `controls`: the image, and the ferry from own ship.
fn sweep_past_the_ferry(controls: crate::core::radar::controls::PictureControls) -> (crate::core::radar::PolarImage, crate::core::geo::EastNorth) {
    let sc = demo();
    let mut sim = Sim::new(sc.clone());
    let mut ev = Vec::new();
    sim.set_radar(false);
    sim.run_until(sc.start.plus_seconds(300.0), &mut ev);
    sim.set_picture_controls(controls);
    sim.set_radar(true);
    ev.clear();
    sim.run_until(sc.start.plus_seconds(302.6), &mut ev);
    let truth = sim.truth();
    let mut img = crate::core::radar::PolarImage::new(2048, 1024, sc.radar.range_nm * NM_M);
    for e in &ev {
        if let SensorEvent::Radar(s) = e {
            img.write_spoke(s, None);
        }
    }
    let (ferry, _) = truth.targets.iter().find(|(t, _)| t.name.contains("Car Ferry")).unwrap();
    (img, ferry.position - truth.own.position)
}

/// The share of cells with any echo over 80° of open sea (100° … 180° from the ferry) at
/// `range_m` ± 50 m.
fn speckle(img: &crate::core::radar::PolarImage, rel: crate::core::geo::EastNorth, range_m: f64) -> f64 {
    let cells: Vec<u8> = (0..400)
        .flat_map(|k| (-5..=5).map(move |d| (k, d)))
        .map(|(k, d)| img.sample(rel.bearing_deg() + 100.0 + k as f64 * 0.2, range_m + 10.0 * d as f64))
        .collect();
    cells.iter().filter(|&&v| v > 0).count() as f64 / cells.len() as f64
}

#[test]
fn video_shows_targets_land_and_shadow() {
    let (img, rel) = sweep_past_the_ferry(Default::default());
    let at_target = img.sample(rel.bearing_deg(), rel.norm_m());
    assert!(at_target > 120, "ferry echo {at_target}");
    // the open sea 180 degrees away from the ferry at the same range has no such echo
    let sea_median = |range_m: f64| {
        let mut sea: Vec<u8> = (0..50).map(|k| img.sample(rel.bearing_deg() + 180.0 + k as f64 * 0.2, range_m)).collect();
        sea.sort();
        sea[25]
    };
    let near = sea_median(rel.norm_m());
    assert!(at_target as f64 > near as f64 + 60.0, "ferry {at_target} vs clutter median {near}");
    // sea clutter, after the radar's own sea-clutter control, is a sparse speckle close in that
    // dies out with range; the radar sends 4-bit video
    let (close, far) = (speckle(&img, rel, 500.0), speckle(&img, rel, 4000.0));
    assert!(close > 0.01 && close < 0.2, "speckle close in: {close}");
    assert!(far < close / 4.0, "speckle at 4 km {far} vs {close} at 500 m");
    assert!(img.row(0).iter().chain(img.row(1000)).all(|v| v % 17 == 0), "4-bit video");
    // land: Wolmido/Incheon shore lies east; somewhere along 060..120 degrees there is a strong echo
    let land_echo = (60..120)
        .flat_map(|b| (100..1024).map(move |c| (b, c)))
        .map(|(b, c)| img.sample(b as f64, c as f64 * img.range_m / 1024.0))
        .max()
        .unwrap();
    assert!(land_echo > 200, "land echo {land_echo}");
    // and behind the first land face along a ray the sea is dark (shadow): find a ray with land
    let mut found_shadow = false;
    for row in 0..2048 {
        let r = img.row(row);
        if let Some(first) = r.iter().position(|&v| v > 200) {
            let behind = &r[(first + 150).min(1023)..];
            if !behind.is_empty() && behind.iter().all(|&v| v < 120) {
                found_shadow = true;
                break;
            }
        }
    }
    assert!(found_shadow);
}

#[test]
fn bad_scenarios_get_one_clear_line() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios");
    let good = std::fs::read_to_string(dir.join("incheon_deokjeokdo.toml")).unwrap();
    let err = |text: &str| Scenario::parse(text, &dir.join("bad.toml")).unwrap_err().to_string();
    let e = err(&good.replace("rpm = 24.0", "rpm = \"fast\""));
    assert!(e.contains("bad.toml") && e.contains("line") && !e.contains('\n'), "{e}");
    let e = err(&good.replace("beam_width_deg", "beam_widht_deg"));
    assert!(e.contains("unknown field") && e.contains("beam_widht_deg"), "{e}");
    let e = err(&good.replace("range_nm = 3.0", "range_nm = -3.0"));
    assert!(e.contains("radar.range_nm = -3 is out of range"), "{e}");
    let e = err(&good.replace("../routes/incheon_deokjeokdo.rtz", "../routes/missing.rtz"));
    assert!(e.contains("missing.rtz") && e.contains("cannot read"), "{e}");
    let e = err(&good.replacen("encounter = { at_min = 6.0, from_rel_deg = -100.0, pass_nm = 0.15 }", "", 1));
    assert!(e.contains("target 1 ('Yeongjong Car Ferry'): give exactly one"), "{e}");
}

/// Found by the fuzzer (`fuzz_inputs --only scenario`): a ship slower than the 1.5 m/s the
/// scheduled legs are held to made the leg speeds panic (`clamp` with min > max).
#[test]
fn a_ship_slower_than_the_slowest_scheduled_leg_is_a_scenario_not_a_panic() {
    let path = crate::demo_scenario();
    let text = std::fs::read_to_string(&path).unwrap().replace("max_speed_kn = 16.0", "max_speed_kn = 1.0");
    assert!(text.contains("max_speed_kn = 1.0"));
    let sc = Scenario::parse(&text, &path).unwrap();
    assert!(
        sc.leg_speed_ms.iter().all(|&v| v <= 1.0 * crate::core::geo::KN_MS + 1e-9),
        "{:?}",
        sc.leg_speed_ms
    );
}

/// The navigator's gain, sea and rain act in the simulated radar's own processing: more sea
/// control or less gain leaves less clutter speckle close in (and full sea control loses a near
/// ship with it); more gain lets noise through far out; rain (differentiation) keeps the ferry's
/// leading edge.
#[test]
fn picture_controls_act_in_the_radar() {
    use crate::core::radar::controls::{PictureControls, SeaControl};
    let speckle_and_ferry = |controls: PictureControls| {
        let (img, rel) = sweep_past_the_ferry(controls);
        let ferry_echo = (-30..=30).map(|d| img.sample(rel.bearing_deg(), rel.norm_m() + d as f64)).max().unwrap();
        (speckle(&img, rel, 500.0), speckle(&img, rel, 4000.0), ferry_echo)
    };
    let (auto, auto_far, ferry_auto) = speckle_and_ferry(PictureControls::default());
    let (heavy_sea, _, ferry_sea) = speckle_and_ferry(PictureControls {
        sea: SeaControl::Manual { level: 100.0 },
        ..Default::default()
    });
    let (low_gain, _, _) = speckle_and_ferry(PictureControls {
        gain: 10.0,
        ..Default::default()
    });
    let (_, high_gain, _) = speckle_and_ferry(PictureControls {
        gain: 90.0,
        ..Default::default()
    });
    let (_, _, ferry_rain) = speckle_and_ferry(PictureControls {
        rain: 60.0,
        ..Default::default()
    });
    assert!(heavy_sea < 0.5 * auto, "sea 100: speckle {heavy_sea:.3} against {auto:.3} on auto");
    // less gain drops the weaker speckle close in; more lets the receiver's noise through far out
    assert!(low_gain < 0.8 * auto, "speckle at 500 m, gain 10: {low_gain:.3} against {auto:.3}");
    assert!(high_gain > auto_far + 0.02, "noise at 4 km, gain 90: {high_gain:.4} against {auto_far:.4}");
    assert!(ferry_auto > 120 && ferry_rain > 100, "ferry: auto {ferry_auto}, rain {ferry_rain}");
    // full manual sea takes the ferry 0.15 NM off with the clutter, as too much sea control does
    assert!(ferry_sea < ferry_auto / 2, "sea 100: ferry {ferry_sea}");
}

/// A trainer's failed gyro (from 0.1 to 0.2 min): no heading sentence and no spoke with a
/// heading while it lasts, both as before and after; the position goes on.
#[test]
fn a_failed_gyro_sends_no_heading_and_its_spokes_carry_none() {
    let mut sc = demo();
    sc.sensor_faults.push(SensorFault::new(SensorFaultKind::GyroFailed, 0.1, 0.1));
    let start = sc.start;
    let mut sim = Sim::new(sc);
    let mut ev = Vec::new();
    sim.run_until(start.plus_seconds(18.0), &mut ev);
    // (headings sent, spokes with a heading, spokes without, GNSS fixes) in [from, to) seconds
    let count = |from: f64, to: f64| {
        let within = |t: UtcTime| (from..to).contains(&t.seconds_since(start));
        let mut n = (0, 0, 0, 0);
        for e in ev.iter().filter(|e| within(e.time())) {
            match e {
                SensorEvent::Nmea { line, .. } if line.contains("HDT,") => n.0 += 1,
                SensorEvent::Nmea { line, .. } if line.contains("GGA,") => n.3 += 1,
                SensorEvent::Radar(s) if s.heading_deg.is_some() => n.1 += 1,
                SensorEvent::Radar(_) => n.2 += 1,
                _ => {}
            }
        }
        n
    };
    let (before, during, after) = (count(0.0, 5.9), count(6.1, 11.9), count(12.1, 18.0));
    assert!(before.0 > 20 && before.1 > 4000 && before.2 == 0, "{before:?}");
    assert!(during.0 == 0 && during.1 == 0 && during.2 > 4000 && during.3 >= 5, "{during:?}");
    assert!(after.0 > 20 && after.1 > 4000 && after.2 == 0, "{after:?}");
}
