//! ATA speed (BENCHMARKS.md):
//! - `tracker/scan_500_tracks_5000_plots`: one `Tracker::step` with 500 firm tracks and 5000
//!   plots (500 target plots + 4500 clutter) in a 12 NM disc — issue target ≤ 5 ms;
//!   `…_in_steady_clutter`: the same scan after eight scans of that clutter density;
//! - `extraction/revolution`: plot extraction over one revolution of simulated video (2048 × 1024,
//!   real Incheon coast, 10 ships), in samples/s against the real-time rate of 2048 × 1024 ×
//!   0.4 rev/s = 0.84 M samples/s — issue target ≥ 200×.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use lookout::core::ata::{OwnMotion, Plot, Tracker, TrackerConfig};
use lookout::core::geo::{EastNorth, KN_MS, NM_M};
use lookout::core::radar::plots::{ExtractorConfig, PlotExtractor};
use lookout::core::sensors::UtcTime;
use lookout::core::sim::Scenario;
use lookout::core::sim::video::{FastRng, Reflector, VideoGenerator, VideoSettings};
use std::hint::black_box;

fn plot(t: UtcTime, p: EastNorth) -> Plot {
    Plot {
        time: t,
        range_m: p.norm_m(),
        bearing_deg: p.bearing_deg(),
        amplitude: 200.0,
        range_extent_m: 50.0,
        bearing_extent_deg: 1.0,
        antenna: EastNorth::default(),
        still: false,
    }
}

fn tracker(c: &mut Criterion) {
    let mut rng = FastRng::new(1);
    let targets: Vec<(EastNorth, EastNorth)> = (0..500)
        .map(|_| {
            (
                EastNorth::from_polar(12.0 * NM_M * rng.uniform().sqrt(), 360.0 * rng.uniform()),
                EastNorth::from_polar(20.0 * KN_MS * rng.uniform(), 360.0 * rng.uniform()),
            )
        })
        .collect();
    let own = OwnMotion {
        position: EastNorth::default(),
        velocity: EastNorth::default(),
    };
    let t0 = UtcTime::from_seconds(1.78e9);
    let scan_plots = |k: usize, rng: &mut FastRng| {
        let t = t0.plus_seconds(2.5 * k as f64);
        let mut v: Vec<Plot> = targets.iter().map(|(p, vel)| plot(t, *p + *vel * (2.5 * k as f64))).collect();
        v.extend((0..4500).map(|_| plot(t, EastNorth::from_polar(12.0 * NM_M * rng.uniform().sqrt(), 360.0 * rng.uniform()))));
        v
    };
    // the case: 500 firm tracks, then one scan of 5000 plots (their 500 and 4500 clutter)
    let mut tr = Tracker::new(TrackerConfig::default());
    for k in 0..8 {
        let t = t0.plus_seconds(2.5 * k as f64);
        let p: Vec<Plot> = targets.iter().map(|(p, vel)| plot(t, *p + *vel * (2.5 * k as f64))).collect();
        tr.step(&p, &own);
    }
    assert!(tr.tracks().len() >= 495, "{} tracks", tr.tracks().len());
    // harsher: the same density of clutter in every scan before, so inputs and tentative
    // tracks from clutter live beside the 500
    let mut tr2 = Tracker::new(TrackerConfig::default());
    for k in 0..8 {
        let p = scan_plots(k, &mut rng);
        tr2.step(&p, &own);
    }
    let next = scan_plots(8, &mut rng);
    let mut g = c.benchmark_group("tracker");
    g.sample_size(20);
    g.bench_function("scan_500_tracks_5000_plots", |b| {
        b.iter_batched_ref(|| tr.clone(), |t| black_box(t.step(&next, &own)), BatchSize::LargeInput)
    });
    g.bench_function("scan_500_tracks_5000_plots_in_steady_clutter", |b| {
        b.iter_batched_ref(|| tr2.clone(), |t| black_box(t.step(&next, &own)), BatchSize::LargeInput)
    });
    // the developer's inspector on: what a scan costs with every reason kept (issue 17)
    let mut inspected = tr.clone();
    inspected.set_inspecting(true);
    g.bench_function("scan_500_tracks_5000_plots_inspecting", |b| {
        b.iter_batched_ref(|| inspected.clone(), |t| black_box(t.step(&next, &own)), BatchSize::LargeInput)
    });
    g.finish();
}

fn extraction(c: &mut Criterion) {
    let sc = Scenario::load(&lookout::demo_scenario()).expect("demo scenario");
    let antenna = sc.plane.to_local(sc.route.waypoints[0].position);
    let ships: Vec<Reflector> = (0..10)
        .map(|i| Reflector {
            position: antenna + EastNorth::from_polar(700.0 + 400.0 * i as f64, 36.0 * i as f64 + 10.0),
            heading_deg: 17.0 * i as f64,
            length_m: 30.0 + 15.0 * i as f64,
            beam_m: 10.0,
            fluctuation: 0.8,
        })
        .collect();
    let mut video = VideoGenerator::new(
        VideoSettings {
            cells: 1024,
            range_m: 3.0 * NM_M,
            beam_width_deg: 1.8,
            pulse_length_m: 40.0,
            sea_clutter: 0.5,
            wind_from_deg: 315.0,
            noise_level: 10.0,
        },
        3,
    );
    let spokes: Vec<Vec<u8>> = (0..2048)
        .map(|k| {
            let mut out = Vec::new();
            video.spoke(&sc.land, antenna, k as f64 * 360.0 / 2048.0, &ships, &mut out);
            out
        })
        .collect();
    let mut ex = PlotExtractor::new(ExtractorConfig {
        land: Some(sc.land.clone()),
        ..ExtractorConfig::default()
    });
    let mut g = c.benchmark_group("extraction");
    g.throughput(Throughput::Elements(2048 * 1024));
    let mpc = 3.0 * NM_M / 1024.0;
    g.bench_function("revolution_2048x1024", |b| {
        b.iter(|| {
            let mut plots = Vec::new();
            for (k, s) in spokes.iter().enumerate() {
                ex.push_spoke(s, k as f64 * 360.0 / 2048.0, UtcTime(k as i64 * 1221), antenna, mpc, 2048, &mut plots);
            }
            black_box(plots.len())
        })
    });
    g.finish();
}

criterion_group!(benches, tracker, extraction);
criterion_main!(benches);
