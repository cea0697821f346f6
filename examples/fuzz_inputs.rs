//! Mutation fuzzing of every parser that reads outside input, from the real recordings in
//! `tests/data` as the seed corpus: NMEA lines (`nmea::parse_line`), NMEA logs
//! (`import::import_nmea_bytes`), AIS sentences (`ais::AisDecoder`), Navico spoke frames
//! (`radar::navico::parse_frame`), whole pcap captures (`capture::read_udp_from`) and captures
//! carrying NMEA over TCP (`import::import_pcap_from`: TCP reassembly and lines from streams,
//! seeded with `tests/data/tcp/nmea_over_tcp.pcap`). Each input is a seed with random bit
//! flips, byte replacements, insertions, deletions, truncation and splices of another seed. A
//! panic anywhere aborts with the failing input written to `fuzz-crash.bin`.
//!
//! The TCP captures come on top of the others, one after every 20 inputs, from an RNG of their
//! own: the other parsers see the same inputs for a seed as before they were added.
//!
//! Run: `cargo run --release --example fuzz_inputs -- 1000000 [seed]`

use lookout::core::ais::AisDecoder;
use lookout::core::capture::read_udp_from;
use lookout::core::import::{import_nmea_bytes, import_pcap_from};
use lookout::core::nmea::parse_line;
use lookout::core::radar::navico::parse_frame;
use lookout::core::sensors::UtcTime;
use rand::{Rng, SeedableRng};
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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u64 = args.get(1).and_then(|v| v.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args.get(2).and_then(|v| v.parse().ok()).unwrap_or(2026);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut tcp_rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ TCP_RNG_SALT);
    let seeds = Seeds::load();
    let started = std::time::Instant::now();
    let mut ais = AisDecoder::new();
    let (mut by_kind, mut accepted, mut datagrams) = ([0u64; 6], 0u64, 0u64);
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
    }
    println!(
        "{n} inputs in {:.1} s, no panic: {} lines, {} logs, {} AIS sentences, {} spoke frames, {} captures ({datagrams} datagrams read from them), and {} TCP captures; {accepted} produced output",
        started.elapsed().as_secs_f64(),
        by_kind[0],
        by_kind[1],
        by_kind[2],
        by_kind[3],
        by_kind[4],
        by_kind[TCP_KIND]
    );
}

/// Runs one input (1 when it produced output); a panic ends the run with the input written to
/// `fuzz-crash.bin`.
fn run_one(kind: usize, input: &[u8], i: u64, ais: &mut AisDecoder, datagrams: &mut u64) -> u64 {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(kind, input, i, ais, datagrams))) {
        Ok(x) => x.min(1),
        Err(_) => {
            std::fs::write("fuzz-crash.bin", input).ok();
            eprintln!("{}: input written to fuzz-crash.bin", PARSERS[kind]);
            std::process::exit(1);
        }
    }
}
