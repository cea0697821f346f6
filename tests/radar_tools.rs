//! The radar operator's tools in the real app, off-screen (egui_kittest on wgpu): each driven
//! as the navigator drives it, and checked on what the display shows — the readouts' text, the
//! pixels of the markers against the geometry, the night palette's luminance.

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use lookout::core::drill::Drill;
use lookout::core::geo::{NM_M, wrap_180};
use lookout::core::radar_tools::view_file::{PaletteName, ViewSettings};
use lookout::core::radar_tools::{Ebl, Motion, Orientation, Vrm};
use lookout::core::sim::Scenario;
use lookout::ui::LookoutApp;

fn harness(minute: f64, step_s: f64, view: ViewSettings) -> Harness<'static, LookoutApp> {
    let sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_pixels_per_point(1.0)
        .wgpu()
        .build_eframe(move |cc| {
            let mut drill = Drill::new(sc);
            drill.fast_forward(minute * 60.0);
            let mut app = LookoutApp::new(cc, drill);
            app.fixed_step_s = Some(step_s);
            app.set_view(view);
            // the echoes are orange too: the marker pixels are looked for without them
            app.show_radar = false;
            app
        })
}

fn near(a: &image::Rgba<u8>, c: egui::Color32) -> bool {
    (0..3).map(|k| (a[k] as i32 - c[k] as i32).abs()).sum::<i32>() < 45
}

/// The screen bearing (clockwise from up) and distance of every pixel of colour `c` in an annulus
/// around `centre`.
fn pixels_of(img: &image::RgbaImage, centre: egui::Pos2, c: egui::Color32, r: (f32, f32)) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for (x, y, p) in img.enumerate_pixels() {
        let (dx, dy) = (x as f32 + 0.5 - centre.x, y as f32 + 0.5 - centre.y);
        let d = dx.hypot(dy);
        if d >= r.0 && d <= r.1 && near(p, c) {
            out.push(((dx as f64).atan2(-dy as f64).to_degrees().rem_euclid(360.0), d as f64));
        }
    }
    out
}

/// A press and a release of the primary button at `pos`, a frame apart.
fn click_at(h: &mut Harness<'static, LookoutApp>, pos: egui::Pos2) {
    h.drag_at(pos);
    h.run_steps(1);
    h.event(egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(2);
}

fn tool_colour() -> egui::Color32 {
    lookout::ui::palette::Palette::for_view(PaletteName::Day, 1.0).tool
}

/// The EBL's line lies at its bearing within 1° and the VRM's ring at its range within 1 % or
/// 30 m (IEC 62388), read from the rendered pixels, in north up and in head up.
fn check_markers(h: &mut Harness<'static, LookoutApp>, screen_bearing: f64, vrm_nm: f64) {
    let img = h.render().unwrap();
    let app = h.state();
    let antenna = app.own_ship_on_screen().unwrap();
    let mpp = app.metres_per_point();
    let vrm_px = (vrm_nm * NM_M / mpp) as f32;
    let px = pixels_of(&img, antenna, tool_colour(), (40.0, vrm_px - 8.0));
    let on_line: Vec<f64> = px.iter().map(|p| p.0).filter(|b| wrap_180(b - screen_bearing).abs() < 10.0).collect();
    assert!(on_line.len() > 25, "EBL pixels near {screen_bearing:.1}°: {}", on_line.len());
    let mean = screen_bearing + on_line.iter().map(|b| wrap_180(b - screen_bearing)).sum::<f64>() / on_line.len() as f64;
    assert!(
        wrap_180(mean - screen_bearing).abs() < 1.0,
        "EBL drawn at {mean:.2}°, set to {screen_bearing:.1}°"
    );
    let ring = pixels_of(&img, antenna, tool_colour(), (vrm_px - 6.0, vrm_px + 6.0));
    let bearings: std::collections::BTreeSet<i32> = ring.iter().map(|p| (p.0 / 10.0) as i32).collect();
    assert!(bearings.len() >= 30, "VRM ring found in {} of 36 sectors", bearings.len());
    let r_m = ring.iter().map(|p| p.1).sum::<f64>() / ring.len() as f64 * mpp;
    let err_m = (r_m - vrm_nm * NM_M).abs();
    assert!(
        err_m <= (0.01 * vrm_nm * NM_M).max(30.0),
        "VRM drawn at {r_m:.0} m, set to {:.0} m",
        vrm_nm * NM_M
    );
}

#[test]
fn ebl_and_vrm_are_set_from_the_keyboard_drawn_true_and_read_out() {
    let mut h = harness(3.0, 0.5, ViewSettings::default());
    h.run_steps(4);
    // E makes EBL1 on the bow; the arrows move it 0.1° (×10 with shift)
    h.key_press(egui::Key::E);
    h.run_steps(1);
    let heading = h.state().picture().own_ship.heading_deg.unwrap();
    let start = h.state().view_settings.ebl[0].bearing_deg;
    assert_eq!(start, heading.round().rem_euclid(360.0), "EBL1 starts on the bow");
    for _ in 0..5 {
        h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::ArrowRight);
        h.run_steps(1);
    }
    h.key_press(egui::Key::ArrowLeft);
    h.run_steps(2);
    let ebl = h.state().view_settings.ebl[0].bearing_deg;
    assert!((ebl - (start + 4.9).rem_euclid(360.0)).abs() < 1e-9, "EBL1 at {ebl}");
    h.get_by_label(&format!("> EBL1 {ebl:05.1}° T"));
    // V makes VRM1; up arrow 0.01 NM
    h.key_press(egui::Key::V);
    h.run_steps(1);
    let v0 = h.state().view_settings.vrm[0].range_nm;
    for _ in 0..3 {
        h.key_press(egui::Key::ArrowUp);
        h.run_steps(1);
    }
    let v = h.state().view_settings.vrm[0].range_nm;
    assert!((v - (v0 + 0.03)).abs() < 1e-9);
    h.get_by_label(&format!("> VRM1 {v:.2} NM"));
    h.get_by_label(&format!("  EBL1 {ebl:05.1}° T"));
    h.state_mut().paused = true;
    h.run_steps(2);
    check_markers(&mut h, ebl, v);
}

