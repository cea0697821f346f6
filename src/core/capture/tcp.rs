//! TCP streams rebuilt from a capture's segments: each flow (one direction of a connection,
//! source ip:port → destination ip:port) becomes the in-order byte stream its receiver read.
//!
//! [`TcpFlows`] takes decoded segments (the parent's `layers` decodes Ethernet/IP/TCP and
//! reassembles IP fragments first) and hands the stream on as [`CaptureItem::TcpData`] chunks,
//! each at the capture time of the segment that made its bytes readable in order, with
//! [`CaptureItem::TcpHole`] where bytes never came and [`CaptureItem::TcpEnd`] when a flow ends.
//! What the bytes mean (NMEA lines, anything else) is the caller's; nothing here looks inside.
//!
//! How a flow is followed:
//! - **Start.** A SYN gives the initial sequence number; the stream starts one after it. A
//!   capture that starts mid-connection starts the flow at the first segment seen (data or
//!   ACK). A SYN with another sequence number on a known flow is a new connection: the old one
//!   is ended first.
//! - **Order.** Sequence numbers are compared modulo 2³² relative to the next byte expected, so
//!   wraparound needs nothing special; stream offsets are kept in 64 bits.
//! - **Retransmissions.** Bytes before the next one expected were delivered already and are
//!   dropped, also when a segment only partly overlaps ([`TcpStats::retransmitted_bytes`]).
//! - **Out of order.** A segment ahead of the next byte is kept until the gap before it fills,
//!   at most [`MAX_TCP_BUFFERED_BYTES`] per flow (each kept segment counts
//!   [`SEGMENT_OVERHEAD_BYTES`] more for its bookkeeping). A segment more than that ahead is
//!   out of window and dropped, unless the flow has made no progress for
//!   [`TCP_HOLE_TIMEOUT_S`]: then the stream jumps to it (a hole).
//! - **Holes.** A gap is given up and skipped, counted with its size, when the segment after
//!   it has waited [`TCP_HOLE_TIMEOUT_S`], when the buffer is full, on RST, and when the flow
//!   ends (idle, evicted, end of capture). The bytes after the hole keep the time they came
//!   (never earlier than the bytes before them): the receiver had them then, only the capture
//!   missed the gap. The hole is handed on with the time the first segment past it was seen.
//! - **End.** FIN ends a flow once every byte before it is delivered; RST ends it at once.
//!   An ended flow is kept (late retransmissions are dropped against it) until it has been
//!   idle [`TCP_FLOW_IDLE_S`]; an open flow idle that long is ended too, and restarts as a
//!   mid-stream flow if it speaks again.
//! - **Memory.** At most [`MAX_TCP_FLOWS`] flows are followed at once; a new flow beyond that
//!   ends the flow idle longest ([`TcpStats::evicted_flows`]). So the reassembler holds at most
//!   about `MAX_TCP_FLOWS × (MAX_TCP_BUFFERED_BYTES + one segment)`.
//!
//! Not done: TCP checksums are not checked (captures of the recording host's own traffic carry
//! offloaded, unfilled checksums), urgent data and options are ignored, and the two directions
//! of a connection are followed independently.

use super::CaptureItem;
use crate::core::sensors::UtcTime;
use std::collections::BTreeMap;
use std::net::SocketAddr;

/// Bytes kept out of order per flow, waiting for a gap to fill.
pub const MAX_TCP_BUFFERED_BYTES: usize = 64 << 10;
/// What each kept out-of-order segment costs beyond its bytes, against the budget.
pub const SEGMENT_OVERHEAD_BYTES: usize = 64;
/// Flows followed at once.
pub const MAX_TCP_FLOWS: usize = 256;
/// A gap whose following segment has waited this long is skipped as a hole.
pub const TCP_HOLE_TIMEOUT_S: f64 = 5.0;
/// A flow with no segment for this long is ended and forgotten.
pub const TCP_FLOW_IDLE_S: f64 = 60.0;
/// How often the flows are looked over for timed-out holes and idle flows.
const TCP_SWEEP_INTERVAL_S: f64 = 1.0;

