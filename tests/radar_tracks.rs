//! Real radar captures through the whole engine, as `gui --replay` plays them: radars with no
//! position or heading make head-up scans and tracks, and a navigator's range changes rescale
//! the picture while the tracks keep their places.

use crate::util::root;
use lookout::core::ata::TrackStatus;
use lookout::core::picture::{Picture, RadarFrame};
use lookout::core::replay::Replay;
use std::collections::BTreeMap;

/// The capture imported into a voyage database in a temporary folder, and a replay of it.
pub fn replay_of(capture: &str) -> (tempfile::TempDir, Replay) {
    let dir = tempfile::tempdir().unwrap();
    let db_path = dir.path().join("capture.db");
    let got = lookout::core::import::import_pcap(&root().join("tests/data/radar").join(capture), |_| {}).unwrap();
    let mut db = lookout::core::voyage::VoyageDb::create(&db_path).unwrap();
    lookout::core::import::write_voyage(&mut db, capture, &got, |_, _| {}).unwrap();
    drop(db);
    let replay = Replay::open(&db_path, None).unwrap();
    (dir, replay)
}

/// Every scan's picture, to the end of the recording.
fn scans(replay: &mut Replay) -> Vec<Picture> {
    let mut out = Vec::new();
    while replay.step_scan().unwrap() {
        out.push(replay.picture());
    }
    out.push(replay.picture());
    out
}

/// The speeds of the picture's firm targets, knots.
fn firm_speeds_kn(picture: &Picture) -> Vec<f64> {
    picture
        .targets
        .targets
        .iter()
        .filter(|t| t.track.status == TrackStatus::Firm)
        .map(|t| t.track.speed_kn)
        .collect()
}

/// Radars with no heading and no position: the picture is head up around the antenna, scans
/// are made and targets tracked in the radar's own frame, whatever the brand.
#[test]
fn radars_without_position_or_heading_make_head_up_scans_and_tracks() {
    for (capture, min_scans) in [
        ("navico_4g_no_position.pcap.gz", 15),
        ("raymarine_e120_tx_standby.pcapng.gz", 3),
        ("raymarine_quantum2_power_up_transmit.pcapng.gz", 8),
    ] {
        let (_dir, mut replay) = replay_of(capture);
        let pictures = scans(&mut replay);
        let last = pictures.last().unwrap();
        assert_eq!(last.radar.frame, RadarFrame::HeadUpRelative, "{capture}");
        assert!(last.own_ship.position.is_none() && last.own_ship.heading_deg.is_none(), "{capture}");
        assert!(last.targets.scans >= min_scans, "{capture}: {} scans", last.targets.scans);
        let firm = last.targets.targets.iter().filter(|t| t.track.status == TrackStatus::Firm).count();
        assert!(firm > 0, "{capture}: no firm target");
        assert!(
            last.targets.targets.iter().all(|t| t.position.is_none()),
            "{capture}: no chart position without a fix"
        );
    }
}

/// The 4G at its berth: most of the moored boats and pier ends it tracks are still — the median
/// firm track is under 1 kn, four in five under 3 kn. A guard at today's level, not the goal:
/// the rest are false tracks on the piers (BENCHMARKS.md counts them). A still track lost
/// where its echo has become land-like is no lost target: one lost-target warning is left of
/// the two the replay gave before that rule.
#[test]
fn a_moored_boat_s_radar_tracks_still_echoes_as_still() {
    let (_dir, mut replay) = replay_of("navico_4g_no_position.pcap.gz");
    let pictures = scans(&mut replay);
    let last = pictures.last().unwrap();
    assert!((last.radar.range_m - 488.0).abs() < 1.0, "{}", last.radar.range_m);
    let mut speeds = firm_speeds_kn(last);
    speeds.sort_by(f64::total_cmp);
    let n = speeds.len();
    eprintln!("4G: {n} firm targets, speeds {speeds:.2?}");
    assert!(n >= 10, "{n} firm targets");
    assert!(speeds[n / 2] < 1.0, "median {:.2} kn", speeds[n / 2]);
    assert!(speeds[n * 4 / 5] < 3.0, "80th percentile {:.2} kn", speeds[n * 4 / 5]);
    let lost: std::collections::BTreeSet<String> = pictures
        .iter()
        .flat_map(|p| p.alerts.iter().map(|a| a.key.to_string()))
        .filter(|k| k.starts_with("lost:"))
        .collect();
    assert!(lost.len() <= 1, "lost-target warnings: {lost:?}");
}

