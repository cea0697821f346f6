//! A target's encounter with own ship beyond CPA/TCPA: the bow crossing (BCR/BCT), and the
//! closest approach under a trial manoeuvre (MSC.192(79) §5.28.4: a planned course and speed
//! after a delay, the ship's own dynamics left out as IEC 62388 allows for the simple trial).

use crate::core::ata::cpa::{Cpa, cpa};
use crate::core::geo::{EastNorth, KN_MS};
use crate::core::time::UtcTime;

/// Where and when a target crosses own ship's fore-and-aft line ahead of the bow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BowCrossing {
    /// How far ahead of own ship the target crosses, metres.
    pub range_m: f64,
    /// In how long, seconds.
    pub time_s: f64,
}

/// The bow crossing of a target at `rel_position` moving at `rel_velocity_ms` relative to own
/// ship heading `heading_deg` (in the same frame), or `None` when it will not cross ahead: it
/// passes astern, runs parallel, or crossed already.
pub fn bow_crossing(rel_position: EastNorth, rel_velocity_ms: EastNorth, heading_deg: f64) -> Option<BowCrossing> {
    let h = EastNorth::from_polar(1.0, heading_deg);
    let cross = |a: EastNorth| a.east_m * h.north_m - a.north_m * h.east_m;
    let (p, v) = (cross(rel_position), cross(rel_velocity_ms));
    if v.abs() < 1e-9 {
        return None;
    }
    let t = -p / v;
    let at = rel_position + rel_velocity_ms * t;
    let ahead = at.east_m * h.east_m + at.north_m * h.north_m;
    (t > 0.0 && ahead > 0.0).then_some(BowCrossing { range_m: ahead, time_s: t })
}

/// A planned manoeuvre: own ship to `course_deg` at `speed_kn` once `delay_s` has run from
/// `planned_at`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialManoeuvre {
    pub course_deg: f64,
    pub speed_kn: f64,
    pub delay_s: f64,
    pub planned_at: UtcTime,
}

impl TrialManoeuvre {
    /// Seconds until the manoeuvre, at `now`; the trial ends at zero.
    pub fn countdown_s(&self, now: UtcTime) -> f64 {
        self.delay_s - now.seconds_since(self.planned_at)
    }

    pub fn running(&self, now: UtcTime) -> bool {
        self.countdown_s(now) > 0.0
    }

    /// Own ship's velocity after the manoeuvre.
    pub fn velocity(&self) -> EastNorth {
        EastNorth::from_polar(self.speed_kn * KN_MS, self.course_deg)
    }

    /// CPA and TCPA (from now) of a target moving at `target_velocity_ms` (over the ground),
    /// `rel_position` from own ship, if own ship keeps `own_velocity_ms` until the manoeuvre and
    /// then takes the trial's. The relative track is two straight pieces; its closest point is
    /// on one of them.
    pub fn cpa(&self, now: UtcTime, rel_position: EastNorth, target_velocity_ms: EastNorth, own_velocity_ms: EastNorth) -> Cpa {
        let delay = self.countdown_s(now).max(0.0);
        let before = target_velocity_ms - own_velocity_ms;
        let first = cpa(rel_position, before);
        let first = if first.tcpa_s <= 0.0 {
            Cpa {
                cpa_m: rel_position.norm_m(),
                tcpa_s: 0.0,
            }
        } else if first.tcpa_s >= delay {
            let at = rel_position + before * delay;
            Cpa {
                cpa_m: at.norm_m(),
                tcpa_s: delay,
            }
        } else {
            first
        };
        let at_manoeuvre = rel_position + before * delay;
        let after = cpa(at_manoeuvre, target_velocity_ms - self.velocity());
        let second = Cpa {
            cpa_m: if after.tcpa_s > 0.0 { after.cpa_m } else { at_manoeuvre.norm_m() },
            tcpa_s: delay + after.tcpa_s.max(0.0),
        };
        if second.cpa_m < first.cpa_m { second } else { first }
    }
}
