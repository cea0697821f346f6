//! The radar side of a capture import: spokes of every brand, timed, counted and named.
//!
//! Each UDP datagram is [`classify`]'d. Spoke data is decoded at once by its brand's parser
//! (a Raymarine group's messages through one [`RaymarineDecoder`], in arrival order, so that
//! its spokes get the range of the status report before them) and kept per data address; a
//! report or beacon that names a radar is remembered by the sender's IP address. At the end the
//! radar is the data address with the most spoke datagrams: its spokes are timed
//! ([`timed_spokes`]), its whole revolutions counted, and it is named by the most specific
//! model its sender announced (or the brand its format implies). Spokes that cannot be read are
//! counted, the first [`QUOTED_RADAR_ERRORS`] named with brand, time and byte offset; the rest of
//! the capture is kept.

use super::ImportReport;
use crate::core::capture::UdpDatagram;
use crate::core::radar::brand::{Classified, RadarBrand, SpokeFormat, classify};
use crate::core::radar::raymarine::RaymarineDecoder;
use crate::core::radar::receive::decode_spokes;
use crate::core::sensors::{SensorEvent, Spoke, UtcTime};
use std::collections::BTreeMap;
use std::net::{IpAddr, SocketAddr};

/// Unreadable spokes named in the report (the rest are only counted).
pub const QUOTED_RADAR_ERRORS: usize = 10;
/// Revolution time assumed for the first frame of a stream and capped for long gaps: 24 rpm.
pub const NOMINAL_REVOLUTION_S: f64 = 2.5;

/// A frame's spokes (each at the frame's capture time until [`timed_spokes`] spreads them).
type TimedFrame = (UtcTime, Vec<Spoke>);

/// The spoke datagrams sent to one data address.
struct Stream {
    format: SpokeFormat,
    source: IpAddr,
    datagrams: u64,
    frames: Vec<TimedFrame>,
    errors: u64,
    first_errors: Vec<String>,
}

/// What [`Radars::add`] made of a datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum RadarDatagram {
    /// Spoke data, taken.
    Spokes,
    /// A radar's report or beacon: read for the radar's name, not NMEA, not taken.
    Report,
    /// Nothing a radar sends.
    Other,
}

/// What the capture's radar datagrams held so far.
#[derive(Default)]
pub(super) struct Radars {
    /// Time of the capture's first datagram: error messages give times from it.
    start: Option<UtcTime>,
    streams: BTreeMap<String, Stream>,
    decoders: BTreeMap<SocketAddr, RaymarineDecoder>,
    named: BTreeMap<IpAddr, RadarBrand>,
}

impl Radars {
    /// Reads a datagram that belongs to a radar: spoke data is taken, reports and beacons are
    /// read for the radar's name and range and left to the caller to count.
    pub(super) fn add(&mut self, d: &UdpDatagram) -> RadarDatagram {
        let start = *self.start.get_or_insert(d.time);
        match classify(d.destination, &d.payload) {
            Classified::Spokes(format) => {
                let decoded = self.decode(format, d);
                let stream = self.streams.entry(d.destination.to_string()).or_insert_with(|| Stream {
                    format,
                    source: d.source.ip(),
                    datagrams: 0,
                    frames: Vec::new(),
                    errors: 0,
                    first_errors: Vec::new(),
                });
                stream.add(d.time, d.time.seconds_since(start), decoded);
                RadarDatagram::Spokes
            }
            Classified::Report { brand, names } => {
                if let Some(n) = names {
                    let known = self.named.entry(d.source.ip()).or_insert(n);
                    if n.is_specific() || !known.is_specific() {
                        *known = n;
                    }
                }
                if matches!(brand, RadarBrand::Raymarine(_)) {
                    let _ = self.decoders.entry(d.destination).or_default().message(&d.payload);
                }
                RadarDatagram::Report
            }
            Classified::Unknown => RadarDatagram::Other,
        }
    }

    /// One spoke datagram decoded: its spokes at the datagram's time and what could not be read.
    fn decode(&mut self, format: SpokeFormat, d: &UdpDatagram) -> Decoded {
        let raymarine = self.decoders.entry(d.destination).or_default();
        match decode_spokes(format, &d.payload, d.time, raymarine) {
            Ok((spokes, errors)) => Decoded::frame(spokes, errors),
            Err(e) => Decoded::failed(e),
        }
    }

