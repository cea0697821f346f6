//! The engine's own-ship handling end to end: GNSS, then dead reckoning, and what goes out.

use super::scan::SPOKE_HEADING_HOLD_S;
use super::*;
use crate::core::geo::{KN_MS, LatLon};
use crate::core::nmea::{FixQuality, gga, hdt, rmc};

fn fix(t: UtcTime, q: FixQuality) -> Vec<SensorEvent> {
    let p = LatLon::new(37.4, 126.5);
    vec![
        SensorEvent::Nmea {
            time: t,
            line: gga("GP", t, Some(p), q, 9, 0.9),
        },
        SensorEvent::Nmea {
            time: t,
            line: rmc("GP", t, Some(p), q, 10.0, 90.0),
        },
    ]
}

#[test]
fn gnss_then_dead_reckoning_after_five_seconds() {
    let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
    let mut e = Engine::default();
    for ev in fix(t0, FixQuality::Gps) {
        e.handle(&ev);
    }
    assert_eq!(e.picture().own_ship.source, PositionSource::Gnss);
    // silence: after 5 s without a fix the engine dead-reckons
    let mut quiet = e.clone();
    for s in 1..=6 {
        quiet.handle(&SensorEvent::Nmea {
            time: t0.plus_seconds(s as f64),
            line: hdt("HE", 90.0),
        });
        assert_eq!(quiet.picture().own_ship.source == PositionSource::DeadReckoning, s > 5, "silent at {s} s");
    }
    assert!(
        e.picture().own_ship.sentences(e.time(), "EC").unwrap()[0].contains(",1,"),
        "a GNSS position goes out as quality 1"
    );
    // a receiver that says it has no fix: dead reckoning at once, and the loss alarm
    for s in 1..=6 {
        for ev in fix(t0.plus_seconds(s as f64), FixQuality::Invalid) {
            e.handle(&ev);
        }
        let pic = e.picture();
        assert_eq!(pic.own_ship.source, PositionSource::DeadReckoning, "at {s} s");
        assert!(pic.alerts.iter().any(|a| a.key == "gnss:lost"));
    }
    // the dead-reckoned position goes out as estimated: GGA quality 6, RMC mode E
    let [gga_out, rmc_out] = e.picture().own_ship.sentences(e.time(), "EC").unwrap();
    let NmeaData::Fix(g) = crate::core::nmea::parse_line(&gga_out).unwrap().data else {
        panic!("{gga_out}")
    };
    assert_eq!(g.quality, FixQuality::Estimated, "{gga_out}");
    assert!(rmc_out.contains(",E*"), "{rmc_out}");
    let p = e.picture().own_ship.position.unwrap();
    let moved = crate::core::geo::distance_m(LatLon::new(37.4, 126.5), p);
    assert!((moved - 6.0 * 10.0 * KN_MS).abs() < 0.5, "{moved}");
    e.handle(&SensorEvent::Nmea {
        time: t0.plus_seconds(7.0),
        line: "$GPGGA,garbage*00".into(),
    });
    assert_eq!(e.picture().input.nmea_errors, 1);
    e.handle(&SensorEvent::Nmea {
        time: t0.plus_seconds(7.0),
        line: hdt("HE", 91.0),
    });
    assert_eq!(e.picture().own_ship.heading_deg, Some(91.0));
    // broken spokes are ignored, not a panic
    for (spr, n, range) in [(0u16, 1024usize, 1000.0f32), (2048, 0, 1000.0), (2048, 16, 0.0), (2048, 16, f32::NAN)] {
        let s = crate::core::sensors::Spoke {
            time: t0.plus_seconds(7.5),
            spokes_per_rev: spr,
            angle_rel_bow: 3,
            heading_deg: Some(f32::NAN),
            range_m: range,
            samples: vec![200; n],
        };
        e.handle(&SensorEvent::Radar(s));
    }
    let nan_heading = crate::core::sensors::Spoke {
        time: t0.plus_seconds(7.6),
        spokes_per_rev: 2048,
        angle_rel_bow: 3,
        heading_deg: Some(f32::NAN),
        range_m: 1000.0,
        samples: vec![200; 64],
    };
    e.handle(&SensorEvent::Radar(nan_heading));
    assert_eq!(e.picture().input.spokes, 5);
}

