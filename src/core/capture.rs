//! Network captures (pcap, pcapng, either gzip-compressed) read into UDP datagrams and TCP
//! byte streams.
//!
//! [`read_udp`] walks a capture file once, decodes Ethernet, Linux cooked (SLL/SLL2) or raw IP
//! frames, reassembles fragmented IPv4/IPv6 datagrams (a Navico spoke frame of 17 160 bytes
//! travels as twelve fragments) and hands each complete UDP datagram to a callback with its
//! capture time. [`read_capture`] does the same and also rebuilds every TCP flow's byte stream
//! (`tcp`: order, retransmissions, holes), handing both on as [`CaptureItem`]s. What the
//! datagrams and streams carry (NMEA, IEC 61162-450, radar spokes) is decided by the caller
//! (`core::import`); this module knows nothing of ships.
//!
//! Reading never panics on bad input. A capture that ends in the middle of a packet (a recording
//! cut short) or a gzip stream that breaks off keeps every datagram read before the break and
//! reports where it stopped in [`CaptureStats::stopped_early`]; a file that is not a capture at
//! all is an error naming the file. Fragments that never complete are dropped after
//! [`FRAGMENT_TIMEOUT_S`] so that memory stays bounded on a long or damaged capture; TCP flows
//! are bounded likewise ([`MAX_TCP_FLOWS`] flows, [`MAX_TCP_BUFFERED_BYTES`] out of order each,
//! gaps skipped after [`TCP_HOLE_TIMEOUT_S`]).
//!
//! Parsing of the container is `pcap-parser` (pcap and pcapng, both byte orders, nanosecond
//! and custom timestamp resolutions); the packet layers and the fragment pool are `etherparse`.

mod layers;
mod tcp;

pub use tcp::{MAX_TCP_BUFFERED_BYTES, MAX_TCP_FLOWS, TCP_FLOW_IDLE_S, TCP_HOLE_TIMEOUT_S, TcpChunk, TcpEnd, TcpHole, TcpStats};

use crate::core::sensors::UtcTime;
use layers::Layers;
use pcap_parser::pcapng::Block;
use pcap_parser::traits::PcapReaderIterator;
use pcap_parser::{Linktype, PcapBlockOwned, PcapError};
use std::io::Read;
use std::net::SocketAddr;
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

/// What [`read_capture`] hands on, in capture order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CaptureItem {
    /// A complete UDP datagram.
    Udp(UdpDatagram),
    /// The next bytes of a TCP flow's stream.
    TcpData(TcpChunk),
    /// Bytes of a TCP flow that never came; the flow's next chunk follows the gap.
    TcpHole(TcpHole),
    /// A TCP flow that gave chunks or holes has ended; nothing more comes from it.
    TcpEnd(TcpEnd),
}

impl CaptureItem {
    /// The item's capture time.
    pub fn time(&self) -> UtcTime {
        match self {
            CaptureItem::Udp(d) => d.time,
            CaptureItem::TcpData(c) => c.time,
            CaptureItem::TcpHole(h) => h.time,
            CaptureItem::TcpEnd(e) => e.time,
        }
    }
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
    /// TCP segments and streams ([`read_capture`] only; zero from [`read_udp`]).
    pub tcp: TcpStats,
    /// Records whose layers could not be decoded (cut short by the snapshot length, garbage).
    pub undecodable: u64,
    /// Fragmented datagrams dropped incomplete.
    pub incomplete_fragments: u64,
    /// Link types other than Ethernet, Linux cooked and raw IP, with their record counts.
    pub unknown_link_records: u64,
    /// Where and why reading stopped before the end of the file, if it did.
    pub stopped_early: Option<String>,
}

/// Reads every UDP datagram of the capture at `path` (pcap or pcapng, plain or gzip). TCP
/// segments are counted in [`CaptureStats::not_udp`] and not followed.
pub fn read_udp(path: &Path, on_datagram: impl FnMut(UdpDatagram)) -> Result<CaptureStats, CaptureError> {
    read_udp_from(open(path)?, path, on_datagram)
}

/// As [`read_udp`], from any reader; `name` is used in messages.
pub fn read_udp_from(reader: impl Read + Send, name: &Path, mut on_datagram: impl FnMut(UdpDatagram)) -> Result<CaptureStats, CaptureError> {
    read_from(reader, name, false, &mut |item| {
        if let CaptureItem::Udp(d) = item {
            on_datagram(d)
        }
    })
}

/// Reads every UDP datagram and every TCP flow's byte stream of the capture at `path`, in
/// capture order. TCP segments are still counted in [`CaptureStats::not_udp`] as well, so that
/// the UDP figures are those of [`read_udp`].
pub fn read_capture(path: &Path, mut on_item: impl FnMut(CaptureItem)) -> Result<CaptureStats, CaptureError> {
    read_from(open(path)?, path, true, &mut on_item)
}

