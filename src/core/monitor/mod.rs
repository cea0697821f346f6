//! Route monitoring: seed 000 Ph1, Steps A–D.
//!
//! Every position fix (1 Hz) goes through [`Monitor::step`]:
//!
//! - **Step A** — the three waypoints nearest the position; is the time between the smallest and
//!   largest of their scheduled times (widened by `etaWindowBefore/After` where the route gives
//!   them)? If not: "Check safe navigation (ETA)". Is the position inside the safe width (leg
//!   rectangles with their own starboard/port XTD, waypoint circles)? If not: "Check route or GPS
//!   position". Lookout also reports how early or late the ship is against the schedule at its
//!   position along the route.
//! - **Step B** — the area earlier voyages kept to at the same elapsed time ± 1 min
//!   ([`history`]): the paper's quadrilateral, or Lookout's route band (the default, chosen by the
//!   comparison in `tests`). Outside: "Check route or position".
//! - **Step C** — look-ahead: the track predicted from COG/SOG, up to the horizon (5 min near
//!   port, 15 coastal, 30 at sea, from the distance to the coast) and no further than the next
//!   waypoint (the ship turns there), checked against the safe width; when it leaves, in how
//!   many minutes. The predicted position at the next waypoint's ETA is reported too.
//! - **Step D** — the messages, and through [`Monitor::raise_alerts`] the bridge alerts
//!   ([`crate::core::alerts`]): safe width, history and look-ahead are warnings (repeated, then
//!   escalated if nobody acknowledges), the ETA check a caution. All steps pass: "safe".
//!
//! The paper skips Steps B and C once a step has failed; Lookout evaluates all of them every fix
//! (a few microseconds) so the record shows each result, and raises the look-ahead alert only
//! while the ship is still inside the safe width (outside it, the safe-width alert already says
//! more).

pub mod grounding;
pub mod history;
mod message;
pub use message::Message;
pub mod report;
pub mod route_index;

use crate::core::alerts::{AlertKey, AlertManager, Category, Priority, RouteAlert};
use crate::core::chart::CoastDistance;
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane, NM_M, rhumb_direct};
use crate::core::route::Route;
use crate::core::sensors::UtcTime;
pub use history::{HistoryAreas, HistoryLibrary, HistorySource, RouteBand};
pub use route_index::{RouteIndex, RoutePosition};
use serde::Serialize;
use std::sync::Arc;

/// Which historical area decides Step B.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum HistoryMethod {
    /// Seed 000: the quadrant-farthest quadrilateral.
    Quadrilateral,
    /// Lookout: the box in route coordinates, widened by a margin.
    #[default]
    RouteBand,
}

/// The look-ahead horizon by sea area.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Horizons {
    pub near_port_min: f64,
    pub coastal_min: f64,
    pub open_sea_min: f64,
    /// Closer to the coast than this is "near port".
    pub near_port_within_m: f64,
    /// Closer than this (and not near port) is "coastal".
    pub coastal_within_m: f64,
}

impl Default for Horizons {
    fn default() -> Self {
        Self {
            near_port_min: 5.0,
            coastal_min: 15.0,
            open_sea_min: 30.0,
            near_port_within_m: 0.5 * NM_M,
            coastal_within_m: 12.0 * NM_M,
        }
    }
}

/// Settings of the monitor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MonitorConfig {
    /// Step B: positions within ± this of the same elapsed time.
    pub history_window_s: f64,
    pub history_method: HistoryMethod,
    /// Margin around the route band, metres.
    pub band_margin_m: f64,
    pub horizons: Horizons,
    /// A fixed horizon instead of the one chosen by sea area.
    pub horizon_override_min: Option<f64>,
    /// The look-ahead alert is raised once the prediction has left the corridor this long
    /// (a turn briefly points the prediction off the new leg).
    pub lookahead_persist_s: f64,
}

impl Default for MonitorConfig {
    fn default() -> Self {
        Self {
            history_window_s: 60.0,
            history_method: HistoryMethod::RouteBand,
            band_margin_m: 60.0,
            horizons: Horizons::default(),
            horizon_override_min: None,
            lookahead_persist_s: 20.0,
        }
    }
}

/// One position fix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fix {
    pub time: UtcTime,
    pub position: LatLon,
    pub cog_deg: f64,
    pub sog_kn: f64,
}

/// Message language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum Language {
    #[default]
    English,
    Korean,
}

