//! Mutation fuzzing of every parser that reads outside input, from the real recordings in
//! `tests/data` as the seed corpus: NMEA lines (`nmea::parse_line`), NMEA logs
//! (`import::import_nmea_bytes`), AIS sentences (`ais::AisDecoder`), Navico spoke frames
//! (`radar::navico::parse_frame`), whole pcap captures (`capture::read_udp_from`), captures
//! carrying NMEA over TCP (`import::import_pcap_from`: TCP reassembly and lines from streams,
//! seeded with `tests/data/tcp/nmea_over_tcp.pcap`), and the radar brands' parsers: Garmin
//! spokes, reports and heartbeats (`radar::garmin`), Navico beacons and reports
//! (`radar::navico::report`), Raymarine messages and beacons (`radar::raymarine`), and the
//! datagram classifier (`radar::brand::classify`).
//! Each input is a seed with random bit flips, byte replacements, insertions, deletions,
//! truncation and splices of another seed. A panic anywhere aborts with the failing input
//! written to `fuzz-crash.bin`.
//!
//! The TCP captures come on top of the others, one after every 20 inputs, from an RNG of their
//! own.
//! The brand parsers get one more input at every spoke-frame slot, from an RNG of their own
//! too, so the first five parsers see the same inputs for a seed as before either was added.
//!
//! Run: `cargo run --release --example fuzz_inputs -- 1000000 [seed]` (the mix above), or one
//! parser at a time: `cargo run --release --example fuzz_inputs -- --only NAME 10000000 [seed]`,
//! NAME one of [`ONLY`]'s: the ones above, and the route (RTZ), scenario (TOML) and voyage
//! database readers (spoke batches, radar-fix frame images, recorded commands and faults) and
//! the nearby-ships message decoder, seeded from `tests/data/rtz`, `assets/` and real spokes.

use lookout::core::ais::AisDecoder;
use lookout::core::capture::read_udp_from;
use lookout::core::import::{import_nmea_bytes, import_pcap_from};
use lookout::core::nmea::parse_line;
use lookout::core::radar::brand::classify;
use lookout::core::radar::navico::parse_frame;
use lookout::core::radar::{garmin, navico, raymarine};
use lookout::core::sensors::UtcTime;
use rand::{Rng, SeedableRng};
use std::net::SocketAddr;
use std::path::Path;

