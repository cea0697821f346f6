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
