//! Which tracked targets the navigator sees, and their alarms (beside the ATA tracker).
//!
//! The tracker ([`crate::core::ata`]) follows every echo it can; a target is *shown* (drawn,
//! listed and alarmed) once it is acquired — automatically when a firm track is inside the
//! guard zone, or by the navigator's click — and until cancelled. [`TargetWatch`] keeps that
//! choice and, once a scan, raises through bridge alert management:
//! - a CPA/TCPA alarm (category A) for a shown target closer than the CPA limit within the TCPA
//!   limit, once its vector is shown: for its first [`TREND_S`] a target is in *initial
//!   acquisition* (IMO MSC.192(79) 5.25: the relative motion trend within 1 min), drawn with
//!   the acquisition symbol and no vector, as ARPAs do — its velocity, from a few scans of plots
//!   that jitter by tens of metres, could say anything, and a still echo at a berth would alarm;
//! - a lost-target warning for [`LOST_WARNING_S`] when the tracker loses a shown target;
//! - a CPA/TCPA alarm for a dangerous AIS target (IEC 62388: activated AIS targets alarm as
//!   tracked ones do; every AIS target heard is activated here), unless it is the same ship as
//!   a shown radar target, whose own alarm is the one given.
//!
//! A target is dangerous only while it closes at [`MIN_CLOSING_KN`] or more: with no relative
//! motion its CPA is its range now, and a moored boat seen from a moored boat drew red with a
//! TCPA that GNSS noise at rest and AIS's 0.1 kn steps chose at random (the GoFree log at
//! Harlingen: two moored ships 0.27 and 0.37 NM off, red).
//!
//! It knows nothing of the engine, the radar picture or the route.

use crate::core::ais::AisContact;
#[cfg(test)]
use crate::core::alerts::AlertState;
use crate::core::alerts::{AlertKey, AlertManager, Category, Priority};
use crate::core::ata::{Track, TrackEvent, TrackReport, TrackStatus};
use crate::core::geo::{EastNorth, LatLon, LocalPlane, NM_M};
use crate::core::time::UtcTime;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};

/// A target lost beyond this fraction of the radar's range went out of range.
pub const OUT_OF_RANGE_FRACTION: f64 = 0.9;

/// How long a lost-target warning stays up, seconds.
pub const LOST_WARNING_S: f64 = 60.0;
/// Seconds of tracking before a target's vector, CPA and TCPA are shown and alarmed.
pub const TREND_S: f64 = 60.0;
/// Relative speed below which a target is not closing: GNSS speed at rest scatters by 0.1–0.2 kn
/// and AIS reports speed in 0.1 kn steps, knots. Closing this slowly, a target within the TCPA
/// limit is within 0.1 NM already.
pub const MIN_CLOSING_KN: f64 = 0.5;
/// A click acquires the echo within this distance.
pub const ACQUIRE_RADIUS_M: f64 = 300.0;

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
    /// On the chart; `None` while the radar's targets are tracked in its own frame (no position
    /// or no heading).
    pub position: Option<LatLon>,
    pub acquisition: Acquisition,
    /// Tracked for [`TREND_S`]: its vector, CPA and TCPA are shown (before, it is in initial
    /// acquisition).
    pub vector_valid: bool,
    /// CPA below the limit within the TCPA limit (once its vector is valid).
    pub dangerous: bool,
    /// Past plot positions in the local plane, oldest first.
    pub past: Vec<EastNorth>,
}

/// The navigator's choice of targets and the limits that make one dangerous.
#[derive(Debug, Clone)]
pub struct TargetWatch {
    acquired: BTreeMap<u32, Acquisition>,
    cancelled: BTreeSet<u32>,
    /// Clicks where no track was yet: the next track that firms up there is acquired.
    pending: Vec<EastNorth>,
    /// Shown targets the tracker lost, and when.
    lost: BTreeMap<u32, UtcTime>,
    /// Each shown target's range at the last scan, metres: one lost at the edge of the range
    /// scale went out of range, which is no loss to warn of.
    last_range_m: BTreeMap<u32, f64>,
    dangerous: BTreeSet<u32>,
    pub guard_zone_m: Option<(f64, f64)>,
    pub cpa_limit_m: f64,
    pub tcpa_limit_s: f64,
}

