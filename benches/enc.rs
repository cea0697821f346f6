//! Reading an S-57 ENC cell: the real NOAA cell US4MD81M (3.6 MB, 7 339 features) with its three
//! updates applied and every feature's geometry built. The bound: under a second in a
//! release build. See BENCHMARKS.md.

use criterion::{Criterion, criterion_group, criterion_main};
use lookout::core::enc::Cell;
use std::hint::black_box;
use std::path::Path;

fn open_cell(c: &mut Criterion) {
    let cell = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/charts/US4MD81M/US4MD81M.000");
    let mut g = c.benchmark_group("enc");
    g.sample_size(20);
    g.bench_function("open_us4md81m_with_3_updates", |b| {
        b.iter(|| black_box(Cell::open(&cell).unwrap().features.len()))
    });
    g.finish();
}

criterion_group!(benches, open_cell);
criterion_main!(benches);
