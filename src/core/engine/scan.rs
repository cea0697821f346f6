//! The engine's radar scans: each spoke into the plot extractor in the frame its echoes are
//! tracked in, and once a revolution the stationary-echo map, the tracker and the target watch.
//!
//! With no heading the frame is the radar's own, head up, and a boat swinging at its mooring
//! turns the whole picture. The tracker then works in that frame *steadied* by the swing read
//! from the picture ([`PictureYaw`]): each plot's relative bearing plus the yaw at its time, so
//! still echoes stay still. What the tracker reports is turned back by the yaw at the scan's
//! end, so targets, vectors and relative courses are drawn head up like the picture under them;
//! ranges, speeds, CPA and TCPA do not change with the turn. The inspector shows the tracker's
//! steadied frame as it is (its plots and echoes turned alike).

use super::Engine;
use crate::core::ata::{FrameChange, OwnMotion, Plot, TrackEvent, TrackReport};
use crate::core::geo::{EastNorth, KN_MS, wrap_360};
use crate::core::picture::RadarFrame;
use crate::core::radar::plots::RejectedPlot;
use crate::core::radar::yaw::PictureYaw;
use crate::core::sensors::Spoke;
use crate::core::time::UtcTime;

/// With a chart, a still echo is land-like only this near charted land (a pier, a quay).
const LAND_LIKE_WITHIN_M: f64 = 300.0;
/// A track lost this near a land-like echo, at this speed or less, was that echo.
const LAND_ECHO_NEAR_M: f64 = 150.0;
const LAND_ECHO_MAX_KN: f64 = 2.0;

/// The radar's scan being collected for the tracker.
#[derive(Debug, Clone, Default)]
pub(super) struct Scan {
    /// The frame the tracks are in.
    pub frame: RadarFrame,
    /// The radar's range the tracker's measurement model is scaled to.
    pub range_m: f64,
    pub plots: Vec<Plot>,
    pub spokes: usize,
    /// The plots of the last complete scan.
    pub last_plots: Vec<Plot>,
    /// The echoes of the last complete scan that gave no plot, when inspecting.
    pub last_rejected: Vec<RejectedPlot>,
    pub scans: u64,
    /// With no heading: the picture's swing, and the yaw the last scan's reports were turned
    /// back by (degrees, positive to starboard).
    pub swing: PictureYaw,
    pub steadied_deg: Option<f64>,
    /// The last heading the spokes were placed by: it turns the tracks when the heading goes.
    pub heading_deg: Option<f64>,
    /// The last heading a spoke carried itself, and when: it carries a spoke whose heading drops
    /// out for a moment.
    pub spoke_heading: Option<(f64, UtcTime)>,
    /// Own ship's motion the last spoke was placed by (zero off the chart).
    pub motion: OwnMotion,
    /// Changes of frame since the engine began, and the last one as the display sees it.
    pub frame_changes: u32,
    pub shown_change: Option<FrameChange>,
}

/// A heading missing from a few spokes is carried this long (as a silent gyro is, before it is
/// failed), so that the tracking frame does not flap between north up and head up.
pub(super) const SPOKE_HEADING_HOLD_S: f64 = crate::core::own_ship::FIX_TIMEOUT_S;

impl Scan {
    /// The yaw steadying a head-up plot taken at `t` (0 before the swing is read).
    pub fn yaw_at(&self, t: UtcTime) -> f64 {
        if self.frame == RadarFrame::HeadUpRelative {
            self.swing.steadying_deg(t)
        } else {
            0.0
        }
    }
}

impl Engine {
    /// The heading a spoke is placed by: its own, the gyro's, or the last a spoke carried when
    /// that is no older than [`SPOKE_HEADING_HOLD_S`] (the picture and the tracks alike).
    pub(super) fn heading_for(&self, spoke: &Spoke) -> Option<f64> {
        let held = self
            .scan
            .spoke_heading
            .filter(|(_, t)| (0.0..=SPOKE_HEADING_HOLD_S).contains(&spoke.time.seconds_since(*t)))
            .map(|(h, _)| h);
        let own = self.estimator.own_ship().heading_deg;
        spoke.heading_deg.map(f64::from).filter(|h| h.is_finite()).or(own).or(held)
    }

    /// The frame a spoke's echoes are tracked in, and own ship's motion in it.
    fn radar_frame_of(&self, spoke: &Spoke) -> (RadarFrame, f64, OwnMotion) {
        let own = self.estimator.own_ship();
        let heading = self.heading_for(spoke);
        let rel_deg = spoke.angle_rel_bow as f64 * 360.0 / spoke.spokes_per_rev as f64;
        let at_antenna = OwnMotion {
            position: EastNorth::default(),
            velocity: EastNorth::default(),
        };
        match (heading, self.plane.as_ref().and_then(|plane| own.motion_in(plane))) {
            (Some(h), Some(motion)) => (RadarFrame::Chart, wrap_360(h + rel_deg), motion),
            (Some(h), None) => (RadarFrame::NorthUpRelative, wrap_360(h + rel_deg), at_antenna),
            (None, _) => (RadarFrame::HeadUpRelative, rel_deg, at_antenna),
        }
    }