impl Default for TargetWatch {
    fn default() -> Self {
        TargetWatch {
            acquired: BTreeMap::new(),
            cancelled: BTreeSet::new(),
            pending: Vec::new(),
            lost: BTreeMap::new(),
            last_range_m: BTreeMap::new(),
            dangerous: BTreeSet::new(),
            guard_zone_m: Some((0.05 * NM_M, 6.0 * NM_M)),
            cpa_limit_m: 0.5 * NM_M,
            tcpa_limit_s: 12.0 * 60.0,
        }
    }
}

impl TargetWatch {
    /// After a scan: the tracker's events and reports. Lost targets warn — but one that went
    /// beyond the radar's range (`radar_range_m`, its last range in the outer tenth of it, as
    /// after a change to a shorter range) ends quietly — the alarms are raised, then firm tracks
    /// in the guard zone or where the navigator clicked are acquired.
    pub fn after_scan(&mut self, events: &[TrackEvent], reports: &[TrackReport], now: UtcTime, alerts: &mut AlertManager, radar_range_m: f64) {
        for e in events {
            if let TrackEvent::Lost { id } = e {
                let out_of_range = self.last_range_m.get(id).is_some_and(|r| *r >= OUT_OF_RANGE_FRACTION * radar_range_m);
                if self.acquired.remove(id).is_some() && !out_of_range {
                    self.lost.insert(*id, now);
                }
            }
        }
        self.lost.retain(|_, t| now.seconds_since(*t) <= LOST_WARNING_S);
        self.raise_alerts(reports, now, alerts);
        for r in reports {
            if r.status != TrackStatus::Firm || self.acquired.contains_key(&r.id) || self.cancelled.contains(&r.id) {
                continue;
            }
            if let Some(i) = self.pending.iter().position(|p| (*p - r.position).norm_m() <= ACQUIRE_RADIUS_M) {
                self.pending.remove(i);
                self.acquired.insert(r.id, Acquisition::Manual);
            } else if let Some((inner, outer)) = self.guard_zone_m {
                if (inner..=outer).contains(&r.range_m) {
                    self.acquired.insert(r.id, Acquisition::Auto);
                }
            }
        }
        // after this scan's acquisitions, so one acquired now and lost at the next scan counts
        self.last_range_m = reports
            .iter()
            .filter(|r| self.acquired.contains_key(&r.id))
            .map(|r| (r.id, r.range_m))
            .collect();
    }