#[test]
fn head_up_turns_the_picture_and_the_markers_with_it() {
    let view = ViewSettings {
        orientation: Orientation::HeadUp,
        ebl: vec![Ebl::new(60.0)],
        vrm: vec![Vrm::new(1.1)],
        ..Default::default()
    };
    let mut h = harness(8.0, 0.5, view);
    h.run_steps(6);
    h.state_mut().paused = true;
    h.run_steps(2);
    let heading = h.state().picture().own_ship.heading_deg.unwrap();
    assert_eq!(
        h.query_all_by_label_contains("HEAD UP  RELATIVE MOTION").count(),
        2,
        "in the top bar and over the chart"
    );
    // a true EBL of 060 sits 060 − heading from the top
    check_markers(&mut h, (60.0 - heading).rem_euclid(360.0), 1.1);
    // the heading line points straight up
    let img = h.render().unwrap();
    let antenna = h.state().own_ship_on_screen().unwrap();
    let pal = lookout::ui::palette::Palette::for_view(PaletteName::Day, 1.0);
    let up: Vec<(f64, f64)> = pixels_of(&img, antenna, pal.own_ship, (60.0, 300.0));
    let straight = up.iter().filter(|p| wrap_180(p.0).abs() < 1.0).count();
    assert!(straight > 150, "heading line pixels straight up: {straight}");
    // holding H hides it
    h.key_down(egui::Key::H);
    h.run_steps(2);
    let img = h.render().unwrap();
    let hidden = pixels_of(&img, antenna, pal.own_ship, (60.0, 300.0))
        .iter()
        .filter(|p| wrap_180(p.0).abs() < 1.0)
        .count();
    assert!(hidden < straight / 4, "heading line still drawn while H is held: {hidden}");
    h.key_up(egui::Key::H);
    // the stern line, when asked for: dotted straight down
    // a thin dashed line falls between pixels: counted as dark pixels, not as its exact colour
    let astern = |img: &image::RgbaImage| {
        img.enumerate_pixels()
            .filter(|(x, y, p)| {
                let (dx, dy) = (*x as f32 + 0.5 - antenna.x, *y as f32 + 0.5 - antenna.y);
                let b = (dx as f64).atan2(-dy as f64).to_degrees();
                (60.0..300.0).contains(&dx.hypot(dy)) && wrap_180(b - 180.0).abs() < 1.0 && (p[0] as u32 + p[1] as u32 + p[2] as u32) < 300
            })
            .count()
    };
    h.run_steps(2);
    let without = astern(&h.render().unwrap());
    h.state_mut().view_settings.stern_line = true;
    h.run_steps(2);
    let img = h.render().unwrap();
    img.save("/tmp/stern.png").unwrap();
    let with = astern(&img);
    assert!(with > without + 40, "stern line pixels straight down: {with}, without it {without}");
}

