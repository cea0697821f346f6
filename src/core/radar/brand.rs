//! Which radar a datagram comes from: the brand and model, and which parser reads it. No I/O.
//!
//! [`classify`] looks at a UDP datagram's destination and first bytes and says whether it is
//! spoke data (and in which format), a report or beacon (and the radar it names, when it names
//! one), or nothing a radar sends. It parses only what naming needs; spokes are left to the
//! brand's parser ([`super::navico`], [`super::garmin`], [`super::raymarine`]). Every brand's
//! spokes become the engine's [`crate::core::sensors::Spoke`] through its `to_spoke(time)`.
//!
//! | brand | spokes | reports and beacons that name the radar |
//! |---|---|---|
//! | Navico | frames of 536-byte lines, any address (236.6.7.8:6678, 236.6.9.51:7059) | `03 C4` scanner type, `01 B2` beacon, on 236.6.x.x |
//! | Garmin | type 0x0998 on port 50102; legacy HD 0x02A3 on 50100 | CDM heartbeat 0x038e on 50050 (product id); reports on 50100 |
//! | Raymarine | id 0x280003 (Quantum), 0x010003 (RD) on a multicast group | beacons on 5800; info 0x280001 / 0x010006 on the group |

use super::garmin::{self, report::GarminModel};
use super::navico::{self, report::NavicoModel};
use super::raymarine::{self, RaymarineModel, quantum, rd};
use std::net::{IpAddr, SocketAddr};

/// A radar: its brand and, as far as the capture says, its model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RadarBrand {
    Navico(NavicoModel),
    Garmin(GarminModel),
    Raymarine(RaymarineModel),
}

impl RadarBrand {
    /// "Navico 4G", "Garmin xHD", "Raymarine Quantum Q24D"; just the brand when the model is unknown.
    pub fn display_name(&self) -> String {
        let (brand, model) = match self {
            Self::Navico(m) => ("Navico", m.name()),
            Self::Garmin(m) => ("Garmin", m.name()),
            Self::Raymarine(m) => ("Raymarine", m.name()),
        };
        if model.is_empty() { brand.to_string() } else { format!("{brand} {model}") }
    }

    /// True when the model is one radar, not just a brand or protocol.
    pub fn is_specific(&self) -> bool {
        match self {
            Self::Navico(m) => *m != NavicoModel::Unknown,
            Self::Garmin(m) => m.is_specific(),
            Self::Raymarine(m) => m.is_specific(),
        }
    }

    /// True when both are of one brand.
    pub fn same_brand(&self, other: &RadarBrand) -> bool {
        std::mem::discriminant(self) == std::mem::discriminant(other)
    }
}

impl std::fmt::Display for RadarBrand {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.display_name())
    }
}

/// The spoke formats, one per parser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SpokeFormat {
    Navico,
    GarminXhd,
    GarminHd,
    RaymarineQuantum,
    RaymarineRd,
}

impl SpokeFormat {
    /// The radar the format alone tells of.
    pub fn brand(self) -> RadarBrand {
        match self {
            Self::Navico => RadarBrand::Navico(NavicoModel::Unknown),
            Self::GarminXhd => RadarBrand::Garmin(GarminModel::Enhanced),
            Self::GarminHd => RadarBrand::Garmin(GarminModel::Hd),
            Self::RaymarineQuantum => RadarBrand::Raymarine(RaymarineModel::Quantum),
            Self::RaymarineRd => RadarBrand::Raymarine(RaymarineModel::Rd),
        }
    }

    /// Lower-case brand, for messages ("garmin spoke at …").
    pub fn brand_word(self) -> &'static str {
        match self {
            Self::Navico => "navico",
            Self::GarminXhd | Self::GarminHd => "garmin",
            Self::RaymarineQuantum | Self::RaymarineRd => "raymarine",
        }
    }
}

/// What a datagram is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Classified {
    /// Spoke data, read by this format's parser.
    Spokes(SpokeFormat),
    /// A report or beacon of `brand`'s kind (only the brand is meaningful), naming the radar
    /// when it says which one it is. A Raymarine report also carries the range its group's
    /// spokes need ([`raymarine::RaymarineDecoder`]).
    Report { brand: RadarBrand, names: Option<RadarBrand> },
    /// Nothing a radar sends.
    Unknown,
}

