//! Bridge alert management (IMO MSC.302(87), IEC 62923): priorities, states and timing.
//!
//! [`AlertManager`] keeps one [`Alert`] per condition (an [`AlertKey`], written `cpa:3`). The
//! detecting functions report each condition every cycle with [`AlertManager::condition`]; the
//! navigator acknowledges, silences or transfers; [`AlertManager::tick`] runs the timers.
//!
//! ```text
//! NORMAL --condition--> V active-unacknowledged --silence--> S --30 s--> V
//! V|S --acknowledge--> A active-acknowledged --condition clears--> NORMAL
//! V|S --condition clears--> U rectified-unacknowledged --acknowledge--> NORMAL;  U --condition--> V
//! "clears" means clear for 3 s (a condition back within that stays one alert); a state the
//! condition drives lasts at least 1 s
//! V|S --transfer (category B)--> O --clears--> NORMAL
//! warning unacknowledged for its repeat time (60 s) --> repeated, or escalated to alarm
//! caution: active/normal only, no sound, no acknowledgement; emergency alarm: cannot be silenced
//! ```
//! Priorities: emergency alarm > alarm > warning > caution. Category A (collision, grounding) is
//! acknowledged only at the equipment that raised it (`at_source`).

use crate::core::time::UtcTime;
use serde::Serialize;
use std::collections::BTreeMap;
use thiserror::Error;

/// What an alert is about: one key per condition, so a condition that holds again is the same
/// alert. Written (in recordings, commands and on the wire) as `cpa:3`, `lost:3`, `gnss:jump`,
/// `route:safe_width`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AlertKey {
    /// A shown target closer than the CPA limit within the TCPA limit.
    Cpa {
        track: u32,
    },
    /// A dangerous AIS target (by its MMSI).
    AisCpa {
        mmsi: u32,
    },
    /// A shown target the tracker lost.
    LostTarget {
        track: u32,
    },
    Gnss(GnssAlert),
    Route(RouteAlert),
    /// A sensor heard before has fallen silent (IEC 62388: the loss of a heading or speed input
    /// is alerted, not only shown).
    Sensor(SensorAlert),
}

/// Sensors whose silence is alerted (the position's is [`GnssAlert::Lost`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SensorAlert {
    /// The gyro or compass: the radar goes head up (unless its spokes carry a heading), true
    /// vectors and the drift check wait.
    Heading,
    /// The speed log: dead reckoning goes on less sure, the drift check waits.
    Log,
}

/// The GNSS integrity alerts (seed 000 Ph2 starts on them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GnssAlert {
    Lost,
    Jamming,
    Jump,
    Drift,
    OnLand,
    Degraded,
    /// The drift check's limits are raised over the configured step by a noisy receiver.
    DriftInsensitive,
}

/// The route monitor's alerts (seed 000 Ph1 Step D).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RouteAlert {
    SafeWidth,
    History,
    Lookahead,
    Eta,
    /// The predicted track meets the safety contour, land or an isolated danger of the ENC.
    Grounding,
}

const GNSS_ALERT_NAMES: [(GnssAlert, &str); 7] = [
    (GnssAlert::Lost, "lost"),
    (GnssAlert::Jamming, "jamming"),
    (GnssAlert::Jump, "jump"),
    (GnssAlert::Drift, "drift"),
    (GnssAlert::OnLand, "on_land"),
    (GnssAlert::Degraded, "degraded"),
    (GnssAlert::DriftInsensitive, "drift_insensitive"),
];
const ROUTE_ALERT_NAMES: [(RouteAlert, &str); 5] = [
    (RouteAlert::SafeWidth, "safe_width"),
    (RouteAlert::History, "history"),
    (RouteAlert::Lookahead, "lookahead"),
    (RouteAlert::Eta, "eta"),
    (RouteAlert::Grounding, "grounding"),
];

const SENSOR_ALERT_NAMES: [(SensorAlert, &str); 2] = [(SensorAlert::Heading, "heading"), (SensorAlert::Log, "log")];

