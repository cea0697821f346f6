//! The engine: every [`SensorEvent`] and [`Command`] in, one [`Picture`] out.
//!
//! The engine is deterministic — the same events and commands give the same picture — because
//! it keeps no clock of its own: "now" is the time of the latest event. It parses NMEA lines
//! itself (so a simulator, a recording and a live feed all take the same path), keeps own
//! ship's state with its position source, and writes radar spokes into the north-up
//! [`PolarImage`].
//!
//! Radar targets: each spoke also goes through plot extraction ([`PlotExtractor`]); once a
//! revolution the plots go to the ATA [`Tracker`]. Tracks are *shown* (and alarmed) when
//! acquired — automatically inside the guard zone, or by the navigator's click — and until
//! cancelled; a shown target closer than the CPA limit within the TCPA limit is dangerous, and a
//! shown target the tracker loses raises a lost-target warning.
//!
//! Own-ship position: a GNSS fix is used while it is valid (quality not 0, RMC status A) and
//! fresh; after [`FIX_TIMEOUT_S`] without one the engine dead-reckons from the last trusted fix
//! with the last COG/SOG and says so (`PositionSource::DeadReckoning`). The full integrity
//! checks (jamming, spoofing) and the radar fix build on this in `gnss` and `fix`.

use crate::core::alerts::{Alert, AlertEvent, AlertManager, Category, Priority};
use crate::core::ata::{OwnMotion, Plot, TrackEvent, TrackReport, TrackStatus, Tracker, TrackerConfig};
use crate::core::chart::LandMask;
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane};
use crate::core::monitor::{Fix, Language, Monitor, StepResult};
use crate::core::nmea::{self, FixQuality, NmeaData};
use crate::core::radar::plots::{ExtractorConfig, PlotExtractor};
use crate::core::radar::{PolarImage, RANGE_CELLS, SPOKES_PER_REV};
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;

/// MSC.74(69): an indication within 5 s when no new position arrives.
pub const FIX_TIMEOUT_S: f64 = 5.0;

/// Where own ship's position comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PositionSource {
    /// No position yet.
    None,
    Gnss,
    DeadReckoning,
    /// A confirmed radar fix (seed 000 Ph2-D), and dead reckoning from it.
    RadarFix,
}

impl PositionSource {
    pub fn label(self) -> &'static str {
        match self {
            PositionSource::None => "NO POSITION",
            PositionSource::Gnss => "GNSS",
            PositionSource::DeadReckoning => "DR",
            PositionSource::RadarFix => "RADAR FIX + DR",
        }
    }
}

/// The radar fix in progress (seed 000 Ph2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum RadarFixPicture {
    /// Waiting for a second sweep (echoes in both are kept).
    Capturing { since: UtcTime },
    /// A candidate position for the navigator to confirm.
    Proposed {
        /// Where own ship was believed to be when the picture was taken.
        estimate: LatLon,
        captured_at: UtcTime,
        /// The reference frame's centre and time.
        reference_centre: LatLon,
        reference_id: i64,
        /// The candidate: where the current picture's centre lies.
        position: LatLon,
        jaccard: f64,
        heading_error_deg: f64,
        /// Candidate index (0: best, 1: runner-up) and how many there are.
        index: usize,
        candidates: usize,
        /// Side of the image window, metres.
        window_m: f64,
    },
}

#[derive(Debug, Clone)]
struct RadarFixState {
    first: Option<(crate::core::fix::image::BinaryImage, u64)>,
    since: UtcTime,
    proposal: Option<(RadarFixPicture, Vec<LatLon>, Vec<(f64, f64)>)>,
    /// The matched window of the current picture and the reference frame (for the overlay).
    images: Option<Arc<(crate::core::fix::image::BinaryImage, Arc<crate::core::fix::image::BinaryImage>)>>,
}

/// What the display overlays while a radar fix is proposed (DESIGN: the current picture blue,
/// the earlier voyage's yellow, both transparent where there is no echo).
#[derive(Debug, Clone, Copy)]
pub struct RadarFixImages<'a> {
    /// The current picture's window, north up, drawn centred on the candidate position.
    pub current: &'a crate::core::fix::image::BinaryImage,
    pub current_centre: LatLon,
    /// The earlier voyage's frame, north up, at its own centre.
    pub reference: &'a crate::core::fix::image::BinaryImage,
    pub reference_centre: LatLon,
    pub metres_per_px: f64,
    /// Changes when either image or the candidate changes (for texture caching).
    pub key: (i64, UtcTime, usize),
}

/// Own ship as the engine believes it to be.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OwnShip {
    pub position: Option<LatLon>,
    pub source: PositionSource,
    pub cog_deg: Option<f64>,
    pub sog_kn: Option<f64>,
    pub heading_deg: Option<f64>,
    pub water_speed_kn: Option<f64>,
    pub fix_quality: Option<FixQuality>,
    pub hdop: Option<f32>,
    pub satellites: Option<u32>,
    /// Time of the last trusted fix.
    pub last_fix: Option<UtcTime>,
    /// GNSS integrity (seed 000 Ph2 starts when it fails).
    pub gnss: crate::core::gnss::GnssFlags,
    /// One-sigma uncertainty of the dead-reckoned position, metres (while dead reckoning).
    pub dr_sigma_m: Option<f64>,
}

/// Counters of the NMEA input.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct InputStats {
    pub nmea_lines: u64,
    pub nmea_errors: u64,
    pub last_error: Option<String>,
    pub spokes: u64,
}

/// What the radar layer shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadarStatus {
    pub range_m: f64,
    pub spokes: usize,
    pub cells: usize,
    pub sweep_bearing_deg: f64,
    pub last_spoke: Option<UtcTime>,
    /// Write serial of the polar image (see [`PolarImage::rows_written_since`]).
    pub serial: u64,
}

/// How a target came to be shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Acquisition {
    /// Entered the guard zone.
    Auto,
    /// The navigator acquired it.
    Manual,
}

