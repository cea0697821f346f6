//! ATA end to end on the simulated radar's video: the tracks lie on the drill's ships.

use lookout::core::ata::TrackStatus;
use lookout::core::drill::Drill;
use lookout::core::geo::NM_M;
use lookout::core::sensors::Command;
use lookout::core::sim::Scenario;
use std::collections::BTreeMap;

/// Twenty minutes of the demo drill, the tracks looked at once a minute against the simulator's
/// truth: a track within 150 m of a ship is on it. Off the ships, a track slower than 1 kn is a
/// fixed echo (the smeared face of a pier or shore just off the charted land, which a radar
/// tracks too); a faster one is a false track.
#[test]
fn tracks_from_the_drills_radar_video_lie_on_its_ships() {
    let mut drill = Drill::new(Scenario::load(&crate::util::demo_scenario()).unwrap());
    let (mut on_ships, mut fixed, mut moving, mut plots) = (0u32, 0u32, 0u32, 0usize);
    for _ in 0..20 {
        drill.run(60.0);
        let pic = drill.engine().picture();
        let truth = drill.sim().truth();
        plots = plots.max(pic.targets.plots_last_scan);
        for t in &pic.targets.targets {
            let d = truth
                .targets
                .iter()
                .map(|(s, _)| (s.position - t.track.position).norm_m())
                .fold(f64::MAX, f64::min);
            match (d < 150.0, t.track.speed_kn < 1.0) {
                (true, _) => on_ships += 1,
                (false, true) => fixed += 1,
                (false, false) => moving += 1,
            }
        }
    }
    eprintln!("20 min of the drill, track-minutes: on ships {on_ships}, fixed echoes {fixed}, false {moving}; at most {plots} plots a scan");
    assert!(on_ships >= 25, "{on_ships} track-minutes on the ships");
    assert!(moving <= 6, "{moving} track-minutes of false moving tracks");
    assert!(plots <= 12, "{plots} plots in one scan: clutter is getting through");
}

/// The navigator changes range twice (3 → 6 → 3 NM): the picture is cleared and extraction
/// starts again at the new scale, but the tracks are in metres — each firm track on a ship
/// keeps its number and its ship.
#[test]
fn tracks_keep_their_ships_across_range_changes() {
    let mut drill = Drill::new(Scenario::load(&crate::util::demo_scenario()).unwrap());
    drill.run(240.0);
    // firm track → the ship it is on
    let on_ships = |drill: &Drill| -> BTreeMap<u32, usize> {
        let truth = drill.sim().truth();
        drill
            .engine()
            .picture()
            .targets
            .targets
            .iter()
            .filter(|t| t.track.status == TrackStatus::Firm)
            .filter_map(|t| {
                let (ship, d) = truth
                    .targets
                    .iter()
                    .enumerate()
                    .map(|(i, (s, _))| (i, (s.position - t.track.position).norm_m()))
                    .min_by(|a, b| a.1.total_cmp(&b.1))?;
                (d < 150.0).then_some((t.track.id, ship))
            })
            .collect()
    };
    let before = on_ships(&drill);
    assert!(before.len() >= 2, "{before:?}");
    for range_nm in [6.0, 3.0] {
        drill.command(&Command::SetRadarRange { range_m: range_nm * NM_M });
        drill.run(30.0);
        let after = on_ships(&drill);
        let kept = before.iter().filter(|(id, ship)| after.get(id) == Some(ship)).count();
        eprintln!("range {range_nm} NM: {kept} of {} ship tracks kept ({before:?} → {after:?})", before.len());
        assert!(kept * 5 >= before.len() * 4, "at {range_nm} NM: {before:?} → {after:?}");
    }
}
