//! Network captures (pcap, pcapng, either gzip-compressed) read into UDP datagrams.
//!
//! [`read_udp`] walks a capture file once, decodes Ethernet, Linux cooked (SLL/SLL2) or raw IP
//! frames, reassembles fragmented IPv4/IPv6 datagrams (a Navico spoke frame of 17 160 bytes
//! travels as twelve fragments) and hands each complete UDP datagram to a callback with its
//! capture time. What the datagrams carry (NMEA, IEC 61162-450, radar spokes) is decided by the
//! caller (`core::import`); this module knows nothing of ships.
//!
//! Reading never panics on bad input. A capture that ends in the middle of a packet (a recording
//! cut short) or a gzip stream that breaks off keeps every datagram read before the break and
//! reports where it stopped in [`CaptureStats::stopped_early`]; a file that is not a capture at
//! all is an error naming the file. Fragments that never complete are dropped after
//! [`FRAGMENT_TIMEOUT_S`] so that memory stays bounded on a long or damaged capture.
//!
//! Parsing of the container is `pcap-parser` (pcap and pcapng, both byte orders, nanosecond
//! and custom timestamp resolutions); the packet layers and the fragment pool are `etherparse`.

use crate::core::sensors::UtcTime;
use etherparse::defrag::IpDefragPool;
use etherparse::{NetSlice, SlicedPacket, TransportSlice};
use pcap_parser::pcapng::Block;
use pcap_parser::{Linktype, PcapBlockOwned, PcapError};
use std::io::Read;
use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Fragments of a datagram still incomplete after this long are dropped.
pub const FRAGMENT_TIMEOUT_S: f64 = 5.0;

/// The largest capture record accepted; pcap's own limit for a snapshot is 256 KiB, pcapng
/// writers use up to 16 MiB.
const MAX_RECORD_BYTES: usize = 16 << 20;

#[derive(Debug, Error)]
pub enum CaptureError {
    #[error("{file}: cannot read: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    #[error("{file}: not a pcap or pcapng capture ({why})")]
    NotACapture { file: PathBuf, why: String },
}

/// One complete UDP datagram from a capture.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UdpDatagram {
    /// Capture time of the datagram's last fragment.
    pub time: UtcTime,
    pub source: SocketAddr,
    pub destination: SocketAddr,
    pub payload: Vec<u8>,
}

/// What a capture held, for the import summary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CaptureStats {
    /// Packet records in the capture.
    pub packets: u64,
    /// Complete UDP datagrams delivered.
    pub udp_datagrams: u64,
    /// Of those, datagrams rebuilt from IP fragments.
    pub reassembled: u64,
    /// Records that were not IP (ARP, LLDP …) or not UDP (TCP, ICMP, IGMP).
    pub not_udp: u64,
    /// Records whose layers could not be decoded (cut short by the snapshot length, garbage).
    pub undecodable: u64,
    /// Fragmented datagrams dropped incomplete.
    pub incomplete_fragments: u64,
    /// Link types other than Ethernet, Linux cooked and raw IP, with their record counts.
    pub unknown_link_records: u64,
    /// Where and why reading stopped before the end of the file, if it did.
    pub stopped_early: Option<String>,
}