/// Step A's schedule result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EtaCheck {
    /// Inside the window of the three nearest waypoints; `None` when they have no schedule.
    pub ok: Option<bool>,
    pub window: Option<(UtcTime, UtcTime)>,
    /// Now minus the planned time at the ship's position along the route (positive: late).
    pub schedule_offset_s: Option<f64>,
}

/// Step B's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HistoryCheck {
    /// Inside the area of the configured method.
    pub in_area: bool,
    pub in_quadrilateral: bool,
    pub in_band: Option<bool>,
    pub areas: HistoryAreas,
}

/// Sea area, for the horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SeaArea {
    NearPort,
    Coastal,
    OpenSea,
    /// The navigator set the horizon.
    Set,
}

/// Step C's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Lookahead {
    pub area: SeaArea,
    pub horizon_s: f64,
    /// How far ahead the track was checked (the horizon, or less where the next waypoint is nearer).
    pub checked_s: f64,
    pub predicted_at_horizon: LatLon,
    pub predicted_at_next_eta: Option<LatLon>,
    /// The predicted track leaves the safe width this long from now.
    pub leaves_in_s: Option<f64>,
    pub ok: bool,
    /// With an ENC: the first place the predicted track meets water shallower than the safety
    /// contour, land or an isolated danger, up to the horizon (not only to the next waypoint).
    pub grounding: Option<grounding::GroundingHazard>,
}

/// Seed 000 Ph2-D ③: the way back, while outside the safe width.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Guidance {
    pub to_corridor_deg: f64,
    pub to_corridor_m: f64,
    pub corridor_point: LatLon,
    pub next_waypoint: usize,
    pub to_next_waypoint_deg: f64,
    pub to_next_waypoint_m: f64,
}

/// safe | check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Status {
    Safe,
    Check,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Safe => "safe",
            Status::Check => "check",
        }
    }
}

/// Everything one step found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepResult {
    pub fix: Fix,
    /// Seconds since the voyage's first fix.
    pub elapsed_s: f64,
    /// Indices into the route's waypoints, nearest first.
    pub nearest_waypoints: Vec<usize>,
    pub route: Option<RoutePosition>,
    pub in_safe_width: bool,
    pub eta: EtaCheck,
    pub history: Option<HistoryCheck>,
    pub lookahead: Lookahead,
    pub status: Status,
    pub messages: Vec<Message>,
    /// Bearing and distance back into the corridor and to the next waypoint, when outside it.
    pub guidance: Option<Guidance>,
}

impl StepResult {
    /// The messages joined, for one line of a report.
    pub fn message_text(&self, lang: Language) -> String {
        self.messages.iter().map(|m| m.text(lang)).collect::<Vec<_>>().join("; ")
    }
}

/// Step D: the messages of the checks that failed, in the order the steps run, or "safe".
fn step_d_messages(eta: &EtaCheck, in_safe_width: bool, history: Option<&HistoryCheck>, lookahead: &Lookahead) -> (Status, Vec<Message>) {
    let leaves_in_s = lookahead.leaves_in_s;
    let mut messages = Vec::new();
    if eta.ok == Some(false) {
        messages.push(Message::CheckEta { late_s: eta.schedule_offset_s });
    }
    if !in_safe_width {
        messages.push(Message::CheckRouteOrGps);
    }
    if history.is_some_and(|h| !h.in_area) {
        messages.push(Message::CheckHistory);
    }
    if let (true, Some(s)) = (in_safe_width, leaves_in_s) {
        messages.push(Message::PredictedToLeave { in_s: s });
    }
    if let Some(g) = &lookahead.grounding {
        messages.push(Message::Grounding { in_s: g.in_s, kind: g.kind });
    }
    if messages.is_empty() {
        messages.push(Message::Safe);
        (Status::Safe, messages)
    } else {
        (Status::Check, messages)
    }
}

/// The route monitor.
#[derive(Debug, Clone)]
pub struct Monitor {
    pub config: MonitorConfig,
    route: Arc<Route>,
    index: Arc<RouteIndex>,
    history: Option<Arc<HistoryLibrary>>,
    fleet_history: Option<Arc<dyn HistorySource>>,
    coast: Option<Arc<CoastDistance>>,
    departure: Option<UtcTime>,
    lookahead_since: Option<UtcTime>,
    anti_grounding: Option<Arc<grounding::AntiGrounding>>,
    grounding_since: Option<UtcTime>,
    /// The route checked against the chart at the safety contour (IEC 61174), once per change.
    route_check: Arc<grounding::RouteCheck>,
}

