//! The real app, off-screen, through egui_kittest on wgpu (Mesa's software renderer here).

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use lookout::core::drill::Drill;
use lookout::core::geo::NM_M;
use lookout::core::sim::Scenario;
use lookout::ui::{LookoutApp, fmt_lat, fmt_lon};

fn harness(step_s: f64) -> Harness<'static, LookoutApp> {
    let sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    Harness::builder().with_size(egui::vec2(1100.0, 720.0)).wgpu().build_eframe(move |cc| {
        let mut app = LookoutApp::new(cc, Drill::new(sc));
        app.fixed_step_s = Some(step_s);
        app
    })
}

/// Runs the demo for 8 simulated seconds (3.2 sweeps), then checks the rendered image: the
/// radar layer drew echoes inside the radar disc and nowhere else, and the status bar shows the
/// simulated position. Keeps a snapshot of what it saw.
#[test]
fn demo_drill_shows_the_sweep_over_the_chart_and_the_position() {
    let mut h = harness(0.25);
    h.run_steps(32);
    let pic = h.state().picture();
    assert!(pic.input.spokes > 6000, "{:?}", pic.input);
    let p = pic.own_ship.position.expect("a GNSS position after 8 s");
    h.get_by_label_contains(&fmt_lat(p.lat_deg));
    h.get_by_label_contains(&fmt_lon(p.lon_deg));
    h.get_by_label_contains("POS GNSS");

    h.state_mut().paused = true;
    h.run_steps(2);
    let with_radar = h.render().expect("render with radar");
    // Vulkan and GL software rasterisers differ in about a dozen pixels; a real change is thousands
    h.snapshot_options("demo_drill", &egui_kittest::SnapshotOptions::new().max_failed_pixels(100));
    h.state_mut().show_radar = false;
    h.run_steps(2);
    let without = h.render().expect("render without radar");
    assert_eq!(with_radar.dimensions(), without.dimensions());

    // the antenna is at the chart centre (the view follows own ship); the radar disc is the
    // range scale around it
    let (w, hgt) = with_radar.dimensions();
    let ppp = w as f32 / 1100.0;
    let _ = hgt;
    let app = h.state();
    let antenna = app.own_ship_on_screen().unwrap();
    let chart_centre = (antenna.x * ppp, antenna.y * ppp);
    let chart = app.chart_rect();
    let range_px = (pic.radar.range_m / app_metres_per_point(app)) as f32 * ppp;
    let (mut inside, mut inside_changed, mut outside_changed, mut orange) = (0u32, 0u32, 0u32, 0u32);
    for (x, y, a) in with_radar.enumerate_pixels() {
        if !chart.shrink(2.0).contains(egui::pos2(x as f32 / ppp, y as f32 / ppp)) {
            continue;
        }
        let b = without.get_pixel(x, y);
        let d: i32 = (0..3).map(|k| (a[k] as i32 - b[k] as i32).abs()).sum();
        let r = ((x as f32 - chart_centre.0).powi(2) + (y as f32 - chart_centre.1).powi(2)).sqrt();
        if r < range_px * 0.97 && r > 20.0 * ppp {
            inside += 1;
            if d > 30 {
                inside_changed += 1;
                if a[0] as i32 > a[2] as i32 + 40 {
                    orange += 1;
                }
            }
        } else if r > range_px * 1.05 && d > 30 {
            outside_changed += 1;
        }
    }
    let frac = inside_changed as f64 / inside as f64;
    assert!(frac > 0.01, "radar layer changed only {inside_changed} of {inside} pixels in the disc");
    assert!(frac < 0.6, "radar layer painted {frac:.2} of the disc: the sea should mostly show through");
    assert!(orange as f64 > 0.8 * inside_changed as f64, "echoes are not drawn in the echo colour");
    assert_eq!(outside_changed, 0, "radar layer drew outside its range");
}

fn app_metres_per_point(app: &LookoutApp) -> f64 {
    app.metres_per_point()
}

#[test]
fn range_scale_and_pause_are_driven_through_the_widgets() {
    let mut h = harness(0.5);
    h.run_steps(4);
    let time = |h: &Harness<'static, LookoutApp>| h.state().mode.drill().unwrap().time();
    let t0 = time(&h);
    h.get_by_label("Pause").click();
    h.run_steps(4);
    let t1 = time(&h);
    h.run_steps(4);
    assert_eq!(time(&h), t1, "paused, time stands still");
    assert!(t1 > t0);
    h.get_by_label("Play").click();
    h.run_steps(2);
    assert!(time(&h) > t1);

    h.get_by_label("Range").click();
    h.run_steps(2);
    h.get_by_label("6 NM").click();
    h.run_steps(8);
    assert_eq!(h.state().picture().radar.range_m, (6.0 * NM_M) as f32 as f64, "the radar took the new range");
}

/// At minute 26 of the drill the coastal tanker closes: it is tracked from the radar video,
/// listed, and raises the CPA/TCPA alarm; "Cancel" takes it off the display.
#[test]
fn tracked_target_alarms_and_can_be_cancelled() {
    let sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).build_eframe(move |cc| {
        let mut drill = Drill::new(sc);
        drill.fast_forward(26.0 * 60.0);
        let mut app = LookoutApp::new(cc, drill);
        app.fixed_step_s = Some(2.5);
        app
    });
    h.run_steps(12);
    let pic = h.state().picture();
    let alarm = pic
        .alerts
        .iter()
        .find(|a| a.key.to_string().starts_with("cpa:"))
        .expect("the tanker's CPA/TCPA alarm");
    let key = alarm.key;
    let id: u32 = key.to_string()[4..].parse().unwrap();
    h.get_by_label_contains(&format!("CPA/TCPA target {id}"));
    // acknowledged at this equipment (category A): active-acknowledged
    h.get_by_label(&format!("Acknowledge {key}")).click();
    h.run_steps(1);
    assert_eq!(
        h.state().picture().alerts.iter().find(|a| a.key == key).unwrap().state,
        lookout::core::alerts::AlertState::ActiveAcknowledged
    );
    h.get_by_label(&format!("Cancel {id}")).click();
    h.run_steps(2);
    let pic = h.state().picture();
    assert!(pic.targets.targets.iter().all(|t| t.track.id != id), "cancelled target still shown");
    h.run_steps(2);
    assert!(
        h.state().picture().alerts.iter().all(|a| a.key != key),
        "a cancelled target's alarm goes back to normal"
    );
}

