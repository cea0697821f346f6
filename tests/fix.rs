//! The radar fix (seed 000 Ph2-C) on radar pictures from the simulator, with ground truth.

use crate::util::demo_scenario;
use lookout::core::drill::Drill;
use lookout::core::fix::image::BinaryImage;
use lookout::core::fix::matching::{MatchConfig, exhaustive_search, ordered_search};
use lookout::core::fix::{WindowConfig, capture_frame, image_window};
use lookout::core::geo::EastNorth;
use lookout::core::sim::Scenario;

pub const MPP: f64 = 10.0;
pub const THRESHOLD: u8 = 140;
/// The reference frame: the whole 3 NM picture.
pub const REFERENCE_PX: usize = 1100;

/// The radar picture of a drill (own scenario seed) at `minute`, and own ship's true position.
pub fn frame_at(seed: u64, minute: f64, side_px: usize) -> (BinaryImage, EastNorth) {
    let mut sc = Scenario::load(&demo_scenario()).unwrap();
    sc.seed = seed;
    let mut d = Drill::new(sc);
    d.fast_forward(minute * 60.0);
    d.run(2.5);
    let first = capture_frame(d.engine().radar_image(), MPP, side_px, THRESHOLD);
    d.run(2.5);
    // echoes in two sweeps running: land, not clutter
    let img = first.and(&capture_frame(d.engine().radar_image(), MPP, side_px, THRESHOLD));
    (img, d.sim().truth().own.position)
}

/// `lookout sim` for `minutes` with a radar frame every 30 s into `dir/name.db`.
/// The demo drill (seed 55) with GNSS jammed from minute 2 for 10 minutes and the radar
/// library `library`, run to 4.5 minutes: dead reckoning, ready for the navigator's radar fix.
pub fn jammed_drill(library: std::sync::Arc<dyn lookout::core::fix::FrameSource>) -> Drill {
    let mut sc = Scenario::load(&demo_scenario()).unwrap();
    sc.seed = 55;
    sc.gnss_faults = vec![lookout::core::truth::GnssFault::jamming(2.0, 10.0)];
    let mut d = Drill::new(sc).with_radar_library(library);
    d.fast_forward(4.5 * 60.0);
    d
}

pub fn record_frames(dir: &std::path::Path, name: &str, minutes: u32) -> (std::path::PathBuf, String) {
    let db_path = dir.join(format!("{name}.db"));
    let minutes = minutes.to_string();
    let scenario = demo_scenario();
    let args = [
        "sim",
        "--scenario",
        scenario.to_str().unwrap(),
        "--minutes",
        &minutes,
        "--out",
        db_path.to_str().unwrap(),
        "--frames-every-s",
        "30",
    ];
    let (code, out, err) = crate::util::lookout(&args);
    assert_eq!(code, 0, "{err}");
    (db_path, out)
}

#[test]
fn current_picture_is_found_in_an_earlier_voyages_picture() {
    // the current voyage at minute 21, an earlier voyage (another seed) at minute 20.5
    let (current, at) = frame_at(11, 25.0, REFERENCE_PX);
    let (reference, ref_at) = frame_at(2026, 24.5, REFERENCE_PX);
    let window = image_window(&current, MPP, 3.0 * lookout::core::geo::NM_M, &WindowConfig::default());
    assert!(window.count_ones() > 200, "the window holds echoes: {}", window.count_ones());
    eprintln!("window {} px, {} echo pixels", window.width, window.count_ones());
    let truth = at - ref_at;
    let truth_px = ((truth.east_m / MPP).round() as i32, (-truth.north_m / MPP).round() as i32);
    let cfg = MatchConfig::default();
    let ex = exhaustive_search(&window, &reference, (0, 0), &cfg).unwrap();
    let err_m = ((ex.best.dx_px as f64 * MPP - truth.east_m).powi(2) + (-ex.best.dy_px as f64 * MPP - truth.north_m).powi(2)).sqrt();
    eprintln!(
        "truth {:.0} m E {:.0} m N ({truth_px:?} px); exhaustive {:?} J {:.3} (runner-up {:?}), error {err_m:.1} m, {} placements",
        truth.east_m,
        truth.north_m,
        (ex.best.dx_px, ex.best.dy_px),
        ex.best.jaccard,
        ex.runner_up.map(|r| r.jaccard),
        ex.evaluated
    );
    assert!(err_m < 30.0, "exhaustive fix {err_m:.1} m from truth");
    let ord = ordered_search(&window, &reference, (0, 0), truth_px, &cfg).unwrap();
    eprintln!(
        "ordered: {:?} J {:.3} after {} placements",
        (ord.best.dx_px, ord.best.dy_px),
        ord.best.jaccard,
        ord.evaluated
    );
}