/// The HALO20's navigator steps through six ranges in the first six scans, then stays on
/// 3 183 m: the picture follows each (its range is the spokes'), a track held across a change
/// stays where it was, in metres, and the last range has tracks.
#[test]
fn a_range_change_rescales_the_picture_and_tracks_keep_their_places() {
    let (_dir, mut replay) = replay_of("navico_halo20_range_changes.pcap.gz");
    let pictures = scans(&mut replay);
    let ranges: Vec<f64> = pictures.iter().map(|p| p.radar.range_m.round()).collect();
    assert_eq!(ranges[..7], [796.0, 98.0, 12732.0, 25465.0, 57860.0, 38197.0, 3183.0], "{ranges:?}");
    assert!(ranges[6..].iter().all(|&r| r == 3183.0), "{ranges:?}");
    let mut across = Vec::new();
    for w in pictures.windows(2) {
        if (w[0].radar.range_m - w[1].radar.range_m).abs() < 1.0 {
            continue;
        }
        let before: BTreeMap<u32, &lookout::core::picture::Target> = w[0].targets.targets.iter().map(|t| (t.track.id, t)).collect();
        for t in &w[1].targets.targets {
            let Some(b) = before.get(&t.track.id) else { continue };
            let dt = t.track.time.seconds_since(b.track.time);
            let moved = (t.track.position - b.track.position).norm_m();
            across.push((t.track.id, moved - b.track.velocity.norm_m() * dt));
        }
    }
    // the navigator stepped through the ranges in the first seconds, before anything was
    // tracked (the centre blob at 31 NM made a false track until the extractor left out the
    // main bang): a track held across a change must not jump; `tests/ata.rs` holds the
    // drill's ship tracks across two changes
    assert!(across.iter().all(|j| j.1.abs() < 30.0), "{across:?}");
    // and the picture at the last range has tracks
    assert!(!pictures.last().unwrap().targets.targets.is_empty());
}

/// The drill's ferry closes slowly on own ship along the line of sight; at 1.5 NM its echo
/// overlaps itself from scan to scan and the stationary-echo map took its smear for a pier, so
/// the ferry was lost after half a minute (found in the real window). A firm track under way
/// keeps its plots: the ferry is tracked, never lost, and not marked still.
#[test]
fn a_ship_closing_slowly_at_short_range_is_not_taken_for_a_pier() {
    use lookout::core::drill::Drill;
    use lookout::core::sensors::Command;
    let sc = lookout::core::sim::Scenario::load(&crate::util::demo_scenario()).unwrap();
    let mut d = Drill::new(sc);
    d.command(&Command::SetRadarRange {
        range_m: 1.5 * lookout::core::geo::NM_M,
    });
    let mut seen = Vec::new();
    for _ in 0..36 {
        d.run(2.5);
        let p = d.picture();
        seen.push(p.targets.targets.iter().map(|t| (t.track.id, t.track.status)).collect::<Vec<_>>());
    }
    // firm from the third scan, the same track to the end
    let ferry = seen[4].first().expect("the ferry tracked by the fifth scan").0;
    for (k, s) in seen.iter().enumerate().skip(4) {
        assert!(s.contains(&(ferry, TrackStatus::Firm)), "scan {k}: {s:?} (all: {seen:?})");
    }
    assert!(
        d.picture().alerts.iter().all(|a| !a.key.to_string().starts_with("lost")),
        "{:?}",
        d.picture().alerts
    );
    assert!(d.engine().last_plots().iter().all(|p| !p.still), "{:?}", d.engine().last_plots());
}

