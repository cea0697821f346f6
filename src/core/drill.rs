//! A drill: the simulator as a session's source, advanced in simulated seconds.
//!
//! [`DrillSource`] pulls events from the [`Sim`] up to the requested time, with the ground truth
//! beside them, and routes the navigator's radar settings to the simulated radar. [`Drill`] is a
//! [`Session`] on it: what the GUI, `lookout sim`, the library builder and the tests run. It never
//! reads the wall clock; the caller decides how fast time runs.

use crate::core::engine::Engine;
use crate::core::geo::NM_M;
use crate::core::library::{LibrarySpread, cache_dir, default_library, load_history};
use crate::core::monitor::grounding::AntiGrounding;
use crate::core::monitor::{HistoryLibrary, Monitor, MonitorConfig};
use crate::core::picture::SessionChart;
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use crate::core::session::{Input, NavSampling, RecorderSink, Session, Source};
use crate::core::sim::{Scenario, Sim};
use crate::core::truth::{DrillFault, GnssFault, SensorFault};
use crate::core::voyage::VoyageDb;
use std::path::PathBuf;
use std::sync::Arc;

/// The chart and route a scenario's display shows.
pub fn session_chart(sc: &Scenario) -> Arc<SessionChart> {
    Arc::new(SessionChart {
        plane: sc.plane,
        coastline: sc.coastline.clone(),
        enc: sc.enc.clone(),
        route: sc.route.clone(),
        corridor: sc.corridor.clone(),
        own_ship_length_m: sc.own_ship.length_m,
        attribution: match &sc.enc {
            Some(_) => format!("Chart: {}", sc.coastline.attribution),
            None => "Coastline: Statistics Korea (SGIS) 2018 · not for navigation".into(),
        },
    })
}

/// The engine a scenario's ship carries: its radar, its chart and its route monitor.
pub fn engine_for(sc: &Scenario) -> Engine {
    let mut monitor = Monitor::new(sc.route.clone(), MonitorConfig::default()).with_coast(sc.coast_distance.clone());
    if let Some(cell) = &sc.enc {
        let seabed = Arc::new(crate::core::enc::seabed::SeabedIndex::new(cell));
        let safety_m = sc.own_ship.safety_contour_m();
        monitor = monitor.with_anti_grounding(Arc::new(AntiGrounding::new(cell.clone(), seabed, safety_m).with_beam_m(sc.own_ship.beam_m())));
    }
    monitor.set_departure(sc.start);
    Engine::new(sc.radar.spokes as usize, sc.radar.cells, sc.radar.range_nm * NM_M)
        .with_chart(sc.plane, Some(sc.land.clone()), Some(sc.echoing_land.clone()))
        .with_monitor(monitor)
        .with_session_chart(session_chart(sc))
}

/// The simulator as a source.
pub struct DrillSource {
    sim: Sim,
    time: UtcTime,
    events: Vec<SensorEvent>,
}

impl DrillSource {
    pub fn new(sc: Scenario) -> Self {
        let time = sc.start;
        DrillSource {
            sim: Sim::new(sc),
            time,
            events: Vec::new(),
        }
    }
}

impl Source for DrillSource {
    fn now(&self) -> UtcTime {
        self.time
    }

    fn fill(&mut self, until: UtcTime, out: &mut Vec<Input>) -> anyhow::Result<UtcTime> {
        self.time = until.max(self.time);
        self.events.clear();
        self.sim.run_until(self.time, &mut self.events);
        out.extend(self.events.drain(..).map(Input::Event));
        out.extend(self.sim.take_truth().into_iter().map(Input::Truth));
        Ok(until)
    }

    fn command(&mut self, c: &Command) {
        match c {
            Command::SetRadarRange { range_m } => self.sim.set_radar_range(*range_m),
            Command::SetPictureControls { controls } => self.sim.set_picture_controls(*controls),
            _ => {}
        }
    }
}

/// A session on the simulator.
pub type Drill = Session<DrillSource>;

