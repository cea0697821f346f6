//! Replay of a recorded voyage through the whole engine, with a transport: play, seek, step.
//!
//! [`ReplaySource`] owns a read-only [`VoyageDb`] and a cursor: the session has taken every
//! recorded event and command *before* [`Replay::time`]. Events are read from the database a few
//! seconds at a time, so a long voyage never sits in memory. [`Replay`] is a [`Session`] on it,
//! with the engine built for the voyage (from its scenario when it was simulated, a plain engine
//! sized to its radar when it was imported).
//!
//! Replay is exact: the engine reads time only from the events, so the same events give the
//! same [`crate::core::engine::Picture`]. Seeking backwards starts again from the nearest earlier *keyframe* (a
//! copy of the engine taken every [`KEYFRAME_EVERY_S`] while playing or seeking), and a keyframe
//! is the engine exactly as it was at that instant, so seeking to a time and playing up to it
//! give the same picture (tested).

pub mod marks;
pub mod moment;
use crate::core::drill::engine_for;
use crate::core::engine::Engine;
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use crate::core::session::{Input, Session, Source};
use crate::core::sim::Scenario;
pub use crate::core::voyage::{MarkKind, TimelineMark};
use crate::core::voyage::{VoyageDb, VoyageError, VoyageInfo};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

pub use crate::core::import::{ImportError, ImportProgress, RecordingKind, kind_of as recording_kind};

/// The voyage database to replay `recording` from, whatever it is: the database itself, or a
/// capture or NMEA log imported once into a database beside it (or in the cache when its folder
/// is read-only), with `progress` as the import goes.
pub fn voyage_for(recording: &Path, progress: impl FnMut(ImportProgress)) -> Result<PathBuf, ImportError> {
    crate::core::import::open_as_voyage(recording, &crate::core::library::cache_dir(), progress)
}

/// Events are read from the database this many seconds at a time.
pub const READ_CHUNK_S: f64 = 2.0;
/// A copy of the engine is kept this often of voyage time, for seeking backwards.
pub const KEYFRAME_EVERY_S: f64 = 60.0;
/// Keyframes kept at most (the oldest but the first are thinned out beyond this).
pub const MAX_KEYFRAMES: usize = 48;

/// Speeds the transport offers, × real time.
pub const SPEEDS: [f64; 9] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];

/// The engine as it was at `time`, with the commands taken by then.
#[derive(Debug, Clone)]
struct Keyframe {
    time: UtcTime,
    engine: Engine,
    next_command: usize,
}

/// A recorded voyage as a source.
pub struct ReplaySource {
    db: VoyageDb,
    info: VoyageInfo,
    first: UtcTime,
    last: UtcTime,
    /// Everything before this has been handed to the session.
    cursor: UtcTime,
    /// Events read ahead, all at or after `cursor` and before `read_to`.
    ahead: VecDeque<SensorEvent>,
    read_to: UtcTime,
    commands: Vec<(UtcTime, Command)>,
    next_command: usize,
    keyframes: Vec<Keyframe>,
    /// The last spoke's angle, for stepping by scan.
    last_angle: Option<u16>,
    /// Notes about how the replay was set up (scenario not found …).
    pub notes: Vec<String>,
    /// The scenario the engine was built from, when the voyage was simulated and it loaded.
    pub scenario: Option<std::path::PathBuf>,
    /// The marks on the voyage's timeline (alerts, faults, radar-fix steps, monitor states).
    timeline: Vec<crate::core::voyage::TimelineMark>,
    /// For a recording that holds no alert changes: the alerts the replay raises, as marks.
    alerts_seen: Option<marks::AlertsSeen>,
    /// The radar's spokes are replayed (see [`Replay::without_radar`]).
    radar: bool,
}