/// Over twelve moments of the Incheon route (minutes 20 … 42, the drill's jamming window), the
/// current voyage against an earlier one half a minute behind: the exhaustive search finds the
/// true offset (within 30 m) wherever the paper's ordered search does, and more often.
#[test]
fn exhaustive_search_finds_the_fix_wherever_the_ordered_search_does() {
    let cfg = MatchConfig::default();
    let (mut ex_ok, mut ord_ok, mut errors) = (0, 0, Vec::new());
    for k in 0..12 {
        let minute = 20.0 + 2.0 * k as f64;
        let (current, at) = frame_at(100 + k, minute, REFERENCE_PX);
        let (reference, ref_at) = frame_at(2026, minute - 0.5, REFERENCE_PX);
        let window = image_window(&current, MPP, 3.0 * lookout::core::geo::NM_M, &WindowConfig::default());
        eprintln!("minute {minute}: frames ready, window {} px, {} echoes", window.width, window.count_ones());
        let truth = at - ref_at;
        let truth_px = ((truth.east_m / MPP).round() as i32, (-truth.north_m / MPP).round() as i32);
        let err = |dx: i32, dy: i32| ((dx as f64 * MPP - truth.east_m).powi(2) + (-dy as f64 * MPP - truth.north_m).powi(2)).sqrt();
        let (ex, ord) = match (
            exhaustive_search(&window, &reference, (0, 0), &cfg),
            ordered_search(&window, &reference, (0, 0), truth_px, &cfg),
        ) {
            (Ok(e), Ok(o)) => (e, o),
            (e, o) => panic!("minute {minute}: {e:?} {o:?}"),
        };
        let (e_ex, e_ord) = (err(ex.best.dx_px, ex.best.dy_px), err(ord.best.dx_px, ord.best.dy_px));
        eprintln!(
            "minute {minute}: window {} px; exhaustive {e_ex:.0} m (J {:.2}), ordered {e_ord:.0} m (J {:.2})",
            window.width, ex.best.jaccard, ord.best.jaccard
        );
        assert!(
            !(e_ord <= 30.0 && e_ex > 30.0),
            "minute {minute}: the ordered search found it and the exhaustive did not"
        );
        ex_ok += (e_ex <= 30.0) as usize;
        ord_ok += (e_ord <= 30.0) as usize;
        errors.push(e_ex);
    }
    eprintln!("exhaustive {ex_ok}/12 within 30 m, ordered {ord_ok}/12");
    assert!(ex_ok > ord_ok, "exhaustive {ex_ok}, ordered {ord_ok}");
    assert!(ex_ok >= 10, "exhaustive found only {ex_ok} of 12");
}

