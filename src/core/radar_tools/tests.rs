use super::encounter::{TrialManoeuvre, bow_crossing};
use super::view_file::{PaletteName, ViewFileError, ViewSettings};
use super::*;
use crate::core::geo::{KN_MS, distance_m, geodesic_direct};

fn north_up(own: EastNorth, heading: f64) -> OwnFrame {
    OwnFrame {
        position: own,
        bow_deg: Some(heading),
        north_up: true,
    }
}

/// The VRM's range and the EBL's bearing against the geodesic to a charted point: the display's
/// plane keeps them within IEC 62388's 1 % of range or 30 m, and 1°, out to 24 NM.
#[test]
fn vrm_and_ebl_on_a_charted_point_match_the_geodesic() {
    let own_ll = LatLon::new(37.3, 126.4);
    let plane = LocalPlane::new(LatLon::new(37.25, 126.5));
    let own = plane.to_local(own_ll);
    let frame = north_up(own, 30.0);
    for (range_nm, bearing) in [(0.25, 10.0), (1.5, 97.3), (6.0, 200.0), (12.0, 301.6), (24.0, 359.0)] {
        let mark_ll = geodesic_direct(own_ll, bearing, range_nm * NM_M);
        let mark = plane.to_local(mark_ll);
        let mut vrm = Vrm::new(1.0);
        vrm.reach(mark, &frame, Some(&plane));
        let truth_m = distance_m(own_ll, mark_ll);
        let err_m = (vrm.radius_m() - truth_m).abs();
        assert!(err_m <= (0.01 * truth_m).max(30.0), "VRM {range_nm} NM off by {err_m:.1} m");
        assert!(err_m < 2.0, "VRM {range_nm} NM: {err_m:.2} m is more than the rounding to 0.001 NM");
        let mut ebl = Ebl::new(0.0);
        ebl.point_at(mark, &frame, Some(&plane));
        assert!(wrap_180(ebl.bearing_deg - bearing).abs() < 0.2, "EBL {} against {bearing}", ebl.bearing_deg);
        // relative: from the bow
        ebl.reference = BearingRef::Relative;
        ebl.point_at(mark, &frame, Some(&plane));
        assert!(wrap_180(ebl.bearing_deg - (bearing - 30.0)).abs() < 0.2, "relative EBL {}", ebl.bearing_deg);
        let (_, far) = ebl.segment(&frame, Some(&plane), range_nm * NM_M).unwrap();
        assert!((far - mark).norm_m() < (0.0175 * range_nm * NM_M), "the drawn EBL passes the mark");
    }
}

#[test]
fn ebl_readouts_and_references() {
    let frame = north_up(EastNorth::default(), 300.0);
    let mut e = Ebl::new(45.0);
    assert_eq!(e.readout(1, &frame), "EBL1 045.0° T");
    e.reference = BearingRef::Relative;
    assert_eq!(e.readout(2, &frame), "EBL2 045.0° R");
    let (_, tip) = e.segment(&frame, None, 1000.0).unwrap();
    assert!((tip.bearing_deg() - 345.0).abs() < 1e-9, "relative 45° from a 300° heading is 345° true");
    // no heading: a relative EBL cannot be drawn north up
    let no_heading = OwnFrame { bow_deg: None, ..frame };
    assert!(e.segment(&no_heading, None, 1000.0).is_none());
    assert!(e.readout(1, &no_heading).contains("no heading"));
    // the bow-up frame: every EBL is relative
    let bow_up = OwnFrame {
        position: EastNorth::default(),
        bow_deg: Some(0.0),
        north_up: false,
    };
    let t = Ebl::new(90.0);
    assert_eq!(t.readout(1, &bow_up), "EBL1 090.0° R");
    assert!((t.segment(&bow_up, None, 10.0).unwrap().1.bearing_deg() - 90.0).abs() < 1e-9);
    // a drag to 359.97° rounds to 000.0, not to 360.0 (which a view file refuses)
    let mut n = Ebl::new(10.0);
    n.point_at(EastNorth::from_polar(1000.0, 359.97), &north_up(EastNorth::default(), 0.0), None);
    assert_eq!(n.bearing_deg, 0.0);
    // the keyboard's steps: round to 0.1° and 0.01 NM, wrap at north, never a VRM of nothing
    let mut k = Ebl::new(359.95);
    k.turn(0.1);
    assert!((k.bearing_deg - 0.1).abs() < 1e-9, "{}", k.bearing_deg);
    k.turn(-1.0);
    assert!((k.bearing_deg - 359.1).abs() < 1e-9, "{}", k.bearing_deg);
    let mut v = Vrm::new(0.02);
    v.extend(-0.05);
    assert_eq!(v.range_nm, 0.01);
    v.extend(0.03);
    assert!((v.range_nm - 0.04).abs() < 1e-9);
}

