//! The [`Picture`]: an immutable snapshot of everything the display draws, and nothing more.
//!
//! The engine makes one on request; the UI, the NMEA output and the recorder read it. It holds
//! plain data and cheap shared handles (the radar image, the radar-fix overlay images, the
//! session's chart), so a picture a frame costs little. Nothing here computes.

use crate::core::alerts::{Alert, AlertEvent};
use crate::core::ata::TrackReport;
use crate::core::chart::Coastline;
use crate::core::geo::{LatLon, LocalPlane};
use crate::core::monitor::{Language, StepResult};
use crate::core::radar::PolarImage;
use crate::core::relpos::message::ReceivedCell;
use crate::core::route::{Corridor, Route};
use crate::core::time::UtcTime;
use serde::Serialize;
use std::sync::Arc;

pub use crate::core::acquisition::{Acquisition, MIN_CLOSING_KN, Target};
pub use crate::core::ais::AisContact;
pub use crate::core::fix::session::{OverlayKey, RadarFixOverlay, RadarFixPicture, RadarFixProposal};
pub use crate::core::own_ship::{OwnShip, PositionSource};

/// Counters of the input.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct InputStats {
    pub nmea_lines: u64,
    pub nmea_errors: u64,
    pub last_error: Option<String>,
    pub spokes: u64,
}

/// The frame radar targets are tracked and drawn in: the chart's, when own ship's position and
/// heading are known; otherwise the radar's own, with the antenna at the origin and the ship's
/// motion unknown (vectors, course and speed relative, CPA/TCPA from relative motion).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum RadarFrame {
    /// North up in the chart's plane.
    #[default]
    Chart,
    /// A heading but no position: north up, around the antenna.
    NorthUpRelative,
    /// No heading: bow up, around the antenna; bearings relative to the bow.
    HeadUpRelative,
}

impl RadarFrame {
    /// Targets are placed on the chart (true motion, latitude and longitude).
    pub fn on_chart(self) -> bool {
        self == RadarFrame::Chart
    }

    /// The frame's name in a tracks file (`chart`, `north_up`, `head_up`).
    pub fn csv_name(self) -> &'static str {
        match self {
            RadarFrame::Chart => "chart",
            RadarFrame::NorthUpRelative => "north_up",
            RadarFrame::HeadUpRelative => "head_up",
        }
    }

    /// Bearings are relative to the bow: there is no heading.
    pub fn bearings_relative(self) -> bool {
        self == RadarFrame::HeadUpRelative
    }

    /// Courses, speeds and vectors are relative to own ship, whose motion over the ground is
    /// not known in the radar's own frame.
    pub fn motion_relative(self) -> bool {
        !self.on_chart()
    }
}

/// What the radar layer shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadarStatus {
    /// The frame of the radar image and of the tracks.
    pub frame: RadarFrame,
    pub range_m: f64,
    pub spokes: usize,
    pub cells: usize,
    pub sweep_bearing_deg: f64,
    pub last_spoke: Option<UtcTime>,
    /// Write serial of the polar image (see [`PolarImage::rows_written_since`]).
    pub serial: u64,
    /// Gain, sea and rain as the navigator last set them.
    pub controls: crate::core::radar::controls::PictureControls,
    /// With no heading, while the boat is at rest: the swing the tracks are steadied by, read
    /// from the picture itself (degrees, positive to starboard; since the picture began, less
    /// any swing made under way, when the tracks are not steadied and this is `None`).
    pub swing_deg: Option<f64>,
    /// Changes of `frame` since the picture began, and the last one, as the display's things
    /// kept in the frame (trails, markers carried with own ship) move with it: `None` when it
    /// cannot be told (head up with no heading ever heard).
    pub frame_changes: u32,
    pub last_frame_change: Option<crate::core::ata::FrameChange>,
}

impl RadarStatus {
    /// Whether the sweep goes round at `now`: a spoke came in the last [`SWEEP_SILENT_S`]. No
    /// sweep line in a recording with no radar, and none frozen where a radar went to standby.
    pub fn sweeping(&self, now: Option<UtcTime>) -> bool {
        match (self.last_spoke, now) {
            (Some(spoke), Some(now)) => now.seconds_since(spoke).abs() <= SWEEP_SILENT_S,
            _ => false,
        }
    }
}

/// No spoke for this long: the radar is silent, and its sweep is not drawn.
pub const SWEEP_SILENT_S: f64 = 5.0;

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

/// What the route monitor last found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MonitorPicture {
    pub last: Option<StepResult>,
    pub has_history: bool,
    /// The fleet's library the monitor also asks, and how it stands ("… (not answering: …)").
    pub fleet_library: Option<String>,
    pub language: Language,
    /// Outline of Lookout's route band (Step B) around the last step, when it has one.
    pub band_outline: Option<Vec<LatLon>>,
    /// The anti-grounding's safety contour, metres, where the session has an ENC.
    pub safety_contour_m: Option<f64>,
    /// The route check against the ENC at that safety contour (IEC 61174): each leg's crossing
    /// of the safety contour, land or a danger.
    #[serde(skip)]
    pub route_check: Option<Arc<crate::core::monitor::grounding::RouteCheck>>,
}