    /// How the tracks move from the scan's frame into `frame` at `at`; `None` when it cannot be
    /// told (going head up with no heading ever heard), and the tracks start again. The
    /// `steadied` frame is the tracker's, turned by the swing; unsteadied, the display's (its
    /// head-up picture swings with the boat).
    fn frame_change(&self, frame: RadarFrame, heading: Option<f64>, motion: &OwnMotion, at: UtcTime, steadied: bool) -> Option<FrameChange> {
        let old = self.scan.frame;
        let yaw = if steadied { self.scan.yaw_at(at) } else { 0.0 };
        // each frame's turn from north up: head up is the heading, less the swing it is steadied by
        let from_north = |f: RadarFrame, h: Option<f64>, yaw: f64| if f == RadarFrame::HeadUpRelative { h.map(|h| h - yaw) } else { Some(0.0) };
        let old_turn = from_north(old, heading, yaw)?;
        // a new head-up frame starts unsteadied, from the last heading heard
        let new_turn = from_north(frame, self.scan.heading_deg, 0.0)?;
        let on_chart = |f: RadarFrame, m: &OwnMotion| if f.on_chart() { *m } else { OwnMotion::default() };
        Some(FrameChange {
            at,
            turn_deg: old_turn - new_turn,
            own_before: on_chart(old, &self.scan.motion),
            own_after: on_chart(frame, motion),
        })
    }

    /// Coming onto the chart: tracks made off it whose place is charted land's echo (on land, or
    /// the face of a coast, as [`charted_land_verdict`] tells a plot) end quietly. The chart's
    /// plots leave those echoes out from now on, and the tracks would only be lost, each with a
    /// warning.
    fn drop_tracks_on_charted_land(&mut self, frame: RadarFrame, motion: &OwnMotion, at: UtcTime) {
        let Some(land) = self.charted_land.clone().filter(|_| frame.on_chart()) else {
            return;
        };
        let antenna = motion.position;
        let gone = self.tracker.drop_tracks(|t| {
            let d = t.state_at(at, motion).0 - antenna;
            crate::core::radar::plots::charted_land_verdict(&land, antenna, d.norm_m(), d.bearing_deg()).is_some()
        });
        for id in gone {
            self.watch.end_quietly(id);
        }
    }

    /// The swing of the head-up picture the tracks are steadied by, degrees (with no heading,
    /// at rest, once read).
    pub fn picture_swing_deg(&self) -> Option<f64> {
        self.scan
            .steadied_deg
            .filter(|_| !self.scan.swing.under_way() && self.scan.swing.last().is_some())
    }

    pub(super) fn radar_spoke(&mut self, spoke: &Spoke) {
        // a spoke that cannot be placed (no azimuth resolution, no samples, no range) is ignored
        if spoke.spokes_per_rev == 0 || spoke.samples.is_empty() || !(spoke.range_m > 0.0) {
            return;
        }
        let (frame, bearing, motion) = self.radar_frame_of(spoke);
        let heading = self.heading_for(spoke);
        if frame != self.scan.frame {
            // heading or position came (or went): the tracks go on in the new frame
            let shown_change = self.frame_change(frame, heading, &motion, spoke.time, false);
            match self.frame_change(frame, heading, &motion, spoke.time, true) {
                Some(change) => {
                    self.tracker.change_frame(&change);
                    self.drop_tracks_on_charted_land(frame, &motion, spoke.time);
                    // shown in the new frame at once, not a sweep later; clicks waiting for a
                    // track were in the old one
                    self.reports = self.tracker.reports(spoke.time, &motion);
                    self.watch.forget_pending();
                }
                None => {
                    self.tracker = self.tracker.restarted();
                    self.tracker.set_inspecting(self.inspecting.is_some());
                    self.reports.clear();
                    self.watch.forget_tracks();
                }
            }
            self.scan = Scan {
                frame,
                scans: self.scan.scans,
                heading_deg: self.scan.heading_deg,
                spoke_heading: self.scan.spoke_heading,
                frame_changes: self.scan.frame_changes + 1,
                shown_change,
                ..Default::default()
            };
            let land = self.charted_land.clone().filter(|_| frame.on_chart());
            self.extractor = crate::core::radar::plots::PlotExtractor::new(crate::core::radar::plots::ExtractorConfig {
                land,
                ..self.extractor.config.clone()
            });
            self.extractor.set_inspecting(self.inspecting.is_some());
        }
        if heading.is_some() {
            self.scan.heading_deg = heading;
        }
        if let Some(h) = spoke.heading_deg.map(f64::from).filter(|h| h.is_finite()) {
            self.scan.spoke_heading = Some((h, spoke.time));
        }
        self.scan.motion = motion;
        if frame == RadarFrame::HeadUpRelative {
            self.scan.swing.spoke(spoke);
        }
        if spoke.range_m as f64 != self.scan.range_m {
            // the tracks stay (they are in metres); the noise they are judged by follows the scale
            self.scan.range_m = spoke.range_m as f64;
            self.tracker.config = self.tracker.config.scaled_to_range(self.scan.range_m);
        }
        self.extractor.push_spoke(
            &spoke.samples,
            bearing,
            spoke.time,
            motion.position,
            spoke.metres_per_sample(),
            spoke.spokes_per_rev,
            &mut self.scan.plots,
        );
        self.scan.spokes += 1;
        if self.scan.spokes >= spoke.spokes_per_rev as usize {
            self.scan.spokes = 0;
            self.end_of_scan(spoke.time, &motion);
        }
    }