/// A chunk of a TCP flow's byte stream, in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TcpChunk {
    /// Capture time of the segment that made these bytes readable in order. After a hole that
    /// was given up, bytes are readable from when they came (never earlier than the bytes
    /// before them), not from when the hole was given up.
    pub time: UtcTime,
    pub source: SocketAddr,
    pub destination: SocketAddr,
    pub bytes: Vec<u8>,
}

/// Bytes of a flow that never came and were skipped; the next chunk follows the gap. It is
/// handed on when the gap is given up, which may be [`TCP_HOLE_TIMEOUT_S`] later than `time`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TcpHole {
    /// Where the hole lies in the capture: the time of the first segment seen past the gap.
    pub time: UtcTime,
    pub source: SocketAddr,
    pub destination: SocketAddr,
    /// Size of the gap in bytes.
    pub bytes: u64,
}

/// The end of a flow that delivered bytes or holes: FIN, RST, idle, evicted or end of capture.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TcpEnd {
    pub time: UtcTime,
    pub source: SocketAddr,
    pub destination: SocketAddr,
}

/// What the capture's TCP segments held.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TcpStats {
    /// TCP segments decoded (after IP fragment reassembly).
    pub segments: u64,
    /// Flows (one direction of a connection) followed, with or without data.
    pub flows: u64,
    /// Stream bytes delivered in order.
    pub bytes_delivered: u64,
    /// Segments with bytes already delivered, and those bytes (dropped).
    pub retransmitted_segments: u64,
    pub retransmitted_bytes: u64,
    /// Segments that came ahead of a gap and were kept for later.
    pub out_of_order_segments: u64,
    /// Segments too far ahead to keep, or after the flow's end, dropped.
    pub out_of_window_segments: u64,
    /// Gaps skipped, and their bytes.
    pub holes: u64,
    pub hole_bytes: u64,
    /// Of those gaps, the ones skipped because the flow's buffer was full.
    pub holes_for_memory: u64,
    /// Flows ended early because [`MAX_TCP_FLOWS`] were open.
    pub evicted_flows: u64,
}

/// One decoded TCP segment.
#[derive(Debug, Clone, Copy)]
pub(super) struct Segment<'a> {
    pub time: UtcTime,
    pub source: SocketAddr,
    pub destination: SocketAddr,
    pub seq: u32,
    pub syn: bool,
    pub fin: bool,
    pub rst: bool,
    pub payload: &'a [u8],
}

type FlowKey = (SocketAddr, SocketAddr);

/// Every flow being followed.
#[derive(Default)]
pub(super) struct TcpFlows {
    flows: BTreeMap<FlowKey, Flow>,
    last_sweep: Option<UtcTime>,
}

/// A kept out-of-order segment.
struct Pending {
    bytes: Vec<u8>,
    arrived: UtcTime,
}

/// One direction of a connection.
struct Flow {
    /// Sequence number of stream offset 0.
    base: u32,
    /// Stream offset of the next byte to deliver.
    next: u64,
    /// Stream offset of the FIN, once seen.
    fin_at: Option<u64>,
    ended: bool,
    pending: BTreeMap<u64, Pending>,
    /// Bytes kept in `pending`, with [`SEGMENT_OVERHEAD_BYTES`] each.
    pending_cost: usize,
    last_seen: UtcTime,
    last_progress: UtcTime,
    /// When the last byte delivered became readable: later bytes are never earlier.
    readable_at: UtcTime,
    /// Whether a chunk or hole was handed on (so that its end is too).
    spoke: bool,
}

/// `now − since` in seconds, without overflow on absurd capture times.
fn waited_s(now: UtcTime, since: UtcTime) -> f64 {
    now.0.saturating_sub(since.0) as f64 * 1e-6
}

/// Hands a flow's output on in stream order: bytes of one time gathered into one chunk, flushed
/// before bytes of another time, a hole or the end.
struct Emit<'o, F: FnMut(CaptureItem)> {
    key: FlowKey,
    /// The capture time being handled (a segment's, a sweep's, the end's).
    now: UtcTime,
    chunk_time: UtcTime,
    bytes: Vec<u8>,
    out: &'o mut F,
}