/// The chart and route of the session (a drill's scenario, a replayed voyage's, or none for a
/// recording or a live feed from anywhere).
#[derive(Debug, Clone, PartialEq)]
pub struct SessionChart {
    /// The plane the chart is drawn and tracked in.
    pub plane: LocalPlane,
    pub coastline: Arc<Coastline>,
    /// The ENC cell drawn, when the session is on one (own ship's safety contour on it is the
    /// route monitor's: `MonitorPicture::safety_contour_m`).
    pub enc: Option<Arc<crate::core::enc::Cell>>,
    pub route: Arc<Route>,
    /// The route's safe-width corridor in `plane`.
    pub corridor: Arc<Corridor>,
    /// Own ship's length, metres (drawn to scale when zoomed in).
    pub own_ship_length_m: f64,
    /// The chart's source, as the display must credit it.
    pub attribution: String,
}

/// A shown target as a receiver of the nearby-ships message sees it: its cell, or `None`
/// beyond the message's range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RelposTarget {
    pub track: u32,
    pub cell: Option<ReceivedCell>,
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
    /// The language of the alerts' and the monitor's messages.
    pub language: Language,
    /// Route monitoring (seed 000 Ph1), when a route is loaded.
    pub monitor: Option<MonitorPicture>,
    /// The radar fix in progress, if any.
    pub radar_fix: Option<RadarFixPicture>,
    /// A geo-referenced radar library is loaded.
    pub has_radar_library: bool,
    /// Where a receiver of the nearby-ships message (seed 001) would put each shown target.
    pub relpos: Vec<RelposTarget>,
    /// AIS targets heard, nearest first, with CPA/TCPA and their radar track when associated.
    pub ais: Vec<AisContact>,
    pub ais_stats: crate::core::ais::AisStats,
    /// The local plane positions are tracked in (the chart's, or one touching own ship's first
    /// position), once there is one.
    #[serde(skip)]
    pub plane: Option<LocalPlane>,
    /// The session's chart and route.
    #[serde(skip)]
    pub chart: Option<Arc<SessionChart>>,
    /// The north-up radar image; the display uploads the rows written since it last looked.
    #[serde(skip)]
    pub radar_image: Arc<PolarImage>,
    /// The radar fix proposal's overlay images.
    #[serde(skip)]
    pub radar_fix_overlay: Option<RadarFixOverlay>,
    /// The developer's inspector, while inspecting.
    pub inspection: Option<InspectionPicture>,
}

/// The developer's inspector (issue 17): why the tracker and the plot extractor did what they
/// did in the last radar scan. Present while inspecting ([`crate::core::sensors::Command::Inspect`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectionPicture {
    /// The tracker's scan number (from 1) and its time.
    pub scan: u32,
    pub time: UtcTime,
    /// The frame positions are in (the tracker's plane, metres east/north of its origin).
    pub frame: RadarFrame,
    /// The tracks of the scan, and the one asked for even when it is gone.
    pub tracks: Vec<InspectedTrack>,
    /// The track asked for, if any.
    pub selected: Option<u32>,
    pub plots: Vec<InspectedPlot>,
    pub rejected_plots: Vec<InspectedRejection>,
    /// How the last radar fix's match went, if one was made.
    pub radar_fix: Option<crate::core::fix::session::FixInspection>,
    /// The last traced spoke (through the track asked about): video and threshold cell by cell.
    pub spoke: Option<crate::core::radar::plots::SpokeTrace>,
}

/// A track as the inspector shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedTrack {
    pub id: u32,
    /// "tentative", "firm", "lost", or "deleted" for one gone before this scan.
    pub status: &'static str,
    /// Its gate, plots and filter this scan (none for a deleted track).
    #[serde(flatten)]
    pub now: Option<crate::core::ata::inspect::TrackScan>,
    pub history: Vec<crate::core::ata::inspect::Transition>,
    /// Its last innovations, oldest first.
    pub innovations: Vec<crate::core::ata::inspect::Innovation>,
}

/// Where an echo was and how it looked (a plot, or an echo that gave none).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedEcho {
    pub position: crate::core::geo::EastNorth,
    pub range_m: f64,
    pub bearing_deg: f64,
    pub amplitude: f64,
    pub range_extent_m: f64,
    pub bearing_extent_deg: f64,
}

impl InspectedEcho {
    pub fn of(p: &crate::core::ata::Plot) -> InspectedEcho {
        InspectedEcho {
            position: p.position(),
            range_m: p.range_m,
            bearing_deg: p.bearing_deg,
            amplitude: p.amplitude,
            range_extent_m: p.range_extent_m,
            bearing_extent_deg: p.bearing_extent_deg,
        }
    }
}

/// A plot of the scan, and the track that took it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedPlot {
    pub index: usize,
    #[serde(flatten)]
    pub echo: InspectedEcho,
    pub still: bool,
    pub track: Option<u32>,
}

/// An echo that gave no plot, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InspectedRejection {
    #[serde(flatten)]
    pub echo: InspectedEcho,
    pub reason: &'static str,
}

/// What taking one event changed, for the session's sinks.
#[derive(Debug, Clone, Copy)]
pub struct Changes<'a> {
    /// The engine's time: the latest event's.
    pub time: Option<UtcTime>,
    /// Alert changes since the last event (commands in between included), oldest first.
    pub alerts: &'a [AlertEvent],
    /// The route monitor's step, when it stepped on this event.
    pub monitor_step: Option<&'a StepResult>,
    /// The language of the monitor's and the alerts' messages.
    pub language: Language,
    pub own_ship: &'a OwnShip,
    /// A radar scan ended on this event: its number and every track the tracker reported.
    pub scan: Option<(u64, &'a [TrackReport])>,
    /// The frame the tracker's tracks are in.
    pub track_frame: RadarFrame,
}
