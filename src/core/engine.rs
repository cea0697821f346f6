//! The engine: every [`SensorEvent`] and [`Command`] in, one [`Picture`] out.
//!
//! The engine is deterministic — the same events and commands give the same picture — because
//! it keeps no clock of its own: "now" is the time of the latest event. It parses NMEA lines
//! itself (so a simulator, a recording and a live feed all take the same path) and wires the
//! algorithm modules together, each doing its own part:
//! - own ship: [`OwnShipEstimator`] (GNSS integrity, dead reckoning, the confirmed radar fix);
//! - radar: spokes into the north-up [`PolarImage`], plot extraction ([`PlotExtractor`]), and
//!   once a revolution the ATA [`Tracker`]; [`TargetWatch`] decides which tracks are shown and
//!   alarmed;
//! - AIS: [`AisDecoder`] and [`crate::core::ais::contacts`];
//! - the route monitor ([`Monitor`], seed 000 Ph1) on every fix, and each second while dead
//!   reckoning;
//! - the radar fix ([`RadarFixSession`], seed 000 Ph2) against a [`RadarLibrary`];
//! - bridge alert management ([`AlertManager`]) for all of them.
//!
//! Taking an event returns its [`Changes`] — the alert changes, the route monitor's step and own
//! ship as now — which the session hands to its sinks (recorder, NMEA output), so no sink ever
//! needs the engine itself.

use crate::core::acquisition::TargetWatch;
use crate::core::ais::AisDecoder;
use crate::core::alerts::{AlertEvent, AlertManager};
use crate::core::ata::{Plot, TrackReport, Tracker, TrackerConfig};
use crate::core::chart::LandMask;
use crate::core::fix::FrameSource;
use crate::core::fix::session::RadarFixSession;
use crate::core::geo::{EastNorth, LatLon, LocalPlane, NM_M};
use crate::core::monitor::{Fix, Language, Monitor, StepResult};
use crate::core::nmea::{self, NmeaData};
use crate::core::own_ship::OwnShipEstimator;
use crate::core::radar::plots::{ExtractorConfig, PlotExtractor};
use crate::core::radar::stationary::StationaryEchoes;
use crate::core::radar::{PolarImage, RANGE_CELLS, SPOKES_PER_REV};
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use std::sync::Arc;

pub use crate::core::acquisition::{ACQUIRE_RADIUS_M, LOST_WARNING_S};
pub use crate::core::own_ship::FIX_TIMEOUT_S;
pub use crate::core::picture::*;

/// Why the radar fix is refused, or ends, on a head-up picture.
const HEAD_UP_FIX_REFUSED: &str = "radar fix: needs a heading (the picture is head up)";

/// The engine.
#[derive(Debug, Clone)]
pub struct Engine {
    time: Option<UtcTime>,
    estimator: OwnShipEstimator,
    radar: Arc<PolarImage>,
    /// Gain, sea and rain as the navigator last set them.
    picture_controls: crate::core::radar::controls::PictureControls,
    input: InputStats,
    plane: Option<LocalPlane>,
    chart: Option<Arc<SessionChart>>,
    extractor: PlotExtractor,
    /// What echoes as charted land, in the chart's plane: the extractor is given it only while
    /// the tracks are in the chart's frame (in the radar's own frame it would be looked up
    /// around the plane's origin, not the ship).
    charted_land: Option<Arc<LandMask>>,
    /// Which parts of the picture hold still (land-like echoes are not tracked).
    stationary: StationaryEchoes,
    tracker: Tracker,
    scan: Scan,
    reports: Vec<TrackReport>,
    watch: TargetWatch,
    alerts: AlertManager,
    refused: Option<String>,
    monitor: Option<Monitor>,
    monitor_last: Option<StepResult>,
    language: Language,
    radar_library: Option<Arc<dyn FrameSource>>,
    radar_fix: Option<RadarFixSession>,
    ais: AisDecoder,
    /// When the AIS targets were last judged for the CPA/TCPA alarm (once a second).
    ais_judged: Option<UtcTime>,
    /// Alert events up to this sequence number have been reported as changes.
    alerts_reported: u64,
    changed_alerts: Vec<AlertEvent>,
    stepped: bool,
    scanned: bool,
    /// The developer's inspector is on, and the track it asks about.
    inspecting: Option<Option<u32>>,
    /// The spoke the inspector traces: at this bearing, or through its track (`None`).
    trace_bearing_deg: Option<f64>,
    /// How the last radar fix's match went (kept after the fix is confirmed or given up).
    last_fix_match: Option<crate::core::fix::session::FixInspection>,
}