/// As [`read_capture`], from any reader; `name` is used in messages.
pub fn read_capture_from(reader: impl Read + Send, name: &Path, mut on_item: impl FnMut(CaptureItem)) -> Result<CaptureStats, CaptureError> {
    read_from(reader, name, true, &mut on_item)
}

fn open(path: &Path) -> Result<std::io::BufReader<std::fs::File>, CaptureError> {
    let file = std::fs::File::open(path).map_err(|source| CaptureError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    Ok(std::io::BufReader::new(file))
}

/// The capture read from `reader`; TCP flows followed when `tcp`.
fn read_from(reader: impl Read + Send, name: &Path, tcp: bool, on_item: &mut impl FnMut(CaptureItem)) -> Result<CaptureStats, CaptureError> {
    let stream_error = BrokenStream::default();
    let source = stopping_source(reader, name, &stream_error)?;
    let mut pcap = match pcap_parser::create_reader(1 << 20, source) {
        Ok(r) => r,
        Err(PcapError::Eof) => {
            return Err(not_a_capture(name, take_broken(&stream_error).unwrap_or_else(|| "the file is empty".into())));
        }
        Err(PcapError::HeaderNotRecognized) => {
            return Err(not_a_capture(name, "no pcap magic number and no pcapng section header".into()));
        }
        Err(e) => return Err(not_a_capture(name, format!("{e:?}"))),
    };
    walk(&mut *pcap, name, &stream_error, Blocks::new(tcp), on_item)
}

fn not_a_capture(name: &Path, why: String) -> CaptureError {
    CaptureError::NotACapture { file: name.to_path_buf(), why }
}

/// Where [`StopOnError`] keeps the error that ended a damaged stream.
type BrokenStream = std::sync::Arc<std::sync::Mutex<Option<String>>>;

fn take_broken(stream_error: &BrokenStream) -> Option<String> {
    stream_error.lock().ok().and_then(|mut e| e.take())
}

/// The reader, gunzipped when it starts as gzip does, ending at its first read error (kept in
/// `stream_error`) so that what came before the break is still read.
fn stopping_source<'r>(reader: impl Read + Send + 'r, name: &Path, stream_error: &BrokenStream) -> Result<Box<dyn Read + Send + 'r>, CaptureError> {
    let mut reader = std::io::BufReader::new(reader);
    let gzip = {
        use std::io::BufRead;
        let head = reader.fill_buf().map_err(|source| CaptureError::Io {
            file: name.to_path_buf(),
            source,
        })?;
        head.starts_with(&[0x1f, 0x8b])
    };
    Ok(if gzip {
        Box::new(StopOnError {
            inner: flate2::read::MultiGzDecoder::new(reader),
            error: stream_error.clone(),
            what: "the gzip stream breaks off",
        })
    } else {
        Box::new(StopOnError {
            inner: reader,
            error: stream_error.clone(),
            what: "a read error",
        })
    })
}

/// Reads the capture's blocks to its end, or to where it breaks: a capture cut short keeps every
/// datagram before the cut and says where it stopped in [`CaptureStats::stopped_early`].
fn walk(
    pcap: &mut dyn PcapReaderIterator,
    name: &Path,
    stream_error: &BrokenStream,
    mut blocks: Blocks,
    on_item: &mut impl FnMut(CaptureItem),
) -> Result<CaptureStats, CaptureError> {
    let mut broken = take_broken(stream_error);
    loop {
        match pcap.next() {
            Ok((offset, block)) => {
                blocks.take(block, on_item);
                pcap.consume(offset);
            }
            Err(PcapError::Eof) => {
                broken = broken.or_else(|| take_broken(stream_error));
                break;
            }
            Err(PcapError::Incomplete(_)) => {
                if let Err(e) = pcap.refill() {
                    blocks.stats.stopped_early = Some(format!(
                        "{}: reading stopped after {} packets: {e:?} (the file or its gzip stream is cut short)",
                        name.display(),
                        blocks.stats.packets
                    ));
                    break;
                }
            }
            Err(PcapError::BufferTooSmall) => {
                if let Some(why) = grow_buffer(pcap, name, blocks.stats.packets) {
                    blocks.stats.stopped_early = Some(why);
                    break;
                }
            }
            Err(PcapError::UnexpectedEof) => {
                if let Some(e) = broken.take().or_else(|| take_broken(stream_error)) {
                    broken = Some(e);
                    break;
                }
                blocks.stats.stopped_early = Some(format!(
                    "{}: the capture ends inside a record after packet {} (cut short); everything before it was read",
                    name.display(),
                    blocks.stats.packets
                ));
                break;
            }
            Err(e) => {
                if blocks.stats.packets == 0 {
                    return Err(not_a_capture(name, format!("{e:?}")));
                }
                blocks.stats.stopped_early = Some(format!(
                    "{}: unreadable record after packet {}: {e:?}; everything before it was read",
                    name.display(),
                    blocks.stats.packets
                ));
                break;
            }
        }
    }
    blocks.layers.finish(&mut blocks.stats, on_item);
    let mut stats = blocks.stats;
    stats.incomplete_fragments += blocks.layers.incomplete_datagrams();
    if let Some(e) = broken.take() {
        stats.stopped_early = Some(format!("{}: {e} after packet {}; everything before it was read", name.display(), stats.packets));
    }
    Ok(stats)
}

