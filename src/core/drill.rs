//! A drill: the simulator feeding the engine, advanced in simulated seconds.
//!
//! [`Drill`] is what the GUI and `lookout sim` run: it pulls events from the [`Sim`] up to the
//! requested time, hands each to the [`Engine`] (and to an observer, such as the recorder),
//! and routes the navigator's [`Command`]s to the engine and, for radar settings, to the
//! simulated radar. It never reads the wall clock; the caller decides how fast time runs.

use crate::core::engine::Engine;
use crate::core::geo::NM_M;
use crate::core::monitor::{HistoryLibrary, Monitor, MonitorConfig};
use crate::core::sensors::{Command, SensorEvent, UtcTime};
use crate::core::sim::{Scenario, Sim};

/// The engine a scenario's ship carries: its radar, its chart and its route monitor.
pub fn engine_for(sc: &Scenario) -> Engine {
    let mut monitor = Monitor::new(sc.route.clone(), MonitorConfig::default()).with_coast(sc.coast_distance.clone());
    monitor.set_departure(sc.start);
    Engine::new(sc.radar.spokes as usize, sc.radar.cells, sc.radar.range_nm * NM_M)
        .with_chart(sc.plane, Some(sc.land.clone()))
        .with_monitor(monitor)
}

pub struct Drill {
    sim: Sim,
    engine: Engine,
    time: UtcTime,
    events: Vec<SensorEvent>,
}

impl Drill {
    pub fn new(sc: Scenario) -> Self {
        let engine = engine_for(&sc);
        let time = sc.start;
        Drill {
            sim: Sim::new(sc),
            engine,
            time,
            events: Vec::new(),
        }
    }

    /// Uses a library of earlier voyages for route monitoring (Step B).
    pub fn with_history(mut self, library: HistoryLibrary) -> Self {
        if let Some(m) = self.engine.monitor_mut() {
            *m = m.clone().with_history(library);
        }
        self
    }

    /// Uses geo-referenced radar frames of earlier voyages for the radar fix.
    pub fn with_radar_library(mut self, library: std::sync::Arc<crate::core::fix::RadarLibrary>) -> Self {
        self.engine.set_radar_library(library);
        self
    }

    pub fn scenario(&self) -> &Scenario {
        self.sim.scenario()
    }
    pub fn engine(&self) -> &Engine {
        &self.engine
    }
    /// The engine, to give it an event the simulator does not make (tests, injected sensors).
    pub fn engine_mut(&mut self) -> &mut Engine {
        &mut self.engine
    }
    pub fn sim(&self) -> &Sim {
        &self.sim
    }
    pub fn sim_mut(&mut self) -> &mut Sim {
        &mut self.sim
    }
    pub fn time(&self) -> UtcTime {
        self.time
    }
    pub fn elapsed_s(&self) -> f64 {
        self.time.seconds_since(self.scenario().start)
    }

    /// Runs `seconds` of simulated time, calling `observe` after the engine has taken each event.
    pub fn advance_with(&mut self, seconds: f64, mut observe: impl FnMut(&SensorEvent, &Engine)) {
        self.time = self.time.plus_seconds(seconds.max(0.0));
        self.events.clear();
        self.sim.run_until(self.time, &mut self.events);
        for ev in &self.events {
            self.engine.handle(ev);
            observe(ev, &self.engine);
        }
    }

    pub fn advance(&mut self, seconds: f64) {
        self.advance_with(seconds, |_, _| {});
    }

    /// Skips ahead without radar video (fast), then gives the radar one sweep to fill the picture.
    pub fn fast_forward(&mut self, seconds: f64) {
        let sweep_s = 60.0 / self.scenario().radar.rpm;
        self.sim.set_radar(false);
        self.advance((seconds - sweep_s).max(0.0));
        self.sim.set_radar(true);
        self.advance(sweep_s.min(seconds));
    }

    /// The instructor injects a GNSS fault now; returns it as it was set (with its start).
    pub fn inject_gnss_fault(&mut self, fault: crate::core::truth::GnssFault) -> crate::core::truth::GnssFault {
        self.sim.inject_gnss_fault(fault)
    }

    /// The instructor ends every GNSS fault now.
    pub fn end_gnss_faults(&mut self) {
        self.sim.end_gnss_faults();
    }

    pub fn command(&mut self, c: &Command) {
        if let Command::SetRadarRange { range_m } = c {
            self.sim.set_radar_range(*range_m);
        }
        self.engine.command(c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::engine::PositionSource;

    /// The engine is deterministic: the same events give the same Picture, and the same
    /// radar image, whatever the step pattern.
    #[test]
    fn same_events_same_picture() {
        let sc = crate::core::sim::tests::demo();
        let (mut a, mut b) = (Drill::new(sc.clone()), Drill::new(sc));
        a.advance(7.5);
        for _ in 0..75 {
            b.advance(0.1);
        }
        let (pa, pb) = (a.engine().picture(), b.engine().picture());
        assert_eq!(pa.time, pb.time);
        assert_eq!(pa, pb);
        assert!(a.engine().radar_image() == b.engine().radar_image());
        assert_eq!(pa.own_ship.source, PositionSource::Gnss);
        assert!(pa.input.spokes > 6000 && pa.input.nmea_errors == 0, "{:?}", pa.input);
        // a range change reaches the simulated radar and the image
        a.command(&Command::SetRadarRange { range_m: 6.0 * NM_M });
        a.advance(1.0);
        assert_eq!(a.engine().picture().radar.range_m, (6.0 * NM_M) as f32 as f64);
    }
}

#[cfg(test)]
mod tracking_tests {
    use super::*;
    use crate::core::ata::TrackStatus;
    use crate::core::geo::KN_MS;

    /// From the radar video alone, the engine tracks the drill's traffic: every ship of 50 m
    /// and more within 2.5 NM has a firm track within 150 m of it, moving as it does.
    #[test]
    fn tracks_the_drill_traffic_from_the_video() {
        let sc = crate::core::sim::tests::demo();
        let mut d = Drill::new(sc);
        d.fast_forward(23.0 * 60.0);
        d.advance(150.0);
        let pic = d.engine().picture();
        let truth = d.sim().truth();
        let mut checked = 0;
        for (t, _) in truth.targets.iter().filter(|(t, _)| t.length_m >= 50.0) {
            let range = (t.position - truth.own.position).norm_m();
            if range > 2.5 * NM_M || range < 400.0 {
                continue;
            }
            checked += 1;
            let best = pic
                .targets
                .targets
                .iter()
                .filter(|x| x.track.status == TrackStatus::Firm)
                .min_by(|a, b| (a.track.position - t.position).norm_m().total_cmp(&(b.track.position - t.position).norm_m()));
            let best = best.unwrap_or_else(|| panic!("{} at {range:.0} m has no track; targets {:?}", t.name, pic.targets.targets.len()));
            let miss = (best.track.position - t.position).norm_m();
            assert!(miss < 150.0, "{}: nearest track {miss:.0} m away", t.name);
            assert!(
                (best.track.speed_kn - t.speed_kn).abs() < 2.5,
                "{}: speed {:.1} kn, truth {:.1}",
                t.name,
                best.track.speed_kn,
                t.speed_kn
            );
            assert!(
                crate::core::ata::angle_error_deg(best.track.course_deg, t.course_deg) < 15.0 || t.speed_kn * KN_MS < 1.0,
                "{}: course {:.0}, truth {:.0}",
                t.name,
                best.track.course_deg,
                t.course_deg
            );
        }
        assert!(checked >= 1, "no ship in range to check");
        assert!(pic.targets.scans >= 55, "{} scans", pic.targets.scans);
    }
}
