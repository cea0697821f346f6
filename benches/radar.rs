//! Radar throughput, in spokes per second, against the real-time rate of a 2048-spoke radar at
//! 24 rpm (819 spokes/s). See BENCHMARKS.md.
//!
//! - `video/…`: the simulator's video generator on the real Incheon coastline (land mask from the
//!   KOSTAT polygons) with 10 ships in view, one revolution per iteration;
//! - `ingest/write_spoke`: the engine writing spokes into the north-up polar image;
//! - `ingest/pack_uploads`: the display packing the rows written since its last upload (one
//!   revolution) for `queue.write_texture`;
//! - `swing/revolution_…`: reading a head-up picture's swing (no heading): one revolution of
//!   real HALO20 spokes taken in and matched against the one before.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use lookout::core::geo::{EastNorth, NM_M};
use lookout::core::radar::PolarImage;
use lookout::core::sensors::{Spoke, UtcTime};
use lookout::core::sim::Scenario;
use lookout::core::sim::video::{Reflector, VideoGenerator, VideoSettings};
use lookout::ui::radar_layer::{PpiUniforms, RadarUploads};
use std::hint::black_box;

fn scenario() -> Scenario {
    Scenario::load(&lookout::demo_scenario()).expect("demo scenario")
}

fn ten_ships(antenna: EastNorth) -> Vec<Reflector> {
    (0..10)
        .map(|i| Reflector {
            position: antenna + EastNorth::from_polar(600.0 + 450.0 * i as f64, 36.0 * i as f64 + 10.0),
            heading_deg: 17.0 * i as f64,
            length_m: 20.0 + 20.0 * i as f64,
            beam_m: 8.0 + 2.0 * i as f64,
            fluctuation: 0.7,
        })
        .collect()
}

fn video(c: &mut Criterion) {
    let sc = scenario();
    let antenna = sc.plane.to_local(sc.route.waypoints[0].position);
    let ships = ten_ships(antenna);
    let mut g = c.benchmark_group("video");
    g.throughput(Throughput::Elements(2048));
    for range_nm in [3.0, 12.0] {
        let mut video_gen = VideoGenerator::new(
            VideoSettings {
                cells: 1024,
                range_m: range_nm * NM_M,
                beam_width_deg: 1.8,
                pulse_length_m: 40.0,
                sea_clutter: 0.5,
                wind_from_deg: 315.0,
                noise_level: 10.0,
            },
            7,
        );
        let mut out = Vec::with_capacity(1024);
        g.bench_function(format!("revolution_{range_nm}nm_10_ships_incheon_coast"), |b| {
            b.iter(|| {
                for k in 0..2048 {
                    video_gen.spoke(&sc.land, antenna, k as f64 * 360.0 / 2048.0, &ships, &mut out);
                    black_box(&out);
                }
            })
        });
    }
    g.finish();
}

fn ingest(c: &mut Criterion) {
    let spokes: Vec<Spoke> = (0..2048u16)
        .map(|k| Spoke {
            time: UtcTime(k as i64 * 1221),
            spokes_per_rev: 2048,
            angle_rel_bow: k,
            heading_deg: Some(201.5),
            range_m: 5556.0,
            samples: (0..1024).map(|i| ((i * 7 + k as usize) % 256) as u8).collect(),
        })
        .collect();
    let mut g = c.benchmark_group("ingest");
    g.throughput(Throughput::Elements(2048));
    let mut img = PolarImage::new(2048, 1024, 5556.0);
    g.bench_function("write_spoke", |b| {
        b.iter(|| {
            for s in &spokes {
                black_box(img.write_spoke(s, None));
            }
        })
    });
    let uniforms = PpiUniforms {
        rect_min: [0.0; 2],
        rect_size: [1.0; 2],
        antenna: [0.0; 2],
        metres_per_point: 1.0,
        range_m: 1.0,
        now_s: 0.0,
        afterglow_s: 2.0,
        rain_cells: 0.0,
        spokes: 0.0,
        cells: 0.0,
        max_age_s: 7.5,
        up_rad: 0.0,
        _pad: 0.0,
        colour: [1.0; 4],
        ..bytemuck::Zeroable::zeroed()
    };
    g.bench_function("pack_uploads", |b| {
        b.iter_batched(
            || {
                let mut img = PolarImage::new(2048, 1024, 5556.0);
                let up = RadarUploads::default();
                // one revolution arrives between two uploads: every row is new
                for s in &spokes {
                    img.write_spoke(s, None);
                }
                (img, up)
            },
            |(img, mut up): (PolarImage, RadarUploads)| black_box(up.callback(&img, uniforms, UtcTime(2_500_000), None, &[35; 1024])),
            criterion::BatchSize::LargeInput,
        )
    });
    g.finish();
}

/// One revolution of the HALO20 capture at 3 183 m (no heading), as `PictureYaw` takes it:
/// its spokes in, then the match against the reference (every sector of every band).
fn swing(c: &mut Criterion) {
    use lookout::core::radar::yaw::PictureYaw;
    use lookout::core::sensors::SensorEvent;
    let capture = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/radar/navico_halo20_range_changes.pcap.gz");
    let got = lookout::core::import::import_pcap(&capture, |_| {}).expect("the HALO20 capture");
    let spokes: Vec<Spoke> = got
        .events
        .into_iter()
        .filter_map(|e| match e {
            SensorEvent::Radar(s) if (s.range_m - 3183.0).abs() < 1.0 => Some(s),
            _ => None,
        })
        .collect();
    let revolution = &spokes[spokes.len() - 2 * 2048..spokes.len() - 2048];
    let mut g = c.benchmark_group("swing");
    g.throughput(Throughput::Elements(2048));
    g.bench_function("revolution_halo20_3183m_2048_spokes", |b| {
        b.iter_batched(
            || {
                let mut yaw = PictureYaw::default();
                spokes[spokes.len() - 2048..].iter().for_each(|s| yaw.spoke(s));
                yaw.end_of_revolution();
                yaw
            },
            |mut yaw| {
                revolution.iter().for_each(|s| yaw.spoke(s));
                black_box(yaw.end_of_revolution())
            },
            criterion::BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, video, ingest, swing);
criterion_main!(benches);
