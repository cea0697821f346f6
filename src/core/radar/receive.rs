//! Radar datagrams as they arrive, from any brand: spokes decoded in arrival order, and the
//! radars a network announces. No I/O: `live.rs` and the capture import hand the datagrams in.
//!
//! A live source is configured with its radar's maker, so its datagrams are told apart by their
//! bytes alone ([`Maker::classify`]): the address a source listens on may be a relay's, not the
//! radar's group. Discovery ([`announced`]) reads the datagrams of the groups every brand
//! announces itself on ([`DISCOVERY_GROUPS`]): a Navico `01 B2` beacon names the spoke groups, a
//! Raymarine address beacon its group, a Garmin CDM heartbeat a radar whose spokes go to the
//! fixed Garmin group.

use super::brand::{Classified, RadarBrand, SpokeFormat, classify};
use super::garmin::report::GarminModel;
use super::navico::report::NavicoModel;
use super::raymarine::{self, RaymarineDecoder, RaymarineMessage};
use super::{garmin, navico};
use crate::core::sensors::{Spoke, UtcTime};
use serde::Deserialize;
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4};

/// Who made the radar: enough to read its datagrams.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Maker {
    Navico,
    Garmin,
    Raymarine,
}

/// Where a Garmin radar's enhanced (xHD, Fantom) spokes go.
pub const GARMIN_SPOKE_GROUP: SocketAddrV4 = SocketAddrV4::new(Ipv4Addr::new(239, 254, 2, 0), garmin::SPOKE_PORT);
/// Where every Garmin device sends its CDM heartbeat.
pub const GARMIN_HEARTBEAT_GROUP: SocketAddrV4 = SocketAddrV4::new(Ipv4Addr::new(239, 254, 2, 2), garmin::report::HEARTBEAT_PORT);
/// Where Raymarine radars and displays send their beacons.
pub const RAYMARINE_BEACON_GROUP: SocketAddrV4 = SocketAddrV4::new(Ipv4Addr::new(224, 0, 0, 1), raymarine::BEACON_PORT);
/// The groups to listen on to find radars, and whose radars announce themselves there.
pub const DISCOVERY_GROUPS: [(SocketAddrV4, Maker); 3] = [
    (navico::report::BEACON_GROUP, Maker::Navico),
    (GARMIN_HEARTBEAT_GROUP, Maker::Garmin),
    (RAYMARINE_BEACON_GROUP, Maker::Raymarine),
];

impl Maker {
    /// What a datagram from this maker's radar is, from its bytes alone.
    pub fn classify(self, payload: &[u8]) -> Classified {
        let group = |g: SocketAddrV4| SocketAddr::V4(g);
        match self {
            Maker::Navico => classify(group(SocketAddrV4::new(Ipv4Addr::new(236, 6, 7, 8), 6678)), payload),
            Maker::Garmin => match garmin::packet_type(payload) {
                Some(garmin::MSG_XHD_SPOKE) => Classified::Spokes(SpokeFormat::GarminXhd),
                Some(garmin::MSG_HD_SPOKE) => Classified::Spokes(SpokeFormat::GarminHd),
                _ => classify(group(SocketAddrV4::new(*GARMIN_SPOKE_GROUP.ip(), garmin::REPORT_PORT)), payload),
            },
            // any multicast group that is not a beacon's: the message id decides
            Maker::Raymarine => classify(group(SocketAddrV4::new(Ipv4Addr::new(232, 1, 1, 2), 2574)), payload),
        }
    }

    /// "Navico", "Garmin", "Raymarine".
    pub fn name(self) -> &'static str {
        match self {
            Maker::Navico => "Navico",
            Maker::Garmin => "Garmin",
            Maker::Raymarine => "Raymarine",
        }
    }
}

