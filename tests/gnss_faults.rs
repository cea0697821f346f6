//! Faults injected into the real NMEA logs of `tests/data/nmea/` that hold enough fixes (the
//! B&G Zeus, the GoFree and the Gulf of Finland logs; the others have under 20 fixes or none
//! of their own): a jump (the position moved
//! 5.5 km north from one fix on, the spoofed track going on from there) and a loss (no fix from
//! one moment on, the other sentences still arriving). Before the fault no GNSS alarm; the jump
//! is found on its first fix, the loss once 5 s have passed without a fix (MSC.112(73)).
//!
//! A slow drift needs heading and speed through the water for well over the detector's ten
//! minutes of warm-up; no real log here has both for that long (the B&G Zeus and the GoFree logs
//! hold 2½ minutes, the Gulf of Finland log four hours without a heading), so the drift is tried
//! on the drill (`tests/gnss.rs`).

use crate::util::{TimedLine, real_nmea_logs as real_logs, timed_lines};
use lookout::core::engine::Engine;
use lookout::core::nmea::{checksum, parse_line};
use lookout::core::sensors::{SensorEvent, UtcTime};

/// Alarms that say the position is not to be trusted, or gone.
const INTEGRITY_ALARMS: [&str; 5] = ["gnss:jump", "gnss:drift", "gnss:on_land", "gnss:jamming", "gnss:lost"];

/// Feeds `lines` to a new engine; returns the integrity alarms raised, with their times.
fn alarms<'a>(lines: impl Iterator<Item = (UtcTime, &'a str)>) -> Vec<(UtcTime, String)> {
    let mut engine = Engine::default();
    let (mut raised, mut seq) = (Vec::new(), 0);
    for (time, line) in lines {
        engine.handle(&SensorEvent::Nmea { time, line: line.to_string() });
        for e in engine.alert_events_since(seq) {
            seq = e.seq + 1;
            let key = e.key.to_string();
            if e.what == "raised" && INTEGRITY_ALARMS.contains(&key.as_str()) {
                raised.push((e.time, key));
            }
        }
    }
    raised
}

/// `line` with its latitude moved `minutes` of arc north, the checksum made again; `None` if
/// it is not a fix sentence with a latitude.
fn moved_north(line: &str, minutes: f64) -> Option<String> {
    let start = line.find('$')?;
    let end = start + line[start..].find('*')?;
    let body = &line[start + 1..end];
    let mut fields: Vec<String> = body.split(',').map(str::to_string).collect();
    let lat_at = match fields[0].get(2..)? {
        "GGA" | "GNS" => 2,
        "RMC" => 3,
        "GLL" => 1,
        _ => return None,
    };
    let (value, hemisphere) = (fields.get(lat_at)?.clone(), fields.get(lat_at + 1)?.clone());
    let dot = value.find('.').unwrap_or(value.len());
    let degrees: f64 = value.get(..dot.checked_sub(2)?)?.parse().ok()?;
    let mins: f64 = value.get(dot - 2..)?.parse().ok()?;
    let sign = if hemisphere == "S" { -1.0 } else { 1.0 };
    let lat_min = sign * (degrees * 60.0 + mins) + minutes;
    let decimals = value.len().saturating_sub(dot + 1);
    let (d, m) = ((lat_min.abs() / 60.0).floor(), lat_min.abs() % 60.0);
    fields[lat_at] = format!("{:02}{:0w$.p$}", d as u32, m, w = decimals + 3, p = decimals);
    fields[lat_at + 1] = if lat_min < 0.0 { "S" } else { "N" }.into();
    let new_body = fields.join(",");
    Some(format!("{}${new_body}*{:02X}{}", &line[..start], checksum(&new_body), &line[end + 3..]))
}

/// The index of the fix 60 % of the way through, if the log has enough fixes either side.
fn fault_line(lines: &[TimedLine]) -> Option<usize> {
    let fixes: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].is_fix).collect();
    let at = fixes.get(fixes.len() * 3 / 5).copied()?;
    let (before, after) = (lines[at].time.seconds_since(lines[0].time), lines.last()?.time.seconds_since(lines[at].time));
    (fixes.len() >= 20 && before >= 10.0 && after >= 8.0).then_some(at)
}

