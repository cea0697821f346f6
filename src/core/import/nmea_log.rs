//! NMEA 0183 logs: which lines are sentences, and when each was received.
//!
//! A line's receive time comes from its TAG block, or else from the times the sentences carry
//! (RMC, ZDA, GGA/GLL once the date is known, Gatehouse `$PGHP`), spread evenly over the lines
//! between two of them; a log with no time at all is spaced from the start the caller gives.
//! Network captures are `pcap.rs`'s; this module reads only text logs.

use super::{ImportError, ImportReport, Imported, TimeSource, UNTIMED_LINE_SPACING_S, read_to_break};
use crate::core::nmea::{NmeaData, parse_line, sentence_address};
use crate::core::sensors::{SensorEvent, UtcTime};
use std::path::Path;

/// Imports an NMEA 0183 log. `start` times a log that carries no time (default: the epoch).
pub fn import_nmea_log(path: &Path, start: Option<UtcTime>) -> Result<Imported, ImportError> {
    let (bytes, broken) = read_to_break(path)?;
    let empty = |why: String| Err(ImportError::Empty { file: path.to_path_buf(), why });
    // a capture's datagrams may hold NMEA text, but read as lines their times are lost
    if let Some(kind) = not_a_log(&bytes) {
        return empty(format!("it is {kind}, not an NMEA log"));
    }
    let mut imported = import_nmea_bytes(&bytes, path, start);
    if imported.events.is_empty() {
        let report = &imported.report;
        let cut = broken.as_deref().map_or(String::new(), |b| format!("; {b}"));
        if report.bad_lines > 0 {
            let first = report.first_bad.first().map(String::as_str).unwrap_or("");
            return empty(format!("none of its {} lines is an NMEA sentence ({first}){cut}", report.bad_lines));
        }
        if bytes.is_empty() {
            return empty(broken.unwrap_or_else(|| "the file is empty".into()));
        }
        return empty(format!("it holds only {} comment and blank lines{cut}", report.comments));
    }
    imported.report.stopped_early = broken;
    Ok(imported)
}

/// What a file that is no log is, by its first bytes: a capture or an archive a user may give
/// for one (gzip is read as the log inside it).
fn not_a_log(bytes: &[u8]) -> Option<&'static str> {
    const KINDS: [(&[u8], &str); 9] = [
        (&[0xd4, 0xc3, 0xb2, 0xa1], "a pcap capture (give it with --pcap)"),
        (&[0xa1, 0xb2, 0xc3, 0xd4], "a pcap capture (give it with --pcap)"),
        (&[0x4d, 0x3c, 0xb2, 0xa1], "a pcap capture (give it with --pcap)"),
        (&[0xa1, 0xb2, 0x3c, 0x4d], "a pcap capture (give it with --pcap)"),
        (&[0x0a, 0x0d, 0x0d, 0x0a], "a pcapng capture (give it with --pcap)"),
        (b"BZh", "bzip2-compressed (decompress it first, or gzip it)"),
        (&[0xfd, b'7', b'z', b'X', b'Z', 0], "xz-compressed (decompress it first, or gzip it)"),
        (&[0x28, 0xb5, 0x2f, 0xfd], "zstd-compressed (decompress it first, or gzip it)"),
        (b"PK\x03\x04", "a zip archive (take the log out of it first)"),
    ];
    KINDS.iter().find(|(magic, _)| bytes.starts_with(magic)).map(|(_, kind)| *kind)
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

/// A good line of the log and the times it carries.
struct LoggedSentence {
    /// The line as read (TAG block included), trimmed.
    text: String,
    /// Its TAG block time, seconds since the epoch.
    tag_s: Option<f64>,
    own: Option<OwnTime>,
}

/// The log importer on bytes already read; `name` is used in messages.
pub fn import_nmea_bytes(bytes: &[u8], name: &Path, start: Option<UtcTime>) -> Imported {
    let mut report = ImportReport::new(name, TimeSource::Sentences);
    let good = read_sentences(bytes, &mut report);
    let tagged = good.iter().filter(|g| g.tag_s.is_some()).count();
    let anchors = anchor_times(&good, start, &mut report);
    report.time_source = if anchors.is_empty() {
        TimeSource::None
    } else if tagged == good.len() {
        TimeSource::TagBlocks
    } else {
        TimeSource::Sentences
    };
    let times = if anchors.is_empty() {
        untimed_line_times(good.len(), start, &mut report)
    } else {
        interpolated_line_times(&anchors, good.len())
    };
    let events: Vec<SensorEvent> = good
        .into_iter()
        .zip(times)
        .map(|(g, t)| SensorEvent::Nmea {
            time: UtcTime::from_seconds(t),
            line: g.text,
        })
        .collect();
    report.first = events.first().map(|e| e.time());
    report.last = events.last().map(|e| e.time());
    Imported { events, report }
}