/// A ship whose autopilot holds 40° off the first leg leaves the corridor: the route monitor
/// panel says CHECK, the safe-width warning is listed, and "Restart detection" acknowledges it.
#[test]
fn route_monitor_panel_flags_a_ship_off_its_corridor_and_restarts() {
    let mut sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    sc.own_ship.steering_fault = Some(lookout::core::sim::SteeringFaultSpec {
        at_min: 0.5,
        course_offset_deg: 40.0,
    });
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).build_eframe(move |cc| {
        let mut drill = Drill::new(sc);
        drill.fast_forward(4.0 * 60.0);
        let mut app = LookoutApp::new(cc, drill);
        app.fixed_step_s = Some(1.0);
        app
    });
    h.run_steps(3);
    let pic = h.state().picture();
    let r = pic.monitor.as_ref().and_then(|m| m.last.as_ref()).expect("a monitor step");
    assert!(!r.in_safe_width, "{:?}", r.route);
    h.get_by_label("CHECK");
    h.get_by_label("CHECK ROUTE");
    // the way back, and the radar fix offered (here without a radar library, so disabled)
    h.get_by_label_contains("Back to the corridor:");
    h.get_by_label("(no radar library)");
    assert!(
        h.get_all_by_label_contains("Check route or GPS position").count() >= 2,
        "in the panel and in the alert list"
    );
    h.get_by_label("Restart detection").click();
    h.run_steps(1);
    let a = h
        .state()
        .picture()
        .alerts
        .into_iter()
        .find(|a| a.key == "route:safe_width")
        .expect("still outside: the warning stays");
    assert_eq!(a.state, lookout::core::alerts::AlertState::ActiveAcknowledged);
    // messages in Korean, with the bundled Hangul font
    h.get_by_label("Messages: English").click();
    h.run_steps(2);
    h.get_by_label("Messages: 한국어");
    assert!(h.get_all_by_label_contains("경로 또는 GPS 위치 확인이 필요합니다").count() >= 1);
}

/// The replay transport on the real HALO capture: paused at the start, "Step scan" brings in a
/// revolution of real spokes with the radar's heading and the GLL position, and the slider's
/// seek goes back.
#[test]
fn replay_transport_steps_the_real_capture() {
    let dir = tempfile::tempdir().unwrap();
    let replay = crate::util::halo_replay(dir.path());
    let mut h = Harness::builder().with_size(egui::vec2(1100.0, 720.0)).wgpu().build_eframe(move |cc| {
        let mut app = LookoutApp::with_replay(cc, replay);
        app.paused = true;
        app
    });
    h.run_steps(2);
    h.get_by_label("REPLAY");
    assert_eq!(h.state().picture().input.spokes, 0);
    h.get_by_label("Step scan").click();
    h.run_steps(2);
    h.get_by_label("Step scan").click();
    h.run_steps(2);
    let pic = h.state().picture();
    assert!(pic.input.spokes > 2048, "{:?}", pic.input);
    assert_eq!(pic.own_ship.heading_deg.map(|h| h.round()), Some(296.0));
    let p = pic.own_ship.position.expect("the GLL position");
    h.get_by_label_contains(&fmt_lat(p.lat_deg));
    assert!(h.state().paused, "stepping pauses");
    let t = h.state().mode.replay().unwrap().time();
    h.state_mut().mode.replay_mut().unwrap().seek(t.plus_seconds(-1.0)).unwrap();
    assert!(h.state().picture().input.spokes < pic.input.spokes);
}

/// A radar with no heading on a boat swinging at its mooring (the HALO20 capture, twelve scans
/// in): the bars say there is no heading, and the status bar how far the boat has swung since
/// the picture began, read from its echoes (what its tracks are steadied by). Own ship's motion
/// is unknown: true vectors are not offered, and the list says its bearings are relative to the
/// bow and its courses and speeds relative to own ship. A parallel index line (a true bearing)
/// is not laid.
#[test]
fn a_radar_without_heading_shows_the_swing_read_from_its_picture() {
    let (_dir, mut replay) = crate::radar_tracks::replay_of("navico_halo20_range_changes.pcap.gz");
    for _ in 0..12 {
        assert!(replay.step_scan().unwrap());
    }
    let swing = replay.picture().radar.swing_deg.expect("the swing is read by the twelfth scan");
    assert!(swing.abs() >= 0.05, "{swing}");
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).wgpu().build_eframe(move |cc| {
        let mut app = LookoutApp::with_replay(cc, replay);
        app.paused = true;
        app.view_settings.parallel_index = vec![lookout::core::radar_tools::ParallelIndex {
            on: true,
            bearing_deg: 200.0,
            offset_nm: 0.35,
        }];
        app
    });
    h.run_steps(2);
    assert!(h.query_all_by_label_contains("— no heading").count() >= 1);
    // an index line is laid at a true bearing: with no heading it is not drawn, and says why
    h.get_by_label("  PI1 ---.-° +0.35 NM (no heading)");
    h.get_by_label(&format!("SWING {swing:+.1}°"));
    h.get_by_label("HDG ---.-°");
    assert!(h.get_by_label("True").accesskit_node().is_disabled(), "no true vectors without a heading");
    assert_eq!(h.get_by_label("Relative").accesskit_node().toggled(), Some(egui::accesskit::Toggled::True));
    for header in ["R BRG", "R CRS", "R SPD kn"] {
        h.get_by_label(header);
    }
}

/// Live: NMEA arriving over UDP is shown as it comes (position, heading, GNSS source).
#[test]
fn live_nmea_over_udp_reaches_the_display() {
    use lookout::live::{Live, LiveConfig, NmeaOutput, Source, live_session};
    let port = std::net::UdpSocket::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
    let cfg = LiveConfig {
        sources: vec![Source::Udp { bind: port }],
        outputs: vec![],
        discovery_interface: None,
        preferred_talkers: vec![],
    };
    let mut session = live_session(Live::start(&cfg).unwrap().for_display());
    session.add_sink(Box::new(NmeaOutput::open(&[]).unwrap()));
    let mut h = Harness::builder()
        .with_size(egui::vec2(1100.0, 720.0))
        .wgpu()
        .build_eframe(move |cc| LookoutApp::with_live(cc, session));
    let tx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let line = |b: &str| format!("${b}*{:02X}\r\n", lookout::core::nmea::checksum(b));
    for _ in 0..20 {
        let t = chrono::Utc::now().format("%H%M%S.00").to_string();
        tx.send_to(line(&format!("GPRMC,{t},A,5310.740,N,00516.061,E,6.0,308.0,111224,,,A")).as_bytes(), port)
            .unwrap();
        tx.send_to(line("HEHDT,296.0,T").as_bytes(), port).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.run_steps(1);
    }
    h.run_steps(2);
    let pic = h.state().picture();
    assert!(pic.input.nmea_lines >= 30, "{:?}", pic.input);
    h.get_by_label_contains(&fmt_lat(53.0 + 10.740 / 60.0));
    h.get_by_label_contains("HDG 296.0°");
    h.get_by_label_contains("POS GNSS");
}