#[test]
fn offset_origins_are_carried_or_fixed_on_the_ground() {
    let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
    let carried = Origin::Carried { east_m: 100.0, north_m: -50.0 };
    let ground = Origin::Ground { lat_deg: 37.0, lon_deg: 126.0 };
    for own in [EastNorth::new(0.0, 0.0), EastNorth::new(2000.0, 3000.0)] {
        assert_eq!(carried.point(own, Some(&plane)), Some(own + EastNorth::new(100.0, -50.0)));
        assert!(ground.point(own, Some(&plane)).unwrap().norm_m() < 1e-6, "stays on the ground");
    }
    assert_eq!(ground.point(EastNorth::default(), None), None, "no chart plane: cannot be placed");
    let mut v = Vrm::new(1.0);
    v.origin = carried;
    v.reach(EastNorth::new(100.0, 1802.0), &north_up(EastNorth::default(), 0.0), None);
    assert!((v.range_nm - 1852.0 / NM_M).abs() < 1e-3);
    assert_eq!(v.readout(1), "VRM1 1.00 NM");
}

#[test]
fn parallel_index_line_lies_abeam_at_its_offset() {
    let own = EastNorth::new(500.0, 500.0);
    let pi = ParallelIndex {
        on: true,
        bearing_deg: 30.0,
        offset_nm: 0.5,
    };
    let (a, b) = pi.segment(own, 5000.0);
    assert!(((b - a).bearing_deg() - 30.0).abs() < 1e-9);
    // both ends 0.5 NM to starboard of own ship's line at 030°
    for p in [a, b, (a + b) * 0.5] {
        assert!(pi.offset_of(own, p).abs() < 1e-6);
    }
    let mid = (a + b) * 0.5;
    assert!(((mid - own).norm_m() - 0.5 * NM_M).abs() < 1e-6);
    assert!(((mid - own).bearing_deg() - 120.0).abs() < 1e-9, "to starboard of 030° is 120°");
    // a mark on own ship's line is 0.5 NM to port of the index line
    assert!((pi.offset_of(own, own + EastNorth::from_polar(3000.0, 30.0)) + 0.5 * NM_M).abs() < 1e-6);
}

#[test]
fn course_up_follows_a_steadied_alteration_not_a_yaw() {
    let t0 = UtcTime::from_seconds(1_780_000_000.0);
    let mut c = CourseUp::default();
    assert!(c.update(t0, Some(90.0)));
    assert_eq!(c.reference_deg, Some(90.0));
    // yawing ±3° around 090 for a minute: kept
    for s in 1..60 {
        let h = 90.0 + 3.0 * (s as f64 * 0.7).sin();
        assert!(!c.update(t0.plus_seconds(s as f64), Some(h)), "reset on a yaw at {s} s");
    }
    // a turn to 130: not while turning, once steady for 20 s
    let mut reset_at = None;
    for s in 60..160 {
        let h = (90.0 + (s - 60) as f64 * 2.0).min(130.0);
        if c.update(t0.plus_seconds(s as f64), Some(h)) {
            reset_at = Some(s);
            break;
        }
    }
    let s = reset_at.expect("course-up reset after the alteration");
    assert!((98..=102).contains(&s), "reset {s} s in: the turn ended at 80 s, steady 20 s later");
    assert_eq!(c.reference_deg, Some(130.0));
    let frame = north_up(EastNorth::default(), 133.0);
    assert_eq!(up_bearing(Orientation::CourseUp, &frame, &c), 130.0);
    assert_eq!(up_bearing(Orientation::HeadUp, &frame, &c), 133.0);
    assert_eq!(up_bearing(Orientation::NorthUp, &frame, &c), 0.0);
    let no_heading = OwnFrame { bow_deg: None, ..frame };
    assert_eq!(shown_orientation(Orientation::HeadUp, &no_heading), Orientation::NorthUp);
}