/// The spokes of one spoke datagram of `format`, stamped `time`, and what in it could not be
/// read (each naming its byte offset); `Err` when nothing could. A Raymarine group's messages
/// go through one `raymarine` decoder in arrival order: its status reports give the range.
pub fn decode_spokes(format: SpokeFormat, payload: &[u8], time: UtcTime, raymarine: &mut RaymarineDecoder) -> Result<(Vec<Spoke>, Vec<String>), String> {
    match format {
        SpokeFormat::Navico => match navico::parse_frame(payload) {
            Ok(f) => Ok((
                f.spokes.iter().map(|s| s.to_spoke(time)).collect(),
                f.errors.iter().map(|e| format!("{e} (offset {})", e.offset())).collect(),
            )),
            Err(e) => Err(format!("{e} (offset {})", e.offset())),
        },
        SpokeFormat::GarminXhd => garmin::parse_xhd_spoke(payload)
            .map(|s| (vec![s.to_spoke(time)], Vec::new()))
            .map_err(|e| e.to_string()),
        SpokeFormat::GarminHd => garmin::parse_hd_spokes(payload)
            .map(|s| (s.iter().map(|s| s.to_spoke(time)).collect(), Vec::new()))
            .map_err(|e| e.to_string()),
        SpokeFormat::RaymarineQuantum | SpokeFormat::RaymarineRd => match raymarine.message(payload) {
            Ok(RaymarineMessage::Spokes { spokes, errors }) => Ok((
                spokes.iter().map(|s| s.to_spoke(time)).collect(),
                errors.iter().map(|e| e.to_string()).collect(),
            )),
            Ok(_) => Ok((Vec::new(), Vec::new())),
            Err(e) => Err(e.to_string()),
        },
    }
}

/// One radar's datagrams as they arrive on its group (a live source): spokes out, reports read
/// for what the spokes need (a Raymarine's range), unreadable datagrams counted.
#[derive(Debug, Clone)]
pub struct SpokeStream {
    pub maker: Maker,
    raymarine: RaymarineDecoder,
    /// Spoke datagrams, or lines of them, that could not be read.
    pub errors: u64,
    /// The latest of them, for the status line.
    pub last_error: Option<String>,
}

impl SpokeStream {
    pub fn new(maker: Maker) -> Self {
        Self {
            maker,
            raymarine: RaymarineDecoder::new(),
            errors: 0,
            last_error: None,
        }
    }

    /// The spokes of one datagram received at `time` (none for a report or a stranger's datagram).
    pub fn datagram(&mut self, payload: &[u8], time: UtcTime) -> Vec<Spoke> {
        match self.maker.classify(payload) {
            Classified::Spokes(format) => match decode_spokes(format, payload, time, &mut self.raymarine) {
                Ok((spokes, errors)) => {
                    self.note(errors);
                    spokes
                }
                Err(e) => {
                    self.note(vec![e]);
                    Vec::new()
                }
            },
            Classified::Report {
                brand: RadarBrand::Raymarine(_),
                ..
            } => {
                let _ = self.raymarine.message(payload);
                Vec::new()
            }
            _ => Vec::new(),
        }
    }

    fn note(&mut self, errors: Vec<String>) {
        self.errors += errors.len() as u64;
        if let Some(e) = errors.into_iter().last() {
            self.last_error = Some(format!("{} spoke: {e}", self.maker.name()));
        }
    }
}

/// A radar that announced itself: what it is and where its spokes go.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct FoundRadar {
    pub maker: Maker,
    pub radar: RadarBrand,
    pub spokes: SocketAddrV4,
}

impl FoundRadar {
    /// The `[[source]]` to put in a live config for it.
    pub fn config(&self, interface: Ipv4Addr) -> String {
        format!(
            "[[source]]   # {}\nkind = \"radar\"\nbrand = \"{}\"\ngroup = \"{}\"\ninterface = \"{interface}\"\n",
            self.radar,
            self.maker.name().to_lowercase(),
            self.spokes
        )
    }
}