/// The instructor's window (embedded here, where the test backend has one window): jamming
/// injected from it reaches the trainee's display as the GNSS alarm and dead reckoning.
#[test]
fn instructor_injects_jamming_and_the_trainee_sees_the_alarm() {
    let mut h = harness(0.5);
    h.state_mut().set_instructor(true);
    h.run_steps(8);
    assert_eq!(h.state().picture().own_ship.source, lookout::core::engine::PositionSource::Gnss);
    h.get_by_label("Jam GNSS (10 min)").click();
    h.run_steps(16);
    let pic = h.state().picture();
    assert_eq!(pic.own_ship.source, lookout::core::engine::PositionSource::DeadReckoning);
    assert!(pic.alerts.iter().any(|a| a.key.is_gnss()), "{:?}", pic.alerts);
    h.get_by_label_contains("jamming from T+");
    h.get_by_label("End all faults").click();
    h.run_steps(16);
    assert_eq!(
        h.state().picture().own_ship.source,
        lookout::core::engine::PositionSource::Gnss,
        "GNSS trusted again once it agrees with DR"
    );
}

/// The instructor's sensor faults reach the trainee's instruments: the log reading 10 % low shows
/// as a 10 % lower speed through the water; the window says what the trainer set and the sea now.
#[test]
fn instructor_sets_the_log_reading_low_and_the_trainee_sees_it() {
    let mut h = harness(0.5);
    h.state_mut().set_instructor(true);
    h.run_steps(8);
    h.get_by_label_contains("Stream at own ship");
    // what the trainee's display shows against what a sound log would read now
    let shown_against_sound = |h: &Harness<'static, LookoutApp>| {
        let shown = h.state().picture().own_ship.water_speed_kn.expect("log speed shown");
        let sim = h.state().drill().expect("a drill").sim();
        let sound = shown / sim.speed_log().fault_factor;
        (shown, sound, sim.speed_log().fault_factor)
    };
    assert_eq!(shown_against_sound(&h).2, 1.0);
    h.get_by_label("Speed log reads 10 % low (20 min)").click();
    h.run_steps(16);
    h.get_by_label_contains("log low from T+");
    let (shown, _, factor) = shown_against_sound(&h);
    assert!((factor - 0.9).abs() < 1e-9, "the fault acts on the simulated log: factor {factor}");
    let truth_kn = h.state().drill().unwrap().sim().truth().own.speed_ms / lookout::core::geo::KN_MS;
    assert!((shown / truth_kn - 0.9).abs() < 0.05, "shown {shown:.2} kn for a true {truth_kn:.2} kn");
}

/// "Open…" on a capture imports it beside itself on a thread, shows its progress, and replays
/// it; a file that is no recording gets a window naming it, and the drill goes on.
#[test]
fn open_imports_a_capture_and_replays_it_or_says_why_not() {
    let dir = tempfile::tempdir().unwrap();
    let capture = dir.path().join("halo_and_0183.pcap.gz");
    std::fs::copy(crate::util::root().join("tests/data/radar/halo_and_0183.pcap.gz"), &capture).unwrap();
    let not_a_recording = dir.path().join("notes.txt");
    std::fs::write(&not_a_recording, "shopping list\n").unwrap();
    let mut h = harness(0.1);
    h.run_steps(2);
    let ctx = h.ctx.clone();
    h.state_mut().open_recording(&not_a_recording, &ctx);
    h.run_steps(2);
    let err = h.state().open_error().expect("an error for a text file that is no log").to_owned();
    assert!(err.contains("notes.txt"), "{err}");
    h.get_by_label("Cannot open the recording");
    h.get_by_label("OK").click();
    h.run_steps(2);
    assert!(h.state().open_error().is_none());
    assert!(h.state().mode.drill().is_some(), "the drill goes on");

    h.state_mut().open_recording(&capture, &ctx);
    h.run_steps(1);
    let mut waited = 0;
    while h.state().importing().is_some() {
        assert!(waited < 600, "the import of a 2 MB capture ends");
        std::thread::sleep(std::time::Duration::from_millis(100));
        h.run_steps(1);
        waited += 1;
    }
    h.run_steps(2);
    assert!(h.state().open_error().is_none(), "{:?}", h.state().open_error());
    assert!(h.state().mode.replay().is_some(), "replaying the imported capture");
    h.get_by_label("REPLAY");
    assert!(
        dir.path()
            .read_dir()
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().ends_with(".db")),
        "the voyage is kept beside the capture"
    );
}