/// The sentences of the log, in line order; comments are counted and bad lines named in `report`.
fn read_sentences(bytes: &[u8], report: &mut ImportReport) -> Vec<LoggedSentence> {
    let mut good = Vec::new();
    let mut prefixed = 0u64;
    for (i, raw) in log_lines(bytes).enumerate() {
        let line_no = i + 1;
        // a byte-order mark (an editor's), NULs (a serial logger's padding) and spaces are no part
        // of a sentence
        let raw = raw.strip_prefix("\u{feff}".as_bytes()).unwrap_or(raw);
        let raw = trim_bytes(raw, |b| b == 0 || b.is_ascii_whitespace());
        if raw.is_empty() || raw.starts_with(b"#") {
            report.comments += 1;
            continue;
        }
        let Found {
            text,
            tag_s,
            address,
            prefixed: was_prefixed,
        } = match sentence_in(raw) {
            Some(found) => found,
            None => {
                match std::str::from_utf8(raw) {
                    Ok(text) => report.bad(line_no, sentence_address(text).err().map_or_else(String::new, |e| e.to_string())),
                    Err(_) => report.bad(line_no, "not text (invalid UTF-8)"),
                }
                continue;
            }
        };
        prefixed += was_prefixed as u64;
        *report.sentences.entry(address.to_string()).or_default() += 1;
        let sentence = match text.strip_prefix('\\') {
            Some(rest) => rest.split_once('\\').map_or(text, |(_, s)| s),
            None => text,
        };
        let own = sentence_time(address, sentence);
        good.push(LoggedSentence {
            text: text.to_string(),
            tag_s,
            own,
        });
    }
    if prefixed > 0 {
        report.time_notes.push(format!(
            "{prefixed} lines had something before the sentence (serial noise, a logger's own field): read from its $ or !"
        ));
    }
    good
}

/// A sentence found in a line: its text, its TAG block's time and its address, and whether
/// something came before it.
struct Found<'a> {
    text: &'a str,
    tag_s: Option<f64>,
    address: &'a str,
    prefixed: bool,
}

/// The sentence a line holds: the line itself, or (a serial line's noise, a logger's own time
/// or counter before it) from its first `$` or `!` on, when that is a whole sentence.
fn sentence_in(raw: &[u8]) -> Option<Found<'_>> {
    fn found(text: &str, prefixed: bool) -> Option<Found<'_>> {
        sentence_address(text).ok().map(|(tag_s, address)| Found {
            text,
            tag_s,
            address,
            prefixed,
        })
    }
    if let Some(f) = std::str::from_utf8(raw).ok().and_then(|text| found(text, false)) {
        return Some(f);
    }
    let at = raw.iter().position(|&b| b == b'$' || b == b'!').filter(|&at| at > 0)?;
    found(std::str::from_utf8(&raw[at..]).ok()?, true)
}

fn trim_bytes(b: &[u8], drop: impl Fn(u8) -> bool) -> &[u8] {
    let start = b.iter().position(|&c| !drop(c)).unwrap_or(b.len());
    let end = b.iter().rposition(|&c| !drop(c)).map_or(start, |e| e + 1);
    &b[start..end]
}

/// The log's lines without their ends. A line ends at LF, CR LF, CR CR LF (a logger that adds
/// its own CR to the talker's), LF CR, or a lone CR (old Mac-style files, some serial loggers).
fn log_lines(bytes: &[u8]) -> impl Iterator<Item = &[u8]> {
    // the end of the last line starts no line after it
    let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    bytes.split(|&b| b == b'\n').flat_map(|line| {
        let start = line.iter().take_while(|&&b| b == b'\r').count();
        let end = line.len() - line[start..].iter().rev().take_while(|&&b| b == b'\r').count();
        line[start..end].split(|&b| b == b'\r')
    })
}

/// The receive times the log itself gives, as (index into `good`, seconds since the epoch), kept
/// only when they move forwards, so that the events stay in time order; a time more than a
/// second back is counted in a note and left out.
fn anchor_times(good: &[LoggedSentence], start: Option<UtcTime>, report: &mut ImportReport) -> Vec<(usize, f64)> {
    let mut dates = DateReckoning::new(good, start);
    let mut anchors: Vec<(usize, f64)> = Vec::new();
    let mut backwards = 0u64;
    for (i, g) in good.iter().enumerate() {
        let Some(t) = dates.time_of(g, &anchors) else { continue };
        if let Some(&(_, last)) = anchors.last() {
            if t < last - 1.0 {
                backwards += 1;
                continue;
            }
        }
        let t = anchors.last().map_or(t, |&(_, last)| t.max(last));
        anchors.push((i, t));
    }
    if dates.dateless > 0 {
        report.time_notes.push(format!(
            "the log gives times of day but no date: {} were put on {}",
            dates.dateless,
            UtcTime::from_seconds(dates.start_day_s).iso().get(..10).unwrap_or("")
        ));
    }
    if backwards > 0 {
        report
            .time_notes
            .push(format!("{backwards} times went backwards by more than a second and were not used"));
    }
    anchors
}

