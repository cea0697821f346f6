//! Navico beacons and reports: which radar is talking, and where its spokes go. No I/O.
//!
//! Verified against the 4G, HALO20 and HALO24 captures (`research/radar_protocols.md` §2.1–2.2).
//! A radar answers the MFD's `01 B1` query on 236.6.7.5:6878 with a **beacon**, `01 B2`, that
//! holds its serial number and the multicast addresses of each service (the "dynamic" layout of
//! mayara's `parse_gen3plus_beacon`; both captured beacons parse exactly to their last byte):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 2 | `01 B2` |
//! | 2 | 16 | serial number, ASCII, NUL padded |
//! | 18 | 4 | the radar's IPv4 address (network order; use it, not the datagram's source) |
//! | 22 | 2 | a port, big-endian, meaning unclear |
//! | 24 | 2 | u16le number of service groups |
//! | 26 | … | groups: u16le service type, u8 0x20, u8 subcomponent (1 = range A, 2 = B), u16le n, then n × 10-byte entries |
//!
//! An entry is u16le subtype (0x10 spoke data, 0x11 commands, 0x12 reports), two zero bytes, an
//! IPv4 address and a **big-endian** port. Service type 0x0010 is a radar scanner.
//!
//! Every **report** starts `[type] C4` and goes to the report address:
//!
//! | report | size | offset | field |
//! |---|---|---|---|
//! | `01 C4` | 18 | 2 | status: 1 standby, 5 spinning up, 2 transmit |
//! | `02 C4` | 99 | 2 | i32le selected range, decimetres |
//! | `03 C4` | 129 | 30 | u32le scanner type: 10 BR24, 12 3G, 13 4G, 14 HALO, 16 HALO24, 17 HALO20, 18 HALO20+, 19–23 HALO 2000/3000/5000/4000/6000 |
//! | `03 C4` | | 34 | u32le operating hours |
//!
//! The 4G sends no beacon: its model comes from `03 C4` alone (scanner type 13).

use super::NavicoError;
use std::net::{Ipv4Addr, SocketAddrV4};

/// The beacon's opcode.
pub const BEACON: [u8; 2] = [0x01, 0xb2];
/// Where beacons and queries go.
pub const BEACON_GROUP: SocketAddrV4 = SocketAddrV4::new(Ipv4Addr::new(236, 6, 7, 5), 6878);
/// Second byte of every report.
pub const REPORT_MARK: u8 = 0xc4;
/// Service type of a radar scanner in the beacon.
pub const SCANNER_SERVICE: u16 = 0x0010;

const BEACON_HEADER_BYTES: usize = 26;
const GROUP_HEADER_BYTES: usize = 6;
const ENTRY_BYTES: usize = 10;
/// Bytes of `03 C4` up to and including the operating hours.
const IDENTITY_BYTES: usize = 38;

/// A Navico radar model, from the scanner type of report `03 C4`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum NavicoModel {
    /// Spokes only: no report said which radar.
    Unknown,
    Br24,
    G3,
    G4,
    Halo,
    Halo24,
    Halo20,
    Halo20Plus,
    Halo2000,
    Halo3000,
    Halo4000,
    Halo5000,
    Halo6000,
    /// A scanner type not in the table.
    ScannerType(u32),
}

impl NavicoModel {
    /// The model of a `03 C4` scanner type (mayara's `Model::from_scanner_type`).
    pub fn from_scanner_type(t: u32) -> Self {
        match t {
            10 => Self::Br24,
            12 => Self::G3,
            13 => Self::G4,
            14 => Self::Halo,
            16 => Self::Halo24,
            17 => Self::Halo20,
            18 => Self::Halo20Plus,
            19 => Self::Halo2000,
            20 => Self::Halo3000,
            21 => Self::Halo5000,
            22 => Self::Halo4000,
            23 => Self::Halo6000,
            t => Self::ScannerType(t),
        }
    }

    /// The model's name ("4G", "HALO20"); empty when unknown.
    pub fn name(&self) -> String {
        match self {
            Self::Unknown => String::new(),
            Self::Br24 => "BR24".into(),
            Self::G3 => "3G".into(),
            Self::G4 => "4G".into(),
            Self::Halo => "HALO".into(),
            Self::Halo24 => "HALO24".into(),
            Self::Halo20 => "HALO20".into(),
            Self::Halo20Plus => "HALO20+".into(),
            Self::Halo2000 => "HALO 2000".into(),
            Self::Halo3000 => "HALO 3000".into(),
            Self::Halo4000 => "HALO 4000".into(),
            Self::Halo5000 => "HALO 5000".into(),
            Self::Halo6000 => "HALO 6000".into(),
            Self::ScannerType(t) => format!("scanner type {t}"),
        }
    }
}