fn luminance(img: &image::RgbaImage, x0: u32, x1: u32) -> (f64, f64) {
    let mut v: Vec<f64> = img
        .enumerate_pixels()
        .filter(|(x, _, _)| *x >= x0 && *x < x1)
        .map(|(_, _, p)| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64)
        .collect();
    v.sort_by(f64::total_cmp);
    (v.iter().sum::<f64>() / v.len() as f64, v[v.len() * 99 / 100])
}

/// At night everything — chart, echoes, panels, text — is dim; the brightness control dims
/// further; P cycles day → dusk → night.
#[test]
fn the_night_palette_is_dark_everywhere_and_the_brightness_dims_it() {
    let mut h = harness(3.0, 0.25, ViewSettings::default());
    h.state_mut().show_radar = true;
    h.run_steps(12);
    let day = h.render().unwrap();
    for _ in 0..2 {
        h.key_press(egui::Key::P);
        h.run_steps(1);
    }
    assert_eq!(h.state().view_settings.palette, PaletteName::Night);
    h.run_steps(3);
    let night = h.render().unwrap();
    let chart_right = h.state().chart_rect().right() as u32;
    let (day_chart, _) = luminance(&day, 0, chart_right);
    let (night_chart, night_chart_p99) = luminance(&night, 0, chart_right);
    let (day_panel, _) = luminance(&day, chart_right + 4, day.width());
    let (night_panel, night_panel_p99) = luminance(&night, chart_right + 4, night.width());
    assert!(day_chart > 150.0 && day_panel > 150.0, "day: chart {day_chart:.0}, panel {day_panel:.0}");
    assert!(
        night_chart < 0.12 * day_chart,
        "night chart mean {night_chart:.0} against {day_chart:.0} by day"
    );
    assert!(
        night_panel < 0.1 * day_panel,
        "night panels mean {night_panel:.0} against {day_panel:.0} by day"
    );
    assert!(
        night_chart_p99 < 110.0 && night_panel_p99 < 110.0,
        "bright pixels at night: chart {night_chart_p99:.0}, panels {night_panel_p99:.0}"
    );
    h.state_mut().view_settings.brightness = 0.4;
    h.run_steps(3);
    let dimmed = h.render().unwrap();
    let (dim_chart, _) = luminance(&dimmed, 0, chart_right);
    assert!(dim_chart < 0.7 * night_chart, "brightness 0.4: {dim_chart:.1} against {night_chart:.1}");
}

/// The cursor's range, bearing and position are read out as the pointer moves; a click on a
/// target selects it and shows its data with the bow crossing.
#[test]
fn the_cursor_reads_range_bearing_and_position_and_a_click_selects_a_target() {
    let mut h = harness(26.0, 2.5, ViewSettings::default());
    h.run_steps(12);
    h.state_mut().paused = true;
    h.run_steps(1);
    let app = h.state();
    let antenna = app.own_ship_on_screen().unwrap();
    let px_per_nm = (NM_M / app.metres_per_point()) as f32;
    // 1 NM on 135°
    let at = antenna + egui::vec2(0.7071, 0.7071) * px_per_nm;
    h.hover_at(at);
    h.run_steps(2);
    let label = h.get_by_label_contains("CURSOR").accesskit_node().value().unwrap_or_default();
    assert!(label.starts_with("CURSOR 1.00 NM 135.0° T"), "{label}");
    let pic = h.state().picture();
    let plane = pic.plane.unwrap();
    let ll = plane.to_latlon(h.state().view_to_plane(at));
    assert!(
        label.contains(&lookout::ui::fmt_lat(ll.lat_deg)) && label.contains(&lookout::ui::fmt_lon(ll.lon_deg)),
        "{label}"
    );
    // the closing tanker, selected with a click
    let t = pic.targets.targets.iter().find(|t| t.dangerous).expect("a dangerous target at minute 26");
    let on_screen = h.state().view_to_screen(t.track.position);
    h.hover_at(on_screen + egui::vec2(3.0, 2.0));
    h.run_steps(1);
    click_at(&mut h, on_screen + egui::vec2(3.0, 2.0));
    let head = h
        .get_by_label_contains(&format!("TARGET {}", t.track.id))
        .accesskit_node()
        .value()
        .unwrap_or_default();
    assert!(head.contains("radar"), "{head}");
    h.get_by_label_contains(&format!("CPA {:.2} NM  TCPA", t.track.cpa_m / NM_M));
    h.get_by_label_contains("BCR");
}