impl ReplaySource {
    fn read_ahead(&mut self, until: UtcTime) -> Result<(), VoyageError> {
        while self.ahead.is_empty() && self.read_to < until && self.read_to <= self.last {
            let to = self.read_to.plus_seconds(READ_CHUNK_S);
            let evs = self.db.events_between_of(self.info.id, self.read_to, to, self.radar)?;
            self.ahead.extend(evs);
            self.read_to = to;
        }
        Ok(())
    }

    /// Recorded commands before `t`: a command was recorded at the time of the last event the
    /// engine had taken.
    fn commands_before(&mut self, t: UtcTime, out: &mut Vec<Input>) {
        while let Some((tc, c)) = self.commands.get(self.next_command) {
            if *tc >= t {
                break;
            }
            out.push(Input::Command(c.clone()));
            self.next_command += 1;
        }
    }

    fn next_keyframe(&self) -> Option<UtcTime> {
        self.keyframes.last().map(|k| k.time.plus_seconds(KEYFRAME_EVERY_S))
    }
}

impl Source for ReplaySource {
    fn now(&self) -> UtcTime {
        self.cursor
    }

    /// Up to `until`, or to the next keyframe's time if that comes first, one read chunk at a
    /// time (so a long seek never holds more than a chunk of events).
    fn fill(&mut self, until: UtcTime, out: &mut Vec<Input>) -> anyhow::Result<UtcTime> {
        if self.cursor >= until {
            return Ok(until);
        }
        let next_key = self.next_keyframe().unwrap_or(until);
        let stop = if next_key > self.cursor { until.min(next_key) } else { until };
        let stop = stop.min(self.cursor.plus_seconds(READ_CHUNK_S));
        loop {
            self.read_ahead(stop)?;
            match self.ahead.front() {
                Some(e) if e.time() < stop => {
                    let e = self.ahead.pop_front().expect("front exists");
                    self.commands_before(e.time(), out);
                    if let SensorEvent::Radar(s) = &e {
                        self.last_angle = Some(s.angle_rel_bow);
                    }
                    out.push(Input::Event(e));
                }
                _ => break,
            }
            if self.ahead.is_empty() && self.read_to >= stop {
                break;
            }
        }
        self.commands_before(stop, out);
        self.cursor = stop;
        Ok(stop)
    }

    fn reached(&mut self, reached: UtcTime, engine: &Engine) {
        if let Some(seen) = &mut self.alerts_seen {
            seen.collect(engine, reached, &mut self.timeline);
        }
        if self.keyframes.last().is_some_and(|k| reached.seconds_since(k.time) >= KEYFRAME_EVERY_S) {
            self.keyframes.push(Keyframe {
                time: reached,
                engine: engine.clone(),
                next_command: self.next_command,
            });
            if self.keyframes.len() > MAX_KEYFRAMES {
                // keep the first; drop every other of the rest
                let mut k = 0;
                self.keyframes.retain(|_| {
                    k += 1;
                    k == 1 || k % 2 == 0
                });
            }
        }
    }
}

/// A session on a recorded voyage.
pub type Replay = Session<ReplaySource>;

impl Session<ReplaySource> {
    /// Opens voyage `voyage` (default: the last) of the database at `path`, read-only.
    pub fn open(path: &Path, voyage: Option<i64>) -> Result<Replay, VoyageError> {
        let db = VoyageDb::open_read_only(path)?;
        let id = db.voyage_or_last(voyage)?;
        let info = db.voyage(id)?;
        let (first, last) = db.input_span(id)?.ok_or_else(|| VoyageError::NotAVoyageDb {
            file: path.to_path_buf(),
            why: format!("voyage {id} has no recorded input to replay"),
        })?;
        let mut notes = Vec::new();
        let mut scenario = None;
        let (engine, planned) = engine_for_voyage(&db, &info, first, &mut notes, &mut scenario)?;
        let commands = db.commands(id)?;
        // the marks help the developer find a moment; a recording whose marks cannot be read
        // still replays
        let mut timeline = db.timeline(id).unwrap_or_else(|e| {
            notes.push(format!("no timeline marks: {e}"));
            Vec::new()
        });
        // a drill recorded for a few minutes planned faults beyond its end
        timeline.extend(planned.into_iter().filter(|m| (first..=last).contains(&m.time)));
        timeline.sort_by_key(|m| m.time);
        // a recording made by Lookout holds its alert changes; an imported one holds none, so
        // they are marked as the replay raises them
        let alerts_seen = (info.kind == "import").then(marks::AlertsSeen::default);
        let source = ReplaySource {
            db,
            info,
            first,
            last,
            cursor: first,
            ahead: VecDeque::new(),
            read_to: first,
            commands,
            next_command: 0,
            keyframes: vec![Keyframe {
                time: first,
                engine: engine.clone(),
                next_command: 0,
            }],
            last_angle: None,
            notes,
            scenario,
            timeline,
            alerts_seen,
            radar: true,
        };
        Ok(Session::start(engine, source))
    }