/// One service address group of a beacon.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BeaconGroup {
    pub service_type: u16,
    /// 1 for range A, 2 for range B.
    pub subcomponent: u8,
    /// (subtype, address): 0x10 spoke data, 0x11 commands, 0x12 reports.
    pub entries: Vec<(u16, SocketAddrV4)>,
}

/// A decoded `01 B2` beacon.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Beacon {
    pub serial: String,
    pub radar_ip: Ipv4Addr,
    pub groups: Vec<BeaconGroup>,
}

impl Beacon {
    /// The spoke data addresses of the radar scanner, range A first.
    pub fn spoke_addresses(&self) -> Vec<SocketAddrV4> {
        let mut scanners: Vec<&BeaconGroup> = self.groups.iter().filter(|g| g.service_type == SCANNER_SERVICE).collect();
        scanners.sort_by_key(|g| g.subcomponent);
        scanners.iter().flat_map(|g| g.entries.iter().filter(|e| e.0 == 0x10).map(|e| e.1)).collect()
    }
}

/// A decoded report.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NavicoReport {
    /// `01 C4`: 1 standby, 5 spinning up, 2 transmit.
    Status(u8),
    /// `02 C4`: the selected range, decimetres.
    SelectedRangeDm(i32),
    /// `03 C4`: which radar, and its operating hours.
    Identity { scanner_type: u32, model: NavicoModel, hours: u32 },
    /// Any other report type (the first byte).
    Other(u8),
}

fn short(what: &'static str, len: usize, expected: usize) -> NavicoError {
    NavicoError::TooShort { what, len, expected }
}

fn u16_le(b: &[u8], i: usize) -> Option<u16> {
    Some(u16::from_le_bytes([*b.get(i)?, *b.get(i + 1)?]))
}

fn u32_le(b: &[u8], i: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(i..i + 4)?.try_into().ok()?))
}

/// Decodes a `01 B2` beacon; every group must lie inside the datagram.
pub fn parse_beacon(b: &[u8]) -> Result<Beacon, NavicoError> {
    if b.len() < BEACON_HEADER_BYTES {
        return Err(short("beacon", b.len(), BEACON_HEADER_BYTES));
    }
    if b[..2] != BEACON {
        return Err(NavicoError::Opcode {
            expected: BEACON,
            got: [b[0], b[1]],
        });
    }
    let serial: String = b[2..18].iter().take_while(|&&c| c != 0).map(|&c| c as char).collect();
    let radar_ip = Ipv4Addr::new(b[18], b[19], b[20], b[21]);
    let count = u16_le(b, 24).unwrap_or(0) as usize;
    let mut groups = Vec::new();
    let mut at = BEACON_HEADER_BYTES;
    for _ in 0..count {
        let head = b
            .get(at..at + GROUP_HEADER_BYTES)
            .ok_or(NavicoError::BeaconGroup { offset: at, len: b.len() })?;
        let n = u16::from_le_bytes([head[4], head[5]]) as usize;
        let entries_at = at + GROUP_HEADER_BYTES;
        let body = b
            .get(entries_at..entries_at + n * ENTRY_BYTES)
            .ok_or(NavicoError::BeaconGroup { offset: at, len: b.len() })?;
        let entries = body
            .chunks_exact(ENTRY_BYTES)
            .map(|e| {
                let address = SocketAddrV4::new(Ipv4Addr::new(e[4], e[5], e[6], e[7]), u16::from_be_bytes([e[8], e[9]]));
                (u16::from_le_bytes([e[0], e[1]]), address)
            })
            .collect();
        groups.push(BeaconGroup {
            service_type: u16::from_le_bytes([head[0], head[1]]),
            subcomponent: head[3],
            entries,
        });
        at = entries_at + n * ENTRY_BYTES;
    }
    Ok(Beacon { serial, radar_ip, groups })
}

