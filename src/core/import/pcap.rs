//! Network captures: the NMEA lines and Navico radar spokes in a capture's UDP datagrams, and
//! the NMEA lines in its TCP streams.
//!
//! Each NMEA line takes its datagram's capture time, or on TCP the time of the segment that
//! completed it; each spoke frame is spread back over the time since the frame before it, and
//! the radar is the data address with the most frames. Decoding the capture itself (pcap,
//! fragments, TCP reassembly) is [`crate::core::capture`]'s, cutting a stream into lines is
//! `tcp_lines`', and the spoke format is [`navico`]'s; this module only sorts datagrams and
//! lines and times spokes.

use super::tcp_lines::TcpLines;
use super::{ImportError, ImportReport, Imported, TimeSource};
use crate::core::capture::{self, CaptureItem, UdpDatagram};
use crate::core::nmea::{NmeaError, sentence_address};
use crate::core::radar::navico;
use crate::core::sensors::{SensorEvent, UtcTime};
use std::collections::BTreeMap;
use std::path::Path;

/// A spoke frame and its capture time.
type TimedFrame = (UtcTime, navico::FrameSpokes);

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
            if datagrams % 4096 == 0 {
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
    events.extend(radar_spokes(found.radars, &mut report));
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

/// What the capture's datagrams held, sorted by kind.
#[derive(Default)]
struct Datagrams {
    nmea: Vec<SensorEvent>,
    /// Spoke frames per radar data address.
    radars: BTreeMap<String, Vec<TimedFrame>>,
}

impl Datagrams {
    /// Files one datagram as spokes, NMEA lines, or (counted in `report`) something else.
    fn add(&mut self, d: UdpDatagram, report: &mut ImportReport) {
        if navico::looks_like_spoke_frame(&d.payload) {
            if let Ok(f) = navico::parse_frame(&d.payload) {
                self.radars.entry(d.destination.to_string()).or_default().push((d.time, f));
                return;
            }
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

/// The spokes of the capture's radar: the data address with the most frames. Frames from other
/// addresses (a second range or radar) are counted, not imported.
fn radar_spokes(mut radars: BTreeMap<String, Vec<TimedFrame>>, report: &mut ImportReport) -> Vec<SensorEvent> {
    let Some(main) = radars.iter().max_by_key(|(_, f)| f.len()).map(|(k, _)| k.clone()) else {
        return Vec::new();
    };
    for (k, frames) in &radars {
        if *k != main {
            report.other_radar_frames += frames.len() as u64;
        }
    }
    let frames = radars.remove(&main).unwrap_or_default();
    report.radar_source = Some(main);
    timed_spokes(&frames, report)
}

/// The frames' spokes, each at the time it was swept. A frame's spokes were swept before it was
/// sent: they are spread back over the time since the previous frame (at most the nominal
/// 24 rpm spacing when the gap is long). Whole revolutions are counted in `report`.
fn timed_spokes(frames: &[TimedFrame], report: &mut ImportReport) -> Vec<SensorEvent> {
    let nominal_s = 2.5 / navico::SPOKES_PER_REV as f64;
    let mut spokes: Vec<SensorEvent> = Vec::new();
    let mut previous: Option<UtcTime> = None;
    let mut last_angle: Option<u16> = None;
    let mut in_revolution: Option<u64> = None;
    for (t, f) in frames {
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
    spokes
}
