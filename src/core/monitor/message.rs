//! Step D's messages, in English and Korean (the paper's own words where it gives them).

use super::Language;
use serde::Serialize;

/// A Step D message.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Message {
    /// Step A: outside the ETA window; the schedule offset where known (positive: late).
    CheckEta { late_s: Option<f64> },
    /// Step A: outside the safe width.
    CheckRouteOrGps,
    /// Step B: outside the area earlier voyages kept to.
    CheckHistory,
    /// Step C: predicted to leave the safe width.
    PredictedToLeave { in_s: f64 },
    /// Anti-grounding: the predicted track meets a hazard of the chart.
    Grounding {
        in_s: f64,
        kind: crate::core::enc::route_check::HazardKind,
    },
    /// All steps passed.
    Safe,
}

impl Message {
    pub fn text(&self, lang: Language) -> String {
        let late = |s: f64| {
            if s >= 0.0 {
                (format!("{:.1} min late", s / 60.0), format!("{:.1}분 늦음", s / 60.0))
            } else {
                (format!("{:.1} min early", -s / 60.0), format!("{:.1}분 빠름", -s / 60.0))
            }
        };
        match (self, lang) {
            (Message::CheckEta { late_s: Some(s) }, Language::English) => format!("Check safe navigation (ETA): {}", late(*s).0),
            (Message::CheckEta { late_s: None }, Language::English) => "Check safe navigation (ETA)".into(),
            (Message::CheckEta { late_s: Some(s) }, Language::Korean) => format!("안전운항 확인 필요 (ETA): {}", late(*s).1),
            (Message::CheckEta { late_s: None }, Language::Korean) => "안전운항 확인 필요 (ETA)".into(),
            (Message::CheckRouteOrGps, Language::English) => "Check route or GPS position: outside the safe width".into(),
            (Message::CheckRouteOrGps, Language::Korean) => "경로 또는 GPS 위치 확인이 필요합니다. (안전폭 이탈)".into(),
            (Message::CheckHistory, Language::English) => "Check route or position: outside the area earlier voyages kept to".into(),
            (Message::CheckHistory, Language::Korean) => "경로 또는 위치 확인이 필요합니다. (과거 항적 안전구역 이탈)".into(),
            (Message::PredictedToLeave { in_s }, Language::English) => {
                format!("Check route or position: predicted to leave the safe width in {:.1} min", in_s / 60.0)
            }
            (Message::PredictedToLeave { in_s }, Language::Korean) => {
                format!("경로 또는 위치 확인이 필요합니다. ({:.1}분 후 안전폭 이탈 예상)", in_s / 60.0)
            }
            (Message::Grounding { in_s, kind }, lang) => grounding_text(*in_s, *kind, lang),
            (Message::Safe, Language::English) => "Safe navigation".into(),
            (Message::Safe, Language::Korean) => "안전 운항".into(),
        }
    }
}

fn grounding_text(in_s: f64, kind: crate::core::enc::route_check::HazardKind, lang: Language) -> String {
    use crate::core::enc::route_check::HazardKind::*;
    let min = in_s / 60.0;
    match (kind, lang) {
        (Shallow, Language::English) => format!("Anti-grounding: water shallower than the safety contour ahead in {min:.1} min"),
        (Land, Language::English) => format!("Anti-grounding: land ahead in {min:.1} min"),
        (Danger, Language::English) => format!("Anti-grounding: an isolated danger ahead in {min:.1} min"),
        (Shallow, Language::Korean) => format!("좌초 위험: {min:.1}분 후 안전등심선보다 얕은 수역"),
        (Land, Language::Korean) => format!("좌초 위험: {min:.1}분 후 육지"),
        (Danger, Language::Korean) => format!("좌초 위험: {min:.1}분 후 고립 장애물"),
    }
}