#[test]
fn a_jump_put_into_a_real_log_is_found_on_its_first_fix() {
    let mut tried = Vec::new();
    for (name, text) in real_logs() {
        let lines = timed_lines(&text);
        let Some(at) = fault_line(&lines) else { continue };
        // 3′ of latitude: 5.5 km, far beyond what the boat can do in a second
        let moved: Vec<String> = lines
            .iter()
            .enumerate()
            .map(|(i, l)| match (i >= at, moved_north(&l.line, 3.0)) {
                (true, Some(m)) => m,
                _ => l.line.clone(),
            })
            .collect();
        assert!(parse_line(&moved[at]).is_ok(), "{name}: the moved fix does not parse: {}", moved[at]);
        let raised = alarms(lines.iter().zip(&moved).map(|(l, m)| (l.time, m.as_str())));
        let fault_time = lines[at].time;
        let early: Vec<_> = raised.iter().filter(|(t, _)| *t < fault_time).collect();
        assert!(early.is_empty(), "{name}: alarms before the fault: {early:?}");
        let jump = raised.iter().find(|(_, k)| k == "gnss:jump");
        assert_eq!(jump.map(|j| j.0), Some(fault_time), "{name}: {raised:?}");
        tried.push(name);
    }
    eprintln!("jump found on its first fix in {tried:?}");
    // the logs with 20 fixes or more and 10 s before the fault and 8 s after it
    assert_eq!(tried, ["bundg_zeus_9.log", "gofree-merrimac.log", "plaka.log.gz"]);
}

#[test]
fn a_loss_of_fixes_in_a_real_log_is_found_after_five_seconds() {
    let mut tried = Vec::new();
    for (name, text) in real_logs() {
        let lines = timed_lines(&text);
        let Some(at) = fault_line(&lines) else { continue };
        // a log whose receiver reports no fix of its own is not a case of a loss put in
        if alarms(lines.iter().map(|l| (l.time, l.line.as_str()))).iter().any(|(_, k)| k == "gnss:lost") {
            continue;
        }
        let last_fix = lines[..at].iter().rev().find(|l| l.is_fix).unwrap().time;
        // from the fault on, no fix: the other sentences still come, at the log's pace
        let raised = alarms(
            lines
                .iter()
                .enumerate()
                .filter(|(i, l)| *i < at || !l.is_fix)
                .map(|(_, l)| (l.time, l.line.as_str())),
        );
        let early: Vec<_> = raised.iter().filter(|(t, _)| *t <= last_fix).collect();
        assert!(early.is_empty(), "{name}: alarms before the fault: {early:?}");
        let lost = raised
            .iter()
            .find(|(_, k)| k == "gnss:lost")
            .unwrap_or_else(|| panic!("{name}: loss not found: {raised:?}"));
        let after_s = lost.0.seconds_since(last_fix);
        // five seconds without a fix, seen at the next sentence: the logs' clock is 1 s
        assert!((5.0..=6.0).contains(&after_s), "{name}: loss found {after_s} s after the last fix");
        tried.push((name, after_s));
    }
    eprintln!("loss found (s after the last fix): {tried:?}");
    assert_eq!(tried.len(), 3, "{tried:?}");
}

#[test]
fn moving_a_fix_north_keeps_the_sentence_and_its_checksum_right() {
    let gga = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
    let moved = moved_north(gga, 3.0).unwrap();
    assert_eq!(moved, "$GPGGA,123519,4810.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*41");
    assert!(parse_line(&moved).is_ok());
    // across a degree, and a southern latitude moved north towards the equator
    let gll = "$GPGLL,6059.500,N,02332.346,E,095559,A,D*4C";
    assert!(moved_north(gll, 3.0).unwrap().starts_with("$GPGLL,6102.500,N,"));
    let rmc = "$GPRMC,123519,A,0001.000,S,01131.000,E,022.4,084.4,230394,003.1,W*6A";
    assert!(moved_north(rmc, 3.0).unwrap().starts_with("$GPRMC,123519,A,0002.000,N,"));
    assert_eq!(moved_north("$IIHDT,,T*0C", 3.0), None);
}
