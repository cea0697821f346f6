//! The engine's side of the developer's inspector (issue 17): it switches the tracker's and the
//! plot extractor's reasons on, adds the echoes the engine itself drops (land-like ones that
//! hold still), and puts it all in the [`Picture`](crate::core::picture::Picture).

use super::Engine;
use crate::core::ata::Plot;
use crate::core::picture::{InspectedEcho, InspectedPlot, InspectedRejection, InspectedTrack, InspectionPicture};
use crate::core::radar::plots::RejectedPlot;

impl Engine {
    /// Inspecting from now on (`Some`, with the track asked about), or not (`None`, and the
    /// reasons kept so far are forgotten).
    pub fn set_inspecting(&mut self, on: Option<Option<u32>>) {
        self.tracker.set_inspecting(on.is_some());
        self.extractor.set_inspecting(on.is_some());
        if on.is_none() {
            self.scan.last_rejected.clear();
        }
        self.inspecting = on;
    }

    /// The spoke the extractor traces in the next scan: at the bearing asked for, else through
    /// the track asked about (or the first), else north (or ahead).
    pub(super) fn trace_next_spoke(&mut self) {
        let selected = self.inspecting.flatten();
        let through_track = self.tracker.inspection().and_then(|i| {
            let t = i.tracks.iter().find(|t| Some(t.id) == selected).or(i.tracks.first())?;
            // the gate is in the tracker's frame, steadied by the picture's swing
            Some(t.gate.as_ref()?.bearing_deg - self.scan.yaw_at(i.time))
        });
        self.extractor.trace_spoke(self.trace_bearing_deg.or(through_track).unwrap_or(0.0));
    }

    /// The echoes of the scan that gave no plot: the extractor's, and the `land_like` plots
    /// the engine left out (already in the tracker's frame).
    pub(super) fn rejected_this_scan(&mut self, land_like: &[Plot]) -> Vec<RejectedPlot> {
        let mut rejected = self.extractor.take_rejected();
        for r in &mut rejected {
            r.plot.bearing_deg = crate::core::geo::wrap_360(r.plot.bearing_deg + self.scan.yaw_at(r.plot.time));
        }
        rejected.extend(land_like.iter().map(|p| RejectedPlot {
            plot: *p,
            reason: "land-like: a large or long echo that holds still",
        }));
        rejected
    }

    pub(super) fn inspection_picture(&self) -> Option<InspectionPicture> {
        let selected = self.inspecting?;
        let ti = self.tracker.inspection()?;
        let rejected: Vec<InspectedRejection> = self.scan.last_rejected.iter().map(rejection).collect();
        let mut tracks: Vec<InspectedTrack> = ti
            .tracks
            .iter()
            .map(|t| {
                let mut now = t.clone();
                if let Some(g) = &now.gate {
                    // an echo near the gate that never became a plot is a candidate too
                    for r in rejected.iter().filter(|r| (r.echo.position - g.centre).norm_m() <= g.listed_m) {
                        now.candidates.push(crate::core::ata::inspect::CandidateView {
                            plot: None,
                            position: r.echo.position,
                            cost: f64::NAN,
                            chosen: false,
                            reason: format!("no plot: {}", r.reason),
                        });
                    }
                }
                InspectedTrack {
                    id: t.id,
                    status: t.status.label(),
                    now: Some(now),
                    history: ti.history.get(&t.id).cloned().unwrap_or_default(),
                    innovations: innovations_of(ti, t.id),
                }
            })
            .collect();
        if let Some((id, h)) = selected
            .filter(|id| !tracks.iter().any(|t| t.id == *id))
            .and_then(|id| Some((id, ti.history.get(&id)?)))
        {
            tracks.push(InspectedTrack {
                id,
                status: "deleted",
                now: None,
                history: h.clone(),
                innovations: innovations_of(ti, id),
            });
        }
        let taken_by = |index: usize| {
            ti.tracks
                .iter()
                .find(|t| t.candidates.iter().any(|c| c.plot == Some(index) && c.chosen))
                .map(|t| t.id)
        };
        let plots = self.scan.last_plots.iter().enumerate().map(|(index, p)| InspectedPlot {
            index,
            echo: InspectedEcho::of(p),
            still: p.still,
            track: taken_by(index),
        });
        Some(InspectionPicture {
            scan: ti.scan,
            time: ti.time,
            frame: self.scan.frame,
            tracks,
            selected,
            plots: plots.collect(),
            rejected_plots: rejected,
            radar_fix: self.last_fix_match.clone(),
            spoke: self.extractor.spoke_trace().cloned(),
        })
    }
}

fn rejection(r: &RejectedPlot) -> InspectedRejection {
    InspectedRejection {
        echo: InspectedEcho::of(&r.plot),
        reason: r.reason,
    }
}

fn innovations_of(ti: &crate::core::ata::inspect::TrackerInspection, id: u32) -> Vec<crate::core::ata::inspect::Innovation> {
    ti.innovations.get(&id).map(|s| s.iter().copied().collect()).unwrap_or_default()
}