/// A tracked target as the display shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    pub track: TrackReport,
    pub position: LatLon,
    pub acquisition: Acquisition,
    /// CPA below the limit within the TCPA limit.
    pub dangerous: bool,
    /// Past plot positions in the local plane, oldest first.
    pub past: Vec<EastNorth>,
}

/// Targets and their settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetPicture {
    pub targets: Vec<Target>,
    pub cpa_limit_m: f64,
    pub tcpa_limit_s: f64,
    pub guard_zone_m: Option<(f64, f64)>,
    /// Plots of the last complete scan (for the developer's view).
    pub plots_last_scan: usize,
    pub scans: u64,
}

/// An immutable snapshot of everything the UI shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Picture {
    pub time: Option<UtcTime>,
    pub own_ship: OwnShip,
    pub radar: RadarStatus,
    pub input: InputStats,
    pub targets: TargetPicture,
    /// Active alerts, most important first (bridge alert management).
    pub alerts: Vec<Alert>,
    /// An alert sounds now.
    pub audible: bool,
    /// The last command the engine refused, and why.
    pub refused: Option<String>,
    /// Route monitoring (seed 000 Ph1), when a route is loaded.
    pub monitor: Option<MonitorPicture>,
    /// The radar fix in progress, if any.
    pub radar_fix: Option<RadarFixPicture>,
    /// A geo-referenced radar library is loaded.
    pub has_radar_library: bool,
    /// AIS targets heard, nearest first, with CPA/TCPA and their radar track when associated.
    pub ais: Vec<AisContact>,
    pub ais_stats: crate::core::ais::AisStats,
}

/// An AIS target as the display shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AisContact {
    pub target: crate::core::ais::AisTarget,
    /// Dead-reckoned from its last report to the picture's time with its COG/SOG.
    pub position: Option<LatLon>,
    pub range_m: Option<f64>,
    pub bearing_deg: Option<f64>,
    pub cpa_m: Option<f64>,
    pub tcpa_s: Option<f64>,
    /// Not heard for [`crate::core::ais::LOST_AFTER_S`].
    pub lost: bool,
    /// CPA below the limit within the TCPA limit.
    pub dangerous: bool,
    /// The radar track that is the same ship (MSC.192(79) 5.28: position, course and speed agree).
    pub track: Option<u32>,
}

/// An AIS target and a radar track are the same ship when their positions differ by less than
/// this plus [`AIS_ASSOCIATION_RANGE_FRACTION`] of the range…
pub const AIS_ASSOCIATION_M: f64 = 150.0;
pub const AIS_ASSOCIATION_RANGE_FRACTION: f64 = 0.02;
/// …their speeds by less than this…
pub const AIS_ASSOCIATION_SPEED_KN: f64 = 3.0;
/// …and, above 2 kn, their courses by less than this.
pub const AIS_ASSOCIATION_COURSE_DEG: f64 = 30.0;

/// What the route monitor last found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MonitorPicture {
    pub last: Option<StepResult>,
    pub has_history: bool,
    pub language: Language,
}

/// How long a lost-target warning stays up, seconds.
pub const LOST_WARNING_S: f64 = 60.0;
/// A click acquires the echo within this distance.
pub const ACQUIRE_RADIUS_M: f64 = 300.0;

/// The engine.
#[derive(Debug, Clone)]
pub struct Engine {
    time: Option<UtcTime>,
    own: OwnShip,
    last_fix_position: Option<LatLon>,
    radar: PolarImage,
    input: InputStats,
    plane: Option<LocalPlane>,
    extractor: PlotExtractor,
    tracker: Tracker,
    scan_plots: Vec<Plot>,
    last_plots: Vec<Plot>,
    spokes_in_scan: usize,
    plots_last_scan: usize,
    scans: u64,
    reports: Vec<TrackReport>,
    acquired: BTreeMap<u32, Acquisition>,
    cancelled: BTreeSet<u32>,
    pending_acquisitions: Vec<EastNorth>,
    lost: BTreeMap<u32, UtcTime>,
    guard_zone_m: Option<(f64, f64)>,
    cpa_limit_m: f64,
    tcpa_limit_s: f64,
    alerts: AlertManager,
    dangerous: BTreeSet<u32>,
    refused: Option<String>,
    monitor: Option<Monitor>,
    monitor_last: Option<StepResult>,
    language: Language,
    gnss: crate::core::gnss::GnssIntegrity,
    radar_library: Option<Arc<crate::core::fix::RadarLibrary>>,
    radar_fix: Option<RadarFixState>,
    last_fix_from_radar: bool,
    gnss_checked: Option<UtcTime>,
    /// Dead reckoning so far: (time, offset from the last trusted fix).
    dr_track: Option<(UtcTime, EastNorth)>,
    ais: crate::core::ais::AisDecoder,
}

impl Default for Engine {
    fn default() -> Self {
        Self::new(SPOKES_PER_REV, RANGE_CELLS, 3.0 * crate::core::geo::NM_M)
    }
}

impl Engine {
    pub fn new(spokes: usize, cells: usize, range_m: f64) -> Self {
        Engine {
            time: None,
            own: OwnShip {
                position: None,
                source: PositionSource::None,
                cog_deg: None,
                sog_kn: None,
                heading_deg: None,
                water_speed_kn: None,
                fix_quality: None,
                hdop: None,
                satellites: None,
                last_fix: None,
                gnss: Default::default(),
                dr_sigma_m: None,
            },
            last_fix_position: None,
            radar: PolarImage::new(spokes, cells, range_m),
            input: InputStats::default(),
            plane: None,
            extractor: PlotExtractor::new(ExtractorConfig::default()),
            tracker: Tracker::new(TrackerConfig::default()),
            scan_plots: Vec::new(),
            last_plots: Vec::new(),
            spokes_in_scan: 0,
            plots_last_scan: 0,
            scans: 0,
            reports: Vec::new(),
            acquired: BTreeMap::new(),
            cancelled: BTreeSet::new(),
            pending_acquisitions: Vec::new(),
            lost: BTreeMap::new(),
            guard_zone_m: Some((0.05 * crate::core::geo::NM_M, 6.0 * crate::core::geo::NM_M)),
            cpa_limit_m: 0.5 * crate::core::geo::NM_M,
            tcpa_limit_s: 12.0 * 60.0,
            alerts: AlertManager::default(),
            dangerous: BTreeSet::new(),
            refused: None,
            monitor: None,
            monitor_last: None,
            language: Language::English,
            gnss: crate::core::gnss::GnssIntegrity::new(Default::default()),
            radar_library: None,
            radar_fix: None,
            last_fix_from_radar: false,
            gnss_checked: None,
            dr_track: None,
            ais: crate::core::ais::AisDecoder::new(),
        }
    }