/// Live: a Garmin radar on the network announces itself (its real CDM heartbeat, multicast on
/// the loopback interface); the Sources list shows it with "Show", a click starts reading its
/// spoke group, and its real spokes reach the picture. `lookout radars` finds it too.
#[test]
fn a_radar_found_on_the_network_is_shown_with_one_click() {
    use lookout::core::radar::receive::{GARMIN_HEARTBEAT_GROUP, GARMIN_SPOKE_GROUP};
    use lookout::live::{Live, LiveConfig, live_session};
    let mut garmin = Vec::new();
    lookout::core::capture::read_udp(&crate::util::root().join("tests/data/radar/garmin_xhd_tx_on_off.pcap.gz"), |d| garmin.push(d)).unwrap();
    let heartbeat = garmin
        .iter()
        .find(|d| d.destination.port() == GARMIN_HEARTBEAT_GROUP.port())
        .unwrap()
        .payload
        .clone();
    let spokes: Vec<Vec<u8>> = garmin
        .iter()
        .filter(|d| d.destination == std::net::SocketAddr::V4(GARMIN_SPOKE_GROUP))
        .map(|d| d.payload.clone())
        .collect();
    // bound to the loopback address, its multicast goes out on the loopback interface
    let tx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    tx.set_multicast_loop_v4(true).unwrap();

    let cfg = LiveConfig {
        sources: vec![],
        outputs: vec![],
        discovery_interface: Some(std::net::Ipv4Addr::LOCALHOST),
        preferred_talkers: vec![],
    };
    let mut live = Live::start(&cfg).unwrap().for_display();
    live.start_discovery(std::net::Ipv4Addr::LOCALHOST);
    assert!(live.discovery_notes.is_empty(), "{:?}", live.discovery_notes);
    let session = live_session(live);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1100.0, 720.0))
        .wgpu()
        .build_eframe(move |cc| LookoutApp::with_live(cc, session));
    h.run_steps(1);
    for _ in 0..50 {
        tx.send_to(&heartbeat, GARMIN_HEARTBEAT_GROUP).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        h.run_steps(1);
        if h.query_by_label_contains("Garmin xHD — spokes on 239.254.2.0:50102").is_some() {
            break;
        }
    }
    h.get_by_label_contains("Garmin xHD — spokes on 239.254.2.0:50102");
    h.get_by_label("Show").click();
    h.run_steps(2);
    h.get_by_label("Garmin spokes 239.254.2.0:50102");
    inspector_and_pause_on_a_live_radar(&mut h, &tx, &spokes);
    drop(h);

    // the same radar from the command line, with its config
    let child = crate::util::lookout_command(&["radars", "--interface", "127.0.0.1", "--seconds", "3"])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    for _ in 0..10 {
        std::thread::sleep(std::time::Duration::from_millis(200));
        tx.send_to(&heartbeat, GARMIN_HEARTBEAT_GROUP).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Garmin xHD: spokes on 239.254.2.0:50102") && text.contains("brand = \"garmin\""),
        "{text}"
    );
}

/// The developer's inspector on the live radar: the scans' reasons as they come; paused, the
/// display holds while the live session goes on taking what arrives.
fn inspector_and_pause_on_a_live_radar(h: &mut Harness<'_, LookoutApp>, tx: &std::net::UdpSocket, spokes: &[Vec<u8>]) {
    use lookout::core::radar::receive::GARMIN_SPOKE_GROUP;
    h.get_by_label("Inspector").click();
    h.run_steps(4);
    for s in spokes {
        tx.send_to(s, GARMIN_SPOKE_GROUP).unwrap();
        std::thread::sleep(std::time::Duration::from_micros(700));
    }
    h.run_steps(3);
    let pic = h.state().picture();
    assert!(pic.input.spokes >= 1440, "a whole revolution of its 1440 spokes: {:?}", pic.input);
    let ins = pic.inspection.as_ref().expect("inspecting");
    assert!(ins.scan >= 1 && ins.spoke.is_some(), "scan {}", ins.scan);
    h.get_by_label("Plot extractor").click();
    h.run_steps(2);
    h.get_by_label_contains("Threshold along the spoke at");
    // paused, the display holds while the live session goes on taking what arrives
    h.get_by_label("Pause").click();
    h.run_steps(2);
    let held = h.state().picture().input.spokes;
    for s in &spokes[..200] {
        tx.send_to(s, GARMIN_SPOKE_GROUP).unwrap();
        std::thread::sleep(std::time::Duration::from_micros(700));
    }
    h.run_steps(3);
    assert_eq!(h.state().picture().input.spokes, held, "the display is held");
    assert!(h.state().mode.session().picture().input.spokes > held, "the session went on");
    h.get_by_label_contains("Threshold along the spoke at");
    h.get_by_label("Play").click();
    h.run_steps(2);
    assert!(h.state().picture().input.spokes > held);
}

/// The developer's inspector in the real app on the recording where the ferry fades: opened
/// from the top bar, the track page shows the track's gate, its chosen plot and why, and its
/// history; the plot extractor's page the scan's plots and the echoes without one by reason;
/// and the track chosen while it lived is still shown, lost after 4 misses, once it is gone.
#[test]
fn the_inspector_shows_why_a_track_was_kept_and_why_it_was_lost() {
    let dir = tempfile::tempdir().unwrap();
    let db = crate::inspect::faded_recording(dir.path());
    let replay = lookout::core::replay::Replay::open(&db, None).unwrap();
    let first = replay.span().0;
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).build_eframe(move |cc| {
        let mut app = LookoutApp::with_replay(cc, replay);
        app.paused = true;
        app
    });
    h.run_steps(2);
    // opened at 110 s, it re-runs the scans before: the track's confirmation is in its history
    h.state_mut().mode.replay_mut().unwrap().seek(first.plus_seconds(110.0)).unwrap();
    h.get_by_label("Inspector").click();
    // a new window takes a few frames to size itself
    h.run_steps(4);
    assert!(h.state().inspector.open && h.state().picture().inspection.is_some());
    assert_eq!(h.state().mode.replay().unwrap().time(), first.plus_seconds(110.0));
    h.get_by_label("Track 1 — firm");
    h.get_by_label("chosen");
    h.get_by_label_contains("confirmed by score");
    h.get_by_label_contains("Innovations of the last");
    h.get_by_label("along the line of sight");
    h.get_by_label("1 firm").click();
    h.run_steps(2);
    assert_eq!(h.state().picture().inspection.unwrap().selected, Some(1));
    h.get_by_label("Plot extractor").click();
    h.run_steps(2);
    let through_track = h.state().picture().inspection.unwrap().spoke.unwrap().bearing_deg;
    h.get_by_label(&format!("Threshold along the spoke at {through_track:.1}°"));
    // another spoke: at a bearing, from this scan
    h.get_by_label("at a bearing").click();
    h.run_steps(2);
    h.state_mut().mode.replay_mut().unwrap().step_scan().unwrap();
    h.run_steps(2);
    let at_bearing = h.state().picture().inspection.unwrap().spoke.unwrap().bearing_deg;
    assert!(!(0.5..359.5).contains(&at_bearing), "traced at {at_bearing}°, asked for 0°");
    h.get_by_label(&format!("Threshold along the spoke at {at_bearing:.1}°"));
    h.get_by_label("through the track").click();
    h.run_steps(2);
    h.get_by_label("1 plots");
    h.get_by_label("track 1");
    h.get_by_label_contains("smaller than a ship");
    h.get_by_label("Tracks").click();
    // on past the fade: the track is gone, its history stays
    h.state_mut().mode.replay_mut().unwrap().seek(first.plus_seconds(150.0)).unwrap();
    h.run_steps(2);
    h.get_by_label("Track 1 — deleted");
    h.get_by_label("lost after 4 misses");
    h.get_by_label("no plot in the gate: miss 4 of 4");
    // the moment saved as a test, where the test says (the app's default: tests/regressions/)
    h.state_mut().inspector.moments_root = Some(dir.path().join("regressions"));
    h.get_by_label("Save this moment as a test").click();
    h.run_steps(2);
    let saved = dir.path().join("regressions/incheon_deokjeokdo_drill_150s");
    h.get_by_label_contains("add moment!(incheon_deokjeokdo_drill_150s)");
    assert!(saved.join("voyage.db").exists() && saved.join("picture.json").exists() && saved.join("moment.toml").exists());
    // closed, the engine stops keeping the reasons
    h.get_by_label("Inspector").click();
    h.run_steps(2);
    assert!(h.state().picture().inspection.is_none());
    // the recording's alert changes are marks on the transport's slider: a click goes there
    let lost = h
        .state()
        .mode
        .replay()
        .unwrap()
        .timeline()
        .iter()
        .find(|m| m.text.contains("Lost target 1"))
        .cloned()
        .unwrap();
    assert_eq!(lost.kind, lookout::core::voyage::MarkKind::Alert);
    h.get_by_label(&format!("{:.1} s · {}", lost.time.seconds_since(first), lost.text)).click();
    h.run_steps(2);
    assert_eq!(h.state().mode.replay().unwrap().time(), lookout::core::sensors::UtcTime(lost.time.0 + 1));
    // the alert the mark stands for is raised: the event it was recorded at was replayed
    assert!(format!("{:?}", h.state().picture().alerts).contains("Lost target 1"));
}

