//! Real recordings into Lookout's input events: NMEA 0183 logs and network captures.
//!
//! # Brief overview
//! [`import_nmea_log`] reads a log of NMEA 0183 sentences (plain or gzip; several talkers;
//! comments and blank lines allowed) and gives every good line a receive time: from its
//! TAG block (`\c:…\`, IEC 61162-450 / NMEA 4) when it has one, otherwise from the times the
//! sentences themselves carry (RMC date and time, ZDA, GGA/GLL time of day once the date is
//! known, Gatehouse `$PGHP`), spread evenly over the lines between two such times.
//! [`import_pcap`] reads a pcap/pcapng capture ([`crate::core::capture`]) and takes from its UDP
//! datagrams the NMEA lines (plain, TAG-blocked or IEC 61162-450 `UdPbC`) and the Navico radar
//! spokes ([`crate::core::radar::navico`]), each at its capture time.
//!
//! Either way the result is [`Imported`]: the events in time order, as the engine would have
//! received them, and an [`ImportReport`] that counts every sentence type, every radar
//! revolution and everything skipped, naming file and line of the first bad lines. A bad line
//! is skipped and counted; it never stops the import or loses a good line.
//! [`write_voyage`] stores an import as a voyage (kind `import`) for `lookout replay`.

use crate::core::capture::{self, CaptureError, CaptureStats, UdpDatagram};
use crate::core::nmea::{NmeaData, parse_line, sentence_address};
use crate::core::radar::navico;
use crate::core::sensors::{SensorEvent, UtcTime};
use crate::core::voyage::{VoyageDb, VoyageError};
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
    /// Radar spokes imported.
    pub spokes: u64,
    pub spokes_with_heading: u64,
    /// Whole revolutions (from one angle wrap to the next) and their spoke counts.
    pub revolution_spokes: Vec<u64>,
    /// Where the spokes came from (the capture's radar data address).
    pub radar_source: Option<String>,
    /// Spoke lines that could not be read.
    pub radar_errors: u64,
    /// Spoke frames from other radar addresses (a second range or radar), not imported.
    pub other_radar_frames: u64,
    /// Datagrams that were neither NMEA nor spokes, by destination.
    pub other_datagrams: BTreeMap<String, u64>,
    pub capture: Option<CaptureStats>,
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
            spokes: 0,
            spokes_with_heading: 0,
            revolution_spokes: Vec::new(),
            radar_source: None,
            radar_errors: 0,
            other_radar_frames: 0,
            other_datagrams: BTreeMap::new(),
            capture: None,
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
        s += &format!("  times from {:?}\n", self.time_source);
        for n in &self.time_notes {
            s += &format!("  note: {n}\n");
        }
        if self.bad_lines > 0 {
            s += &format!("  {} bad lines skipped, the first:\n", self.bad_lines);
            for b in self.first_bad.iter().take(5) {
                s += &format!("    {b}\n");
            }
        }
        if self.spokes > 0 {
            s += &format!(
                "  {} radar spokes from {} ({} with heading), {} whole revolutions of {:?} spokes",
                self.spokes,
                self.radar_source.as_deref().unwrap_or("?"),
                self.spokes_with_heading,
                self.revolution_spokes.len(),
                {
                    let mut r = self.revolution_spokes.clone();
                    r.dedup();
                    r
                }
            );
            if self.radar_errors > 0 {
                s += &format!(", {} unreadable spoke lines", self.radar_errors);
            }
            s += "\n";
        }
        if let Some(c) = &self.capture {
            s += &format!(
                "  capture: {} packets, {} UDP datagrams ({} reassembled from fragments), {} not UDP, {} undecodable, {} incomplete fragment sets\n",
                c.packets, c.udp_datagrams, c.reassembled, c.not_udp, c.undecodable, c.incomplete_fragments
            );
            if let Some(e) = &c.stopped_early {
                s += &format!("  warning: {e}\n");
            }
        }
        s
    }
}

