//! What enters the engine: timestamped [`SensorEvent`]s from the ship's sensors and the
//! navigator's [`Command`]s.
//!
//! Time is [`UtcTime`], microseconds since the Unix epoch, always taken from the event itself
//! (the simulator's clock, a recording's timestamps, or the receive time stamped by a live
//! source) and never from the wall clock inside the engine. That is what makes a replay exact.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A UTC instant, microseconds since 1970-01-01T00:00:00Z.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize)]
pub struct UtcTime(pub i64);

impl UtcTime {
    pub fn from_seconds(s: f64) -> Self {
        UtcTime((s * 1e6).round() as i64)
    }
    pub fn seconds(self) -> f64 {
        self.0 as f64 * 1e-6
    }
    /// `self − earlier`, seconds.
    pub fn seconds_since(self, earlier: UtcTime) -> f64 {
        (self.0 - earlier.0) as f64 * 1e-6
    }
    pub fn plus_seconds(self, s: f64) -> Self {
        UtcTime(self.0 + (s * 1e6).round() as i64)
    }
    pub fn to_chrono(self) -> chrono::DateTime<chrono::Utc> {
        chrono::DateTime::from_timestamp_micros(self.0).unwrap_or_default()
    }
    pub fn from_chrono(t: chrono::DateTime<chrono::Utc>) -> Self {
        UtcTime(t.timestamp_micros())
    }
    /// Parses ISO 8601 / RFC 3339 (`2026-06-01T08:00:00Z`, offsets allowed; a missing zone is UTC).
    pub fn parse_iso(s: &str) -> Option<Self> {
        let s = s.trim();
        if let Ok(t) = chrono::DateTime::parse_from_rfc3339(s) {
            return Some(Self::from_chrono(t.with_timezone(&chrono::Utc)));
        }
        for f in ["%Y-%m-%dT%H:%M:%S%.f", "%Y-%m-%d %H:%M:%S%.f", "%Y-%m-%dT%H:%M"] {
            if let Ok(t) = chrono::NaiveDateTime::parse_from_str(s, f) {
                return Some(Self::from_chrono(t.and_utc()));
            }
        }
        None
    }
    /// ISO 8601 with millisecond precision and a `Z`.
    pub fn iso(self) -> String {
        self.to_chrono().format("%Y-%m-%dT%H:%M:%S%.3fZ").to_string()
    }
}

impl fmt::Display for UtcTime {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.iso())
    }
}

/// One radar spoke as a radar sends it: echo strength along one azimuth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Spoke {
    pub time: UtcTime,
    /// Azimuth counts per revolution (2048 for Navico and the simulator).
    pub spokes_per_rev: u16,
    /// Azimuth of this spoke relative to the ship's bow, in counts.
    pub angle_rel_bow: u16,
    /// Ship's true heading when the spoke was received, if the radar knows it.
    pub heading_deg: Option<f32>,
    /// Range of the far edge of the last sample, metres.
    pub range_m: f32,
    /// Echo strength per range cell, 0…255, from the antenna outwards.
    pub samples: Vec<u8>,
}

impl Spoke {
    /// True bearing of the spoke's centre, degrees, when the heading is known.
    pub fn bearing_deg(&self) -> Option<f64> {
        let rel = self.angle_rel_bow as f64 * 360.0 / self.spokes_per_rev as f64;
        self.heading_deg.map(|h| crate::core::geo::wrap_360(rel + h as f64))
    }
    pub fn metres_per_sample(&self) -> f64 {
        self.range_m as f64 / self.samples.len().max(1) as f64
    }
}

/// Everything the ship senses, in arrival order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SensorEvent {
    /// One NMEA 0183 sentence as received (GNSS, gyro, log, AIS …), without the line ending.
    Nmea { time: UtcTime, line: String },
    /// One radar spoke.
    Radar(Spoke),
}

impl SensorEvent {
    pub fn time(&self) -> UtcTime {
        match self {
            SensorEvent::Nmea { time, .. } => *time,
            SensorEvent::Radar(s) => s.time,
        }
    }
}

/// The navigator's actions that change what the engine computes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Command {
    /// Set the radar's range (the range scale shown); the radar image is cleared, as on a real set.
    SetRadarRange { range_m: f64 },
    /// Acquire the echo nearest to this position (the navigator clicked it).
    AcquireAt { position: crate::core::geo::LatLon },
    /// Stop showing and alarming a tracked target.
    CancelTarget { id: u32 },
    /// Targets entering the ring between these ranges are acquired automatically; `None` turns
    /// automatic acquisition off.
    SetGuardZone { zone_m: Option<(f64, f64)> },
    /// A target closer than `cpa_m` within `tcpa_s` is dangerous.
    SetCpaLimits { cpa_m: f64, tcpa_s: f64 },
    /// Acknowledge an alert (at this equipment, so category A alerts may be acknowledged).
    AcknowledgeAlert { key: String },
    /// Silence an alert for 30 s.
    SilenceAlert { key: String },
    /// The navigator judges the situation safe: acknowledge the route alerts and restart
    /// detection (seed 000 Ph1-StepD ②).
    RestartMonitor,
    /// Messages in Korean (`true`) or English.
    SetLanguage { korean: bool },
    /// Start the radar fix (seed 000 Ph2), whether or not the monitor says the ship is safe.
    StartRadarFix,
    /// Take the proposed radar fix as own ship's position.
    ConfirmRadarFix,
    /// Not this one: show the next candidate.
    NextRadarFix,
    /// Give up the radar fix.
    CancelRadarFix,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_round_trip() {
        let t = UtcTime::parse_iso("2026-06-01T08:00:00Z").unwrap();
        assert_eq!(t.iso(), "2026-06-01T08:00:00.000Z");
        assert_eq!(UtcTime::parse_iso("2026-06-01T17:00:00+09:00"), UtcTime::parse_iso("2026-06-01T08:00:00"));
        assert_eq!(t.plus_seconds(1.5).seconds_since(t), 1.5);
        assert!(UtcTime::parse_iso("yesterday").is_none());
    }
}