/// The anti-grounding alarm is raised once the hazard has been ahead this long, seconds.
pub const GROUNDING_PERSIST_S: f64 = 5.0;

/// Alert keys raised by the monitor.
pub const ALERT_KEYS: [AlertKey; 5] = [
    AlertKey::Route(RouteAlert::SafeWidth),
    AlertKey::Route(RouteAlert::History),
    AlertKey::Route(RouteAlert::Lookahead),
    AlertKey::Route(RouteAlert::Eta),
    AlertKey::Route(RouteAlert::Grounding),
];

impl Monitor {
    pub fn new(route: Arc<Route>, config: MonitorConfig) -> Self {
        let index = Arc::new(RouteIndex::new(&route));
        Monitor {
            config,
            route,
            index,
            history: None,
            fleet_history: None,
            coast: None,
            departure: None,
            lookahead_since: None,
            anti_grounding: None,
            grounding_since: None,
            route_check: Arc::default(),
        }
    }

    /// Where the planned route meets the safety contour, land or a danger of the chart.
    pub fn route_check(&self) -> Option<Arc<grounding::RouteCheck>> {
        self.anti_grounding.as_ref().map(|_| self.route_check.clone())
    }

    /// The anti-grounding's safety contour, metres, when there is a chart to check.
    pub fn safety_contour_m(&self) -> Option<f64> {
        self.anti_grounding.as_ref().map(|g| g.safety_contour_m())
    }

    /// The navigator's safety contour for the anti-grounding from now on.
    pub fn set_safety_contour(&mut self, safety_contour_m: f64) {
        if let Some(g) = &self.anti_grounding {
            let g = g.for_safety_contour(safety_contour_m);
            self.route_check = Arc::new(g.route_check(&self.route));
            self.anti_grounding = Some(Arc::new(g));
        }
    }

    /// Also checks the predicted track against an ENC for the safety contour (anti-grounding).
    pub fn with_anti_grounding(mut self, check: Arc<grounding::AntiGrounding>) -> Self {
        self.route_check = Arc::new(check.route_check(&self.route));
        self.anti_grounding = Some(check);
        self
    }

    /// Uses a library of earlier voyages for Step B (its route coordinates are computed here).
    pub fn with_history(mut self, mut library: HistoryLibrary) -> Self {
        library.attach_route(&self.index);
        self.history = Some(Arc::new(library));
        self
    }

    /// Also asks a library that is not held in memory (a fleet's, on a server) when the own
    /// library has no earlier voyage at the moment, or when there is no own library.
    pub fn with_history_source(mut self, source: Arc<dyn HistorySource>) -> Self {
        self.fleet_history = Some(source);
        self
    }

    pub fn with_coast(mut self, coast: Arc<CoastDistance>) -> Self {
        self.coast = Some(coast);
        self
    }

    pub fn route(&self) -> &Arc<Route> {
        &self.route
    }

    pub fn index(&self) -> &RouteIndex {
        &self.index
    }

    /// The library asked at each step (a fleet's), and how it stands.
    pub fn history_source_status(&self) -> Option<String> {
        self.fleet_history.as_ref().map(|s| s.describe())
    }

    pub fn has_history(&self) -> bool {
        self.history.is_some() || self.fleet_history.is_some()
    }

    /// Sets the voyage's departure (elapsed time for Step B counts from it); by default the
    /// first fix.
    pub fn set_departure(&mut self, t: UtcTime) {
        self.departure = Some(t);
    }

    /// The navigator restarts detection (seed 000 Ph1-StepD ②): the persistence timers start
    /// again. The caller acknowledges the route alerts.
    pub fn restart(&mut self) {
        self.lookahead_since = None;
    }

    fn horizon(&self, p: LatLon) -> (SeaArea, f64) {
        let h = &self.config.horizons;
        if let Some(m) = self.config.horizon_override_min {
            return (SeaArea::Set, m * 60.0);
        }
        let d = self.coast.as_ref().map_or(f64::INFINITY, |c| c.distance_m(p));
        if d < h.near_port_within_m {
            (SeaArea::NearPort, h.near_port_min * 60.0)
        } else if d < h.coastal_within_m || self.coast.is_none() {
            // without a chart the distance to the coast is unknown: coastal is the middle choice
            (SeaArea::Coastal, h.coastal_min * 60.0)
        } else {
            (SeaArea::OpenSea, h.open_sea_min * 60.0)
        }
    }