/// The HALO20's boat swings at its mooring, about ±1.6° every half minute, and the capture has
/// no heading: read from the picture, the swing steadies the tracks, so the still echoes it
/// tracks are still. Unsteadied, all five drifted across the line of sight at 1.9–9.5 kn.
#[test]
fn a_boat_swinging_at_its_mooring_tracks_still_echoes_as_still() {
    let (_dir, mut replay) = replay_of("navico_halo20_range_changes.pcap.gz");
    let pictures = scans(&mut replay);
    let swings: Vec<f64> = pictures.iter().filter_map(|p| p.radar.swing_deg).collect();
    let (lo, hi) = swings.iter().fold((f64::MAX, f64::MIN), |(lo, hi), s| (lo.min(*s), hi.max(*s)));
    assert!(hi - lo > 2.5 && hi - lo < 5.0, "swing read {lo:.2}° … {hi:.2}°");
    let last = pictures.last().unwrap();
    let speeds = firm_speeds_kn(last);
    eprintln!("HALO20: swing {lo:.2}° … {hi:.2}°; firm tracks at {speeds:.1?} kn");
    let still = speeds.iter().filter(|s| **s < 1.5).count();
    assert!(still >= 5, "{still} of {} firm tracks under 1.5 kn: {speeds:.1?}", speeds.len());
}

/// A ship under way whose radar has no heading (the drill's radar with the heading taken off,
/// and no NMEA): its picture streams past as well as turning. The swing read from it follows
/// the true heading through the drill's first alteration and the slow swing after it, because
/// the antenna's move is fitted with it (reading the turn alone went 30° wrong in ten minutes).
/// But the parallax says the ship is under way, and there the tracks are not steadied: in this
/// drill that made more false tracks on the passing land (167 track-minutes against 103).
#[test]
fn a_ship_under_way_with_no_heading_reads_its_turns_but_does_not_steady_its_tracks() {
    use lookout::core::geo::wrap_180;
    use lookout::core::radar::yaw::PictureYaw;
    use lookout::core::sensors::SensorEvent;
    let mut sim = lookout::core::sim::Sim::new(lookout::core::sim::Scenario::load(&crate::util::demo_scenario()).unwrap());
    let mut engine = lookout::core::engine::Engine::default();
    let mut yaw = PictureYaw::default();
    let (start, mut events) = (sim.truth().time, Vec::new());
    let (mut first, mut worst_deg, mut turned_deg, mut swing_shown_s) = (None, 0.0f64, 0.0f64, Vec::new());
    for s in 1..=600 {
        events.clear();
        sim.run_until(start.plus_seconds(s as f64), &mut events);
        let heading = sim.truth().own.heading_deg;
        for ev in &events {
            let SensorEvent::Radar(spoke) = ev else { continue };
            let mut spoke = spoke.clone();
            spoke.heading_deg = None;
            yaw.spoke(&spoke);
            if engine.handle(&SensorEvent::Radar(spoke)).scan.is_none() {
                continue;
            }
            if engine.picture().radar.swing_deg.is_some() {
                swing_shown_s.push(s);
            }
            let Some(reading) = yaw.end_of_revolution() else { continue };
            let swing = yaw.yaw_at(start.plus_seconds(s as f64)).unwrap_or(reading.yaw_deg);
            let (s0, h0) = *first.get_or_insert((swing, heading));
            turned_deg = turned_deg.max(wrap_180(heading - h0).abs());
            worst_deg = worst_deg.max(wrap_180((swing - s0) - (heading - h0)).abs());
        }
    }
    eprintln!("ten minutes under way, no heading: turned {turned_deg:.1}°, swing read within {worst_deg:.2}°; swing shown at {swing_shown_s:?} s");
    assert!(turned_deg > 15.0, "the drill's first alteration: {turned_deg:.1}°");
    assert!(worst_deg < 4.0, "swing read within {worst_deg:.2}°");
    assert!(yaw.under_way(), "the parallax says under way");
    assert!(swing_shown_s.iter().all(|s| *s <= 30), "the tracks steadied under way at {swing_shown_s:?} s");
}