/// `lookout match` on the blue current image and the yellow reference image, as PNG files, and
/// clear errors for images that cannot be matched.
#[test]
fn match_verb_reads_pngs_and_names_bad_images() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let (current, at) = frame_at(11, 25.0, REFERENCE_PX);
    let (reference, ref_at) = frame_at(2026, 24.5, REFERENCE_PX);
    let window = image_window(&current, MPP, 3.0 * lookout::core::geo::NM_M, &WindowConfig::default());
    window.write_png(std::path::Path::new(&p("current.png")), [0, 0, 255, 255]).unwrap();
    reference.write_png(std::path::Path::new(&p("reference.png")), [255, 255, 0, 255]).unwrap();
    let run = crate::util::lookout;
    let (code, out, err) = run(&[
        "match",
        "--current",
        &p("current.png"),
        "--reference",
        &p("reference.png"),
        "--metres-per-pixel",
        "10",
        "--score-map",
        &p("map.png"),
    ]);
    assert_eq!(code, 0, "{err}");
    let mut lines = out.lines();
    assert!(lines.next().unwrap().starts_with("dx_m,dy_m,jaccard,candidates"));
    let v: Vec<f64> = lines.next().unwrap().split(',').take(4).map(|x| x.parse().unwrap()).collect();
    let truth = at - ref_at;
    let err_m = ((v[0] - truth.east_m).powi(2) + (v[1] - truth.north_m).powi(2)).sqrt();
    assert!(err_m < 30.0, "match {v:?}, truth {truth:?}");
    assert!(v[2] > 0.3 && v[3] > 1000.0, "{v:?}");
    assert!(std::fs::metadata(p("map.png")).unwrap().len() > 100);
    // the paper's ordered search, told where to look
    let (code, out, err) = run(&[
        "match",
        "--current",
        &p("current.png"),
        "--reference",
        &p("reference.png"),
        "--metres-per-pixel",
        "10",
        "--method",
        "ordered",
        "--start-dx-m",
        &format!("{}", truth.east_m),
        "--start-dy-m",
        &format!("{}", truth.north_m),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.lines().count() == 2, "{out}");
    // bad images: one clear line each, exit 2
    std::fs::write(p("corrupt.png"), b"\x89PNG\r\n\x1a\nthis is not a png").unwrap();
    BinaryImage::new(50, 50)
        .write_png(std::path::Path::new(&p("empty.png")), [0, 0, 255, 255])
        .unwrap();
    for (cur, refe, want) in [
        ("corrupt.png", "reference.png", "corrupt.png"),
        ("empty.png", "reference.png", "no echoes"),
        ("reference.png", "current.png", "must fit inside the reference"),
        ("missing.png", "reference.png", "missing.png"),
    ] {
        let (c, r) = (p(cur), p(refe));
        let a = ["match", "--current", &c, "--reference", &r, "--metres-per-pixel", "10"];
        let (code, _, err) = run(&a);
        assert_eq!(code, 2, "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(want) && !err.contains("panicked"), "{err}");
    }
}

/// `lookout sim` stores geo-referenced radar frames while GNSS is trusted (Ph2-B's library); the
/// frame nearest an estimated position with the closest course is selected and read back, and
/// the current picture of another voyage is found in it.
#[test]
fn recorded_frames_are_selected_and_matched() {
    let dir = tempfile::tempdir().unwrap();
    let (db_path, stdout) = record_frames(dir.path(), "frames", 2);
    assert!(stdout.contains("4 radar frames"), "{}", stdout);
    let db = lookout::core::voyage::VoyageDb::open_read_only(&db_path).unwrap();
    let frames = db.radar_frame_index().unwrap();
    assert_eq!(frames.len(), 4);
    assert!(frames.windows(2).all(|w| (w[1].time.seconds_since(w[0].time) - 30.0).abs() < 3.5));
    // the current voyage (another seed) at minute 1.75, estimated 150 m off
    let (current, at) = frame_at(77, 1.75, REFERENCE_PX);
    let sc = Scenario::load(&demo_scenario()).unwrap();
    let estimate = sc.plane.to_latlon(at + EastNorth::new(150.0, 0.0));
    let pick = lookout::core::fix::select_reference(&frames, estimate, 200.0, 300.0, 3000.0).expect("a frame near");
    let reference = db.radar_frame_image(pick.id).unwrap();
    assert_eq!((reference.width, reference.height), (REFERENCE_PX, REFERENCE_PX));
    assert!(reference.count_ones() > 1000);
    let window = image_window(&current, MPP, 3.0 * lookout::core::geo::NM_M, &WindowConfig::default());
    let ex = exhaustive_search(&window, &reference, (0, 0), &MatchConfig::default()).unwrap();
    let truth = at - sc.plane.to_local(pick.centre);
    let err_m = ((ex.best.dx_px as f64 * MPP - truth.east_m).powi(2) + (-ex.best.dy_px as f64 * MPP - truth.north_m).powi(2)).sqrt();
    eprintln!(
        "frame {} at {:.0} m from the estimate; fix error {err_m:.1} m (J {:.2})",
        pick.id,
        lookout::core::geo::haversine_m(pick.centre, estimate),
        ex.best.jaccard
    );
    // the frame's centre is GNSS (a few metres of error): within 40 m
    assert!(err_m < 40.0, "fix {err_m:.1} m from truth");
}

/// The radar fix in the running engine (seed 000 Ph2-A…D): GNSS jammed, the navigator starts
/// the fix, the engine proposes a position from the radar picture and a frame of an earlier
/// voyage, the navigator confirms, and dead reckoning goes on from the fix.
#[test]
fn engine_radar_fix_after_jamming_is_confirmed_and_dead_reckons_on() {
    use lookout::core::engine::{PositionSource, RadarFixPicture};
    use lookout::core::sensors::Command;
    let dir = tempfile::tempdir().unwrap();
    let (db_path, stdout) = record_frames(dir.path(), "library", 6);
    assert!(stdout.contains("12 radar frames"), "{stdout}");
    let db = lookout::core::voyage::VoyageDb::open_read_only(&db_path).unwrap();
    let library = std::sync::Arc::new(db.radar_library().unwrap());
    assert_eq!(library.frames.len(), 12);

    let plane = Scenario::load(&demo_scenario()).unwrap().plane;
    let mut d = jammed_drill(library);
    let before = d.engine().picture();
    assert_eq!(before.own_ship.source, PositionSource::DeadReckoning);
    let dr_error = (plane.to_local(before.own_ship.position.unwrap()) - d.sim().truth().own.position).norm_m();
    d.command(&Command::StartRadarFix);
    assert!(matches!(d.engine().picture().radar_fix, Some(RadarFixPicture::Capturing { .. })));
    d.run(3.0);
    let pic = d.engine().picture();
    let Some(RadarFixPicture::Proposed(lookout::core::engine::RadarFixProposal {
        position, jaccard, candidates, ..
    })) = pic.radar_fix
    else {
        panic!("no proposal: {:?} refused {:?}", pic.radar_fix, pic.refused)
    };
    let truth = d.sim().truth().own.position;
    let proposal_error = (plane.to_local(position) - truth).norm_m();
    assert!(candidates >= 1 && jaccard > 0.2, "J {jaccard}");
    // The overlay the display draws: the current window (blue) at the candidate position lies on
    // the earlier voyage's echoes (yellow) at least as well as the match score says.
    let im = pic.radar_fix_overlay.clone().expect("overlay images while proposed");
    assert_eq!(im.current_centre, position);
    let rp = lookout::core::geo::LocalPlane::new(im.reference_centre);
    let off = rp.to_local(im.current_centre);
    let (ox, oy) = (
        (im.reference.width as f64 / 2.0 + off.east_m / im.metres_per_px - im.current.width as f64 / 2.0).round() as isize,
        (im.reference.height as f64 / 2.0 - off.north_m / im.metres_per_px - im.current.height as f64 / 2.0).round() as isize,
    );
    let (mut on, mut both) = (0u64, 0u64);
    for y in 0..im.current.height {
        for x in 0..im.current.width {
            if im.current.get(x, y) {
                on += 1;
                let (rx, ry) = (x as isize + ox, y as isize + oy);
                if rx >= 0 && ry >= 0 && (rx as usize) < im.reference.width && (ry as usize) < im.reference.height && im.reference.get(rx as usize, ry as usize)
                {
                    both += 1;
                }
            }
        }
    }
    assert!(on > 0 && both as f64 / on as f64 >= 0.8 * jaccard, "overlay overlap {both}/{on}, J {jaccard}");
    d.command(&Command::ConfirmRadarFix);
    let pic = d.engine().picture();
    assert_eq!(pic.own_ship.source, PositionSource::RadarFix);
    let fix_error = (plane.to_local(pic.own_ship.position.unwrap()) - d.sim().truth().own.position).norm_m();
    eprintln!("DR error before the fix {dr_error:.0} m; proposal {proposal_error:.0} m (J {jaccard:.2}); after confirming {fix_error:.0} m");
    assert!(fix_error < 50.0, "radar fix {fix_error:.0} m from truth");
    d.run(30.0);
    let pic = d.engine().picture();
    assert_eq!(pic.own_ship.source, PositionSource::RadarFix, "dead reckoning from the fix");
    let later = (plane.to_local(pic.own_ship.position.unwrap()) - d.sim().truth().own.position).norm_m();
    assert!(later < 60.0, "{later:.0} m after 30 s of DR from the fix");
    // without a library the engine says why
    let mut bare = Drill::new(Scenario::load(&demo_scenario()).unwrap());
    bare.run(3.0);
    bare.command(&Command::StartRadarFix);
    assert!(bare.engine().picture().refused.unwrap().contains("no geo-referenced radar library"));
}

/// The demo drill with GNSS jammed from minute 20 for 20 minutes, 20 seeded runs: after 16
/// minutes of dead reckoning the navigator starts the radar fix and confirms the proposal. The
/// fix must be within 50 m of the truth in 95 % of runs (pixel 10 m); the DR error at the same
/// moment is reported beside it.
#[test]
fn jamming_drill_radar_fix_within_50_m_in_95_percent_of_runs() {
    use lookout::core::engine::RadarFixPicture;
    use lookout::core::sensors::Command;
    let dir = tempfile::tempdir().unwrap();
    let sc = Scenario::load(&demo_scenario()).unwrap();
    let mut db = lookout::core::voyage::VoyageDb::create(&dir.path().join("library.db")).unwrap();
    let spread = lookout::core::library::LibrarySpread::default();
    lookout::core::library::record_voyage_with_frames(
        lookout::core::library::reference_scenario(&sc, &spread, 0),
        &mut db,
        "sim",
        true,
        Some(40.0),
        Some(30.0),
    )
    .unwrap();
    let library = std::sync::Arc::new(db.radar_library().unwrap());
    let (mut fix_errors, mut dr_errors) = (Vec::new(), Vec::new());
    for run in 0..20u64 {
        let mut sc = sc.clone();
        sc.seed = 3000 + run;
        sc.gnss_faults = vec![lookout::core::truth::GnssFault::jamming(20.0, 20.0)];
        let plane = sc.plane;
        let mut d = Drill::new(sc).with_radar_library(library.clone());
        d.fast_forward(36.0 * 60.0);
        let dr = (plane.to_local(d.engine().picture().own_ship.position.unwrap()) - d.sim().truth().own.position).norm_m();
        d.command(&Command::StartRadarFix);
        d.run(3.0);
        let pic = d.engine().picture();
        let err = match pic.radar_fix {
            Some(RadarFixPicture::Proposed(_)) => {
                d.command(&Command::ConfirmRadarFix);
                (plane.to_local(d.engine().picture().own_ship.position.unwrap()) - d.sim().truth().own.position).norm_m()
            }
            other => {
                eprintln!("run {run}: no proposal ({other:?}, {:?})", pic.refused);
                f64::INFINITY
            }
        };
        fix_errors.push(err);
        dr_errors.push(dr);
    }
    let mut sorted = fix_errors.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let within = fix_errors.iter().filter(|e| **e <= 50.0).count();
    let mut dr_sorted = dr_errors.clone();
    dr_sorted.sort_by(|a, b| a.total_cmp(b));
    eprintln!("radar fix errors (m, sorted): {:?}", sorted.iter().map(|e| e.round()).collect::<Vec<_>>());
    eprintln!(
        "DR errors at the same moment (m, sorted): {:?}",
        dr_sorted.iter().map(|e| e.round()).collect::<Vec<_>>()
    );
    eprintln!("{within}/20 fixes within 50 m (10 m pixels)");
    assert!(within >= 19, "{within}/20 within 50 m");
}

/// The trainer's debrief of a recorded jamming drill: the alarm within 5 s of the fault, the
/// navigator's radar fix within 50 m of the truth, the dead reckoning's error before it, and the
/// tracks plotted.
#[test]
fn drill_debrief_gives_time_to_alarm_fix_errors_and_the_tracks() {
    use lookout::core::sensors::Command;
    use lookout::core::voyage::VoyageDb;
    let dir = tempfile::tempdir().unwrap();
    let (lib_path, _) = record_frames(dir.path(), "library", 6);
    let library = std::sync::Arc::new(VoyageDb::open_read_only(&lib_path).unwrap().radar_library().unwrap());
    // the drill's scenario: the demo with GNSS jammed from minute 2 for 10 minutes
    let scenario = dir.path().join("drill.toml");
    let mut text = std::fs::read_to_string(demo_scenario()).unwrap();
    text = text.replace("seed = 2026", "seed = 55");
    let assets = crate::util::root().join("assets");
    text = text.replace("\"../", &format!("\"{}/", assets.display()));
    text += "\n[[gnss_fault]]\nkind = \"jamming\"\nat_min = 2.0\nduration_min = 10.0\n";
    std::fs::write(&scenario, text).unwrap();
    let sc = Scenario::load(&scenario).unwrap();
    let start = sc.start;
    let mut d = Drill::new(sc).with_radar_library(library);
    let file = dir.path().join("drill.db");
    let rec = VoyageDb::create(&file)
        .unwrap()
        .into_recorder("jamming drill", "sim", Some(scenario.to_str().unwrap()), start)
        .unwrap();
    d.add_sink(Box::new(lookout::core::session::RecorderSink::new(
        rec,
        lookout::core::session::NavSampling::EverySecond,
    )));
    let run = |d: &mut Drill, seconds: u32| {
        for _ in 0..seconds {
            d.run(1.0);
        }
    };
    run(&mut d, 270);
    for (c, then) in [(Command::StartRadarFix, 3), (Command::ConfirmRadarFix, 30)] {
        // the session records the command with the engine's time, as the GUI's recording does
        d.command(&c);
        run(&mut d, then);
    }
    d.finish().unwrap();
    assert!(d.take_failure().is_none());

    let db = VoyageDb::open_read_only(&file).unwrap();
    let b = lookout::core::debrief::debrief(&db, 1).unwrap();
    assert!(b.notes.is_empty(), "{:?}", b.notes);
    let f = &b.faults[0];
    assert_eq!(f.kind, "jamming");
    let (alarm_at, text) = f.alarm.clone().expect("a GNSS alarm");
    let delay = alarm_at.seconds_since(f.start);
    assert!((0.0..=5.0).contains(&delay), "alarm {delay} s after the fault: {text}");
    assert_eq!(b.fixes.len(), 1);
    let fix = &b.fixes[0];
    let (err, dr) = (fix.error_m.unwrap(), fix.dr_error_before_m.unwrap());
    // (on the straight leg 2.5 min of dead reckoning is still good: both are small here)
    assert!(err < 50.0 && dr > 0.0, "fix {err:.0} m, DR before {dr:.0} m");
    assert!(fix.started.is_some());
    let md = b.markdown();
    assert!(md.contains("| jamming |") && md.contains("time to alarm") && md.contains("fix error"), "{md}");
    let png = dir.path().join("debrief.png");
    b.write_plot(&png).unwrap();
    let img = image::open(&png).unwrap().to_rgb8();
    // the radar-fixed track is drawn (blue), as is dead reckoning (orange)
    assert!(img.pixels().any(|p| p.0 == [40, 90, 230]) && img.pixels().any(|p| p.0 == [230, 130, 0]));
    // over the chart (land) with the corridor, and below it the errors against time with the
    // fault shaded
    for (what, colour) in [("land", [236, 222, 190]), ("corridor", [60, 170, 120]), ("fault", [250, 215, 215])] {
        assert!(img.pixels().any(|p| p.0 == colour), "no {what} drawn");
    }
    use image::GenericImageView;
    let (upper, lower) = (
        img.view(0, 0, img.width(), 820).to_image(),
        img.view(0, 820, img.width(), img.height() - 820).to_image(),
    );
    assert!(
        upper.pixels().any(|p| p.0 == [230, 130, 0]) && lower.pixels().any(|p| p.0 == [230, 130, 0]),
        "DR on both panels"
    );
    assert!(md.contains("| DR |") && md.contains("| RADAR FIX + DR |"), "{md}");
    eprintln!("{md}");
}

/// A trainer's failed gyro is met by the heading-lost warning: the debrief gives its time to
/// alarm (it said "none", looking for a GNSS alarm only), and a log reading low, which no alert
/// can tell, is said to be so.
#[test]
fn the_debrief_times_a_failed_sensor_s_alarm() {
    use lookout::core::sim::{SensorFault, SensorFaultKind};
    use lookout::core::voyage::VoyageDb;
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("drill.toml");
    let assets = crate::util::root().join("assets");
    let mut text = std::fs::read_to_string(demo_scenario())
        .unwrap()
        .replace("\"../", &format!("\"{}/", assets.display()));
    text += "\n[[sensor_fault]]\nkind = \"gyro_failed\"\nat_min = 0.5\nduration_min = 0.5\n";
    text += "\n[[sensor_fault]]\nkind = \"log_low\"\npercent = 10.0\nat_min = 0.2\nduration_min = 1.0\n";
    std::fs::write(&scenario, text).unwrap();
    let sc = Scenario::load(&scenario).unwrap();
    assert_eq!(sc.sensor_faults[0], SensorFault::new(SensorFaultKind::GyroFailed, 0.5, 0.5));
    let start = sc.start;
    let mut d = Drill::new(sc);
    d.sim_mut().set_radar(false);
    let file = dir.path().join("drill.db");
    let rec = VoyageDb::create(&file)
        .unwrap()
        .into_recorder("gyro drill", "sim", Some(scenario.to_str().unwrap()), start)
        .unwrap();
    d.add_sink(Box::new(lookout::core::session::RecorderSink::new(
        rec,
        lookout::core::session::NavSampling::EverySecond,
    )));
    for _ in 0..90 {
        d.run(1.0);
    }
    d.finish().unwrap();
    let b = lookout::core::debrief::debrief(&VoyageDb::open_read_only(&file).unwrap(), 1).unwrap();
    let gyro = b.faults.iter().find(|f| f.kind == "gyro failed").expect("the gyro's fault");
    let (at, text) = gyro.alarm.clone().expect("the heading-lost warning");
    let delay = at.seconds_since(gyro.start);
    assert!((5.0..=7.0).contains(&delay) && text.contains("Heading lost"), "{delay} s: {text}");
    let md = b.markdown();
    assert!(md.contains("| log low |") && md.contains("no alert tells it"), "{md}");
}
