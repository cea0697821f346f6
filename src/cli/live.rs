//! `lookout live`: the engine on live sensors, headless, with its NMEA output and recording.

use anyhow::Result;
use lookout::core::session::{NavSampling, RecorderSink};
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;

#[derive(Debug, clap::Args)]
pub struct LiveArgs {
    /// Config file (TOML) naming the sources and outputs.
    pub config: PathBuf,
    /// Stop after this many seconds (default: run until interrupted).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Record every input into this voyage database.
    #[arg(long)]
    pub record: Option<PathBuf>,
}

pub fn run(a: LiveArgs) -> Result<()> {
    live(&a.config, a.seconds, a.record.as_deref())
}

fn live(config: &Path, seconds: Option<f64>, record: Option<&Path>) -> Result<()> {
    use lookout::live::{Live, LiveConfig, NmeaOutput, apply_config, live_session};
    let cfg = LiveConfig::load(config)?;
    let out = NmeaOutput::open(&cfg.outputs)?;
    let sent = out.sent.clone();
    let mut session = live_session(Live::start(&cfg)?);
    eprintln!("live: {} -> {} output(s)", session.source.names.join(", "), cfg.outputs.len());
    session.add_sink(Box::new(out));
    if let Some(p) = record {
        let started = lookout::core::sensors::UtcTime::from_chrono(chrono::Utc::now());
        let mut rec = VoyageDb::create(p)?.into_recorder("live", "live", None, started)?;
        rec.record_spokes(true);
        session.add_sink(Box::new(RecorderSink::new(rec, NavSampling::EverySecond)));
    }
    apply_config(&mut session, &cfg);
    let started = std::time::Instant::now();
    let mut last_status = std::time::Instant::now();
    while seconds.is_none_or(|s| started.elapsed().as_secs_f64() < s) {
        session.advance(0.0)?;
        if let Some(e) = session.take_failure() {
            anyhow::bail!("{e}");
        }
        if last_status.elapsed().as_secs_f64() >= 10.0 {
            last_status = std::time::Instant::now();
            let pic = session.picture();
            eprintln!(
                "live: {} events ({} dropped), {} NMEA, {} spokes, {} targets, {} AIS, {} sentences out",
                session.source.received.load(Ordering::Relaxed),
                session.source.dropped.load(Ordering::Relaxed),
                pic.input.nmea_lines,
                pic.input.spokes,
                pic.targets.targets.len(),
                pic.ais.len(),
                sent.load(Ordering::Relaxed)
            );
        }
    }
    session.finish()?;
    let pic = session.picture();
    println!(
        "live: {} NMEA lines ({} not understood), {} spokes, {} sentences sent",
        pic.input.nmea_lines,
        pic.input.nmea_errors,
        pic.input.spokes,
        sent.load(Ordering::Relaxed)
    );
    Ok(())
}
