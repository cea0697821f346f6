//! Shared fixtures.

use std::path::PathBuf;
use std::process::Command;

/// The real NMEA logs of `tests/data/nmea` (licence and read-me files left out, gzip opened),
/// as (file name, text), by name.
pub fn real_nmea_logs() -> Vec<(String, String)> {
    let dir = root().join("tests/data/nmea");
    let mut logs: Vec<(String, String)> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|path| {
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            let other = name.starts_with("LICENSE") || name.starts_with("COPYING") || name.ends_with(".md");
            (!other).then(|| {
                let bytes = lookout::core::import::read_maybe_gzip(&path).unwrap_or_else(|e| panic!("{e}"));
                (name, String::from_utf8_lossy(&bytes).into_owned())
            })
        })
        .collect();
    logs.sort();
    logs
}

/// One line of a log with the time it is fed at: the log's own time of day from its fixes
/// (2020-01-01 until a fix gives a date), never going back.
pub struct TimedLine {
    pub time: lookout::core::sensors::UtcTime,
    pub line: String,
    /// A fix sentence with a position.
    pub is_fix: bool,
}

pub fn timed_lines(text: &str) -> Vec<TimedLine> {
    use lookout::core::nmea::{NmeaData, parse_line};
    use lookout::core::sensors::UtcTime;
    let mut t = UtcTime::parse_iso("2020-01-01T00:00:00Z").unwrap();
    text.lines()
        .map(|line| {
            let mut is_fix = false;
            if let Ok(p) = parse_line(line) {
                if let NmeaData::Fix(f) = &p.data {
                    is_fix = f.position.is_some();
                    if let Some(tod) = f.time_of_day_s {
                        let ft = UtcTime::from_seconds(f.date_days.unwrap_or(18262) as f64 * 86400.0 + tod);
                        if ft > t {
                            t = ft;
                        }
                    }
                }
            }
            TimedLine {
                time: t,
                line: line.to_string(),
                is_fix,
            }
        })
        .collect()
}

/// The `lookout` command as a user runs it, with `args`.
pub fn lookout_command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lookout"));
    c.args(args);
    c
}

/// Runs `lookout` with `args` to its end: exit status (−1 when killed), stdout, stderr.
pub fn lookout(args: &[&str]) -> (i32, String, String) {
    let out = lookout_command(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn demo_scenario() -> PathBuf {
    root().join("assets/scenarios/incheon_deokjeokdo.toml")
}

/// A scratch folder holding a copy of the demo scenario with one text replaced, so a test can
/// break one thing and leave the rest valid. Relative paths in it point back to the assets.
pub fn broken_scenario(dir: &std::path::Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(demo_scenario()).unwrap();
    assert!(text.contains(from), "fixture text '{from}' not in the scenario");
    let assets = root().join("assets");
    let text = text
        .replace(from, to)
        .replace("../routes/", &format!("{}/routes/", assets.display()))
        .replace("../coast/", &format!("{}/coast/", assets.display()))
        .replace("../tides/", &format!("{}/tides/", assets.display()));
    let p = dir.join("broken.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// An AIS type 1 position report (class A) as a whole !AIVDM sentence.
pub fn ais_type1(mmsi: u32, lat_deg: f64, lon_deg: f64, sog_kn: f64, cog_deg: f64, heading_deg: u32) -> String {
    let mut bits: Vec<u8> = Vec::new();
    let mut put = |v: i64, n: usize| {
        for i in (0..n).rev() {
            bits.push(((v >> i) & 1) as u8);
        }
    };
    put(1, 6);
    put(0, 2);
    put(mmsi as i64, 30);
    put(0, 4);
    put(0, 8);
    put((sog_kn * 10.0).round() as i64, 10);
    put(1, 1);
    put((lon_deg * 600_000.0).round() as i64, 28);
    put((lat_deg * 600_000.0).round() as i64, 27);
    put((cog_deg * 10.0).round() as i64, 12);
    put(heading_deg as i64, 9);
    put(30, 6);
    put(0, 2);
    put(0, 3);
    put(0, 1);
    put(0, 19);
    let payload: String = bits
        .chunks(6)
        .map(|c| {
            let v = c.iter().fold(0u8, |a, b| a << 1 | b) << (6 - c.len());
            (if v < 40 { v + 48 } else { v + 56 }) as char
        })
        .collect();
    let body = format!("AIVDM,1,1,,A,{payload},0");
    format!("!{body}*{:02X}", lookout::core::nmea::checksum(&body))
}

/// A sink that keeps the ground truth a drill hands it (tests compare with it).
#[derive(Clone, Default)]
pub struct TruthLog(std::sync::Arc<std::sync::Mutex<Vec<lookout::core::truth::TruthSample>>>);

impl TruthLog {
    /// The truth collected so far.
    pub fn take(&self) -> Vec<lookout::core::truth::TruthSample> {
        std::mem::take(&mut self.0.lock().unwrap())
    }
}

impl lookout::core::session::Sink for TruthLog {
    fn name(&self) -> &'static str {
        "truth log"
    }
    fn event(&mut self, _: &lookout::core::sensors::SensorEvent, _: &lookout::core::engine::Changes<'_>) -> anyhow::Result<()> {
        Ok(())
    }
    fn truth(&mut self, s: &lookout::core::truth::TruthSample) -> anyhow::Result<()> {
        self.0.lock().unwrap().push(s.clone());
        Ok(())
    }
}

/// The real Navico HALO capture with its NMEA, imported into a voyage database in `dir`, opened
/// for replay.
pub fn halo_replay(dir: &std::path::Path) -> lookout::core::replay::Replay {
    let file = dir.join("halo.db");
    let got = lookout::core::import::import_pcap(&root().join("tests/data/radar/halo_and_0183.pcap.gz"), |_| {}).unwrap();
    let mut db = lookout::core::voyage::VoyageDb::create(&file).unwrap();
    lookout::core::import::write_voyage(&mut db, "halo", &got, |_, _| {}).unwrap();
    drop(db);
    lookout::core::replay::Replay::open(&file, None).unwrap()
}
