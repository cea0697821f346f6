//! ATA end to end on the simulated radar's video: the tracks lie on the drill's ships.

use lookout::core::drill::Drill;
use lookout::core::sim::Scenario;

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
