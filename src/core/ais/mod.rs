//! AIS: !AIVDM/!AIVDO sentences into a table of AIS targets.
//!
//! Decoding of the six-bit payload is the `ais` crate (squidpickles/ais: message types 1–27).
//! Lookout adds what a display needs around it: fragments are gathered per sequential message id
//! and channel (so two interleaved multi-sentence messages do not spoil each other, which the
//! crate's single-message parser would), position reports and static data are merged per MMSI,
//! and a target that has not reported for [`LOST_AFTER_S`] is marked lost and later dropped.
//! Own ship's VDO reports are kept apart. No I/O.
//!
//! The decoder holds only plain data (pending fragment lines, targets), so it can be cloned
//! with the engine for replay keyframes.

mod approaches;
mod contacts;

pub use approaches::Approaches;

pub use contacts::{AIS_ASSOCIATION_COURSE_DEG, AIS_ASSOCIATION_M, AIS_ASSOCIATION_RANGE_FRACTION, AIS_ASSOCIATION_SPEED_KN, AisContact, contacts};

use crate::core::geo::LatLon;
use crate::core::sensors::UtcTime;
use std::collections::BTreeMap;

/// A target not heard from for this long is shown as lost (IEC 62288: class A reports every 2–10 s
/// under way, class B every 30 s, at anchor every 3 min).
pub const LOST_AFTER_S: f64 = 360.0;
/// A lost target is forgotten after this long.
pub const FORGET_AFTER_S: f64 = 1200.0;
/// Fragments of a message older than this are dropped.
const FRAGMENT_TIMEOUT_S: f64 = 10.0;
/// Targets kept at most (a busy port has a few hundred; this bounds memory on a flood).
pub const MAX_TARGETS: usize = 4096;
/// Multi-sentence messages being gathered at most (the sequential id has ten values per channel).
const MAX_PENDING: usize = 64;

/// What kind of station sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum AisClass {
    A,
    B,
    AidToNavigation,
    BaseStation,
    SearchAndRescue,
}

/// One AIS target as last reported.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AisTarget {
    pub mmsi: u32,
    pub class: AisClass,
    pub name: Option<String>,
    pub position: Option<LatLon>,
    pub cog_deg: Option<f64>,
    pub sog_kn: Option<f64>,
    pub heading_deg: Option<f64>,
    pub length_m: Option<f64>,
    pub beam_m: Option<f64>,
    /// When its last position report arrived.
    pub last_position: Option<UtcTime>,
    pub last_heard: UtcTime,
}

impl AisTarget {
    /// A station heard at `time` that has said nothing yet of itself.
    pub fn heard(mmsi: u32, class: AisClass, time: UtcTime) -> AisTarget {
        AisTarget {
            mmsi,
            class,
            name: None,
            position: None,
            cog_deg: None,
            sog_kn: None,
            heading_deg: None,
            length_m: None,
            beam_m: None,
            last_position: None,
            last_heard: time,
        }
    }

    /// Keeps a reported name (AIS pads names with spaces; an empty one says nothing).
    fn set_name(&mut self, name: &str) {
        let name = name.trim();
        if !name.is_empty() {
            self.name = Some(name.to_string());
        }
    }

    /// Keeps the reported size from the antenna's distances to bow, stern, port and starboard,
    /// metres (0 on both sides: not available).
    fn set_dimensions(&mut self, to_bow_m: u16, to_stern_m: u16, to_port_m: u16, to_starboard_m: u16) {
        let l = (to_bow_m + to_stern_m) as f64;
        let b = (to_port_m + to_starboard_m) as f64;
        self.length_m = (l > 0.0).then_some(l);
        self.beam_m = (b > 0.0).then_some(b);
    }
}

/// Counters for the developer's view.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct AisStats {
    pub sentences: u64,
    pub messages: u64,
    pub errors: u64,
    pub last_error: Option<String>,
}

/// The AIS decoder and target table.
#[derive(Debug, Clone, Default)]
pub struct AisDecoder {
    /// (sequential id, channel) → (first fragment time, fragment lines so far)
    pending: BTreeMap<(String, String), (UtcTime, Vec<String>)>,
    targets: BTreeMap<u32, AisTarget>,
    own: Option<AisTarget>,
    pub stats: AisStats,
}

fn degrees(v: Option<f32>, limit: f32) -> Option<f64> {
    v.filter(|x| x.is_finite() && x.abs() <= limit).map(|x| x as f64)
}

impl AisDecoder {
    pub fn new() -> Self {
        Self::default()
    }

