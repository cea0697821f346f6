//! The second drill, on the real NOAA ENC US4MD81M: its chart is the cell, its land the cell's
//! land areas, its buoys and beacons echoes on the simulated radar.

use lookout::core::drill::Drill;
use lookout::core::enc::route_check::check_route;
use lookout::core::sim::{Scenario, Sim};

fn chesapeake() -> Scenario {
    Scenario::load(&crate::util::root().join("assets/scenarios/chesapeake_jamming.toml")).unwrap()
}

#[test]
fn the_chesapeake_drill_is_on_the_cell_and_its_route_is_clear_of_it() {
    let sc = chesapeake();
    let cell = sc.enc.as_deref().expect("the scenario names its ENC");
    assert_eq!((cell.info.name.as_str(), cell.info.update), ("US4MD81M.000", 3));
    // the land is the cell's: one polygon or more per land area
    let land_areas = cell
        .of_class("LNDARE")
        .filter(|f| matches!(f.geometry, lookout::core::enc::Geometry::Area(_)))
        .count();
    assert!(
        sc.coastline.polygons.len() >= land_areas && land_areas > 100,
        "{} of {land_areas}",
        sc.coastline.polygons.len()
    );
    assert!(sc.coastline.attribution.contains("US4MD81M") && sc.coastline.attribution.contains("not for navigation"));
    // `lookout chart info`: BOYLAT 71, BOYSAW 2, BOYSPP 19, BCNLAT 194, BCNSPP 30, all points
    assert_eq!(sc.marks.len(), 71 + 2 + 19 + 194 + 30);
    // Kent Island's Stevensville is land in the drill's land mask, the channel is not
    let kent = sc.plane.to_local(lookout::core::geo::LatLon::new(38.98, -76.32));
    assert!(sc.land.is_land(kent));
    assert!(!sc.land.is_land(sc.plane.to_local(sc.route.waypoints[0].position)));
    // the route check of a 7 m draught with 2 m under the keel finds nothing on the route
    assert_eq!(check_route(cell, &sc.route, 9.0, sc.own_ship.beam_m()), vec![]);
}

#[test]
fn own_ship_sails_the_chesapeake_route_and_its_traffic_stays_in_the_water() {
    let sc = chesapeake();
    let mut sim = Sim::new(sc.clone());
    sim.set_radar(false);
    let (mut ev, mut t, mut seen) = (Vec::new(), sc.start, 0);
    while !sim.finished() && t.seconds_since(sc.start) < 150.0 * 60.0 {
        t = t.plus_seconds(10.0);
        ev.clear();
        sim.run_until(t, &mut ev);
        let truth = sim.truth();
        assert!(sc.corridor.contains(truth.own.position), "own ship left the corridor at {t}");
        for (tg, _) in &truth.targets {
            seen += 1;
            assert!(!sc.land.is_land(tg.position), "{} on land at {t}", tg.name);
        }
    }
    assert!(sim.finished(), "own ship did not reach Plum Point in 150 min");
    assert!(seen > 500, "{seen} target samples");
}

/// Twelve minutes down the bay: the buoys and beacons in range are echoes the tracker follows as
/// fixed (slower than 1 kn), and the northbound bulk carrier, head-on, is tracked from 2.5 NM.
#[test]
fn the_buoys_are_echoes_the_tracker_holds_still_beside_the_ships() {
    let mut drill = Drill::new(chesapeake());
    let (mut on_marks, mut moving_on_marks, mut on_ships, mut head_on_checked) = (0, 0, 0, 0);
    for _ in 0..12 {
        drill.run(60.0);
        let pic = drill.engine().picture();
        let truth = drill.sim().truth();
        let marks = &drill.scenario().marks;
        // the bulk carrier comes head-on, its 190 m along the line of sight: once within 2.5 NM it
        // has a track (the still-echo map once took it for a pier until under 0.6 NM)
        for (s, _) in truth.targets.iter().filter(|(s, _)| s.name.starts_with("Bulk")) {
            let range_m = (s.position - truth.own.position).norm_m();
            let nearest_m = pic
                .targets
                .targets
                .iter()
                .map(|t| (t.track.position - s.position).norm_m())
                .fold(f64::MAX, f64::min);
            if range_m < 4600.0 && range_m > 1000.0 {
                head_on_checked += 1;
                assert!(nearest_m < 100.0, "the bulk carrier at {range_m:.0} m has no track (nearest {nearest_m:.0} m)");
            }
        }
        for t in &pic.targets.targets {
            let near = |p: lookout::core::geo::EastNorth| (p - t.track.position).norm_m();
            if marks.iter().any(|m| near(*m) < 60.0) {
                on_marks += 1;
                moving_on_marks += usize::from(t.track.speed_kn >= 1.0 && t.vector_valid);
            } else if truth.targets.iter().any(|(s, _)| near(s.position) < 150.0) {
                on_ships += 1;
            }
        }
    }
    eprintln!("track-minutes: on buoys and beacons {on_marks} ({moving_on_marks} moving), on ships {on_ships}");
    assert!(on_marks >= 5, "{on_marks} track-minutes on the buoys and beacons");
    assert_eq!(moving_on_marks, 0);
    assert!(on_ships >= 6, "{on_ships} track-minutes on the ships");
    assert!(head_on_checked >= 4, "{head_on_checked}");
}

