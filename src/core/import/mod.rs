//! Real recordings into Lookout's input events: NMEA 0183 logs and network captures.
//!
//! # Brief overview
//! [`import_nmea_log`] reads a log of NMEA 0183 sentences (plain or gzip; several talkers;
//! comments and blank lines allowed) and gives every good line a receive time: from its
//! TAG block (`\c:…\`, IEC 61162-450 / NMEA 4) when it has one, otherwise from the times the
//! sentences themselves carry (RMC date and time, ZDA, GGA/GLL time of day once the date is
//! known, Gatehouse `$PGHP`), spread evenly over the lines between two such times.
//! [`import_pcap`] reads a pcap/pcapng capture ([`crate::core::capture`]) and takes from its UDP
//! datagrams the NMEA lines (plain, TAG-blocked or IEC 61162-450 `UdPbC`) and the radar spokes
//! of a Navico, Garmin or Raymarine radar ([`crate::core::radar::brand`]), each at its capture
//! time, naming the radar from its reports and beacons; and from its TCP streams the NMEA lines
//! (`tcp_lines`), each at the time of the segment that completed it.
//!
//! Either way the result is [`Imported`]: the events in time order, as the engine would have
//! received them, and an [`ImportReport`] that counts every sentence type, every radar
//! revolution and everything skipped, naming file and line of the first bad lines (and brand,
//! time and byte offset of the first unreadable spokes). A bad line
//! is skipped and counted; it never stops the import or loses a good line.
//! [`write_voyage`] stores an import as a voyage (kind `import`) for `lookout replay`.

mod nmea_log;
mod pcap;
mod radar;
mod recording;
mod tcp_lines;
mod to_voyage;

pub use nmea_log::{import_nmea_bytes, import_nmea_log};
pub use pcap::{import_pcap, import_pcap_from};
pub use radar::QUOTED_RADAR_ERRORS;
pub use recording::{ImportProgress, RecordingKind, kind_of, open_as_voyage, voyage_beside};
pub use tcp_lines::MAX_TCP_LINE_BYTES;
pub use to_voyage::write_voyage;

use crate::core::capture::{CaptureError, CaptureStats, TcpHole};
use crate::core::radar::brand::RadarBrand;
use crate::core::sensors::{SensorEvent, UtcTime};
use crate::core::voyage::VoyageError;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Bad lines quoted in the report (the rest are only counted).
pub const QUOTED_BAD_LINES: usize = 20;
/// Spacing given to the lines of a log that carries no time at all.
pub const UNTIMED_LINE_SPACING_S: f64 = 0.1;

#[derive(Debug, Error)]
pub enum ImportError {
    #[error("{file}: cannot read: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Capture(#[from] CaptureError),
    #[error("{file}: nothing to import: {why}")]
    Empty { file: PathBuf, why: String },
    #[error(transparent)]
    Voyage(#[from] VoyageError),
}

/// Where the receive times came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeSource {
    /// Every timed line had a TAG block time.
    TagBlocks,
    /// From RMC/ZDA/GGA/GLL/PGHP times inside the log.
    Sentences,
    /// From the capture's packet times.
    Capture,
    /// The log has no time: lines are spaced [`UNTIMED_LINE_SPACING_S`] from the given start.
    None,
}

impl TimeSource {
    /// In the words of the import summary.
    pub fn described(self) -> &'static str {
        match self {
            TimeSource::TagBlocks => "the TAG blocks",
            TimeSource::Sentences => "the sentences' own times (RMC, ZDA, GGA, GLL, PGHP), spread over the lines between",
            TimeSource::Capture => "the capture's packet times",
            TimeSource::None => "nowhere (the log carries no time): lines spaced evenly from the start",
        }
    }
}