/// A heading that goes for a minute and comes back (the drill with every heading sentence and
/// every spoke's heading taken out from 90 s to 150 s): the tracks go head up and back onto the
/// chart with it, and carry on. Each ship tracked before is the same track, firm, all the way,
/// with no "lost target" alert; head up its range and relative bearing are the reference's (the
/// same drill with its heading); back on the chart it is where the reference's is.
#[test]
fn tracks_carry_on_when_the_heading_goes_and_comes_back() {
    let run = heading_gone_from_90_to_150_s();
    let (reference, test, frames, before, head_up) = (run.reference, run.test, run.frames, run.before, run.head_up);
    assert_eq!(frames[85], RadarFrame::Chart);
    assert_eq!(frames[140], RadarFrame::HeadUpRelative, "the heading gone for good after five seconds");
    assert_eq!(frames[239], RadarFrame::Chart);
    let after = (firm_tracks(&reference), firm_tracks(&test));
    let (reference_head_up, test_head_up, heading) = head_up.unwrap();
    let kept: Vec<u32> = before
        .keys()
        .copied()
        .filter(|id| reference_head_up.contains_key(id) && after.0.contains_key(id))
        .collect();
    assert!(kept.len() >= 3, "ships tracked all along in the reference: {kept:?} of {:?}", before.keys());
    let (mut worst_bearing_deg, mut worst_range_m, mut worst_chart_m) = (0.0f64, 0.0f64, 0.0f64);
    for id in &kept {
        let (r, t) = (
            &reference_head_up[id],
            test_head_up.get(id).unwrap_or_else(|| panic!("track {id} kept head up: {test_head_up:?}")),
        );
        worst_bearing_deg = worst_bearing_deg.max(lookout::core::geo::wrap_180(r.bearing_deg - heading - t.bearing_deg).abs());
        worst_range_m = worst_range_m.max((r.range_m - t.range_m).abs());
        let (r, t) = (
            &after.0[id],
            after.1.get(id).unwrap_or_else(|| panic!("track {id} kept back on the chart: {:?}", after.1)),
        );
        worst_chart_m = worst_chart_m.max((r.position - t.position).norm_m());
    }
    eprintln!(
        "{} tracks carried: head up within {worst_bearing_deg:.2}° and {worst_range_m:.1} m, back on the chart within {worst_chart_m:.1} m",
        kept.len()
    );
    assert!(
        worst_bearing_deg < 2.0 && worst_range_m < 60.0,
        "head up: {worst_bearing_deg:.2}°, {worst_range_m:.1} m"
    );
    assert!(worst_chart_m < 60.0, "back on the chart: {worst_chart_m:.1} m");
    // no more targets lost than in the reference (the drill's own losses: a ship passing out
    // of range, a clutter track; numbered otherwise once the two differ)
    let lost = |e: &lookout::core::engine::Engine| -> Vec<String> {
        let keys = e.picture().alerts.into_iter().map(|a| format!("{:?}", a.key));
        keys.filter(|k| k.starts_with("LostTarget")).collect()
    };
    let (reference_lost, test_lost) = (lost(&reference), lost(&test));
    assert!(
        test_lost.len() <= reference_lost.len(),
        "lost: {test_lost:?}, in the reference {reference_lost:?}"
    );
    assert!(
        kept.iter().all(|id| !test_lost.contains(&format!("LostTarget {{ track: {id} }}"))),
        "{test_lost:?}"
    );
}

type FirmTracks = BTreeMap<u32, lookout::core::ata::TrackReport>;

/// The firm tracks of an engine's picture, by number.
fn firm_tracks(e: &lookout::core::engine::Engine) -> FirmTracks {
    let p = e.picture();
    p.targets
        .targets
        .iter()
        .filter(|t| t.track.status == TrackStatus::Firm)
        .map(|t| (t.track.id, t.track.clone()))
        .collect()
}

/// Four minutes of the drill, with its heading (reference) and without it from 90 s to 150 s
/// (test): each second's tracking frame of the test, the reference's firm tracks at 85 s, and
/// at 140 s both engines' firm tracks with the reference's heading.
struct HeadingGone {
    reference: lookout::core::engine::Engine,
    test: lookout::core::engine::Engine,
    frames: Vec<RadarFrame>,
    before: FirmTracks,
    head_up: Option<(FirmTracks, FirmTracks, f64)>,
}