fn data(p: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p);
    lookout::core::import::read_maybe_gzip(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn mutate(rng: &mut rand_chacha::ChaCha8Rng, seed: &[u8], other: &[u8]) -> Vec<u8> {
    let mut v = seed.to_vec();
    for _ in 0..rng.random_range(1..6) {
        match rng.random_range(0..7) {
            0 if !v.is_empty() => {
                let i = rng.random_range(0..v.len());
                v[i] ^= 1 << rng.random_range(0..8);
            }
            1 if !v.is_empty() => {
                let i = rng.random_range(0..v.len());
                v[i] = *[b',', b'*', b'$', b'!', b'\\', 0, 0xff, b'9', b'.'].get(rng.random_range(0..9)).unwrap_or(&0);
            }
            2 => {
                let i = rng.random_range(0..=v.len());
                let n = rng.random_range(1..16);
                let ins: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                v.splice(i..i, ins);
            }
            3 if !v.is_empty() => {
                let i = rng.random_range(0..v.len());
                let n = rng.random_range(1..=(v.len() - i).min(64));
                v.drain(i..i + n);
            }
            4 => {
                let n = rng.random_range(0..=v.len());
                v.truncate(n);
            }
            5 if !other.is_empty() => {
                let i = rng.random_range(0..=v.len());
                let a = rng.random_range(0..other.len());
                let b = rng.random_range(a..=other.len().min(a + 256));
                v.splice(i..i, other[a..b].iter().copied());
            }
            _ => {}
        }
    }
    v
}

/// The seed corpus: NMEA and AIS lines from the real logs, the start of the real capture, one
/// Navico spoke frame from it, and the built capture of NMEA over TCP.
struct Seeds {
    lines: Vec<Vec<u8>>,
    head: Vec<u8>,
    frame: Vec<u8>,
    tcp: Vec<u8>,
}

impl Seeds {
    fn load() -> Self {
        let mut lines: Vec<Vec<u8>> = Vec::new();
        for log in [
            "nmea/bundg_zeus_9.log",
            "nmea/gofree-merrimac.log",
            "nmea/saab-r4.log",
            "nmea/hemi.log",
            "nmea/nmea_data_sample.txt",
            "nmea/timestamped.ais",
        ] {
            lines.extend(data(log).split(|&b| b == b'\n').filter(|l| l.len() > 5).map(|l| l.to_vec()));
        }
        let pcap = data("radar/halo_and_0183.pcap.gz");
        // the capture's first 60 records, and one spoke frame from it
        let head = pcap[..pcap.len().min(120_000)].to_vec();
        let mut frame = Vec::new();
        let _ = read_udp_from(&pcap[..], Path::new("seed"), |d| {
            if frame.is_empty() && d.payload.len() == 17_160 {
                frame = d.payload;
            }
        });
        let tcp = data("tcp/nmea_over_tcp.pcap");
        Seeds { lines, head, frame, tcp }
    }
}

/// The parsers, and which of every 20 inputs goes to each; the last, [`TCP_KIND`], takes one
/// input more after every 20.
const PARSERS: [&str; 6] = [
    "parse_line",
    "import_nmea_bytes",
    "AisDecoder",
    "parse_frame",
    "read_udp_from",
    "import_pcap_from (TCP)",
];
const TCP_KIND: usize = 5;
/// Mixed into the seed for the TCP captures' own RNG.
const TCP_RNG_SALT: u64 = 0x7c9_0183;

fn parser_of(i: u64) -> usize {
    match i % 20 {
        0..=11 => 0,  // lines
        12..=14 => 1, // logs
        15..=17 => 2, // AIS
        18 => 3,      // spoke frames
        _ => 4,       // captures
    }
}

/// A mutated input for parser `kind`.
fn input_for(kind: usize, rng: &mut rand_chacha::ChaCha8Rng, seeds: &Seeds) -> Vec<u8> {
    let lines = &seeds.lines;
    let a = &lines[rng.random_range(0..lines.len())];
    let b = &lines[rng.random_range(0..lines.len())];
    match kind {
        0 | 2 => mutate(rng, a, b),
        1 => {
            let k = rng.random_range(2..30);
            let mut log = Vec::new();
            for _ in 0..k {
                let pick = rng.random_range(0..lines.len());
                log.extend(mutate(rng, &lines[pick], b));
                log.push(b'\n');
            }
            log
        }
        3 => mutate(rng, &seeds.frame, a),
        TCP_KIND => mutate(rng, &seeds.tcp, a),
        _ => mutate(rng, &seeds.head, &seeds.frame),
    }
}

/// Runs parser `kind` on `input`: how much output it made (datagrams counted for captures).
fn parse(kind: usize, input: &[u8], i: u64, ais: &mut AisDecoder, datagrams: &mut u64) -> u64 {
    match kind {
        0 => parse_line(&String::from_utf8_lossy(input)).is_ok() as u64,
        1 => import_nmea_bytes(input, Path::new("fuzz.log"), None).events.len() as u64,
        2 => ais.sentence(UtcTime(i as i64), &String::from_utf8_lossy(input)).is_some() as u64,
        3 => parse_frame(input).map(|f| f.spokes.len() as u64).unwrap_or(0),
        TCP_KIND => import_pcap_from(input, Path::new("fuzz-tcp.pcap"), |_| {}).map_or(0, |got| got.events.len() as u64),
        _ => {
            let mut k = 0;
            let _ = read_udp_from(input, Path::new("fuzz.pcap"), |_| k += 1);
            *datagrams += k;
            k
        }
    }
}

/// Seeds for the brand parsers, each a real datagram with its destination: Garmin, Navico
/// reports and beacons, Raymarine messages and beacons.
struct BrandSeeds {
    garmin: Vec<Vec<u8>>,
    /// Garmin's seeds by port (spokes, reports, heartbeats).
    garmin_by_port: [Vec<Vec<u8>>; 3],
    navico: Vec<Vec<u8>>,
    raymarine: Vec<Vec<u8>>,
    /// A status report, so that mutated spokes get as far as their samples.
    raymarine_status: Vec<Vec<u8>>,
    datagrams: Vec<(SocketAddr, Vec<u8>)>,
}

impl BrandSeeds {
    fn load() -> Self {
        let mut b = BrandSeeds {
            garmin: Vec::new(),
            garmin_by_port: Default::default(),
            navico: Vec::new(),
            raymarine: Vec::new(),
            raymarine_status: Vec::new(),
            datagrams: Vec::new(),
        };
        for capture in [
            "radar/garmin_xhd_tx_on_off.pcap.gz",
            "radar/navico_halo20_range_changes.pcap.gz",
            "radar/raymarine_quantum2_power_up_transmit.pcapng.gz",
            "radar/raymarine_e120_tx_standby.pcapng.gz",
        ] {
            let _ = read_udp_from(&data(capture)[..], Path::new(capture), |d| b.take(d.destination, d.payload));
        }
        b
    }

    /// Keeps a few datagrams of every kind (the first of each type or size).
    fn take(&mut self, to: SocketAddr, p: Vec<u8>) {
        let fresh = |v: &Vec<Vec<u8>>, p: &[u8]| v.len() < 64 && !v.iter().any(|q| q.len() == p.len() && q.get(..4) == p.get(..4));
        let port = to.port();
        let id = raymarine::message_id(&p);
        // Garmin's spokes come after many reports of other sizes: each port gets its own share
        let garmin_ports = [garmin::SPOKE_PORT, garmin::REPORT_PORT, garmin::report::HEARTBEAT_PORT];
        if let Some(k) = garmin_ports.iter().position(|gp| *gp == port) {
            let share = &mut self.garmin_by_port[k];
            if share.len() < 24 && !share.iter().any(|q: &Vec<u8>| q.len() == p.len() && q.get(..4) == p.get(..4)) {
                share.push(p.clone());
                self.garmin = self.garmin_by_port.concat();
            }
        } else if p.get(1) == Some(&navico::report::REPORT_MARK) || p.starts_with(&navico::report::BEACON) {
            if fresh(&self.navico, &p) {
                self.navico.push(p.clone());
            }
        } else if id == Some(raymarine::quantum::STATUS_ID) || id == Some(raymarine::rd::STATUS_ID) {
            self.raymarine_status.push(p.clone());
        } else if (port == raymarine::BEACON_PORT || id.is_some_and(|i| i >> 16 == 0x28 || i >> 16 == 0x01)) && fresh(&self.raymarine, &p) {
            self.raymarine.push(p.clone());
        }
        if self.datagrams.len() < 4000 && p.len() < 2000 {
            self.datagrams.push((to, p));
        }
    }
}

/// The brand parsers, in the order their inputs come round.
const BRAND_PARSERS: [&str; 4] = ["garmin", "navico reports", "raymarine", "classify"];

/// A mutated input for a brand parser: the bytes, where they were sent (for the classifier),
/// and a status report to give a Raymarine decoder first.
struct BrandInput {
    bytes: Vec<u8>,
    to: SocketAddr,
    status: Vec<u8>,
}

fn brand_input(kind: usize, rng: &mut rand_chacha::ChaCha8Rng, s: &BrandSeeds) -> BrandInput {
    let pick = |rng: &mut rand_chacha::ChaCha8Rng, v: &[Vec<u8>]| v[rng.random_range(0..v.len())].clone();
    let (seed, to) = match kind {
        0 => (pick(rng, &s.garmin), None),
        1 => (pick(rng, &s.navico), None),
        2 => (pick(rng, &s.raymarine), None),
        _ => {
            let (to, seed) = &s.datagrams[rng.random_range(0..s.datagrams.len())];
            (seed.clone(), Some(*to))
        }
    };
    let other = pick(rng, &s.garmin);
    BrandInput {
        bytes: mutate(rng, &seed, &other),
        to: to.unwrap_or_else(|| SocketAddr::from(([239, 254, 2, 0], 50100))),
        status: pick(rng, &s.raymarine_status),
    }
}

/// Runs brand parser `kind` on `input`: how much output it made.
fn brand_parse(kind: usize, input: &BrandInput) -> u64 {
    let b = &input.bytes[..];
    match kind {
        0 => {
            garmin::parse_xhd_spoke(b).is_ok() as u64
                + garmin::parse_hd_spokes(b).is_ok() as u64
                + garmin::report::parse_report(b).is_ok() as u64
                + garmin::report::parse_heartbeat(b).is_ok() as u64
        }
        1 => navico::report::parse_beacon(b).is_ok() as u64 + navico::report::parse_report(b).is_ok() as u64,
        2 => {
            let mut d = raymarine::RaymarineDecoder::new();
            let _ = d.message(&input.status);
            d.message(b).is_ok() as u64 + raymarine::parse_beacon(b).is_ok() as u64
        }
        _ => !matches!(classify(input.to, b), lookout::core::radar::brand::Classified::Unknown) as u64,
    }
}

/// Seeds for the readers of files and blobs.
struct FileSeeds {
    rtz: Vec<Vec<u8>>,
    scenarios: Vec<Vec<u8>>,
    /// A batch of real spokes as the voyage database stores it, and the same uncompressed.
    spoke_batch: Vec<u8>,
    spoke_raw: Vec<u8>,
    frame_bits: Vec<u8>,
    json: Vec<Vec<u8>>,
    nearby: Vec<u8>,
    /// The real ENC cell's updates and the first 64 kB of the cell (its DDR and first records).
    s57: Vec<Vec<u8>>,
}

impl FileSeeds {
    fn load(frame: &[u8]) -> Self {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let files = |dir: &str, ext: &str| -> Vec<Vec<u8>> {
            let mut v: Vec<(std::path::PathBuf, Vec<u8>)> = std::fs::read_dir(root.join(dir))
                .unwrap()
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == ext))
                .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
                .collect();
            v.sort();
            v.into_iter().map(|(_, b)| b).collect()
        };
        let mut rtz = files("tests/data/rtz", "rtz");
        rtz.extend(files("assets/routes", "rtz"));
        let t0 = UtcTime(1_700_000_000_000_000);
        let spokes: Vec<lookout::core::sensors::Spoke> = parse_frame(frame)
            .map(|f| f.spokes.iter().map(|s| s.to_spoke(t0)).collect())
            .unwrap_or_default();
        let spoke_batch = lookout::core::voyage::spokes::encode_spoke_batch(&spokes);
        let spoke_raw = {
            use std::io::Read;
            let mut raw = Vec::new();
            flate2::read::DeflateDecoder::new(&spoke_batch[..]).read_to_end(&mut raw).unwrap();
            raw
        };
        // a 64 × 64 radar-fix frame with a ring of echoes, packed a bit a pixel
        let frame_bits: Vec<u8> = (0..64 * 64 / 8).map(|i| if (i / 8) % 7 == 3 { 0xf0 } else { 0 }).collect();
        let json = [
            r#"{"SetRadarRange":{"range_m":5556.0}}"#,
            r#"{"PreferTalkers":{"talkers":["GN","GP"]}}"#,
            r#"{"AcknowledgeAlert":{"key":{"Gnss":"Lost"}}}"#,
            r#"{"SetGuardZone":{"zone_m":[100.0,4000.0]}}"#,
        ]
        .iter()
        .map(|s| s.as_bytes().to_vec())
        .collect();
        let nearby = lookout::core::relpos::message::NearbyShips {
            format: lookout::core::relpos::message::default_format(),
            own: lookout::core::geo::LatLon::new(37.44, 126.58),
            codes: vec![17, 4000, 123_456, 9],
        }
        .encode()
        .map(|b| b.bytes)
        .unwrap_or_default();
        let cell = root.join("assets/charts/US4MD81M/US4MD81M");
        let mut s57: Vec<Vec<u8>> = (1..=3).map(|n| std::fs::read(cell.with_extension(format!("{n:03}"))).unwrap()).collect();
        s57.push(std::fs::read(cell.with_extension("000")).unwrap()[..65_536].to_vec());
        FileSeeds {
            s57,
            rtz,
            scenarios: files("assets/scenarios", "toml"),
            spoke_batch,
            spoke_raw,
            frame_bits,
            json,
            nearby,
        }
    }
}

