//! The radar fix as the navigator runs it (seed 000 Ph2-A … D): start, a proposal, next
//! candidate, confirm or reject.
//!
//! [`RadarFixSession`] takes the current picture over two sweeps (echoes in both are kept, so
//! sea clutter goes and land stays), selects the earlier voyage's frame nearest the estimated
//! position with the closest course (Ph2-B), cuts the image window and matches it (Ph2-C,
//! [`matching::exhaustive_search`]), and holds the best and runner-up candidates for the
//! navigator. Confirming is the caller's: it moves own ship (the own-ship estimator), this only
//! says where and for which instant. No I/O, no engine.

use super::image::BinaryImage;
use super::{FRAME_THRESHOLD, FrameSource, WindowConfig, capture_frame, image_window, matching};
use crate::core::geo::{EastNorth, LatLon, LocalPlane};
use crate::core::radar::PolarImage;
use crate::core::time::UtcTime;
use serde::Serialize;
use std::sync::Arc;

/// A candidate frame is looked for among those within this of the nearest one…
pub const SELECT_TOLERANCE_M: f64 = 300.0;
/// …and none farther than this from the estimated position.
pub const SELECT_MAX_DISTANCE_M: f64 = 3000.0;

/// The radar fix in progress, as the display shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum RadarFixPicture {
    /// Waiting for a second sweep (echoes in both are kept).
    Capturing { since: UtcTime },
    /// A candidate position for the navigator to confirm.
    Proposed(RadarFixProposal),
}

/// A candidate position for the navigator to confirm.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadarFixProposal {
    /// Where own ship was believed to be when the picture was taken.
    pub estimate: LatLon,
    pub captured_at: UtcTime,
    /// The reference frame's centre and row id.
    pub reference_centre: LatLon,
    pub reference_id: i64,
    /// The candidate: where the current picture's centre lies.
    pub position: LatLon,
    pub jaccard: f64,
    pub heading_error_deg: f64,
    /// Candidate index (0: best, 1: runner-up) and how many there are.
    pub index: usize,
    pub candidates: usize,
    /// Side of the image window, metres.
    pub window_m: f64,
}

/// Which overlay the display is showing, so it uploads the images once per proposal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct OverlayKey {
    pub reference_id: i64,
    pub captured_at: UtcTime,
    pub candidate: usize,
}

/// What the display overlays while a radar fix is proposed (DESIGN: the current picture blue,
/// the earlier voyage's yellow, both transparent where there is no echo). Cheap to clone.
#[derive(Debug, Clone, PartialEq)]
pub struct RadarFixOverlay {
    /// The current picture's window, north up, drawn centred on the candidate position.
    pub current: Arc<BinaryImage>,
    pub current_centre: LatLon,
    /// The earlier voyage's frame, north up, at its own centre.
    pub reference: Arc<BinaryImage>,
    pub reference_centre: LatLon,
    pub metres_per_px: f64,
    pub key: OverlayKey,
}

/// One place the current picture fits the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FixCandidate {
    position: LatLon,
    jaccard: f64,
    heading_error_deg: f64,
}

#[derive(Debug, Clone)]
struct Proposal {
    shown: RadarFixProposal,
    candidates: Vec<FixCandidate>,
    window: Arc<BinaryImage>,
    reference: Arc<BinaryImage>,
    inspection: FixInspection,
}

/// How the last match went, for the developer's inspector (issue 17): the coarse score map of
/// the best heading with the best and runner-up placements, the headings tried, the window and
/// the time it took.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixInspection {
    pub at: UtcTime,
    pub reference_id: i64,
    pub score_map: Option<matching::ScoreMap>,
    /// Offsets in pixels from the estimate's place in the reference frame.
    pub best: matching::Candidate,
    pub runner_up: Option<matching::Candidate>,
    /// Where the estimate put the window's centre in the reference frame, pixels.
    pub start_px: (i32, i32),
    pub headings_deg: Vec<f64>,
    pub search_px: usize,
    pub window_px: (usize, usize),
    pub metres_per_px: f64,
    /// Placements scored, all levels and headings.
    pub evaluated: usize,
    /// Wall-clock time of the search, milliseconds (differs run to run; never compared).
    pub took_ms: f64,
}

/// A radar fix between Start and Confirm or Reject.
#[derive(Debug, Clone)]
pub struct RadarFixSession {
    /// The first sweep's picture and the spoke count when it was taken.
    first_sweep: BinaryImage,
    spokes_then: u64,
    since: UtcTime,
    proposal: Option<Proposal>,
}

impl RadarFixSession {
    /// Takes the first picture now.
    pub fn start(radar: &PolarImage, library: &dyn FrameSource, spokes_seen: u64, now: UtcTime) -> Self {
        RadarFixSession {
            first_sweep: capture_frame(radar, library.metres_per_px(), library.side_px(), FRAME_THRESHOLD),
            spokes_then: spokes_seen,
            since: now,
            proposal: None,
        }
    }