/// An import: events in time order and what was found.
#[derive(Debug, Clone)]
pub struct Imported {
    pub events: Vec<SensorEvent>,
    pub report: ImportReport,
}

/// A file's bytes, gunzipped when it is gzip (every member of it).
pub fn read_maybe_gzip(path: &Path) -> Result<Vec<u8>, ImportError> {
    let io = |source| ImportError::Io {
        file: path.to_path_buf(),
        source,
    };
    let bytes = std::fs::read(path).map_err(io)?;
    if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::new();
        flate2::read::MultiGzDecoder::new(&bytes[..]).read_to_end(&mut out).map_err(io)?;
        Ok(out)
    } else {
        Ok(bytes)
    }
}

/// Imports an NMEA 0183 log. `start` times a log that carries no time (default: the epoch).
pub fn import_nmea_log(path: &Path, start: Option<UtcTime>) -> Result<Imported, ImportError> {
    let bytes = read_maybe_gzip(path)?;
    let imported = import_nmea_bytes(&bytes, path, start);
    if imported.events.is_empty() && imported.report.bad_lines > 0 {
        return Err(ImportError::Empty {
            file: path.to_path_buf(),
            why: format!(
                "none of its {} lines is an NMEA sentence ({})",
                imported.report.bad_lines,
                imported.report.first_bad.first().map(String::as_str).unwrap_or("")
            ),
        });
    }
    Ok(imported)
}

/// A time a sentence itself carries.
#[derive(Debug, Clone, Copy, PartialEq)]
enum OwnTime {
    /// Date and time: seconds since the epoch.
    Full(f64),
    /// Time of day only (GGA, GLL, a ZDA without its date), seconds since midnight.
    OfDay(f64),
}

fn hhmmss(field: &str) -> Option<f64> {
    if field.len() < 6 || !field.is_char_boundary(6) {
        return None;
    }
    let h: f64 = field[0..2].parse().ok()?;
    let m: f64 = field[2..4].parse().ok()?;
    let s: f64 = field[4..].parse().ok()?;
    (h < 24.0 && m < 60.0 && (0.0..61.0).contains(&s)).then_some(h * 3600.0 + m * 60.0 + s)
}

fn sentence_time(address: &str, line: &str) -> Option<OwnTime> {
    let kind = address.get(address.len().saturating_sub(3)..).unwrap_or("");
    let body = line.split('*').next().unwrap_or("");
    let f: Vec<&str> = body.split(',').collect();
    if address == "PGHP" {
        // $PGHP,1,yyyy,mm,dd,hh,mm,ss,ms,… (Gatehouse): the time the next sentence was received.
        if f.get(1) != Some(&"1") || f.len() < 9 {
            return None;
        }
        let n = |i: usize| f.get(i).and_then(|v| v.parse::<u32>().ok());
        let date = chrono::NaiveDate::from_ymd_opt(n(2)? as i32, n(3)?, n(4)?)?;
        let time = chrono::NaiveTime::from_hms_milli_opt(n(5)?, n(6)?, n(7)?, n(8)?)?;
        return Some(OwnTime::Full(date.and_time(time).and_utc().timestamp_millis() as f64 / 1000.0));
    }
    match kind {
        "ZDA" => match parse_line(line).ok()?.data {
            NmeaData::Time { unix_s } => Some(OwnTime::Full(unix_s)),
            _ => hhmmss(f.get(1)?).map(OwnTime::OfDay),
        },
        "RMC" | "GGA" | "GLL" => match parse_line(line).ok()?.data {
            NmeaData::Fix(fix) => {
                let tod = fix.time_of_day_s?;
                Some(match fix.date_days {
                    Some(d) => OwnTime::Full(d as f64 * 86_400.0 + tod),
                    None => OwnTime::OfDay(tod),
                })
            }
            _ => None,
        },
        _ => None,
    }
}

