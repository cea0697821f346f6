//! NMEA 0183 lines from the TCP byte streams of a capture (an MFD or a multiplexer serving
//! NMEA on a TCP port).
//!
//! [`TcpLines`] keeps one line buffer per flow and joins lines split across segments; CR, LF or
//! both end a line, blank lines are skipped. Only lines that look like NMEA are taken: those
//! starting (after spaces) with `$`, `!` or `\` (a TAG block), at most [`MAX_TCP_LINE_BYTES`]
//! long; every other line of a stream (JSON, HTTP, binary) is passed over unread. Each line is
//! handed on at the capture time of the chunk that completed it. What a line holds is the
//! caller's to decide (`pcap.rs` takes it as it takes a line of a UDP datagram).
//!
//! A hole in a stream (bytes the capture never saw, [`crate::core::capture::TcpHole`]) cuts the
//! line it falls in: the part before it and the part after it are dropped and counted as bad
//! lines, never glued together; the lines after the hole are read as usual.
//!
//! A stream that is not NMEA must not fill the report with bad lines: a flow's bad lines are
//! held until it gives its first good sentence. A flow that carried bytes but never a good
//! sentence is counted in [`ImportReport::tcp_flows_without_nmea`], its rejected NMEA-looking
//! lines in [`ImportReport::tcp_lines_in_flows_without_nmea`], and none of them as bad lines.

use super::{ImportReport, QUOTED_BAD_LINES};
use crate::core::capture::{CaptureItem, TcpHole};
use crate::core::sensors::UtcTime;
use std::collections::BTreeMap;
use std::net::SocketAddr;

/// The longest line taken from a TCP stream (as for live sources); a longer one is dropped.
pub const MAX_TCP_LINE_BYTES: usize = 1024;

type FlowKey = (SocketAddr, SocketAddr);

/// Where a flow's line buffer is in its stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum At {
    /// At the start of a line.
    Start,
    /// In a line that looks like NMEA, kept in the buffer.
    Line,
    /// In a line that does not look like NMEA (or is too long), passed over.
    Skip,
    /// Just after a hole: the next byte says whether a line starts there.
    AfterHole,
    /// In the rest of a line cut by a hole, dropped up to its end.
    CutRest,
}

/// One flow's line buffer and what it has given.
struct FlowLines {
    line: Vec<u8>,
    at: At,
    /// Lines begun in this flow, for naming them.
    line_no: usize,
    good: u64,
    /// Bad lines held back until the flow gives a good sentence: line number and why.
    held: Vec<(usize, String)>,
    held_count: u64,
}

/// The NMEA lines of every TCP flow; `take` is called with each TCP item of the capture.
#[derive(Default)]
pub(super) struct TcpLines {
    flows: BTreeMap<FlowKey, FlowLines>,
}

/// What becomes of a line: `Ok` when it was a sentence, `Err(why)` when not.
pub(super) type LineResult = Result<(), String>;

impl TcpLines {
    /// Takes one TCP item; each complete line goes to `on_line(report, time, line)`.
    pub(super) fn take(&mut self, item: CaptureItem, report: &mut ImportReport, on_line: &mut impl FnMut(&mut ImportReport, UtcTime, &str) -> LineResult) {
        match item {
            CaptureItem::TcpData(c) => {
                let key = (c.source, c.destination);
                let flow = self.flows.entry(key).or_insert_with(FlowLines::new);
                for &b in &c.bytes {
                    flow.byte(b, key, c.time, report, on_line);
                }
            }
            CaptureItem::TcpHole(h) => {
                if report.tcp_holes.len() < QUOTED_BAD_LINES {
                    report.tcp_holes.push(h.clone());
                }
                let key = (h.source, h.destination);
                self.flows.entry(key).or_insert_with(FlowLines::new).hole(&h, report);
            }
            CaptureItem::TcpEnd(e) => {
                if let Some(flow) = self.flows.remove(&(e.source, e.destination)) {
                    flow.end((e.source, e.destination), e.time, report, on_line);
                }
            }
            CaptureItem::Udp(_) => {}
        }
    }

    /// Ends the flows the capture did not end (it ends them all; this is for safety).
    pub(super) fn finish(&mut self, time: UtcTime, report: &mut ImportReport, on_line: &mut impl FnMut(&mut ImportReport, UtcTime, &str) -> LineResult) {
        for (key, flow) in std::mem::take(&mut self.flows) {
            flow.end(key, time, report, on_line);
        }
    }
}

fn looks_like_nmea_start(b: u8) -> bool {
    matches!(b, b'$' | b'!' | b'\\')
}

