//! The bridge alert management state machine, transition by transition.

use super::AlertState::*;
use super::*;

const X: AlertKey = AlertKey::Cpa { track: 1 };
const A: AlertKey = AlertKey::Cpa { track: 2 };
const W: AlertKey = AlertKey::LostTarget { track: 3 };
const C: AlertKey = AlertKey::Route(RouteAlert::Eta);

#[test]
fn keys_read_back_as_they_are_written() {
    for k in [
        X,
        W,
        C,
        AlertKey::Gnss(GnssAlert::OnLand),
        AlertKey::Route(RouteAlert::SafeWidth),
        AlertKey::Sensor(SensorAlert::Heading),
        AlertKey::Sensor(SensorAlert::Log),
    ] {
        assert_eq!(k.to_string().parse::<AlertKey>(), Ok(k));
    }
    assert_eq!(AlertKey::Gnss(GnssAlert::OnLand).to_string(), "gnss:on_land");
    assert_eq!(AlertKey::Sensor(SensorAlert::Heading).to_string(), "sensor:heading");
    assert_eq!(serde_json::to_string(&X).unwrap(), "\"cpa:1\"");
    for bad in ["cpa", "cpa:x", "gnss:fog", "radar:1", ""] {
        assert!(bad.parse::<AlertKey>().unwrap_err().contains(bad), "{bad}");
    }
}

fn t(s: f64) -> UtcTime {
    UtcTime::from_seconds(1.78e9 + s)
}

fn raised(p: Priority, c: Category) -> AlertManager {
    let mut m = AlertManager::default();
    m.condition(X, p, c, "test", true, t(0.0));
    m
}

/// Reports the condition clear at `at` and again once it has been clear for the hold time.
fn clear(m: &mut AlertManager, p: Priority, c: Category, at: f64) {
    m.condition(X, p, c, "test", false, t(at));
    let before = state(m);
    m.condition(X, p, c, "test", false, t(at + m.timing.clear_hold_s - 0.1));
    assert_eq!(state(m), before, "nothing changes before the condition has been clear for the hold time");
    m.condition(X, p, c, "test", false, t(at + m.timing.clear_hold_s));
}

fn state(m: &AlertManager) -> AlertState {
    m.get(X).map(|a| a.state).unwrap_or(Normal)
}

#[test]
fn normal_to_active_unacknowledged() {
    let m = raised(Priority::Alarm, Category::B);
    assert_eq!(state(&m), ActiveUnacknowledged);
    assert!(m.audible());
}

#[test]
fn silence_then_back_to_unacknowledged_after_30_s() {
    let mut m = raised(Priority::Alarm, Category::B);
    m.silence(X, t(1.0)).unwrap();
    assert_eq!(state(&m), ActiveSilenced);
    assert!(!m.audible());
    m.tick(t(30.9));
    assert_eq!(state(&m), ActiveSilenced);
    m.tick(t(31.0));
    assert_eq!(state(&m), ActiveUnacknowledged);
}

#[test]
fn acknowledge_from_v_and_s_then_clear_to_normal() {
    for silenced in [false, true] {
        let mut m = raised(Priority::Alarm, Category::B);
        if silenced {
            m.silence(X, t(1.0)).unwrap();
        }
        m.acknowledge(X, false, t(2.0)).unwrap();
        assert_eq!(state(&m), ActiveAcknowledged);
        clear(&mut m, Priority::Alarm, Category::B, 3.0);
        assert_eq!(state(&m), Normal);
        assert_eq!(m.closed.last().unwrap().history.last().unwrap().1, Normal);
    }
}

#[test]
fn clear_while_unacknowledged_is_rectified_then_ack_or_recurrence() {
    for silenced in [false, true] {
        let mut m = raised(Priority::Warning, Category::B);
        if silenced {
            m.silence(X, t(1.0)).unwrap();
        }
        clear(&mut m, Priority::Warning, Category::B, 2.0);
        assert_eq!(state(&m), RectifiedUnacknowledged);
        m.acknowledge(X, false, t(3.0)).unwrap();
        assert_eq!(state(&m), Normal);
    }
    let mut m = raised(Priority::Warning, Category::B);
    clear(&mut m, Priority::Warning, Category::B, 2.0);
    m.condition(X, Priority::Warning, Category::B, "test", true, t(5.5));
    assert_eq!(state(&m), RectifiedUnacknowledged, "not again within a second of being rectified");
    m.condition(X, Priority::Warning, Category::B, "test", true, t(6.0));
    assert_eq!(state(&m), ActiveUnacknowledged, "U --condition--> V");
}

#[test]
fn transfer_category_b_only_then_clear() {
    let mut m = raised(Priority::Warning, Category::B);
    m.transfer(X, t(1.0)).unwrap();
    assert_eq!(state(&m), ActiveTransferred);
    clear(&mut m, Priority::Warning, Category::B, 2.0);
    assert_eq!(state(&m), Normal);
    let mut m = raised(Priority::Alarm, Category::A);
    assert_eq!(m.transfer(X, t(1.0)), Err(AlertError::NotTransferable(X)));
    let mut m = raised(Priority::Alarm, Category::B);
    m.silence(X, t(0.5)).unwrap();
    m.transfer(X, t(1.0)).unwrap();
    assert_eq!(state(&m), ActiveTransferred, "S --transfer--> O");
}