    /// Monitors the route (seed 000 Ph1) on every fix.
    pub fn with_monitor(mut self, monitor: Monitor) -> Self {
        self.monitor = Some(monitor);
        self
    }

    pub fn monitor(&self) -> Option<&Monitor> {
        self.monitor.as_ref()
    }

    pub fn monitor_mut(&mut self) -> Option<&mut Monitor> {
        self.monitor.as_mut()
    }

    /// Geo-referenced radar frames of earlier voyages, for the radar fix.
    pub fn with_radar_library(mut self, library: Arc<crate::core::fix::RadarLibrary>) -> Self {
        self.radar_library = Some(library);
        self
    }

    pub fn set_radar_library(&mut self, library: Arc<crate::core::fix::RadarLibrary>) {
        self.radar_library = Some(library);
    }

    /// The radar fix: after the second sweep, match and propose (Ph2-A/B/C).
    fn radar_fix_step(&mut self, now: UtcTime) {
        use crate::core::fix::{WindowConfig, capture_frame, image_window, matching, select_reference};
        let (Some(state), Some(lib)) = (self.radar_fix.as_mut(), self.radar_library.clone()) else {
            return;
        };
        if state.proposal.is_some() {
            return;
        }
        let Some((first, spokes_then)) = &state.first else { return };
        if self.input.spokes < spokes_then + self.radar.spokes as u64 {
            return;
        }
        let (mpp, side) = (lib.metres_per_px(), lib.side_px());
        let picture = first.and(&capture_frame(&self.radar, mpp, side, crate::core::fix::FRAME_THRESHOLD));
        let (Some(estimate), cog) = (self.own.position, self.own.cog_deg.unwrap_or(0.0)) else {
            return;
        };
        let Some(reference) = select_reference(&lib.frames, estimate, cog, 300.0, 3000.0).cloned() else {
            self.refused = Some("radar fix: no frame of an earlier voyage within 3 km of the estimated position".into());
            self.radar_fix = None;
            return;
        };
        let image = lib.image_of(reference.id).expect("indexed frame").clone();
        let window = image_window(&picture, mpp, self.radar.range_m, &WindowConfig::default());
        let rplane = LocalPlane::new(reference.centre);
        let est = rplane.to_local(estimate);
        let start = ((est.east_m / mpp).round() as i32, (-est.north_m / mpp).round() as i32);
        let cfg = matching::MatchConfig::default();
        match matching::exhaustive_search(&window, &image, start, &cfg) {
            Ok(r) => {
                let to_pos = |c: &matching::Candidate| rplane.to_latlon(EastNorth::new(c.dx_px as f64 * mpp, -(c.dy_px as f64) * mpp));
                let cands: Vec<matching::Candidate> = std::iter::once(r.best).chain(r.runner_up).collect();
                let positions: Vec<LatLon> = cands.iter().map(to_pos).collect();
                let scores: Vec<(f64, f64)> = cands.iter().map(|c| (c.jaccard, c.heading_deg)).collect();
                let pic = RadarFixPicture::Proposed {
                    estimate,
                    // the picture keeps the echoes of both sweeps: it shows own ship midway
                    captured_at: state.since.plus_seconds(now.seconds_since(state.since) / 2.0),
                    reference_centre: reference.centre,
                    reference_id: reference.id,
                    position: positions[0],
                    jaccard: scores[0].0,
                    heading_error_deg: scores[0].1,
                    index: 0,
                    candidates: positions.len(),
                    window_m: window.width as f64 * mpp,
                };
                state.proposal = Some((pic, positions, scores));
                state.images = Some(Arc::new((window, image)));
            }
            Err(e) => {
                self.refused = Some(format!("radar fix: {e}"));
                self.radar_fix = None;
            }
        }
    }

    fn radar_fix_command(&mut self, c: &Command) {
        let now = self.time.unwrap_or_default();
        match c {
            Command::StartRadarFix => {
                if self.radar_library.is_none() {
                    self.refused = Some("radar fix: no geo-referenced radar library is loaded".into());
                    return;
                }
                if self.input.spokes == 0 || self.own.position.is_none() {
                    self.refused = Some("radar fix: needs the radar picture and an estimated position".into());
                    return;
                }
                let lib = self.radar_library.as_ref().expect("checked above");
                let first = crate::core::fix::capture_frame(&self.radar, lib.metres_per_px(), lib.side_px(), crate::core::fix::FRAME_THRESHOLD);
                self.radar_fix = Some(RadarFixState {
                    first: Some((first, self.input.spokes)),
                    since: now,
                    proposal: None,
                    images: None,
                });
                self.refused = None;
            }
            Command::NextRadarFix => {
                let Some((
                    RadarFixPicture::Proposed {
                        index,
                        position,
                        jaccard,
                        heading_error_deg,
                        ..
                    },
                    positions,
                    scores,
                )) = self.radar_fix.as_mut().and_then(|s| s.proposal.as_mut())
                else {
                    self.refused = Some("radar fix: no candidate to skip".into());
                    return;
                };
                if *index + 1 >= positions.len() {
                    self.refused = Some("radar fix: no more candidates; start again or cancel".into());
                    return;
                }
                *index += 1;
                *position = positions[*index];
                (*jaccard, *heading_error_deg) = scores[*index];
            }
            Command::ConfirmRadarFix => {
                let Some((RadarFixPicture::Proposed { position, captured_at, .. }, _, _)) = self.radar_fix.as_ref().and_then(|s| s.proposal.clone()) else {
                    self.refused = Some("radar fix: nothing to confirm".into());
                    return;
                };
                // Ph2-D ②: moved on for the time the matching took (gyro/log and current when known)
                let moved = LocalPlane::new(position).to_latlon(self.dr_velocity() * now.seconds_since(captured_at).max(0.0));
                self.own.position = Some(moved);
                self.own.last_fix = Some(now);
                self.last_fix_position = Some(moved);
                self.dr_track = None;
                self.own.source = PositionSource::RadarFix;
                self.last_fix_from_radar = true;
                self.radar_fix = None;
                self.refused = None;
            }
            Command::CancelRadarFix => self.radar_fix = None,
            _ => {}
        }
    }