    /// The replay from here on without the radar's spokes (own ship, AIS and alerts from the
    /// sentences only), for what needs no radar picture: a long capture's spokes are most of
    /// its replay's time.
    pub fn without_radar(mut self) -> Replay {
        self.source.radar = false;
        self
    }

    /// The first position the recording gives (GNSS sentences of its first two minutes).
    pub fn first_position(&self) -> Result<Option<crate::core::geo::LatLon>, VoyageError> {
        let s = &self.source;
        let evs = s.db.events_between(s.info.id, s.first, s.first.plus_seconds(120.0))?;
        Ok(evs.iter().find_map(|e| match e {
            SensorEvent::Nmea { line, .. } => match crate::core::nmea::parse_line(line).map(|p| p.data) {
                Ok(crate::core::nmea::NmeaData::Fix(f)) => f.position,
                _ => None,
            },
            _ => None,
        }))
    }

    pub fn info(&self) -> &VoyageInfo {
        &self.source.info
    }
    /// The first and last recorded input.
    pub fn span(&self) -> (UtcTime, UtcTime) {
        (self.source.first, self.source.last)
    }
    /// Everything before this time has been replayed.
    pub fn time(&self) -> UtcTime {
        self.source.cursor
    }
    pub fn at_end(&self) -> bool {
        self.source.cursor > self.source.last
    }
    /// The marks on the voyage's timeline, in time order.
    pub fn timeline(&self) -> &[crate::core::voyage::TimelineMark] {
        &self.source.timeline
    }
    /// How the replay was set up (scenario not found …).
    pub fn notes(&self) -> &[String] {
        &self.source.notes
    }

    /// Geo-referenced radar frames of earlier voyages for the radar fix (the ship's own
    /// recordings, `lookout library --frames-from`), from the start of the replay on.
    pub fn set_radar_library(&mut self, library: std::sync::Arc<dyn crate::core::fix::FrameSource>) {
        for k in &mut self.source.keyframes {
            k.engine.set_radar_library(library.clone());
        }
        self.engine_mut().set_radar_library(library);
    }

    /// The radar frames of the voyage database `library` as the radar fix's library (see
    /// [`Self::set_radar_library`]); how many there are.
    pub fn use_radar_frames_of(&mut self, library: &Path) -> Result<usize, VoyageError> {
        let frames = VoyageDb::open_read_only(library)?.radar_library()?;
        let n = frames.frames.len();
        self.set_radar_library(std::sync::Arc::new(frames));
        Ok(n)
    }

    /// Replays every event before `t` (forwards only; see [`Self::seek`]).
    pub fn advance_to(&mut self, t: UtcTime) -> anyhow::Result<()> {
        self.advance_until(t)
    }

    /// Moves to `t`: forwards by replaying, backwards from the nearest earlier keyframe.
    pub fn seek(&mut self, t: UtcTime) -> anyhow::Result<()> {
        let t = t.max(self.source.first);
        if t < self.source.cursor {
            self.back_to_keyframe(t);
        }
        self.advance_to(t)
    }