/// The inspector's radar-fix page after a fix on the jammed drill: the match's best placement
/// and runner-up, what was searched, and the score map as a heat map (kept as a PNG in the
/// target directory for the docs).
#[test]
fn the_inspector_shows_how_the_radar_fix_matched() {
    use lookout::core::sensors::Command;
    let dir = tempfile::tempdir().unwrap();
    let (db_path, _) = crate::fix::record_frames(dir.path(), "library", 6);
    let library = std::sync::Arc::new(lookout::core::voyage::VoyageDb::open_read_only(&db_path).unwrap().radar_library().unwrap());
    let mut d = crate::fix::jammed_drill(library);
    d.command(&Command::StartRadarFix);
    d.run(3.0);
    assert!(matches!(
        d.engine().picture().radar_fix,
        Some(lookout::core::engine::RadarFixPicture::Proposed(_))
    ));
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).wgpu().build_eframe(move |cc| {
        let mut app = LookoutApp::new(cc, d);
        app.paused = true;
        app
    });
    h.run_steps(2);
    h.get_by_label("Inspector").click();
    // a window is sized unseen in its first frame
    h.run_steps(4);
    h.get_by_label("Radar-fix match").click();
    h.run_steps(2);
    let fix = h.state().picture().inspection.unwrap().radar_fix.expect("the match the drill made");
    assert!(fix.best.jaccard > 0.2 && fix.evaluated > 100 && fix.score_map.is_some(), "{fix:?}");
    h.get_by_label_contains(&format!("J {:.3}", fix.best.jaccard));
    h.get_by_label_contains(&format!("{} in", fix.evaluated));
    h.get_by_label("headings tried");
    h.get_by_label("runner-up");
    let image = h.render().unwrap();
    image
        .save(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("inspector_radar_fix.png"))
        .unwrap();
}

/// A recording without a planned route (the real HALO capture) with a radar library from its
/// own frames: the radar fix is at hand without a route monitor, and the inspector's radar-fix
/// page shows its match.
#[test]
fn the_radar_fix_is_at_hand_without_a_route_and_the_inspector_shows_its_match_on_a_real_capture() {
    let dir = tempfile::tempdir().unwrap();
    let (capture, lib) = crate::inspect::halo_with_its_own_frames(dir.path());
    let db = lookout::core::replay::voyage_for(&capture, |_| {}).unwrap();
    let mut replay = lookout::core::replay::Replay::open(&db, None).unwrap();
    assert_eq!(replay.use_radar_frames_of(&lib).unwrap(), 1);
    let first = replay.span().0;
    replay.advance_to(first.plus_seconds(4.0)).unwrap();
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).build_eframe(move |cc| {
        let mut app = LookoutApp::with_replay(cc, replay);
        app.paused = true;
        app
    });
    h.run_steps(2);
    // the inspector first: opened in a replay it re-runs the scans before, and a command given
    // in the replay (not recorded) would not be given again
    h.get_by_label("Inspector").click();
    h.run_steps(4);
    h.get_by_label("Radar fix").click();
    h.run_steps(2);
    assert!(h.state().picture().radar_fix.is_some(), "the fix started");
    let end = h.state().mode.replay().unwrap().span().1;
    h.state_mut().mode.replay_mut().unwrap().advance_to(end.plus_seconds(1.0)).unwrap();
    h.run_steps(2);
    h.get_by_label_contains("Fix 1/");
    h.get_by_label_contains("Developer's inspector");
    // the inspector's page of the match
    h.get_by_label("Radar-fix match").click();
    h.run_steps(2);
    h.get_by_label_contains("placements scored");
    assert!(h.state().picture().inspection.unwrap().radar_fix.unwrap().score_map.is_some());
}

/// With the pick report on, clicks the named lateral buoy nearest own ship; its name.
fn click_the_nearest_named_buoy(h: &mut Harness<'static, LookoutApp>) -> String {
    let (name, at) = {
        let sc = h.state().picture();
        let own = sc.own_ship.position.unwrap();
        let cell = Scenario::load(&crate::util::root().join("assets/scenarios/chesapeake_jamming.toml"))
            .unwrap()
            .enc
            .unwrap();
        let near = |f: &&lookout::core::enc::Feature| match f.geometry {
            lookout::core::enc::Geometry::Point(p) => lookout::core::geo::haversine_m(p, own),
            _ => f64::MAX,
        };
        let buoy = cell
            .of_class("BOYLAT")
            .filter(|f| f.attribute("OBJNAM").is_some())
            .min_by(|a, b| near(a).total_cmp(&near(b)))
            .unwrap()
            .clone();
        let lookout::core::enc::Geometry::Point(p) = buoy.geometry else {
            unreachable!()
        };
        (buoy.attribute("OBJNAM").unwrap().to_string(), p)
    };
    h.state_mut().tools.chart_pick = true;
    let pos = h.state().screen_of(at);
    assert!(h.state().chart_rect().contains(pos), "{pos:?}");
    h.input_mut().events.push(egui::Event::PointerMoved(pos));
    for pressed in [true, false] {
        h.input_mut().events.push(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Default::default(),
        });
        h.run_steps(1);
    }
    h.run_steps(2);
    name
}