/// The log importer on bytes already read; `name` is used in messages.
pub fn import_nmea_bytes(bytes: &[u8], name: &Path, start: Option<UtcTime>) -> Imported {
    let mut report = ImportReport::new(name, TimeSource::Sentences);
    // (line, tag time, sentence time)
    let mut good: Vec<(String, Option<f64>, Option<OwnTime>)> = Vec::new();
    for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line_no = i + 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let Ok(text) = std::str::from_utf8(raw) else {
            report.bad(line_no, "not text (invalid UTF-8)");
            continue;
        };
        let text = text.trim();
        if text.is_empty() || text.starts_with('#') {
            report.comments += 1;
            continue;
        }
        match sentence_address(text) {
            Ok((tag, address)) => {
                *report.sentences.entry(address.to_string()).or_default() += 1;
                let sentence = match text.strip_prefix('\\') {
                    Some(rest) => rest.split_once('\\').map_or(text, |(_, s)| s),
                    None => text,
                };
                let own = sentence_time(address, sentence);
                good.push((text.to_string(), tag, own));
            }
            Err(e) => report.bad(line_no, e),
        }
    }

    // Anchor times, kept only when they move forwards.
    let tagged = good.iter().filter(|g| g.1.is_some()).count();
    let mut anchors: Vec<(usize, f64)> = Vec::new();
    let mut backwards = 0u64;
    // Times of day take the date of the latest full time (or the start's), rolling over at midnight.
    // Times of day before the log's first date take that date (or the day before, when they
    // are more than half a day later than it).
    let first_full = good.iter().find_map(|(_, tag, own)| match (tag, own) {
        (Some(t), _) | (None, Some(OwnTime::Full(t))) => Some(*t),
        _ => None,
    });
    let mut day_s: Option<f64> = first_full.map(|t| (t / 86_400.0).floor() * 86_400.0);
    let start_day_s = (start.unwrap_or_default().seconds() / 86_400.0).floor() * 86_400.0;
    let mut dateless_day_s = start_day_s;
    let mut dateless = 0u64;
    for (i, (_, tag, own)) in good.iter().enumerate() {
        let t = match (tag, own) {
            (Some(t), _) => Some(*t),
            (None, Some(OwnTime::Full(t))) => {
                day_s = Some((t / 86_400.0).floor() * 86_400.0);
                Some(*t)
            }
            (None, Some(OwnTime::OfDay(tod))) => {
                if day_s.is_none() {
                    dateless += 1;
                }
                let day = day_s.unwrap_or(dateless_day_s);
                let mut t = day + tod;
                if anchors.is_empty() && first_full.is_some_and(|f| t > f + 43_200.0) {
                    t -= 86_400.0;
                }
                if anchors.last().is_some_and(|&(_, last)| t < last - 43_200.0) {
                    // past midnight
                    t += 86_400.0;
                    match day_s.as_mut() {
                        Some(d) => *d += 86_400.0,
                        None => dateless_day_s += 86_400.0,
                    }
                }
                Some(t)
            }
            (None, None) => None,
        };
        let Some(t) = t else { continue };
        if let Some(&(_, last)) = anchors.last() {
            if t < last - 1.0 {
                backwards += 1;
                continue;
            }
        }
        let t = anchors.last().map_or(t, |&(_, last)| t.max(last));
        anchors.push((i, t));
    }
    if dateless > 0 {
        report.time_notes.push(format!(
            "the log gives times of day but no date: {dateless} were put on {}",
            UtcTime::from_seconds(start_day_s).iso().get(..10).unwrap_or("")
        ));
    }
    if backwards > 0 {
        report
            .time_notes
            .push(format!("{backwards} times went backwards by more than a second and were not used"));
    }
    report.time_source = if anchors.is_empty() {
        TimeSource::None
    } else if tagged == good.len() {
        TimeSource::TagBlocks
    } else {
        TimeSource::Sentences
    };
    let mut times = vec![0.0f64; good.len()];
    if anchors.is_empty() {
        let t0 = start.unwrap_or_default().seconds();
        for (i, t) in times.iter_mut().enumerate() {
            *t = t0 + i as f64 * UNTIMED_LINE_SPACING_S;
        }
        if !good.is_empty() {
            report.time_notes.push(format!(
                "the log carries no time: lines spaced {UNTIMED_LINE_SPACING_S} s from {}",
                UtcTime::from_seconds(t0)
            ));
        }
    } else {
        let (first_i, first_t) = anchors[0];
        for t in times.iter_mut().take(first_i) {
            *t = first_t;
        }
        for w in anchors.windows(2) {
            let ((a, ta), (b, tb)) = (w[0], w[1]);
            for k in a..b {
                times[k] = ta + (tb - ta) * (k - a) as f64 / (b - a) as f64;
            }
        }
        let (last_i, last_t) = *anchors.last().unwrap_or(&(0, 0.0));
        // After the last time: the log's mean spacing.
        let spacing = if anchors.len() > 1 {
            (last_t - first_t) / (last_i - first_i).max(1) as f64
        } else {
            0.0
        };
        for (k, t) in times.iter_mut().enumerate().skip(last_i) {
            *t = last_t + spacing * (k - last_i) as f64;
        }
    }
    let events: Vec<SensorEvent> = good
        .into_iter()
        .zip(times)
        .map(|((line, _, _), t)| SensorEvent::Nmea {
            time: UtcTime::from_seconds(t),
            line,
        })
        .collect();
    report.first = events.first().map(|e| e.time());
    report.last = events.last().map(|e| e.time());
    Imported { events, report }
}

