//! Deleter: seed 002 §2.1, the fourth process — "a track is deleted when no data associated
//! with it is found in 4 consecutive scans" ([`TrackerConfig::max_missed`]), and §3.3 (1): a
//! track whose gate would grow past the largest step is lost too.
//!
//! With score-based confirmation (`score.rs`) a firm track is also lost at a miss that leaves
//! its score [`FIRM_DROP`] below its highest: a track whose last plots fitted poorly goes
//! before the fourth miss.
//!
//! A firm track is **lost** first, reported once with a lost-target event (the navigator must
//! be told), and deleted at the start of the next scan. Tentative tracks are the initiator's:
//! they are dropped silently.

use super::score::{Confirmation, FIRM_DROP};
use super::{Track, TrackEvent, TrackStatus, TrackerConfig};
use serde::Serialize;

/// Deletes the tracks reported lost last scan.
pub(super) fn delete_reported_lost(tracks: &mut Vec<Track>) {
    tracks.retain(|t| t.status != TrackStatus::Lost);
}

/// After a miss: a firm track that has now missed `max_missed` scans running, whose gate
/// grew past the largest step, or whose score fell too far, is lost; returns the event the
/// navigator is told.
pub(super) fn lose_if_missed(track: &mut Track, beyond_largest_gate: bool, config: &TrackerConfig) -> Option<TrackEvent> {
    if track.status != TrackStatus::Firm {
        return None;
    }
    let score_fell = config.confirmation == Confirmation::Score && track.score < track.score_max - FIRM_DROP;
    let why = if track.consecutive_misses >= config.max_missed {
        LossReason::Misses
    } else if beyond_largest_gate {
        LossReason::GateTooLarge
    } else if score_fell {
        LossReason::ScoreFell
    } else {
        return None;
    };
    track.status = TrackStatus::Lost;
    // kept on the track for the inspector (a byte): the navigator is told by the event
    track.lost_because = Some(why);
    Some(TrackEvent::Lost { id: track.id })
}

/// Why the deleter lost a firm track.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LossReason {
    Misses,
    GateTooLarge,
    ScoreFell,
}

impl LossReason {
    /// In the inspector's words, with the lost track's figures.
    pub fn describe(self, track: &Track) -> String {
        match self {
            LossReason::Misses => format!("lost after {} misses", track.consecutive_misses),
            LossReason::GateTooLarge => "lost: its gate would grow past the largest step".into(),
            LossReason::ScoreFell => format!(
                "lost: its score fell to {:.1}, more than {FIRM_DROP} below its highest ({:.1})",
                track.score, track.score_max
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::ata::gate::GATE_STEPS;
    use crate::core::ata::initiator::tentative_track;
    use crate::core::ata::updater::coast;
    use crate::core::ata::{Plot, TrackerConfig};
    use crate::core::geo::EastNorth;
    use crate::core::sensors::UtcTime;

    fn track(status: TrackStatus, gate_step: usize) -> Track {
        let at = |t: f64, north_m: f64| Plot::measured(UtcTime::from_seconds(1e9 + t), north_m, 0.0, EastNorth::default());
        let t = tentative_track(&TrackerConfig::default(), 9, &at(0.0, 3000.0), &at(2.5, 3010.0), 1e-8);
        Track { status, gate_step, ..t }
    }

    /// Coasts `t` and asks the deleter, as a scan without a plot does.
    fn miss(t: &mut Track, max_missed: u32) -> Option<TrackEvent> {
        let config = TrackerConfig {
            max_missed,
            ..TrackerConfig::default()
        };
        let beyond_largest_gate = coast(t);
        t.add_score(config.miss_gain());
        lose_if_missed(t, beyond_largest_gate, &config)
    }

    #[test]
    fn a_firm_track_is_lost_on_exactly_the_fourth_missed_scan() {
        let max_missed = TrackerConfig::default().max_missed;
        assert_eq!(max_missed, 4, "seed 002");
        let mut t = track(TrackStatus::Firm, 0);
        for missed in 1..max_missed {
            assert_eq!(miss(&mut t, max_missed), None, "{missed} missed");
            assert_eq!(t.status, TrackStatus::Firm);
        }
        assert_eq!(miss(&mut t, max_missed), Some(TrackEvent::Lost { id: 9 }));
        assert_eq!(t.status, TrackStatus::Lost);
    }

    #[test]
    fn a_firm_track_whose_plots_fitted_poorly_is_lost_before_the_fourth_miss() {
        let mut t = track(TrackStatus::Firm, 0);
        // its last plot was far from where it was predicted
        t.score_max = t.score + 3.0;
        assert_eq!(miss(&mut t, 4), None);
        assert_eq!(miss(&mut t, 4), None);
        assert_eq!(miss(&mut t, 4), Some(TrackEvent::Lost { id: 9 }), "3 + 3 × 2.3 below its highest");
        let mut m_of_n = track(TrackStatus::Firm, 0);
        m_of_n.score_max = m_of_n.score + 3.0;
        let config = TrackerConfig {
            confirmation: Confirmation::MOfN,
            ..TrackerConfig::default()
        };
        for _ in 0..3 {
            coast(&mut m_of_n);
            m_of_n.add_score(config.miss_gain());
            assert_eq!(lose_if_missed(&mut m_of_n, false, &config), None, "M-of-N counts misses only");
        }
    }

    #[test]
    fn a_gate_grown_past_the_largest_step_loses_the_track_sooner() {
        let mut t = track(TrackStatus::Firm, GATE_STEPS.len() - 1);
        assert_eq!(miss(&mut t, 4), Some(TrackEvent::Lost { id: 9 }));
        assert_eq!(t.consecutive_misses, 1);
    }

    #[test]
    fn a_tentative_track_is_never_reported_lost() {
        let mut t = track(TrackStatus::Tentative, 0);
        for _ in 0..6 {
            assert_eq!(miss(&mut t, 4), None);
        }
        assert_eq!(t.status, TrackStatus::Tentative);
    }

    #[test]
    fn only_the_tracks_reported_lost_are_deleted() {
        let mut tracks = vec![
            track(TrackStatus::Firm, 0),
            Track {
                id: 10,
                ..track(TrackStatus::Lost, 0)
            },
            Track {
                id: 11,
                ..track(TrackStatus::Tentative, 0)
            },
        ];
        delete_reported_lost(&mut tracks);
        assert_eq!(tracks.iter().map(|t| t.id).collect::<Vec<_>>(), vec![9, 11]);
    }
}