/// A spoke of a 2048-azimuth radar at 1 NM with no echo, at `angle_rel_bow`, carrying `heading_deg`.
fn empty_spoke(time: UtcTime, angle_rel_bow: u16, heading_deg: Option<f32>) -> SensorEvent {
    SensorEvent::Radar(crate::core::sensors::Spoke {
        time,
        spokes_per_rev: 2048,
        angle_rel_bow,
        heading_deg,
        range_m: 1852.0,
        samples: vec![0; 512],
    })
}

/// A radar with no heading draws head up: its picture is not north up, so the radar fix (which
/// matches north-up library frames, ±3° at most) is refused, not proposed turned, and one
/// running ends when the heading goes.
#[test]
fn the_radar_fix_is_refused_on_a_head_up_picture() {
    let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
    let mut e = Engine::default().with_radar_library(Arc::new(crate::core::fix::RadarLibrary::default()));
    for ev in fix(t0, FixQuality::Gps) {
        e.handle(&ev);
    }
    let spoke = |angle_rel_bow: u16, heading_deg: Option<f32>| empty_spoke(t0.plus_seconds(0.5), angle_rel_bow, heading_deg);
    e.handle(&spoke(0, None));
    e.command(&Command::StartRadarFix);
    let refused = e.picture().refused.expect("refused");
    assert!(refused.contains("needs a heading"), "{refused}");
    // the same picture with the heading in its spokes: no longer refused for that
    e.handle(&spoke(1, Some(90.0)));
    e.command(&Command::StartRadarFix);
    assert!(e.picture().refused.is_none_or(|r| !r.contains("heading")), "{:?}", e.picture().refused);
    // and a fix under way whose heading goes (the picture turns head up, once the spokes'
    // heading has been silent for longer than it is carried) ends, refused
    e.handle(&empty_spoke(t0.plus_seconds(0.5 + SPOKE_HEADING_HOLD_S + 0.5), 2, None));
    let refused = e.picture().refused.expect("refused once the picture is head up");
    assert!(refused.contains("needs a heading"), "{refused}");
}

/// A gyro that falls silent is not believed for ever: after five seconds its heading is not
/// shown, and a radar whose spokes carry none draws head up (the frame the tracks are in).
#[test]
fn a_silent_gyro_loses_its_heading_after_five_seconds() {
    let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
    let mut e = Engine::default();
    e.handle(&SensorEvent::Nmea {
        time: t0,
        line: hdt("HE", 90.0),
    });
    for s in 1..=7 {
        let t = t0.plus_seconds(s as f64);
        for ev in fix(t, FixQuality::Gps) {
            e.handle(&ev);
        }
        e.handle(&empty_spoke(t, s as u16, None));
        let pic = e.picture();
        let silent = s > 5;
        assert_eq!(pic.own_ship.heading_deg.is_none(), silent, "at {s} s: {:?}", pic.own_ship.heading_deg);
        assert_eq!(
            pic.radar.frame == crate::core::picture::RadarFrame::HeadUpRelative,
            silent,
            "at {s} s: {:?}",
            pic.radar.frame
        );
        // and its loss is a warning, not only an indication
        let alert = pic
            .alerts
            .iter()
            .find(|a| a.key == crate::core::alerts::AlertKey::Sensor(crate::core::alerts::SensorAlert::Heading));
        assert_eq!(alert.map(|a| a.priority), silent.then_some(crate::core::alerts::Priority::Warning), "at {s} s");
    }
    // the gyro speaks again: the alert is rectified (once the bridge alert rules' hold is over)
    for s in 8..=8 + crate::core::alerts::AlertTiming::default().clear_hold_s.ceil() as i32 {
        let t = t0.plus_seconds(s as f64);
        e.handle(&SensorEvent::Nmea {
            time: t,
            line: hdt("HE", 90.0),
        });
        fix(t, FixQuality::Gps).iter().for_each(|ev| _ = e.handle(ev));
    }
    let heading_alert = e.picture().alerts.into_iter().find(|a| a.key.to_string() == "sensor:heading");
    assert!(
        heading_alert
            .as_ref()
            .is_none_or(|a| a.state != crate::core::alerts::AlertState::ActiveUnacknowledged),
        "{heading_alert:?}"
    );
}