/// A trial manoeuvre: "T" with its countdown, every target's CPA under the trial listed, the
/// tracking going on underneath; it ends by itself when the delay has run.
#[test]
fn a_trial_manoeuvre_counts_down_recomputes_cpa_and_ends_by_itself() {
    let mut h = harness(26.0, 2.5, ViewSettings::default());
    h.run_steps(10);
    {
        let app = h.state_mut();
        app.tools.trial_draft.course_deg = 300.0;
        app.tools.trial_draft.speed_kn = 8.0;
        app.tools.trial_draft.delay_min = 1.0;
    }
    h.get_by_label("Radar tools").click();
    h.run_steps(1);
    h.get_by_label("Start trial").click();
    h.run_steps(2);
    let label = h
        .get_by_label_contains("T  TRIAL 300.0° 8.0 kn in 0:")
        .accesskit_node()
        .value()
        .unwrap_or_default();
    let left: u32 = label.rsplit(':').next().unwrap().trim().parse().unwrap();
    assert!((50..=57).contains(&left), "{label}");
    h.get_by_label("trial CPA NM");
    let scans = h.state().picture().targets.scans;
    h.run_steps(6);
    assert!(h.state().picture().targets.scans > scans, "tracking goes on under the trial");
    h.get_by_label("End trial");
    h.run_steps(20);
    assert!(h.query_by_label_contains("T  TRIAL").is_none(), "the trial ended by itself");
    h.get_by_label("Start trial");
}

/// The view the navigator set is kept by the window's storage and comes back the next run.
#[test]
fn the_view_lasts_across_runs() {
    #[derive(Default)]
    struct Memory(std::collections::HashMap<String, String>);
    impl eframe::Storage for Memory {
        fn get_string(&self, key: &str) -> Option<String> {
            self.0.get(key).cloned()
        }
        fn set_string(&mut self, key: &str, value: String) {
            self.0.insert(key.into(), value);
        }
        fn remove_string(&mut self, key: &str) {
            self.0.remove(key);
        }
        fn flush(&mut self) {}
    }
    let view = ViewSettings {
        orientation: Orientation::CourseUp,
        motion: Motion::True,
        palette: PaletteName::Dusk,
        ebl: vec![Ebl::new(123.4)],
        vrm: vec![Vrm::new(0.75)],
        vector_min: 12.0,
        ..Default::default()
    };
    let mut h = harness(1.0, 0.5, view);
    h.run_steps(2);
    // the limits and the language are the navigator's too
    h.state_mut().mode.session_mut().command(&lookout::core::sensors::Command::SetCpaLimits {
        cpa_m: 0.8 * NM_M,
        tcpa_s: 15.0 * 60.0,
    });
    h.state_mut()
        .mode
        .session_mut()
        .command(&lookout::core::sensors::Command::SetLanguage { korean: true });
    h.run_steps(1);
    let mut store = Memory::default();
    eframe::App::save(h.state_mut(), &mut store);
    let kept = h.state().view();
    let mut again = harness(1.0, 0.5, ViewSettings::default());
    again.run_steps(1);
    assert_ne!(again.state().view(), kept);
    again.state_mut().restore(&store);
    again.run_steps(1);
    assert_eq!(again.state().view(), kept);
    assert_eq!(again.state().target_settings.vector_min, 12.0);
    let pic = again.state().picture();
    assert!((pic.targets.cpa_limit_m - 0.8 * NM_M).abs() < 1.0 && (pic.targets.tcpa_limit_s - 900.0).abs() < 0.1);
    assert_eq!(pic.language, lookout::core::monitor::Language::Korean);
}