impl<'o, F: FnMut(CaptureItem)> Emit<'o, F> {
    fn new(key: FlowKey, now: UtcTime, out: &'o mut F) -> Self {
        Emit {
            key,
            now,
            chunk_time: now,
            bytes: Vec::new(),
            out,
        }
    }
    fn data(&mut self, bytes: &[u8], time: UtcTime) {
        if time != self.chunk_time {
            self.flush();
            self.chunk_time = time;
        }
        self.bytes.extend_from_slice(bytes);
    }
    fn flush(&mut self) {
        if !self.bytes.is_empty() {
            (self.out)(CaptureItem::TcpData(TcpChunk {
                time: self.chunk_time,
                source: self.key.0,
                destination: self.key.1,
                bytes: std::mem::take(&mut self.bytes),
            }));
        }
    }
    fn hole(&mut self, bytes: u64, time: UtcTime) {
        self.flush();
        (self.out)(CaptureItem::TcpHole(TcpHole {
            time,
            source: self.key.0,
            destination: self.key.1,
            bytes,
        }));
    }
    fn end(&mut self) {
        self.flush();
        (self.out)(CaptureItem::TcpEnd(TcpEnd {
            time: self.now,
            source: self.key.0,
            destination: self.key.1,
        }));
    }
}

impl TcpFlows {
    /// Takes one segment: what it makes readable is handed to `out`.
    pub(super) fn segment(&mut self, seg: Segment, stats: &mut TcpStats, out: &mut impl FnMut(CaptureItem)) {
        stats.segments += 1;
        self.sweep(seg.time, stats, out);
        let key = (seg.source, seg.destination);
        let mut emit = Emit::new(key, seg.time, out);
        // Sequence number of the first payload byte, and the flow's base if it starts here.
        let data_seq = seg.seq.wrapping_add(seg.syn as u32);
        let restart = seg.syn && self.flows.get(&key).is_some_and(|f| f.base != data_seq);
        if restart {
            if let Some(mut old) = self.flows.remove(&key) {
                old.finish(&mut emit, stats);
            }
        }
        if !self.flows.contains_key(&key) {
            if seg.rst && !seg.syn {
                return; // a reset of a flow never seen: nothing to follow
            }
            self.make_room(seg.time, stats, &mut *emit.out);
            stats.flows += 1;
            self.flows.insert(key, Flow::new(data_seq, seg.time));
        }
        if let Some(flow) = self.flows.get_mut(&key) {
            flow.take(&seg, data_seq, &mut emit, stats);
            emit.flush();
        }
    }

    /// Ends every flow (end of capture): holes skipped, kept bytes delivered, at `now`.
    pub(super) fn finish(&mut self, now: UtcTime, stats: &mut TcpStats, out: &mut impl FnMut(CaptureItem)) {
        for (key, mut flow) in std::mem::take(&mut self.flows) {
            let mut emit = Emit::new(key, now.max(flow.last_seen), out);
            flow.finish(&mut emit, stats);
        }
    }

    /// Now and then: skips holes that have waited too long and ends idle flows.
    pub(super) fn sweep(&mut self, now: UtcTime, stats: &mut TcpStats, out: &mut impl FnMut(CaptureItem)) {
        if self.last_sweep.is_some_and(|t| (0.0..TCP_SWEEP_INTERVAL_S).contains(&waited_s(now, t))) {
            return;
        }
        self.last_sweep = Some(now);
        let mut idle = Vec::new();
        for (key, flow) in self.flows.iter_mut() {
            let mut emit = Emit::new(*key, now, out);
            if waited_s(now, flow.last_seen) > TCP_FLOW_IDLE_S {
                flow.finish(&mut emit, stats);
                idle.push(*key);
            } else {
                flow.skip_timed_out(&mut emit, stats);
                emit.flush();
            }
        }
        for key in idle {
            self.flows.remove(&key);
        }
    }

    /// Ends the flow idle longest when [`MAX_TCP_FLOWS`] are open.
    fn make_room(&mut self, now: UtcTime, stats: &mut TcpStats, out: &mut impl FnMut(CaptureItem)) {
        if self.flows.len() < MAX_TCP_FLOWS {
            return;
        }
        let Some(key) = self.flows.iter().min_by_key(|(_, f)| f.last_seen).map(|(k, _)| *k) else {
            return;
        };
        if let Some(mut flow) = self.flows.remove(&key) {
            stats.evicted_flows += 1;
            let mut emit = Emit::new(key, now, out);
            flow.finish(&mut emit, stats);
        }
    }