/// What a drill on the display starts from.
#[derive(Debug, Clone, Default)]
pub struct DrillSetup {
    pub scenario: PathBuf,
    /// Minutes into the drill it starts (the simulation runs ahead without radar).
    pub start_min: f64,
    /// The library of earlier voyages; `None`: the demo's, built into the cache on first use.
    pub history: Option<PathBuf>,
    /// Record every input and command of the session into this voyage database.
    pub record: Option<PathBuf>,
    /// A fleet's library on a server, asked after the own library (`history`); with it and no
    /// `history`, the demo's simulated library is not built.
    pub fleet: Option<LibrarySources>,
}

/// A library that is asked rather than loaded (a fleet's on a server), for both its users.
#[derive(Debug, Clone)]
pub struct LibrarySources {
    pub history: Arc<dyn crate::core::monitor::HistorySource>,
    pub frames: Arc<dyn crate::core::fix::FrameSource>,
}

/// The drill a setup asks for, with its libraries (route monitoring and the radar fix) and its
/// recording. `progress(done, total)` while a first run builds the demo's library; `notice` for
/// what the navigator should know (where the library is, that the session is recorded).
pub fn open_drill(setup: &DrillSetup, progress: impl FnMut(usize, usize), mut notice: impl FnMut(String)) -> anyhow::Result<Drill> {
    let sc = Scenario::load(&setup.scenario)?;
    let (history, radar) = match (&setup.history, &setup.fleet) {
        (Some(h), _) => {
            let db = VoyageDb::open_read_only(h)?;
            (load_history(&db)?, db.radar_library()?)
        }
        (None, Some(_)) => (HistoryLibrary::default(), crate::core::fix::RadarLibrary::default()),
        (None, None) => {
            let (path, history, radar) = default_library(&sc, &LibrarySpread::default(), &cache_dir(), progress)?;
            notice(format!(
                "library of earlier voyages: {} ({} voyages, {} radar frames)",
                path.display(),
                history.voyages.len(),
                radar.frames.len()
            ));
            (history, radar)
        }
    };
    // a fleet's library alone stands for the demo's: no simulated one in front of it
    let own_history = (setup.fleet.is_none() || setup.history.is_some()).then_some(history);
    let mut drill = Drill::new(sc).with_libraries(own_history, radar, setup.fleet.clone());
    if setup.start_min > 0.0 {
        drill.fast_forward(setup.start_min * 60.0);
    }
    record_if_asked(&mut drill, setup, notice)?;
    Ok(drill)
}

/// The session's recording, when the setup asks for one.
fn record_if_asked(drill: &mut Drill, setup: &DrillSetup, mut notice: impl FnMut(String)) -> anyhow::Result<()> {
    if let Some(path) = &setup.record {
        // The recording lives as long as the session; the voyage is finished with it.
        let name = drill.scenario().name.clone();
        let mut rec = VoyageDb::create(path)?.into_recorder(&name, "gui", Some(&setup.scenario.display().to_string()), drill.time())?;
        rec.record_spokes(true);
        drill.add_sink(Box::new(RecorderSink::new(rec, NavSampling::EverySecond)));
        notice(format!("recording the session into {}", path.display()));
    }
    Ok(())
}

impl Session<DrillSource> {
    /// The drill of a scenario, on the engine its ship carries.
    pub fn new(sc: Scenario) -> Self {
        let engine = engine_for(&sc);
        Session::start(engine, DrillSource::new(sc))
    }

    /// Uses a library of earlier voyages for route monitoring (Step B).
    pub fn with_history(mut self, library: HistoryLibrary) -> Self {
        if let Some(m) = self.engine_mut().monitor_mut() {
            *m = m.clone().with_history(library);
        }
        self
    }

    /// Also asks a library that is not held in memory (a fleet's) for Step B.
    pub fn with_history_source(mut self, source: Arc<dyn crate::core::monitor::HistorySource>) -> Self {
        if let Some(m) = self.engine_mut().monitor_mut() {
            *m = m.clone().with_history_source(source);
        }
        self
    }

