//! Import speed on the real recordings (issue: import at ≥ 100× real time), and the cost of
//! storing a voyage. See BENCHMARKS.md.
//!
//! - `pcap`: the Navico HALO capture (6.43 s of radar spokes and NMEA on UDP, gzip) read,
//!   reassembled and decoded into events;
//! - `pcap_to_db`: the same plus writing it as a voyage (spokes deflated) into a fresh database;
//! - `nmea_log`: the B&G Zeus² log (148 s of NMEA) timed and counted;
//! - `brand/…`: one capture per radar brand (Navico 4G, Garmin xHD, Raymarine Quantum and RD)
//!   imported into events. Before the criterion runs, each is also timed by hand and its
//!   real-time factor printed: the capture's span (first to last UDP datagram) over the median
//!   import time.

use criterion::{Criterion, criterion_group, criterion_main};
use lookout::core::capture::read_udp;
use lookout::core::import::{import_nmea_log, import_pcap, write_voyage};
use lookout::core::voyage::VoyageDb;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The brands' captures, each with its name.
const BRAND_CAPTURES: [(&str, &str); 4] = [
    ("navico_4g", "radar/navico_4g_no_position.pcap.gz"),
    ("garmin_xhd", "radar/garmin_xhd_tx_on_off.pcap.gz"),
    ("raymarine_quantum", "radar/raymarine_quantum2_power_up_transmit.pcapng.gz"),
    ("raymarine_rd", "radar/raymarine_e120_tx_standby.pcapng.gz"),
];
/// The target: import at least this many times faster than the capture ran.
const REAL_TIME_TARGET: f64 = 100.0;

fn data(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

/// Seconds from the capture's first UDP datagram to its last.
fn capture_span_s(path: &Path) -> f64 {
    let (mut first, mut last) = (None, None);
    read_udp(path, |d| {
        first.get_or_insert(d.time);
        last = Some(d.time);
    })
    .unwrap();
    last.unwrap().seconds_since(first.unwrap())
}

/// Times the import of each brand's capture by hand and prints its real-time factor.
fn real_time_factors() {
    for (name, file) in BRAND_CAPTURES {
        let path = data(file);
        let span_s = capture_span_s(&path);
        let mut times: Vec<f64> = (0..9)
            .map(|_| {
                let t = Instant::now();
                black_box(import_pcap(&path, |_| {}).unwrap().events.len());
                t.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        let median_s = times[times.len() / 2];
        let got = import_pcap(&path, |_| {}).unwrap();
        let factor = span_s / median_s;
        let verdict = if factor >= REAL_TIME_TARGET { "meets" } else { "BELOW" };
        eprintln!(
            "{name}: {} ({} spokes, {} whole revolutions) spans {span_s:.2} s, imports in {:.1} ms (median of 9): {factor:.0}× real time, {verdict} the {REAL_TIME_TARGET}× target",
            got.report.radar.map_or("no radar".into(), |r| r.display_name()),
            got.report.spokes,
            got.report.whole_revolutions(),
            median_s * 1e3,
        );
    }
}

fn import(c: &mut Criterion) {
    let pcap = data("radar/halo_and_0183.pcap.gz");
    let log = data("nmea/bundg_zeus_9.log");
    let first = import_pcap(&pcap, |_| {}).unwrap();
    let span_s = first.report.last.unwrap().seconds_since(first.report.first.unwrap());
    let l = import_nmea_log(&log, None).unwrap();
    let log_span_s = l.report.last.unwrap().seconds_since(l.report.first.unwrap());
    eprintln!("capture spans {span_s:.2} s, log spans {log_span_s:.0} s");
    real_time_factors();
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
    for (name, file) in BRAND_CAPTURES {
        let path = data(file);
        g.bench_function(format!("brand/{name}"), |b| {
            b.iter(|| black_box(import_pcap(&path, |_| {}).unwrap().events.len()))
        });
    }
    g.finish();
}

criterion_group!(benches, import);
criterion_main!(benches);