/// True motion: own ship crosses the still picture, and at 75 % of the radius the picture resets
/// to put it that far astern of the centre; relative motion off-centred keeps it where it was put.
#[test]
fn true_motion_moves_own_ship_and_resets_at_the_edge() {
    let view = ViewSettings {
        motion: Motion::True,
        range_nm: Some(0.75),
        ..Default::default()
    };
    let mut h = harness(3.0, 2.0, view);
    h.run_steps(2);
    let radius = {
        let r = h.state().chart_rect();
        0.5 * r.width().min(r.height())
    };
    let mut furthest = 0.0f32;
    let mut resets = 0;
    let mut last = h.state().own_ship_on_screen().unwrap();
    for _ in 0..200 {
        h.run_steps(1);
        let at = h.state().own_ship_on_screen().unwrap();
        let centre = h.state().chart_rect().center();
        let d = (at - centre).length() / radius;
        assert!(d <= 0.77, "own ship {d:.2} of the radius from the centre");
        // a reset takes own ship from ahead to astern of the centre at once
        if (at - last).length() > 0.5 * radius {
            resets += 1;
            let course = h.state().picture().own_ship.cog_deg.unwrap();
            let astern = (course + 180.0).to_radians() as f32;
            let dir = (at - centre).normalized();
            assert!(
                (dir - egui::vec2(astern.sin(), -astern.cos())).length() < 0.2,
                "reset to {dir:?}, not astern of {course:.0}°"
            );
        }
        furthest = furthest.max(d);
        last = at;
    }
    assert!(furthest > 0.7 && resets >= 1, "furthest {furthest:.2}, resets {resets}");
    // relative motion, off-centred: held at the offset
    h.state_mut().view_settings.motion = Motion::Relative;
    h.state_mut().view_settings.off_centre = [0.0, -0.5];
    h.run_steps(10);
    let off = h.state().own_ship_on_screen().unwrap() - h.state().chart_rect().center();
    assert!(off.x.abs() < 1.0 && (off.y - 0.5 * radius).abs() < 1.0, "{off:?}");
}

/// Echo pixels in the chart (the echo colour), counted.
fn echo_pixels(img: &image::RgbaImage, chart: egui::Rect) -> usize {
    img.enumerate_pixels()
        .filter(|(x, y, p)| chart.contains(egui::pos2(*x as f32, *y as f32)) && p[0] as i32 > p[2] as i32 + 60 && p[1] < 200)
        .count()
}

/// Gain, sea and rain: in the drill they reach the simulated radar (through the engine's
/// command, and the readout says "in the radar"); on a real recording they act on the display,
/// and say so — less gain, fewer echo pixels; rain (differentiation) thins the extended land.
#[test]
fn picture_controls_act_in_the_radar_or_on_the_display_and_say_where() {
    let mut h = harness(3.0, 0.5, ViewSettings::default());
    h.state_mut().view_settings.controls.gain = 20.0;
    h.run_steps(3);
    assert_eq!(h.state().picture().radar.controls.gain, 20.0, "the engine took the command");
    h.get_by_label_contains("GAIN 20  SEA AUTO  RAIN OFF (in the radar)");

    let dir = tempfile::tempdir().unwrap();
    let replay = crate::util::halo_replay(dir.path());
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_pixels_per_point(1.0)
        .wgpu()
        .build_eframe(move |cc| {
            let mut app = LookoutApp::with_replay(cc, replay);
            app.fixed_step_s = Some(0.5);
            app
        });
    h.run_steps(12);
    h.state_mut().paused = true;
    h.run_steps(2);
    h.get_by_label_contains("GAIN 50  SEA AUTO  RAIN OFF (on the display)");
    let chart = h.state().chart_rect();
    let normal = echo_pixels(&h.render().unwrap(), chart);
    h.state_mut().view_settings.controls.gain = 5.0;
    h.run_steps(2);
    let low = echo_pixels(&h.render().unwrap(), chart);
    h.state_mut().view_settings.controls.gain = 50.0;
    h.state_mut().view_settings.controls.rain = 100.0;
    h.run_steps(2);
    let rain = echo_pixels(&h.render().unwrap(), chart);
    assert!(normal > 2000, "echo pixels of the HALO's picture: {normal}");
    assert!((low as f64) < 0.85 * normal as f64, "gain 5: {low} echo pixels against {normal}");
    assert!((rain as f64) < 0.8 * normal as f64, "rain 100: {rain} echo pixels against {normal}");
}