/// The parsers `--only` takes, by name.
const ONLY: [&str; 19] = [
    "parse_line",
    "import_nmea_bytes",
    "AisDecoder",
    "parse_frame",
    "read_udp_from",
    "import_pcap_from",
    "garmin",
    "navico_reports",
    "raymarine",
    "classify",
    "rtz",
    "scenario",
    "spoke_batch",
    "spoke_batch_layout",
    "frame_image",
    "command_json",
    "nearby_ships",
    "scenario_deep",
    "s57",
];

/// `--only NAME N [seed]`: N inputs to one parser; prints the count, the time and the peak
/// input size.
fn only(name: &str, n: u64, seed: u64) {
    let kind = ONLY.iter().position(|p| *p == name).unwrap_or_else(|| {
        eprintln!("--only {name}: expected one of {ONLY:?}");
        std::process::exit(2)
    });
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (seeds, brands) = (Seeds::load(), BrandSeeds::load());
    let files = FileSeeds::load(&seeds.frame);
    let mut ais = AisDecoder::new();
    let (mut accepted, mut datagrams, mut largest) = (0u64, 0u64, 0usize);
    let started = std::time::Instant::now();
    let pick = |rng: &mut rand_chacha::ChaCha8Rng, v: &[Vec<u8>]| v[rng.random_range(0..v.len())].clone();
    for i in 0..n {
        let produced = match kind {
            0..=5 => {
                let input = input_for(kind, &mut rng, &seeds);
                largest = largest.max(input.len());
                run_one(kind, &input, i, &mut ais, &mut datagrams)
            }
            6..=9 => {
                let input = brand_input(kind - 6, &mut rng, &brands);
                largest = largest.max(input.bytes.len());
                match std::panic::catch_unwind(|| brand_parse(kind - 6, &input)) {
                    Ok(x) => x.min(1),
                    Err(_) => crashed(name, &input.bytes),
                }
            }
            _ => {
                let input = match kind {
                    10 => {
                        let (a, b) = (pick(&mut rng, &files.rtz), pick(&mut rng, &files.rtz));
                        mutate(&mut rng, &a, &b)
                    }
                    11 | 17 => {
                        let (a, b) = (pick(&mut rng, &files.scenarios), pick(&mut rng, &files.scenarios));
                        mutate(&mut rng, &a, &b)
                    }
                    12 => mutate(&mut rng, &files.spoke_batch, &files.spoke_raw),
                    13 => mutate(&mut rng, &files.spoke_raw, &files.spoke_raw),
                    14 => mutate(&mut rng, &files.frame_bits, &files.frame_bits),
                    15 => {
                        let (a, b) = (pick(&mut rng, &files.json), pick(&mut rng, &files.json));
                        mutate(&mut rng, &a, &b)
                    }
                    16 => mutate(&mut rng, &files.nearby, &files.nearby),
                    18 => {
                        let (a, b) = (pick(&mut rng, &files.s57), pick(&mut rng, &files.s57));
                        mutate(&mut rng, &a, &b)
                    }
                    _ => unreachable!("every name has its input"),
                };
                largest = largest.max(input.len());
                // a frame's stated size: mostly the seed's, sometimes anything
                let (w, h) = if rng.random_bool(0.5) {
                    (64, 64)
                } else {
                    (rng.random_range(0..200usize), rng.random_range(0..200usize))
                };
                match std::panic::catch_unwind(|| file_parse(kind, &input, w, h)) {
                    Ok(x) => x.min(1),
                    Err(_) => crashed(name, &input),
                }
            }
        };
        accepted += produced;
    }
    // the process's peak resident memory: bounded whatever the inputs
    let peak = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM"))
                .map(|l| l.split_whitespace().nth(1).unwrap_or("?").to_string())
        })
        .unwrap_or_else(|| "?".into());
    println!(
        "{name}: {n} inputs in {:.1} s, no panic; {accepted} produced output; largest input {largest} B; peak memory {peak} kB",
        started.elapsed().as_secs_f64()
    );
}