/// Makes room for a record larger than the buffer, up to [`MAX_RECORD_BYTES`]; `Some(why)` when
/// reading has to stop there.
fn grow_buffer(pcap: &mut dyn PcapReaderIterator, name: &Path, packets: u64) -> Option<String> {
    let grown = pcap.data().len().max(1 << 20) * 2;
    if grown > MAX_RECORD_BYTES * 2 || !pcap.grow(grown) {
        return Some(format!(
            "{}: a record after packet {} is larger than {} MiB",
            name.display(),
            packets,
            MAX_RECORD_BYTES >> 20
        ));
    }
    if let Err(e) = pcap.refill() {
        return Some(format!("{}: {e:?} after packet {}", name.display(), packets));
    }
    None
}

/// The capture's blocks as they are read: what each packet's link and clock are, and what the
/// packets held so far.
struct Blocks {
    stats: CaptureStats,
    layers: Layers,
    /// Per pcapng interface: link type, timestamp resolution (units per second) and offset.
    interfaces: Vec<(Linktype, u64, i64)>,
    /// A legacy pcap's link type and timestamp resolution.
    legacy: Option<(Linktype, u64)>,
}

impl Blocks {
    fn new(tcp: bool) -> Self {
        Blocks {
            stats: CaptureStats::default(),
            layers: Layers::new(tcp),
            interfaces: Vec::new(),
            legacy: None,
        }
    }

    fn take(&mut self, block: PcapBlockOwned, on_item: &mut impl FnMut(CaptureItem)) {
        match block {
            PcapBlockOwned::LegacyHeader(h) => {
                let per_s = if h.is_nanosecond_precision() { 1_000_000_000 } else { 1_000_000 };
                self.legacy = Some((h.network, per_s));
            }
            PcapBlockOwned::Legacy(b) => {
                self.stats.packets += 1;
                let (link, per_s) = self.legacy.unwrap_or((Linktype::ETHERNET, 1_000_000));
                let time_us = b.ts_sec as i64 * 1_000_000 + (b.ts_usec as i64 * 1_000_000) / per_s as i64;
                self.layers.frame(link, UtcTime(time_us), b.data, &mut self.stats, on_item);
            }
            PcapBlockOwned::NG(Block::SectionHeader(_)) => self.interfaces.clear(),
            PcapBlockOwned::NG(Block::InterfaceDescription(idb)) => {
                let per_s = idb.ts_resolution().unwrap_or(1_000_000).max(1);
                self.interfaces.push((idb.linktype, per_s, idb.ts_offset()));
            }
            PcapBlockOwned::NG(Block::EnhancedPacket(epb)) => {
                self.stats.packets += 1;
                let (link, per_s, offset_s) = self.interfaces.get(epb.if_id as usize).copied().unwrap_or((Linktype::ETHERNET, 1_000_000, 0));
                let ticks = ((epb.ts_high as u64) << 32) | epb.ts_low as u64;
                let time_us = offset_s * 1_000_000 + (ticks as i128 * 1_000_000 / per_s as i128) as i64;
                self.layers.frame(link, UtcTime(time_us), epb.data, &mut self.stats, on_item);
            }
            PcapBlockOwned::NG(Block::SimplePacket(spb)) => {
                self.stats.packets += 1;
                // A simple packet has no time: it takes the latest one seen.
                let link = self.interfaces.first().map(|i| i.0).unwrap_or(Linktype::ETHERNET);
                let t = self.layers.latest();
                self.layers.frame(link, t, spb.data, &mut self.stats, on_item);
            }
            PcapBlockOwned::NG(_) => {}
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use etherparse::PacketBuilder;

    /// A legacy little-endian pcap with Ethernet frames.
    pub(super) fn pcap_file(frames: &[(f64, Vec<u8>)]) -> Vec<u8> {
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