impl Default for Engine {
    fn default() -> Self {
        Self::new(SPOKES_PER_REV, RANGE_CELLS, 3.0 * NM_M)
    }
}

impl Engine {
    pub fn new(spokes: usize, cells: usize, range_m: f64) -> Self {
        Engine {
            time: None,
            estimator: OwnShipEstimator::default(),
            radar: Arc::new(PolarImage::new(spokes, cells, range_m)),
            picture_controls: Default::default(),
            input: InputStats::default(),
            plane: None,
            chart: None,
            extractor: PlotExtractor::new(ExtractorConfig::default()),
            charted_land: None,
            stationary: StationaryEchoes::default(),
            tracker: Tracker::new(TrackerConfig::default()),
            scan: Scan::default(),
            reports: Vec::new(),
            watch: TargetWatch::default(),
            alerts: AlertManager::default(),
            refused: None,
            monitor: None,
            monitor_last: None,
            language: Language::English,
            radar_library: None,
            radar_fix: None,
            ais: AisDecoder::new(),
            ais_judged: None,
            alerts_reported: 0,
            changed_alerts: Vec::new(),
            stepped: false,
            scanned: false,
            inspecting: None,
            trace_bearing_deg: None,
            last_fix_match: None,
        }
    }

    /// Monitors the route (seed 000 Ph1) on every fix.
    pub fn with_monitor(mut self, monitor: Monitor) -> Self {
        self.monitor = Some(monitor);
        self
    }

    pub fn monitor_mut(&mut self) -> Option<&mut Monitor> {
        self.monitor.as_mut()
    }

    /// Geo-referenced radar frames of earlier voyages, for the radar fix.
    pub fn with_radar_library(mut self, library: Arc<dyn FrameSource>) -> Self {
        self.radar_library = Some(library);
        self
    }

    pub fn set_radar_library(&mut self, library: Arc<dyn FrameSource>) {
        self.radar_library = Some(library);
    }

    /// Gives the engine the local plane it tracks in and the charted land: the land areas for
    /// own ship's on-land check, and what echoes as land (those with the piers and bridges,
    /// which a ship lies alongside or passes under) for plot extraction. Without a plane the
    /// engine takes one at the first position.
    pub fn with_chart(mut self, plane: LocalPlane, land: Option<Arc<LandMask>>, echoing: Option<Arc<LandMask>>) -> Self {
        self.plane = Some(plane);
        if let Some(l) = &land {
            self.estimator = self.estimator.clone().with_land(l.clone(), plane);
        }
        self.charted_land = echoing.or(land);
        self.extractor = PlotExtractor::new(ExtractorConfig {
            land: self.charted_land.clone(),
            ..ExtractorConfig::default()
        });
        self
    }

    /// The session's chart and route, for the display (the Picture carries it).
    pub fn with_session_chart(mut self, chart: Arc<SessionChart>) -> Self {
        self.chart = Some(chart);
        self
    }

    /// The time of the latest event taken.
    pub fn time(&self) -> Option<UtcTime> {
        self.time
    }

    /// The plots of the last complete scan (for the developer's views and tests).
    pub fn last_plots(&self) -> &[Plot] {
        &self.scan.last_plots
    }

    /// The tracker (for the developer's views and tests).
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// The radar image (tests and benchmarks; the display reads it from the Picture).
    pub fn radar_image(&self) -> &PolarImage {
        &self.radar
    }

    /// Alert changes with `seq >= from` (tests that follow the alerts without a session).
    pub fn alert_events_since(&self, from: u64) -> Vec<AlertEvent> {
        self.alerts.events_since(from).cloned().collect()
    }

    /// The sequence number the next alert change will get.
    pub fn alert_next_seq(&self) -> u64 {
        self.alerts.next_seq()
    }

