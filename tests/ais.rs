//! AIS against the radar: on the demo drill, AIS reports sent from the simulator's true traffic
//! are associated with the radar tracks of the same ships, and a report that disagrees is not.

use crate::util::{ais_type1, demo_scenario};
use lookout::core::drill::Drill;
use lookout::core::sensors::SensorEvent;
use lookout::core::sim::Scenario;

#[test]
fn ais_targets_are_associated_with_the_radar_tracks_of_the_same_ships() {
    let mut drill = Drill::new(Scenario::load(&demo_scenario()).unwrap());
    drill.fast_forward(26.0 * 60.0);
    drill.run(45.0);
    let firm: Vec<_> = drill
        .engine()
        .picture()
        .targets
        .targets
        .iter()
        .filter(|t| t.track.status == lookout::core::ata::TrackStatus::Firm)
        .cloned()
        .collect();
    assert!(!firm.is_empty(), "radar tracks after 45 s");
    let truth = drill.sim().truth();
    let t = drill.time();
    let plane = drill.scenario().plane;
    // each true ship with a firm track on it reports by AIS; one more report, 1.2 km off, lies
    let mut expect = Vec::new();
    for (k, (ship, at)) in truth.targets.iter().enumerate() {
        let Some(track) = firm.iter().min_by(|a, b| {
            (a.track.position - ship.position)
                .norm_m()
                .total_cmp(&(b.track.position - ship.position).norm_m())
        }) else {
            continue;
        };
        if (track.track.position - ship.position).norm_m() > 100.0 {
            continue;
        }
        let mmsi = 440_000_001 + k as u32;
        let line = ais_type1(
            mmsi,
            at.lat_deg,
            at.lon_deg,
            ship.speed_kn,
            ship.course_deg,
            ship.course_deg.round() as u32 % 360,
        );
        drill.inject(SensorEvent::Nmea { time: t, line });
        expect.push((mmsi, track.track.id));
        let off = plane.to_latlon(ship.position + lookout::core::geo::EastNorth::new(1200.0, 0.0));
        let liar = ais_type1(mmsi + 100, off.lat_deg, off.lon_deg, ship.speed_kn, ship.course_deg, 0);
        drill.inject(SensorEvent::Nmea { time: t, line: liar });
    }
    assert!(!expect.is_empty());
    let pic = drill.engine().picture();
    for (mmsi, id) in &expect {
        let a = pic.ais.iter().find(|a| a.target.mmsi == *mmsi).expect("AIS target shown");
        assert_eq!(a.track, Some(*id), "MMSI {mmsi} should be radar track {id}");
        let liar = pic.ais.iter().find(|a| a.target.mmsi == mmsi + 100).unwrap();
        assert_eq!(liar.track, None, "a report 1.2 km off is not the same ship");
        assert!(a.cpa_m.is_some() && a.tcpa_s.is_some());
    }
}

/// The GoFree log at Harlingen: own ship moored (0.1 kn of GNSS noise), 158 AIS targets, most
/// moored too. None is dangerous at any second, and no AIS alarm is raised. Before, two moored
/// ships 0.27 and 0.37 NM off were drawn red with a TCPA the noise chose, and no alarm came.
#[test]
fn moored_ships_seen_from_a_moored_ship_are_not_dangerous() {
    let imported = lookout::core::import::import_nmea_log(&crate::util::root().join("tests/data/nmea/gofree-merrimac.log"), None).unwrap();
    let mut engine = lookout::core::engine::Engine::default();
    let (mut judged, mut most_ais, mut last) = (0, 0, None);
    for ev in &imported.events {
        engine.handle(ev);
        if last.is_none_or(|t: lookout::core::time::UtcTime| ev.time().seconds_since(t) >= 1.0) {
            last = Some(ev.time());
            let pic = engine.picture();
            let red: Vec<u32> = pic.ais.iter().filter(|a| a.dangerous).map(|a| a.target.mmsi).collect();
            assert!(red.is_empty(), "dangerous at {}: {red:?}", ev.time());
            most_ais = most_ais.max(pic.ais.iter().filter(|a| a.range_m.is_some()).count());
            judged += 1;
        }
    }
    assert!(judged > 100 && most_ais > 100, "{judged} seconds, {most_ais} AIS targets placed");
    let ais_alarms: Vec<String> = engine
        .alert_events_since(0)
        .iter()
        .map(|e| e.key.to_string())
        .filter(|k| k.starts_with("ais_cpa"))
        .collect();
    assert!(ais_alarms.is_empty(), "{ais_alarms:?}");
}

/// An AIS ship the radar does not see, 1 NM ahead on the drill and steering for own ship at
/// 12 kn, is dangerous and raises its CPA/TCPA alarm, named by its MMSI.
#[test]
fn an_ais_ship_closing_on_own_ship_raises_its_alarm() {
    let mut drill = Drill::new(Scenario::load(&demo_scenario()).unwrap());
    drill.run(90.0);
    let pic = drill.engine().picture();
    let (own, heading) = (pic.own_ship.position.unwrap(), pic.own_ship.cog_deg.unwrap());
    let plane = lookout::core::geo::LocalPlane::new(own);
    let at = plane.to_latlon(lookout::core::geo::EastNorth::from_polar(lookout::core::geo::NM_M, heading));
    let line = ais_type1(
        440_000_777,
        at.lat_deg,
        at.lon_deg,
        12.0,
        (heading + 180.0) % 360.0,
        ((heading + 180.0) % 360.0).round() as u32,
    );
    let seq = drill.engine().alert_events_since(0).last().map_or(0, |e| e.seq + 1);
    drill.inject(SensorEvent::Nmea { time: drill.time(), line });
    drill.run(3.0);
    let a = drill
        .engine()
        .picture()
        .ais
        .into_iter()
        .find(|a| a.target.mmsi == 440_000_777)
        .expect("the AIS ship");
    assert!(a.dangerous, "{a:?}");
    let raised: Vec<String> = drill
        .engine()
        .alert_events_since(seq)
        .iter()
        .filter(|e| e.what == "raised")
        .map(|e| e.key.to_string())
        .collect();
    assert!(raised.contains(&"ais_cpa:440000777".to_string()), "{raised:?}");
}