/// A radar whose spokes drop their heading now and then (a heading sensor on the radar's bus
/// that misses a beat) keeps its frame for five seconds, as a silent gyro is kept: the tracking
/// frame does not flap between north up and head up, which would move every track each time.
#[test]
fn a_heading_missing_from_a_few_spokes_does_not_change_the_frame() {
    let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
    let mut e = Engine::default();
    let frame_after = |e: &mut Engine, s: f64, heading: Option<f32>| {
        e.handle(&empty_spoke(t0.plus_seconds(s), (s * 10.0) as u16, heading));
        e.picture().radar.frame
    };
    use crate::core::picture::RadarFrame::{HeadUpRelative, NorthUpRelative};
    assert_eq!(frame_after(&mut e, 0.0, Some(45.0)), NorthUpRelative);
    for s in [0.5, 1.0, 2.0, 4.9] {
        assert_eq!(frame_after(&mut e, s, None), NorthUpRelative, "at {s} s without a heading");
    }
    assert_eq!(frame_after(&mut e, 5.5, None), HeadUpRelative, "gone for good after five seconds");
    assert_eq!(frame_after(&mut e, 6.0, Some(45.0)), NorthUpRelative, "and back with the next heading");
}

/// The display keeps trails and markers in the frame too: the picture counts the changes and
/// says how the last one turned and moved things, as the tracks were.
#[test]
fn the_picture_says_how_its_frame_changed() {
    let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
    let mut e = Engine::default();
    let mut change_after = |s: f64, heading: Option<f32>| {
        e.handle(&empty_spoke(t0.plus_seconds(s), (s * 10.0) as u16, heading));
        let radar = e.picture().radar;
        (radar.frame_changes, radar.last_frame_change.map(|c| c.turn_deg))
    };
    // the engine starts on the chart: a spoke with a heading and no position is north up, not
    // turned
    assert_eq!(change_after(0.0, Some(45.0)), (1, Some(0.0)));
    assert_eq!(change_after(2.0, None).0, 1, "a heading missed a moment is no change");
    assert_eq!(change_after(5.5, None), (2, Some(-45.0)), "head up again, from the last heading");
    assert_eq!(change_after(6.0, Some(50.0)), (3, Some(50.0)), "north up from the new heading");
}

#[test]
fn the_sweep_goes_round_only_while_spokes_come() {
    let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
    let mut e = Engine::default();
    let nmea = |s: f64| SensorEvent::Nmea {
        time: t0.plus_seconds(s),
        line: "$HEHDT,10.0,T*1E".into(),
    };
    let sweeping = |e: &Engine| {
        let p = e.picture();
        p.radar.sweeping(p.time)
    };
    e.handle(&nmea(0.0));
    assert!(!sweeping(&e), "no radar yet");
    e.handle(&empty_spoke(t0.plus_seconds(1.0), 0, Some(10.0)));
    e.handle(&empty_spoke(t0.plus_seconds(1.01), 1, Some(10.0)));
    assert!(sweeping(&e));
    e.handle(&nmea(4.0));
    assert!(sweeping(&e), "a spoke 3 s ago");
    e.handle(&nmea(7.0));
    assert!(!sweeping(&e), "the radar silent for 6 s: standby");
}
