//! Relative-position codec throughput: encode + decode of targets within Dmax, K = 16
//! (M = N = 8), in targets per second on one core. See BENCHMARKS.md.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use lookout::core::relpos::RelPosFormat;
use std::hint::black_box;

fn codec(c: &mut Criterion) {
    let f = RelPosFormat::new(1000.0, 8, 8, 1.02).unwrap();
    // a fixed, varied set of targets (golden-ratio sequence), uniform in the disc
    let targets: Vec<(f64, f64)> = (0..100_000u32)
        .map(|i| {
            let u = (i as f64 * 0.618_033_988_749_895).fract();
            let v = (i as f64 * 0.754_877_666_246_693).fract();
            (1000.0 * u.sqrt(), 360.0 * v)
        })
        .collect();
    let mut g = c.benchmark_group("relpos");
    g.throughput(Throughput::Elements(targets.len() as u64));
    g.bench_function("encode_decode_k16", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(r, br) in &targets {
                if let Some(code) = f.encode(r, br) {
                    let (dr, db) = f.decode(code);
                    acc += dr + db;
                }
            }
            black_box(acc)
        })
    });
    g.finish();
}

criterion_group!(benches, codec);
criterion_main!(benches);
