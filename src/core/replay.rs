//! Replay of a recorded voyage through the whole engine, with a transport: play, seek, step.
//!
//! [`Replay`] owns a read-only [`VoyageDb`], the engine built for the voyage (from its scenario
//! when it was simulated, a plain engine sized to its radar when it was imported) and a
//! cursor: the engine has taken every recorded event and command *before* [`Replay::time`].
//! Events are read from the database a few seconds at a time, so a long voyage never sits in
//! memory.
//!
//! Replay is exact: the engine reads time only from the events, so the same events give the
//! same [`Picture`]. Seeking backwards starts again from the nearest earlier *keyframe* (a
//! copy of the engine taken every [`KEYFRAME_EVERY_S`] while playing or seeking), and a keyframe
//! is the engine exactly as it was at that instant, so seeking to a time and playing up to it
//! give the same picture (tested).

use crate::core::drill::engine_for;
use crate::core::engine::{Engine, Picture};
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use crate::core::sim::Scenario;
use crate::core::voyage::{VoyageDb, VoyageError, VoyageInfo};
use std::collections::VecDeque;
use std::path::Path;

/// Events are read from the database this many seconds at a time.
pub const READ_CHUNK_S: f64 = 2.0;
/// A copy of the engine is kept this often of voyage time, for seeking backwards.
pub const KEYFRAME_EVERY_S: f64 = 60.0;
/// Keyframes kept at most (the oldest but the first are thinned out beyond this).
pub const MAX_KEYFRAMES: usize = 48;

/// Speeds the transport offers, × real time.
pub const SPEEDS: [f64; 9] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0];

/// A recorded voyage being replayed.
pub struct Replay {
    db: VoyageDb,
    info: VoyageInfo,
    first: UtcTime,
    last: UtcTime,
    initial: Engine,
    engine: Engine,
    /// Everything before this has been handled.
    cursor: UtcTime,
    /// Events read ahead, all at or after `cursor` and before `read_to`.
    ahead: VecDeque<SensorEvent>,
    read_to: UtcTime,
    commands: Vec<(UtcTime, Command)>,
    next_command: usize,
    keyframes: Vec<(UtcTime, Engine, usize)>,
    /// The last spoke's angle, for stepping by scan.
    last_angle: Option<u16>,
    /// Notes about how the replay was set up (scenario not found …).
    pub notes: Vec<String>,
    /// The scenario the engine was built from, when the voyage was simulated and it loaded.
    pub scenario: Option<std::path::PathBuf>,
}