/// Decodes a report (`xx C4`); only the fields in the module doc are read.
pub fn parse_report(b: &[u8]) -> Result<NavicoReport, NavicoError> {
    if b.len() < 2 || b[1] != REPORT_MARK {
        return Err(NavicoError::ReportMark { got: b.get(1).copied() });
    }
    let need = |n: usize, what| if b.len() < n { Err(short(what, b.len(), n)) } else { Ok(()) };
    Ok(match b[0] {
        0x01 => {
            need(3, "01 C4 status report")?;
            NavicoReport::Status(b[2])
        }
        0x02 => {
            need(6, "02 C4 range report")?;
            NavicoReport::SelectedRangeDm(u32_le(b, 2).unwrap_or(0) as i32)
        }
        0x03 => {
            need(IDENTITY_BYTES, "03 C4 identity report")?;
            let scanner_type = u32_le(b, 30).unwrap_or(0);
            NavicoReport::Identity {
                scanner_type,
                model: NavicoModel::from_scanner_type(scanner_type),
                hours: u32_le(b, 34).unwrap_or(0),
            }
        }
        t => NavicoReport::Other(t),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// HALO20's beacon from `navico_halo20_range_changes.pcap` (t = 4.134), as printed in the research.
    const HALO20_BEACON: &str = "01b232303035353032373738000000000000c0a8088901320400fdff20010200\
        10000000ec06070c177011000000ec0607161a261f002001020010000000ec06\
        07171a1c11000000ec0607181a1d10002001030010000000ec0607081a161100\
        0000ec06070a1a1812000000ec0607091a1712002001030010000000ec060712\
        1a2011000000ec0607141a2212000000ec0607131a21";

    fn hex(s: &str) -> Vec<u8> {
        let s: String = s.chars().filter(|c| c.is_ascii_hexdigit()).collect();
        (0..s.len() / 2).map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).unwrap()).collect()
    }

    #[test]
    fn the_halo20_beacon_names_its_serial_and_spoke_address() {
        let b = hex(HALO20_BEACON);
        assert_eq!(b.len(), 150);
        let beacon = parse_beacon(&b).unwrap();
        assert_eq!(beacon.serial, "2005502778");
        assert_eq!(beacon.radar_ip, Ipv4Addr::new(192, 168, 8, 137));
        assert_eq!(beacon.groups.len(), 4);
        assert_eq!(beacon.spoke_addresses(), vec![SocketAddrV4::new(Ipv4Addr::new(236, 6, 7, 8), 6678)]);
        let scanner = beacon.groups.iter().find(|g| g.service_type == SCANNER_SERVICE).unwrap();
        assert!(scanner.entries.contains(&(0x12, SocketAddrV4::new(Ipv4Addr::new(236, 6, 7, 9), 6679))));
    }

    #[test]
    fn a_cut_beacon_names_the_group_that_runs_past_the_end() {
        let b = hex(HALO20_BEACON);
        let e = parse_beacon(&b[..100]).unwrap_err();
        assert!(matches!(e, NavicoError::BeaconGroup { len: 100, .. }), "{e}");
        assert!(e.to_string().contains("offset"), "{e}");
    }

    #[test]
    fn the_identity_report_names_the_model() {
        let mut r = vec![0u8; 129];
        r[0] = 0x03;
        r[1] = 0xc4;
        r[30..34].copy_from_slice(&13u32.to_le_bytes());
        r[34..38].copy_from_slice(&656u32.to_le_bytes());
        let want = NavicoReport::Identity {
            scanner_type: 13,
            model: NavicoModel::G4,
            hours: 656,
        };
        assert_eq!(parse_report(&r), Ok(want));
        assert_eq!(NavicoModel::from_scanner_type(17).name(), "HALO20");
        assert_eq!(NavicoModel::from_scanner_type(16).name(), "HALO24");
        assert!(matches!(parse_report(&r[..20]), Err(NavicoError::TooShort { len: 20, expected: 38, .. })));
        assert_eq!(parse_report(&[0x01, 0xc4, 0x02]), Ok(NavicoReport::Status(2)));
        assert_eq!(parse_report(&[0x02, 0xc4, 0xc4, 0x09, 0, 0]), Ok(NavicoReport::SelectedRangeDm(2500)));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(3000))]
        #[test]
        fn arbitrary_beacons_and_reports_never_panic(b in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..300)) {
            let _ = parse_report(&b);
            let mut beacon = hex(HALO20_BEACON);
            let _ = parse_beacon(&b);
            beacon.extend_from_slice(&b);
            let _ = parse_beacon(&beacon);
            let mut cut = b.clone();
            cut.splice(0..0, [0x01, 0xb2]);
            let _ = parse_beacon(&cut);
        }
    }
}
