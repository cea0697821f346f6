//! The AIS part of a voyage report: what was heard, each ship's nearest approach, and when a
//! ship was dangerous. Fed the picture's AIS contacts once a second; no I/O.

use super::{AisClass, AisContact, AisStats};
use crate::core::geo::NM_M;
use crate::core::sensors::UtcTime;
use std::collections::BTreeMap;
use std::fmt::Write;

/// The nearest ships listed in the report.
const LISTED: usize = 10;

#[derive(Debug, Clone, PartialEq)]
struct Nearest {
    name: Option<String>,
    class: AisClass,
    range_m: f64,
    at: UtcTime,
    sog_kn: Option<f64>,
    /// Seconds judged dangerous (CPA and TCPA inside the limits, closing).
    dangerous_s: u32,
}

/// Each AIS ship's nearest approach over a voyage.
#[derive(Debug, Clone, Default)]
pub struct Approaches {
    ships: BTreeMap<u32, Nearest>,
}

impl Approaches {
    /// The contacts at `now` (the picture's, one second after the last).
    pub fn observe(&mut self, now: UtcTime, contacts: &[AisContact]) {
        for c in contacts.iter().filter(|c| !c.lost) {
            let Some(range_m) = c.range_m else { continue };
            let n = self.ships.entry(c.target.mmsi).or_insert(Nearest {
                name: None,
                class: c.target.class,
                range_m,
                at: now,
                sog_kn: c.target.sog_kn,
                dangerous_s: 0,
            });
            n.name = c.target.name.clone().or(n.name.take());
            n.dangerous_s += c.dangerous as u32;
            if range_m < n.range_m {
                (n.range_m, n.at, n.sog_kn) = (range_m, now, c.target.sog_kn);
            }
        }
    }

    /// The report's AIS section, Markdown: `heard` targets in all (placed or not) and the
    /// decoder's counts.
    pub fn markdown(&self, heard: usize, stats: &AisStats) -> String {
        let mut md = String::from("## AIS\n\n");
        if heard == 0 && stats.sentences == 0 {
            md.push_str("No AIS was heard.\n\n");
            return md;
        }
        let _ = writeln!(
            md,
            "{heard} ships heard ({} placed against own ship), {} sentences, {} messages, {} not decoded.\n",
            self.ships.len(),
            stats.sentences,
            stats.messages,
            stats.errors
        );
        let dangerous: Vec<String> = self
            .ships
            .iter()
            .filter(|(_, n)| n.dangerous_s > 0)
            .map(|(mmsi, n)| format!("{} ({} s)", label(*mmsi, n), n.dangerous_s))
            .collect();
        let _ = writeln!(
            md,
            "Dangerous (CPA and TCPA inside the limits, closing): {}.\n",
            if dangerous.is_empty() { "none".into() } else { dangerous.join(", ") }
        );
        let mut nearest: Vec<(&u32, &Nearest)> = self.ships.iter().collect();
        nearest.sort_by(|a, b| a.1.range_m.total_cmp(&b.1.range_m));
        if nearest.is_empty() {
            return md;
        }
        let _ = writeln!(md, "| ship | class | nearest NM | at | SOG kn then |\n|---|---|---|---|---|");
        for (mmsi, n) in nearest.into_iter().take(LISTED) {
            let sog = n.sog_kn.map_or("—".to_string(), |v| format!("{v:.1}"));
            let _ = writeln!(md, "| {} | {:?} | {:.2} | {} | {sog} |", label(*mmsi, n), n.class, n.range_m / NM_M, n.at.iso());
        }
        md.push('\n');
        md
    }
}

fn label(mmsi: u32, n: &Nearest) -> String {
    n.name.as_deref().map_or_else(|| mmsi.to_string(), |name| format!("{name} ({mmsi})"))
}
