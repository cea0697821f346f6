//! The display's frame time at 1920×1080 through the real app and egui-wgpu renderer (Mesa's
//! software rasteriser here; a GPU machine when one is lent), paused on the demo drill at minute
//! 26 with the closing tanker in view. Each iteration is one frame: the app's UI pass,
//! tessellation, the render (the radar sweep's paint callback included) and the read-back of the
//! frame to the CPU, which a window would not do. See BENCHMARKS.md.
//!
//! - `frame/plain`: the default view — north up, relative motion, rings, no markers, no trails;
//! - `frame/every_layer`: head up and true motion, two EBLs and two VRMs (one offset), four
//!   index lines, continuous echo trails, rain differentiation, the relative-position view, the
//!   night palette and a trial manoeuvre running;
//! - `frame/enc_areas_on_gpu` and `frame/enc_areas_on_cpu`: the Chesapeake drill on its real ENC
//!   (7 339 features, radar off), paused at the start, its areas kept on the GPU and moved there
//!   by the view, or moved to the screen on the CPU each frame.

use criterion::{Criterion, criterion_group, criterion_main};
use egui_kittest::Harness;
use lookout::core::drill::Drill;
use lookout::core::radar_tools::view_file::{PaletteName, ViewSettings};
use lookout::core::radar_tools::{BearingRef, Ebl, Motion, Orientation, Origin, ParallelIndex, Vrm};
use lookout::core::sim::Scenario;
use lookout::ui::LookoutApp;
use std::hint::black_box;

fn every_layer() -> ViewSettings {
    let pi = |b: f64, o: f64| ParallelIndex {
        on: true,
        bearing_deg: b,
        offset_nm: o,
    };
    let mut offset = Vrm::new(0.6);
    offset.origin = Origin::Carried { east_m: 500.0, north_m: 300.0 };
    let mut rel = Ebl::new(30.0);
    rel.reference = BearingRef::Relative;
    let mut v = ViewSettings {
        orientation: Orientation::HeadUp,
        motion: Motion::True,
        palette: PaletteName::Night,
        echo_trails_min: -1.0,
        ebl: vec![rel, Ebl::new(200.0)],
        vrm: vec![Vrm::new(1.2), offset],
        parallel_index: vec![pi(210.0, 0.3), pi(210.0, -0.4), pi(30.0, 0.8), pi(120.0, 1.0)],
        ..Default::default()
    };
    v.controls.rain = 40.0;
    v
}

fn harness(view: ViewSettings, all: bool) -> Harness<'static, LookoutApp> {
    let sc = Scenario::load(&lookout::demo_scenario()).expect("demo scenario");
    let mut h = Harness::builder()
        .with_size(egui::vec2(1920.0, 1080.0))
        .with_pixels_per_point(1.0)
        .wgpu()
        .build_eframe(move |cc| {
            let mut drill = Drill::new(sc);
            drill.fast_forward(25.0 * 60.0);
            let mut app = LookoutApp::new(cc, drill);
            app.fixed_step_s = Some(0.5);
            app.set_view(view);
            app.target_settings.relpos_view = all;
            app
        });
    // a minute of radar: trails, tracks, the tanker's alarm
    h.run_steps(120);
    if all {
        let app = h.state_mut();
        app.tools.trial_draft.course_deg = 300.0;
        app.tools.trial_draft.delay_min = 10.0;
        let pic = app.picture();
        app.toggle_trial(&pic);
    }
    h.state_mut().paused = true;
    h.run_steps(2);
    h
}

fn frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("frame");
    g.sample_size(10);
    for (name, view, all) in [("plain", ViewSettings::default(), false), ("every_layer", every_layer(), true)] {
        let mut h = harness(view, all);
        g.bench_function(name, |b| {
            b.iter(|| {
                h.step();
                black_box(h.render().expect("render"));
            })
        });
    }
    let sc = Scenario::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/chesapeake_jamming.toml")).unwrap();
    let mut h = Harness::builder()
        .with_size(egui::vec2(1920.0, 1080.0))
        .with_pixels_per_point(1.0)
        .wgpu()
        .build_eframe(move |cc| {
            let mut app = LookoutApp::new(cc, Drill::new(sc));
            app.fixed_step_s = Some(0.5);
            app
        });
    h.run_steps(4);
    h.state_mut().show_radar = false;
    h.state_mut().paused = true;
    for (name, on_cpu) in [("enc_areas_on_gpu", false), ("enc_areas_on_cpu", true)] {
        h.state_mut().set_enc_on_cpu(on_cpu);
        h.run_steps(2);
        assert_eq!(h.state().enc_areas_on_gpu(), Some(!on_cpu));
        g.bench_function(name, |b| {
            b.iter(|| {
                h.step();
                black_box(h.render().expect("render"));
            })
        });
    }
    g.finish();
}

criterion_group!(benches, frame);
criterion_main!(benches);