    /// Flows followed now.
    #[cfg(test)]
    pub(super) fn open_flows(&self) -> usize {
        self.flows.len()
    }

    /// Out-of-order bytes kept now, in all flows, with their bookkeeping.
    #[cfg(test)]
    pub(super) fn buffered_cost(&self) -> usize {
        self.flows.values().map(|f| f.pending_cost).sum()
    }
}

impl Flow {
    fn new(base: u32, time: UtcTime) -> Self {
        Flow {
            base,
            next: 0,
            fin_at: None,
            ended: false,
            pending: BTreeMap::new(),
            pending_cost: 0,
            last_seen: time,
            last_progress: time,
            readable_at: time,
            spoke: false,
        }
    }

    /// The stream offset of sequence number `seq`: the one nearest the next byte expected
    /// (modulo 2³²), negative when before the start.
    fn offset_of(&self, seq: u32) -> i64 {
        let next_seq = self.base.wrapping_add(self.next as u32);
        self.next as i64 + seq.wrapping_sub(next_seq) as i32 as i64
    }

    /// One segment of this flow.
    fn take(&mut self, seg: &Segment, data_seq: u32, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        self.last_seen = self.last_seen.max(seg.time);
        let offset = self.offset_of(data_seq);
        let end = offset + seg.payload.len() as i64;
        if self.ended {
            if !seg.payload.is_empty() {
                self.dropped_late(offset, end, stats);
            }
            return;
        }
        if seg.fin && end >= self.next as i64 {
            self.fin_at = Some(end as u64);
        }
        if !seg.payload.is_empty() {
            self.data(offset, seg.payload, seg.time, emit, stats);
        }
        if seg.rst {
            self.finish(emit, stats);
            return;
        }
        self.skip_timed_out(emit, stats);
        self.end_at_fin(emit);
    }

    /// A segment after the flow's end: a retransmission when it lies before it.
    fn dropped_late(&mut self, offset: i64, end: i64, stats: &mut TcpStats) {
        if end <= self.next as i64 {
            stats.retransmitted_segments += 1;
            stats.retransmitted_bytes += (end - offset) as u64;
        } else {
            stats.out_of_window_segments += 1;
        }
    }

    /// Payload at stream offset `offset`: delivered, trimmed, kept or dropped.
    fn data(&mut self, offset: i64, payload: &[u8], time: UtcTime, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        let next = self.next as i64;
        let end = offset + payload.len() as i64;
        if end <= next {
            stats.retransmitted_segments += 1;
            stats.retransmitted_bytes += payload.len() as u64;
            return;
        }
        if offset <= next {
            let already = (next - offset) as usize;
            if already > 0 {
                stats.retransmitted_segments += 1;
                stats.retransmitted_bytes += already as u64;
            }
            self.deliver(&payload[already..], time, emit, stats);
            self.drain(Some(time), emit, stats);
            return;
        }
        let ahead = (offset - next) as u64;
        if ahead > MAX_TCP_BUFFERED_BYTES as u64 {
            if waited_s(time, self.last_progress) <= TCP_HOLE_TIMEOUT_S {
                stats.out_of_window_segments += 1;
                return;
            }
            // Stalled with data far ahead: the capture lost more than a window. Jump to it.
            self.skip_all_pending(emit, stats);
            if offset as u64 > self.next {
                self.skip_hole(offset as u64 - self.next, time, emit, stats);
            }
            self.data(offset, payload, time, emit, stats);
            return;
        }
        self.keep(offset as u64, payload, time, stats);
        while self.pending_cost > MAX_TCP_BUFFERED_BYTES {
            stats.holes_for_memory += 1;
            self.skip_first_hole(emit, stats);
        }
    }

    /// Hands on bytes that follow on, readable at `time` (or when the bytes before them were).
    fn deliver(&mut self, bytes: &[u8], time: UtcTime, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        if bytes.is_empty() {
            return;
        }
        self.readable_at = self.readable_at.max(time);
        emit.data(bytes, self.readable_at);
        self.next += bytes.len() as u64;
        self.last_progress = self.last_progress.max(emit.now);
        stats.bytes_delivered += bytes.len() as u64;
        self.spoke = true;
    }