/// The first run: the drill runs at once while its library is built behind it, the window says
/// so with the progress, the route monitor's history area waits, and takes the library when it
/// is ready.
#[test]
fn the_drill_runs_while_its_library_is_built_and_takes_it_when_ready() {
    use lookout::core::library::{LibrarySpread, load_history, record_voyage, reference_scenario};
    let dir = tempfile::tempdir().unwrap();
    let db_path = dir.path().join("library.db");
    let sc = Scenario::load(&crate::util::demo_scenario()).unwrap();
    let (gate_tx, gate_rx) = std::sync::mpsc::channel::<()>();
    let job = lookout::core::drill::LibraryJob::spawn(Box::new(move |progress| {
        let mut db = lookout::core::voyage::VoyageDb::create(&db_path)?;
        let spread = LibrarySpread::default();
        for k in 0..2 {
            progress(k, 2);
            record_voyage(reference_scenario(&sc, &spread, k), &mut db, "sim", true, Some(8.0))?;
        }
        progress(2, 2);
        // held until the test has seen the drill run without it
        let _ = gate_rx.recv();
        Ok((db_path, load_history(&db)?, db.radar_library()?))
    }));
    let mut h = harness(0.0, 0.5, ViewSettings::default());
    h.state_mut().library_job = Some(job);
    h.run_steps(6);
    h.get_by_label("First run: the library of earlier voyages");
    let t = h.state().drill().unwrap().time();
    h.run_steps(6);
    assert!(h.state().drill().unwrap().time() > t, "the drill runs while the library is built");
    assert!(!h.state().picture().monitor.unwrap().has_history, "no history area yet");
    gate_tx.send(()).unwrap();
    for _ in 0..600 {
        h.run_steps(1);
        if h.state().library_job.is_none() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(h.state().library_job.is_none(), "the library never arrived");
    h.run_steps(4);
    assert!(h.state().picture().monitor.unwrap().has_history, "the history area has its library");
    assert!(h.query_by_label("First run: the library of earlier voyages").is_none());
}

/// A parallel index line lies at its offset abeam, carried with own ship; a VRM dragged with
/// the mouse takes the range it is dropped at.
#[test]
fn index_lines_lie_at_their_offset_and_a_dragged_vrm_takes_the_range() {
    let view = ViewSettings {
        parallel_index: vec![lookout::core::radar_tools::ParallelIndex {
            on: true,
            bearing_deg: 90.0,
            offset_nm: 0.5,
        }],
        vrm: vec![Vrm::new(1.0)],
        ..Default::default()
    };
    let mut h = harness(3.0, 0.5, view);
    h.run_steps(4);
    h.state_mut().paused = true;
    h.run_steps(2);
    let img = h.render().unwrap();
    let app = h.state();
    let antenna = app.own_ship_on_screen().unwrap();
    let px_per_nm = (NM_M / app.metres_per_point()) as f32;
    let chart = app.chart_rect();
    let colour = lookout::ui::palette::Palette::for_view(PaletteName::Day, 1.0).index_line;
    let ys: Vec<f32> = img
        .enumerate_pixels()
        // around own ship: the readout box (top left) writes "PI1 …" in the same colour
        .filter(|(x, y, p)| {
            chart.shrink(4.0).contains(egui::pos2(*x as f32, *y as f32))
                && (*x as f32 - antenna.x).abs() < 200.0
                && (*y as f32 - antenna.y).abs() < 200.0
                && near(p, colour)
        })
        .map(|(_, y, _)| y as f32 + 0.5)
        .collect();
    assert!(ys.len() > 150, "index line pixels: {}", ys.len());

    let mean_y = ys.iter().sum::<f32>() / ys.len() as f32;
    // on 090, 0.5 NM to starboard: 0.5 NM south of own ship, across the screen
    assert!(
        (mean_y - (antenna.y + 0.5 * px_per_nm)).abs() < 2.0,
        "index line at y {mean_y:.1}, own ship at {:.1}",
        antenna.y
    );
    // drag VRM1 from its ring out to 1.5 NM east
    let from = antenna + egui::vec2(px_per_nm, 0.0);
    let to = antenna + egui::vec2(1.5 * px_per_nm, 0.0);
    h.hover_at(from);
    h.run_steps(1);
    h.drag_at(from);
    h.run_steps(1);
    for k in 1..=10 {
        h.hover_at(from + (to - from) * (k as f32 / 10.0));
        h.run_steps(1);
    }
    h.event(egui::Event::PointerButton {
        pos: to,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(2);
    let r = h.state().view_settings.vrm[0].range_nm;
    assert!((r - 1.5).abs() < 0.02, "VRM1 dragged to {r} NM");
    assert!(
        (h.state().own_ship_on_screen().unwrap() - antenna).length() < 1.0,
        "the drag moved the marker, not the chart"
    );
}

/// Echo trails: three minutes of the drill's moving ships leave a trail of echo pixels that
/// the plain display does not have; clearing them takes them away.
#[test]
fn echo_trails_show_where_the_ships_have_been() {
    let count = |trails_min: f64| {
        let view = ViewSettings {
            echo_trails_min: trails_min,
            range_nm: Some(1.5),
            ..Default::default()
        };
        let mut h = harness(24.0, 0.5, view);
        h.state_mut().show_radar = true;
        h.run_steps(240);
        h.state_mut().paused = true;
        h.run_steps(2);
        let chart = h.state().chart_rect();
        let n = echo_pixels(&h.render().unwrap(), chart);
        (n, h)
    };
    let (plain, _) = count(0.0);
    let (trailed, mut h) = count(3.0);
    assert!(trailed as f64 > 1.3 * plain as f64, "with trails {trailed} echo pixels, without {plain}");
    h.state_mut().trails.clear();
    h.run_steps(2);
    let cleared = echo_pixels(&h.render().unwrap(), h.state().chart_rect());
    assert!((cleared as f64) < 0.8 * trailed as f64, "cleared: {cleared} against {trailed}");
}

/// Course up from the keyboard: O twice from north up, the course at that moment at the top
/// (the readout says COURSE UP); R takes the range rings and their spacing off; "?" opens the
/// keys.
#[test]
fn course_up_rings_and_the_keys_from_the_keyboard() {
    let mut h = harness(8.0, 0.5, ViewSettings::default());
    h.run_steps(4);
    h.key_press(egui::Key::O);
    h.run_steps(1);
    h.key_press(egui::Key::O);
    h.run_steps(3);
    assert_eq!(h.state().view_settings.orientation, Orientation::CourseUp);
    assert_eq!(h.query_all_by_label_contains("COURSE UP  RELATIVE MOTION").count(), 2);
    let heading = h.state().picture().own_ship.heading_deg.unwrap();
    // the picture is turned to the reference course: north is drawn at −course from the top
    let app = h.state();
    let own = app.own_ship_on_screen().unwrap();
    let north = app.view_to_screen(app.view_to_plane(own) + lookout::core::geo::EastNorth::new(0.0, 1000.0)) - own;
    let north_angle = (north.x as f64).atan2(-north.y as f64).to_degrees();
    assert!(
        wrap_180(north_angle + heading).abs() < 3.0,
        "north drawn at {north_angle:.1}°, heading {heading:.1}°"
    );
    h.get_by_label_contains("RINGS 0.5 NM");
    h.key_press(egui::Key::R);
    h.run_steps(2);
    assert!(h.query_by_label_contains("RINGS").is_none(), "rings off: no spacing shown");
    h.event(egui::Event::Text("?".into()));
    h.key_press(egui::Key::Questionmark);
    h.run_steps(2);
    h.get_by_label("Keys");
    h.get_by_label_contains("hide the heading line while held");
}
