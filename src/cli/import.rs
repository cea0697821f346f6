//! `lookout import`: a real recording (a capture or an NMEA log) into a voyage database.

use super::{progress, progress_bar, progress_end};
use anyhow::Result;
use lookout::core::voyage::VoyageDb;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct ImportArgs {
    /// pcap or pcapng capture (optionally .gz): radar spokes (Navico BR24/3G/4G/HALO, Garmin xHD/HD, Raymarine Quantum/RD) and NMEA on UDP.
    #[arg(long, conflicts_with = "nmea", required_unless_present = "nmea")]
    pub pcap: Option<PathBuf>,
    /// NMEA 0183 log (optionally .gz), with or without TAG-block times.
    #[arg(long)]
    pub nmea: Option<PathBuf>,
    /// Voyage database to write; a new voyage is added if it exists.
    #[arg(long)]
    pub out: PathBuf,
    /// For a log with times of day but no date, or no time at all: when it starts (ISO 8601: a
    /// date such as 2024-06-01, or a date and time).
    #[arg(long)]
    pub start: Option<String>,
    /// Voyage name (default: the file name).
    #[arg(long)]
    pub name: Option<String>,
}

pub fn run(a: ImportArgs) -> Result<()> {
    import(a.pcap.as_deref(), a.nmea.as_deref(), &a.out, a.start.as_deref(), a.name)
}

fn import(pcap: Option<&Path>, nmea: Option<&Path>, out: &Path, start: Option<&str>, name: Option<String>) -> Result<()> {
    use lookout::core::import::{import_nmea_log, import_pcap, write_voyage};
    let start = match start {
        Some(s) => Some(
            lookout::core::sensors::UtcTime::parse_iso(s)
                .ok_or_else(|| anyhow::anyhow!("--start '{s}': expected an ISO 8601 date or time such as 2024-06-01 or 2024-06-01T08:00:00Z"))?,
        ),
        None => None,
    };
    let (file, imported) = match (pcap, nmea) {
        (Some(p), _) => (p, import_pcap(p, |n| progress(format_args!("reading {}: {n} datagrams", p.display())))?),
        (None, Some(n)) => (n, import_nmea_log(n, start)?),
        (None, None) => anyhow::bail!("give --pcap F or --nmea F"),
    };
    progress(format_args!(""));
    let name = name.unwrap_or_else(|| file.file_name().map(|f| f.to_string_lossy().to_string()).unwrap_or_default());
    let mut db = VoyageDb::create(out)?;
    let id = write_voyage(&mut db, &name, &imported, |done, total| progress_bar("writing", done, total))?;
    progress_end();
    print!("{}", imported.report.summary());
    println!("voyage {id}: {} events -> {}", imported.events.len(), out.display());
    Ok(())
}