#[test]
fn unacknowledged_warning_repeats_then_escalates() {
    let mut m = raised(Priority::Warning, Category::B);
    m.tick(t(59.0));
    assert_eq!(m.get(X).unwrap().repeats, 0);
    m.tick(t(60.0));
    assert_eq!((m.get(X).unwrap().repeats, m.get(X).unwrap().priority), (1, Priority::Warning));
    m.tick(t(120.0));
    let a = m.get(X).unwrap();
    assert_eq!((a.repeats, a.priority, a.escalated), (2, Priority::Alarm, true));
    // an acknowledged warning does not repeat
    let mut m = raised(Priority::Warning, Category::B);
    m.acknowledge(X, false, t(1.0)).unwrap();
    m.tick(t(200.0));
    assert_eq!(m.get(X).unwrap().repeats, 0);
}

#[test]
fn cautions_are_active_or_normal_only() {
    let mut m = raised(Priority::Caution, Category::B);
    assert!(!m.audible(), "no sound");
    assert_eq!(m.acknowledge(X, true, t(1.0)), Err(AlertError::Caution(X)));
    assert_eq!(m.silence(X, t(1.0)), Err(AlertError::Caution(X)));
    clear(&mut m, Priority::Caution, Category::B, 2.0);
    assert_eq!(state(&m), Normal, "straight back to normal, never rectified-unacknowledged");
}

#[test]
fn emergency_alarms_cannot_be_silenced_and_category_a_is_acknowledged_at_source() {
    let mut m = raised(Priority::EmergencyAlarm, Category::B);
    assert_eq!(m.silence(X, t(1.0)), Err(AlertError::Emergency(X)));
    let mut m = raised(Priority::Alarm, Category::A);
    assert_eq!(m.acknowledge(X, false, t(1.0)), Err(AlertError::CategoryA(X)));
    m.acknowledge(X, true, t(1.0)).unwrap();
    assert_eq!(state(&m), ActiveAcknowledged);
    assert!(m.acknowledge(AlertKey::Cpa { track: 99 }, true, t(1.0)).is_err());
}

#[test]
fn most_important_first() {
    let mut m = AlertManager::default();
    m.condition(C, Priority::Caution, Category::B, "c", true, t(0.0));
    m.condition(W, Priority::Warning, Category::B, "w", true, t(1.0));
    m.condition(A, Priority::Alarm, Category::A, "a", true, t(2.0));
    let keys: Vec<AlertKey> = m.active().iter().map(|a| a.key).collect();
    assert_eq!(keys, [A, W, C]);
}

#[test]
fn every_change_is_logged_in_order_for_the_recorder() {
    let mut m = AlertManager::default();
    m.condition(X, Priority::Warning, Category::B, "test", true, t(0.0));
    m.silence(X, t(1.0)).unwrap();
    m.tick(t(31.0));
    m.tick(t(91.0));
    m.acknowledge(X, false, t(92.0)).unwrap();
    clear(&mut m, Priority::Warning, Category::B, 93.0);
    let what: Vec<(&str, char)> = m.events_since(0).map(|e| (e.what, e.state.letter())).collect();
    assert_eq!(
        what,
        vec![
            ("raised", 'V'),
            ("silenced", 'S'),
            ("silence ended", 'V'),
            ("repeated", 'V'),
            ("acknowledged", 'A'),
            ("normal", 'N')
        ]
    );
    let seqs: Vec<u64> = m.events_since(2).map(|e| e.seq).collect();
    assert_eq!(seqs, vec![2, 3, 4, 5]);
    assert_eq!(m.next_seq(), 6);
}

/// A condition that flaps (a relayed fix a second late, a target on the gate's edge) stays one
/// alert: clear and back within the hold time changes nothing, and no alert changes state more
/// than once a second whatever the condition does.
#[test]
fn a_flapping_condition_is_one_alert_that_never_changes_twice_a_second() {
    let mut m = AlertManager::default();
    for i in 0..40 {
        let active = i % 4 != 3; // clear for 0.5 s in every 2 s
        m.condition(X, Priority::Warning, Category::B, "test", active, t(i as f64 * 0.5));
    }
    let what: Vec<&str> = m.events_since(0).map(|e| e.what).collect();
    assert_eq!(what, ["raised"]);
    // clear long enough to be rectified, then flapping at 10 Hz for a minute
    let mut now: f64 = 20.0;
    for _ in 0..600 {
        now += 0.1;
        let active = ((now * 10.0).round() as i64) % 70 < 35;
        m.condition(X, Priority::Warning, Category::B, "test", active, t(now));
    }
    let times: Vec<f64> = m.events_since(0).map(|e| e.time.seconds_since(t(0.0))).collect();
    assert!(times.len() > 3, "it was rectified and reactivated: {times:?}");
    for w in times.windows(2) {
        assert!(w[1] - w[0] >= 1.0 - 1e-9, "two changes within a second: {times:?}");
    }
}
