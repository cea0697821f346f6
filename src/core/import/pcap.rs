//! Network captures: the NMEA lines and radar spokes in a capture's UDP datagrams, and the NMEA
//! lines in its TCP streams.
//!
//! Each NMEA line takes its datagram's capture time, or on TCP the time of the segment that
//! completed it. Radar datagrams (Navico, Garmin and Raymarine spokes, and the reports that name
//! the radar) go to [`super::radar`], which times the spokes and picks the radar. Decoding the
//! capture itself (pcap, fragments, TCP reassembly) is [`crate::core::capture`]'s, cutting a
//! stream into lines is `tcp_lines`', and the spoke formats are the brands' in
//! [`crate::core::radar`]; this module only sorts datagrams and lines.

use super::radar::{RadarDatagram, Radars};
use super::tcp_lines::TcpLines;
use super::{ImportError, ImportReport, Imported, TimeSource};
use crate::core::capture::{self, CaptureItem, UdpDatagram};
use crate::core::nmea::{NmeaError, sentence_address};
use crate::core::sensors::{SensorEvent, UtcTime};
use std::path::Path;

/// Destinations named when a capture holds nothing to import.
const NAMED_DESTINATIONS: usize = 5;

/// NMEA lines inside one UDP payload: plain lines, TAG-blocked lines, or an IEC 61162-450
/// datagram (`UdPbC\0` header).
pub(super) fn nmea_lines_of(payload: &[u8]) -> Option<Vec<&str>> {
    let body = payload.strip_prefix(b"UdPbC\0").unwrap_or(payload);
    let text = std::str::from_utf8(body).ok()?;
    let first = text.trim_start().chars().next()?;
    if !matches!(first, '$' | '!' | '\\') {
        return None;
    }
    Some(text.split(['\r', '\n']).map(str::trim).filter(|l| !l.is_empty()).collect())
}

/// Imports a capture; `progress(datagrams)` is called now and then on long files.
pub fn import_pcap(path: &Path, progress: impl FnMut(u64)) -> Result<Imported, ImportError> {
    let file = std::fs::File::open(path).map_err(|source| capture::CaptureError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    import_pcap_from(std::io::BufReader::new(file), path, progress)
}

/// As [`import_pcap`], from any reader (a capture in memory); `path` names it in the report.
pub fn import_pcap_from(reader: impl std::io::Read + Send, path: &Path, mut progress: impl FnMut(u64)) -> Result<Imported, ImportError> {
    let mut report = ImportReport::new(path, TimeSource::Capture);
    let mut found = Datagrams::default();
    let mut tcp = TcpLines::default();
    let mut datagrams = 0u64;
    let mut latest = UtcTime::default();
    let stats = capture::read_capture_from(reader, path, |item| match item {
        CaptureItem::Udp(d) => {
            datagrams += 1;
            if datagrams.is_multiple_of(4096) {
                progress(datagrams);
            }
            found.add(d, &mut report);
        }
        tcp_item => {
            latest = latest.max(tcp_item.time());
            tcp.take(tcp_item, &mut report, &mut |r, time, line| {
                take_nmea_line(&mut found.nmea, r, time, line).map_err(|e| e.to_string())
            })
        }
    })?;
    tcp.finish(latest, &mut report, &mut |r, time, line| {
        take_nmea_line(&mut found.nmea, r, time, line).map_err(|e| e.to_string())
    });
    report.capture = Some(stats);
    let mut events = found.nmea;
    events.extend(found.radar.finish(&mut report));
    events.sort_by_key(|e| e.time());
    if events.is_empty() {
        return Err(ImportError::Empty {
            file: path.to_path_buf(),
            why: nothing_found(&report),
        });
    }
    report.first = events.first().map(|e| e.time());
    report.last = events.last().map(|e| e.time());
    Ok(Imported { events, report })
}

/// What the capture's datagrams held, sorted by kind.
#[derive(Default)]
struct Datagrams {
    nmea: Vec<SensorEvent>,
    /// Radar spokes per data address, and the radars the reports name.
    radar: Radars,
}

impl Datagrams {
    /// Files one datagram as spokes, NMEA lines, or (counted in `report`) something else.
    fn add(&mut self, d: UdpDatagram, report: &mut ImportReport) {
        match self.radar.add(&d) {
            RadarDatagram::Spokes => return,
            RadarDatagram::Report => {
                *report.other_datagrams.entry(d.destination.to_string()).or_default() += 1;
                return;
            }
            RadarDatagram::Other => {}
        }
        if let Some(lines) = nmea_lines_of(&d.payload) {
            for (k, l) in lines.into_iter().enumerate() {
                if let Err(e) = take_nmea_line(&mut self.nmea, report, d.time, l) {
                    report.bad(k + 1, format_args!("datagram from {} at {}: {e}", d.source, d.time));
                }
            }
            return;
        }
        *report.other_datagrams.entry(d.destination.to_string()).or_default() += 1;
    }
}

/// One NMEA line, from a datagram or a TCP stream: an event and a count when it is a sentence.
pub(super) fn take_nmea_line(nmea: &mut Vec<SensorEvent>, report: &mut ImportReport, time: UtcTime, line: &str) -> Result<(), NmeaError> {
    let (_, address) = sentence_address(line)?;
    *report.sentences.entry(address.to_string()).or_default() += 1;
    nmea.push(SensorEvent::Nmea { time, line: line.to_string() });
    Ok(())
}

/// Why a capture gave no events: what it held instead, the busiest destinations first.
fn nothing_found(report: &ImportReport) -> String {
    let mut why = String::from("the capture holds no NMEA lines and no radar spokes (Navico, Garmin or Raymarine)");
    if report.radar_errors > 0 {
        let first = report.first_radar_errors.first().map_or(String::new(), |e| format!(", the first: {e}"));
        why += &format!("; {} radar spokes could not be read{first}", report.radar_errors);
    }
    let mut seen: Vec<(&String, &u64)> = report.other_datagrams.iter().collect();
    seen.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
    if seen.is_empty() && report.radar_errors == 0 {
        why += "; it holds no UDP datagrams";
    } else if !seen.is_empty() {
        let top: Vec<String> = seen.iter().take(NAMED_DESTINATIONS).map(|(k, v)| format!("{k} ({v})")).collect();
        let more = seen.len().saturating_sub(NAMED_DESTINATIONS);
        let more = if more > 0 { format!(" and {more} more") } else { String::new() };
        why += &format!("; its datagrams went to {}{more}", top.join(", "));
    }
    why
}