    /// The targets, by MMSI.
    pub fn targets(&self) -> impl Iterator<Item = &AisTarget> {
        self.targets.values()
    }

    /// Own ship as its AIS transponder reports it (VDO).
    pub fn own(&self) -> Option<&AisTarget> {
        self.own.as_ref()
    }

    /// Takes one VDM/VDO sentence received at `time`; returns the MMSI it updated, if any.
    pub fn sentence(&mut self, time: UtcTime, line: &str) -> Option<u32> {
        self.stats.sentences += 1;
        let body = line.split('*').next().unwrap_or("");
        let f: Vec<&str> = body.split(',').collect();
        let own = f.first().is_some_and(|a| a.ends_with("VDO"));
        let (count, number) = match (f.get(1).and_then(|v| v.parse::<u8>().ok()), f.get(2).and_then(|v| v.parse::<u8>().ok())) {
            (Some(c), Some(n)) if c >= 1 && n >= 1 && n <= c => (c, n),
            _ => {
                self.error(format!("'{line}': fragment count and number are not 1 … 9"));
                return None;
            }
        };
        // Navico GoFree adds a field after the fill bits ("…,payload,0,0*cs"): the sentence is
        // checked as received, then given to the decoder in the standard seven fields.
        let normalised;
        let line = if f.len() > 7 {
            let (Some(star), true) = (line.rfind('*'), line.starts_with('!')) else {
                self.error(format!("'{line}': no checksum"));
                return None;
            };
            let sum = u8::from_str_radix(line[star + 1..].trim(), 16).ok();
            if sum != Some(crate::core::nmea::checksum(&line[1..star])) {
                self.error(format!("'{line}': bad checksum"));
                return None;
            }
            let body = f[..7].join(",");
            let body = body.trim_start_matches('!');
            normalised = format!("!{body}*{:02X}", crate::core::nmea::checksum(body));
            normalised.as_str()
        } else {
            line
        };
        let lines: Vec<String> = if count == 1 {
            vec![line.to_string()]
        } else {
            let key = (f.get(3).unwrap_or(&"").to_string(), f.get(4).unwrap_or(&"").to_string());
            self.pending.retain(|_, (t, _)| time.seconds_since(*t) <= FRAGMENT_TIMEOUT_S);
            if number == 1 {
                if self.pending.len() >= MAX_PENDING {
                    if let Some(oldest) = self.pending.iter().min_by_key(|(_, (t, _))| *t).map(|(k, _)| k.clone()) {
                        self.pending.remove(&oldest);
                    }
                }
                self.pending.insert(key.clone(), (time, vec![line.to_string()]));
            } else if let Some((_, got)) = self.pending.get_mut(&key) {
                if got.len() + 1 == number as usize {
                    got.push(line.to_string());
                } else {
                    self.pending.remove(&key);
                    self.error(format!("'{line}': fragment {number} of {count} out of sequence"));
                    return None;
                }
            } else {
                self.error(format!("'{line}': fragment {number} of {count} without its first"));
                return None;
            }
            if number < count {
                return None;
            }
            self.pending.remove(&key).map(|(_, l)| l).unwrap_or_default()
        };
        // The crate checks checksums and joins fragments in order.
        let mut parser = ais::AisParser::new();
        let mut message = None;
        for l in &lines {
            match parser.parse(l.as_bytes(), true) {
                Ok(ais::AisFragments::Complete(s)) => message = s.message,
                Ok(ais::AisFragments::Incomplete(_)) => {}
                Err(e) => {
                    self.error(format!("'{l}': {e:?}"));
                    return None;
                }
            }
        }
        let message = message?;
        self.stats.messages += 1;
        self.apply(time, message, own)
    }

    fn error(&mut self, why: String) {
        self.stats.errors += 1;
        self.stats.last_error = Some(why);
    }

    fn entry(&mut self, mmsi: u32, class: AisClass, time: UtcTime, own: bool) -> &mut AisTarget {
        let blank = AisTarget::heard(mmsi, class, time);
        if own {
            let t = self.own.get_or_insert(blank);
            t.last_heard = time;
            return t;
        }
        if !self.targets.contains_key(&mmsi) && self.targets.len() >= MAX_TARGETS {
            // drop the longest silent
            if let Some(oldest) = self.targets.values().min_by_key(|t| t.last_heard).map(|t| t.mmsi) {
                self.targets.remove(&oldest);
            }
        }
        let t = self.targets.entry(mmsi).or_insert(blank);
        t.last_heard = time;
        t
    }