/// The Chesapeake drill on its real ENC, off-screen at 1280 × 800 through wgpu, a second in,
/// the radar's picture off so the chart shows.
fn chesapeake_without_radar() -> Harness<'static, LookoutApp> {
    let sc = Scenario::load(&crate::util::root().join("assets/scenarios/chesapeake_jamming.toml")).unwrap();
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).wgpu().build_eframe(move |cc| {
        let mut app = LookoutApp::new(cc, Drill::new(sc));
        app.fixed_step_s = Some(0.25);
        app
    });
    h.run_steps(4);
    h.state_mut().show_radar = false;
    h
}

/// The Chesapeake drill with its ENC cut short at 95 % (a download that stopped): the route
/// monitor's route check does not call the route clear, and says why (seen in the real window
/// first, `gui --screenshot`).
#[test]
fn the_route_check_on_a_chart_cut_short_is_not_clear() {
    let dir = tempfile::tempdir().unwrap();
    let assets = crate::util::root().join("assets");
    for sub in ["scenarios", "routes", "charts/US4MD81M"] {
        std::fs::create_dir_all(dir.path().join(sub)).unwrap();
    }
    let scenario = dir.path().join("scenarios/chesapeake_jamming.toml");
    std::fs::copy(assets.join("scenarios/chesapeake_jamming.toml"), &scenario).unwrap();
    std::fs::copy(
        assets.join("routes/chesapeake_southbound.rtz"),
        dir.path().join("routes/chesapeake_southbound.rtz"),
    )
    .unwrap();
    let cell = std::fs::read(assets.join("charts/US4MD81M/US4MD81M.000")).unwrap();
    std::fs::write(dir.path().join("charts/US4MD81M/US4MD81M.000"), &cell[..cell.len() * 95 / 100]).unwrap();
    let sc = Scenario::load(&scenario).unwrap();
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).wgpu().build_eframe(move |cc| {
        let mut app = LookoutApp::new(cc, Drill::new(sc));
        app.fixed_step_s = Some(0.25);
        app
    });
    h.run_steps(4);
    h.get_by_label_contains("Route check at 9.0 m: nothing met where checked, but not all of it was");
    h.get_by_label_contains("the chart was not read whole (1 problem, the first: ");
    assert!(h.query_by_label_contains("no leg or corridor meets").is_none());
}

/// How many pixels of the chart are within 3 of `rgb` in every channel.
fn chart_pixels_of(img: &image::RgbaImage, chart: egui::Rect, ppp: f32, rgb: [u8; 3]) -> usize {
    chart_pixels_near(img, chart, ppp, rgb, 3)
}

/// How many pixels of the chart are within `within` of `rgb` in every channel.
fn chart_pixels_near(img: &image::RgbaImage, chart: egui::Rect, ppp: f32, rgb: [u8; 3], within: i32) -> usize {
    img.enumerate_pixels()
        .filter(|(x, y, _)| chart.shrink(2.0).contains(egui::pos2(*x as f32 / ppp, *y as f32 / ppp)))
        .filter(|(_, _, p)| (0..3).all(|k| (p[k] as i32 - rgb[k] as i32).abs() <= within))
        .count()
}

/// The Chesapeake drill on the real ENC, off-screen: by day the chart's depth shades and land
/// are drawn in S-52's colours; the chart settings show the engine's 9 m safety contour; two
/// shades take the medium-deep shade away; at night deep water is black.
#[test]
fn the_chesapeake_drill_draws_its_enc_with_the_mariners_settings() {
    let mut h = chesapeake_without_radar();
    h.run_steps(2);
    let img = h.render().expect("render");
    let ppp = img.width() as f32 / 1280.0;
    let chart = h.state().chart_rect();
    let count = |img: &image::RgbaImage, rgb| chart_pixels_of(img, chart, ppp, rgb);
    let (deep, medium_deep, land) = (count(&img, [212, 234, 238]), count(&img, [186, 213, 225]), count(&img, [201, 185, 122]));
    assert!(
        deep > 20_000 && medium_deep > 2_000 && land > 20_000,
        "deep {deep}, medium deep {medium_deep}, land {land}"
    );
    h.get_by_label("Chart").click();
    h.run_steps(2);
    h.get_by_label("(anti-grounding)");
    h.get_by_label_contains("Route check at 9.0 m: no leg or corridor meets");
    h.get_by_label("Two shades").click();
    h.run_steps(2);
    let two = h.render().unwrap();
    // (a few edge pixels blend to about that colour)
    let left = count(&two, [186, 213, 225]);
    assert!(left * 50 < medium_deep, "{left} medium-deep pixels with two shades, {medium_deep} with four");
    assert!(count(&two, [212, 234, 238]) > deep, "deeper than the contour is all one shade");
    h.state_mut().view_settings.palette = lookout::core::radar_tools::view_file::PaletteName::Night;
    h.run_steps(2);
    let night = h.render().unwrap();
    assert!(count(&night, [0, 0, 0]) > 20_000 && count(&night, [212, 234, 238]) == 0);
    // the pick report: a click on the nearest lateral buoy lists it by name
    let name = click_the_nearest_named_buoy(&mut h);
    h.get_by_label_contains(&format!("Lateral buoy (BOYLAT) \"{name}\""));
    // a deeper ship: the route meets the 10.9 m line (the channel's edges), and the panel says so
    h.state_mut()
        .mode
        .session_mut()
        .command(&lookout::core::sensors::Command::SetSafetyContour { safety_contour_m: 12.0 });
    h.run_steps(4);
    h.get_by_label_contains("Route check at 12.0 m:");
    h.get_by_label_contains("hazards on the route");
}