    fn eta_check(&self, now: UtcTime, nearest: &[usize], rp: Option<&RoutePosition>) -> EtaCheck {
        let wps = &self.route.waypoints;
        let mut window: Option<(UtcTime, UtcTime)> = None;
        for &i in nearest {
            let w = &wps[i];
            let Some(t) = w.scheduled_time() else { continue };
            let lo = t.plus_seconds(-w.eta_window_before_s.unwrap_or(0.0));
            let hi = t.plus_seconds(w.eta_window_after_s.unwrap_or(0.0));
            window = Some(match window {
                None => (lo, hi),
                Some((a, b)) => (a.min(lo), b.max(hi)),
            });
        }
        let schedule_offset_s = rp.and_then(|rp| {
            let (a, b) = (wps[rp.leg - 1].scheduled_time()?, wps[rp.leg].scheduled_time()?);
            let planned = a.plus_seconds(b.seconds_since(a) * rp.leg_fraction);
            Some(now.seconds_since(planned))
        });
        EtaCheck {
            ok: window.map(|(a, b)| a <= now && now <= b),
            window,
            schedule_offset_s,
        }
    }

    /// One monitor step for a fix.
    pub fn step(&mut self, fix: Fix) -> StepResult {
        let departure = *self.departure.get_or_insert(fix.time);
        let elapsed_s = fix.time.seconds_since(departure);
        let p = fix.position;

        // Step A
        let nearest = self.index.nearest_waypoints(p, 3);
        let rp = self.index.position(p);
        let in_safe_width = self.index.contains_near(p, &nearest) || self.index.contains(p);
        let eta = self.eta_check(fix.time, &nearest, rp.as_ref());

        let history = self.history_check(p, elapsed_s, rp.as_ref());
        let lookahead = self.lookahead(&fix, rp.as_ref(), in_safe_width);
        let (status, messages) = step_d_messages(&eta, in_safe_width, history.as_ref(), &lookahead);
        self.grounding_since = match (&lookahead.grounding, self.grounding_since) {
            (None, _) => None,
            (Some(_), since) => since.or(Some(fix.time)),
        };
        if lookahead.ok || !in_safe_width {
            self.lookahead_since = None;
        } else if self.lookahead_since.is_none() {
            self.lookahead_since = Some(fix.time);
        }
        let guidance = if in_safe_width { None } else { rp.and_then(|r| self.guidance(p, &r)) };
        StepResult {
            guidance,
            fix,
            elapsed_s,
            nearest_waypoints: nearest,
            route: rp,
            in_safe_width,
            eta,
            history,
            lookahead,
            status,
            messages,
        }
    }

    /// Step B: is the ship inside the area earlier voyages kept to at this elapsed time? `None`
    /// without a library, or when no earlier voyage was there then.
    fn history_check(&self, p: LatLon, elapsed_s: f64, rp: Option<&RoutePosition>) -> Option<HistoryCheck> {
        let (window_s, margin_m) = (self.config.history_window_s, self.config.band_margin_m);
        let areas = self
            .history
            .as_ref()
            .and_then(|lib| lib.areas_at(elapsed_s, window_s, margin_m))
            .or_else(|| self.fleet_history.as_ref()?.areas_at(&self.index, p, elapsed_s, window_s, margin_m))?;
        let in_quadrilateral = areas.in_quadrilateral(p);
        let in_band = match (&areas.band, rp) {
            (Some(b), Some(rp)) => Some(b.contains(rp.along_m, rp.xtd_m)),
            _ => None,
        };
        let in_area = match self.config.history_method {
            HistoryMethod::Quadrilateral => in_quadrilateral,
            HistoryMethod::RouteBand => in_band.unwrap_or(in_quadrilateral),
        };
        Some(HistoryCheck {
            in_area,
            in_quadrilateral,
            in_band,
            areas,
        })
    }