fn report(brand: RadarBrand, names: Option<RadarBrand>) -> Classified {
    Classified::Report { brand, names }
}

/// What the datagram sent to `destination` with `payload` is (see the module doc's table).
pub fn classify(destination: SocketAddr, payload: &[u8]) -> Classified {
    if navico::looks_like_spoke_frame(payload) {
        return Classified::Spokes(SpokeFormat::Navico);
    }
    match destination.port() {
        garmin::SPOKE_PORT | garmin::REPORT_PORT | garmin::report::HEARTBEAT_PORT => garmin_datagram(destination.port(), payload),
        raymarine::BEACON_PORT => {
            let names = raymarine::parse_beacon(payload).ok().and_then(|b| b.radar_model()).map(RadarBrand::Raymarine);
            report(RadarBrand::Raymarine(RaymarineModel::Rd), names)
        }
        _ if navico_group(destination.ip()) => navico_datagram(payload),
        _ if destination.ip().is_multicast() => raymarine_datagram(payload),
        _ => Classified::Unknown,
    }
}

/// Navico's groups are all in 236.6.0.0/16.
fn navico_group(ip: IpAddr) -> bool {
    matches!(ip, IpAddr::V4(v4) if v4.octets()[..2] == [236, 6])
}

fn navico_datagram(payload: &[u8]) -> Classified {
    let brand = RadarBrand::Navico(NavicoModel::Unknown);
    if payload.starts_with(&navico::report::BEACON) {
        return report(brand, navico::report::parse_beacon(payload).ok().map(|_| brand));
    }
    match navico::report::parse_report(payload) {
        Ok(navico::report::NavicoReport::Identity { model, .. }) => report(brand, Some(RadarBrand::Navico(model))),
        Ok(_) => report(brand, None),
        Err(_) => Classified::Unknown,
    }
}

fn garmin_datagram(port: u16, payload: &[u8]) -> Classified {
    let brand = RadarBrand::Garmin(GarminModel::Enhanced);
    match (port, garmin::packet_type(payload)) {
        (garmin::SPOKE_PORT, Some(garmin::MSG_XHD_SPOKE)) => Classified::Spokes(SpokeFormat::GarminXhd),
        (garmin::REPORT_PORT, Some(garmin::MSG_HD_SPOKE)) => Classified::Spokes(SpokeFormat::GarminHd),
        (garmin::REPORT_PORT, Some(_)) => report(brand, None),
        (garmin::report::HEARTBEAT_PORT, Some(garmin::report::MSG_HEARTBEAT)) => {
            let names = garmin::report::parse_heartbeat(payload)
                .ok()
                .and_then(|h| h.radar_model())
                .map(RadarBrand::Garmin);
            report(brand, names)
        }
        _ => Classified::Unknown,
    }
}