/// The radar a datagram sent to a discovery group announces, if it announces one.
pub fn announced(destination: SocketAddr, payload: &[u8]) -> Option<FoundRadar> {
    let SocketAddr::V4(to) = destination else { return None };
    if to.port() == navico::report::BEACON_GROUP.port() {
        let beacon = navico::report::parse_beacon(payload).ok()?;
        return Some(FoundRadar {
            maker: Maker::Navico,
            radar: RadarBrand::Navico(NavicoModel::Unknown),
            spokes: *beacon.spoke_addresses().first()?,
        });
    }
    if to.port() == GARMIN_HEARTBEAT_GROUP.port() {
        let model: GarminModel = garmin::report::parse_heartbeat(payload).ok()?.radar_model()?;
        return Some(FoundRadar {
            maker: Maker::Garmin,
            radar: RadarBrand::Garmin(model),
            spokes: GARMIN_SPOKE_GROUP,
        });
    }
    if to.port() == RAYMARINE_BEACON_GROUP.port() {
        let (model, group) = raymarine::parse_beacon(payload).ok()?.radar_group()?;
        return Some(FoundRadar {
            maker: Maker::Raymarine,
            radar: RadarBrand::Raymarine(model),
            spokes: group,
        });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::radar::captures;
    use std::collections::BTreeSet;

    /// Each capture with a beacon or heartbeat announces its radar and the group its spokes
    /// really went to; the 4G capture, which holds none, announces nothing.
    #[test]
    fn the_captures_announce_their_radars_and_spoke_groups() {
        let cases: [(&str, &[&str]); 6] = [
            ("navico_4g_no_position.pcap.gz", &[]),
            ("navico_halo20_range_changes.pcap.gz", &["Navico 236.6.7.8:6678"]),
            ("halo_and_0183.pcap.gz", &["Navico 236.6.9.51:7059"]),
            ("garmin_xhd_tx_on_off.pcap.gz", &["Garmin xHD 239.254.2.0:50102"]),
            ("raymarine_quantum2_power_up_transmit.pcapng.gz", &["Raymarine Quantum 232.1.215.1:2574"]),
            ("raymarine_e120_tx_standby.pcapng.gz", &["Raymarine RD 224.29.69.231:2566"]),
        ];
        for (file, expected) in cases {
            let datagrams = captures::datagrams(file);
            let found: BTreeSet<String> = datagrams
                .iter()
                .filter_map(|d| announced(d.destination, &d.payload))
                .map(|f| format!("{} {}", f.radar, f.spokes))
                .collect();
            let expected: BTreeSet<String> = expected.iter().map(|s| s.to_string()).collect();
            assert_eq!(found, expected, "{file}");
            // and the spokes did go there
            for f in datagrams.iter().filter_map(|d| announced(d.destination, &d.payload)) {
                let to = SocketAddr::V4(f.spokes);
                assert!(
                    datagrams
                        .iter()
                        .any(|d| d.destination == to && matches!(classify(d.destination, &d.payload), Classified::Spokes(_))),
                    "{file}: no spokes on {to}"
                );
            }
        }
    }

    /// A live source knows only the maker: every spoke datagram of each capture, in arrival
    /// order, gives the same spokes as the capture import's address-based reading.
    #[test]
    fn a_maker_alone_reads_each_capture_s_spokes() {
        let cases = [
            ("navico_4g_no_position.pcap.gz", Maker::Navico, 38_176),
            ("garmin_xhd_tx_on_off.pcap.gz", Maker::Garmin, 2_227),
            ("raymarine_quantum2_power_up_transmit.pcapng.gz", Maker::Raymarine, 2_837),
            ("raymarine_e120_tx_standby.pcapng.gz", Maker::Raymarine, 11_745),
        ];
        for (file, maker, spokes) in cases {
            let datagrams = captures::datagrams(file);
            // the group the spokes went to, as a live source would be configured
            let group = datagrams
                .iter()
                .find(|d| matches!(classify(d.destination, &d.payload), Classified::Spokes(_)))
                .map(|d| d.destination)
                .unwrap();
            let mut stream = SpokeStream::new(maker);
            let got: Vec<Spoke> = datagrams
                .iter()
                .filter(|d| d.destination == group)
                .flat_map(|d| stream.datagram(&d.payload, d.time))
                .collect();
            assert_eq!(got.len(), spokes, "{file}");
            assert_eq!(stream.errors, 0, "{file}: {:?}", stream.last_error);
            assert!(got.iter().all(|s| s.range_m > 0.0 && s.angle_rel_bow < s.spokes_per_rev), "{file}");
        }
        // a stranger's datagram gives nothing and is no error
        let mut stream = SpokeStream::new(Maker::Garmin);
        assert!(stream.datagram(b"$GPHDT,1.0,T*00", UtcTime::default()).is_empty());
        assert_eq!(stream.errors, 0);
    }
}
