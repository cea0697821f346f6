//! The marks on a recorded voyage's timeline, for the replay's transport bar (issue 17): alert
//! changes, the instructor's faults, the radar-fix steps, the route monitor's changes of state and
//! the navigator's other commands, each with its time and a line of text.

use super::{VoyageDb, VoyageError};
use crate::core::sensors::{Command, UtcTime};
use serde::Serialize;

/// What a mark is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MarkKind {
    Alert,
    /// A GNSS (or other sensor) fault the instructor injected.
    Fault,
    /// The navigator started, skipped, confirmed or gave up a radar fix.
    RadarFix,
    /// The route monitor's state changed (safe, warning, danger …).
    Monitor,
    /// Another of the navigator's commands.
    Command,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimelineMark {
    pub time: UtcTime,
    pub kind: MarkKind,
    pub text: String,
}

impl VoyageDb {
    /// Every mark of voyage `voyage_id`, in time order (a recording imported from a capture
    /// or a log has only its commands, if any: nothing else was recorded with it).
    pub fn timeline(&self, voyage_id: i64) -> Result<Vec<TimelineMark>, VoyageError> {
        let mut marks: Vec<TimelineMark> = Vec::new();
        let mark = |time, kind, text| TimelineMark { time, kind, text };
        for a in self.alert_events(voyage_id)? {
            marks.push(mark(a.time, MarkKind::Alert, format!("{} {}: {}", a.priority, a.what, a.text)));
        }
        for (t, f) in self.injected_faults(voyage_id)? {
            marks.push(mark(t, MarkKind::Fault, format!("fault: {} for {:.1} min", f.name(), f.duration_min())));
        }
        let mut status: Option<String> = None;
        for m in self.monitor_steps(voyage_id)? {
            if status.as_deref() != Some(m.status.as_str()) {
                marks.push(mark(m.time, MarkKind::Monitor, format!("route monitor: {} — {}", m.status, m.message)));
                status = Some(m.status);
            }
        }
        for (t, c) in self.commands(voyage_id)? {
            let (kind, text) = match &c {
                Command::StartRadarFix => (MarkKind::RadarFix, "radar fix started".to_string()),
                Command::NextRadarFix => (MarkKind::RadarFix, "radar fix: next candidate".into()),
                Command::ConfirmRadarFix => (MarkKind::RadarFix, "radar fix confirmed".into()),
                Command::CancelRadarFix => (MarkKind::RadarFix, "radar fix given up".into()),
                // the inspector's own switch is not the navigator's doing
                Command::Inspect { .. } | Command::TraceSpoke { .. } => continue,
                other => (MarkKind::Command, format!("command: {other:?}")),
            };
            marks.push(mark(t, kind, text));
        }
        marks.sort_by_key(|m| m.time);
        Ok(marks)
    }
}
