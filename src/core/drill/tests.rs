//! The drill: determinism and tracking from the video.

use super::*;
use crate::core::ata::TrackStatus;
use crate::core::engine::PositionSource;
use crate::core::geo::KN_MS;

/// The engine is deterministic: the same events give the same Picture, and the same
/// radar image, whatever the step pattern.
#[test]
fn same_events_same_picture() {
    let sc = crate::core::sim::tests::demo();
    let (mut a, mut b) = (Drill::new(sc.clone()), Drill::new(sc));
    a.run(7.5);
    for _ in 0..75 {
        b.run(0.1);
    }
    let (pa, pb) = (a.engine().picture(), b.engine().picture());
    assert_eq!(pa.time, pb.time);
    assert_eq!(pa, pb);
    assert!(a.engine().radar_image() == b.engine().radar_image());
    assert_eq!(pa.own_ship.source, PositionSource::Gnss);
    assert!(pa.input.spokes > 6000 && pa.input.nmea_errors == 0, "{:?}", pa.input);
    // a range change reaches the simulated radar and the image
    a.command(&Command::SetRadarRange { range_m: 6.0 * NM_M });
    a.run(1.0);
    assert_eq!(a.engine().picture().radar.range_m, (6.0 * NM_M) as f32 as f64);
}

/// From the radar video alone, the engine tracks the drill's traffic: every ship of 50 m
/// and more within 2.5 NM has a firm track within 150 m of it, moving as it does.
#[test]
fn tracks_the_drill_traffic_from_the_video() {
    let sc = crate::core::sim::tests::demo();
    let mut d = Drill::new(sc);
    d.fast_forward(23.0 * 60.0);
    d.run(150.0);
    let pic = d.engine().picture();
    let truth = d.sim().truth();
    let mut checked = 0;
    for (t, _) in truth.targets.iter().filter(|(t, _)| t.length_m >= 50.0) {
        let range = (t.position - truth.own.position).norm_m();
        if range > 2.5 * NM_M || range < 400.0 {
            continue;
        }
        checked += 1;
        let best = pic
            .targets
            .targets
            .iter()
            .filter(|x| x.track.status == TrackStatus::Firm)
            .min_by(|a, b| (a.track.position - t.position).norm_m().total_cmp(&(b.track.position - t.position).norm_m()));
        let best = best.unwrap_or_else(|| panic!("{} at {range:.0} m has no track; targets {:?}", t.name, pic.targets.targets.len()));
        let miss = (best.track.position - t.position).norm_m();
        assert!(miss < 150.0, "{}: nearest track {miss:.0} m away", t.name);
        assert!(
            (best.track.speed_kn - t.speed_kn).abs() < 2.5,
            "{}: speed {:.1} kn, truth {:.1}",
            t.name,
            best.track.speed_kn,
            t.speed_kn
        );
        assert!(
            crate::core::ata::angle_error_deg(best.track.course_deg, t.course_deg) < 15.0 || t.speed_kn * KN_MS < 1.0,
            "{}: course {:.0}, truth {:.0}",
            t.name,
            best.track.course_deg,
            t.course_deg
        );
    }
    assert!(checked >= 1, "no ship in range to check");
    assert!(pic.targets.scans >= 55, "{} scans", pic.targets.scans);
}
