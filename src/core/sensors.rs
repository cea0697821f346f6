//! What enters the engine: timestamped [`SensorEvent`]s from the ship's sensors and the
//! navigator's [`Command`]s.
//!
//! Time is [`UtcTime`], microseconds since the Unix epoch, always taken from the event itself
//! (the simulator's clock, a recording's timestamps, or the receive time stamped by a live
//! source) and never from the wall clock inside the engine. That is what makes a replay exact.

pub use crate::core::time::UtcTime;
use serde::{Deserialize, Serialize};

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
    /// Acquire the echo nearest to this offset from the antenna, in the radar's own frame (no
    /// position or no heading: east/north, or starboard/ahead when head up).
    AcquireAtOffset { east_m: f64, north_m: f64 },
    /// Stop showing and alarming a tracked target.
    CancelTarget { id: u32 },
    /// Targets entering the ring between these ranges are acquired automatically; `None` turns
    /// automatic acquisition off.
    SetGuardZone { zone_m: Option<(f64, f64)> },
    /// A target closer than `cpa_m` within `tcpa_s` is dangerous.
    SetCpaLimits { cpa_m: f64, tcpa_s: f64 },
    /// Own ship's safety contour (draught, squat and under-keel clearance), metres: the chart is
    /// shaded by it and the anti-grounding checks against it.
    SetSafetyContour { safety_contour_m: f64 },
    /// Acknowledge an alert (at this equipment, so category A alerts may be acknowledged).
    AcknowledgeAlert { key: crate::core::alerts::AlertKey },
    /// Silence an alert for 30 s.
    SilenceAlert { key: crate::core::alerts::AlertKey },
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
    /// Gain, sea and rain clutter: the simulated radar applies them in its own processing; the
    /// engine keeps them for the picture (a recording's radar had its own).
    SetPictureControls { controls: crate::core::radar::controls::PictureControls },
    /// GNSS talkers to take own ship's position from first, in this order, between fixes of
    /// equal quality (the boat's `preferred_talkers`, given at the start of a live session).
    PreferTalkers { talkers: Vec<String> },
    /// The developer's inspector: keep the tracker's and the plot extractor's reasons from now
    /// on (`on`), and give the history of track `track` too, whether or not it still exists.
    Inspect { on: bool, track: Option<u32> },
    /// The developer's inspector: trace the spoke at this bearing (degrees, in the picture's
    /// frame) from the next scan, or through the track asked about (`None`).
    TraceSpoke { bearing_deg: Option<f64> },
}