/// A harbour cell at 1:20 000 made here: its coverage (M_COVR), one drying depth area and a
/// traffic lane, each the square of `half_m` each side of `centre`.
fn harbour_cell(centre: lookout::core::geo::LatLon, half_m: f64) -> lookout::core::enc::Cell {
    use lookout::core::enc::{Cell, Feature, Geometry, Ring};
    use lookout::core::geo::{EastNorth, LocalPlane};
    let plane = LocalPlane::new(centre);
    let square: Vec<_> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .map(|(e, n)| plane.to_latlon(EastNorth::new(e * half_m, n * half_m)))
        .collect();
    let area = |id: u32, acronym: &str, attributes: &[(&str, &str)]| Feature {
        id,
        class: lookout::core::enc::catalogue::class_code(acronym).unwrap(),
        acronym: acronym.into(),
        attributes: attributes.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        geometry: Geometry::Area(vec![Ring {
            exterior: true,
            points: square.clone(),
        }]),
    };
    let mut cell = Cell::default();
    cell.info.name = "US5HARBR.000".into();
    cell.info.compilation_scale = 20_000;
    cell.features = vec![
        area(1, "M_COVR", &[("CATCOV", "1")]),
        area(2, "DEPARE", &[("DRVAL1", "-1.0"), ("DRVAL2", "0")]),
        // a traffic lane, north-east bound: its arrow in the middle
        area(3, "TSSLPT", &[("ORIENT", "45")]),
    ];
    cell
}

/// A larger-scale cell opened on the Chesapeake drill speaks for the water it covers: its
/// depth area is drawn there over the drill's own cell, and the pick report there lists its
/// objects and none of the smaller scale's.
#[test]
fn an_opened_larger_scale_cell_is_drawn_over_the_drills_cell_where_it_covers() {
    let mut h = chesapeake_without_radar();
    h.run_steps(2);
    let own = h.state().picture().own_ship.position.unwrap();
    let centre = lookout::core::geo::LocalPlane::new(own).to_latlon(lookout::core::geo::EastNorth::new(1500.0, 0.0));
    let ppp_of = |img: &image::RgbaImage| img.width() as f32 / 1280.0;
    let before = h.render().unwrap();
    let chart = h.state().chart_rect();
    let drying = [131, 178, 149];
    let n0 = chart_pixels_of(&before, chart, ppp_of(&before), drying);
    let harbour = std::sync::Arc::new(harbour_cell(centre, 500.0));
    h.state_mut()
        .open_enc(std::sync::Arc::new(lookout::core::enc::cell_set::CellSet::new(vec![harbour])));
    h.run_steps(2);
    let after = h.render().unwrap();
    let ppp = ppp_of(&after);
    let n1 = chart_pixels_of(&after, chart, ppp, drying);
    after.save(std::env::temp_dir().join("lookout_harbour_cell.png")).unwrap();
    let side_px = 1000.0 / app_metres_per_point(h.state()) * ppp as f64;
    assert!(
        (n1 - n0) as f64 > 0.6 * side_px * side_px,
        "{n0} → {n1} drying pixels, the square is {side_px:.0} px a side"
    );
    let plane = lookout::core::geo::LocalPlane::new(centre);
    let inside_square = h.state().screen_of(plane.to_latlon(lookout::core::geo::EastNorth::new(-300.0, -300.0)));
    let px = after.get_pixel((inside_square.x * ppp) as u32, (inside_square.y * ppp) as u32);
    assert!((0..3).all(|k| (px[k] as i32 - drying[k] as i32).abs() <= 3), "{px:?} in the square");
    // the traffic lane's arrow in its middle, in the traffic colour
    let at = h.state().screen_of(centre);
    let arrow = egui::Rect::from_center_size(at, egui::vec2(30.0, 30.0));
    let magenta = chart_pixels_of(&after, arrow, ppp, [197, 69, 195]);
    let there_before = chart_pixels_of(&before, arrow, ppp, [197, 69, 195]);
    assert!(
        magenta > 10 && there_before * 4 < magenta,
        "{there_before} → {magenta} pixels of the lane's arrow"
    );
    // the pick report there: the harbour cell's depth area and coverage, nothing of the other
    h.state_mut().tools.chart_pick = true;
    h.input_mut().events.push(egui::Event::PointerMoved(at));
    for pressed in [true, false] {
        h.input_mut().events.push(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Default::default(),
        });
        h.run_steps(1);
    }
    h.run_steps(2);
    let picked = h.state().tools.picked.clone().unwrap().1;
    assert_eq!(picked, vec![(0, 0), (0, 1), (0, 2)], "the harbour cell is the set's first");
}

/// The ENC's areas and lines kept on the GPU and moved there by the view draw the same chart as
/// the same geometry moved on the CPU each frame — north up, then head up at a larger scale —
/// but for pixels on edges.
#[test]
fn the_enc_on_the_gpu_draws_what_the_cpu_path_draws() {
    let mut h = chesapeake_without_radar();
    h.state_mut().paused = true;
    for (k, orientation) in [(0, None), (1, Some(lookout::core::radar_tools::Orientation::HeadUp))] {
        if let Some(o) = orientation {
            h.state_mut().view_settings.orientation = o;
            h.get_by_label("+").click();
        }
        h.run_steps(2);
        let gpu = h.render().unwrap();
        assert_eq!(h.state().enc_areas_on_gpu(), Some(true));
        h.state_mut().set_enc_on_cpu(true);
        h.run_steps(2);
        let cpu = h.render().unwrap();
        assert_eq!(h.state().enc_areas_on_gpu(), Some(false));
        h.state_mut().set_enc_on_cpu(false);
        let chart = h.state().chart_rect();
        let ppp = gpu.width() as f32 / 1280.0;
        let inside: Vec<(u32, u32)> = gpu
            .enumerate_pixels()
            .filter(|(x, y, _)| chart.shrink(2.0).contains(egui::pos2(*x as f32 / ppp, *y as f32 / ppp)))
            .map(|(x, y, _)| (x, y))
            .collect();
        let apart = |t: i32| {
            inside
                .iter()
                .filter(|(x, y)| {
                    let (g, c) = (gpu.get_pixel(*x, *y), cpu.get_pixel(*x, *y));
                    (0..3).any(|i| (g[i] as i32 - c[i] as i32).abs() > t)
                })
                .count()
        };
        // the areas alike but for pixels on edges between them (f32 on the GPU, f64 here); the
        // lines anti-aliased by the shader's own edge ramp, not egui's feathering: alike but for
        // a few edge pixels
        let (near, far) = (apart(0), apart(96));
        assert!(near * 20 < inside.len(), "view {k}: {near} of {} chart pixels differ", inside.len());
        assert!(
            far * 200 < inside.len(),
            "view {k}: {far} of {} chart pixels differ by more than 96",
            inside.len()
        );
        // the safety contour and the coastline are drawn on the GPU as wide as on the CPU: as
        // many pixels of about their colour (their anti-aliased edges too), within 15 %
        let lines = chart_pixels_near(&gpu, chart, ppp, [82, 90, 92], 60);
        let lines_cpu = chart_pixels_near(&cpu, chart, ppp, [82, 90, 92], 60);
        eprintln!("view {k}: {lines} line pixels on the GPU, {lines_cpu} on the CPU");
        assert!(lines > 1_000, "view {k}: {lines} pixels of the safety contour and coastline");
        assert!(
            (lines as f64 / lines_cpu as f64 - 1.0).abs() < 0.15,
            "view {k}: {lines} on the GPU, {lines_cpu} on the CPU"
        );
        // and the chart is there: a good part of the pixels are land or water shades
        let land = chart_pixels_of(&gpu, chart, ppp, [201, 185, 122]);
        assert!(land > 10_000, "view {k}: {land} land pixels");
    }
}