    fn end_of_scan(&mut self, now: UtcTime, motion: &OwnMotion) {
        if self.scan.frame == RadarFrame::HeadUpRelative {
            self.scan.swing.end_of_revolution();
        }
        let plots = std::mem::take(&mut self.scan.plots);
        // land, quays and piers, charted or not: large or elongated echoes that hold still
        self.stationary.end_of_scan();
        // …but not a ship under way whose echo overlaps itself from scan to scan
        let (stationary, moving, extractor, scan) = (&self.stationary, self.tracker.tracks_under_way(), &self.extractor, &self.scan);
        let mut land_like = Vec::new();
        let plots: Vec<Plot> = plots
            .into_iter()
            .filter_map(|mut p| {
                // the map is the picture's frame; the tracks are steadied by the swing
                let land = stationary.is_land_like(&p) && extractor.near_charted_land(p.position(), LAND_LIKE_WITHIN_M).unwrap_or(true);
                let still = land || stationary.is_still(&p);
                p.bearing_deg = wrap_360(p.bearing_deg + scan.yaw_at(p.time));
                let under_way = still && moving.iter().any(|t| t.expects(&p, motion));
                if land && !under_way {
                    land_like.push(p);
                    return None;
                }
                p.still = still && !under_way;
                Some(p)
            })
            .collect();
        if self.inspecting.is_some() {
            self.scan.last_rejected = self.rejected_this_scan(&land_like);
        }
        self.scan.scans += 1;
        self.tracker.set_scan_end(now);
        let events = self.tracker.step(&plots, motion);
        self.scan.last_plots = plots;
        if self.inspecting.is_some() {
            self.trace_next_spoke();
        }
        self.reports = self.tracker.reports(now, motion);
        self.scan.steadied_deg = (self.scan.frame == RadarFrame::HeadUpRelative).then(|| self.scan.yaw_at(now));
        if let Some(yaw) = self.scan.steadied_deg.filter(|y| *y != 0.0) {
            self.reports.iter_mut().for_each(|r| turn_report(r, -yaw));
        }
        self.end_land_echoes_quietly(&events, &land_like, now, motion);
        self.watch.after_scan(&events, &self.reports, now, &mut self.alerts, self.scan.range_m);
        self.scanned = true;
    }

    /// A still track lost where the echo still is, only judged land-like now (the map has seen
    /// enough of it, or the chart came), was no target: it ends with no lost-target warning.
    /// One under way, or lost where nothing land-like is, is warned of.
    fn end_land_echoes_quietly(&mut self, events: &[TrackEvent], land_like: &[Plot], now: UtcTime, motion: &OwnMotion) {
        for e in events {
            let TrackEvent::Lost { id } = e else { continue };
            let Some(t) = self.tracker.tracks().iter().find(|t| t.id == *id) else {
                continue;
            };
            let (at, velocity) = t.state_at(now, motion);
            let still = velocity.norm_m() <= LAND_ECHO_MAX_KN * KN_MS;
            if still && land_like.iter().any(|p| (p.position() - at).norm_m() <= LAND_ECHO_NEAR_M) {
                self.watch.end_quietly(*id);
            }
        }
    }

    /// A shown target's past positions, in the frame its report is drawn in.
    pub(super) fn drawn_past(&self, past: &mut [EastNorth]) {
        if let Some(yaw) = self.scan.steadied_deg.filter(|y| *y != 0.0) {
            past.iter_mut().for_each(|p| *p = p.turned_deg(-yaw));
        }
    }
}

/// A report in a frame turned by `deg` clockwise: positions, velocities and directions turn;
/// ranges, speeds, CPA and TCPA stay.
fn turn_report(r: &mut TrackReport, deg: f64) {
    r.position = r.position.turned_deg(deg);
    r.velocity = r.velocity.turned_deg(deg);
    r.bearing_deg = wrap_360(r.bearing_deg + deg);
    r.course_deg = wrap_360(r.course_deg + deg);
    r.rel_course_deg = wrap_360(r.rel_course_deg + deg);
}