/// Runs one of the file and blob readers (`ONLY[10..]`); `w`, `h` are a frame's stated size.
fn file_parse(kind: usize, input: &[u8], w: usize, h: usize) -> u64 {
    let text = || String::from_utf8_lossy(input).into_owned();
    match kind {
        10 => lookout::core::route::parse_rtz(&text(), Path::new("fuzz.rtz")).is_ok() as u64,
        // the TOML and its fields (the files it names are not found: loading a coastline takes
        // 0.1 s, which `scenario_deep` pays)
        11 => lookout::core::sim::Scenario::parse(&text(), Path::new("/nonexistent/fuzz.toml")).is_ok() as u64,
        // beside the real scenarios, so that the route and coast files they name are found
        17 => lookout::core::sim::Scenario::parse(&text(), &Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fuzz.toml")).is_ok() as u64,
        12 => lookout::core::voyage::spokes::decode_spoke_batch(UtcTime(0), input).is_ok() as u64,
        13 => {
            let blob = {
                use std::io::Write;
                let mut z = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::fast());
                z.write_all(input).unwrap();
                z.finish().unwrap()
            };
            lookout::core::voyage::spokes::decode_spoke_batch(UtcTime(0), &blob).is_ok() as u64
        }
        14 => lookout::core::fix::image::BinaryImage::from_bytes(w, h, input, "fuzz frame").is_ok() as u64,
        15 => {
            serde_json::from_slice::<lookout::core::sensors::Command>(input).is_ok() as u64
                + serde_json::from_slice::<lookout::core::truth::GnssFault>(input).is_ok() as u64
        }
        16 => {
            let bits = lookout::core::relpos::message::Bits {
                len: input.len() * 8 - (w % 8).min(input.len() * 8),
                bytes: input.to_vec(),
            };
            lookout::core::relpos::message::NearbyShips::decode(&bits).is_ok() as u64
        }
        // the ENC record layer, the S-57 records and updates, and every feature's geometry
        18 => {
            use lookout::core::enc::{iso8211, s57};
            let records = iso8211::read(input);
            let mut ds = s57::Dataset {
                info: s57::DatasetInfo::of(&records).unwrap_or_default(),
                ..Default::default()
            };
            let _ = ds.apply(&records);
            ds.features.values().filter(|f| ds.geometry(f).is_ok()).count().min(1) as u64
        }
        _ => unreachable!("every name has its parser"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("--only") {
        let name = args.get(2).map(String::as_str).unwrap_or("");
        let n: u64 = args.get(3).and_then(|v| v.parse().ok()).unwrap_or(100_000);
        let seed: u64 = args.get(4).and_then(|v| v.parse().ok()).unwrap_or(2026);
        return only(name, n, seed);
    }
    let n: u64 = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(2026);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut tcp_rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ TCP_RNG_SALT);
    let mut brand_rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_b4a2d);
    let (seeds, brand_seeds) = (Seeds::load(), BrandSeeds::load());
    let started = std::time::Instant::now();
    let mut ais = AisDecoder::new();
    let (mut by_kind, mut by_brand, mut accepted, mut datagrams) = ([0u64; 6], [0u64; 4], 0u64, 0u64);
    for i in 0..n {
        let kind = parser_of(i);
        let input = input_for(kind, &mut rng, &seeds);
        accepted += run_one(kind, &input, i, &mut ais, &mut datagrams);
        by_kind[kind] += 1;
        if i % 20 == 19 {
            let input = input_for(TCP_KIND, &mut tcp_rng, &seeds);
            accepted += run_one(TCP_KIND, &input, i, &mut ais, &mut datagrams);
            by_kind[TCP_KIND] += 1;
        }
        if kind == 3 {
            let b = (i / 20) as usize % BRAND_PARSERS.len();
            by_brand[b] += 1;
            let input = brand_input(b, &mut brand_rng, &brand_seeds);
            match std::panic::catch_unwind(|| brand_parse(b, &input)) {
                Ok(x) => accepted += x.min(1),
                Err(_) => crashed(BRAND_PARSERS[b], &input.bytes),
            }
        }
    }
    println!(
        "{n} inputs in {:.1} s, no panic: {} lines, {} logs, {} AIS sentences, {} spoke frames, {} captures ({datagrams} datagrams read from them), {} TCP captures, and {} Garmin, {} Navico report, {} Raymarine, {} classifier inputs; {accepted} produced output",
        started.elapsed().as_secs_f64(),
        by_kind[0],
        by_kind[1],
        by_kind[2],
        by_kind[3],
        by_kind[4],
        by_kind[TCP_KIND],
        by_brand[0],
        by_brand[1],
        by_brand[2],
        by_brand[3],
    );
}

/// Runs one input (1 when it produced output); a panic ends the run with the input written to
/// `fuzz-crash.bin`.
fn run_one(kind: usize, input: &[u8], i: u64, ais: &mut AisDecoder, datagrams: &mut u64) -> u64 {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(kind, input, i, ais, datagrams))) {
        Ok(x) => x.min(1),
        Err(_) => crashed(PARSERS[kind], input),
    }
}

/// Ends the run: the failing input goes to `fuzz-crash.bin`.
fn crashed(parser: &str, input: &[u8]) -> ! {
    std::fs::write("fuzz-crash.bin", input).ok();
    eprintln!("{parser}: input written to fuzz-crash.bin");
    std::process::exit(1);
}
