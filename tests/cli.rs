//! The `lookout` command as a user runs it.

use crate::util::{broken_scenario, demo_scenario, lookout, root};

#[test]
fn help_lists_only_the_verbs_that_work() {
    let (code, out, _) = lookout(&["--help"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("gui") && out.contains("sim") && out.contains("relpos") && out.contains("track") && out.contains("monitor"),
        "{out}"
    );
    for verb in ["match", "import", "replay", "report", "library", "live", "debrief"] {
        assert!(out.lines().any(|l| l.trim_start().starts_with(verb)), "{verb} missing:\n{out}");
    }
}

#[test]
fn import_a_capture_then_replay_it_with_a_report() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("halo.db");
    let pcap = crate::util::root().join("tests/data/radar/halo_and_0183.pcap.gz");
    let (code, out, err) = lookout(&["import", "--pcap", pcap.to_str().unwrap(), "--out", db.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("6528 radar spokes from 236.6.9.51:7059") && out.contains("of [2048] spokes"),
        "{out}"
    );
    let report = dir.path().join("r.md");
    let (code, out, err) = lookout(&["replay", db.to_str().unwrap(), "--report", report.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("6528 radar spokes, 3 scans"), "{out}");
    let md = std::fs::read_to_string(&report).unwrap();
    assert!(md.contains("# Voyage report: halo_and_0183.pcap.gz"), "{md}");
}

/// `replay --tracks` of the moored 4G (no position, no heading): every scan's tracks, each row
/// in the radar's head-up frame and saying so, and as many firm tracks in the file as the
/// summary counts.
#[test]
fn replay_writes_every_scan_s_tracks_with_their_frame() {
    let dir = tempfile::tempdir().unwrap();
    let (db, csv) = (dir.path().join("4g.db"), dir.path().join("tracks.csv"));
    let capture = crate::util::root().join("tests/data/radar/navico_4g_no_position.pcap.gz");
    let (code, _, err) = lookout(&["import", "--pcap", capture.to_str().unwrap(), "--out", db.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = lookout(&["replay", db.to_str().unwrap(), "--tracks", csv.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(lookout::core::ata::csvio::TRACK_CSV_HEADER));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(
        rows.len() > 100 && rows.iter().all(|r| r.len() == 15 && r[14] == "head_up"),
        "{} rows",
        rows.len()
    );
    let firm: std::collections::BTreeSet<&str> = rows.iter().filter(|r| r[3] == "firm").map(|r| r[2]).collect();
    assert!(
        out.contains(&format!(" {} targets tracked firm (", firm.len())),
        "{} firm in the file; {out}",
        firm.len()
    );
}

#[test]
fn import_of_a_log_and_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("log.db");
    let log = crate::util::root().join("tests/data/nmea/bundg_zeus_9.log");
    let (code, out, err) = lookout(&["import", "--nmea", log.to_str().unwrap(), "--out", db.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("GPRMC") && out.contains("times from the sentences' own times"), "{out}");
    // its debrief has own ship's track, replayed from the sentences (an import keeps no samples)
    let (md, png) = (dir.path().join("debrief.md"), dir.path().join("debrief.png"));
    let (code, _, err) = lookout(&["debrief", db.to_str().unwrap(), "--out", md.to_str().unwrap(), "--plot", png.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::read_to_string(&md)
            .unwrap()
            .contains("own ship's track is replayed from its sentences")
    );
    assert!(image::open(&png).unwrap().width() > 0);
    // Not a capture, not NMEA, no such file, both or neither source: one clear line each.
    let text = dir.path().join("notes.txt");
    std::fs::write(&text, "hello\nworld\n").unwrap();
    for args in [
        vec!["import", "--pcap", text.to_str().unwrap(), "--out", db.to_str().unwrap()],
        vec!["import", "--nmea", text.to_str().unwrap(), "--out", db.to_str().unwrap()],
        vec!["import", "--nmea", "/nonexistent/x.log", "--out", db.to_str().unwrap()],
    ] {
        let (code, _, err) = lookout(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.starts_with("lookout: ") && err.trim().lines().count() == 1, "{err}");
        assert!(err.contains("notes.txt") || err.contains("/nonexistent/x.log"), "{err}");
    }
    let (code, _, _) = lookout(&["import", "--out", db.to_str().unwrap()]);
    assert_ne!(code, 0);
    // what is wrong with a database given, said as it is
    let empty = dir.path().join("empty.db");
    std::fs::write(&empty, "").unwrap();
    let db_s = db.to_str().unwrap();
    for (args, says) in [
        (
            vec!["replay", text.to_str().unwrap()],
            "notes.txt: not a Lookout voyage database (not an SQLite file",
        ),
        (
            vec!["replay", empty.to_str().unwrap()],
            "empty.db: not a Lookout voyage database (the file is empty)",
        ),
        (vec!["replay", "/nonexistent/v.db"], "/nonexistent/v.db: no such file"),
        (vec!["replay", db_s, "--voyage", "7"], "log.db: no voyage 7 (it holds voyage 1)"),
        (
            vec!["import", "--nmea", log.to_str().unwrap(), "--out", text.to_str().unwrap()],
            "notes.txt: not a Lookout voyage database",
        ),
    ] {
        let (code, _, err) = lookout(&args);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.contains(says) && err.trim().lines().count() == 1, "{args:?}: {err}");
    }
    assert_eq!(std::fs::read_to_string(&text).unwrap(), "hello\nworld\n", "not written over");
}

#[test]
fn sim_records_a_voyage_with_truth() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("v.db");
    let (code, out, err) = lookout(&[
        "sim",
        "--scenario",
        demo_scenario().to_str().unwrap(),
        "--minutes",
        "0.5",
        "--out",
        db.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("voyage 1: 0.5 min"), "{out}");
    let vdb = lookout::core::voyage::VoyageDb::open_read_only(&db).unwrap();
    let v = &vdb.voyages().unwrap()[0];
    assert_eq!(v.kind, "sim");
    assert_eq!(v.ended.unwrap().seconds_since(v.started), 30.0);
    // 30 s at 1 Hz: GGA + RMC + VHW each second, HDT at 5 Hz; the first second at t=0 too
    assert_eq!(vdb.count("nav_samples", v.id).unwrap(), 31);
    assert_eq!(vdb.count("truth_own_ship", v.id).unwrap(), 31);
    let lines = vdb.nmea_lines(v.id).unwrap();
    assert_eq!(lines.iter().filter(|(_, l)| l.contains("GGA")).count(), 31);
    assert_eq!(lines.iter().filter(|(_, l)| l.contains("HDT")).count(), 151);
    assert!(
        vdb.count("truth_targets", v.id).unwrap() >= 31 * 2,
        "the ferry and the tug are on scene from the start"
    );
}

fn assert_one_clear_line(args: &[&str], must_contain: &[&str]) {
    let (code, out, err) = lookout(args);
    assert_ne!(code, 0, "bad input accepted: {out}");
    assert_eq!(err.trim_end().lines().count(), 1, "expected one error line, got:\n{err}");
    for m in must_contain {
        assert!(err.contains(m), "error '{}' does not mention '{m}'", err.trim());
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.matches("(os error").count() <= 1, "the cause said twice: {err}");
}

#[test]
fn malformed_inputs_get_one_clear_line_and_a_non_zero_exit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.db");
    let out = out.to_str().unwrap();
    let run = |from: &str, to: &str, expect: &[&str]| {
        let sc = broken_scenario(dir.path(), from, to);
        assert_one_clear_line(&["sim", "--scenario", sc.to_str().unwrap(), "--minutes", "1", "--out", out], expect);
    };
    // scenario: a wrong type (named with its line), an unknown key, a value out of range
    let demo = std::fs::read_to_string(crate::util::demo_scenario()).unwrap();
    let rpm_line = format!("line {}", demo.lines().position(|l| l.starts_with("rpm = 24.0")).unwrap() + 1);
    run("rpm = 24.0", "rpm = \"fast\"", &["broken.toml", &rpm_line]);
    run("sea_clutter", "sea_cluter", &["broken.toml", "unknown field `sea_cluter`"]);
    run(
        "length_m = 55.0",
        "length_m = -1.0",
        &["broken.toml", "target 1 ('Yeongjong Car Ferry').length_m = -1 is out of range"],
    );

    // a malformed RTZ: a waypoint with a position that is not a number
    let rtz = std::fs::read_to_string(crate::util::root().join("assets/routes/incheon_deokjeokdo.rtz")).unwrap();
    let bad_rtz = dir.path().join("bad.rtz");
    std::fs::write(&bad_rtz, rtz.replacen("lat=\"37.4050\"", "lat=\"37.4O50\"", 1)).unwrap();
    run(
        "../routes/incheon_deokjeokdo.rtz",
        bad_rtz.to_str().unwrap(),
        &["bad.rtz:13:", "lat=\"37.4O50\" is not a number"],
    );

    // a malformed GeoJSON: cut short
    let bad_geo = dir.path().join("bad.geojson");
    let geo = std::fs::read_to_string(crate::util::root().join("assets/coast/incheon_coast_kostat2018.geojson")).unwrap();
    std::fs::write(&bad_geo, &geo[..geo.len() / 2]).unwrap();
    run(
        "../coast/incheon_coast_kostat2018.geojson",
        bad_geo.to_str().unwrap(),
        &["bad.geojson:1:", "not valid JSON"],
    );

    // a file that is not there, and a bad number of minutes
    assert_one_clear_line(
        &["sim", "--scenario", "/nonexistent/drill.toml", "--minutes", "1", "--out", out],
        &["/nonexistent/drill.toml", "cannot read"],
    );
    assert_one_clear_line(
        &["sim", "--scenario", demo_scenario().to_str().unwrap(), "--minutes", "0", "--out", out],
        &["--minutes 0"],
    );
}

#[test]
fn relpos_prints_the_table_codes_and_a_plot() {
    let dir = tempfile::tempdir().unwrap();
    let targets = dir.path().join("t.csv");
    // own ship off Incheon; a target 500 m due east and one 2 km away (beyond Dmax)
    std::fs::write(&targets, "own_lat,own_lon,lat,lon\n37.4,126.5,37.4,126.50565\n37.4,126.5,37.418,126.5\n").unwrap();
    let png = dir.path().join("mse.png");
    let (code, out, err) = lookout(&[
        "relpos",
        "--dmax",
        "1000",
        "--range-bits",
        "8",
        "--bearing-bits",
        "8",
        "--alpha",
        "1.02",
        "--samples",
        "20000",
        "--targets",
        targets.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[1], "radius_m,latlon_8+8_uniform,polar_uniform,polar_lut");
    assert_eq!(
        lines[2..7].iter().map(|l| l.split(',').next().unwrap()).collect::<Vec<_>>(),
        ["200", "400", "600", "800", "1000"]
    );
    let east: Vec<&str> = lines.iter().find(|l| l.starts_with("37.4,126.5,37.4,")).unwrap().split(',').collect();
    assert!(
        (east[4].parse::<f64>().unwrap() - 500.0).abs() < 2.0 && (east[5].parse::<f64>().unwrap() - 90.0).abs() < 0.1,
        "{east:?}"
    );
    assert!(east[11].parse::<f64>().unwrap() < 10.0, "decoded within its cell: {east:?}");
    assert!(out.contains("beyond Dmax"));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (960, 600));
}

#[test]
fn relpos_bad_parameters_get_one_clear_line() {
    assert_one_clear_line(
        &["relpos", "--bits", "16", "--range-bits", "8", "--bearing-bits", "7"],
        &["M = 8 plus bearing bits N = 7 is 15, but K = 16"],
    );
    assert_one_clear_line(&["relpos", "--alpha", "1"], &["alpha = 1 must be a number greater than 1"]);
    assert_one_clear_line(&["relpos", "--dmax", "0"], &["Dmax = 0 m must be a positive number"]);
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("t.csv");
    std::fs::write(&bad, "own_lat,own_lon,lat,lon\n37.4,126.5,37.4,east\n").unwrap();
    assert_one_clear_line(
        &["relpos", "--samples", "10", "--targets", bad.to_str().unwrap()],
        &["t.csv:2: lon 'east' is not a number"],
    );
}

#[test]
fn track_verb_follows_a_crossing_target_and_names_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    // own ship north at 10 kn; a target 2 NM east heading west at 12 kn, one plot a scan
    let kn = 1852.0 / 3600.0;
    let mut plots = String::from("scan,time_s,range_m,bearing_deg,amplitude\n");
    let mut own = String::from("time_s,x_m,y_m,hdg_deg\n");
    for k in 0..80 {
        let t = k as f64 * 2.5;
        let (ox, oy) = (0.0, 10.0 * kn * t);
        let (tx, ty) = (3704.0 - 12.0 * kn * t, 500.0);
        let (dx, dy) = (tx - ox, ty - oy);
        let noise = ((k * 37 % 11) as f64 - 5.0) * 3.0;
        plots.push_str(&format!(
            "{k},{t},{},{},200\n",
            (dx * dx + dy * dy).sqrt() + noise,
            dx.atan2(dy).to_degrees().rem_euclid(360.0)
        ));
        own.push_str(&format!("{t},{ox},{oy},0\n"));
    }
    let (p, o, out) = (dir.path().join("p.csv"), dir.path().join("o.csv"), dir.path().join("t.csv"));
    std::fs::write(&p, &plots).unwrap();
    std::fs::write(&o, &own).unwrap();
    let (code, _, err) = lookout(&[
        "track",
        "--plots",
        p.to_str().unwrap(),
        "--own",
        o.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let t = std::fs::read_to_string(&out).unwrap();
    assert!(t.starts_with("scan,time_s,track_id,status,x_m,y_m,range_m,bearing_deg,course_deg,speed_kn,rel_course_deg,rel_speed_kn,cpa_nm,tcpa_min,frame\n"));
    let last: Vec<&str> = t.lines().last().unwrap().split(',').collect();
    assert_eq!(last[0], "79");
    assert_eq!(last[3], "firm");
    let (course, speed) = (last[8].parse::<f64>().unwrap(), last[9].parse::<f64>().unwrap());
    assert!((course - 270.0).abs() < 3.0 && (speed - 12.0).abs() < 0.5, "course {course} speed {speed}");
    // bad input: a malformed number, a missing column, scans going backwards
    std::fs::write(&p, "scan,time_s,range_m,bearing_deg\n0,0,1000,90\n1,2.5,10O0,90\n").unwrap();
    assert_one_clear_line(
        &["track", "--plots", p.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &["p.csv:3: range_m '10O0' is not a number"],
    );
    std::fs::write(&p, "scan,time_s,range\n0,0,1000\n").unwrap();
    assert_one_clear_line(
        &["track", "--plots", p.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &["p.csv:1: no column 'range_m'"],
    );
    std::fs::write(&p, "scan,time_s,range_m,bearing_deg\n5,0,1000,90\n3,2.5,1000,90\n").unwrap();
    assert_one_clear_line(
        &["track", "--plots", p.to_str().unwrap(), "--out", out.to_str().unwrap()],
        &["p.csv:3: scan 3 comes after scan 5"],
    );
    std::fs::write(&o, "time_s,x_m,y_m\n0,0,0\n").unwrap();
    assert_one_clear_line(
        &[
            "track",
            "--plots",
            p.to_str().unwrap(),
            "--own",
            o.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &["o.csv:1: no column 'hdg_deg'"],
    );
}

/// `library` builds reference voyages, `sim --history` records monitor steps and alerts,
/// `report` writes the Step D report, and `monitor` follows DESIGN.md's contract.
#[test]
fn library_sim_report_and_monitor_verbs() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    library_sim_and_report(&p);
    let (x, fixes) = recorded_fixes_and_three_off_track(&p("v.db"));
    std::fs::write(p("x.csv"), &x).unwrap();
    let route = lookout::assets_dir().join("routes/incheon_deokjeokdo.rtz");
    let route = route.to_str().unwrap();
    monitor_follows_the_contract(&p, route, fixes);
    monitor_names_bad_input(&p, route);
}

/// `library`, then `sim --history` and `report` of the voyage it recorded.
fn library_sim_and_report(p: &dyn Fn(&str) -> String) {
    let scenario = demo_scenario().to_str().unwrap().to_string();
    let (code, out, err) = lookout(&["library", "--scenario", &scenario, "--voyages", "3", "--minutes", "6", "--out", &p("h.db")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("3 reference voyages"), "{out}");
    let (code, out, err) = lookout(&["sim", "--scenario", &scenario, "--minutes", "4", "--out", &p("v.db"), "--history", &p("h.db")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("241 monitor steps"), "{out}");
    let (code, _, err) = lookout(&["report", &p("v.db"), "--out", &p("r.md"), "--csv", &p("r.csv")]);
    assert_eq!(code, 0, "{err}");
    let md = std::fs::read_to_string(p("r.md")).unwrap();
    assert!(
        md.contains("## Route monitoring") && md.contains("241 fixes") && md.contains("| B: history area | 0 |"),
        "{md}"
    );
    assert!(
        std::fs::read_to_string(p("r.csv"))
            .unwrap()
            .starts_with("record,time_utc,end_utc,lat,lon,item,priority,state,detail")
    );
}

/// The fixes `sim` recorded, then three 400 m east of the track: X.csv's text, and the number
/// of recorded fixes.
pub fn recorded_fixes_and_three_off_track(db: &str) -> (String, usize) {
    let vdb = lookout::core::voyage::VoyageDb::open_read_only(std::path::Path::new(db)).unwrap();
    let fixes = vdb.nav_fixes(1).unwrap();
    let mut x = String::from("time_utc,lat,lon,cog_deg,sog_kn\n");
    for (t, ll, cog, sog) in &fixes {
        x += &format!("{},{},{},{},{}\n", t.iso(), ll.lat_deg, ll.lon_deg, cog.unwrap_or(0.0), sog.unwrap_or(0.0));
    }
    let (t, ll, cog, sog) = fixes.last().unwrap();
    let plane = lookout::core::geo::LocalPlane::new(*ll);
    for k in 1..=3 {
        let q = plane.to_latlon(lookout::core::geo::EastNorth::new(400.0, 0.0));
        x += &format!(
            "{},{},{},{},{}\n",
            t.plus_seconds(k as f64).iso(),
            q.lat_deg,
            q.lon_deg,
            cog.unwrap(),
            sog.unwrap()
        );
    }
    (x, fixes.len())
}

/// `monitor` on X.csv: A.csv's columns, the recorded fixes safe, the three off track to check.
fn monitor_follows_the_contract(p: &dyn Fn(&str) -> String, route: &str, fixes: usize) {
    let (code, _, err) = lookout(&[
        "monitor",
        "--route",
        route,
        "--fixes",
        &p("x.csv"),
        "--history",
        &p("h.db"),
        "--out",
        &p("a.csv"),
    ]);
    assert_eq!(code, 0, "{err}");
    let a = std::fs::read_to_string(p("a.csv")).unwrap();
    let lines: Vec<&str> = a.lines().collect();
    assert!(
        lines[0].starts_with("time_utc,xtd_m,in_safe_width,eta_ok,in_history_area,lookahead_ok,status,message"),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 1 + fixes + 3);
    assert!(lines[1..=fixes].iter().all(|l| l.contains(",true,true,true,true,safe,Safe navigation,")), "{a}");
    for l in &lines[fixes + 1..] {
        let c: Vec<&str> = l.split(',').collect();
        assert_eq!((c[2], c[4], c[6]), ("false", "false", "check"), "{l}");
        assert!(c[1].parse::<f64>().unwrap().abs() > 300.0 && l.contains("Check route or GPS position"), "{l}");
    }
    // without a library the history column is empty
    let (code, _, err) = lookout(&["monitor", "--route", route, "--fixes", &p("x.csv"), "--out", &p("a2.csv"), "--korean"]);
    assert_eq!(code, 0, "{err}");
    let a2 = std::fs::read_to_string(p("a2.csv")).unwrap();
    assert!(a2.lines().nth(1).unwrap().contains(",true,true,,true,safe,안전 운항,"), "{a2}");
}

/// Bad input to `monitor` and `report`: one clear line naming the file, the line and the field.
fn monitor_names_bad_input(p: &dyn Fn(&str) -> String, route: &str) {
    std::fs::write(
        p("bad.csv"),
        "time_utc,lat,lon,cog_deg,sog_kn\n2026-06-01T00:30:00Z,37.44,126.58,200,10\n2026-06-01T00:30:01Z,north,126.58,200,10\n",
    )
    .unwrap();
    assert_one_clear_line(
        &["monitor", "--route", route, "--fixes", &p("bad.csv"), "--out", &p("a3.csv")],
        &["bad.csv:3", "lat"],
    );
    std::fs::write(p("bad2.csv"), "time_utc,lat,lon,sog_kn\n").unwrap();
    assert_one_clear_line(
        &["monitor", "--route", route, "--fixes", &p("bad2.csv"), "--out", &p("a3.csv")],
        &["bad2.csv", "cog_deg"],
    );
    std::fs::write(p("one.rtz"), r#"<route xmlns="http://www.cirm.org/RTZ/1/1" version="1.1"><routeInfo routeName="x"/><waypoints><waypoint id="1"><position lat="37.4" lon="126.5"/></waypoint></waypoints></route>"#).unwrap();
    assert_one_clear_line(
        &["monitor", "--route", &p("one.rtz"), "--fixes", &p("x.csv"), "--out", &p("a3.csv")],
        &["one.rtz", "waypoint"],
    );
    assert_one_clear_line(
        &[
            "monitor",
            "--route",
            route,
            "--fixes",
            &p("x.csv"),
            "--history",
            &p("x.csv"),
            "--out",
            &p("a3.csv"),
        ],
        &["x.csv"],
    );
    assert_one_clear_line(&["report", &p("nothing.db"), "--out", &p("r2.md")], &["nothing.db"]);
}

/// `lookout chart summary` on the real NOAA cell, and `lookout route check` of a route in its main channel:
/// clear for a 3 m draught with 1 m under the keel; at 3.6 m the fish haven (an obstruction with
/// 4.5 m over it) at the first waypoint is met, with its position, and the status is 1. A route
/// the cell does not cover is named not checked, with status 1, not reported clear.
#[test]
fn the_enc_is_read_and_a_route_checked_against_it_for_the_ships_draught() {
    let cell = root().join("assets/charts/US4MD81M/US4MD81M.000");
    let route = root().join("tests/data/s57/chesapeake_main_channel.rtz");
    let (code, out, err) = lookout(&["chart", "summary", cell.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("edition 31 update 3") && out.contains("7339 features") && out.contains("DEPARE   525"),
        "{out}"
    );
    let check = |draught: &str| {
        lookout(&[
            "route",
            "check",
            "--route",
            route.to_str().unwrap(),
            "--enc",
            cell.to_str().unwrap(),
            "--draught-m",
            draught,
            "--ukc-m",
            "1",
        ])
    };
    let (code, out, err) = check("3");
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("safety depth 4.0 m") && out.contains("no leg or corridor meets"), "{out}");
    let (code, out, _) = check("3.6");
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("leg 1 (S → N): the track meets danger: OBSTRN 4.5 m (US4MD81M.000 feature 3479) at 38.57000° N 76.41715° W"),
        "{out}"
    );
    let (code, _, err) = check("80");
    assert_eq!(code, 2);
    assert!(err.contains("--draught-m 80: expected metres from 0 to 50"), "{err}");
    // a route the cell does not cover (off Newfoundland, against Chesapeake Bay) is not clear:
    // nothing of it was checked, and the status says so
    let far = root().join("tests/data/rtz/DefaultWaypoint.rtz");
    let (code, out, err) = lookout(&[
        "route",
        "check",
        "--route",
        far.to_str().unwrap(),
        "--enc",
        cell.to_str().unwrap(),
        "--draught-m",
        "3",
    ]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        out.contains("leg 1 (") && out.contains("lies outside the charts' coverage") && out.contains("not checked"),
        "{out}"
    );
    assert!(
        out.contains("no part of the route lies on the charts given: nothing of it was checked"),
        "{out}"
    );
}

/// A GPX file with two routes — the main channel and one off Newfoundland — has both checked,
/// each named; the second is not checked for want of a chart, and the status says so. Before,
/// the first alone was checked and called clear, with no word of the second.
#[test]
fn every_route_of_a_gpx_file_is_checked() {
    let cell = root().join("assets/charts/US4MD81M/US4MD81M.000");
    let rtept = |rtz: &str| {
        let r = lookout::core::route::read_route(&root().join(rtz)).unwrap();
        let points: Vec<String> = r
            .waypoints
            .iter()
            .map(|w| format!("<rtept lat=\"{}\" lon=\"{}\"/>", w.position.lat_deg, w.position.lon_deg))
            .collect();
        points.concat()
    };
    let gpx = format!(
        "<gpx version=\"1.1\">\n<rte><name>channel</name>{}</rte>\n<rte><name>Newfoundland</name>{}</rte>\n</gpx>\n",
        rtept("tests/data/s57/chesapeake_main_channel.rtz"),
        rtept("tests/data/rtz/DefaultWaypoint.rtz")
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("two.gpx");
    std::fs::write(&file, gpx).unwrap();
    let (code, out, err) = lookout(&[
        "route",
        "check",
        "--route",
        file.to_str().unwrap(),
        "--enc",
        cell.to_str().unwrap(),
        "--draught-m",
        "3",
    ]);
    assert_eq!(code, 1, "{out}{err}");
    let second = out.find("route 2 of 2").unwrap_or_else(|| panic!("{out}"));
    assert!(
        out[..second].contains("route 1 of 2") && out[..second].contains("no leg or corridor meets"),
        "{out}"
    );
    assert!(
        out[second..].contains("Newfoundland") && out[second..].contains("nothing of it was checked"),
        "{out}"
    );
}

/// A cell cut short (here at 9/10, a copy broken off or a download that stopped) is not
/// believed clear: the route check names the cell, what was wrong and the legs it charts, and
/// the status is 1; the whole cell gives 0 on the same route.
#[test]
fn a_route_check_against_a_cell_cut_short_is_not_clear() {
    let dir = tempfile::tempdir().unwrap();
    let whole = std::fs::read(root().join("assets/charts/US4MD81M/US4MD81M.000")).unwrap();
    let cut = dir.path().join("US4MD81M.000");
    std::fs::write(&cut, &whole[..whole.len() * 9 / 10]).unwrap();
    let route = root().join("tests/data/s57/chesapeake_main_channel.rtz");
    let (code, out, err) = lookout(&[
        "route",
        "check",
        "--route",
        route.to_str().unwrap(),
        "--enc",
        cut.to_str().unwrap(),
        "--draught-m",
        "3",
    ]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("US4MD81M.000 was not read whole (1 problem, the first: "), "{out}");
    assert!(out.contains("the file is truncated") && out.contains("leg 1 not fully checked"), "{out}");
    assert!(out.contains("in what the charts hold, no leg or corridor meets"), "{out}");
}

/// `monitor` of a route far from the bundled (Korean) coastline, with no --coast: it says the
/// distance to the coast is unknown there instead of measuring it to a coast half a world away.
#[test]
fn monitor_far_from_the_bundled_coast_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let fixes = dir.path().join("fixes.csv");
    std::fs::write(&fixes, "time_utc,lat,lon,cog_deg,sog_kn\n2026-01-01T00:00:00Z,38.5,-76.42,0,10\n").unwrap();
    let route = root().join("tests/data/s57/chesapeake_main_channel.rtz");
    let out = dir.path().join("steps.csv");
    let args = [
        "monitor",
        "--route",
        route.to_str().unwrap(),
        "--fixes",
        fixes.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, _, err) = lookout(&args);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("the route is far from the bundled coastline") && err.contains("--coast"), "{err}");
}

/// A route exported from OpenCPN as GPX is checked against the ENC as its RTZ is: the same legs,
/// each with the default safe width.
#[test]
fn a_gpx_route_is_checked_against_the_enc_like_an_rtz() {
    let cell = root().join("assets/charts/US4MD81M/US4MD81M.000");
    let check = |route: &str| {
        lookout(&[
            "route",
            "check",
            "--route",
            root().join(route).to_str().unwrap(),
            "--enc",
            cell.to_str().unwrap(),
            "--draught-m",
            "7.5",
            "--ukc-m",
            "1.5",
        ])
    };
    let (code, out, err) = check("tests/data/routes/chesapeake_southbound_opencpn.gpx");
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.starts_with("Chesapeake Bay southbound (4 legs)") && out.contains("no leg or corridor meets"),
        "{out}"
    );
}

/// `gui --screenshot` takes a capture as the window does: imported beside itself, then
/// replayed to the frame (it used to say the capture was a damaged database).
#[test]
fn a_screenshot_of_a_capture_replays_it_without_an_import_first() {
    let dir = tempfile::tempdir().unwrap();
    let capture = dir.path().join("halo_and_0183.pcap.gz");
    std::fs::copy(root().join("tests/data/radar/halo_and_0183.pcap.gz"), &capture).unwrap();
    let png = dir.path().join("shot.png");
    let args = [
        "gui",
        "--replay",
        capture.to_str().unwrap(),
        "--screenshot",
        png.to_str().unwrap(),
        "--run-s",
        "3",
        "--size",
        "640x400",
    ];
    let (code, _, err) = lookout(&args);
    assert_eq!(code, 0, "{err}");
    let shot = image::open(&png).unwrap();
    assert!(shot.width() >= 640 && shot.height() >= 400, "{}×{}", shot.width(), shot.height());
    assert!(
        dir.path()
            .read_dir()
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".db")),
        "the voyage is kept beside the capture"
    );
}

/// The replay report of a real log with AIS (the GoFree log at Harlingen) has an AIS section:
/// how many ships were heard, that none was dangerous, and the nearest first (UNDINE, 0.04 NM,
/// moored alongside). Before, the report said nothing of AIS.
#[test]
fn the_replay_report_says_what_ais_was_heard() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("g.db");
    let log = root().join("tests/data/nmea/gofree-merrimac.log");
    let (code, _, err) = lookout(&["import", "--nmea", log.to_str().unwrap(), "--out", db.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let report = dir.path().join("r.md");
    let (code, _, err) = lookout(&["replay", db.to_str().unwrap(), "--report", report.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let md = std::fs::read_to_string(&report).unwrap();
    let ais = &md[md.find("## AIS").unwrap_or_else(|| panic!("{md}"))..];
    assert!(
        ais.contains("ships heard") && ais.contains("1507 sentences") && ais.contains("0 not decoded"),
        "{ais}"
    );
    assert!(ais.contains("closing): none."), "{ais}");
    let first_row = ais.lines().find(|l| l.starts_with("| ") && !l.starts_with("| ship")).unwrap();
    assert!(first_row.starts_with("| UNDINE (244650242) | A | 0.04 |"), "{first_row}");
}
