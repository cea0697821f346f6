//! The developer's inspector on a recording made for it: the drill with its first target
//! leaving the picture at two minutes, so the track on it fades and is lost.

use crate::util::{broken_scenario, lookout};
use lookout::core::replay::Replay;
use lookout::core::sensors::Command;
use std::path::{Path, PathBuf};

/// The ferry, the drill's only ship near own ship in its first minutes, leaves at 120 s.
const FADES_AT_S: f64 = 120.0;

pub fn faded_recording(dir: &Path) -> PathBuf {
    let sc = broken_scenario(dir, "disappear_min = 26.0", "disappear_min = 2.0");
    let db = dir.join("fade.db");
    let (code, _, err) = lookout(&["sim", "--scenario", sc.to_str().unwrap(), "--minutes", "2.6", "--out", db.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    db
}

fn inspect(db: &Path, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["inspect", db.to_str().unwrap()];
    all.extend_from_slice(args);
    let (code, out, err) = lookout(&all);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn a_track_whose_target_fades_is_lost_after_four_misses_at_the_fourth_scan_without_it_and_inspect_says_what_the_panel_shows() {
    let dir = tempfile::tempdir().unwrap();
    let db = faded_recording(dir.path());
    let before = inspect(&db, &["--at", "110"]);
    let tracks = before["tracks"].as_array().unwrap();
    assert_eq!(tracks.len(), 1, "{before:#}");
    let id = tracks[0]["id"].as_u64().unwrap();
    assert_eq!(tracks[0]["status"], "firm");
    // its gate, the plot it took in it, and the filter
    let chosen: Vec<&serde_json::Value> = tracks[0]["candidates"].as_array().unwrap().iter().filter(|c| c["chosen"] == true).collect();
    assert_eq!((chosen.len(), &chosen[0]["reason"]), (1, &serde_json::json!("chosen")), "{:#}", tracks[0]);
    assert!(tracks[0]["gate"]["half_range_m"].as_f64().unwrap() > 0.0 && tracks[0]["gains"].is_array());
    let plot = before["plots"].as_array().unwrap().iter().find(|p| p["track"] == id).unwrap().clone();
    assert_eq!(before["plots"].as_array().unwrap().iter().filter(|p| p["track"] == id).count(), 1);
    // the spoke traced through the track: its echo is over the threshold there, in every spoke
    let spoke = &before["spoke"];
    let off = (spoke["bearing_deg"].as_f64().unwrap() - plot["bearing_deg"].as_f64().unwrap()).abs();
    assert!(
        off < 3.0,
        "traced at {spoke_b}°, the plot at {plot_b}°",
        spoke_b = spoke["bearing_deg"],
        plot_b = plot["bearing_deg"]
    );
    let cell = (plot["range_m"].as_f64().unwrap() / spoke["metres_per_cell"].as_f64().unwrap()).round() as usize;
    let hits = spoke["hit"].as_array().unwrap();
    assert!((cell.saturating_sub(8)..cell + 8).any(|j| hits[j] == true), "no hit near cell {cell}");

    bad_moments_are_said(&db);
    // any other spoke, at the bearing asked for
    let traced = inspect(&db, &["--at", "110", "--spoke-deg", "90"]);
    let b = traced["spoke"]["bearing_deg"].as_f64().unwrap();
    assert!((b - 90.0).abs() < 0.5, "traced at {b}°");
    the_inspector_opened_late_reruns_the_scans_before(&db, &before);
    let after = inspect(&db, &["--at", "150", "--track", &id.to_string()]);
    lost_after_four_misses_at_the_right_scan(&before, &after);
    the_panel_shows_what_inspect_prints(&db, id, &after);
}

/// A moment the recording does not have, a track it never had: said, not a panic.
fn bad_moments_are_said(db: &Path) {
    for (args, said) in [
        (vec!["--at", "9999"], "--at 9999: the recording is"),
        (vec!["--at=-1"], "expected seconds from the recording's start"),
        (vec!["--at", "110", "--track", "77"], "no track 77 by 110 s"),
        (vec!["--at", "110", "--spoke-deg", "360"], "--spoke-deg 360: expected a bearing"),
    ] {
        let mut all = vec!["inspect", db.to_str().unwrap()];
        all.extend(args);
        let (code, _, err) = lookout(&all);
        assert!(code == 2 && err.contains(said), "{code} {err}");
    }
}

/// Four misses in consecutive scans, the first after the ferry left, and lost at the fourth.
fn lost_after_four_misses_at_the_right_scan(before: &serde_json::Value, after: &serde_json::Value) {
    let track = &after["tracks"][0];
    assert_eq!(track["status"], "deleted", "{after:#}");
    let history = track["history"].as_array().unwrap();
    let misses: Vec<&serde_json::Value> = history.iter().filter(|e| e["status"] == "coasting").collect();
    assert_eq!(misses.len(), 4, "{history:#?}");
    let scan0 = misses[0]["scan"].as_u64().unwrap();
    for (k, m) in misses.iter().enumerate() {
        assert_eq!(m["scan"].as_u64().unwrap(), scan0 + k as u64, "the misses run on: {history:#?}");
        assert_eq!(m["reason"], format!("no plot in the gate: miss {} of 4", k + 1));
    }
    let lost: Vec<&serde_json::Value> = history.iter().filter(|e| e["status"] == "lost").collect();
    assert_eq!(lost.len(), 1);
    assert_eq!(
        (lost[0]["scan"].as_u64().unwrap(), lost[0]["reason"].as_str().unwrap()),
        (scan0 + 3, "lost after 4 misses")
    );
    // the first miss is the first scan after the ferry left, not one before
    let scan_s = |json: &serde_json::Value| json["scan_time_s"].as_f64().unwrap();
    let (last_scan, last_scan_s) = (after["scan"].as_u64().unwrap(), scan_s(&after));
    let period_s = (last_scan_s - scan_s(&before)) / (last_scan - before["scan"].as_u64().unwrap()) as f64;
    let first_miss_s = last_scan_s - (last_scan - scan0) as f64 * period_s;
    assert!(
        first_miss_s > FADES_AT_S && first_miss_s <= FADES_AT_S + period_s + 0.5,
        "first miss at {first_miss_s:.1} s, the ferry left at {FADES_AT_S} s"
    );
}

/// Opened at 110 s, the inspector re-runs the scans before: the track's history from its birth,
/// as `inspect` (which inspects from the start) has it.
fn the_inspector_opened_late_reruns_the_scans_before(db: &Path, before: &serde_json::Value) {
    let mut r = Replay::open(db, None).unwrap();
    r.advance_to(r.span().0.plus_seconds(110.0)).unwrap();
    r.rerun_with(120.0, &Command::Inspect { on: true, track: None }).unwrap();
    assert_eq!(r.time(), r.span().0.plus_seconds(110.0), "back where it was opened");
    let panel: serde_json::Value = serde_json::from_str(&serde_json::to_string(r.picture().inspection.as_ref().unwrap()).unwrap()).unwrap();
    assert_eq!(panel["tracks"][0]["history"], before["tracks"][0]["history"]);
    assert_eq!(panel["tracks"][0]["history"][0]["status"], "tentative");
    assert!(panel["tracks"][0]["innovations"].as_array().unwrap().len() > 10, "{:#}", panel["tracks"][0]);
}

/// The panel draws the picture's inspection: the same as `inspect` prints; and the timeline.
fn the_panel_shows_what_inspect_prints(db: &Path, id: u64, after: &serde_json::Value) {
    let mut r = Replay::open(db, None).unwrap();
    r.command(&Command::Inspect {
        on: true,
        track: Some(id as u32),
    });
    r.advance_to(r.span().0.plus_seconds(150.0)).unwrap();
    let picture = r.picture();
    // through text as `inspect` prints it (serde_json reads a float back to within an ulp)
    let panel: serde_json::Value = serde_json::from_str(&serde_json::to_string(picture.inspection.as_ref().unwrap()).unwrap()).unwrap();
    assert_eq!(panel["tracks"], after["tracks"]);
    assert_eq!(panel["rejected_plots"], after["rejected_plots"]);
    assert_eq!(panel["scan"], after["scan"]);
    assert_eq!(panel["spoke"], after["spoke"]);

    // the timeline's marks: the recorded alert changes, the monitor's state, in time order
    use lookout::core::voyage::MarkKind;
    let marks = r.timeline();
    assert!(marks.is_sorted_by_key(|m| m.time));
    let lost_alert = marks.iter().find(|m| m.kind == MarkKind::Alert && m.text.contains("Lost target")).unwrap();
    let lost_s = lost_alert.time.seconds_since(r.span().0);
    assert!((FADES_AT_S..FADES_AT_S + 15.0).contains(&lost_s), "lost alert at {lost_s:.1} s: {marks:#?}");
    assert!(marks.iter().any(|m| m.kind == MarkKind::Monitor), "{marks:#?}");
    assert!(!marks.iter().any(|m| m.text.contains("Inspect")), "the inspector's switch is no mark");
}

/// A capture imported from a real radar holds no alert changes: the ones its replay raises are
/// marked as the replay reaches them, once each however often it is played again.
#[test]
fn an_imported_capture_marks_the_alerts_its_replay_raises_once_each() {
    use lookout::core::voyage::MarkKind;
    let (_dir, mut r) = crate::radar_tracks::replay_of("navico_4g_no_position.pcap.gz");
    assert!(r.timeline().is_empty(), "nothing is recorded with an imported capture: {:#?}", r.timeline());
    let (first, last) = r.span();
    r.advance_to(last.plus_seconds(1.0)).unwrap();
    let seen: Vec<_> = r.timeline().to_vec();
    let alerts: Vec<_> = seen.iter().filter(|m| m.kind == MarkKind::Alert).collect();
    // no CPA alarm: in 47 s no target has the minute of tracking its vector needs; but tracks
    // on the piers' echoes are lost, with their warnings
    assert!(alerts.iter().any(|m| m.text.contains("Lost target")), "{alerts:#?}");
    assert!(seen.is_sorted_by_key(|m| m.time));
    assert!(
        alerts
            .iter()
            .all(|m| m.text.ends_with("(seen in this replay)") && (first..=last).contains(&m.time)),
        "{alerts:#?}"
    );
    // every alert change the engine made is a mark
    assert_eq!(alerts.len() as u64, r.engine().alert_next_seq(), "{alerts:#?}");
    // back to the middle and on to the end again: the same marks, none twice
    r.seek(first.plus_seconds(20.0)).unwrap();
    r.advance_to(last.plus_seconds(1.0)).unwrap();
    assert_eq!(r.timeline(), &seen[..]);
}

/// The faults a drill's scenario planned are marks from the start, with their ends, inside the
/// recording only.
#[test]
fn a_drills_planned_faults_are_marks_with_their_ends() {
    use lookout::core::voyage::MarkKind;
    let dir = tempfile::tempdir().unwrap();
    let sc = broken_scenario(dir.path(), "disappear_min = 26.0", "disappear_min = 26.0");
    let text = std::fs::read_to_string(&sc).unwrap();
    // one fault inside the three minutes recorded, one after them
    let faults =
        "\n[[gnss_fault]]\nkind = \"jamming\"\nat_min = 1.0\nduration_min = 1.5\n\n[[gnss_fault]]\nkind = \"jamming\"\nat_min = 10.0\nduration_min = 1.0\n";
    std::fs::write(&sc, text + faults).unwrap();
    let db = dir.path().join("planned.db");
    let (code, _, err) = lookout(&["sim", "--scenario", sc.to_str().unwrap(), "--minutes", "3", "--out", db.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let r = Replay::open(&db, None).unwrap();
    let faults: Vec<_> = r.timeline().iter().filter(|m| m.kind == MarkKind::Fault).collect();
    let (first, last) = r.span();
    let start = faults
        .iter()
        .find(|m| m.text.starts_with("planned fault: jamming"))
        .unwrap_or_else(|| panic!("{faults:#?}"));
    assert!((start.time.seconds_since(first) - 60.0).abs() < 1.0, "{start:?}");
    let end = faults
        .iter()
        .find(|m| m.text == "planned fault ends: jamming")
        .unwrap_or_else(|| panic!("{faults:#?}"));
    assert!((end.time.seconds_since(first) - 150.0).abs() < 1.0, "{end:?}");
    assert_eq!(faults.len(), 2, "the fault after the recording is no mark: {faults:#?}");
    assert!(faults.iter().all(|m| (first..=last).contains(&m.time)), "{faults:#?}");
}

/// The real HALO capture copied into `dir`, and a library of its own radar frames made by
/// `lookout library --frames-from` beside it: (capture, library).
pub fn halo_with_its_own_frames(dir: &Path) -> (PathBuf, PathBuf) {
    let capture = dir.join("halo.pcap.gz");
    std::fs::copy(crate::util::root().join("tests/data/radar/halo_and_0183.pcap.gz"), &capture).unwrap();
    let lib = dir.join("library.db");
    let (code, out, err) = lookout(&[
        "library",
        "--frames-from",
        capture.to_str().unwrap(),
        "--out",
        lib.to_str().unwrap(),
        "--frames-every-s",
        "5",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 radar frames"), "{out}");
    (capture, lib)
}

/// The radar fix on a real capture: `library --frames-from` takes the HALO's own frames while
/// its GNSS was trusted, and a later revolution of the same capture is matched against them.
/// The boat is moored and the library is of the same minute, so this shows that the match and
/// its inspector page work on real radar video, not how accurate a fix is between voyages (no
/// real recording in reach passes the same place twice).
#[test]
fn the_radar_fix_and_its_inspector_page_work_on_a_real_capture() {
    let dir = tempfile::tempdir().unwrap();
    let (_, lib) = halo_with_its_own_frames(dir.path());
    let library = lookout::core::voyage::VoyageDb::open_read_only(&lib).unwrap().radar_library().unwrap();
    let centre = library.frames[0].meta.centre;
    let (_d2, mut r) = crate::radar_tracks::replay_of("halo_and_0183.pcap.gz");
    let (first, last) = r.span();
    r.set_radar_library(std::sync::Arc::new(library));
    r.command(&Command::Inspect { on: true, track: None });
    r.advance_to(first.plus_seconds(4.0)).unwrap();
    r.command(&Command::StartRadarFix);
    r.advance_to(last.plus_seconds(1.0)).unwrap();
    let pic = r.picture();
    let Some(lookout::core::picture::RadarFixPicture::Proposed(p)) = &pic.radar_fix else {
        panic!("{:?} {:?}", pic.radar_fix, pic.refused)
    };
    // the same berth: the proposal is where GNSS put the frame, the real pictures overlap well
    assert!(
        lookout::core::geo::distance_m(p.position, centre) < 5.0 && p.jaccard > 0.5 && p.heading_error_deg.abs() < 1.0,
        "{p:?}"
    );
    let f = pic
        .inspection
        .as_ref()
        .unwrap()
        .radar_fix
        .as_ref()
        .expect("the match, for the inspector's page");
    assert!(f.score_map.is_some() && f.best.jaccard == p.jaccard && !f.headings_deg.is_empty(), "{f:?}");
}