fn is_line_end(b: u8) -> bool {
    matches!(b, b'\r' | b'\n')
}

impl FlowLines {
    fn new() -> Self {
        FlowLines {
            line: Vec::new(),
            at: At::Start,
            line_no: 0,
            good: 0,
            held: Vec::new(),
            held_count: 0,
        }
    }

    /// One byte of the stream.
    fn byte(
        &mut self,
        b: u8,
        key: FlowKey,
        time: UtcTime,
        report: &mut ImportReport,
        on_line: &mut impl FnMut(&mut ImportReport, UtcTime, &str) -> LineResult,
    ) {
        match self.at {
            At::Start | At::AfterHole if is_line_end(b) => self.at = At::Start,
            At::Start if b == b' ' || b == b'\t' => {}
            At::Start | At::AfterHole if looks_like_nmea_start(b) => {
                self.line_no += 1;
                self.line.clear();
                self.line.push(b);
                self.at = At::Line;
            }
            At::Start => {
                self.line_no += 1;
                self.at = At::Skip;
            }
            At::AfterHole => {
                self.line_no += 1;
                self.at = At::CutRest;
            }
            At::Line if is_line_end(b) => {
                self.at = At::Start;
                self.complete(key, time, report, on_line);
            }
            At::Line => {
                self.line.push(b);
                if self.line.len() > MAX_TCP_LINE_BYTES {
                    self.line.clear();
                    self.at = At::Skip;
                    self.bad(key, time, format!("line longer than {MAX_TCP_LINE_BYTES} bytes, dropped"), report);
                }
            }
            At::Skip if is_line_end(b) => self.at = At::Start,
            At::Skip => {}
            At::CutRest if is_line_end(b) => {
                self.at = At::Start;
                self.bad(key, time, "the rest of a line cut by a hole in the stream".into(), report);
            }
            At::CutRest => {}
        }
    }

    /// A line has ended: handed on, and its verdict kept.
    fn complete(&mut self, key: FlowKey, time: UtcTime, report: &mut ImportReport, on_line: &mut impl FnMut(&mut ImportReport, UtcTime, &str) -> LineResult) {
        let text = String::from_utf8_lossy(&self.line).into_owned();
        self.line.clear();
        match on_line(report, time, text.trim()) {
            Ok(()) => {
                self.good += 1;
                if self.good == 1 {
                    self.release_held(report);
                }
            }
            Err(why) => self.bad(key, time, why, report),
        }
    }

    /// The bytes of a hole: the line it falls in is cut.
    fn hole(&mut self, h: &TcpHole, report: &mut ImportReport) {
        let key = (h.source, h.destination);
        match self.at {
            At::Line => {
                let start: String = String::from_utf8_lossy(&self.line).chars().take(40).collect();
                self.line.clear();
                let why = format!("line cut by a hole of {} bytes in the stream: '{start}'", h.bytes);
                self.bad(key, h.time, why, report);
                self.at = At::AfterHole;
            }
            At::CutRest => {}
            At::Start | At::Skip | At::AfterHole => self.at = At::AfterHole,
        }
    }

    /// The flow has ended: a last line without its line ending is taken as it is; the flow is
    /// counted with or without NMEA.
    fn end(mut self, key: FlowKey, time: UtcTime, report: &mut ImportReport, on_line: &mut impl FnMut(&mut ImportReport, UtcTime, &str) -> LineResult) {
        match self.at {
            At::Line => self.complete(key, time, report, on_line),
            At::CutRest => self.bad(key, time, "the rest of a line cut by a hole in the stream".into(), report),
            _ => {}
        }
        if self.good > 0 {
            report.tcp_nmea_flows += 1;
        } else {
            report.tcp_flows_without_nmea += 1;
            report.tcp_lines_in_flows_without_nmea += self.held_count;
        }
    }

    /// A bad line: reported at once when the flow has given a good sentence, held back otherwise.
    fn bad(&mut self, key: FlowKey, time: UtcTime, why: String, report: &mut ImportReport) {
        let why = format!("TCP {} → {} at {time}: {why}", key.0, key.1);
        if self.good > 0 {
            report.bad(self.line_no, why);
            return;
        }
        self.held_count += 1;
        if self.held.len() < QUOTED_BAD_LINES {
            self.held.push((self.line_no, why));
        }
    }

    /// The flow speaks NMEA after all: its held bad lines are bad lines.
    fn release_held(&mut self, report: &mut ImportReport) {
        let quoted = self.held.len() as u64;
        for (line_no, why) in self.held.drain(..) {
            report.bad(line_no, why);
        }
        report.bad_lines += self.held_count - quoted;
        self.held_count = 0;
    }
}
