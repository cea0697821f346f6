//! AIS targets as the display shows them: dead-reckoned to now, with range, bearing, CPA and
//! TCPA from own ship, and the radar track that is the same ship.
//!
//! Association follows MSC.192(79) 5.28: an AIS target and a firm radar track are one ship when
//! their positions, courses and speeds agree; the nearest pairs are taken first and a track goes
//! to one AIS target only. Nothing here decodes AIS or tracks echoes: it joins the two.

use super::{AisDecoder, AisTarget, LOST_AFTER_S};
use crate::core::ata::{OwnMotion, TrackReport, TrackStatus};
use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane, rhumb_direct, wrap_180};
use crate::core::time::UtcTime;
use serde::Serialize;
use std::collections::BTreeSet;

/// An AIS target and a radar track are the same ship when their positions differ by less than
/// this plus [`AIS_ASSOCIATION_RANGE_FRACTION`] of the range…
pub const AIS_ASSOCIATION_M: f64 = 150.0;
pub const AIS_ASSOCIATION_RANGE_FRACTION: f64 = 0.02;
/// …their speeds by less than this…
pub const AIS_ASSOCIATION_SPEED_KN: f64 = 3.0;
/// …and, above 2 kn, their courses by less than this.
pub const AIS_ASSOCIATION_COURSE_DEG: f64 = 30.0;

/// An AIS target as the display shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AisContact {
    pub target: AisTarget,
    /// Dead-reckoned from its last report to the picture's time with its COG/SOG.
    pub position: Option<LatLon>,
    pub range_m: Option<f64>,
    pub bearing_deg: Option<f64>,
    pub cpa_m: Option<f64>,
    pub tcpa_s: Option<f64>,
    /// Speed relative to own ship, knots: below [`crate::core::acquisition::MIN_CLOSING_KN`] the
    /// TCPA is the noise's, and the ship is not closing.
    pub rel_speed_kn: Option<f64>,
    /// Not heard for [`LOST_AFTER_S`].
    pub lost: bool,
    /// CPA below the limit within the TCPA limit.
    pub dangerous: bool,
    /// The radar track that is the same ship (MSC.192(79) 5.28: position, course and speed agree).
    pub track: Option<u32>,
}

/// Every AIS target heard, nearest first. `own` is own ship in `plane`; `is_dangerous` judges a
/// CPA (metres), TCPA (seconds) and relative speed (knots) against the navigator's limits.
pub fn contacts(
    decoder: &AisDecoder,
    now: UtcTime,
    own: Option<&OwnMotion>,
    plane: Option<&LocalPlane>,
    reports: &[TrackReport],
    is_dangerous: impl Fn(f64, f64, f64) -> bool,
) -> Vec<AisContact> {
    let mut out: Vec<AisContact> = decoder.targets().map(|t| contact(t, now, own, plane, &is_dangerous)).collect();
    if let Some(plane) = plane {
        associate(&mut out, reports, plane);
    }
    out.sort_by(|a, b| a.range_m.unwrap_or(f64::MAX).total_cmp(&b.range_m.unwrap_or(f64::MAX)));
    out
}

fn contact(t: &AisTarget, now: UtcTime, own: Option<&OwnMotion>, plane: Option<&LocalPlane>, is_dangerous: &impl Fn(f64, f64, f64) -> bool) -> AisContact {
    let position = match (t.position, t.last_position) {
        (Some(p), Some(at)) => {
            let dt = now.seconds_since(at).clamp(0.0, LOST_AFTER_S);
            match (t.sog_kn, t.cog_deg) {
                (Some(v), Some(c)) if v > 0.0 => Some(rhumb_direct(p, c, v * KN_MS * dt)),
                _ => Some(p),
            }
        }
        _ => None,
    };
    let lost = now.seconds_since(t.last_heard) > LOST_AFTER_S;
    let (mut range_m, mut bearing_deg, mut cpa_m, mut tcpa_s, mut rel_speed_kn) = (None, None, None, None, None);
    if let (Some(p), Some(own), Some(plane)) = (position, own, plane) {
        let rel = plane.to_local(p) - own.position;
        range_m = Some(rel.norm_m());
        bearing_deg = Some(rel.bearing_deg());
        let v = EastNorth::from_polar(t.sog_kn.unwrap_or(0.0) * KN_MS, t.cog_deg.unwrap_or(0.0));
        rel_speed_kn = Some((v - own.velocity).norm_m() / KN_MS);
        let c = crate::core::ata::cpa::cpa(rel, v - own.velocity);
        cpa_m = Some(c.cpa_m);
        tcpa_s = Some(c.tcpa_s);
    }
    let dangerous = !lost && matches!((cpa_m, tcpa_s, rel_speed_kn), (Some(c), Some(t), Some(v)) if is_dangerous(c, t, v));
    AisContact {
        target: t.clone(),
        position,
        range_m,
        bearing_deg,
        cpa_m,
        tcpa_s,
        rel_speed_kn,
        lost,
        dangerous,
        track: None,
    }
}

/// Joins AIS targets and firm radar tracks of the same ship, nearest pairs first.
fn associate(out: &mut [AisContact], reports: &[TrackReport], plane: &LocalPlane) {
    let mut pairs = Vec::new();
    for (i, a) in out.iter().enumerate() {
        let (Some(p), false) = (a.position, a.lost) else { continue };
        for r in reports.iter().filter(|r| r.status == TrackStatus::Firm) {
            let d = (plane.to_local(p) - r.position).norm_m();
            let gate = AIS_ASSOCIATION_M + AIS_ASSOCIATION_RANGE_FRACTION * r.range_m;
            let sog = a.target.sog_kn.unwrap_or(0.0);
            let speed_ok = (sog - r.speed_kn).abs() < AIS_ASSOCIATION_SPEED_KN;
            let course_ok = sog < 2.0 || a.target.cog_deg.is_some_and(|c| wrap_180(c - r.course_deg).abs() < AIS_ASSOCIATION_COURSE_DEG);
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