    #[allow(clippy::too_many_arguments)]
    fn position(
        &mut self,
        time: UtcTime,
        own: bool,
        mmsi: u32,
        class: AisClass,
        lat: Option<f32>,
        lon: Option<f32>,
        cog: Option<f32>,
        sog: Option<f32>,
        hdg: Option<u16>,
    ) -> Option<u32> {
        let t = self.entry(mmsi, class, time, own);
        t.class = class;
        if let (Some(lat), Some(lon)) = (degrees(lat, 90.0), degrees(lon, 180.0)) {
            t.position = Some(LatLon::new(lat, lon));
            t.last_position = Some(time);
        }
        // both are sent in tenths; the crate's f32 would show 12.300000190734863
        let tenths = |x: f64| (x * 10.0).round() / 10.0;
        t.cog_deg = degrees(cog, 359.99).map(tenths);
        t.sog_kn = sog.filter(|s| s.is_finite() && *s < 102.2).map(|s| tenths(s as f64));
        t.heading_deg = hdg.filter(|h| *h < 360).map(|h| h as f64);
        Some(mmsi)
    }

    fn apply(&mut self, time: UtcTime, m: ais::messages::AisMessage, own: bool) -> Option<u32> {
        use ais::messages::AisMessage as M;
        match m {
            M::StaticAndVoyageRelatedData(r) => {
                let t = self.entry(r.mmsi, AisClass::A, time, own);
                t.set_name(&r.vessel_name);
                t.set_dimensions(r.dimension_to_bow, r.dimension_to_stern, r.dimension_to_port, r.dimension_to_starboard);
                Some(r.mmsi)
            }
            M::StaticDataReport(r) => {
                use ais::messages::static_data_report::MessagePart as P;
                let t = self.entry(r.mmsi, AisClass::B, time, own);
                match r.message_part {
                    P::PartA { vessel_name } => t.set_name(&vessel_name),
                    P::PartB {
                        dimension_to_bow,
                        dimension_to_stern,
                        dimension_to_port,
                        dimension_to_starboard,
                        ..
                    } => t.set_dimensions(dimension_to_bow, dimension_to_stern, dimension_to_port, dimension_to_starboard),
                    _ => {}
                }
                Some(r.mmsi)
            }
            other => self.apply_position(time, other, own),
        }
    }

    /// The messages that place a station: ships of class A and B, base stations, aids to
    /// navigation and SAR aircraft. Any other message is not used (`None`).
    fn apply_position(&mut self, time: UtcTime, m: ais::messages::AisMessage, own: bool) -> Option<u32> {
        use ais::messages::AisMessage as M;
        match m {
            M::PositionReport(r) => self.position(
                time,
                own,
                r.mmsi,
                AisClass::A,
                r.latitude,
                r.longitude,
                r.course_over_ground,
                r.speed_over_ground,
                r.true_heading,
            ),
            M::StandardClassBPositionReport(r) => self.position(
                time,
                own,
                r.mmsi,
                AisClass::B,
                r.latitude,
                r.longitude,
                r.course_over_ground,
                r.speed_over_ground,
                r.true_heading,
            ),
            M::ExtendedClassBPositionReport(r) => {
                let id = self.position(
                    time,
                    own,
                    r.mmsi,
                    AisClass::B,
                    r.latitude,
                    r.longitude,
                    r.course_over_ground,
                    r.speed_over_ground,
                    r.true_heading,
                );
                self.entry(r.mmsi, AisClass::B, time, own).set_name(&r.name);
                id
            }
            M::BaseStationReport(r) => self.position(time, own, r.mmsi, AisClass::BaseStation, r.latitude, r.longitude, None, None, None),
            M::AidToNavigationReport(r) => {
                let id = self.position(time, own, r.mmsi, AisClass::AidToNavigation, r.latitude, r.longitude, None, None, None);
                self.entry(r.mmsi, AisClass::AidToNavigation, time, own).set_name(&r.name);
                id
            }
            M::StandardAircraftPositionReport(r) => self.position(
                time,
                own,
                r.mmsi,
                AisClass::SearchAndRescue,
                r.latitude,
                r.longitude,
                r.course_over_ground,
                r.speed_over_ground,
                None,
            ),
            _ => None,
        }
    }

