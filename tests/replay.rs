//! Replay: a recorded voyage through the whole engine, seeking and stepping give the same
//! picture as playing; a recording being written can be read by a second reader.

use crate::util::demo_scenario;
use lookout::core::drill::Drill;
use lookout::core::replay::Replay;
use lookout::core::sensors::Command;
use lookout::core::session::{NavSampling, RecorderSink};
use lookout::core::sim::Scenario;
use lookout::core::voyage::VoyageDb;
use std::path::Path;

/// The demo drill recording into `file` (a new voyage database), spokes included or not.
fn recording_drill(file: &Path, name: &str, spokes: bool) -> Drill {
    let sc = Scenario::load(&demo_scenario()).unwrap();
    let start = sc.start;
    let mut drill = Drill::new(sc);
    let mut rec = VoyageDb::create(file)
        .unwrap()
        .into_recorder(name, "sim", Some(&demo_scenario().display().to_string()), start)
        .unwrap();
    rec.record_spokes(spokes);
    drill.add_sink(Box::new(RecorderSink::new(rec, NavSampling::EverySecond)));
    drill
}

/// Records `seconds` of the demo drill, spokes included, with one navigator command; gives the
/// live drill's targets and time at the end.
fn record(file: &Path, seconds: u32) -> (lookout::core::engine::TargetPicture, lookout::core::sensors::UtcTime) {
    let mut drill = recording_drill(file, "drill", true);
    for s in 0..seconds {
        drill.run(1.0);
        if s == 40 {
            // recorded by the session with the engine's time
            drill.command(&Command::SetCpaLimits { cpa_m: 1500.0, tcpa_s: 900.0 });
        }
    }
    drill.finish().unwrap();
    (drill.engine().picture().targets.clone(), drill.time())
}

#[test]
fn seeking_and_stepping_give_the_picture_that_playing_gives() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("drill.db");
    let (live_targets, live_end) = record(&file, 150);

    // the recording holds exactly what the radar sent: replayed, the tracks are the live ones
    let mut whole = Replay::open(&file, None).unwrap();
    whole.advance_to(live_end).unwrap();
    assert!(!live_targets.targets.is_empty());
    assert!(whole.picture().targets == live_targets, "replayed tracks differ from the live drill's");
    // and within the recording budget: ≤ 3 MB a minute for a 2048 × 1024 radar at 24 rpm
    let conn = rusqlite::Connection::open(&file).unwrap();
    let (spokes, bytes): (i64, i64) = conn
        .query_row("SELECT sum(spokes), sum(length(batch_deflate)) FROM radar_spokes", [], |r| {
            Ok((r.get(0)?, r.get(1)?))
        })
        .unwrap();
    let mb_per_min = bytes as f64 / spokes as f64 * 2048.0 * 24.0 / 1e6;
    println!("recording: {bytes} B for {spokes} spokes = {mb_per_min:.2} MB/min at 24 rpm");
    assert!(spokes > 2048 * 24 * 2 && mb_per_min <= 3.0, "{mb_per_min:.2} MB/min");
    drop(conn);

    let mut played = Replay::open(&file, None).unwrap();
    assert!(played.notes().is_empty(), "{:?}", played.notes());
    let (first, last) = played.span();
    assert!(last.seconds_since(first) > 145.0);
    let at = first.plus_seconds(97.3);
    let mut t = first;
    while t < at {
        t = t.plus_seconds(0.7).min(at);
        played.advance_to(t).unwrap();
    }
    let want = played.picture();
    assert!(want.targets.scans > 30, "{}", want.targets.scans);
    assert_eq!(want.targets.cpa_limit_m, 1500.0, "the recorded command was replayed");

    // Straight there.
    let mut sought = Replay::open(&file, None).unwrap();
    sought.seek(at).unwrap();
    assert!(sought.picture() == want, "seek differs from play");
    // Past it, then back (from the keyframe at 60 s).
    sought.seek(first.plus_seconds(140.0)).unwrap();
    sought.seek(at).unwrap();
    assert!(sought.picture() == want, "seeking back differs from play");
    // Back before the command: it is undone.
    sought.seek(first.plus_seconds(20.0)).unwrap();
    assert_ne!(sought.picture().targets.cpa_limit_m, 1500.0);

    // A scan step ends just before a new revolution; playing to the same time agrees.
    let mut stepped = Replay::open(&file, None).unwrap();
    stepped.seek(at).unwrap();
    let scans = stepped.picture().targets.scans;
    assert!(stepped.step_scan().unwrap());
    assert!(stepped.step_scan().unwrap());
    let after = stepped.picture();
    assert!(after.targets.scans >= scans + 1, "{} -> {}", scans, after.targets.scans);
    let mut check = Replay::open(&file, None).unwrap();
    check.seek(stepped.time()).unwrap();
    assert!(check.picture() == after, "step by scan differs from play");
    // One event at a time.
    let before = stepped.picture().input.nmea_lines + stepped.picture().input.spokes;
    assert!(stepped.step_event().unwrap());
    let now = stepped.picture().input.nmea_lines + stepped.picture().input.spokes;
    assert!(now > before && now - before <= 4, "{before} -> {now}");
    check.seek(stepped.time()).unwrap();
    assert!(check.picture() == stepped.picture(), "step by event differs from play");
}