    /// Once a whole sweep has passed since the start: the two-sweep picture, the reference frame
    /// and the match (Ph2-A/B/C). An error means the fix cannot be made and is given up.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        radar: &PolarImage,
        spokes_seen: u64,
        library: &dyn FrameSource,
        estimate: Option<LatLon>,
        cog_deg: f64,
        now: UtcTime,
    ) -> Result<(), String> {
        if self.proposal.is_some() || spokes_seen < self.spokes_then + radar.spokes as u64 {
            return Ok(());
        }
        let (mpp, side) = (library.metres_per_px(), library.side_px());
        let Some(estimate) = estimate else { return Ok(()) };
        let picture = self.first_sweep.and(&capture_frame(radar, mpp, side, FRAME_THRESHOLD));
        let reference = library
            .select_frame(estimate, cog_deg, SELECT_TOLERANCE_M, SELECT_MAX_DISTANCE_M)
            .map_err(|e| format!("radar fix: the library of earlier voyages cannot be read: {e}"))?
            .ok_or("radar fix: no frame of an earlier voyage within 3 km of the estimated position")?;
        let window = image_window(&picture, mpp, radar.range_m, &WindowConfig::default());
        let rplane = LocalPlane::new(reference.meta.centre);
        let est = rplane.to_local(estimate);
        let start = ((est.east_m / mpp).round() as i32, (-est.north_m / mpp).round() as i32);
        let config = matching::MatchConfig::default();
        let began = std::time::Instant::now();
        let r = matching::exhaustive_search(&window, &reference.image, start, &config).map_err(|e| format!("radar fix: {e}"))?;
        let inspection = FixInspection {
            at: now,
            reference_id: reference.meta.id,
            score_map: r.score_map.clone(),
            best: r.best,
            runner_up: r.runner_up,
            start_px: start,
            headings_deg: config.headings_deg.clone(),
            search_px: config.search_px,
            window_px: (window.width, window.height),
            metres_per_px: mpp,
            evaluated: r.evaluated,
            took_ms: began.elapsed().as_secs_f64() * 1e3,
        };
        let candidates: Vec<FixCandidate> = std::iter::once(r.best)
            .chain(r.runner_up)
            .map(|c| FixCandidate {
                position: rplane.to_latlon(EastNorth::new(c.dx_px as f64 * mpp, -(c.dy_px as f64) * mpp)),
                jaccard: c.jaccard,
                heading_error_deg: c.heading_deg,
            })
            .collect();
        let best = candidates[0];
        let shown = RadarFixProposal {
            estimate,
            // the picture keeps the echoes of both sweeps: it shows own ship midway
            captured_at: self.since.plus_seconds(now.seconds_since(self.since) / 2.0),
            reference_centre: reference.meta.centre,
            reference_id: reference.meta.id,
            position: best.position,
            jaccard: best.jaccard,
            heading_error_deg: best.heading_error_deg,
            index: 0,
            candidates: candidates.len(),
            window_m: window.width as f64 * mpp,
        };
        self.proposal = Some(Proposal {
            shown,
            candidates,
            window: Arc::new(window),
            reference: reference.image.clone(),
            inspection,
        });
        Ok(())
    }

    /// Shows the next candidate.
    pub fn next(&mut self) -> Result<(), &'static str> {
        let p = self.proposal.as_mut().ok_or("radar fix: no candidate to skip")?;
        let next = p.shown.index + 1;
        let c = p.candidates.get(next).ok_or("radar fix: no more candidates; start again or cancel")?;
        p.shown.index = next;
        p.shown.position = c.position;
        (p.shown.jaccard, p.shown.heading_error_deg) = (c.jaccard, c.heading_error_deg);
        Ok(())
    }

    /// The candidate shown and the instant it is for, when there is one to confirm.
    pub fn confirmable(&self) -> Option<(LatLon, UtcTime)> {
        self.proposal.as_ref().map(|p| (p.shown.position, p.shown.captured_at))
    }

    /// How the match went, once there is a proposal.
    pub fn inspection(&self) -> Option<&FixInspection> {
        self.proposal.as_ref().map(|p| &p.inspection)
    }

    pub fn picture(&self) -> RadarFixPicture {
        match &self.proposal {
            Some(p) => RadarFixPicture::Proposed(p.shown.clone()),
            None => RadarFixPicture::Capturing { since: self.since },
        }
    }

    /// The blue/yellow overlay of the candidate shown.
    pub fn overlay(&self, metres_per_px: f64) -> Option<RadarFixOverlay> {
        let p = self.proposal.as_ref()?;
        Some(RadarFixOverlay {
            current: p.window.clone(),
            current_centre: p.shown.position,
            reference: p.reference.clone(),
            reference_centre: p.shown.reference_centre,
            metres_per_px,
            key: OverlayKey {
                reference_id: p.shown.reference_id,
                captured_at: p.shown.captured_at,
                candidate: p.shown.index,
            },
        })
    }
}