    /// Forgets targets silent for longer than [`FORGET_AFTER_S`].
    pub fn prune(&mut self, now: UtcTime) {
        self.targets.retain(|_, t| now.seconds_since(t.last_heard) <= FORGET_AFTER_S);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_a_position_and_static_data_merge_per_mmsi() {
        let mut d = AisDecoder::new();
        let t = UtcTime::from_seconds(1000.0);
        // type 1 (gpsd test vector) and a type 5 in two fragments (pyais sample)
        assert_eq!(d.sentence(t, "!AIVDM,1,1,,A,15RTgt0PAso;90TKcjM8h6g208CQ,0*4A"), Some(371798000));
        let a = d.targets().next().unwrap();
        assert_eq!(a.class, AisClass::A);
        let p = a.position.unwrap();
        assert!((p.lat_deg - 48.38163).abs() < 1e-4 && (p.lon_deg + 123.39538).abs() < 1e-4, "{p:?}");
        assert_eq!(a.sog_kn, Some(12.3));
        assert_eq!(a.heading_deg, Some(215.0));
        assert_eq!(
            d.sentence(t, "!AIVDM,2,1,1,A,55?MbV02;H;s<HtKR20EHE:0@T4@Dn2222222216L961O5Gf0NSQEp6ClRp8,0*1C"),
            None
        );
        let id = d.sentence(t, "!AIVDM,2,2,1,A,88888888880,2*25").unwrap();
        let s = d.targets().find(|x| x.mmsi == id).unwrap();
        assert_eq!(s.name.as_deref(), Some("EVER DIADEM"));
        assert_eq!(s.length_m, Some(295.0)); // 225 m to the bow + 70 m to the stern (pyais decodes the same)
        assert_eq!(d.stats.errors, 0);
    }

    #[test]
    fn interleaved_fragments_on_two_channels_both_decode() {
        let mut d = AisDecoder::new();
        let t = UtcTime::from_seconds(0.0);
        let a1 = "!AIVDM,2,1,1,A,55?MbV02;H;s<HtKR20EHE:0@T4@Dn2222222216L961O5Gf0NSQEp6ClRp8,0*1C";
        let a2 = "!AIVDM,2,2,1,A,88888888880,2*25";
        let b1 = a1.replace(",1,A,", ",1,B,");
        let b2 = a2.replace(",1,A,", ",1,B,");
        let fix = |l: &str| {
            let body = &l[1..l.rfind('*').unwrap()];
            format!("!{body}*{:02X}", crate::core::nmea::checksum(body))
        };
        assert!(d.sentence(t, a1).is_none());
        assert!(d.sentence(t, &fix(&b1)).is_none());
        assert!(d.sentence(t, a2).is_some());
        assert!(d.sentence(t, &fix(&b2)).is_some());
        assert_eq!(d.stats.messages, 2);
    }

    #[test]
    fn the_gofree_extra_field_is_accepted_after_its_checksum_is_checked() {
        let mut d = AisDecoder::new();
        let t = UtcTime::default();
        // tests/data/nmea/gofree-merrimac.log, as the Navico GoFree server sends it
        assert!(d.sentence(t, "!AIVDM,1,1,9,,13bQtf?P000Hf4JNFs>9WOwB0000,0,0*3F").is_some(), "{:?}", d.stats);
        assert!(d.sentence(t, "!AIVDM,1,1,9,,13bQtf?P000Hf4JNFs>9WOwB0000,0,0*3E").is_none());
        assert_eq!(d.stats.errors, 1);
    }

    #[test]
    fn bad_sentences_are_counted_not_fatal() {
        let mut d = AisDecoder::new();
        let t = UtcTime::from_seconds(0.0);
        assert!(d.sentence(t, "!AIVDM,2,2,7,A,88888888880,2*25").is_none());
        assert!(d.sentence(t, "!AIVDM,x,1,,A,15RTgt0PAso;90TKcjM8h6g208CQ,0*4A").is_none());
        assert!(d.sentence(t, "!AIVDM,1,1,,A,15RTgt0PAso;90TKcjM8h6g208CQ,0*4B").is_none());
        assert_eq!(d.stats.errors, 3);
        assert!(d.stats.last_error.as_deref().unwrap().contains("4B"), "{:?}", d.stats.last_error);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
        #[test]
        fn arbitrary_payloads_never_panic(payload in "[0-9:;<=>?@A-W`a-w]{0,80}", fill in 0u8..8, n in 1u8..3, k in 1u8..3) {
            let body = format!("AIVDM,{n},{k},3,A,{payload},{fill}");
            let line = format!("!{body}*{:02X}", crate::core::nmea::checksum(&body));
            let mut d = AisDecoder::new();
            let _ = d.sentence(UtcTime::default(), &line);
        }
    }
}
