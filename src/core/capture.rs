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
//! reports where it stopped in [`CaptureStats::stopped_early`]; a damaged record in the middle
//! is skipped to the next whole one (`resync`) and named, by byte and packet, in
//! [`CaptureStats::first_damage`]; a file that is not a capture at all is an error naming the
//! file. Fragments that never complete are dropped after
//! [`FRAGMENT_TIMEOUT_S`] so that memory stays bounded on a long or damaged capture; TCP flows
//! are bounded likewise ([`MAX_TCP_FLOWS`] flows, [`MAX_TCP_BUFFERED_BYTES`] out of order each,
//! gaps skipped after [`TCP_HOLE_TIMEOUT_S`]).
//!
//! Parsing of the container is `pcap-parser` (pcap and pcapng, both byte orders, nanosecond
//! and custom timestamp resolutions); the packet layers and the fragment pool are `etherparse`.

mod layers;
mod resync;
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
    /// Link types other than Ethernet, Linux cooked (v1 and v2) and raw IP, with their record counts.
    pub unknown_link_records: u64,
    /// Where and why reading stopped before the end of the file, if it did.
    pub stopped_early: Option<String>,
    /// Damaged records skipped: reading went on at the next record that looked whole.
    pub damaged_records: u64,
    /// Bytes skipped over them.
    pub skipped_bytes: u64,
    /// The first [`QUOTED_DAMAGE`] of them, as `byte offset N after packet P: why (B bytes skipped)`.
    pub first_damage: Vec<String>,
}

/// Damaged records named in [`CaptureStats::first_damage`] (the rest are counted).
pub const QUOTED_DAMAGE: usize = 5;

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
    let packets = |blocks: &Blocks| blocks.stats.packets;
    loop {
        match pcap.next() {
            Ok((offset, block)) => {
                // a legacy record's length is not checked by the parser: a damaged one reads on
                // out of step, packets made of the bytes between
                if blocks.implausible(&block) {
                    let stop = format!("an implausible record at byte {} after packet {}", pcap.consumed(), packets(&blocks));
                    if !skip_or_stop(pcap, &mut blocks, name, "an implausible record header", &stop) {
                        break;
                    }
                    continue;
                }
                blocks.take(block, on_item);
                pcap.consume(offset);
            }
            Err(PcapError::Eof) => break,
            Err(PcapError::Incomplete(_)) => {
                if let Err(e) = pcap.refill() {
                    let why = format!(
                        "{}: reading stopped after {} packets: {e:?} (the file or its gzip stream is cut short)",
                        name.display(),
                        packets(&blocks)
                    );
                    blocks.stats.stopped_early = Some(why);
                    break;
                }
            }
            Err(PcapError::BufferTooSmall) => {
                if let Some(why) = grow_buffer(pcap, name, packets(&blocks))
                    && !skip_damage(pcap, &mut blocks, "a record header claims more than the reader takes")
                {
                    blocks.stats.stopped_early = Some(why);
                    break;
                }
            }
            Err(PcapError::UnexpectedEof) => {
                broken = broken.or_else(|| take_broken(stream_error));
                // the end, reached while skipping damage (the reader's own end test wants a
                // refill), or where the gzip stream broke
                if pcap.data().is_empty() || broken.is_some() {
                    break;
                }
                // a header claiming more than is left, with whole records after it, is damage
                let stop = format!("the capture ends inside a record after packet {} (cut short)", packets(&blocks));
                if !skip_or_stop(pcap, &mut blocks, name, "a record header claims more bytes than follow", &stop) {
                    break;
                }
            }
            Err(e) => {
                if packets(&blocks) == 0 {
                    return Err(not_a_capture(name, format!("{e:?}")));
                }
                let stop = format!(
                    "an unreadable record at byte {} after packet {}, and no whole record after it",
                    pcap.consumed(),
                    packets(&blocks)
                );
                if !skip_or_stop(pcap, &mut blocks, name, "an unreadable record header", &stop) {
                    break;
                }
            }
        }
    }
    // a gzip stream that broke off is the reason, whichever way reading ended
    Ok(finish(blocks, broken.or_else(|| take_broken(stream_error)), name, on_item))
}