/// The names of a table, as `a|b|c` for a message.
fn names<K>(table: &[(K, &'static str)]) -> String {
    table.iter().map(|(_, n)| *n).collect::<Vec<_>>().join("|")
}

fn name_of<K: PartialEq>(names: &[(K, &'static str)], k: K) -> &'static str {
    names.iter().find(|(n, _)| *n == k).map_or("?", |(_, s)| *s)
}

impl AlertKey {
    /// A GNSS integrity alert.
    pub fn is_gnss(&self) -> bool {
        matches!(self, AlertKey::Gnss(_))
    }
}

impl std::fmt::Display for AlertKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            AlertKey::Cpa { track } => write!(f, "cpa:{track}"),
            AlertKey::AisCpa { mmsi } => write!(f, "ais_cpa:{mmsi}"),
            AlertKey::LostTarget { track } => write!(f, "lost:{track}"),
            AlertKey::Gnss(g) => write!(f, "gnss:{}", name_of(&GNSS_ALERT_NAMES, g)),
            AlertKey::Route(r) => write!(f, "route:{}", name_of(&ROUTE_ALERT_NAMES, r)),
            AlertKey::Sensor(k) => write!(f, "sensor:{}", name_of(&SENSOR_ALERT_NAMES, k)),
        }
    }
}

impl std::str::FromStr for AlertKey {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!(
                "alert key '{s}': expected cpa:N, ais_cpa:MMSI, lost:N, gnss:({}), route:({}) or sensor:({})",
                names(&GNSS_ALERT_NAMES),
                names(&ROUTE_ALERT_NAMES),
                names(&SENSOR_ALERT_NAMES)
            )
        };
        let (kind, what) = s.split_once(':').ok_or_else(bad)?;
        let track = || what.parse::<u32>().map_err(|_| bad());
        match kind {
            "cpa" => Ok(AlertKey::Cpa { track: track()? }),
            "ais_cpa" => Ok(AlertKey::AisCpa { mmsi: track()? }),
            "lost" => Ok(AlertKey::LostTarget { track: track()? }),
            "gnss" => GNSS_ALERT_NAMES
                .iter()
                .find(|(_, n)| *n == what)
                .map(|(g, _)| AlertKey::Gnss(*g))
                .ok_or_else(bad),
            "route" => ROUTE_ALERT_NAMES
                .iter()
                .find(|(_, n)| *n == what)
                .map(|(r, _)| AlertKey::Route(*r))
                .ok_or_else(bad),
            "sensor" => SENSOR_ALERT_NAMES
                .iter()
                .find(|(_, n)| *n == what)
                .map(|(k, _)| AlertKey::Sensor(*k))
                .ok_or_else(bad),
            _ => Err(bad()),
        }
    }
}

/// Alerts are kept in the order of their written keys, as they always were: equal-priority
/// alerts are listed in that order.
impl Ord for AlertKey {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.to_string().cmp(&other.to_string())
    }
}