/// NMEA lines inside one UDP payload: plain lines, TAG-blocked lines, or an IEC 61162-450
/// datagram (`UdPbC\0` header).
fn nmea_lines_of(payload: &[u8]) -> Option<Vec<&str>> {
    let body = payload.strip_prefix(b"UdPbC\0").unwrap_or(payload);
    let text = std::str::from_utf8(body).ok()?;
    let first = text.trim_start().chars().next()?;
    if !matches!(first, '$' | '!' | '\\') {
        return None;
    }
    Some(text.split(['\r', '\n']).map(str::trim).filter(|l| !l.is_empty()).collect())
}

/// Imports a capture; `progress(datagrams)` is called now and then on long files.
pub fn import_pcap(path: &Path, mut progress: impl FnMut(u64)) -> Result<Imported, ImportError> {
    let mut report = ImportReport::new(path, TimeSource::Capture);
    let mut nmea: Vec<SensorEvent> = Vec::new();
    // Spoke frames per radar data address: (time, frame spokes)
    let mut radars: BTreeMap<String, Vec<(UtcTime, navico::FrameSpokes)>> = BTreeMap::new();
    let mut datagrams = 0u64;
    let stats = capture::read_udp(path, |d: UdpDatagram| {
        datagrams += 1;
        if datagrams % 4096 == 0 {
            progress(datagrams);
        }
        if navico::looks_like_spoke_frame(&d.payload) {
            if let Ok(f) = navico::parse_frame(&d.payload) {
                radars.entry(d.destination.to_string()).or_default().push((d.time, f));
                return;
            }
        }
        if let Some(lines) = nmea_lines_of(&d.payload) {
            for (k, l) in lines.into_iter().enumerate() {
                match sentence_address(l) {
                    Ok((_, address)) => {
                        *report.sentences.entry(address.to_string()).or_default() += 1;
                        nmea.push(SensorEvent::Nmea {
                            time: d.time,
                            line: l.to_string(),
                        });
                    }
                    Err(e) => report.bad(k + 1, format_args!("datagram from {} at {}: {e}", d.source, d.time)),
                }
            }
            return;
        }
        *report.other_datagrams.entry(d.destination.to_string()).or_default() += 1;
    })?;
    report.capture = Some(stats);

    // The radar: the data address with the most frames.
    let main = radars.iter().max_by_key(|(_, f)| f.len()).map(|(k, _)| k.clone());
    let mut spokes: Vec<SensorEvent> = Vec::new();
    if let Some(main) = main {
        for (k, frames) in &radars {
            if *k != main {
                report.other_radar_frames += frames.len() as u64;
            }
        }
        let frames = radars.remove(&main).unwrap_or_default();
        report.radar_source = Some(main);
        // A frame's spokes were swept before it was sent: spread them back over the time since
        // the previous frame (at most the nominal 24 rpm spacing when the gap is long).
        let nominal_s = 2.5 / navico::SPOKES_PER_REV as f64;
        let mut previous: Option<UtcTime> = None;
        let mut last_angle: Option<u16> = None;
        let mut in_revolution: Option<u64> = None;
        for (t, f) in &frames {
            report.radar_errors += f.errors.len() as u64;
            let n = f.spokes.len();
            let dt = previous.map_or(nominal_s, |p| (t.seconds_since(p) / n.max(1) as f64).clamp(0.0, nominal_s * 4.0));
            previous = Some(*t);
            for (i, s) in f.spokes.iter().enumerate() {
                let time = t.plus_seconds(-dt * (n - 1 - i) as f64);
                if last_angle.is_some_and(|a| s.angle < a && a - s.angle > navico::SPOKES_PER_REV / 2) {
                    if let Some(c) = in_revolution {
                        report.revolution_spokes.push(c);
                    }
                    in_revolution = Some(0);
                }
                if let Some(c) = in_revolution.as_mut() {
                    *c += 1;
                }
                last_angle = Some(s.angle);
                report.spokes += 1;
                report.spokes_with_heading += s.heading_deg.is_some() as u64;
                spokes.push(SensorEvent::Radar(s.to_spoke(time)));
            }
        }
    }
    let mut events = nmea;
    events.extend(spokes);
    events.sort_by_key(|e| e.time());
    if events.is_empty() {
        return Err(ImportError::Empty {
            file: path.to_path_buf(),
            why: "the capture holds no NMEA lines and no Navico radar spokes".into(),
        });
    }
    report.first = events.first().map(|e| e.time());
    report.last = events.last().map(|e| e.time());
    Ok(Imported { events, report })
}