/// Anti-grounding on the drill: ten minutes down the channel the autopilot starts holding 25°
/// off the leg, towards the western shoals. The alarm comes minutes before the ship, by the
/// simulator's truth, is over water shallower than its 9 m safety contour; before the fault the
/// planned route raises none.
#[test]
fn anti_grounding_warns_before_the_ship_reaches_water_shallower_than_its_safety_contour() {
    use lookout::core::enc::seabed::SeabedIndex;
    let mut sc = chesapeake();
    sc.own_ship.steering_fault = Some(lookout::core::sim::SteeringFaultSpec {
        at_min: 10.0,
        course_offset_deg: 25.0,
    });
    let seabed = SeabedIndex::new(sc.enc.as_deref().unwrap());
    let safety_m = sc.own_ship.draught_m + sc.own_ship.ukc_m;
    assert_eq!(safety_m, 9.0);
    let (steps, truth, raised) = crate::monitor::sail(sc, 30.0);
    let start = truth[0].0;
    let aground = truth
        .iter()
        .find(|(_, p)| seabed.least_depth_m(*p).is_none_or(|d| d < safety_m))
        .map(|(t, _)| *t)
        .expect("the ship reaches shallow water");
    let alarm = raised
        .iter()
        .find(|(_, k)| k == "route:grounding")
        .map(|(t, _)| *t)
        .expect("an anti-grounding alarm");
    let fault = start.plus_seconds(600.0);
    assert!(alarm > fault, "alarm {:.0} s before the fault", fault.seconds_since(alarm));
    let warned_s = aground.seconds_since(alarm);
    eprintln!(
        "anti-grounding alarm {:.1} min after the fault, {:.1} min before the ship is over less than 9 m",
        alarm.seconds_since(fault) / 60.0,
        warned_s / 60.0
    );
    assert!(warned_s >= 3.0 * 60.0, "warned only {warned_s:.0} s ahead");
    // what the step said
    let said = steps.iter().find(|r| r.lookahead.grounding.is_some()).unwrap();
    let g = said.lookahead.grounding.as_ref().unwrap();
    // the first hazard seen may be a wreck with less water over it than the chart's contour
    // next deeper than 9 m (9.1 m), or of unknown depth, out in deep water
    let wreck_too_shallow = g.what.ends_with("depth unknown") || g.what.split(' ').nth(1).and_then(|d| d.parse::<f64>().ok()).is_some_and(|d| d < 9.1);
    match g.kind {
        lookout::core::enc::route_check::HazardKind::Danger => assert!(wreck_too_shallow, "{g:?}"),
        _ => assert!(seabed.least_depth_m(g.position).is_none_or(|d| d < safety_m), "{g:?}"),
    }
    assert!(
        said.message_text(lookout::core::monitor::Language::English).contains("Anti-grounding"),
        "{:?}",
        said.messages
    );
}

/// The planned voyage, end to end, with the look-ahead running past each waypoint along the
/// course: no step sees a hazard, no anti-grounding alarm (the route is clear at 9 m).
#[test]
fn the_planned_chesapeake_voyage_raises_no_anti_grounding_alarm() {
    let (steps, _, raised) = crate::monitor::sail(chesapeake(), 125.0);
    assert!(steps.len() > 6000, "{}", steps.len());
    let seen: Vec<_> = steps.iter().filter_map(|r| r.lookahead.grounding.as_ref()).collect();
    assert!(seen.is_empty(), "{} steps saw a hazard, the first {:?}", seen.len(), seen.first());
    assert!(raised.iter().all(|(_, k)| k != "route:grounding"), "{raised:?}");
}

