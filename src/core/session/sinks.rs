//! The voyage recorder as a session's sink: what the engine made of each event, in the voyage
//! database.
//!
//! [`RecorderSink`] decides *what* to record — the raw input, a navigation sample each second
//! (whatever the position source, so dead reckoning and radar fixes are kept too), each
//! route-monitor step, every alert change with own ship's position, the commands, the truth,
//! the injected faults and the radar frames — and the store's [`Recorder`] *how*.

use super::Sink;
use crate::core::engine::{Changes, PositionSource};
use crate::core::fix::Frame;
use crate::core::nmea::{NmeaData, parse_line};
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use crate::core::truth::{DrillFault, TruthSample};
use crate::core::voyage::{Recorder, VoyageDb};

/// When a navigation sample is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NavSampling {
    /// Once a second of voyage time, whatever the position source (a drill, a recording).
    EverySecond,
    /// At each RMC while the position is GNSS's (a reference voyage for the library).
    AtEachGnssFix,
}

/// Records a session into a voyage.
pub struct RecorderSink {
    recorder: Recorder<VoyageDb>,
    /// Records the raw input (events, commands) and the truth too; a replay's scratch record and
    /// a library's reference voyage do not.
    input: bool,
    sampling: NavSampling,
    last_nav: Option<UtcTime>,
    last_step: Option<UtcTime>,
}

impl RecorderSink {
    pub fn new(recorder: Recorder<VoyageDb>, sampling: NavSampling) -> Self {
        RecorderSink {
            recorder,
            input: true,
            sampling,
            last_nav: None,
            last_step: None,
        }
    }

    /// Records only what the engine made of the input, not the input itself.
    pub fn without_input(mut self) -> Self {
        self.input = false;
        self
    }

    fn nav_sample(&mut self, ev: &SensorEvent, changes: &Changes<'_>) -> anyhow::Result<()> {
        let Some(time) = changes.time else { return Ok(()) };
        let due = match self.sampling {
            NavSampling::EverySecond => {
                let t = ev.time();
                let due = self.last_nav.is_none_or(|l| t.seconds_since(l) >= 1.0);
                if due {
                    self.last_nav = Some(t);
                }
                due
            }
            NavSampling::AtEachGnssFix => match ev {
                SensorEvent::Nmea { line, .. } => {
                    changes.own_ship.source == PositionSource::Gnss && matches!(parse_line(line).map(|p| p.data), Ok(NmeaData::Fix(f)) if f.sentence == "RMC")
                }
                SensorEvent::Radar(_) => false,
            },
        };
        if due {
            self.recorder.nav_sample(time, changes.own_ship)?;
        }
        Ok(())
    }
}

impl Sink for RecorderSink {
    fn name(&self) -> &'static str {
        "recording"
    }

    fn event(&mut self, ev: &SensorEvent, changes: &Changes<'_>) -> anyhow::Result<()> {
        if self.input {
            self.recorder.event(ev)?;
        }
        self.nav_sample(ev, changes)?;
        if let Some(step) = changes.monitor_step {
            if self.last_step != Some(step.fix.time) {
                self.last_step = Some(step.fix.time);
                self.recorder.monitor_step(step, changes.language)?;
            }
        }
        if !changes.alerts.is_empty() {
            self.recorder.alert_events(changes.alerts, changes.own_ship.position)?;
        }
        Ok(())
    }

    fn command(&mut self, time: UtcTime, c: &Command) -> anyhow::Result<()> {
        if self.input {
            self.recorder.command(time, c)?;
        }
        Ok(())
    }

    fn truth(&mut self, s: &TruthSample) -> anyhow::Result<()> {
        if self.input {
            self.recorder.truth(s)?;
        }
        Ok(())
    }

    fn injected_fault(&mut self, time: UtcTime, f: &DrillFault) -> anyhow::Result<()> {
        Ok(self.recorder.injected_fault(time, f)?)
    }

    fn radar_frame(&mut self, f: &Frame) -> anyhow::Result<()> {
        Ok(self.recorder.radar_frame(f)?)
    }

    fn status(&self) -> Option<String> {
        self.input.then(|| format!("● REC {} spokes", self.recorder.spokes_written()))
    }

    fn finish(self: Box<Self>) -> anyhow::Result<()> {
        self.recorder.finish()?;
        Ok(())
    }
}

/// Writes every scan's tracks as T.csv (the columns of `lookout track --out`), `time_s` in
/// seconds from `start` and positions in the tracker's frame (the chart's plane, or the radar's
/// own around the antenna).
pub struct TracksCsvSink<W: std::io::Write> {
    out: W,
    start: UtcTime,
    rows: u64,
}

impl<W: std::io::Write> TracksCsvSink<W> {
    pub fn new(mut out: W, start: UtcTime) -> std::io::Result<Self> {
        writeln!(out, "{}", crate::core::ata::csvio::TRACK_CSV_HEADER)?;
        Ok(TracksCsvSink { out, start, rows: 0 })
    }
}

impl<W: std::io::Write> Sink for TracksCsvSink<W> {
    fn name(&self) -> &'static str {
        "tracks file"
    }

    fn event(&mut self, ev: &SensorEvent, changes: &Changes<'_>) -> anyhow::Result<()> {
        if let Some((scan, reports)) = changes.scan {
            let t = ev.time().seconds_since(self.start);
            for r in reports {
                self.out
                    .write_all(crate::core::ata::csvio::track_csv_row(scan as i64, t, r, changes.track_frame.csv_name()).as_bytes())?;
                self.rows += 1;
            }
        }
        Ok(())
    }

    fn status(&self) -> Option<String> {
        None
    }

    fn finish(mut self: Box<Self>) -> anyhow::Result<()> {
        self.out.flush()?;
        Ok(())
    }
}