    /// The radar's spokes, timed, and what the report says of it (see the module doc).
    pub(super) fn finish(mut self, report: &mut ImportReport) -> Vec<SensorEvent> {
        let Some(main) = self.streams.iter().max_by_key(|(_, s)| s.datagrams).map(|(k, _)| k.clone()) else {
            return Vec::new();
        };
        for (k, s) in &self.streams {
            if *k != main {
                report.other_radar_frames += s.datagrams;
            }
        }
        let Some(stream) = self.streams.remove(&main) else { return Vec::new() };
        let implied = stream.format.brand();
        let by_sender = self.named.get(&stream.source).filter(|b| b.same_brand(&implied));
        let any_specific = self.named.values().find(|b| b.same_brand(&implied) && b.is_specific());
        report.radar = Some(*by_sender.filter(|b| b.is_specific()).or(any_specific).or(by_sender).unwrap_or(&implied));
        report.radar_source = Some(main);
        report.radar_errors += stream.errors;
        report.first_radar_errors = stream.first_errors;
        timed_spokes(stream.frames, report)
    }
}

/// A spoke datagram decoded: a frame (perhaps with lines that could not be read), or nothing.
struct Decoded {
    spokes: Option<Vec<Spoke>>,
    errors: Vec<String>,
}

impl Decoded {
    fn frame(spokes: Vec<Spoke>, errors: Vec<String>) -> Self {
        Self { spokes: Some(spokes), errors }
    }

    fn failed(error: String) -> Self {
        Self {
            spokes: None,
            errors: vec![error],
        }
    }
}

impl Stream {
    fn add(&mut self, time: UtcTime, since_start_s: f64, decoded: Decoded) {
        self.datagrams += 1;
        self.errors += decoded.errors.len() as u64;
        for e in decoded.errors {
            if self.first_errors.len() < QUOTED_RADAR_ERRORS {
                self.first_errors
                    .push(format!("{} spoke at {since_start_s:.3} s: {e}", self.format.brand_word()));
            }
        }
        if let Some(spokes) = decoded.spokes {
            self.frames.push((time, spokes));
        }
    }
}

/// The frames' spokes, each at the time it was swept. A frame's spokes were swept before it was
/// sent: they are spread back over the time since the previous frame (at most four times the
/// nominal 24 rpm spacing when the gap is long). Revolutions, from one angle wrap to the next,
/// are counted in `report` against each spoke's own spokes per revolution, and the spokes'
/// nearest and farthest extents kept.
pub(super) fn timed_spokes(frames: Vec<TimedFrame>, report: &mut ImportReport) -> Vec<SensorEvent> {
    let mut spokes: Vec<SensorEvent> = Vec::new();
    let mut previous: Option<UtcTime> = None;
    let mut last_angle: Option<u16> = None;
    let mut in_revolution: Option<u64> = None;
    for (t, f) in frames {
        let n = f.len();
        let per_rev = f.first().map_or(1, |s| s.spokes_per_rev.max(1));
        report.spokes_per_rev = report.spokes_per_rev.or(f.first().map(|s| s.spokes_per_rev));
        let nominal_s = NOMINAL_REVOLUTION_S / per_rev as f64;
        let dt = previous.map_or(nominal_s, |p| (t.seconds_since(p) / n.max(1) as f64).clamp(0.0, nominal_s * 4.0));
        previous = Some(t);
        for (i, mut s) in f.into_iter().enumerate() {
            s.time = t.plus_seconds(-dt * (n - 1 - i) as f64);
            if last_angle.is_some_and(|a| s.angle_rel_bow < a && a - s.angle_rel_bow > s.spokes_per_rev / 2) {
                if let Some(c) = in_revolution {
                    report.revolution_spokes.push(c);
                }
                in_revolution = Some(0);
            }
            if let Some(c) = in_revolution.as_mut() {
                *c += 1;
            }
            last_angle = Some(s.angle_rel_bow);
            let (near, far) = report.spoke_extent_m.unwrap_or((s.range_m, s.range_m));
            report.spoke_extent_m = Some((near.min(s.range_m), far.max(s.range_m)));
            report.spokes += 1;
            report.spokes_with_heading += s.heading_deg.is_some() as u64;
            spokes.push(SensorEvent::Radar(s));
        }
    }
    spokes
}