impl Replay {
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
        let engine = Self::engine_for_voyage(&db, &info, first, &mut notes, &mut scenario)?;
        let commands = db.commands(id)?;
        let mut r = Replay {
            db,
            info,
            first,
            last,
            initial: engine.clone(),
            engine,
            cursor: first,
            ahead: VecDeque::new(),
            read_to: first,
            commands,
            next_command: 0,
            keyframes: Vec::new(),
            last_angle: None,
            notes,
            scenario,
        };
        r.keyframes.push((first, r.engine.clone(), 0));
        Ok(r)
    }

    fn engine_for_voyage(
        db: &VoyageDb,
        info: &VoyageInfo,
        first: UtcTime,
        notes: &mut Vec<String>,
        scenario: &mut Option<std::path::PathBuf>,
    ) -> Result<Engine, VoyageError> {
        if let Some(path) = db.scenario_of(info.id)? {
            match Scenario::load(Path::new(&path)) {
                Ok(sc) => {
                    *scenario = Some(path.into());
                    return Ok(engine_for(&sc));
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
        Ok(match spoke {
            Some(s) => Engine::new(s.spokes_per_rev as usize, s.samples.len().max(1), s.range_m.max(1.0) as f64),
            None => Engine::default(),
        })
    }

    /// The first position the recording gives (GNSS sentences of its first two minutes).
    pub fn first_position(&self) -> Result<Option<crate::core::geo::LatLon>, VoyageError> {
        let evs = self.db.events_between(self.info.id, self.first, self.first.plus_seconds(120.0))?;
        Ok(evs.iter().find_map(|e| match e {
            SensorEvent::Nmea { line, .. } => match crate::core::nmea::parse_line(line).map(|p| p.data) {
                Ok(crate::core::nmea::NmeaData::Fix(f)) => f.position,
                _ => None,
            },
            _ => None,
        }))
    }

    pub fn info(&self) -> &VoyageInfo {
        &self.info
    }
    /// The first and last recorded input.
    pub fn span(&self) -> (UtcTime, UtcTime) {
        (self.first, self.last)
    }
    /// Everything before this time has been replayed.
    pub fn time(&self) -> UtcTime {
        self.cursor
    }
    pub fn at_end(&self) -> bool {
        self.cursor > self.last
    }
    pub fn engine(&self) -> &Engine {
        &self.engine
    }
    pub fn picture(&self) -> Picture {
        self.engine.picture()
    }

    /// Gives the engine a navigator's command now (during a replay, e.g. to acquire a target).
    pub fn command(&mut self, c: &Command) {
        self.engine.command(c);
    }

    fn fill(&mut self, until: UtcTime) -> Result<(), VoyageError> {
        while self.ahead.is_empty() && self.read_to < until && self.read_to <= self.last {
            let to = self.read_to.plus_seconds(READ_CHUNK_S);
            let evs = self.db.events_between(self.info.id, self.read_to, to)?;
            self.ahead.extend(evs);
            self.read_to = to;
        }
        Ok(())
    }

    fn apply_commands_before(&mut self, t: UtcTime) {
        while let Some((tc, c)) = self.commands.get(self.next_command) {
            if *tc >= t {
                break;
            }
            self.engine.command(c);
            self.next_command += 1;
        }
    }

    fn handle(&mut self, ev: &SensorEvent, observe: &mut dyn FnMut(&SensorEvent, &Engine)) {
        // A command was recorded at the time of the last event the engine had taken.
        self.apply_commands_before(ev.time());
        if let SensorEvent::Radar(s) = ev {
            self.last_angle = Some(s.angle_rel_bow);
        }
        self.engine.handle(ev);
        observe(ev, &self.engine);
    }

    fn keyframe(&mut self) {
        if self.keyframes.last().is_some_and(|k| self.cursor.seconds_since(k.0) >= KEYFRAME_EVERY_S) {
            self.keyframes.push((self.cursor, self.engine.clone(), self.next_command));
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

    /// Replays every event before `t` (forwards only; see [`Self::seek`]).
    pub fn advance_to(&mut self, t: UtcTime) -> Result<(), VoyageError> {
        self.advance_observed(t, &mut |_, _| {})
    }

    /// [`Self::advance_to`], calling `observe` after the engine has taken each event.
    pub fn advance_observed(&mut self, t: UtcTime, observe: &mut dyn FnMut(&SensorEvent, &Engine)) -> Result<(), VoyageError> {
        while self.cursor < t {
            // one keyframe interval at most per pass, so keyframes fall on their schedule
            let next_key = self.keyframes.last().map_or(t, |k| k.0.plus_seconds(KEYFRAME_EVERY_S));
            let stop = if next_key > self.cursor { t.min(next_key) } else { t };
            loop {
                self.fill(stop)?;
                match self.ahead.front() {
                    Some(e) if e.time() < stop => {
                        let e = self.ahead.pop_front().expect("front exists");
                        self.handle(&e, observe);
                    }
                    _ => break,
                }
                if self.ahead.is_empty() && self.read_to >= stop {
                    break;
                }
            }
            self.apply_commands_before(stop);
            self.cursor = stop;
            self.keyframe();
        }
        Ok(())
    }

    /// Moves to `t`: forwards by replaying, backwards from the nearest earlier keyframe.
    pub fn seek(&mut self, t: UtcTime) -> Result<(), VoyageError> {
        let t = t.max(self.first);
        if t < self.cursor {
            let k = self.keyframes.iter().rposition(|k| k.0 <= t).unwrap_or(0);
            let (kt, engine, cmd) = match self.keyframes.get(k) {
                Some((kt, e, c)) => (*kt, e.clone(), *c),
                None => (self.first, self.initial.clone(), 0),
            };
            self.engine = engine;
            self.cursor = kt;
            self.next_command = cmd;
            self.ahead.clear();
            self.read_to = kt;
            self.last_angle = None;
            self.keyframes.truncate(k + 1);
        }
        self.advance_to(t)
    }

    /// Replays the next event (and any others at the same instant); false at the end.
    pub fn step_event(&mut self) -> Result<bool, VoyageError> {
        self.fill(UtcTime(i64::MAX))?;
        let Some(t) = self.ahead.front().map(|e| e.time()) else {
            self.cursor = UtcTime(self.last.0 + 1);
            return Ok(false);
        };
        self.advance_to(UtcTime(t.0 + 1))?;
        Ok(true)
    }

    /// Replays up to the end of the current radar scan (just before the next spoke that starts
    /// a new revolution); false when no spoke follows.
    pub fn step_scan(&mut self) -> Result<bool, VoyageError> {
        let mut last = self.last_angle;
        // the spoke that starts this scan is taken whatever came before it
        let mut started = false;
        loop {
            self.fill(UtcTime(i64::MAX))?;
            let Some(e) = self.ahead.front() else {
                self.cursor = UtcTime(self.last.0 + 1);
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
