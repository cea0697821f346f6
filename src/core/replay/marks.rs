//! Timeline marks the recording itself does not hold (issue 17): the faults a drill's scenario
//! planned, and — for a recording imported from a capture or a log, which holds no alert changes —
//! the alerts the engine raises while it is replayed, added as the replay reaches them.

use crate::core::engine::Engine;
use crate::core::sensors::UtcTime;
use crate::core::sim::Scenario;
use crate::core::voyage::{MarkKind, TimelineMark};

/// The start and the end of every fault the scenario planned (the instructor's injected ones are
/// recorded and come from the database).
pub fn planned_faults(sc: &Scenario) -> Vec<TimelineMark> {
    let mut marks = Vec::new();
    for w in crate::core::truth::fault_windows(sc.start, &sc.gnss_faults, &sc.sensor_faults) {
        let minutes = w.end.seconds_since(w.start) / 60.0;
        marks.push(TimelineMark {
            time: w.start,
            kind: MarkKind::Fault,
            text: format!("planned fault: {} for {minutes:.1} min", w.name),
        });
        marks.push(TimelineMark {
            time: w.end,
            kind: MarkKind::Fault,
            text: format!("planned fault ends: {}", w.name),
        });
    }
    marks
}

/// Follows the engine's alert changes during a replay and marks those of voyage time not yet
/// marked, so seeking back and playing again adds nothing twice.
#[derive(Debug, Clone, Default)]
pub struct AlertsSeen {
    /// The next alert change to look at.
    next_seq: u64,
    /// Alert changes before this time are marked already.
    marked_to: Option<UtcTime>,
}

impl AlertsSeen {
    /// The engine is back at an earlier state (a keyframe): its changes from there are looked
    /// at again, and only those after what is marked are added.
    pub fn rewound(&mut self, engine: &Engine) {
        self.next_seq = engine.alert_next_seq();
    }

    /// Adds the engine's alert changes up to `reached` to `timeline` (kept in time order).
    pub fn collect(&mut self, engine: &Engine, reached: UtcTime, timeline: &mut Vec<TimelineMark>) {
        for e in engine.alert_events_since(self.next_seq) {
            if self.marked_to.is_some_and(|t| e.time < t) {
                continue;
            }
            let at = timeline.partition_point(|m| m.time <= e.time);
            timeline.insert(
                at,
                TimelineMark {
                    time: e.time,
                    kind: MarkKind::Alert,
                    text: format!("{:?} {}: {} (seen in this replay)", e.priority, e.what, e.text),
                },
            );
        }
        self.next_seq = engine.alert_next_seq();
        if self.marked_to.is_none_or(|t| reached > t) {
            self.marked_to = Some(reached);
        }
    }
}
