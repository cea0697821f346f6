//! The ENC on the real NOAA cell US4MD81M (3.6 MB, 7 339 features), see BENCHMARKS.md:
//! - reading it with its three updates applied and every feature's geometry built (the issue's
//!   bound: under a second in a release build), and taking it from the chart cache;
//! - what the display does once per cell and plane (place and triangulate every feature) and
//!   once per change of the mariner's settings (portray), never per frame;
//! - the anti-grounding check of one fix (a 15-minute look-ahead at 12 kn), against the 1 s
//!   between fixes.

use criterion::{Criterion, criterion_group, criterion_main};
use lookout::core::enc::Cell;
use lookout::core::enc::portrayal::{Mariner, portray};
use lookout::core::enc::seabed::SeabedIndex;
use lookout::core::geo::{KN_MS, LatLon, LocalPlane};
use lookout::core::monitor::grounding::AntiGrounding;
use std::hint::black_box;
use std::path::Path;

fn open_cell(c: &mut Criterion) {
    let cell = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/charts/US4MD81M/US4MD81M.000");
    let mut g = c.benchmark_group("enc");
    g.sample_size(20);
    g.bench_function("open_us4md81m_with_3_updates", |b| {
        b.iter(|| black_box(Cell::open(&cell).unwrap().features.len()))
    });
    // the parsed chart from the disk cache (each iteration lets go of the cell, so that the
    // next is read from the file, not found in the process)
    let cache = tempfile::tempdir().unwrap();
    lookout::core::enc::cache::open_in(&cell, cache.path()).unwrap();
    g.bench_function("open_us4md81m_from_the_chart_cache", |b| {
        b.iter(|| black_box(lookout::core::enc::cache::open_in(&cell, cache.path()).unwrap().features.len()))
    });
    let cell = std::sync::Arc::new(Cell::open(&cell).unwrap());
    g.bench_function("seabed_index_build", |b| b.iter(|| black_box(SeabedIndex::new(&cell))));
    let seabed = std::sync::Arc::new(SeabedIndex::new(&cell));
    let m = Mariner::default();
    g.bench_function("portray_for_the_mariners_settings", |b| {
        b.iter(|| black_box(portray(&cell, &seabed, &m).items.len()))
    });
    let plane = LocalPlane::new(LatLon::new(38.75, -76.44));
    g.bench_function("place_and_triangulate_for_the_display", |b| {
        b.iter(|| {
            let set = std::sync::Arc::new(lookout::core::enc::cell_set::CellSet::one(cell.clone()));
            let mut e = lookout::ui::EncChart::new(set);
            // as the window draws it: its meshes for the GPU too
            e.on_gpu = true;
            e.follow(plane, &m, 50_000.0);
            black_box(e.scale_text(plane.origin(), 10.0))
        })
    });
    let ag = AntiGrounding::new(cell.clone(), seabed.clone(), 9.0);
    g.bench_function("anti_grounding_check_15_min_at_12_kn", |b| {
        b.iter(|| black_box(ag.check(LatLon::new(38.75, -76.44), 250.0, 12.0 * KN_MS, 900.0)))
    });
    g.finish();
}

criterion_group!(benches, open_cell);
criterion_main!(benches);