/// Reads every UDP datagram of the capture at `path` (pcap or pcapng, plain or gzip).
pub fn read_udp(path: &Path, on_datagram: impl FnMut(UdpDatagram)) -> Result<CaptureStats, CaptureError> {
    let file = std::fs::File::open(path).map_err(|source| CaptureError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    read_udp_from(std::io::BufReader::new(file), path, on_datagram)
}

/// As [`read_udp`], from any reader; `name` is used in messages.
pub fn read_udp_from(reader: impl Read + Send, name: &Path, mut on_datagram: impl FnMut(UdpDatagram)) -> Result<CaptureStats, CaptureError> {
    let mut reader = std::io::BufReader::new(reader);
    let gzip = {
        use std::io::BufRead;
        let head = reader.fill_buf().map_err(|source| CaptureError::Io {
            file: name.to_path_buf(),
            source,
        })?;
        head.starts_with(&[0x1f, 0x8b])
    };
    let broken = std::sync::Arc::new(std::sync::Mutex::new(None::<String>));
    let source: Box<dyn Read + Send> = if gzip {
        Box::new(StopOnError {
            inner: flate2::read::MultiGzDecoder::new(reader),
            error: broken.clone(),
            what: "the gzip stream breaks off",
        })
    } else {
        Box::new(StopOnError {
            inner: reader,
            error: broken.clone(),
            what: "a read error",
        })
    };
    let take_broken = || broken.lock().ok().and_then(|mut e| e.take());
    let not_capture = |why: String| CaptureError::NotACapture { file: name.to_path_buf(), why };
    let mut pcap = match pcap_parser::create_reader(1 << 20, source) {
        Ok(r) => r,
        Err(PcapError::Eof) => {
            return Err(not_capture(take_broken().unwrap_or_else(|| "the file is empty".into())));
        }
        Err(PcapError::HeaderNotRecognized) => {
            return Err(not_capture("no pcap magic number and no pcapng section header".into()));
        }
        Err(e) => return Err(not_capture(format!("{e:?}"))),
    };

    let mut broken = take_broken();
    let mut stats = CaptureStats::default();
    let mut layers = Layers::default();
    // Per pcapng interface: link type, timestamp resolution (units per second) and offset.
    let mut interfaces: Vec<(Linktype, u64, i64)> = Vec::new();
    let mut legacy: Option<(Linktype, u64)> = None;
    loop {
        match pcap.next() {
            Ok((offset, block)) => {
                match block {
                    PcapBlockOwned::LegacyHeader(h) => {
                        let per_s = if h.is_nanosecond_precision() { 1_000_000_000 } else { 1_000_000 };
                        legacy = Some((h.network, per_s));
                    }
                    PcapBlockOwned::Legacy(b) => {
                        stats.packets += 1;
                        let (link, per_s) = legacy.unwrap_or((Linktype::ETHERNET, 1_000_000));
                        let time_us = b.ts_sec as i64 * 1_000_000 + (b.ts_usec as i64 * 1_000_000) / per_s as i64;
                        layers.frame(link, UtcTime(time_us), b.data, &mut stats, &mut on_datagram);
                    }
                    PcapBlockOwned::NG(Block::SectionHeader(_)) => interfaces.clear(),
                    PcapBlockOwned::NG(Block::InterfaceDescription(idb)) => {
                        let per_s = idb.ts_resolution().unwrap_or(1_000_000).max(1);
                        interfaces.push((idb.linktype, per_s, idb.ts_offset()));
                    }
                    PcapBlockOwned::NG(Block::EnhancedPacket(epb)) => {
                        stats.packets += 1;
                        let (link, per_s, offset_s) = interfaces.get(epb.if_id as usize).copied().unwrap_or((Linktype::ETHERNET, 1_000_000, 0));
                        let ticks = ((epb.ts_high as u64) << 32) | epb.ts_low as u64;
                        let time_us = offset_s * 1_000_000 + (ticks as i128 * 1_000_000 / per_s as i128) as i64;
                        layers.frame(link, UtcTime(time_us), epb.data, &mut stats, &mut on_datagram);
                    }
                    PcapBlockOwned::NG(Block::SimplePacket(spb)) => {
                        stats.packets += 1;
                        // A simple packet has no time: it takes the latest one seen.
                        let link = interfaces.first().map(|i| i.0).unwrap_or(Linktype::ETHERNET);
                        let t = layers.latest;
                        layers.frame(link, t, spb.data, &mut stats, &mut on_datagram);
                    }
                    PcapBlockOwned::NG(_) => {}
                }
                pcap.consume(offset);
            }
            Err(PcapError::Eof) => {
                broken = broken.or_else(take_broken);
                break;
            }
            Err(PcapError::Incomplete(_)) => {
                if let Err(e) = pcap.refill() {
                    stats.stopped_early = Some(format!(
                        "{}: reading stopped after {} packets: {e:?} (the file or its gzip stream is cut short)",
                        name.display(),
                        stats.packets
                    ));
                    break;
                }
            }
            Err(PcapError::BufferTooSmall) => {
                let grown = pcap.data().len().max(1 << 20) * 2;
                if grown > MAX_RECORD_BYTES * 2 || !pcap.grow(grown) {
                    stats.stopped_early = Some(format!(
                        "{}: a record after packet {} is larger than {} MiB",
                        name.display(),
                        stats.packets,
                        MAX_RECORD_BYTES >> 20
                    ));
                    break;
                }
                if let Err(e) = pcap.refill() {
                    stats.stopped_early = Some(format!("{}: {e:?} after packet {}", name.display(), stats.packets));
                    break;
                }
            }
            Err(PcapError::UnexpectedEof) => {
                if let Some(e) = broken.take().or_else(take_broken) {
                    broken = Some(e);
                    break;
                }
                stats.stopped_early = Some(format!(
                    "{}: the capture ends inside a record after packet {} (cut short); everything before it was read",
                    name.display(),
                    stats.packets
                ));
                break;
            }
            Err(e) => {
                if stats.packets == 0 {
                    return Err(not_capture(format!("{e:?}")));
                }
                stats.stopped_early = Some(format!(
                    "{}: unreadable record after packet {}: {e:?}; everything before it was read",
                    name.display(),
                    stats.packets
                ));
                break;
            }
        }
    }
    stats.incomplete_fragments += layers.open.len() as u64;
    if let Some(e) = broken.take() {
        stats.stopped_early = Some(format!("{}: {e} after packet {}; everything before it was read", name.display(), stats.packets));
    }
    Ok(stats)
}

/// Passes reads through until the first error, then reports end of file and keeps the error,
/// so that a damaged stream ends the capture where it breaks instead of losing what was read.
struct StopOnError<R> {
    inner: R,
    error: std::sync::Arc<std::sync::Mutex<Option<String>>>,
    what: &'static str,
}

impl<R: Read> Read for StopOnError<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self.inner.read(buf) {
            Ok(n) => Ok(n),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Err(e),
            Err(e) => {
                if let Ok(mut slot) = self.error.lock() {
                    slot.get_or_insert_with(|| format!("{} ({e})", self.what));
                }
                Ok(0)
            }
        }
    }
}