    /// Keeps an out-of-order segment; of two starting at one offset, the longer.
    fn keep(&mut self, offset: u64, payload: &[u8], time: UtcTime, stats: &mut TcpStats) {
        stats.out_of_order_segments += 1;
        if let Some(old) = self.pending.get(&offset) {
            if old.bytes.len() >= payload.len() {
                stats.retransmitted_segments += 1;
                stats.retransmitted_bytes += payload.len() as u64;
                return;
            }
            self.pending_cost -= old.bytes.len() + SEGMENT_OVERHEAD_BYTES;
        }
        self.pending_cost += payload.len() + SEGMENT_OVERHEAD_BYTES;
        self.pending.insert(
            offset,
            Pending {
                bytes: payload.to_vec(),
                arrived: time,
            },
        );
    }

    /// Delivers kept segments that now follow on, dropping what was delivered already. They are
    /// readable at `filled` (the segment that filled the gap) or, after a hole, when they came.
    fn drain(&mut self, filled: Option<UtcTime>, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        while let Some(entry) = self.pending.first_entry() {
            let offset = *entry.key();
            if offset > self.next {
                break;
            }
            let p = entry.remove();
            self.pending_cost -= p.bytes.len() + SEGMENT_OVERHEAD_BYTES;
            let already = (self.next - offset) as usize;
            if already >= p.bytes.len() {
                stats.retransmitted_segments += 1;
                stats.retransmitted_bytes += p.bytes.len() as u64;
                continue;
            }
            if already > 0 {
                stats.retransmitted_segments += 1;
                stats.retransmitted_bytes += already as u64;
            }
            let time = filled.map_or(p.arrived, |f| f.max(p.arrived));
            self.deliver(&p.bytes[already..], time, emit, stats);
        }
    }

    /// Gives up `bytes` bytes, the first segment past them seen at `seen`.
    fn skip_hole(&mut self, bytes: u64, seen: UtcTime, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        stats.holes += 1;
        stats.hole_bytes += bytes;
        self.next += bytes;
        self.spoke = true;
        emit.hole(bytes, seen);
    }

    /// Gives up the gap before the first kept segment, and delivers what follows it.
    fn skip_first_hole(&mut self, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        let Some(first) = self.pending.keys().next().copied() else { return };
        if first > self.next {
            let seen = self.pending.values().map(|p| p.arrived).min().unwrap_or(emit.now);
            self.skip_hole(first - self.next, seen, emit, stats);
        }
        self.drain(None, emit, stats);
    }

    /// Skips gaps, first to last, while a segment kept behind them has waited more than
    /// [`TCP_HOLE_TIMEOUT_S`].
    fn skip_timed_out(&mut self, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        while let Some(oldest) = self.pending.values().map(|p| p.arrived).min() {
            if waited_s(emit.now, oldest) <= TCP_HOLE_TIMEOUT_S {
                break;
            }
            self.skip_first_hole(emit, stats);
        }
    }

    fn skip_all_pending(&mut self, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        while !self.pending.is_empty() {
            self.skip_first_hole(emit, stats);
        }
    }

    /// Ends the flow when every byte before its FIN is delivered.
    fn end_at_fin(&mut self, emit: &mut Emit<impl FnMut(CaptureItem)>) {
        if self.fin_at.is_some_and(|f| f <= self.next) {
            self.ended = true;
            self.pending.clear();
            self.pending_cost = 0;
            if self.spoke {
                emit.end();
            }
        }
    }

    /// Ends the flow now: every gap skipped (up to the FIN, when one was seen), everything kept
    /// delivered, and the end handed on.
    fn finish(&mut self, emit: &mut Emit<impl FnMut(CaptureItem)>, stats: &mut TcpStats) {
        if self.ended {
            return;
        }
        self.skip_all_pending(emit, stats);
        if let Some(fin) = self.fin_at.filter(|f| *f > self.next) {
            let seen = self.last_seen;
            self.skip_hole(fin - self.next, seen, emit, stats);
        }
        self.ended = true;
        if self.spoke {
            emit.end();
        }
    }
}

#[cfg(test)]
mod tests;