    /// Step C: the track predicted from COG/SOG, checked against the safe width up to the
    /// horizon, and no further than the next waypoint, where the ship turns.
    fn lookahead(&self, fix: &Fix, rp: Option<&RoutePosition>, in_safe_width: bool) -> Lookahead {
        let p = fix.position;
        let (area, horizon_s) = self.horizon(p);
        let speed_ms = fix.sog_kn.max(0.0) * KN_MS;
        let plane = LocalPlane::new(p);
        let ahead = |t: f64| rhumb_direct(p, fix.cog_deg, speed_ms * t);
        let next_wp = rp.map(|r| r.leg);
        // no further than the point of the predicted track nearest the next waypoint
        let to_next_s = next_wp.and_then(|i| {
            let w = plane.to_local(self.route.waypoints[i].position);
            let u = EastNorth::from_polar(1.0, fix.cog_deg);
            let along = w.east_m * u.east_m + w.north_m * u.north_m;
            (speed_ms > 0.1).then(|| (along / speed_ms).max(0.0))
        });
        let checked_s = to_next_s.map_or(horizon_s, |t| t.min(horizon_s));
        let leaves_in_s = if speed_ms > 0.1 && checked_s > 0.0 {
            self.index.first_exit(p, ahead(checked_s)).map(|f| f * checked_s)
        } else if in_safe_width {
            None
        } else {
            Some(0.0)
        };
        let predicted_at_next_eta = next_wp
            .and_then(|i| self.route.waypoints[i].eta)
            .map(|eta| eta.seconds_since(fix.time))
            .filter(|&t| t > 0.0 && t <= 2.0 * 3600.0)
            .map(ahead);
        let grounding = self.anti_grounding.as_ref().and_then(|g| g.check(p, fix.cog_deg, speed_ms, horizon_s));
        Lookahead {
            area,
            horizon_s,
            checked_s,
            predicted_at_horizon: ahead(horizon_s),
            predicted_at_next_eta,
            leaves_in_s,
            ok: leaves_in_s.is_none(),
            grounding,
        }
    }

    /// The way back into the corridor and on to the next waypoint, from outside the safe width.
    fn guidance(&self, p: LatLon, r: &RoutePosition) -> Option<Guidance> {
        let c = self.index.corridor_point(r)?;
        let g = crate::core::geo::geodesic_inverse(p, c);
        let w = self.route.waypoints[r.leg].position;
        let gw = crate::core::geo::geodesic_inverse(p, w);
        Some(Guidance {
            to_corridor_deg: g.initial_bearing_deg,
            to_corridor_m: g.distance_m,
            corridor_point: c,
            next_waypoint: r.leg,
            to_next_waypoint_deg: gw.initial_bearing_deg,
            to_next_waypoint_m: gw.distance_m,
        })
    }

    /// Step D: reports each condition to the bridge alert manager.
    pub fn raise_alerts(&self, r: &StepResult, alerts: &mut AlertManager, lang: Language) {
        let now = r.fix.time;
        let text_of = |want: fn(&Message) -> bool| r.messages.iter().find(|m| want(m)).map(|m| m.text(lang)).unwrap_or_default();
        let lookahead_due = self.lookahead_since.is_some_and(|t| now.seconds_since(t) >= self.config.lookahead_persist_s);
        let conditions = [
            (
                ALERT_KEYS[0],
                Priority::Warning,
                !r.in_safe_width,
                text_of(|m| matches!(m, Message::CheckRouteOrGps)),
            ),
            (
                ALERT_KEYS[1],
                Priority::Warning,
                r.history.as_ref().is_some_and(|h| !h.in_area),
                text_of(|m| matches!(m, Message::CheckHistory)),
            ),
            (
                ALERT_KEYS[2],
                Priority::Warning,
                lookahead_due,
                text_of(|m| matches!(m, Message::PredictedToLeave { .. })),
            ),
            (
                ALERT_KEYS[3],
                Priority::Caution,
                r.eta.ok == Some(false),
                text_of(|m| matches!(m, Message::CheckEta { .. })),
            ),
            // an alarm, as ECDIS raises for crossing the safety contour, once it has held a
            // few seconds (a yaw does not raise it)
            (
                ALERT_KEYS[4],
                Priority::Alarm,
                self.grounding_since.is_some_and(|t| now.seconds_since(t) >= GROUNDING_PERSIST_S),
                text_of(|m| matches!(m, Message::Grounding { .. })),
            ),
        ];
        for (key, priority, active, text) in conditions {
            alerts.condition(key, priority, Category::B, &text, active, now);
        }
        alerts.tick(now);
    }
}

#[cfg(test)]
mod tests;
