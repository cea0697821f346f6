//! Time: [`UtcTime`], microseconds since the Unix epoch.
//!
//! The engine never reads the wall clock: "now" is the time of the latest event (the
//! simulator's clock, a recording's timestamps, or the receive time a live source stamps).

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
        // a date alone is its midnight, UTC: what a log with times of day but no date needs
        let date = chrono::NaiveDate::parse_from_str(s, "%Y-%m-%d").ok()?;
        Some(Self::from_chrono(date.and_hms_opt(0, 0, 0)?.and_utc()))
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
        assert_eq!(UtcTime::parse_iso("2026-06-01"), UtcTime::parse_iso("2026-06-01T00:00:00Z"));
        assert!(UtcTime::parse_iso("2026-13-01").is_none());
    }
}
