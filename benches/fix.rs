//! Radar-fix matching (seed 000 Ph2-C) on simulated radar pictures of the demo drill: the
//! exhaustive coarse-to-fine search over ±1 km at 10 m/px with ±3° of heading, and the paper's
//! ordered search beside it. Target: exhaustive ≤ 20 ms on one core. See BENCHMARKS.md.

use criterion::{Criterion, criterion_group, criterion_main};
use lookout::core::drill::Drill;
use lookout::core::fix::matching::{MatchConfig, exhaustive_search, ordered_search};
use lookout::core::fix::{WindowConfig, capture_frame, image_window};
use lookout::core::sim::Scenario;
use std::hint::black_box;

fn frame(seed: u64, minute: f64) -> (lookout::core::fix::image::BinaryImage, lookout::core::geo::EastNorth) {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/incheon_deokjeokdo.toml");
    let mut sc = Scenario::load(&path).unwrap();
    sc.seed = seed;
    let mut d = Drill::new(sc);
    d.fast_forward(minute * 60.0);
    d.run(2.5);
    let a = capture_frame(d.engine().radar_image(), 10.0, 1100, 140);
    d.run(2.5);
    let b = capture_frame(d.engine().radar_image(), 10.0, 1100, 140);
    (a.and(&b), d.sim().truth().own.position)
}

fn matching(c: &mut Criterion) {
    let (current, at) = frame(11, 25.0);
    let (reference, ref_at) = frame(2026, 24.5);
    let window = image_window(&current, 10.0, 3.0 * lookout::core::geo::NM_M, &WindowConfig::default());
    let truth = at - ref_at;
    let truth_px = ((truth.east_m / 10.0).round() as i32, (-truth.north_m / 10.0).round() as i32);
    let cfg = MatchConfig::default();
    eprintln!("window {} px, reference {} px, search ±{} px", window.width, reference.width, cfg.search_px);
    let mut g = c.benchmark_group("fix");
    g.bench_function("exhaustive_1km_10m_per_px_7_headings", |b| {
        b.iter(|| black_box(exhaustive_search(&window, &reference, (0, 0), &cfg).unwrap()))
    });
    g.bench_function("ordered_paper_1km_10m_per_px", |b| {
        b.iter(|| black_box(ordered_search(&window, &reference, (0, 0), truth_px, &cfg).unwrap()))
    });
    // the fallback when coarse to fine ends below `full_search_below`: every placement at full
    // resolution, heading 0
    g.sample_size(10);
    g.bench_function("full_resolution_fallback_1km", |b| {
        b.iter(|| black_box(lookout::core::fix::matching::brute_force(&window, &reference, (0, 0), 100)))
    });
    g.finish();
}

criterion_group!(benches, matching);
criterion_main!(benches);
