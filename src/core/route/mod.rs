//! Planned routes: RTZ (IEC 61174 route exchange) read and write, and the safe-width corridor.
//!
//! [`read_rtz`] accepts RTZ 1.0, 1.1 and 1.2 and is tolerant of what real files do: elements are
//! matched by local name in any namespace (so vendor namespaces pass), 1.0's misspelt
//! `sheduleElement` is read, `defaultWaypoint` leg attributes fill in what a waypoint's own leg
//! leaves out, and an `.rtz`/`.rtzp` that is really a zip archive is opened and its first `.rtz`
//! entry read. The `leg` inside waypoint *n* is the leg arriving at *n* (so waypoint 1's leg has
//! no effect); `starboardXTD`/`portsideXTD` are nautical miles. ETAs come from the first
//! schedule that has any, its `calculated` elements preferred to `manual` ones, with
//! `etaWindowBefore/After` (ISO 8601 durations) kept.
//!
//! A route that cannot be used — fewer than two waypoints, a duplicate waypoint id, a position
//! that is not a number or out of range, an XTD that is negative or absurd — is a [`RouteError`]
//! naming the file, the line and the attribute.
//!
//! [`read_route`] also reads GPX routes (`<rte>`/`<rtept>`, as OpenCPN exports them), each leg
//! with the default safe width.
//!
//! [`Corridor`] is the safe width of seed 000 Ph1-StepA: a rectangle along each leg, asymmetric
//! port/starboard, and a circle at each waypoint, in a [`LocalPlane`].

mod corridor;
mod gpx;
mod rtz;

pub use corridor::*;
pub use gpx::{parse_gpx, parse_gpx_routes, read_route, read_routes};
pub use rtz::*;

use crate::core::geo::LatLon;
use crate::core::sensors::UtcTime;
use serde::{Deserialize, Serialize};

/// How a leg is sailed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum LegGeometry {
    /// Rhumb line (RTZ's default).
    #[default]
    Loxodrome,
    /// Great circle.
    Orthodrome,
}

/// The leg arriving at a waypoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Leg {
    pub starboard_xtd_nm: Option<f64>,
    pub portside_xtd_nm: Option<f64>,
    pub geometry: LegGeometry,
    pub speed_min_kn: Option<f64>,
    pub speed_max_kn: Option<f64>,
}

/// One waypoint of a route with its schedule entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    pub id: i64,
    pub name: String,
    pub position: LatLon,
    /// Turn radius, nautical miles.
    pub radius_nm: Option<f64>,
    /// The leg arriving here (unused on the first waypoint).
    pub leg: Leg,
    pub eta: Option<UtcTime>,
    /// Departure time (the first waypoint usually has only this).
    pub etd: Option<UtcTime>,
    pub eta_window_before_s: Option<f64>,
    pub eta_window_after_s: Option<f64>,
}

impl Waypoint {
    /// The time this waypoint is scheduled to be passed: its ETA, or its ETD where it has no ETA.
    pub fn scheduled_time(&self) -> Option<UtcTime> {
        self.eta.or(self.etd)
    }
}

/// A planned route.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Route {
    pub name: String,
    /// The RTZ version the file declared ("1.0", "1.1", "1.2").
    pub rtz_version: String,
    pub waypoints: Vec<Waypoint>,
}

/// Safe width used where a route gives none, nautical miles (each side).
pub const DEFAULT_XTD_NM: f64 = 0.1;

impl Route {
    /// Starboard and port half-widths of the leg arriving at waypoint `i` (i ≥ 1), metres.
    pub fn leg_xtd_m(&self, i: usize) -> (f64, f64) {
        let leg = &self.waypoints[i].leg;
        let nm = crate::core::geo::NM_M;
        (
            leg.starboard_xtd_nm.unwrap_or(DEFAULT_XTD_NM) * nm,
            leg.portside_xtd_nm.unwrap_or(DEFAULT_XTD_NM) * nm,
        )
    }

    /// Total length along the legs, metres (geodesic per leg).
    pub fn length_m(&self) -> f64 {
        self.waypoints
            .windows(2)
            .map(|w| crate::core::geo::distance_m(w[0].position, w[1].position))
            .sum()
    }
}

#[cfg(test)]
mod tests;