    /// Gives `c` (the inspector's switch) as if it had been given `back_s` earlier, or at the
    /// nearest keyframe before, and replays back to now: so the inspector opened at a moment
    /// has the reasons and the histories of the scans before it.
    pub fn rerun_with(&mut self, back_s: f64, c: &Command) -> anyhow::Result<()> {
        let now = self.source.cursor;
        self.back_to_keyframe(now.plus_seconds(-back_s.max(0.0)).max(self.source.first));
        self.command(c);
        self.advance_to(now)
    }

    /// Starts the engine again from the nearest keyframe at or before `t`.
    fn back_to_keyframe(&mut self, t: UtcTime) {
        {
            let s = &mut self.source;
            let k = s.keyframes.iter().rposition(|k| k.time <= t).unwrap_or(0);
            s.keyframes.truncate(k + 1);
            let key = s.keyframes[k].clone();
            s.cursor = key.time;
            s.next_command = key.next_command;
            s.ahead.clear();
            s.read_to = key.time;
            s.last_angle = None;
            if let Some(seen) = &mut s.alerts_seen {
                seen.rewound(&key.engine);
            }
            *self.engine_mut() = key.engine;
        }
    }

    /// Replays the next event (and any others at the same instant); false at the end.
    pub fn step_event(&mut self) -> anyhow::Result<bool> {
        self.source.read_ahead(UtcTime(i64::MAX))?;
        let Some(t) = self.source.ahead.front().map(|e| e.time()) else {
            self.source.cursor = UtcTime(self.source.last.0 + 1);
            return Ok(false);
        };
        self.advance_to(UtcTime(t.0 + 1))?;
        Ok(true)
    }

    /// Replays up to the end of the current radar scan (just before the next spoke that starts
    /// a new revolution); false when no spoke follows.
    pub fn step_scan(&mut self) -> anyhow::Result<bool> {
        let mut last = self.source.last_angle;
        // the spoke that starts this scan is taken whatever came before it
        let mut started = false;
        loop {
            self.source.read_ahead(UtcTime(i64::MAX))?;
            let Some(e) = self.source.ahead.front() else {
                self.source.cursor = UtcTime(self.source.last.0 + 1);
                return Ok(false);
            };
            let t = e.time();
            if let SensorEvent::Radar(s) = e {
                if started && last.is_some_and(|a| s.angle_rel_bow < a && a - s.angle_rel_bow > s.spokes_per_rev / 2) {
                    self.advance_to(t)?;
                    return Ok(true);
                }
                last = Some(s.angle_rel_bow);
                started = true;
            }
            self.advance_to(UtcTime(t.0 + 1))?;
        }
    }
}

fn engine_for_voyage(
    db: &VoyageDb,
    info: &VoyageInfo,
    first: UtcTime,
    notes: &mut Vec<String>,
    scenario: &mut Option<std::path::PathBuf>,
) -> Result<(Engine, Vec<TimelineMark>), VoyageError> {
    if let Some(path) = db.scenario_of(info.id)? {
        match Scenario::load(Path::new(&path)) {
            Ok(sc) => {
                *scenario = Some(path.into());
                return Ok((engine_for(&sc), marks::planned_faults(&sc)));
            }
            Err(e) => notes.push(format!(
                "the voyage's scenario could not be loaded ({e}); replaying without its route and chart"
            )),
        }
    }
    // Size the radar picture to the recorded radar.
    let spoke = db.events_between(info.id, first, first.plus_seconds(30.0))?.into_iter().find_map(|e| match e {
        SensorEvent::Radar(s) => Some(s),
        _ => None,
    });
    let engine = match spoke {
        Some(s) => Engine::new(s.spokes_per_rev as usize, s.samples.len().max(1), s.range_m.max(1.0) as f64),
        None => Engine::default(),
    };
    Ok((engine, Vec::new()))
}