/// The capture's figures once reading ended: fragments never completed counted, and a broken
/// gzip stream named as where it stopped.
fn finish(mut blocks: Blocks, broken: Option<String>, name: &Path, on_item: &mut impl FnMut(CaptureItem)) -> CaptureStats {
    blocks.layers.finish(&mut blocks.stats, on_item);
    let mut stats = blocks.stats;
    stats.incomplete_fragments += blocks.layers.incomplete_datagrams();
    if let Some(e) = broken {
        stats.stopped_early = Some(format!("{}: {e} after packet {}; everything before it was read", name.display(), stats.packets));
    }
    stats
}

/// [`skip_damage`], or else the reading stops there, for the reason `stop`.
fn skip_or_stop(pcap: &mut dyn PcapReaderIterator, blocks: &mut Blocks, name: &Path, why: &str, stop: &str) -> bool {
    let skipped = skip_damage(pcap, blocks, why);
    if !skipped {
        blocks.stats.stopped_early = Some(format!("{}: {stop}; everything before it was read", name.display()));
    }
    skipped
}

/// After a damaged record at the reader's position, moves the reader on to the next record that
/// looks whole ([`resync`]) and counts what was skipped; false when there is none before the end
/// (then nothing is consumed that a message should not point at).
fn skip_damage(pcap: &mut dyn PcapReaderIterator, blocks: &mut Blocks, why: &str) -> bool {
    let Some(format) = blocks.format else { return false };
    let start = pcap.consumed();
    let mut from = 1;
    loop {
        let exhausted = pcap.reader_exhausted();
        match resync::next_record(pcap.data(), from, &format, exhausted) {
            resync::Search::Found(at) => {
                pcap.consume(at);
                let skipped = pcap.consumed() - start;
                let stats = &mut blocks.stats;
                stats.damaged_records += 1;
                stats.skipped_bytes += skipped as u64;
                if stats.first_damage.len() < QUOTED_DAMAGE {
                    stats
                        .first_damage
                        .push(format!("byte {start} after packet {}: {why} ({skipped} bytes skipped)", stats.packets));
                }
                return true;
            }
            resync::Search::NotFound => return false,
            resync::Search::More { from: at, needed } => {
                pcap.consume(at);
                from = 0;
                if needed > pcap.data().len() && needed <= MAX_RECORD_BYTES * 2 + 64 {
                    pcap.grow(needed.max(pcap.data().len() * 2));
                }
                let before = pcap.data().len();
                if pcap.refill().is_err() || (pcap.data().len() == before && !pcap.reader_exhausted()) {
                    return false;
                }
            }
        }
    }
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
    /// What the records look like, for finding the next after a damaged one.
    format: Option<resync::Format>,
}

impl Blocks {
    fn new(tcp: bool) -> Self {
        Blocks {
            stats: CaptureStats::default(),
            layers: Layers::new(tcp),
            interfaces: Vec::new(),
            legacy: None,
            format: None,
        }
    }

    /// A legacy record whose header makes no sense ([`resync::plausible_legacy`]).
    fn implausible(&self, block: &PcapBlockOwned) -> bool {
        match (block, self.format) {
            (PcapBlockOwned::Legacy(b), Some(resync::Format::Legacy { fraction_per_s, snaplen, .. })) => {
                !resync::plausible_legacy(b.ts_usec, b.caplen, b.origlen, fraction_per_s, snaplen)
            }
            _ => false,
        }
    }

    fn take(&mut self, block: PcapBlockOwned, on_item: &mut impl FnMut(CaptureItem)) {
        match block {
            PcapBlockOwned::LegacyHeader(h) => {
                let per_s = if h.is_nanosecond_precision() { 1_000_000_000 } else { 1_000_000 };
                self.legacy = Some((h.network, per_s));
                self.format = Some(resync::Format::Legacy {
                    big_endian: h.is_bigendian(),
                    fraction_per_s: per_s as u32,
                    snaplen: h.snaplen,
                    modified: h.is_modified_format(),
                });
            }
            PcapBlockOwned::Legacy(b) => {
                self.stats.packets += 1;
                let (link, per_s) = self.legacy.unwrap_or((Linktype::ETHERNET, 1_000_000));
                let time_us = b.ts_sec as i64 * 1_000_000 + (b.ts_usec as i64 * 1_000_000) / per_s as i64;
                self.layers.frame(link, UtcTime(time_us), b.data, &mut self.stats, on_item);
            }
            PcapBlockOwned::NG(Block::SectionHeader(shb)) => {
                self.interfaces.clear();
                self.format = Some(resync::Format::Ng { big_endian: shb.big_endian() });
            }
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
mod tests;