#[test]
fn bow_crossing_ahead_astern_and_parallel() {
    let kn = KN_MS;
    // own ship north at 10 kn; a target 2 NM east, 2 NM north, steaming west at 10 kn:
    // relative velocity (−10, −10) kn; it crosses the line x = 0 after 12 min, at y = 0: the bow
    let c = bow_crossing(EastNorth::new(2.0 * NM_M, 2.0 * NM_M), EastNorth::new(-10.0 * kn, -10.0 * kn), 0.0);
    assert!(c.is_none(), "crosses exactly at own ship: not ahead");
    // 3 NM north instead: crosses 1 NM ahead after 12 min
    let c = bow_crossing(EastNorth::new(2.0 * NM_M, 3.0 * NM_M), EastNorth::new(-10.0 * kn, -10.0 * kn), 0.0).unwrap();
    assert!((c.range_m - NM_M).abs() < 1e-6 && (c.time_s - 720.0).abs() < 1e-6, "{c:?}");
    // 1 NM north: crosses 1 NM astern
    assert!(bow_crossing(EastNorth::new(2.0 * NM_M, NM_M), EastNorth::new(-10.0 * kn, -10.0 * kn), 0.0).is_none());
    // parallel: never
    assert!(bow_crossing(EastNorth::new(NM_M, NM_M), EastNorth::new(0.0, -5.0 * kn), 0.0).is_none());
    // the same geometry turned to a 090° heading
    let c = bow_crossing(EastNorth::new(3.0 * NM_M, -2.0 * NM_M), EastNorth::new(-10.0 * kn, 10.0 * kn), 90.0).unwrap();
    assert!((c.range_m - NM_M).abs() < 1e-6 && (c.time_s - 720.0).abs() < 1e-6, "{c:?}");
}

/// A head-on target 4 NM ahead: CPA 0 as things are; a 60° turn to starboard in 2 min opens it,
/// and the closest point is found against a brute-force walk along the two legs.
#[test]
fn trial_manoeuvre_cpa_matches_a_walk_along_both_legs() {
    let kn = KN_MS;
    let t0 = UtcTime::from_seconds(1_780_000_000.0);
    let own_v = EastNorth::from_polar(12.0 * kn, 0.0);
    let target_v = EastNorth::from_polar(10.0 * kn, 180.0);
    let p = EastNorth::new(0.0, 4.0 * NM_M);
    for (course, speed, delay, now_s) in [
        (60.0, 12.0, 120.0, 0.0),
        (60.0, 12.0, 120.0, 90.0),
        (300.0, 6.0, 30.0, 0.0),
        (0.0, 12.0, 60.0, 0.0),
        (90.0, 15.0, 1500.0, 0.0),
    ] {
        let trial = TrialManoeuvre {
            course_deg: course,
            speed_kn: speed,
            delay_s: delay,
            planned_at: t0,
        };
        let now = t0.plus_seconds(now_s);
        let got = trial.cpa(now, p, target_v, own_v);
        let delay_left = delay - now_s;
        let (mut best, mut best_t) = (f64::INFINITY, 0.0);
        for k in 0..=36_000 {
            let t = k as f64 * 0.25;
            let own = if t < delay_left {
                own_v * t
            } else {
                own_v * delay_left + trial.velocity() * (t - delay_left)
            };
            let d = (p + target_v * t - own).norm_m();
            if d < best {
                (best, best_t) = (d, t);
            }
        }
        assert!(
            (got.cpa_m - best).abs() < 1.0,
            "trial {course}°/{speed} kn: CPA {:.1} against {best:.1}",
            got.cpa_m
        );
        assert!((got.tcpa_s - best_t).abs() < 2.0, "trial {course}°: TCPA {:.1} against {best_t:.1}", got.tcpa_s);
    }
    let trial = TrialManoeuvre {
        course_deg: 60.0,
        speed_kn: 12.0,
        delay_s: 120.0,
        planned_at: t0,
    };
    assert!(
        trial.running(t0.plus_seconds(119.0)) && !trial.running(t0.plus_seconds(120.0)),
        "ends by itself"
    );
    assert!(trial.cpa(t0, p, target_v, own_v).cpa_m > 0.5 * NM_M, "the turn opens the CPA");
}