impl PartialOrd for AlertKey {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq<&str> for AlertKey {
    fn eq(&self, other: &&str) -> bool {
        self.to_string() == *other
    }
}

impl Serialize for AlertKey {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> serde::Deserialize<'de> for AlertKey {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Priority {
    EmergencyAlarm,
    Alarm,
    Warning,
    Caution,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Category {
    /// Needs the information at the source to decide (collision, grounding).
    A,
    B,
}

/// MSC.302(87) alert states, with their IEC 61162-1 letters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum AlertState {
    /// V: active, unacknowledged.
    ActiveUnacknowledged,
    /// S: active, silenced.
    ActiveSilenced,
    /// A: active, acknowledged.
    ActiveAcknowledged,
    /// O: active, responsibility transferred.
    ActiveTransferred,
    /// U: rectified, unacknowledged.
    RectifiedUnacknowledged,
    /// N: normal.
    Normal,
}

impl AlertState {
    pub fn letter(self) -> char {
        match self {
            AlertState::ActiveUnacknowledged => 'V',
            AlertState::ActiveSilenced => 'S',
            AlertState::ActiveAcknowledged => 'A',
            AlertState::ActiveTransferred => 'O',
            AlertState::RectifiedUnacknowledged => 'U',
            AlertState::Normal => 'N',
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum AlertError {
    #[error("no alert '{0}'")]
    Unknown(AlertKey),
    #[error("alert '{0}' is a caution: cautions are not acknowledged or silenced")]
    Caution(AlertKey),
    #[error("alert '{0}' is an emergency alarm: it cannot be silenced")]
    Emergency(AlertKey),
    #[error("alert '{0}' is category A: it is acknowledged only at the equipment that raised it")]
    CategoryA(AlertKey),
    #[error("alert '{0}' is category A: responsibility cannot be transferred")]
    NotTransferable(AlertKey),
    #[error("alert '{key}' is {state:?}: {what} does not apply")]
    NotNow { key: AlertKey, state: AlertState, what: &'static str },
}

/// One alert and its history.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alert {
    pub key: AlertKey,
    pub priority: Priority,
    pub category: Category,
    pub text: String,
    pub state: AlertState,
    pub raised: UtcTime,
    /// When the current unacknowledged period or silence began.
    pub since: UtcTime,
    pub repeats: u32,
    pub escalated: bool,
    pub history: Vec<(UtcTime, AlertState)>,
    /// Since when the condition has been reported clear (the alert stays as it is for
    /// [`AlertTiming::clear_hold_s`]).
    #[serde(skip)]
    pub clear_since: Option<UtcTime>,
}

impl Alert {
    /// Sounds now (an unacknowledged alarm or warning).
    pub fn audible(&self) -> bool {
        self.state == AlertState::ActiveUnacknowledged && self.priority != Priority::Caution
    }
}

/// Timing of the state machine.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlertTiming {
    pub silence_s: f64,
    pub warning_repeat_s: f64,
    /// Escalate a warning to an alarm after this many unacknowledged repetitions (0: never).
    pub escalate_after_repeats: u32,
    /// A condition must stay clear this long before its alert is rectified or closed, so one
    /// that clears and returns within it stays one alert (hysteresis against chatter).
    pub clear_hold_s: f64,
    /// The least time between two changes of an alert's state that the condition drives.
    pub min_state_s: f64,
}

impl Default for AlertTiming {
    fn default() -> Self {
        Self {
            silence_s: 30.0,
            warning_repeat_s: 60.0,
            escalate_after_repeats: 2,
            clear_hold_s: 3.0,
            min_state_s: 1.0,
        }
    }
}

/// One change of an alert, for the voyage record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlertEvent {
    /// Increases by one per event over the manager's life.
    pub seq: u64,
    pub time: UtcTime,
    pub key: AlertKey,
    pub priority: Priority,
    pub state: AlertState,
    /// `raised`, `silenced`, `acknowledged`, `rectified`, `normal`, `transferred`,
    /// `silence ended`, `repeated`, `escalated`, `reactivated`.
    pub what: &'static str,
    pub text: String,
}

/// Events kept for a recorder to collect; older ones are dropped (the recorder collects every
/// second, so this only bounds memory when nothing records).
pub const ALERT_LOG_LEN: usize = 10_000;

#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct AlertManager {
    pub timing: AlertTiming,
    alerts: BTreeMap<AlertKey, Alert>,
    /// Alerts that went back to normal, for the voyage report (the latest [`ALERT_LOG_LEN`]).
    pub closed: Vec<Alert>,
    log: std::collections::VecDeque<AlertEvent>,
    next_seq: u64,
}

fn log_event(log: &mut std::collections::VecDeque<AlertEvent>, seq: &mut u64, a: &Alert, what: &'static str, now: UtcTime) {
    if log.len() >= ALERT_LOG_LEN {
        log.pop_front();
    }
    log.push_back(AlertEvent {
        seq: *seq,
        time: now,
        key: a.key,
        priority: a.priority,
        state: a.state,
        what,
        text: a.text.clone(),
    });
    *seq += 1;
}

impl AlertManager {
    fn set(a: &mut Alert, s: AlertState, now: UtcTime, log: &mut std::collections::VecDeque<AlertEvent>, seq: &mut u64, what: &'static str) {
        if a.state != s {
            a.state = s;
            a.since = now;
            a.history.push((now, s));
            log_event(log, seq, a, what, now);
        }
    }

    fn close(&mut self, key: AlertKey, now: UtcTime) {
        if let Some(mut a) = self.alerts.remove(&key) {
            Self::set(&mut a, AlertState::Normal, now, &mut self.log, &mut self.next_seq, "normal");
            if self.closed.len() >= ALERT_LOG_LEN {
                self.closed.remove(0);
            }
            self.closed.push(a);
        }
    }

    /// Events with `seq >= from`, oldest first.
    pub fn events_since(&self, from: u64) -> impl Iterator<Item = &AlertEvent> {
        // the log holds consecutive sequence numbers, so the first wanted is found by arithmetic
        let first = self.log.front().map_or(0, |e| e.seq);
        self.log.range(from.saturating_sub(first).min(self.log.len() as u64) as usize..)
    }

    /// The sequence number the next event will get.
    pub fn next_seq(&self) -> u64 {
        self.next_seq
    }

    /// Reports whether the condition behind `key` holds now.
    pub fn condition(&mut self, key: AlertKey, priority: Priority, category: Category, text: &str, active: bool, now: UtcTime) {
        match (self.alerts.get_mut(&key), active) {
            (None, true) => {
                let state = AlertState::ActiveUnacknowledged;
                let a = Alert {
                    key,
                    priority,
                    category,
                    text: text.into(),
                    state,
                    raised: now,
                    since: now,
                    repeats: 0,
                    escalated: false,
                    history: vec![(now, state)],
                    clear_since: None,
                };
                log_event(&mut self.log, &mut self.next_seq, &a, "raised", now);
                self.alerts.insert(key, a);
            }
            (None, false) => {}
            (Some(a), true) => {
                a.text = text.into();
                a.clear_since = None;
                // a rectified alert that returns sounds again, but not in the same second it went quiet
                if a.state == AlertState::RectifiedUnacknowledged && now.seconds_since(a.since) >= self.timing.min_state_s {
                    Self::set(a, AlertState::ActiveUnacknowledged, now, &mut self.log, &mut self.next_seq, "reactivated");
                }
            }
            (Some(a), false) => {
                let clear_since = *a.clear_since.get_or_insert(now);
                let settled = now.seconds_since(clear_since) >= self.timing.clear_hold_s && now.seconds_since(a.since) >= self.timing.min_state_s;
                match a.state {
                    _ if !settled => {}
                    AlertState::ActiveUnacknowledged | AlertState::ActiveSilenced if a.priority != Priority::Caution => {
                        Self::set(a, AlertState::RectifiedUnacknowledged, now, &mut self.log, &mut self.next_seq, "rectified")
                    }
                    AlertState::RectifiedUnacknowledged => {}
                    _ => self.close(key, now),
                }
            }
        }
    }