fn heading_gone_from_90_to_150_s() -> HeadingGone {
    use lookout::core::sensors::SensorEvent;
    let mut sim = lookout::core::sim::Sim::new(lookout::core::sim::Scenario::load(&crate::util::demo_scenario()).unwrap());
    let (mut reference, mut test) = (lookout::core::engine::Engine::default(), lookout::core::engine::Engine::default());
    let (start, mut events) = (sim.truth().time, Vec::new());
    let (mut before, mut head_up, mut frames) = (BTreeMap::new(), None, Vec::new());
    for s in 1..=240 {
        events.clear();
        sim.run_until(start.plus_seconds(s as f64), &mut events);
        let gone = (90..150).contains(&s);
        for ev in &events {
            reference.handle(ev);
            match ev {
                SensorEvent::Nmea { line, .. } if gone && ["HDT,", "HDG,", "HDM,", "THS,"].iter().any(|k| line.contains(k)) => {}
                SensorEvent::Radar(spoke) if gone => {
                    let mut spoke = spoke.clone();
                    spoke.heading_deg = None;
                    test.handle(&SensorEvent::Radar(spoke));
                }
                ev => {
                    test.handle(ev);
                }
            }
        }
        frames.push(test.picture().radar.frame);
        match s {
            85 => before = firm_tracks(&reference),
            140 => head_up = Some((firm_tracks(&reference), firm_tracks(&test), reference.picture().own_ship.heading_deg.unwrap())),
            _ => {}
        }
    }
    HeadingGone {
        reference,
        test,
        frames,
        before,
        head_up,
    }
}

/// The trainer fails the gyro 4 min into the drill, for a minute. Head up the radar's own frame
/// has no chart, so the quays' echoes near the harbour become tracks and are acquired; back on
/// the chart those the chart shows to be land's echoes end quietly, with no "lost target"
/// warning (before, each of the six was warned of), and the ships tracked all along are still
/// shown. One more, skating along the coast at over 30 kn, is a false track lost as any is.
#[test]
fn tracks_on_land_made_with_no_heading_end_quietly_back_on_the_chart() {
    use lookout::core::sim::{Scenario, SensorFault, SensorFaultKind};
    use std::collections::BTreeSet;
    let mut sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    sc.sensor_faults.push(SensorFault::new(SensorFaultKind::GyroFailed, 4.0, 1.0));
    let mut drill = lookout::core::drill::Drill::new(sc);
    drill.fast_forward(200.0);
    let shown = |p: &Picture| -> BTreeSet<u32> { p.targets.targets.iter().map(|t| t.track.id).collect() };
    let (mut before, mut head_up, mut lost, mut frames) = (BTreeSet::new(), BTreeSet::new(), BTreeSet::new(), Vec::new());
    for s in 200..330 {
        drill.run(1.0);
        let p = drill.picture();
        frames.push(p.radar.frame);
        match p.radar.frame {
            RadarFrame::HeadUpRelative => head_up.extend(shown(&p)),
            _ if s == 235 => before = shown(&p),
            _ => {}
        }
        lost.extend(p.alerts.iter().filter_map(|a| match a.key {
            lookout::core::alerts::AlertKey::LostTarget { track } => Some(track),
            _ => None,
        }));
    }
    let end = shown(&drill.picture());
    eprintln!("shown before {before:?}, head up {head_up:?}, at the end {end:?}; lost {lost:?}");
    assert!(
        frames.contains(&RadarFrame::HeadUpRelative) && frames.last() == Some(&RadarFrame::Chart),
        "{frames:?}"
    );
    assert!(
        before.len() >= 2 && head_up.len() >= before.len() + 3,
        "echoes of the land acquired head up: {head_up:?}"
    );
    assert!(lost.len() <= 1 && lost.is_disjoint(&before), "lost targets: {lost:?}");
    assert!(before.is_subset(&end), "the ships tracked all along: {before:?}, at the end {end:?}");
}