#[test]
fn view_file_round_trips_and_names_bad_values() {
    let text = r#"
orientation = "head-up"
motion = "true"
palette = "night"
brightness = 0.6
off_centre = [0.0, -0.5]
[[ebl]]
bearing_deg = 45.0
reference = "relative"
[[vrm]]
range_nm = 1.5
origin = { kind = "carried", east_m = 500.0, north_m = 0.0 }
[[parallel_index]]
bearing_deg = 30.0
offset_nm = 0.4
"#;
    let v = ViewSettings::parse(text, "v.toml").unwrap();
    assert_eq!(v.orientation, Orientation::HeadUp);
    assert_eq!(v.motion, Motion::True);
    assert_eq!(v.palette, PaletteName::Night);
    assert_eq!(v.ebl[0].reference, BearingRef::Relative);
    assert!(v.ebl[0].on, "on unless said");
    assert_eq!(v.vrm[0].origin, Origin::Carried { east_m: 500.0, north_m: 0.0 });
    assert_eq!(ViewSettings::parse(&v.to_toml(), "again").unwrap(), v, "saved and read back the same");
    assert_eq!(ViewSettings::parse("", "empty").unwrap(), ViewSettings::default());

    for (text, names) in [
        ("orientation = \"sideways\"", "orientation"),
        ("colour = \"day\"", "colour"),
        ("brightness = 3.0", "brightness"),
        ("[[ebl]]\nbearing_deg = 400.0", "ebl[0].bearing_deg"),
        ("[[vrm]]\nrange_nm = -1.0", "vrm[0].range_nm"),
        ("[[vrm]]\nrange_nm = 1.0\n[[vrm]]\nrange_nm = 2.0\n[[vrm]]\nrange_nm = 3.0", "[[vrm]]"),
        ("off_centre = [0.7, 0.7]", "off_centre"),
        (
            "[[ebl]]\nbearing_deg = 1.0\norigin = { kind = \"ground\", lat_deg = 95.0, lon_deg = 0.0 }",
            "ebl.origin",
        ),
    ] {
        let e = ViewSettings::parse(text, "bad.toml").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("bad.toml") && msg.contains(names), "{text:?}: {msg}");
        assert!(matches!(e, ViewFileError::Syntax { .. } | ViewFileError::Value { .. }));
    }
}

proptest::proptest! {
    #[test]
    fn view_file_never_panics(text in "\\PC{0,200}") {
        let _ = ViewSettings::parse(&text, "fuzz.toml");
    }

    #[test]
    fn view_file_keys_never_panic(b in -1e9f64..1e9, r in -1e9f64..1e9, o in -2f64..2f64) {
        let text = format!("brightness = {o}\noff_centre = [{o}, {o}]\n[[ebl]]\nbearing_deg = {b}\n[[vrm]]\nrange_nm = {r}\n[[parallel_index]]\nbearing_deg = {b}\noffset_nm = {r}\n");
        if let Ok(v) = ViewSettings::parse(&text, "p.toml") {
            proptest::prop_assert!(v.vrm[0].range_nm > 0.0 && v.ebl[0].bearing_deg < 360.0);
        }
    }
}

/// A marker carried 500 m ahead of the bow in the radar's own frame (no heading) is still 500 m
/// ahead when the heading comes and the picture goes north up: east, on a heading of 090°; and
/// ahead again when the heading goes. Markers on own ship or on the ground are not turned.
#[test]
fn carried_origins_turn_with_the_frame() {
    let mut v = ViewSettings::default();
    v.vrm.push(Vrm::new(1.0));
    v.vrm[0].origin = Origin::Carried { east_m: 0.0, north_m: 500.0 };
    v.ebl.push(Ebl::new(10.0));
    let ground = Origin::Ground { lat_deg: 37.0, lon_deg: 126.0 };
    v.ebl.push(Ebl::new(20.0));
    v.ebl[1].origin = ground;
    v.turn_carried_origins(90.0);
    let Origin::Carried { east_m, north_m } = v.vrm[0].origin else {
        panic!("still carried")
    };
    assert!((east_m - 500.0).abs() < 1e-9 && north_m.abs() < 1e-9, "{east_m} {north_m}");
    assert_eq!((v.ebl[0].origin, v.ebl[1].origin), (Origin::OwnShip, ground));
    v.turn_carried_origins(-90.0);
    let Origin::Carried { east_m, north_m } = v.vrm[0].origin else {
        panic!("still carried")
    };
    assert!(east_m.abs() < 1e-9 && (north_m - 500.0).abs() < 1e-9, "{east_m} {north_m}");
}