    /// The language of alert and monitor messages.
    pub fn picture_language(&self) -> Language {
        self.language
    }

    /// Alert changes with `seq >= from` (for the recorder).
    pub fn alert_events_since(&self, from: u64) -> Vec<AlertEvent> {
        self.alerts.events_since(from).cloned().collect()
    }

    pub fn alert_next_seq(&self) -> u64 {
        self.alerts.next_seq()
    }

    fn monitor_step(&mut self, now: UtcTime) {
        let (Some(m), Some(p)) = (self.monitor.as_mut(), self.own.position) else {
            return;
        };
        let r = m.step(Fix {
            time: now,
            position: p,
            cog_deg: self.own.cog_deg.unwrap_or(0.0),
            sog_kn: self.own.sog_kn.unwrap_or(0.0),
        });
        m.raise_alerts(&r, &mut self.alerts, self.language);
        self.monitor_last = Some(r);
    }

    /// Gives the engine the local plane it tracks in and the charted land that plot extraction
    /// ignores. Without one the engine takes a plane at the first position it is given.
    pub fn with_chart(mut self, plane: LocalPlane, land: Option<Arc<LandMask>>) -> Self {
        self.plane = Some(plane);
        if let Some(l) = &land {
            self.gnss = self.gnss.clone().with_land(l.clone(), plane);
        }
        self.extractor = PlotExtractor::new(ExtractorConfig {
            land,
            ..ExtractorConfig::default()
        });
        self
    }

    /// The plots of the last complete scan (for the developer's views and tests).
    pub fn last_plots(&self) -> &[Plot] {
        &self.last_plots
    }

    /// The tracker (for the developer's views and tests).
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    fn own_motion(&self) -> Option<OwnMotion> {
        let plane = self.plane.as_ref()?;
        let p = plane.to_local(self.own.position?);
        let v = EastNorth::from_polar(self.own.sog_kn.unwrap_or(0.0) * KN_MS, self.own.cog_deg.unwrap_or(0.0));
        Some(OwnMotion { position: p, velocity: v })
    }

    fn radar_spoke(&mut self, spoke: &crate::core::sensors::Spoke) {
        // a spoke that cannot be placed (no azimuth resolution, no samples, no range) is ignored
        if spoke.spokes_per_rev == 0 || spoke.samples.is_empty() || !(spoke.range_m > 0.0) {
            return;
        }
        let Some(own) = self.own_motion() else { return };
        let Some(bearing) = spoke
            .bearing_deg()
            .or_else(|| {
                self.own
                    .heading_deg
                    .map(|h| crate::core::geo::wrap_360(h + spoke.angle_rel_bow as f64 * 360.0 / spoke.spokes_per_rev as f64))
            })
            .filter(|b| b.is_finite())
        else {
            return;
        };
        self.extractor.push_spoke(
            &spoke.samples,
            bearing,
            spoke.time,
            own.position,
            spoke.metres_per_sample(),
            spoke.spokes_per_rev,
            &mut self.scan_plots,
        );
        self.spokes_in_scan += 1;
        if self.spokes_in_scan >= spoke.spokes_per_rev as usize {
            self.spokes_in_scan = 0;
            self.end_of_scan(spoke.time, own);
        }
    }

    fn end_of_scan(&mut self, now: UtcTime, own: OwnMotion) {
        let plots = std::mem::take(&mut self.scan_plots);
        self.plots_last_scan = plots.len();
        self.scans += 1;
        let events = self.tracker.step(&plots, &own);
        self.last_plots = plots;
        for e in events {
            if let TrackEvent::Lost { id } = e {
                if self.acquired.remove(&id).is_some() {
                    self.lost.insert(id, now);
                }
            }
        }
        self.lost.retain(|_, t| now.seconds_since(*t) <= LOST_WARNING_S);
        self.reports = self.tracker.reports(now, &own);
        self.raise_target_alerts(now);
        for r in &self.reports {
            if r.status != TrackStatus::Firm || self.acquired.contains_key(&r.id) || self.cancelled.contains(&r.id) {
                continue;
            }
            if let Some(i) = self.pending_acquisitions.iter().position(|p| (*p - r.position).norm_m() <= ACQUIRE_RADIUS_M) {
                self.pending_acquisitions.remove(i);
                self.acquired.insert(r.id, Acquisition::Manual);
            } else if let Some((inner, outer)) = self.guard_zone_m {
                if (inner..=outer).contains(&r.range_m) {
                    self.acquired.insert(r.id, Acquisition::Auto);
                }
            }
        }
    }

    /// The radar image, for the display to upload the rows it has not seen.
    /// Own ship's position as NMEA 0183 GGA and RMC (`talker` e.g. "EC"), with its source: a
    /// GNSS position as received (quality 1, mode A), a dead-reckoned or radar-fixed one as
    /// estimated (GGA quality 6, RMC mode E), so that other equipment is never told a DR
    /// position is a GNSS fix. `None` without a position.
    pub fn own_ship_nmea(&self, talker: &str) -> Option<[String; 2]> {
        let (t, p) = (self.time?, self.own.position?);
        let q = match self.own.source {
            PositionSource::Gnss => FixQuality::Gps,
            PositionSource::DeadReckoning | PositionSource::RadarFix => FixQuality::Estimated,
            PositionSource::None => return None,
        };
        let (sog, cog) = (self.own.sog_kn.unwrap_or(0.0), self.own.cog_deg.unwrap_or(0.0));
        Some([
            crate::core::nmea::gga(talker, t, Some(p), q, self.own.satellites.unwrap_or(0), self.own.hdop.unwrap_or(99.9)),
            crate::core::nmea::rmc(talker, t, Some(p), q, sog, cog),
        ])
    }