    /// The navigator clicked at `p` (local plane): the nearest live track within
    /// [`ACQUIRE_RADIUS_M`] is acquired, or the next that firms up there.
    pub fn acquire_at(&mut self, p: EastNorth, reports: &[TrackReport]) {
        let nearest = reports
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
            None => self.pending.push(p),
        }
    }

    /// Stop showing and alarming a target.
    pub fn cancel(&mut self, id: u32) {
        self.acquired.remove(&id);
        self.lost.remove(&id);
        self.cancelled.insert(id);
    }

    /// A target that was no target (charted land's echo, as the chart shows once it can be
    /// used): no longer shown, and not warned of as lost.
    pub fn end_quietly(&mut self, id: u32) {
        self.acquired.remove(&id);
        self.lost.remove(&id);
        self.last_range_m.remove(&id);
    }

    /// Forgets the tracks (the tracker starts again in another frame); the settings stay.
    /// Acquisition clicks still waiting for a track are forgotten (their places were in a frame
    /// the tracks have left).
    pub fn forget_pending(&mut self) {
        self.pending.clear();
    }

    pub fn forget_tracks(&mut self) {
        self.acquired.clear();
        self.cancelled.clear();
        self.pending.clear();
        self.lost.clear();
        self.dangerous.clear();
    }

    /// A target with this CPA and TCPA, closing at this relative speed, is dangerous.
    pub fn is_dangerous(&self, cpa_m: f64, tcpa_s: f64, rel_speed_kn: f64) -> bool {
        cpa_m < self.cpa_limit_m && tcpa_s >= 0.0 && tcpa_s < self.tcpa_limit_s && rel_speed_kn >= MIN_CLOSING_KN
    }

    /// CPA/TCPA alarms (category A) and lost-target warnings through the alert state machine.
    fn raise_alerts(&mut self, reports: &[TrackReport], now: UtcTime, alerts: &mut AlertManager) {
        let mut now_dangerous = BTreeSet::new();
        for r in reports {
            if !self.acquired.contains_key(&r.id) {
                continue;
            }
            if r.status == TrackStatus::Firm && r.tracked_s >= TREND_S && self.is_dangerous(r.cpa_m, r.tcpa_s, r.rel_speed_kn) {
                now_dangerous.insert(r.id);
                let text = format!("CPA/TCPA target {}: CPA {:.2} NM in {:.1} min", r.id, r.cpa_m / NM_M, r.tcpa_s / 60.0);
                alerts.condition(AlertKey::Cpa { track: r.id }, Priority::Alarm, Category::A, &text, true, now);
            }
        }
        // every CPA alert no longer dangerous is reported clear until the alert manager has held
        // it long enough to let it go (a cancelled or deleted track included)
        clear_gone(
            alerts,
            (Priority::Alarm, Category::A),
            now,
            |k| matches!(k, AlertKey::Cpa { track } if !now_dangerous.contains(&track)),
        );
        self.dangerous = now_dangerous;
        for id in self.lost.keys() {
            alerts.condition(
                AlertKey::LostTarget { track: *id },
                Priority::Warning,
                Category::B,
                &format!("Lost target {id}"),
                true,
                now,
            );
        }
        clear_gone(
            alerts,
            (Priority::Warning, Category::B),
            now,
            |k| matches!(k, AlertKey::LostTarget { track } if !self.lost.contains_key(&track)),
        );
        alerts.tick(now);
    }

    /// CPA/TCPA alarms for the dangerous AIS targets in `contacts` (the picture's), but not for
    /// one that is the same ship as a shown radar target (its alarm is the radar target's).
    pub fn ais_alerts(&self, contacts: &[AisContact], now: UtcTime, alerts: &mut AlertManager) {
        let mut dangerous = BTreeSet::new();
        for c in contacts
            .iter()
            .filter(|c| c.dangerous && c.track.is_none_or(|id| !self.acquired.contains_key(&id)))
        {
            let mmsi = c.target.mmsi;
            dangerous.insert(mmsi);
            let name = c.target.name.as_deref().map_or_else(|| mmsi.to_string(), |n| format!("{n} ({mmsi})"));
            let (cpa_m, tcpa_s) = (c.cpa_m.unwrap_or(0.0), c.tcpa_s.unwrap_or(0.0));
            let text = format!("CPA/TCPA AIS {name}: CPA {:.2} NM in {:.1} min", cpa_m / NM_M, tcpa_s / 60.0);
            alerts.condition(AlertKey::AisCpa { mmsi }, Priority::Alarm, Category::A, &text, true, now);
        }
        clear_gone(
            alerts,
            (Priority::Alarm, Category::A),
            now,
            |k| matches!(k, AlertKey::AisCpa { mmsi } if !dangerous.contains(&mmsi)),
        );
        alerts.tick(now);
    }

    /// The reports of the shown targets.
    pub fn shown<'a>(&'a self, reports: &'a [TrackReport]) -> impl Iterator<Item = &'a TrackReport> + 'a {
        reports.iter().filter(|r| self.acquired.contains_key(&r.id))
    }

    /// The shown targets, with their past positions from the tracker's `tracks`; placed on the
    /// chart when `plane` is the tracks' frame.
    pub fn targets(&self, reports: &[TrackReport], tracks: &[Track], plane: Option<&LocalPlane>) -> Vec<Target> {
        let mut targets = Vec::new();
        for r in reports {
            let Some(&acquisition) = self.acquired.get(&r.id) else { continue };
            let past = tracks
                .iter()
                .find(|t| t.id == r.id)
                .map(|t| t.history.iter().map(|h| h.1).collect())
                .unwrap_or_default();
            targets.push(Target {
                track: r.clone(),
                position: plane.map(|p| p.to_latlon(r.position)),
                acquisition,
                vector_valid: r.tracked_s >= TREND_S,
                dangerous: self.dangerous.contains(&r.id),
                past,
            });
        }
        targets
    }
}