#[test]
fn a_recording_can_be_read_while_it_is_written_and_a_broken_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("live.db");
    let mut drill = recording_drill(&file, "live", true);
    for _ in 0..5 {
        drill.run(1.0);
    }
    // A second reader sees what was committed (up to the last second), while writing goes on.
    let reader = VoyageDb::open_read_only(&file).unwrap();
    let (a, b) = reader.input_span(1).unwrap().unwrap();
    assert!(b.seconds_since(a) >= 3.0, "{a} {b}");
    drop(reader);
    drill.finish().unwrap();

    let junk = dir.path().join("junk.db");
    std::fs::write(&junk, vec![7u8; 10_000]).unwrap();
    let e = Replay::open(&junk, None).err().unwrap().to_string();
    assert!(e.contains("junk.db"), "{e}");
}

#[test]
fn kill_9_during_a_recording_loses_at_most_the_last_second() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("killed.db");
    let mut child = crate::util::lookout_command(&[
        "sim",
        "--scenario",
        demo_scenario().to_str().unwrap(),
        "--minutes",
        "2",
        "--out",
        file.to_str().unwrap(),
    ])
    .stderr(std::process::Stdio::null())
    .stdout(std::process::Stdio::null())
    .spawn()
    .unwrap();
    // a second process reads the recording while the first still writes it, until a minute of
    // it is committed (its progress line is not there to wait on: stderr is no terminal)
    let started = std::time::Instant::now();
    let seen_s = loop {
        std::thread::sleep(std::time::Duration::from_millis(50));
        let span = VoyageDb::open_read_only(&file).ok().and_then(|r| r.input_span(1).ok().flatten());
        if let Some((a, b)) = span.filter(|(a, b)| b.seconds_since(*a) >= 60.0) {
            break b.seconds_since(a);
        }
        assert!(started.elapsed().as_secs() < 300, "a minute was not recorded in 5 minutes: {span:?}");
        assert!(child.try_wait().unwrap().is_none(), "the recorder ended before a minute was recorded");
    };
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();

    let db = VoyageDb::open_read_only(&file).unwrap();
    let v = &db.voyages().unwrap()[0];
    assert_eq!(v.ended, None, "the voyage was never finished");
    let (first, last) = db.input_span(v.id).unwrap().unwrap();
    let kept_s = last.seconds_since(first);
    assert!(kept_s >= seen_s, "only {kept_s} s of the {seen_s} s read back before the kill were kept");
    // what was kept is whole: spokes, lines and navigation samples all reach the same second
    let spokes = db.events_between(v.id, last.plus_seconds(-1.0), last.plus_seconds(1.0)).unwrap();
    assert!(spokes.iter().any(|e| matches!(e, lookout::core::sensors::SensorEvent::Radar(_))));
    assert!(db.count("nav_samples", v.id).unwrap() as f64 >= kept_s - 2.0);
}