    /// The libraries of earlier voyages: the own (history for Step B, frames for the radar fix;
    /// frames left out when there are none) and a fleet's, asked after it.
    pub fn with_libraries(mut self, history: Option<HistoryLibrary>, radar: crate::core::fix::RadarLibrary, fleet: Option<LibrarySources>) -> Self {
        if let Some(h) = history {
            self = self.with_history(h);
        }
        let mut frames: Vec<Arc<dyn crate::core::fix::FrameSource>> = Vec::new();
        if !radar.frames.is_empty() {
            frames.push(Arc::new(radar));
        }
        if let Some(f) = fleet {
            self = self.with_history_source(f.history);
            frames.push(f.frames);
        }
        match frames.len() {
            0 => self,
            1 => self.with_radar_library(frames.pop().expect("one")),
            _ => self.with_radar_library(Arc::new(crate::core::fix::FrameSources(frames))),
        }
    }

    /// Uses geo-referenced radar frames of earlier voyages for the radar fix.
    pub fn with_radar_library(mut self, library: Arc<dyn crate::core::fix::FrameSource>) -> Self {
        self.engine_mut().set_radar_library(library);
        self
    }

    pub fn scenario(&self) -> &Scenario {
        self.source.sim.scenario()
    }
    pub fn sim(&self) -> &Sim {
        &self.source.sim
    }
    pub fn sim_mut(&mut self) -> &mut Sim {
        &mut self.source.sim
    }
    pub fn time(&self) -> UtcTime {
        self.source.time
    }
    pub fn elapsed_s(&self) -> f64 {
        self.source.time.seconds_since(self.scenario().start)
    }

    /// Runs `seconds` of simulated time. A drill has no input that can fail; a sink that fails
    /// is dropped and reported by [`Session::take_failure`].
    pub fn run(&mut self, seconds: f64) {
        let until = self.source.time.plus_seconds(seconds.max(0.0));
        self.advance_until(until).expect("the simulator's input cannot fail");
    }

    /// Skips ahead without radar video (fast), then gives the radar the last minute and two
    /// sweeps, so the ships in view are tracked with their vectors (a target's first minute is
    /// its initial acquisition, [`crate::core::acquisition::TREND_S`]) as if the drill had run.
    pub fn fast_forward(&mut self, seconds: f64) {
        let sweep_s = 60.0 / self.scenario().radar.rpm;
        let warm_s = (crate::core::acquisition::TREND_S + 2.0 * sweep_s).min(seconds);
        self.sim_mut().set_radar(false);
        self.run(seconds - warm_s);
        self.sim_mut().set_radar(true);
        self.run(warm_s);
    }

    /// The instructor injects a GNSS fault now; returns it as it was set (with its start). The
    /// sinks are told (the debrief compares with it).
    pub fn inject_gnss_fault(&mut self, fault: GnssFault) -> GnssFault {
        let set = self.source.sim.inject_gnss_fault(fault);
        let now = self.source.time;
        self.injected_fault(now, &DrillFault::Gnss(set));
        set
    }

    /// The instructor injects any fault now (GNSS, or another sensor's or the sea's); returns
    /// it as set, and the sinks are told.
    pub fn inject_fault(&mut self, fault: DrillFault) -> DrillFault {
        match fault {
            DrillFault::Gnss(g) => DrillFault::Gnss(self.inject_gnss_fault(g)),
            DrillFault::Sensor(s) => {
                let set: SensorFault = self.source.sim.inject_sensor_fault(s);
                let now = self.source.time;
                self.injected_fault(now, &DrillFault::Sensor(set));
                DrillFault::Sensor(set)
            }
        }
    }

    /// The instructor ends every fault now.
    pub fn end_faults(&mut self) {
        self.source.sim.end_faults();
    }
}

pub mod library_job;
#[cfg(test)]
mod tests;

pub use library_job::{BuiltLibrary, LibraryJob, open_drill_at_once};