/// The trainer fails the gyro at 2 min for 1 min. The picture goes head up five seconds later
/// and back onto the chart when the gyro returns; each ship's trail goes with its track, whole
/// and unbroken (no jump between two scans), and a VRM carried 500 m east of own ship is
/// turned into the bow-up frame (still 500 m off, on the same side) and back.
#[test]
fn trails_and_carried_markers_go_head_up_and_back_with_the_tracks_when_the_gyro_fails() {
    use lookout::core::picture::RadarFrame;
    use lookout::core::radar_tools::{Origin, Vrm};
    use lookout::core::sim::{SensorFault, SensorFaultKind};
    let mut sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    sc.sensor_faults.push(SensorFault::new(SensorFaultKind::GyroFailed, 4.0, 1.0));
    let mut h = Harness::builder().with_size(egui::vec2(1280.0, 800.0)).build_eframe(move |cc| {
        let mut drill = Drill::new(sc);
        drill.fast_forward(200.0);
        let mut app = LookoutApp::new(cc, drill);
        app.fixed_step_s = Some(1.0);
        let mut vrm = Vrm::new(0.5);
        vrm.origin = Origin::Carried { east_m: 500.0, north_m: 0.0 };
        app.view_settings.vrm.push(vrm);
        app
    });
    // (frame, heading, the firm ships' trails) after each second
    let mut seen = Vec::new();
    for _ in 0..110 {
        h.run_steps(1);
        let app = h.state();
        let pic = app.picture();
        let trails: Vec<(u32, Vec<lookout::core::geo::EastNorth>)> =
            pic.targets.targets.iter().map(|t| (t.track.id, app.target_trail(t.track.id, 600.0))).collect();
        seen.push((pic.radar.frame, pic.own_ship.heading_deg, trails, app.view_settings.vrm[0].origin));
    }
    let head_up = seen
        .iter()
        .position(|s| s.0 == RadarFrame::HeadUpRelative)
        .expect("head up once the gyro is failed");
    let back = head_up
        + seen[head_up..]
            .iter()
            .position(|s| s.0 == RadarFrame::Chart)
            .expect("on the chart when it returns");
    assert!(
        (25..40).contains(&head_up) && (80..95).contains(&back),
        "head up at {head_up} s, back at {back} s"
    );
    vrm_turned_with_the_frame(&seen, head_up, back);
    // ships tracked across each change: their trails go on through it, with no jump
    for change in [head_up, back] {
        let mut whole = 0;
        for (id, trail) in &seen[change + 5].2 {
            let before = seen[change - 3].2.iter().find(|(i, _)| i == id).map_or(0, |(_, t)| t.len());
            if before < 10 {
                continue;
            }
            whole += 1;
            assert!(
                trail.len() >= before + 3,
                "track {id}: {} points, {before} before the change at {change} s",
                trail.len()
            );
            // the scans either side of the change (a track on the land's edge jumps now and then
            // on its own)
            let steps: Vec<f64> = trail.windows(2).map(|w| (w[1] - w[0]).norm_m()).collect();
            let jump = steps[before - 2..(before + 3).min(steps.len())].iter().fold(0.0f64, |a, b| a.max(*b));
            assert!(jump < 100.0, "track {id}'s trail jumps {jump:.0} m at the change at {change} s: {steps:.0?}");
        }
        assert!(whole >= 2, "ships tracked across the change at {change} s: {whole}");
    }
}

type GyroSeen = Vec<(
    lookout::core::picture::RadarFrame,
    Option<f64>,
    Vec<(u32, Vec<lookout::core::geo::EastNorth>)>,
    lookout::core::radar_tools::Origin,
)>;

/// The VRM carried 500 m east: head up, at the relative bearing east was on the last heading;
/// back on the chart, east again (turned by what own ship turned while head up).
fn vrm_turned_with_the_frame(seen: &GyroSeen, head_up: usize, back: usize) {
    use lookout::core::radar_tools::Origin;
    let carried = |o: &Origin| match *o {
        Origin::Carried { east_m, north_m } => lookout::core::geo::EastNorth::new(east_m, north_m),
        _ => panic!("still carried: {o:?}"),
    };
    let heading = seen[head_up - 6].1.expect("the last heading");
    let bow_up = carried(&seen[head_up].3);
    let bearing = lookout::core::geo::wrap_360(bow_up.east_m.atan2(bow_up.north_m).to_degrees());
    assert!(
        (bow_up.norm_m() - 500.0).abs() < 1e-6 && lookout::core::geo::wrap_180(bearing - (90.0 - heading)).abs() < 0.5,
        "head up the VRM's origin is at {bearing:.1}° relative, {:.0} m (heading {heading:.1}°)",
        bow_up.norm_m()
    );
    let again = carried(&seen[back].3);
    let heading_back = seen[back].1.unwrap();
    let east_again = lookout::core::geo::wrap_360(again.east_m.atan2(again.north_m).to_degrees());
    assert!(
        (again.norm_m() - 500.0).abs() < 1e-6 && lookout::core::geo::wrap_180(east_again - 90.0 - (heading_back - heading)).abs() < 0.5,
        "back on the chart the VRM's origin is at {east_again:.1}° true"
    );
}