/// Reports clear each active alert `gone` picks (its condition no longer holds), of this
/// priority and category.
fn clear_gone(alerts: &mut AlertManager, (priority, category): (Priority, Category), now: UtcTime, gone: impl Fn(AlertKey) -> bool) {
    let keys: Vec<AlertKey> = alerts.active().iter().map(|a| a.key).filter(|k| gone(*k)).collect();
    for k in keys {
        alerts.condition(k, priority, category, "", false, now);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A firm track 0.1 NM off, closing to 50 m in two minutes, tracked for `tracked_s`.
    fn closing(tracked_s: f64) -> TrackReport {
        TrackReport {
            id: 7,
            status: TrackStatus::Firm,
            time: UtcTime::from_seconds(1e9),
            position: EastNorth::new(0.0, 185.0),
            velocity: EastNorth::new(0.0, -1.1),
            range_m: 185.0,
            bearing_deg: 0.0,
            course_deg: 180.0,
            speed_kn: 2.1,
            rel_course_deg: 180.0,
            rel_speed_kn: 2.1,
            cpa_m: 50.0,
            tcpa_s: 120.0,
            tracked_s,
        }
    }

    fn cpa_alarms(alerts: &AlertManager) -> usize {
        alerts.active().iter().filter(|a| matches!(a.key, AlertKey::Cpa { .. })).count()
    }

    #[test]
    fn a_target_in_initial_acquisition_shows_no_vector_and_raises_no_cpa_alarm_until_its_trend_is_in() {
        let mut watch = TargetWatch::default();
        let mut alerts = AlertManager::default();
        let now = UtcTime::from_seconds(1e9);
        watch.after_scan(&[], &[closing(10.0)], now, &mut alerts, 6.0 * NM_M);
        // acquired in the guard zone this scan; still acquiring at the next
        watch.after_scan(&[], &[closing(TREND_S - 2.5)], now.plus_seconds(2.5), &mut alerts, 6.0 * NM_M);
        let t = &watch.targets(&[closing(TREND_S - 2.5)], &[], None)[0];
        assert!(!t.vector_valid && !t.dangerous, "{t:?}");
        assert_eq!(cpa_alarms(&alerts), 0);
        // a minute of tracking: the vector is shown and the alarm raised
        watch.after_scan(&[], &[closing(TREND_S)], now.plus_seconds(5.0), &mut alerts, 6.0 * NM_M);
        let t = &watch.targets(&[closing(TREND_S)], &[], None)[0];
        assert!(t.vector_valid && t.dangerous, "{t:?}");
        assert_eq!(cpa_alarms(&alerts), 1);
    }

    /// A target lost at 1 NM warns; one lost at 2.9 NM on the 3 NM scale went out of range and
    /// ends quietly, as does one beyond a shorter scale the navigator just chose.
    #[test]
    fn a_target_that_leaves_the_range_is_not_a_lost_target() {
        let lost_at = |range_nm: f64, scale_nm: f64| {
            let mut watch = TargetWatch::default();
            let mut alerts = AlertManager::default();
            let now = UtcTime::from_seconds(1e9);
            let at = TrackReport {
                range_m: range_nm * NM_M,
                position: EastNorth::new(0.0, range_nm * NM_M),
                ..closing(TREND_S)
            };
            watch.after_scan(&[], &[at.clone()], now, &mut alerts, 3.0 * NM_M);
            watch.after_scan(&[], &[at], now.plus_seconds(2.5), &mut alerts, 3.0 * NM_M);
            watch.after_scan(&[TrackEvent::Lost { id: 7 }], &[], now.plus_seconds(5.0), &mut alerts, scale_nm * NM_M);
            alerts.active().iter().any(|a| a.key == AlertKey::LostTarget { track: 7 })
        };
        assert!(lost_at(1.0, 3.0));
        assert!(!lost_at(2.9, 3.0));
        assert!(!lost_at(2.0, 1.5), "beyond the new, shorter scale");
        assert!(lost_at(1.0, 1.5));
    }

    /// An AIS target 0.3 NM off, its CPA and TCPA as given, closing at `rel_speed_kn`, judged as
    /// the engine judges one; `track`: the radar track that is the same ship.
    fn ais(mmsi: u32, cpa_nm: f64, tcpa_min: f64, rel_speed_kn: f64, track: Option<u32>) -> AisContact {
        let watch = TargetWatch::default();
        AisContact {
            target: crate::core::ais::AisTarget {
                name: (mmsi == 1).then(|| "MARGOT".to_string()),
                ..crate::core::ais::AisTarget::heard(mmsi, crate::core::ais::AisClass::A, UtcTime::from_seconds(1e9))
            },
            position: None,
            range_m: Some(0.3 * NM_M),
            bearing_deg: Some(0.0),
            cpa_m: Some(cpa_nm * NM_M),
            tcpa_s: Some(tcpa_min * 60.0),
            rel_speed_kn: Some(rel_speed_kn),
            lost: false,
            dangerous: watch.is_dangerous(cpa_nm * NM_M, tcpa_min * 60.0, rel_speed_kn),
            track,
        }
    }

    /// A dangerous AIS target alarms as a radar target does, and the alarm clears when it is no
    /// longer dangerous; one that is the same ship as a shown radar target leaves the alarm to
    /// that target; a moored ship seen from a moored ship, its CPA inside the limit but closing
    /// at GNSS noise, is not dangerous (the GoFree log drew two red, with no alarm).
    #[test]
    fn a_dangerous_ais_target_alarms_unless_its_radar_target_does() {
        let mut watch = TargetWatch::default();
        let mut alerts = AlertManager::default();
        let now = UtcTime::from_seconds(1e9);
        // radar track 7 is shown (acquired in the guard zone)
        watch.after_scan(&[], &[closing(TREND_S)], now, &mut alerts, 6.0 * NM_M);
        let moored = ais(3, 0.27, 7.7, 0.1, None);
        assert!(!moored.dangerous);
        let contacts = [ais(1, 0.1, 5.0, 8.0, None), ais(2, 0.05, 2.0, 2.1, Some(7)), moored];
        watch.ais_alerts(&contacts, now, &mut alerts);
        let ais_alarms = |alerts: &AlertManager| -> Vec<(AlertKey, String)> {
            let live = alerts
                .active()
                .into_iter()
                .filter(|a| matches!(a.key, AlertKey::AisCpa { .. }) && a.state != AlertState::Normal);
            live.filter(|a| matches!(a.state, AlertState::ActiveUnacknowledged))
                .map(|a| (a.key, a.text.clone()))
                .collect()
        };
        assert_eq!(
            ais_alarms(&alerts),
            [(AlertKey::AisCpa { mmsi: 1 }, "CPA/TCPA AIS MARGOT (1): CPA 0.10 NM in 5.0 min".to_string())]
        );
        // it passes: no longer dangerous, the alarm is rectified once the alert hysteresis has
        // seen it stay clear
        for s in 1..=30 {
            watch.ais_alerts(&[ais(1, 0.1, -1.0, 8.0, None)], now.plus_seconds(s as f64), &mut alerts);
        }
        assert!(ais_alarms(&alerts).is_empty(), "{:?}", alerts.active());
        assert_eq!(
            alerts.get(AlertKey::AisCpa { mmsi: 1 }).map(|a| a.state),
            Some(AlertState::RectifiedUnacknowledged)
        );
    }
}