/// What an import found.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportReport {
    pub file: PathBuf,
    /// Good sentences per address field (`GPRMC`, `AIVDM` …).
    pub sentences: BTreeMap<String, u64>,
    /// Lines that are not sentences or fail their checksum.
    pub bad_lines: u64,
    /// The first [`QUOTED_BAD_LINES`] of them, as `file:line: why`.
    pub first_bad: Vec<String>,
    /// Comment (`#`) and blank lines skipped.
    pub comments: u64,
    pub time_source: TimeSource,
    /// Times that went backwards and were not used, and similar notes.
    pub time_notes: Vec<String>,
    /// The radar the spokes came from: brand, and model as far as its reports say.
    pub radar: Option<RadarBrand>,
    /// Radar spokes imported.
    pub spokes: u64,
    pub spokes_with_heading: u64,
    /// Spokes in one revolution of the radar (2048 Navico, 1440 Garmin xHD, 250 Quantum …).
    pub spokes_per_rev: Option<u16>,
    /// Spoke counts from one angle wrap to the next; those of `spokes_per_rev` spokes are
    /// whole revolutions ([`ImportReport::whole_revolutions`]).
    pub revolution_spokes: Vec<u64>,
    /// The nearest and farthest extent (distance of the last sample) of the spokes, metres.
    pub spoke_extent_m: Option<(f32, f32)>,
    /// Where the spokes came from (the capture's radar data address).
    pub radar_source: Option<String>,
    /// Spokes (or spoke lines, or whole spoke datagrams) that could not be read.
    pub radar_errors: u64,
    /// The first [`QUOTED_RADAR_ERRORS`] of them, as `brand spoke at T s: why (offset N)`.
    pub first_radar_errors: Vec<String>,
    /// Spoke datagrams from other radar addresses (a second range or radar), not imported.
    pub other_radar_frames: u64,
    /// Datagrams that were neither NMEA nor spokes, by destination.
    pub other_datagrams: BTreeMap<String, u64>,
    /// TCP flows that carried bytes and gave at least one good sentence.
    pub tcp_nmea_flows: u64,
    /// TCP flows that carried bytes but no good sentence (JSON, HTTP, TLS …): not NMEA.
    pub tcp_flows_without_nmea: u64,
    /// Lines in those flows that looked like NMEA and were not; not counted as bad lines.
    pub tcp_lines_in_flows_without_nmea: u64,
    /// The first [`QUOTED_BAD_LINES`] holes in TCP streams (all are counted in `capture.tcp`).
    pub tcp_holes: Vec<TcpHole>,
    pub capture: Option<CaptureStats>,
    /// Where a log cut short stopped being readable (its gzip stream broke off).
    pub stopped_early: Option<String>,
    pub first: Option<UtcTime>,
    pub last: Option<UtcTime>,
}

impl ImportReport {
    fn new(file: &Path, time_source: TimeSource) -> Self {
        Self {
            file: file.to_path_buf(),
            sentences: BTreeMap::new(),
            bad_lines: 0,
            first_bad: Vec::new(),
            comments: 0,
            time_source,
            time_notes: Vec::new(),
            radar: None,
            spokes: 0,
            spokes_with_heading: 0,
            spokes_per_rev: None,
            revolution_spokes: Vec::new(),
            spoke_extent_m: None,
            radar_source: None,
            radar_errors: 0,
            first_radar_errors: Vec::new(),
            other_radar_frames: 0,
            other_datagrams: BTreeMap::new(),
            tcp_nmea_flows: 0,
            tcp_flows_without_nmea: 0,
            tcp_lines_in_flows_without_nmea: 0,
            tcp_holes: Vec::new(),
            capture: None,
            stopped_early: None,
            first: None,
            last: None,
        }
    }

    fn bad(&mut self, line_no: usize, why: impl std::fmt::Display) {
        self.bad_lines += 1;
        if self.first_bad.len() < QUOTED_BAD_LINES {
            self.first_bad.push(format!("{}:{line_no}: {why}", self.file.display()));
        }
    }

    /// Good sentences in all.
    pub fn sentence_count(&self) -> u64 {
        self.sentences.values().sum()
    }

    /// Revolutions with every spoke, from one angle wrap to the next.
    pub fn whole_revolutions(&self) -> usize {
        let per_rev = self.spokes_per_rev.unwrap_or(0) as u64;
        self.revolution_spokes.iter().filter(|&&n| n == per_rev).count()
    }

    /// A few lines for the terminal.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let span = match (self.first, self.last) {
            (Some(a), Some(b)) => format!("{} … {} ({:.1} s)", a, b, b.seconds_since(a)),
            _ => "no events".into(),
        };
        s += &format!("{}: {span}\n", self.file.display());
        let types: Vec<String> = self.sentences.iter().map(|(k, v)| format!("{k} {v}")).collect();
        s += &format!("  {} sentences: {}\n", self.sentence_count(), types.join(", "));
        s += &format!("  times from {}\n", self.time_source.described());
        for n in &self.time_notes {
            s += &format!("  note: {n}\n");
        }
        if self.bad_lines > 0 {
            s += &format!("  {} bad lines skipped, the first:\n", self.bad_lines);
            for b in self.first_bad.iter().take(5) {
                s += &format!("    {b}\n");
            }
        }
        if let Some(e) = &self.stopped_early {
            s += &format!("  warning: {e}\n");
        }
        if self.spokes > 0 || self.radar_errors > 0 {
            s += &self.radar_summary();
        }
        if let Some(c) = &self.capture {
            s += &format!(
                "  capture: {} packets, {} UDP datagrams ({} reassembled from fragments), {} not UDP, {} undecodable, {} incomplete fragment sets\n",
                c.packets, c.udp_datagrams, c.reassembled, c.not_udp, c.undecodable, c.incomplete_fragments
            );
            if c.tcp.segments > 0 {
                s += &format!("  {}\n", self.tcp_summary(&c.tcp));
            }
            if c.damaged_records > 0 {
                s += &format!(
                    "  warning: {} skipped ({} bytes); reading went on at the next whole record. The first:\n",
                    plural(c.damaged_records, "damaged record"),
                    c.skipped_bytes
                );
                for d in &c.first_damage {
                    s += &format!("    {}: {d}\n", self.file.display());
                }
            }
            if let Some(e) = &c.stopped_early {
                s += &format!("  warning: {e}\n");
            }
        }
        s
    }

    /// One line on the capture's TCP streams: flows, bytes, what was dropped, and the holes.
    fn tcp_summary(&self, t: &crate::core::capture::TcpStats) -> String {
        let mut s = format!(
            "TCP: {}, {} with data ({} with NMEA, {} without), {} bytes, {} dropped, {} out of order",
            plural(t.segments, "segment"),
            plural(self.tcp_nmea_flows + self.tcp_flows_without_nmea, "flow"),
            self.tcp_nmea_flows,
            self.tcp_flows_without_nmea,
            t.bytes_delivered,
            plural(t.retransmitted_segments, "retransmitted segment"),
            t.out_of_order_segments,
        );
        s += &format!(", {} of {} bytes", plural(t.holes, "hole"), t.hole_bytes);
        if !self.tcp_holes.is_empty() {
            let named: Vec<String> = self
                .tcp_holes
                .iter()
                .take(5)
                .map(|h| {
                    let at = self
                        .first
                        .map_or(h.time.to_string(), |f| format!("{:.1} s", h.time.0.saturating_sub(f.0) as f64 * 1e-6));
                    if t.holes == 1 {
                        format!("{} → {} at {at}", h.source, h.destination)
                    } else {
                        format!("{} bytes, {} → {} at {at}", h.bytes, h.source, h.destination)
                    }
                })
                .collect();
            let more = if t.holes > 5 { "; …" } else { "" };
            s += &format!(" ({}{more})", named.join("; "));
        }
        if self.tcp_lines_in_flows_without_nmea > 0 {
            s += &format!(
                "; {} NMEA-looking lines in flows without NMEA not counted as bad",
                self.tcp_lines_in_flows_without_nmea
            );
        }
        s
    }
}