/// Decodes link, network and transport layers and keeps the fragment pool.
#[derive(Default)]
struct Layers {
    pool: Option<IpDefragPool<UtcTime, ()>>,
    latest: UtcTime,
    last_prune: UtcTime,
    /// Datagrams with fragments in the pool, and when their first fragment came.
    open: std::collections::HashMap<(IpAddr, IpAddr, u32), UtcTime>,
}

impl Layers {
    fn frame(&mut self, link: Linktype, time: UtcTime, data: &[u8], stats: &mut CaptureStats, on_datagram: &mut impl FnMut(UdpDatagram)) {
        self.latest = self.latest.max(time);
        let sliced = match link {
            Linktype::ETHERNET => SlicedPacket::from_ethernet(data),
            Linktype::LINUX_SLL => SlicedPacket::from_linux_sll(data),
            Linktype::RAW | Linktype::IPV4 | Linktype::IPV6 => SlicedPacket::from_ip(data),
            Linktype::NULL | Linktype::LOOP => {
                // BSD loopback: a 4-byte address family, then IP.
                match data.get(4..) {
                    Some(ip) => SlicedPacket::from_ip(ip),
                    None => {
                        stats.undecodable += 1;
                        return;
                    }
                }
            }
            _ => {
                stats.unknown_link_records += 1;
                return;
            }
        };
        let sliced = match sliced {
            Ok(s) => s,
            Err(_) => {
                stats.undecodable += 1;
                return;
            }
        };
        let (source_ip, destination_ip, fragmenting, id): (IpAddr, IpAddr, bool, u32) = match &sliced.net {
            Some(NetSlice::Ipv4(v4)) => (
                v4.header().source_addr().into(),
                v4.header().destination_addr().into(),
                v4.header().is_fragmenting_payload(),
                v4.header().identification() as u32,
            ),
            Some(NetSlice::Ipv6(v6)) => (
                v6.header().source_addr().into(),
                v6.header().destination_addr().into(),
                v6.is_payload_fragmented(),
                0,
            ),
            _ => {
                stats.not_udp += 1;
                return;
            }
        };
        if fragmenting {
            let pool = self.pool.get_or_insert_with(IpDefragPool::new);
            let key = (source_ip, destination_ip, id);
            self.open.entry(key).or_insert(time);
            match pool.process_sliced_packet(&sliced, time, ()) {
                Ok(Some(whole)) => {
                    self.open.remove(&key);
                    if whole.ip_number != etherparse::IpNumber::UDP {
                        stats.not_udp += 1;
                    } else {
                        match etherparse::UdpSlice::from_slice(&whole.payload) {
                            Ok(udp) => {
                                stats.udp_datagrams += 1;
                                stats.reassembled += 1;
                                on_datagram(UdpDatagram {
                                    time,
                                    source: SocketAddr::new(source_ip, udp.source_port()),
                                    destination: SocketAddr::new(destination_ip, udp.destination_port()),
                                    payload: udp.payload().to_vec(),
                                });
                            }
                            Err(_) => stats.undecodable += 1,
                        }
                    }
                    pool.return_buf(whole);
                }
                Ok(None) => {}
                Err(_) => stats.undecodable += 1,
            }
            if time.seconds_since(self.last_prune) > FRAGMENT_TIMEOUT_S {
                let cutoff = time.plus_seconds(-FRAGMENT_TIMEOUT_S);
                pool.retain(|started| *started >= cutoff);
                let before = self.open.len();
                self.open.retain(|_, started| *started >= cutoff);
                stats.incomplete_fragments += (before - self.open.len()) as u64;
                self.last_prune = time;
            }
            return;
        }
        match &sliced.transport {
            Some(TransportSlice::Udp(udp)) => {
                stats.udp_datagrams += 1;
                on_datagram(UdpDatagram {
                    time,
                    source: SocketAddr::new(source_ip, udp.source_port()),
                    destination: SocketAddr::new(destination_ip, udp.destination_port()),
                    payload: udp.payload().to_vec(),
                });
            }
            _ => stats.not_udp += 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use etherparse::PacketBuilder;

    /// A legacy little-endian pcap with Ethernet frames.
    fn pcap_file(frames: &[(f64, Vec<u8>)]) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(&0xa1b2_c3d4u32.to_le_bytes());
        out.extend_from_slice(&2u16.to_le_bytes());
        out.extend_from_slice(&4u16.to_le_bytes());
        out.extend_from_slice(&0i32.to_le_bytes());
        out.extend_from_slice(&0u32.to_le_bytes());
        out.extend_from_slice(&262_144u32.to_le_bytes());
        out.extend_from_slice(&1u32.to_le_bytes());
        for (t, f) in frames {
            out.extend_from_slice(&(t.trunc() as u32).to_le_bytes());
            out.extend_from_slice(&((t.fract() * 1e6).round() as u32).to_le_bytes());
            out.extend_from_slice(&(f.len() as u32).to_le_bytes());
            out.extend_from_slice(&(f.len() as u32).to_le_bytes());
            out.extend_from_slice(f);
        }
        out
    }

    fn udp_frame(payload: &[u8], port: u16) -> Vec<u8> {
        let b = PacketBuilder::ethernet2([1; 6], [2; 6])
            .ipv4([192, 168, 1, 2], [239, 2, 1, 1], 8)
            .udp(5000, port);
        let mut out = Vec::new();
        b.write(&mut out, payload).unwrap();
        out
    }

    /// Splits one UDP datagram into IPv4 fragments of at most `chunk` payload bytes (a multiple of 8).
    fn fragments(payload: &[u8], port: u16, chunk: usize) -> Vec<Vec<u8>> {
        let whole = udp_frame(payload, port);
        let ip = &whole[14..];
        let ihl = (ip[0] & 15) as usize * 4;
        let body = &ip[ihl..];
        let mut out = Vec::new();
        for (i, part) in body.chunks(chunk).enumerate() {
            let mut h = ip[..ihl].to_vec();
            let more = (i + 1) * chunk < body.len();
            let off = (i * chunk / 8) as u16 | if more { 0x2000 } else { 0 };
            h[2..4].copy_from_slice(&((ihl + part.len()) as u16).to_be_bytes());
            h[4..6].copy_from_slice(&0x1234u16.to_be_bytes());
            h[6..8].copy_from_slice(&off.to_be_bytes());
            h[10..12].copy_from_slice(&[0, 0]);
            let sum = {
                let mut s = 0u32;
                for w in h.chunks(2) {
                    s += u16::from_be_bytes([w[0], w[1]]) as u32;
                }
                while s > 0xffff {
                    s = (s & 0xffff) + (s >> 16);
                }
                !(s as u16)
            };
            h[10..12].copy_from_slice(&sum.to_be_bytes());
            let mut f = whole[..14].to_vec();
            f.extend_from_slice(&h);
            f.extend_from_slice(part);
            out.push(f);
        }
        out
    }

    fn read(bytes: &[u8]) -> (Vec<UdpDatagram>, CaptureStats) {
        let mut got = Vec::new();
        let stats = read_udp_from(bytes, Path::new("test.pcap"), |d| got.push(d)).unwrap();
        (got, stats)
    }

    #[test]
    fn plain_datagrams_keep_time_ports_and_payload() {
        let file = pcap_file(&[(100.25, udp_frame(b"$GPHDT,1.0,T*00\r\n", 10110)), (101.5, udp_frame(b"x", 7))]);
        let (got, stats) = read(&file);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].time, UtcTime(100_250_000));
        assert_eq!(got[0].destination.port(), 10110);
        assert_eq!(got[0].payload, b"$GPHDT,1.0,T*00\r\n");
        assert_eq!(stats.packets, 2);
        assert_eq!(stats.stopped_early, None);
    }

    #[test]
    fn fragments_are_reassembled_in_any_order() {
        let payload: Vec<u8> = (0..17_160u32).map(|i| (i * 7 % 251) as u8).collect();
        let mut frags = fragments(&payload, 7059, 1480);
        assert!(frags.len() >= 12);
        frags.swap(1, 5);
        frags.reverse();
        let frames: Vec<(f64, Vec<u8>)> = frags.into_iter().map(|f| (5.0, f)).collect();
        let (got, stats) = read(&pcap_file(&frames));
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].payload, payload);
        assert_eq!(stats.reassembled, 1);
    }

    #[test]
    fn a_capture_cut_short_keeps_what_came_before() {
        let file = pcap_file(&[(1.0, udp_frame(b"one", 1)), (2.0, udp_frame(b"two", 1))]);
        let cut = &file[..file.len() - 5];
        let (got, stats) = read(cut);
        assert_eq!(got.len(), 1);
        assert!(stats.stopped_early.as_deref().unwrap().contains("after packet 1"), "{stats:?}");
    }

    #[test]
    fn gzip_is_recognised_and_a_broken_stream_keeps_the_good_part() {
        use std::io::Write;
        let file = pcap_file(&[(1.0, udp_frame(b"one", 1)), (2.0, udp_frame(&[9; 3000], 1))]);
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        gz.write_all(&file).unwrap();
        let gz = gz.finish().unwrap();
        let (got, _) = read(&gz);
        assert_eq!(got.len(), 2);
        let (got, stats) = read(&gz[..gz.len() * 2 / 3]);
        assert!(got.len() <= 1);
        assert!(stats.stopped_early.is_some());
    }

    #[test]
    fn not_a_capture_is_an_error_naming_the_file() {
        let e = read_udp_from(&b"$GPRMC,hello\r\n"[..], Path::new("notes.txt"), |_| {}).unwrap_err();
        assert!(e.to_string().starts_with("notes.txt: not a pcap"), "{e}");
        let e = read_udp_from(&b""[..], Path::new("empty.pcap"), |_| {}).unwrap_err();
        assert!(e.to_string().contains("empty"), "{e}");
    }

    #[test]
    fn lost_fragments_are_dropped_and_counted() {
        let payload = vec![3u8; 5000];
        let mut frames: Vec<(f64, Vec<u8>)> = Vec::new();
        // 50 datagrams each missing its last fragment, spread over 100 s.
        for k in 0..50 {
            let mut f = fragments(&payload, 7059, 1480);
            f.pop();
            for (j, mut part) in f.into_iter().enumerate() {
                part[14 + 4..14 + 6].copy_from_slice(&(k as u16).to_be_bytes());
                frames.push((k as f64 * 2.0 + j as f64 * 1e-3, part));
            }
        }
        let (got, stats) = read(&pcap_file(&frames));
        assert!(got.is_empty());
        assert_eq!(stats.incomplete_fragments, 50, "{stats:?}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// Arbitrary bytes, and real captures with arbitrary bytes overwritten, never panic.
        #[test]
        fn arbitrary_input_never_panics(noise in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..600),
                                        at in 0usize..400, keep in 0usize..700) {
            let _ = read_udp_from(&noise[..], Path::new("noise"), |_| {});
            let mut frames = vec![(1.0, udp_frame(b"abc", 1))];
            frames.extend(fragments(&[5u8; 3000], 9, 1480).into_iter().map(|f| (2.0, f)));
            let mut file = pcap_file(&frames);
            let end = (at + noise.len()).min(file.len());
            let start = at.min(end);
            file[start..end].copy_from_slice(&noise[..end - start]);
            file.truncate(keep.max(24));
            let _ = read_udp_from(&file[..], Path::new("damaged"), |_| {});
        }
    }
}