/// Stores an import as a voyage of kind `import`; returns its id.
pub fn write_voyage(db: &mut VoyageDb, name: &str, imported: &Imported, mut progress: impl FnMut(usize, usize)) -> Result<i64, ImportError> {
    let start = imported.report.first.unwrap_or_default();
    let mut rec = db.start_voyage(name, "import", None, start)?;
    rec.record_spokes(true);
    let total = imported.events.len();
    for (i, ev) in imported.events.iter().enumerate() {
        rec.event(ev)?;
        if i % 8192 == 0 {
            progress(i, total);
        }
    }
    progress(total, total);
    let id = rec.voyage_id;
    rec.finish()?;
    Ok(id)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::nmea::checksum;
    use proptest::prelude::Strategy;

    fn sentence(body: &str) -> String {
        format!("${body}*{:02X}", checksum(body))
    }

    #[test]
    fn times_come_from_rmc_and_are_spread_over_the_lines_between() {
        let log = [
            sentence("GPHDT,10.0,T"),
            sentence("GPRMC,120000.00,A,5300.0,N,00500.0,E,5.0,10.0,010124,,,A"),
            sentence("GPHDT,10.0,T"),
            sentence("GPHDT,10.0,T"),
            sentence("GPRMC,120003.00,A,5300.0,N,00500.0,E,5.0,10.0,010124,,,A"),
            sentence("GPHDT,10.0,T"),
        ]
        .join("\r\n");
        let got = import_nmea_bytes(log.as_bytes(), Path::new("x.log"), None);
        let t: Vec<f64> = got.events.iter().map(|e| e.time().seconds() - 1_704_110_400.0).collect();
        assert_eq!(got.report.time_source, TimeSource::Sentences);
        assert_eq!(t, vec![0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(got.report.sentences["GPHDT"], 4);
    }

    #[test]
    fn tag_block_times_win_and_bad_lines_are_named() {
        let tag = |c: &str| {
            let f = format!("c:{c}");
            format!("\\{f}*{:02X}\\", checksum(&f))
        };
        let log = format!(
            "{}{}\n$GPHDT,10.0,T*00\n{}{}\ngarbage\n",
            tag("1700000000"),
            sentence("GPHDT,1.0,T"),
            tag("1700000005000"),
            sentence("AIVDM,1,1,,A,13aEOK?P00PD2wVMdLDRhgvL289?,0")
        );
        let got = import_nmea_bytes(log.as_bytes(), Path::new("tags.log"), None);
        assert_eq!(got.report.time_source, TimeSource::TagBlocks);
        assert_eq!(got.events.len(), 2);
        assert_eq!(got.events[1].time(), UtcTime::from_seconds(1_700_000_005.0));
        assert_eq!(got.report.bad_lines, 2);
        assert!(got.report.first_bad[0].starts_with("tags.log:2: bad checksum"), "{:?}", got.report.first_bad);
        assert!(got.report.first_bad[1].starts_with("tags.log:4: malformed"), "{:?}", got.report.first_bad);
    }

    #[test]
    fn an_untimed_log_is_spaced_from_the_start_given() {
        let log = format!("{}\n{}\n", sentence("AIVDM,1,1,,A,13aEOK?P00PD2wVMdLDRhgvL289?,0"), sentence("GPHDT,1.0,T"));
        let start = UtcTime::parse_iso("2020-01-01T00:00:00Z").unwrap();
        let got = import_nmea_bytes(log.as_bytes(), Path::new("a.log"), Some(start));
        assert_eq!(got.report.time_source, TimeSource::None);
        assert_eq!(got.events[1].time(), start.plus_seconds(UNTIMED_LINE_SPACING_S));
    }

    #[test]
    fn a_time_going_backwards_is_not_used() {
        let log = [
            sentence("GPZDA,120000.00,01,01,2024,00,00"),
            sentence("GPHDT,1.0,T"),
            sentence("GPZDA,110000.00,01,01,2024,00,00"),
            sentence("GPZDA,120002.00,01,01,2024,00,00"),
        ]
        .join("\n");
        let got = import_nmea_bytes(log.as_bytes(), Path::new("b.log"), None);
        let t: Vec<f64> = got.events.iter().map(|e| e.time().seconds() - 1_704_110_400.0).collect();
        let want = [0.0, 2.0 / 3.0, 4.0 / 3.0, 2.0];
        assert!(t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6), "{t:?}");
        assert_eq!(got.report.time_notes.len(), 1);
    }

    #[test]
    fn iec_61162_450_datagrams_give_their_lines() {
        let s = sentence("GPHDT,1.0,T");
        let mut p = b"UdPbC\0".to_vec();
        p.extend_from_slice(format!("\\s:GP0001*00\\{s}\r\n").as_bytes());
        assert_eq!(nmea_lines_of(&p).unwrap(), vec![format!("\\s:GP0001*00\\{s}")]);
        assert!(nmea_lines_of(&[0x01, 0xb2, 0, 0]).is_none());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
        /// Any bytes import without a panic, and times never go backwards.
        #[test]
        fn arbitrary_logs_never_panic(lines in proptest::collection::vec(
            proptest::prop_oneof![
                proptest::string::string_regex("[$!\\\\][A-Z]{2,5},[0-9.,A-Z]{0,40}\\*[0-9A-F]{2}").unwrap(),
                proptest::string::string_regex(".{0,60}").unwrap(),
                (0u32..235959, 1u32..28, 1u32..12).prop_map(|(t, d, m)| {
                    let body = format!("GPRMC,{t:06}.00,A,5300.0,N,00500.0,E,5.0,10.0,{d:02}{m:02}24,,,A");
                    format!("${body}*{:02X}", checksum(&body))
                }),
            ], 0..40)) {
            let text = lines.join("\n");
            let got = import_nmea_bytes(text.as_bytes(), Path::new("p.log"), None);
            proptest::prop_assert!(got.events.windows(2).all(|w| w[0].time() <= w[1].time()));
            proptest::prop_assert_eq!(got.events.len() as u64, got.report.sentence_count());
        }
    }
}