/// `n thing` or `n things`.
fn plural(n: u64, thing: &str) -> String {
    if n == 1 { format!("1 {thing}") } else { format!("{n} {thing}s") }
}

impl ImportReport {
    /// The radar's lines of [`ImportReport::summary`]: brand, spokes, revolutions, errors.
    fn radar_summary(&self) -> String {
        let radar = self.radar.map_or("radar".to_string(), |r| r.display_name());
        let per_rev = self.spokes_per_rev.unwrap_or(0);
        let whole = self.whole_revolutions();
        let mut s = format!(
            "  {radar}: {} radar spokes from {} ({} with heading), {whole} whole revolutions of [{per_rev}] spokes",
            self.spokes,
            self.radar_source.as_deref().unwrap_or("?"),
            self.spokes_with_heading,
        );
        let mut partial: Vec<u64> = self.revolution_spokes.iter().copied().filter(|&n| n != per_rev as u64).collect();
        if !partial.is_empty() {
            partial.dedup();
            s += &format!(" (and wrap to wrap {partial:?} with spokes missing)");
        }
        match self.spoke_extent_m {
            Some((near, far)) if near == far => s += &format!(", extent {near:.0} m"),
            Some((near, far)) => s += &format!(", extents {near:.0} … {far:.0} m"),
            None => {}
        }
        if self.radar_errors > 0 {
            s += &format!(", {} unreadable spokes, the first:", self.radar_errors);
            for e in self.first_radar_errors.iter().take(5) {
                s += &format!("\n    {e}");
            }
        }
        if self.other_radar_frames > 0 {
            s += &format!("\n  {} spoke datagrams to other addresses not imported", self.other_radar_frames);
        }
        s + "\n"
    }
}

/// An import: events in time order and what was found.
#[derive(Debug, Clone)]
pub struct Imported {
    pub events: Vec<SensorEvent>,
    pub report: ImportReport,
}

/// A file's bytes, gunzipped when it is gzip (every member of it); a gzip stream that breaks
/// off is an error here (see [`read_to_break`] to keep what came before the break).
pub fn read_maybe_gzip(path: &Path) -> Result<Vec<u8>, ImportError> {
    match read_to_break(path)? {
        (bytes, None) => Ok(bytes),
        (_, Some(why)) => Err(ImportError::Io {
            file: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, why),
        }),
    }
}

/// A file's bytes, gunzipped when it is gzip, and where the gzip stream broke off when it did:
/// everything decoded before the break is kept (a log cut short in a copy or by a full disk is
/// still a log up to there).
pub fn read_to_break(path: &Path) -> Result<(Vec<u8>, Option<String>), ImportError> {
    let io = |source| ImportError::Io {
        file: path.to_path_buf(),
        source,
    };
    let bytes = std::fs::read(path).map_err(io)?;
    if !bytes.starts_with(&[0x1f, 0x8b]) {
        return Ok((bytes, None));
    }
    let mut out = Vec::new();
    // read_to_end keeps the bytes read before an error
    let broken = flate2::read::MultiGzDecoder::new(&bytes[..]).read_to_end(&mut out).err().map(|e| {
        format!(
            "{}: the gzip stream breaks off after {} decoded bytes ({e}); the lines before it were read",
            path.display(),
            out.len()
        )
    });
    Ok((out, broken))
}

#[cfg(test)]
mod tests;