/// The radar fix works on the chart drill too: a library of radar frames from an earlier run of
/// the drill (6 minutes, a frame every 30 s), then the drill with another seed, GNSS jammed from
/// minute 2; at 4.5 minutes the navigator asks for the radar fix and confirms the proposal.
#[test]
fn the_radar_fix_brings_the_jammed_chesapeake_ship_back_within_50_m() {
    use lookout::core::engine::{PositionSource, RadarFixPicture};
    use lookout::core::sensors::Command;
    let dir = tempfile::tempdir().unwrap();
    let db_path = dir.path().join("library.db");
    let scenario = crate::util::root().join("assets/scenarios/chesapeake_jamming.toml");
    let (code, out, err) = crate::util::lookout(&[
        "sim",
        "--scenario",
        scenario.to_str().unwrap(),
        "--minutes",
        "6",
        "--out",
        db_path.to_str().unwrap(),
        "--frames-every-s",
        "30",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("12 radar frames"), "{out}");
    let db = lookout::core::voyage::VoyageDb::open_read_only(&db_path).unwrap();
    let library = std::sync::Arc::new(db.radar_library().unwrap());
    let mut sc = chesapeake();
    sc.seed = 77;
    sc.gnss_faults = vec![lookout::core::truth::GnssFault::jamming(2.0, 10.0)];
    let plane = sc.plane;
    let mut d = Drill::new(sc).with_radar_library(library);
    d.fast_forward(4.5 * 60.0);
    let before = d.engine().picture();
    assert_eq!(before.own_ship.source, PositionSource::DeadReckoning);
    let dr_error = (plane.to_local(before.own_ship.position.unwrap()) - d.sim().truth().own.position).norm_m();
    d.command(&Command::StartRadarFix);
    d.run(3.0);
    let pic = d.engine().picture();
    let Some(RadarFixPicture::Proposed(p)) = pic.radar_fix else {
        panic!("no proposal: {:?} refused {:?}", pic.radar_fix, pic.refused)
    };
    d.command(&Command::ConfirmRadarFix);
    let pic = d.engine().picture();
    assert_eq!(pic.own_ship.source, PositionSource::RadarFix);
    let fix_error = (plane.to_local(pic.own_ship.position.unwrap()) - d.sim().truth().own.position).norm_m();
    eprintln!(
        "Chesapeake: DR error {dr_error:.0} m before the fix; after confirming {fix_error:.0} m (J {:.2})",
        p.jaccard
    );
    assert!(fix_error < 50.0, "radar fix {fix_error:.0} m from truth");
}

/// The Chesapeake Bay Bridge (BRIDGE, 4 NM of deck across the bay north of the drill's start)
/// echoes on the simulated radar as the real one does, strong and long, and the tracker takes
/// it for land: no track on it. Own ship's on-land check and the monitor's distance to land
/// are to the land itself: a ship passes under the span.
#[test]
fn the_bay_bridge_echoes_as_land_and_gives_no_track() {
    use lookout::core::geo::{EastNorth, LatLon};
    let mut sc = chesapeake();
    sc.radar.range_nm = 6.0;
    let cell = sc.enc.clone().unwrap();
    let plane = sc.plane;
    // the bridge's spans: the lines named for it and the channel spans between them
    let spans: Vec<Vec<LatLon>> = cell
        .of_class("BRIDGE")
        .filter_map(|f| match &f.geometry {
            lookout::core::enc::Geometry::Line(parts) => Some(parts.clone()),
            _ => None,
        })
        .flatten()
        .filter(|l| l.iter().all(|p| p.lat_deg > 38.98 && p.lon_deg > -76.45 && p.lon_deg < -76.33))
        .collect();
    let deck: Vec<EastNorth> = spans
        .iter()
        .flat_map(|l| l.windows(2))
        .flat_map(|w| {
            // a point every 50 m along the deck
            let (a, b) = (plane.to_local(w[0]), plane.to_local(w[1]));
            let n = ((b - a).norm_m() / 50.0).ceil().max(1.0) as usize;
            (0..n).map(move |k| a + (b - a) * (k as f64 / n as f64))
        })
        .collect();
    assert!(deck.len() * 50 > 6000, "{} points", deck.len());
    // mid-bay, the point of the deck farthest from the land
    let from_land = |p: &EastNorth| sc.coast_distance.distance_m(plane.to_latlon(*p));
    let mid = *deck.iter().max_by(|a, b| from_land(a).total_cmp(&from_land(b))).unwrap();
    assert!(sc.echoing_land.is_land(mid), "the deck is in the radar's land");
    assert!(!sc.land.is_land(mid), "not in own ship's on-land check");
    assert!(from_land(&mid) > 3000.0, "nor in the monitor's distance to land: {:.0} m", from_land(&mid));
    let mut drill = Drill::new(sc);
    let (mut echoes, mut probed) = (0, 0);
    for _ in 0..3 {
        drill.run(60.0);
        let pic = drill.engine().picture();
        let own = drill.sim().truth().own.position;
        // the deck within 5 NM: echoes on it, and no track within 200 m of it
        let in_range: Vec<EastNorth> = deck.iter().copied().filter(|p| (*p - own).norm_m() < 9000.0).collect();
        for p in in_range.iter().step_by(8) {
            let d = *p - own;
            probed += 1;
            echoes += usize::from(pic.radar_image.sample(d.bearing_deg(), d.norm_m()) > 100);
        }
        for t in &pic.targets.targets {
            let near = in_range.iter().map(|p| (*p - t.track.position).norm_m()).fold(f64::MAX, f64::min);
            assert!(near > 200.0, "track {} {near:.0} m from the bridge, {:.1} kn", t.track.id, t.track.speed_kn);
        }
    }
    eprintln!("{echoes} of {probed} points of the deck echo; {} m of deck", deck.len() * 50);
    assert!(probed > 10 && echoes * 2 > probed, "{echoes} of {probed} points of the deck echo");
}