    /// The time of the latest event taken.
    pub fn time(&self) -> Option<UtcTime> {
        self.time
    }

    /// The route monitor's latest step.
    pub fn last_monitor_step(&self) -> Option<&StepResult> {
        self.monitor_last.as_ref()
    }

    /// Own ship's position as the engine believes it.
    pub fn own_position(&self) -> Option<LatLon> {
        self.own.position
    }

    /// The images of the radar fix being proposed, for the blue/yellow overlay.
    pub fn radar_fix_images(&self) -> Option<RadarFixImages<'_>> {
        let s = self.radar_fix.as_ref()?;
        let images = s.images.as_ref()?;
        let (
            RadarFixPicture::Proposed {
                position,
                reference_centre,
                reference_id,
                captured_at,
                index,
                ..
            },
            _,
            _,
        ) = s.proposal.as_ref()?
        else {
            return None;
        };
        Some(RadarFixImages {
            current: &images.0,
            current_centre: *position,
            reference: &images.1,
            reference_centre: *reference_centre,
            metres_per_px: self.radar_library.as_ref().map_or(crate::core::fix::FRAME_METRES_PER_PX, |l| l.metres_per_px()),
            key: (*reference_id, *captured_at, *index),
        })
    }

    /// Radar spokes taken so far.
    pub fn input_spokes(&self) -> u64 {
        self.input.spokes
    }

    pub fn radar_image(&self) -> &PolarImage {
        &self.radar
    }

    pub fn handle(&mut self, ev: &SensorEvent) {
        let t = ev.time();
        if self.time.is_none_or(|now| t > now) {
            self.time = Some(t);
        }
        match ev {
            SensorEvent::Nmea { line, .. } => {
                self.input.nmea_lines += 1;
                match nmea::parse_line(line) {
                    Ok(p) => {
                        let rmc = matches!(&p.data, NmeaData::Fix(f) if f.sentence == "RMC");
                        self.apply_nmea(t, p.data);
                        if self.plane.is_none() {
                            // No chart (a real recording from anywhere): track in a plane
                            // touching the first position.
                            self.plane = self.own.position.map(LocalPlane::new);
                        }
                        if rmc && self.own.source == PositionSource::Gnss && self.own.last_fix == Some(t) {
                            self.monitor_step(t);
                        }
                    }
                    Err(e) => {
                        self.input.nmea_errors += 1;
                        self.input.last_error = Some(e.to_string());
                    }
                }
            }
            SensorEvent::Radar(spoke) => {
                self.input.spokes += 1;
                self.radar.write_spoke(spoke, self.own.heading_deg);
                self.radar_spoke(spoke);
            }
        }
        if let Some(now) = self.time {
            // GNSS conditions change with NMEA; between sentences only the loss timer runs,
            // so spokes (tens of thousands a second) check it at most every 0.1 s
            let nmea = matches!(ev, SensorEvent::Nmea { .. });
            if nmea || self.gnss_checked.is_none_or(|t| now.seconds_since(t) >= 0.1) {
                self.gnss_checked = Some(now);
                self.raise_gnss_alerts(now);
            }
            self.radar_fix_step(now);
        }
        self.update_dead_reckoning();
        if matches!(self.own.source, PositionSource::DeadReckoning | PositionSource::RadarFix)
            && self.monitor_last.as_ref().is_none_or(|r| t.seconds_since(r.fix.time) >= 1.0)
        {
            self.monitor_step(t);
        }
    }

    pub fn command(&mut self, c: &Command) {
        match c {
            Command::SetRadarRange { range_m } => self.radar.clear(*range_m),
            Command::AcquireAt { position } => {
                let Some(plane) = self.plane.as_ref() else { return };
                let p = plane.to_local(*position);
                let nearest = self
                    .reports
                    .iter()
                    .filter(|r| r.status != TrackStatus::Lost)
                    .map(|r| ((r.position - p).norm_m(), r.id))
                    .filter(|(d, _)| *d <= ACQUIRE_RADIUS_M)
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                match nearest {
                    Some((_, id)) => {
                        self.cancelled.remove(&id);
                        self.acquired.insert(id, Acquisition::Manual);
                    }
                    // no track there yet: the next one that firms up there is acquired
                    None => self.pending_acquisitions.push(p),
                }
            }
            Command::CancelTarget { id } => {
                self.acquired.remove(id);
                self.lost.remove(id);
                self.cancelled.insert(*id);
            }
            Command::SetGuardZone { zone_m } => self.guard_zone_m = *zone_m,
            Command::AcknowledgeAlert { key } => {
                let now = self.time.unwrap_or_default();
                self.refused = self.alerts.acknowledge(key, true, now).err().map(|e| e.to_string());
            }
            Command::SilenceAlert { key } => {
                let now = self.time.unwrap_or_default();
                self.refused = self.alerts.silence(key, now).err().map(|e| e.to_string());
            }
            Command::RestartMonitor => {
                let now = self.time.unwrap_or_default();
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
                self.cpa_limit_m = cpa_m.max(0.0);
                self.tcpa_limit_s = tcpa_s.max(0.0);
            }
        }
    }

    fn apply_nmea(&mut self, t: UtcTime, d: NmeaData) {
        match d {
            NmeaData::Fix(f) => {
                let valid = f.quality != FixQuality::Invalid && f.quality != FixQuality::Estimated;
                if f.sentence == "GGA" || f.sentence == "GNS" {
                    self.own.hdop = f.hdop;
                    self.own.satellites = f.satellites;
                }
                if let (true, Some(p)) = (valid, f.position) {
                    let dr = self.dead_reckoned(t);
                    self.gnss.fix(t, p, f.sog_kn, f.cog_deg, f.hdop, f.satellites, dr);
                    self.own.fix_quality = Some(f.quality);
                    // an untrusted fix (a jump, a drift, on land) moves nothing: dead reckoning goes on
                    if self.gnss.flags().trusted() {
                        self.last_fix_from_radar = false;
                        self.own.position = Some(p);
                        self.own.source = PositionSource::Gnss;
                        self.own.last_fix = Some(t);
                        self.last_fix_position = Some(p);
                        self.dr_track = None;
                        if let Some(c) = f.cog_deg {
                            self.own.cog_deg = Some(c);
                        }
                        if let Some(s) = f.sog_kn {
                            self.own.sog_kn = Some(s);
                        }
                    }
                } else if f.sentence == "GGA" || f.sentence == "RMC" {
                    self.own.fix_quality = Some(f.quality);
                    if !valid {
                        self.gnss.no_fix(t);
                    }
                }
            }
            NmeaData::CourseSpeed { cog_deg, sog_kn } => {
                if cog_deg.is_some() {
                    self.own.cog_deg = cog_deg;
                }
                if sog_kn.is_some() {
                    self.own.sog_kn = sog_kn;
                }
            }
            NmeaData::Heading { true_deg, .. } => {
                self.own.heading_deg = Some(true_deg);
                self.gnss.heading(true_deg);
            }
            NmeaData::WaterSpeed { speed_kn, .. } => {
                self.own.water_speed_kn = Some(speed_kn);
                self.gnss.water_speed(speed_kn);
            }
            NmeaData::Ais { line, .. } => {
                self.ais.sentence(t, &line);
                self.ais.prune(t);
            }
            NmeaData::Satellites { sentence, total, snr } => self.gnss.satellites(sentence, total, &snr),
            NmeaData::Time { .. } | NmeaData::Other { .. } => {}
        }
    }

    /// Where dead reckoning from the last trusted fix puts the ship at `t`.
    /// Own ship's velocity for dead reckoning: the gyro heading and the log's speed through the
    /// water plus the current GNSS and the water track agreed on before GNSS was lost; without
    /// gyro, log or a current estimate, the last course and speed over ground.
    fn dr_velocity(&self) -> EastNorth {
        match (self.own.heading_deg, self.own.water_speed_kn, self.gnss.current()) {
            (Some(h), Some(stw), Some(current)) => EastNorth::from_polar(stw * KN_MS, h) + current,
            _ => EastNorth::from_polar(self.own.sog_kn.unwrap_or(0.0) * KN_MS, self.own.cog_deg.unwrap_or(0.0)),
        }
    }

    /// The dead-reckoned position at `t`: from the last trusted fix, integrated step by step so
    /// that the gyro's turns are followed.
    fn dead_reckoned(&self, t: UtcTime) -> Option<LatLon> {
        let p0 = self.last_fix_position?;
        Some(LocalPlane::new(p0).to_latlon(self.dr_offset_at(t)?))
    }

    /// How far dead reckoning has carried own ship from the last trusted fix by `t`.
    fn dr_offset_at(&self, t: UtcTime) -> Option<EastNorth> {
        let fix_t = self.own.last_fix?;
        let (since, offset) = self.dr_track.filter(|(s, _)| *s >= fix_t).unwrap_or((fix_t, EastNorth::default()));
        Some(offset + self.dr_velocity() * t.seconds_since(since).max(0.0))
    }

    fn raise_gnss_alerts(&mut self, now: UtcTime) {
        self.gnss.tick(now);
        let f = self.gnss.flags();
        self.own.gnss = f;
        let conditions = [
            ("gnss:lost", Priority::Alarm, f.lost, "GNSS position lost: dead reckoning".to_string()),
            (
                "gnss:jamming",
                Priority::Warning,
                f.jamming_db.is_some(),
                format!(
                    "GNSS jamming suspected: signal strength down {:.0} dB on nearly every satellite",
                    f.jamming_db.unwrap_or(0.0)
                ),
            ),
            (
                "gnss:jump",
                Priority::Alarm,
                f.jump_m.is_some(),
                format!(
                    "GNSS position jumped {:.1} NM: possible spoofing, dead reckoning",
                    f.jump_m.unwrap_or(0.0) / crate::core::geo::NM_M
                ),
            ),
            (
                "gnss:drift",
                Priority::Alarm,
                f.drift_kn.is_some(),
                format!(
                    "GNSS drifting {:.2} kn from the water track: possible spoofing, dead reckoning",
                    f.drift_kn.unwrap_or(0.0)
                ),
            ),
            (
                "gnss:on_land",
                Priority::Alarm,
                f.on_land,
                "GNSS position on land: possible spoofing".to_string(),
            ),
            (
                "gnss:degraded",
                Priority::Caution,
                f.degraded,
                format!(
                    "GNSS degraded: HDOP {}, {} satellites",
                    self.own.hdop.map_or("-".into(), |h| format!("{h:.1}")),
                    self.own.satellites.map_or("-".into(), |n| n.to_string())
                ),
            ),
        ];
        for (key, priority, active, text) in conditions {
            self.alerts.condition(key, priority, Category::B, &text, active, now);
        }
        self.alerts.tick(now);
    }

    fn update_dead_reckoning(&mut self) {
        let (Some(now), Some(fix_t)) = (self.time, self.own.last_fix) else { return };
        let age = now.seconds_since(fix_t);
        self.own.dr_sigma_m = None;
        if age <= FIX_TIMEOUT_S && self.gnss.flags().trusted() {
            return;
        }
        // dead reckoning from the last trusted fix (GNSS, or a confirmed radar fix)
        self.own.dr_sigma_m = Some(self.gnss.dr_sigma_m(age));
        self.own.position = self.dead_reckoned(now);
        self.dr_track = self.dr_offset_at(now).map(|o| (now, o));
        let v = self.dr_velocity();
        if self.gnss.current().is_some() && self.own.heading_deg.is_some() && self.own.water_speed_kn.is_some() {
            // the estimated course and speed over ground are those of the dead reckoning
            self.own.cog_deg = Some(v.bearing_deg());
            self.own.sog_kn = Some(v.norm_m() / KN_MS);
        }
        self.own.source = if self.last_fix_from_radar {
            PositionSource::RadarFix
        } else {
            PositionSource::DeadReckoning
        };
    }

    /// The picture now.
    pub fn picture(&self) -> Picture {
        Picture {
            time: self.time,
            own_ship: self.own.clone(),
            radar: RadarStatus {
                range_m: self.radar.range_m,
                spokes: self.radar.spokes,
                cells: self.radar.cells,
                sweep_bearing_deg: self.radar.sweep_row as f64 * 360.0 / self.radar.spokes as f64,
                last_spoke: self.radar.row_time.get(self.radar.sweep_row).copied().filter(|t| t.0 != i64::MIN),
                serial: self.radar.serial,
            },
            input: self.input.clone(),
            targets: self.target_picture(),
            alerts: self.alerts.active().into_iter().cloned().collect(),
            audible: self.alerts.audible(),
            refused: self.refused.clone(),
            radar_fix: self.radar_fix.as_ref().map(|s| match &s.proposal {
                Some((p, _, _)) => p.clone(),
                None => RadarFixPicture::Capturing { since: s.since },
            }),
            has_radar_library: self.radar_library.is_some(),
            monitor: self.monitor.as_ref().map(|m| MonitorPicture {
                last: self.monitor_last.clone(),
                has_history: m.has_history(),
                language: self.language,
            }),
            ais: self.ais_picture(),
            ais_stats: self.ais.stats.clone(),
        }
    }

    fn ais_picture(&self) -> Vec<AisContact> {
        let now = self.time.unwrap_or_default();
        let own = self.own_motion();
        let mut out: Vec<AisContact> = self
            .ais
            .targets()
            .map(|t| {
                let position = match (t.position, t.last_position) {
                    (Some(p), Some(at)) => {
                        let dt = now.seconds_since(at).clamp(0.0, crate::core::ais::LOST_AFTER_S);
                        match (t.sog_kn, t.cog_deg) {
                            (Some(v), Some(c)) if v > 0.0 => Some(crate::core::geo::rhumb_direct(p, c, v * KN_MS * dt)),
                            _ => Some(p),
                        }
                    }
                    _ => None,
                };
                let lost = now.seconds_since(t.last_heard) > crate::core::ais::LOST_AFTER_S;
                let (mut range_m, mut bearing_deg, mut cpa_m, mut tcpa_s) = (None, None, None, None);
                if let (Some(p), Some(own), Some(plane)) = (position, own.as_ref(), self.plane.as_ref()) {
                    let rel = plane.to_local(p) - own.position;
                    range_m = Some(rel.norm_m());
                    bearing_deg = Some(rel.bearing_deg());
                    let v = EastNorth::from_polar(t.sog_kn.unwrap_or(0.0) * KN_MS, t.cog_deg.unwrap_or(0.0));
                    let c = crate::core::ata::cpa::cpa(rel, v - own.velocity);
                    cpa_m = Some(c.cpa_m);
                    tcpa_s = Some(c.tcpa_s);
                }
                let dangerous = !lost && matches!((cpa_m, tcpa_s), (Some(c), Some(t)) if c < self.cpa_limit_m && t >= 0.0 && t < self.tcpa_limit_s);
                AisContact {
                    target: t.clone(),
                    position,
                    range_m,
                    bearing_deg,
                    cpa_m,
                    tcpa_s,
                    lost,
                    dangerous,
                    track: None,
                }
            })
            .collect();
        // Association, nearest pairs first, one track per AIS target.
        if let Some(plane) = &self.plane {
            let mut pairs = Vec::new();
            for (i, a) in out.iter().enumerate() {
                let (Some(p), false) = (a.position, a.lost) else { continue };
                for r in self.reports.iter().filter(|r| r.status == TrackStatus::Firm) {
                    let d = (plane.to_local(p) - r.position).norm_m();
                    let gate = AIS_ASSOCIATION_M + AIS_ASSOCIATION_RANGE_FRACTION * r.range_m;
                    let sog = a.target.sog_kn.unwrap_or(0.0);
                    let speed_ok = (sog - r.speed_kn).abs() < AIS_ASSOCIATION_SPEED_KN;
                    let course_ok = sog < 2.0
                        || a.target
                            .cog_deg
                            .is_some_and(|c| crate::core::geo::wrap_180(c - r.course_deg).abs() < AIS_ASSOCIATION_COURSE_DEG);
                    if d < gate && speed_ok && course_ok {
                        pairs.push((d, i, r.id));
                    }
                }
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut used = BTreeSet::new();
            for (_, i, id) in pairs {
                if out[i].track.is_none() && used.insert(id) {
                    out[i].track = Some(id);
                }
            }
        }
        out.sort_by(|a, b| a.range_m.unwrap_or(f64::MAX).total_cmp(&b.range_m.unwrap_or(f64::MAX)));
        out
    }

    /// CPA/TCPA alarms (category A) and lost-target warnings through the alert state machine.
    fn raise_target_alerts(&mut self, now: UtcTime) {
        let mut now_dangerous = BTreeSet::new();
        for r in &self.reports {
            if !self.acquired.contains_key(&r.id) {
                continue;
            }
            let dangerous = r.status == TrackStatus::Firm && r.cpa_m < self.cpa_limit_m && r.tcpa_s >= 0.0 && r.tcpa_s < self.tcpa_limit_s;
            if dangerous {
                now_dangerous.insert(r.id);
                let text = format!(
                    "CPA/TCPA target {}: CPA {:.2} NM in {:.1} min",
                    r.id,
                    r.cpa_m / crate::core::geo::NM_M,
                    r.tcpa_s / 60.0
                );
                self.alerts.condition(&format!("cpa:{}", r.id), Priority::Alarm, Category::A, &text, true, now);
            }
        }
        for id in self.dangerous.difference(&now_dangerous).copied().collect::<Vec<_>>() {
            self.alerts.condition(&format!("cpa:{id}"), Priority::Alarm, Category::A, "", false, now);
        }
        self.dangerous = now_dangerous;
        for (id, _) in &self.lost {
            self.alerts
                .condition(&format!("lost:{id}"), Priority::Warning, Category::B, &format!("Lost target {id}"), true, now);
        }
        let gone: Vec<String> = self
            .alerts
            .active()
            .iter()
            .filter(|a| a.key.starts_with("lost:"))
            .map(|a| a.key.clone())
            .filter(|k| k[5..].parse::<u32>().is_ok_and(|id| !self.lost.contains_key(&id)))
            .collect();
        for k in gone {
            self.alerts.condition(&k, Priority::Warning, Category::B, "", false, now);
        }
        self.alerts.tick(now);
    }

    fn target_picture(&self) -> TargetPicture {
        let mut targets = Vec::new();
        if let Some(plane) = &self.plane {
            for r in &self.reports {
                let Some(&acquisition) = self.acquired.get(&r.id) else { continue };
                let dangerous = self.dangerous.contains(&r.id);
                let past = self
                    .tracker
                    .tracks()
                    .iter()
                    .find(|t| t.id == r.id)
                    .map(|t| t.history.iter().map(|h| h.1).collect())
                    .unwrap_or_default();
                targets.push(Target {
                    track: r.clone(),
                    position: plane.to_latlon(r.position),
                    acquisition,
                    dangerous,
                    past,
                });
            }
        }
        TargetPicture {
            targets,
            cpa_limit_m: self.cpa_limit_m,
            tcpa_limit_s: self.tcpa_limit_s,
            guard_zone_m: self.guard_zone_m,
            plots_last_scan: self.plots_last_scan,
            scans: self.scans,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::nmea::{gga, hdt, rmc};

    fn fix(t: UtcTime, q: FixQuality) -> Vec<SensorEvent> {
        let p = LatLon::new(37.4, 126.5);
        vec![
            SensorEvent::Nmea {
                time: t,
                line: gga("GP", t, Some(p), q, 9, 0.9),
            },
            SensorEvent::Nmea {
                time: t,
                line: rmc("GP", t, Some(p), q, 10.0, 90.0),
            },
        ]
    }

    #[test]
    fn gnss_then_dead_reckoning_after_five_seconds() {
        let t0 = UtcTime::parse_iso("2026-06-01T00:00:00Z").unwrap();
        let mut e = Engine::default();
        for ev in fix(t0, FixQuality::Gps) {
            e.handle(&ev);
        }
        assert_eq!(e.picture().own_ship.source, PositionSource::Gnss);
        // silence: after 5 s without a fix the engine dead-reckons
        let mut quiet = e.clone();
        for s in 1..=6 {
            quiet.handle(&SensorEvent::Nmea {
                time: t0.plus_seconds(s as f64),
                line: hdt("HE", 90.0),
            });
            assert_eq!(quiet.picture().own_ship.source == PositionSource::DeadReckoning, s > 5, "silent at {s} s");
        }
        assert!(e.own_ship_nmea("EC").unwrap()[0].contains(",1,"), "a GNSS position goes out as quality 1");
        // a receiver that says it has no fix: dead reckoning at once, and the loss alarm
        for s in 1..=6 {
            for ev in fix(t0.plus_seconds(s as f64), FixQuality::Invalid) {
                e.handle(&ev);
            }
            let pic = e.picture();
            assert_eq!(pic.own_ship.source, PositionSource::DeadReckoning, "at {s} s");
            assert!(pic.alerts.iter().any(|a| a.key == "gnss:lost"));
        }
        // the dead-reckoned position goes out as estimated: GGA quality 6, RMC mode E
        let [gga_out, rmc_out] = e.own_ship_nmea("EC").unwrap();
        let NmeaData::Fix(g) = crate::core::nmea::parse_line(&gga_out).unwrap().data else {
            panic!("{gga_out}")
        };
        assert_eq!(g.quality, FixQuality::Estimated, "{gga_out}");
        assert!(rmc_out.contains(",E*"), "{rmc_out}");
        let p = e.picture().own_ship.position.unwrap();
        let moved = crate::core::geo::distance_m(LatLon::new(37.4, 126.5), p);
        assert!((moved - 6.0 * 10.0 * KN_MS).abs() < 0.5, "{moved}");
        e.handle(&SensorEvent::Nmea {
            time: t0.plus_seconds(7.0),
            line: "$GPGGA,garbage*00".into(),
        });
        assert_eq!(e.picture().input.nmea_errors, 1);
        e.handle(&SensorEvent::Nmea {
            time: t0.plus_seconds(7.0),
            line: hdt("HE", 91.0),
        });
        assert_eq!(e.picture().own_ship.heading_deg, Some(91.0));
        // broken spokes are ignored, not a panic
        for (spr, n, range) in [(0u16, 1024usize, 1000.0f32), (2048, 0, 1000.0), (2048, 16, 0.0), (2048, 16, f32::NAN)] {
            let s = crate::core::sensors::Spoke {
                time: t0.plus_seconds(7.5),
                spokes_per_rev: spr,
                angle_rel_bow: 3,
                heading_deg: Some(f32::NAN),
                range_m: range,
                samples: vec![200; n],
            };
            e.handle(&SensorEvent::Radar(s));
        }
        let nan_heading = crate::core::sensors::Spoke {
            time: t0.plus_seconds(7.6),
            spokes_per_rev: 2048,
            angle_rel_bow: 3,
            heading_deg: Some(f32::NAN),
            range_m: 1000.0,
            samples: vec![200; 64],
        };
        e.handle(&SensorEvent::Radar(nan_heading));
        assert_eq!(e.picture().input.spokes, 5);
    }
}