    /// Takes one event; returns what it changed.
    pub fn handle(&mut self, ev: &SensorEvent) -> Changes<'_> {
        let t = ev.time();
        if self.time.is_none_or(|now| t > now) {
            self.time = Some(t);
        }
        self.stepped = false;
        self.scanned = false;
        match ev {
            SensorEvent::Nmea { line, .. } => self.nmea_line(t, line),
            SensorEvent::Radar(spoke) => {
                self.input.spokes += 1;
                let heading = self.heading_for(spoke);
                let image = Arc::make_mut(&mut self.radar);
                if image.write_spoke(spoke, heading).is_some() {
                    self.stationary.update_rows(image, image.last_write.0, image.last_write.1);
                }
                self.radar_spoke(spoke);
            }
        }
        if let Some(now) = self.time {
            self.estimator.check_integrity(now, matches!(ev, SensorEvent::Nmea { .. }), &mut self.alerts);
            self.radar_fix_step(now);
            self.estimator.dead_reckon(now);
            if self.ais_judged.is_none_or(|t| now.seconds_since(t) >= 1.0 || now < t) {
                self.ais_judged = Some(now);
                self.watch.ais_alerts(&self.ais_contacts(), now, &mut self.alerts);
            }
        }
        let own = self.estimator.own_ship();
        if matches!(own.source, PositionSource::DeadReckoning | PositionSource::RadarFix)
            && self.monitor_last.as_ref().is_none_or(|r| t.seconds_since(r.fix.time) >= 1.0)
        {
            self.monitor_step(t);
        }
        self.collect_alert_changes();
        Changes {
            time: self.time,
            alerts: &self.changed_alerts,
            monitor_step: self.monitor_last.as_ref().filter(|_| self.stepped),
            language: self.language,
            own_ship: self.estimator.own_ship(),
            scan: self.scanned.then_some((self.scan.scans, &self.reports[..])),
            track_frame: self.scan.frame,
        }
    }

    fn collect_alert_changes(&mut self) {
        self.changed_alerts.clear();
        if self.alerts.next_seq() > self.alerts_reported {
            self.changed_alerts.extend(self.alerts.events_since(self.alerts_reported).cloned());
            self.alerts_reported = self.alerts.next_seq();
        }
    }

    fn nmea_line(&mut self, t: UtcTime, line: &str) {
        self.input.nmea_lines += 1;
        match nmea::parse_line(line) {
            Ok(p) => {
                let rmc = matches!(&p.data, NmeaData::Fix(f) if f.sentence == "RMC");
                match &p.data {
                    NmeaData::Ais { line, .. } => {
                        self.ais.sentence(t, line);
                        self.ais.prune(t);
                    }
                    d => self.estimator.sentence(t, d),
                }
                let own = self.estimator.own_ship();
                if self.plane.is_none() {
                    // No chart (a real recording from anywhere): track in a plane touching the
                    // first position.
                    self.plane = own.position.map(LocalPlane::new);
                }
                if rmc && own.source == PositionSource::Gnss && own.last_fix == Some(t) {
                    self.monitor_step(t);
                }
            }
            Err(e) => {
                self.input.nmea_errors += 1;
                self.input.last_error = Some(e.to_string());
            }
        }
    }

    fn monitor_step(&mut self, now: UtcTime) {
        let own = self.estimator.own_ship();
        let (Some(m), Some(p)) = (self.monitor.as_mut(), own.position) else {
            return;
        };
        let r = m.step(Fix {
            time: now,
            position: p,
            cog_deg: own.cog_deg.unwrap_or(0.0),
            sog_kn: own.sog_kn.unwrap_or(0.0),
        });
        m.raise_alerts(&r, &mut self.alerts, self.language);
        self.monitor_last = Some(r);
        self.stepped = true;
    }

    /// The radar fix in progress: after the second sweep, match and propose (Ph2-A/B/C).
    fn radar_fix_step(&mut self, now: UtcTime) {
        let (Some(session), Some(lib)) = (self.radar_fix.as_mut(), self.radar_library.as_ref()) else {
            return;
        };
        // the heading went while the fix ran: the picture is head up now, and would be matched
        // against north-up frames
        if self.radar.head_up {
            self.refused = Some(HEAD_UP_FIX_REFUSED.into());
            self.radar_fix = None;
            return;
        }
        let own = self.estimator.own_ship();
        if let Err(why) = session.step(&self.radar, self.input.spokes, lib.as_ref(), own.position, own.cog_deg.unwrap_or(0.0), now) {
            self.refused = Some(why);
            self.radar_fix = None;
            return;
        }
        if let Some(i) = session.inspection().filter(|i| self.last_fix_match.as_ref().is_none_or(|l| l.at != i.at)) {
            self.last_fix_match = Some(i.clone());
        }
    }

    fn radar_fix_command(&mut self, c: &Command) {
        let now = self.time.unwrap_or_default();
        match c {
            Command::StartRadarFix => {
                let Some(lib) = self.radar_library.as_ref() else {
                    self.refused = Some("radar fix: no geo-referenced radar library is loaded".into());
                    return;
                };
                if self.input.spokes == 0 || self.estimator.own_ship().position.is_none() {
                    self.refused = Some("radar fix: needs the radar picture and an estimated position".into());
                    return;
                }
                // the library's pictures are north up: a head-up one would match them turned
                if self.radar.head_up {
                    self.refused = Some(HEAD_UP_FIX_REFUSED.into());
                    return;
                }
                self.radar_fix = Some(RadarFixSession::start(&self.radar, lib.as_ref(), self.input.spokes, now));
                self.refused = None;
            }
            Command::NextRadarFix => match self.radar_fix.as_mut() {
                Some(s) => {
                    if let Err(why) = s.next() {
                        self.refused = Some(why.into());
                    }
                }
                None => self.refused = Some("radar fix: no candidate to skip".into()),
            },
            Command::ConfirmRadarFix => {
                let Some((position, captured_at)) = self.radar_fix.as_ref().and_then(|s| s.confirmable()) else {
                    self.refused = Some("radar fix: nothing to confirm".into());
                    return;
                };
                self.estimator.confirm_radar_fix(position, captured_at, now);
                self.radar_fix = None;
                self.refused = None;
            }
            Command::CancelRadarFix => self.radar_fix = None,
            _ => {}
        }
    }

    /// Takes one of the navigator's commands.
    pub fn command(&mut self, c: &Command) {
        let now = self.time.unwrap_or_default();
        match c {
            Command::SetRadarRange { range_m } => Arc::make_mut(&mut self.radar).clear(*range_m),
            Command::SetPictureControls { controls } => self.picture_controls = *controls,
            Command::AcquireAt { position } => {
                if let Some(plane) = self.tracks_plane() {
                    let p = plane.to_local(*position);
                    self.watch.acquire_at(p, &self.reports);
                }
            }
            Command::AcquireAtOffset { east_m, north_m } => {
                if !self.scan.frame.on_chart() {
                    self.watch.acquire_at(EastNorth::new(*east_m, *north_m), &self.reports);
                }
            }
            Command::CancelTarget { id } => self.watch.cancel(*id),
            Command::SetGuardZone { zone_m } => self.watch.guard_zone_m = *zone_m,
            Command::SetSafetyContour { safety_contour_m } => match self.monitor.as_mut() {
                Some(m) if (0.0..=100.0).contains(safety_contour_m) => m.set_safety_contour(*safety_contour_m),
                _ => self.refused = Some(format!("safety contour {safety_contour_m} m: expected 0 … 100 m, with a route on a chart")),
            },
            Command::AcknowledgeAlert { key } => self.refused = self.alerts.acknowledge(*key, true, now).err().map(|e| e.to_string()),
            Command::SilenceAlert { key } => self.refused = self.alerts.silence(*key, now).err().map(|e| e.to_string()),
            Command::RestartMonitor => {
                for key in crate::core::monitor::ALERT_KEYS {
                    // a caution needs no acknowledgement; an alert not raised is no error here
                    let _ = self.alerts.acknowledge(key, true, now);
                }
                match self.monitor.as_mut() {
                    Some(m) => {
                        m.restart();
                        self.refused = None;
                    }
                    None => self.refused = Some("no route is loaded: nothing to restart".into()),
                }
            }
            Command::StartRadarFix | Command::ConfirmRadarFix | Command::NextRadarFix | Command::CancelRadarFix => self.radar_fix_command(c),
            Command::SetLanguage { korean } => {
                self.language = if *korean { Language::Korean } else { Language::English };
            }
            Command::SetCpaLimits { cpa_m, tcpa_s } => {
                self.watch.cpa_limit_m = cpa_m.max(0.0);
                self.watch.tcpa_limit_s = tcpa_s.max(0.0);
            }
            Command::PreferTalkers { talkers } => self.estimator.prefer_talkers(talkers.clone()),
            Command::Inspect { on, track } => self.set_inspecting(on.then_some(*track)),
            Command::TraceSpoke { bearing_deg } => {
                self.trace_bearing_deg = bearing_deg.filter(|b| b.is_finite());
                // from this scan on, not the next
                if self.inspecting.is_some() {
                    self.trace_next_spoke();
                }
            }
        }
    }

    /// Every AIS target heard, judged against the navigator's limits; joined to the radar's
    /// tracks while they are on the chart.
    fn ais_contacts(&self) -> Vec<crate::core::ais::AisContact> {
        let own = self.estimator.own_ship();
        crate::core::ais::contacts(
            &self.ais,
            self.time.unwrap_or_default(),
            self.plane.as_ref().and_then(|p| own.motion_in(p)).as_ref(),
            self.plane.as_ref(),
            if self.scan.frame.on_chart() { &self.reports } else { &[] },
            |cpa_m, tcpa_s, rel_speed_kn| self.watch.is_dangerous(cpa_m, tcpa_s, rel_speed_kn),
        )
    }

    /// The picture now.
    pub fn picture(&self) -> Picture {
        let own = self.estimator.own_ship();
        let radar = &self.radar;
        Picture {
            time: self.time,
            own_ship: own.clone(),
            radar: RadarStatus {
                frame: self.scan.frame,
                range_m: radar.range_m,
                spokes: radar.spokes,
                cells: radar.cells,
                sweep_bearing_deg: radar.sweep_row as f64 * 360.0 / radar.spokes as f64,
                last_spoke: radar.row_time.get(radar.sweep_row).copied().filter(|t| t.0 != i64::MIN),
                serial: radar.serial,
                controls: self.picture_controls,
                swing_deg: self.picture_swing_deg(),
                frame_changes: self.scan.frame_changes,
                last_frame_change: self.scan.shown_change,
            },
            input: self.input.clone(),
            targets: TargetPicture {
                targets: self.shown_targets(),
                cpa_limit_m: self.watch.cpa_limit_m,
                tcpa_limit_s: self.watch.tcpa_limit_s,
                guard_zone_m: self.watch.guard_zone_m,
                plots_last_scan: self.scan.last_plots.len(),
                scans: self.scan.scans,
            },
            alerts: self.alerts.active().into_iter().cloned().collect(),
            audible: self.alerts.audible(),
            refused: self.refused.clone(),
            language: self.language,
            radar_fix: self.radar_fix.as_ref().map(RadarFixSession::picture),
            has_radar_library: self.radar_library.is_some(),
            monitor: self.monitor.as_ref().map(|m| MonitorPicture {
                last: self.monitor_last.clone(),
                has_history: m.has_history(),
                fleet_library: m.history_source_status(),
                language: self.language,
                band_outline: self.band_outline(m),
                safety_contour_m: m.safety_contour_m(),
                route_check: m.route_check(),
            }),
            ais: self.ais_contacts(),
            ais_stats: self.ais.stats.clone(),
            relpos: self.relpos_view(),
            plane: self.plane,
            chart: self.chart.clone(),
            radar_image: self.radar.clone(),
            radar_fix_overlay: self
                .radar_fix
                .as_ref()
                .and_then(|s| s.overlay(self.radar_library.as_ref().map_or(crate::core::fix::FRAME_METRES_PER_PX, |l| l.metres_per_px()))),
            inspection: self.inspection_picture(),
        }
    }

    fn shown_targets(&self) -> Vec<crate::core::acquisition::Target> {
        let mut targets = self.watch.targets(&self.reports, self.tracker.tracks(), self.tracks_plane());
        targets.iter_mut().for_each(|t| self.drawn_past(&mut t.past));
        targets
    }

    /// The plane the tracks are in, when they are on the chart.
    fn tracks_plane(&self) -> Option<&LocalPlane> {
        self.plane.as_ref().filter(|_| self.scan.frame.on_chart())
    }

    /// Where a receiver of the nearby-ships message would put each shown target now.
    fn relpos_view(&self) -> Vec<RelposTarget> {
        let own = match (self.tracks_plane(), self.estimator.own_ship().position) {
            (Some(plane), Some(own)) => plane.to_local(own),
            // in the radar's own frame own ship is at the origin
            (None, _) => EastNorth::default(),
            (Some(_), None) => return Vec::new(),
        };
        self.watch
            .shown(&self.reports)
            .map(|r| RelposTarget {
                track: r.id,
                cell: crate::core::relpos::message::received_cell(r.position - own),
            })
            .collect()
    }

    /// Lookout's route band around the last monitor step, for the display.
    fn band_outline(&self, m: &Monitor) -> Option<Vec<LatLon>> {
        let band = self.monitor_last.as_ref()?.history.as_ref()?.areas.band?;
        Some(m.index().band_outline(band.along_m, band.xtd_m, 50.0))
    }
}

mod inspect;
mod scan;
use scan::Scan;
#[cfg(test)]
mod tests;