fn raymarine_datagram(payload: &[u8]) -> Classified {
    let brand = RadarBrand::Raymarine(RaymarineModel::Rd);
    match raymarine::message_id(payload) {
        Some(quantum::SPOKE_ID) => Classified::Spokes(SpokeFormat::RaymarineQuantum),
        Some(rd::SPOKE_ID) => Classified::Spokes(SpokeFormat::RaymarineRd),
        Some(quantum::INFO_ID) => report(brand, quantum::parse_info(payload).ok().map(RadarBrand::Raymarine)),
        Some(rd::INFO_ID) => report(brand, rd::parse_info(payload).ok().map(RadarBrand::Raymarine)),
        Some(quantum::STATUS_ID | rd::STATUS_ID | rd::HD_STATUS_ID) => report(brand, None),
        _ => Classified::Unknown,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::radar::captures;
    use std::collections::{BTreeMap, BTreeSet};

    /// Every capture's spoke datagrams and the radars its reports name.
    fn census(name: &str) -> (BTreeMap<(SpokeFormat, String), usize>, BTreeSet<RadarBrand>) {
        let (mut spokes, mut named) = (BTreeMap::new(), BTreeSet::new());
        for d in captures::datagrams(name) {
            match classify(d.destination, &d.payload) {
                Classified::Spokes(f) => *spokes.entry((f, d.destination.to_string())).or_default() += 1,
                Classified::Report { names: Some(n), .. } => {
                    named.insert(n);
                }
                _ => {}
            }
        }
        (spokes, named)
    }

    #[test]
    fn each_capture_is_sorted_into_its_radar_s_spokes_and_named() {
        let cases: [(&str, SpokeFormat, &str, usize, &str); 6] = [
            ("navico_4g_no_position.pcap.gz", SpokeFormat::Navico, "236.6.7.8:6678", 1193, "Navico 4G"),
            (
                "navico_halo20_range_changes.pcap.gz",
                SpokeFormat::Navico,
                "236.6.7.8:6678",
                1373,
                "Navico HALO20",
            ),
            ("halo_and_0183.pcap.gz", SpokeFormat::Navico, "236.6.9.51:7059", 204, "Navico HALO24"),
            ("garmin_xhd_tx_on_off.pcap.gz", SpokeFormat::GarminXhd, "239.254.2.0:50102", 2227, "Garmin xHD"),
            (
                "raymarine_quantum2_power_up_transmit.pcapng.gz",
                SpokeFormat::RaymarineQuantum,
                "232.1.215.1:2574",
                2837,
                "Raymarine Quantum Q24D",
            ),
            (
                "raymarine_e120_tx_standby.pcapng.gz",
                SpokeFormat::RaymarineRd,
                "224.29.69.231:2566",
                2789,
                "Raymarine RD (via E-series MFD)",
            ),
        ];
        for (file, format, group, n, model) in cases {
            let (spokes, named) = census(file);
            assert_eq!(spokes, BTreeMap::from([((format, group.to_string()), n)]), "{file}");
            let specific: Vec<String> = named.iter().filter(|b| b.is_specific()).map(|b| b.display_name()).collect();
            assert_eq!(specific, vec![model.to_string()], "{file}: {named:?}");
            assert!(named.iter().all(|b| b.same_brand(&format.brand())), "{file}: {named:?}");
        }
    }

    #[test]
    fn names_without_a_model_are_the_brand_alone() {
        assert_eq!(SpokeFormat::Navico.brand().display_name(), "Navico");
        assert_eq!(SpokeFormat::GarminHd.brand().display_name(), "Garmin HD");
        assert_eq!(SpokeFormat::RaymarineRd.brand().to_string(), "Raymarine RD");
        let nmea: SocketAddr = "255.255.255.255:10110".parse().unwrap();
        assert_eq!(classify(nmea, b"$GPHDT,1.0,T*00\r\n"), Classified::Unknown);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(5000))]
        /// Any bytes to any of the radars' ports, multicast or not, with any brand's first word.
        #[test]
        fn arbitrary_datagrams_never_panic(
            b in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..800),
            ip in proptest::prelude::any::<[u8; 4]>(),
            port in 0usize..8,
            id in 0usize..10,
        ) {
            let ports = [6678, garmin::SPOKE_PORT, garmin::REPORT_PORT, garmin::report::HEARTBEAT_PORT, raymarine::BEACON_PORT, 2574, 2566, 10110];
            let ids = [garmin::MSG_XHD_SPOKE, garmin::MSG_HD_SPOKE, garmin::report::MSG_HEARTBEAT, quantum::SPOKE_ID, quantum::INFO_ID, quantum::STATUS_ID, rd::SPOKE_ID, rd::INFO_ID, rd::STATUS_ID, 0x0003_c401];
            let mut b = b;
            if b.len() >= 4 {
                b[..4].copy_from_slice(&ids[id].to_le_bytes());
            }
            for ip in [ip, [236, 6, ip[2], ip[3]], [239, 254, 2, 0], [224, ip[1], ip[2], ip[3]]] {
                let _ = classify(SocketAddr::from((ip, ports[port])), &b);
            }
        }
    }
}