/// Puts dates on times of day (GGA, GLL): they take the date of the latest full time (or the
/// start's), rolling over at midnight. Times of day before the log's first date take that date
/// (or the day before, when they are more than half a day later than it).
struct DateReckoning {
    /// The log's first full time (TAG block or dated sentence), seconds since the epoch.
    first_full_s: Option<f64>,
    /// Midnight of the latest full time's day, rolled over at each midnight after it.
    day_s: Option<f64>,
    /// Midnight of the start the caller gave (the epoch by default).
    start_day_s: f64,
    /// The date dateless times of day are put on, rolled over at each midnight.
    dateless_day_s: f64,
    /// Times of day that came before any date.
    dateless: u64,
}

impl DateReckoning {
    fn new(good: &[LoggedSentence], start: Option<UtcTime>) -> Self {
        let first_full_s = good.iter().find_map(|g| match (g.tag_s, g.own) {
            (Some(t), _) | (None, Some(OwnTime::Full(t))) => Some(t),
            _ => None,
        });
        let start_day_s = (start.unwrap_or_default().seconds() / 86_400.0).floor() * 86_400.0;
        DateReckoning {
            first_full_s,
            day_s: first_full_s.map(|t| (t / 86_400.0).floor() * 86_400.0),
            start_day_s,
            dateless_day_s: start_day_s,
            dateless: 0,
        }
    }

    /// The line's time, seconds since the epoch; `anchors` are the times kept so far.
    fn time_of(&mut self, g: &LoggedSentence, anchors: &[(usize, f64)]) -> Option<f64> {
        match (g.tag_s, g.own) {
            (Some(t), _) => Some(t),
            (None, Some(OwnTime::Full(t))) => {
                self.day_s = Some((t / 86_400.0).floor() * 86_400.0);
                Some(t)
            }
            (None, Some(OwnTime::OfDay(tod))) => {
                if self.day_s.is_none() {
                    self.dateless += 1;
                }
                let day = self.day_s.unwrap_or(self.dateless_day_s);
                let mut t = day + tod;
                if anchors.is_empty() && self.first_full_s.is_some_and(|f| t > f + 43_200.0) {
                    t -= 86_400.0;
                }
                if anchors.last().is_some_and(|&(_, last)| t < last - 43_200.0) {
                    // past midnight
                    t += 86_400.0;
                    match self.day_s.as_mut() {
                        Some(d) => *d += 86_400.0,
                        None => self.dateless_day_s += 86_400.0,
                    }
                }
                Some(t)
            }
            (None, None) => None,
        }
    }
}

/// Times for a log that carries none: [`UNTIMED_LINE_SPACING_S`] apart from `start`.
fn untimed_line_times(lines: usize, start: Option<UtcTime>, report: &mut ImportReport) -> Vec<f64> {
    let t0 = start.unwrap_or_default().seconds();
    if lines > 0 {
        report.time_notes.push(format!(
            "the log carries no time: lines spaced {UNTIMED_LINE_SPACING_S} s from {}",
            UtcTime::from_seconds(t0)
        ));
    }
    (0..lines).map(|i| t0 + i as f64 * UNTIMED_LINE_SPACING_S).collect()
}

/// Every line's time from the anchors: lines before the first take its time, lines between two
/// are spread evenly, and lines after the last go on at the log's mean spacing.
fn interpolated_line_times(anchors: &[(usize, f64)], lines: usize) -> Vec<f64> {
    let mut times = vec![0.0f64; lines];
    let (Some(&(first_i, first_t)), Some(&(last_i, last_t))) = (anchors.first(), anchors.last()) else {
        return times;
    };
    for t in times.iter_mut().take(first_i) {
        *t = first_t;
    }
    for w in anchors.windows(2) {
        let ((a, ta), (b, tb)) = (w[0], w[1]);
        for k in a..b {
            times[k] = ta + (tb - ta) * (k - a) as f64 / (b - a) as f64;
        }
    }
    let spacing = if anchors.len() > 1 {
        (last_t - first_t) / (last_i - first_i).max(1) as f64
    } else {
        0.0
    };
    for (k, t) in times.iter_mut().enumerate().skip(last_i) {
        *t = last_t + spacing * (k - last_i) as f64;
    }
    times
}