    pub fn acknowledge(&mut self, key: AlertKey, at_source: bool, now: UtcTime) -> Result<(), AlertError> {
        let a = self.alerts.get_mut(&key).ok_or(AlertError::Unknown(key))?;
        if a.priority == Priority::Caution {
            return Err(AlertError::Caution(key));
        }
        if a.category == Category::A && !at_source {
            return Err(AlertError::CategoryA(key));
        }
        match a.state {
            AlertState::ActiveUnacknowledged | AlertState::ActiveSilenced => {
                Self::set(a, AlertState::ActiveAcknowledged, now, &mut self.log, &mut self.next_seq, "acknowledged");
                Ok(())
            }
            AlertState::RectifiedUnacknowledged => {
                self.close(key, now);
                Ok(())
            }
            state => Err(AlertError::NotNow {
                key,
                state,
                what: "acknowledge",
            }),
        }
    }

    pub fn silence(&mut self, key: AlertKey, now: UtcTime) -> Result<(), AlertError> {
        let a = self.alerts.get_mut(&key).ok_or(AlertError::Unknown(key))?;
        match (a.priority, a.state) {
            (Priority::Caution, _) => Err(AlertError::Caution(key)),
            (Priority::EmergencyAlarm, _) => Err(AlertError::Emergency(key)),
            (_, AlertState::ActiveUnacknowledged) => {
                Self::set(a, AlertState::ActiveSilenced, now, &mut self.log, &mut self.next_seq, "silenced");
                Ok(())
            }
            (_, state) => Err(AlertError::NotNow { key, state, what: "silence" }),
        }
    }

    /// Transfers responsibility (category B, to an alert panel that is alive).
    pub fn transfer(&mut self, key: AlertKey, now: UtcTime) -> Result<(), AlertError> {
        let a = self.alerts.get_mut(&key).ok_or(AlertError::Unknown(key))?;
        if a.category == Category::A {
            return Err(AlertError::NotTransferable(key));
        }
        match a.state {
            AlertState::ActiveUnacknowledged | AlertState::ActiveSilenced => {
                Self::set(a, AlertState::ActiveTransferred, now, &mut self.log, &mut self.next_seq, "transferred");
                Ok(())
            }
            state => Err(AlertError::NotNow { key, state, what: "transfer" }),
        }
    }

    /// Runs the timers: a silence ends after 30 s; an unacknowledged warning is repeated each
    /// repeat period and escalated to an alarm after the set number of repetitions.
    pub fn tick(&mut self, now: UtcTime) {
        let t = self.timing.clone();
        for a in self.alerts.values_mut() {
            let age = now.seconds_since(a.since);
            match a.state {
                AlertState::ActiveSilenced if age >= t.silence_s => {
                    Self::set(a, AlertState::ActiveUnacknowledged, now, &mut self.log, &mut self.next_seq, "silence ended")
                }
                AlertState::ActiveUnacknowledged if a.priority == Priority::Warning && age >= t.warning_repeat_s => {
                    a.repeats += 1;
                    a.since = now;
                    let what = if t.escalate_after_repeats > 0 && a.repeats >= t.escalate_after_repeats {
                        a.priority = Priority::Alarm;
                        a.escalated = true;
                        "escalated"
                    } else {
                        "repeated"
                    };
                    a.history.push((now, AlertState::ActiveUnacknowledged));
                    log_event(&mut self.log, &mut self.next_seq, a, what, now);
                }
                _ => {}
            }
        }
    }

    /// Current alerts, most important first (priority, then unacknowledged, then oldest).
    pub fn active(&self) -> Vec<&Alert> {
        let mut v: Vec<&Alert> = self.alerts.values().collect();
        v.sort_by(|a, b| {
            (a.priority, a.state != AlertState::ActiveUnacknowledged, a.raised).cmp(&(b.priority, b.state != AlertState::ActiveUnacknowledged, b.raised))
        });
        v
    }

    pub fn get(&self, key: AlertKey) -> Option<&Alert> {
        self.alerts.get(&key)
    }

    pub fn audible(&self) -> bool {
        self.alerts.values().any(Alert::audible)
    }
}

#[cfg(test)]
mod tests;
