//! Import speed on the real recordings (issue: import at ≥ 100× real time), and the cost of
//! storing a voyage. See BENCHMARKS.md.
//!
//! - `pcap`: the Navico HALO capture (6.43 s of radar spokes and NMEA on UDP, gzip) read,
//!   reassembled and decoded into events;
//! - `pcap_to_db`: the same plus writing it as a voyage (spokes deflated) into a fresh database;
//! - `nmea_log`: the B&G Zeus² log (148 s of NMEA) timed and counted.

use criterion::{Criterion, criterion_group, criterion_main};
use lookout::core::import::{import_nmea_log, import_pcap, write_voyage};
use lookout::core::voyage::VoyageDb;
use std::hint::black_box;
use std::path::PathBuf;

fn data(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

fn import(c: &mut Criterion) {
    let pcap = data("radar/halo_and_0183.pcap.gz");
    let log = data("nmea/bundg_zeus_9.log");
    let first = import_pcap(&pcap, |_| {}).unwrap();
    let span_s = first.report.last.unwrap().seconds_since(first.report.first.unwrap());
    let l = import_nmea_log(&log, None).unwrap();
    let log_span_s = l.report.last.unwrap().seconds_since(l.report.first.unwrap());
    eprintln!("capture spans {span_s:.2} s, log spans {log_span_s:.0} s");
    let mut g = c.benchmark_group("import");
    g.sample_size(20);
    g.bench_function("pcap", |b| b.iter(|| black_box(import_pcap(&pcap, |_| {}).unwrap().events.len())));
    let dir = tempfile::tempdir().unwrap();
    let mut k = 0;
    g.bench_function("pcap_to_db", |b| {
        b.iter(|| {
            k += 1;
            let file = dir.path().join(format!("v{k}.db"));
            let got = import_pcap(&pcap, |_| {}).unwrap();
            let mut db = VoyageDb::create(&file).unwrap();
            black_box(write_voyage(&mut db, "halo", &got, |_, _| {}).unwrap());
            drop(db);
            let _ = std::fs::remove_file(&file);
        })
    });
    g.bench_function("nmea_log", |b| b.iter(|| black_box(import_nmea_log(&log, None).unwrap().events.len())));
    g.finish();
}

criterion_group!(benches, import);
criterion_main!(benches);