#[test]
fn a_truncated_or_corrupt_database_gets_a_clear_message_and_is_left_as_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("whole.db");
    record(&file, 20);
    {
        let mut db = VoyageDb::create(&file).unwrap();
        db.checkpoint().unwrap();
    }
    let bytes = std::fs::read(&file).unwrap();
    let cut = dir.path().join("cut.db");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let mut spoilt = bytes.clone();
    spoilt[..16].copy_from_slice(b"not sqlite at al");
    let corrupt = dir.path().join("corrupt.db");
    std::fs::write(&corrupt, &spoilt).unwrap();
    for f in [&cut, &corrupt] {
        let before = std::fs::read(f).unwrap();
        let e = match Replay::open(f, None) {
            Ok(mut r) => {
                // what opens must fail clearly where it is damaged, not panic
                let (a, b) = r.span();
                r.seek(b).err().map(|e| e.to_string()).unwrap_or_else(|| format!("read {a}…{b}"))
            }
            Err(e) => e.to_string(),
        };
        assert!(e.contains(f.file_name().unwrap().to_str().unwrap()), "{e}");
        assert!(e.contains("damaged") || e.contains("not a Lookout voyage database"), "{e}");
        assert_eq!(std::fs::read(f).unwrap(), before, "{} was changed", f.display());
    }
}

/// A command given before the session's first input (a range chosen before the radar's first
/// spoke, a setting from the boat's config) is recorded, and the replay applies it before the
/// first event as the live session did.
#[test]
fn a_command_before_the_first_input_is_recorded_and_replayed() {
    use lookout::core::geo::NM_M;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("drill.db");
    let mut drill = recording_drill(&file, "drill", false);
    drill.command(&Command::SetRadarRange { range_m: 1.5 * NM_M });
    drill.run(10.0);
    let live_range_m = drill.engine().picture().radar.range_m;
    assert!((live_range_m - 1.5 * NM_M).abs() < 1.0, "{live_range_m}");
    drill.finish().unwrap();
    let commands = VoyageDb::open_read_only(&file).unwrap().commands(1).unwrap();
    assert_eq!(commands.len(), 1, "{commands:?}");
    let mut replay = Replay::open(&file, None).unwrap();
    let (_, last) = replay.span();
    replay.advance_to(last).unwrap();
    assert_eq!(replay.picture().radar.range_m, live_range_m);
}

/// Own ship's track without the radar: the HALO capture replayed from its sentences alone gives
/// the same positions, second by second, as the whole replay, and no spoke is read.
#[test]
fn a_replay_without_the_radar_gives_the_same_track_from_the_sentences() {
    let (_dir, whole) = crate::radar_tracks::replay_of("halo_and_0183.pcap.gz");
    let (_dir2, sentences) = crate::radar_tracks::replay_of("halo_and_0183.pcap.gz");
    let mut sentences = sentences.without_radar();
    let mut whole = whole;
    let (first, last) = whole.span();
    let (mut t, mut compared) = (first, 0);
    while t <= last {
        t = t.plus_seconds(1.0);
        whole.advance_to(t).unwrap();
        sentences.advance_to(t).unwrap();
        let (a, b) = (whole.picture(), sentences.picture());
        assert_eq!(a.own_ship.position, b.own_ship.position, "at {t:?}");
        compared += a.own_ship.position.is_some() as usize;
        assert_eq!(b.input.spokes, 0);
    }
    assert!(compared >= 4 && whole.picture().input.spokes > 6000, "{compared} positions");
}
