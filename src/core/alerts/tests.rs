//! The bridge alert management state machine, transition by transition.

use super::AlertState::*;
use super::*;

const X: AlertKey = AlertKey::Cpa { track: 1 };
const A: AlertKey = AlertKey::Cpa { track: 2 };
const W: AlertKey = AlertKey::LostTarget { track: 3 };
const C: AlertKey = AlertKey::Route(RouteAlert::Eta);

#[test]
fn keys_read_back_as_they_are_written() {
    for k in [X, W, C, AlertKey::Gnss(GnssAlert::OnLand), AlertKey::Route(RouteAlert::SafeWidth)] {
        assert_eq!(k.to_string().parse::<AlertKey>(), Ok(k));
    }
    assert_eq!(AlertKey::Gnss(GnssAlert::OnLand).to_string(), "gnss:on_land");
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
        m.condition(X, Priority::Alarm, Category::B, "test", false, t(3.0));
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
        m.condition(X, Priority::Warning, Category::B, "test", false, t(2.0));
        assert_eq!(state(&m), RectifiedUnacknowledged);
        m.acknowledge(X, false, t(3.0)).unwrap();
        assert_eq!(state(&m), Normal);
    }
    let mut m = raised(Priority::Warning, Category::B);
    m.condition(X, Priority::Warning, Category::B, "test", false, t(2.0));
    m.condition(X, Priority::Warning, Category::B, "test", true, t(3.0));
    assert_eq!(state(&m), ActiveUnacknowledged, "U --condition--> V");
}

#[test]
fn transfer_category_b_only_then_clear() {
    let mut m = raised(Priority::Warning, Category::B);
    m.transfer(X, t(1.0)).unwrap();
    assert_eq!(state(&m), ActiveTransferred);
    m.condition(X, Priority::Warning, Category::B, "test", false, t(2.0));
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
    m.condition(X, Priority::Caution, Category::B, "test", false, t(2.0));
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
    m.condition(X, Priority::Warning, Category::B, "", false, t(93.0));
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
