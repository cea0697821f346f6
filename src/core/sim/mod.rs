//! The simulator: own ship, traffic, radar video and sensors, with ground truth.
//!
//! [`Sim`] turns a [`Scenario`] into the [`SensorEvent`]s a real ship would produce — NMEA 0183
//! GGA and RMC at 1 Hz (GNSS), HDT at 5 Hz (gyro), VHW at 1 Hz (log), and 2048-spoke radar
//! video at the scenario's rpm — and keeps the truth beside them ([`TruthSample`]).
//!
//! Physics runs in fixed 0.1 s ticks; every event is computed from the tick's state, so the
//! events depend only on the scenario and its seed, never on how often the caller asks for them:
//! the GUI at ×64 and a headless run at full speed produce the same voyage.
//!
//! Own ship follows the route with a line-of-sight track-keeping autopilot that allows for the
//! current, a rate-of-turn limit with a 5 s rudder lag, an acceleration limit, wheel-over before
//! each waypoint, and the leg speeds its schedule needs; it stops at the last waypoint.
//! Traffic steams at constant velocity between manoeuvres, turning at its own rate limit.

pub mod eddies;
mod enc_land;
pub mod instruments;
mod receiver;
mod scenario;
mod scenario_defaults;
pub mod tide;
pub mod video;

pub use crate::core::truth::{OwnShipTruth, TargetTruth, TruthSample};
pub use scenario::*;

use crate::core::geo::{EastNorth, KN_MS, wrap_180, wrap_360};
use crate::core::nmea::{self, FixQuality};
use crate::core::sensors::{SensorEvent, Spoke, UtcTime};
use instruments::{Gyro, SpeedLog};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::sync::Arc;
use video::{Reflector, VideoGenerator, VideoSettings};

/// Physics step, seconds.
pub const TICK_S: f64 = 0.1;
const TICK_US: i64 = 100_000;
/// A buoy's or beacon's size as the radar sees it, metres.
const MARK_SIZE_M: f64 = 4.0;

#[derive(Debug, Clone)]
struct Traffic {
    truth: TargetTruth,
    beam_m: f64,
    wanted_course_deg: f64,
    wanted_speed_kn: f64,
    turn_rate_deg_s: f64,
    manoeuvres: Vec<ManoeuvreSpec>,
    next_manoeuvre: usize,
    appear_min: f64,
    disappear_min: f64,
    visible: bool,
}

impl Traffic {
    /// Target `i` (from 0) at the start of the drill, visible unless it appears later.
    fn at_start(i: usize, t: &TargetStart) -> Traffic {
        Traffic {
            truth: TargetTruth {
                id: i as u32 + 1,
                name: t.spec.name.clone(),
                position: t.position,
                course_deg: t.course_deg,
                speed_kn: t.spec.speed_kn,
                length_m: t.spec.length_m,
            },
            beam_m: t.spec.beam_m.unwrap_or(t.spec.length_m / 6.0),
            wanted_course_deg: t.course_deg,
            wanted_speed_kn: t.spec.speed_kn,
            turn_rate_deg_s: t.spec.turn_rate_deg_s,
            manoeuvres: t.spec.manoeuvres.clone(),
            next_manoeuvre: 0,
            appear_min: t.spec.appear_min,
            disappear_min: t.spec.disappear_min.unwrap_or(f64::INFINITY),
            visible: t.spec.appear_min <= 0.0,
        }
    }
}

/// The water's own motion at `at` and `time`: the tidal stream (its rate × `stream_factor`) and
/// the steady current, m/s east/north.
fn stream_at(sc: &Scenario, at: EastNorth, time: UtcTime, stream_factor: f64) -> EastNorth {
    let steady = EastNorth::from_polar(sc.current.drift_kn * KN_MS, sc.current.set_deg);
    match &sc.tide {
        Some(t) => t.at(at, time) * stream_factor + steady,
        None => steady,
    }
}

/// Everything that carries own ship beyond its speed through the water along its heading: the
/// stream and the wind's leeway.
fn set_and_drift(sc: &Scenario, at: EastNorth, time: UtcTime, heading_deg: f64, stream_factor: f64) -> EastNorth {
    stream_at(sc, at, time, stream_factor) + instruments::leeway(&sc.wind, sc.own_ship.leeway_coefficient, heading_deg)
}

/// Own ship at the first waypoint, heading along the first leg at its scheduled speed (times the
/// scenario's speed factor, no more than its maximum), already carried by the current.
fn own_ship_at_start(sc: &Scenario) -> OwnShipTruth {
    let plane = sc.plane;
    let p0 = plane.to_local(sc.route.waypoints[0].position);
    let p1 = plane.to_local(sc.route.waypoints[1].position);
    let heading = (p1 - p0).bearing_deg();
    let speed = (sc.leg_speed_ms[1] * sc.own_ship.speed_factor).min(sc.own_ship.max_speed_kn * KN_MS);
    let current = set_and_drift(sc, p0, sc.start, heading, 1.0);
    OwnShipTruth {
        position: p0,
        heading_deg: heading,
        rate_of_turn_deg_s: 0.0,
        speed_ms: speed,
        velocity: EastNorth::from_polar(speed, heading) + current,
    }
}

/// The radar video for the scenario's radar, on a random stream of its own so that the video
/// does not disturb the sensors' noise.
fn video_generator(sc: &Scenario) -> VideoGenerator {
    let r = &sc.radar;
    VideoGenerator::new(
        VideoSettings {
            cells: r.cells,
            range_m: r.range_nm * crate::core::geo::NM_M,
            beam_width_deg: r.beam_width_deg,
            pulse_length_m: r.pulse_length_m,
            sea_clutter: r.sea_clutter,
            wind_from_deg: r.wind_from_deg,
            noise_level: r.noise_level,
        },
        sc.seed ^ 0x5EED_0F_7ADA,
    )
}

/// The running simulation.
pub struct Sim {
    sc: Scenario,
    /// Start of the current physics tick.
    tick_time: UtcTime,
    own: OwnShipTruth,
    leg: usize,
    arriving: bool,
    finished: bool,
    traffic: Vec<Traffic>,
    rng: ChaCha8Rng,
    gnss_err: EastNorth,
    gyro: Gyro,
    log: SpeedLog,
    /// The tidal stream's rate × this (a trainer's "stronger than predicted").
    stream_factor: f64,
    /// The gyro sends nothing: no heading sentences, and the radar's spokes carry none.
    gyro_failed: bool,
    video: VideoGenerator,
    spoke_index: u64,
    spokes_start: UtcTime,
    next_gnss: UtcTime,
    next_hdt: UtcTime,
    fluctuation: Vec<f64>,
    revolution: u64,
    truth_log: Vec<TruthSample>,
    scratch: Vec<Reflector>,
    radar_on: bool,
    /// The ground track held since a steering fault began.
    fault_track_deg: Option<f64>,
    /// True positions of the last hour (meaconing replays them late).
    past_positions: std::collections::VecDeque<(UtcTime, EastNorth)>,
}

impl Sim {
    pub fn new(mut sc: Scenario) -> Self {
        // the eddies are the day's: seeded with the drill, as its instruments are
        if let Some(t) = sc.tide.take() {
            sc.tide = Some(Arc::new((*t).clone().with_eddies(sc.seed, sc.eddy_fraction, sc.start)));
        }
        let own = own_ship_at_start(&sc);
        let traffic = sc.targets.iter().enumerate().map(|(i, t)| Traffic::at_start(i, t)).collect::<Vec<_>>();
        let rng = ChaCha8Rng::seed_from_u64(sc.seed);
        // the instruments' errors on a stream of their own, so that they do not shift the noise
        let mut instruments_rng = ChaCha8Rng::seed_from_u64(sc.seed ^ 0x1A57_2026);
        let gyro = Gyro::new(&sc.gyro, sc.plane.origin().lat_deg, &mut instruments_rng);
        let log = SpeedLog::new(&sc.log, &mut instruments_rng);
        let video = video_generator(&sc);
        let n = traffic.len();
        let start = sc.start;
        let mut sim = Sim {
            sc,
            tick_time: start,
            own,
            leg: 1,
            arriving: false,
            finished: false,
            traffic,
            rng,
            gnss_err: EastNorth::default(),
            gyro,
            log,
            stream_factor: 1.0,
            gyro_failed: false,
            video,
            spoke_index: 0,
            spokes_start: start,
            next_gnss: start,
            next_hdt: start,
            fluctuation: vec![1.0; n],
            revolution: u64::MAX,
            truth_log: Vec::new(),
            scratch: Vec::new(),
            radar_on: true,
            fault_track_deg: None,
            past_positions: std::collections::VecDeque::new(),
        };
        sim.roll_fluctuation(0);
        sim
    }

    /// The trainer injects a GNSS fault now (the instructor panel); `fault.at_min` is ignored.
    pub fn inject_gnss_fault(&mut self, mut fault: GnssFault) -> GnssFault {
        fault.at_min = self.tick_time.seconds_since(self.sc.start) / 60.0;
        self.sc.gnss_faults.push(fault);
        fault
    }

    /// The trainer injects a sensor fault now; `fault.at_min` is ignored.
    pub fn inject_sensor_fault(&mut self, mut fault: SensorFault) -> SensorFault {
        fault.at_min = self.tick_time.seconds_since(self.sc.start) / 60.0;
        self.sc.sensor_faults.push(fault);
        fault
    }

    /// Ends every GNSS and sensor fault now.
    pub fn end_faults(&mut self) {
        let now_min = self.tick_time.seconds_since(self.sc.start) / 60.0;
        let end = |at: f64, d: &mut f64| {
            if at + *d > now_min {
                *d = (now_min - at).max(0.0);
            }
        };
        for f in &mut self.sc.gnss_faults {
            end(f.at_min, &mut f.duration_min);
        }
        for f in &mut self.sc.sensor_faults {
            end(f.at_min, &mut f.duration_min);
        }
    }

    /// The water's motion (tidal stream and steady current) at `at` now, m/s east/north.
    pub fn stream_at(&self, at: EastNorth) -> EastNorth {
        stream_at(&self.sc, at, self.tick_time, self.stream_factor)
    }

    /// The gyro's error now (what it reads beyond the true heading), degrees, without noise.
    pub fn gyro_error_deg(&self) -> f64 {
        self.gyro.error_deg(self.own.velocity, self.sc.plane.origin().lat_deg)
    }

    /// The speed log as it errs in this drill.
    pub fn speed_log(&self) -> &SpeedLog {
        &self.log
    }

    /// The sensor faults active now act on the log, the gyro and the stream.
    fn apply_sensor_faults(&mut self) {
        let elapsed_min = self.tick_time.seconds_since(self.sc.start) / 60.0;
        let (mut failed, mut factor, mut drift, mut stream, mut gyro_failed) = (false, 1.0, 0.0, 1.0, false);
        for f in self.sc.sensor_faults.iter().filter(|f| f.active(elapsed_min)) {
            match f.kind {
                SensorFaultKind::LogFailed => failed = true,
                SensorFaultKind::GyroFailed => gyro_failed = true,
                SensorFaultKind::LogLow { percent } => factor *= 1.0 - percent / 100.0,
                SensorFaultKind::GyroDrift { deg_per_min } => drift += deg_per_min,
                SensorFaultKind::StreamStronger { factor: k } => stream *= k,
            }
        }
        (self.log.failed, self.log.fault_factor, self.stream_factor, self.gyro_failed) = (failed, factor, stream, gyro_failed);
        self.gyro.set_drift(drift);
    }

    pub fn scenario(&self) -> &Scenario {
        &self.sc
    }

    /// True when own ship has reached the last waypoint and stopped.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Sets the radar's range; spokes after this carry the new range.
    pub fn set_radar_range(&mut self, range_m: f64) {
        self.video.set_range(range_m.clamp(200.0, 200_000.0));
    }

    /// The navigator's gain, sea and rain, in the radar's own processing.
    pub fn set_picture_controls(&mut self, controls: crate::core::radar::controls::PictureControls) {
        self.video.set_controls(controls);
    }

    /// Switches the radar transmitter on or off (off: no spokes; tests of dynamics use this).
    pub fn set_radar(&mut self, on: bool) {
        if on && !self.radar_on {
            // resume the sweep at the current time
            let period_us = 60e6 / self.sc.radar.rpm / self.sc.radar.spokes as f64;
            let k = ((self.tick_time.0 - self.spokes_start.0) as f64 / period_us).ceil().max(0.0) as u64;
            self.spoke_index = self.spoke_index.max(k);
        }
        self.radar_on = on;
    }

    pub fn radar_range_m(&self) -> f64 {
        self.video.settings().range_m
    }

    fn spoke_time(&self, k: u64) -> UtcTime {
        let period_us = 60e6 / self.sc.radar.rpm / self.sc.radar.spokes as f64;
        UtcTime(self.spokes_start.0 + (k as f64 * period_us).round() as i64)
    }

    /// The truth at the start of the current tick.
    pub fn truth(&self) -> TruthSample {
        let plane = &self.sc.plane;
        TruthSample {
            time: self.tick_time,
            own: self.own,
            own_latlon: plane.to_latlon(self.own.position),
            targets: self
                .traffic
                .iter()
                .filter(|t| t.visible)
                .map(|t| (t.truth.clone(), plane.to_latlon(t.truth.position)))
                .collect(),
        }
    }

    /// Truth samples taken at each GNSS second since the last call.
    pub fn take_truth(&mut self) -> Vec<TruthSample> {
        std::mem::take(&mut self.truth_log)
    }

    /// Appends, in time order, every event with a time ≤ `until`.
    pub fn run_until(&mut self, until: UtcTime, out: &mut Vec<SensorEvent>) {
        loop {
            let ts = if self.radar_on {
                self.spoke_time(self.spoke_index)
            } else {
                UtcTime(i64::MAX)
            };
            let next = ts.min(self.next_gnss).min(self.next_hdt);
            if next > until {
                break;
            }
            while next.0 >= self.tick_time.0 + TICK_US {
                self.physics_tick();
            }
            let dt = next.seconds_since(self.tick_time);
            if next == self.next_gnss {
                self.emit_gnss(next, dt, out);
                self.next_gnss = UtcTime(self.next_gnss.0 + 1_000_000);
            } else if next == self.next_hdt {
                let noise = self.gyro.noise_deg * self.normal();
                let h = wrap_360(self.own.heading_deg + self.own.rate_of_turn_deg_s * dt + self.gyro_error_deg() + noise);
                if !self.gyro_failed {
                    out.push(SensorEvent::Nmea {
                        time: next,
                        line: nmea::hdt("HE", h),
                    });
                }
                self.next_hdt = UtcTime(self.next_hdt.0 + 200_000);
            } else {
                let spoke = self.make_spoke(ts, dt);
                out.push(SensorEvent::Radar(spoke));
                self.spoke_index += 1;
            }
        }
    }

    fn normal(&mut self) -> f64 {
        Normal::new(0.0, 1.0).map(|n| n.sample(&mut self.rng)).unwrap_or(0.0)
    }

    fn roll_fluctuation(&mut self, revolution: u64) {
        if revolution != self.revolution {
            self.revolution = revolution;
            for f in self.fluctuation.iter_mut() {
                // Swerling I-like: exponential power, shown as an amplitude factor in 0 … 1
                let u: f64 = self.rng.random_range(1e-6..1.0);
                *f = (-u.ln()).sqrt().min(1.5) / 1.5;
            }
        }
    }

    fn make_spoke(&mut self, t: UtcTime, dt: f64) -> Spoke {
        let spokes = self.sc.radar.spokes as u64;
        self.roll_fluctuation(self.spoke_index / spokes);
        let angle = (self.spoke_index % spokes) as u16;
        let heading = self.own.heading_deg + self.own.rate_of_turn_deg_s * dt;
        let antenna = self.own.position + self.own.velocity * dt;
        let bearing = wrap_360(heading + angle as f64 * 360.0 / spokes as f64);
        self.scratch.clear();
        for (i, tr) in self.traffic.iter().enumerate().filter(|(_, t)| t.visible) {
            let v = EastNorth::from_polar(tr.truth.speed_kn * KN_MS, tr.truth.course_deg);
            self.scratch.push(Reflector {
                position: tr.truth.position + v * dt,
                heading_deg: tr.truth.course_deg,
                length_m: tr.truth.length_m,
                beam_m: tr.beam_m,
                fluctuation: self.fluctuation[i],
            });
        }
        // a buoy or beacon carries a radar reflector: as strong as a small boat, hardly fluctuating
        let reach_m = self.video.settings().range_m + 10.0;
        for m in self.sc.marks.iter().filter(|m| (**m - antenna).norm_m() < reach_m) {
            self.scratch.push(Reflector {
                position: *m,
                heading_deg: 0.0,
                length_m: MARK_SIZE_M,
                beam_m: MARK_SIZE_M,
                fluctuation: 0.8,
            });
        }
        let mut samples = Vec::with_capacity(self.sc.radar.cells);
        self.video.spoke(&self.sc.echoing_land, antenna, bearing, &self.scratch, &mut samples);
        Spoke {
            time: t,
            spokes_per_rev: self.sc.radar.spokes,
            angle_rel_bow: angle,
            heading_deg: (!self.gyro_failed).then(|| wrap_360(heading + self.gyro_error_deg()) as f32),
            range_m: self.video.settings().range_m as f32,
            samples,
        }
    }

    fn physics_tick(&mut self) {
        let dt = TICK_S;
        let elapsed_min = self.tick_time.seconds_since(self.sc.start) / 60.0;
        self.apply_sensor_faults();
        self.steer_own_ship(dt);
        self.gyro.step(dt, self.own.velocity);
        for t in &mut self.traffic {
            t.visible = (t.appear_min..t.disappear_min).contains(&elapsed_min);
            while let Some(m) = t.manoeuvres.get(t.next_manoeuvre) {
                if elapsed_min < m.at_min {
                    break;
                }
                if let Some(c) = m.course_deg {
                    t.wanted_course_deg = c;
                }
                if let Some(s) = m.speed_kn {
                    t.wanted_speed_kn = s;
                }
                t.next_manoeuvre += 1;
            }
            let dc = wrap_180(t.wanted_course_deg - t.truth.course_deg);
            let step = t.turn_rate_deg_s * dt;
            t.truth.course_deg = wrap_360(t.truth.course_deg + dc.clamp(-step, step));
            let ds = t.wanted_speed_kn - t.truth.speed_kn;
            t.truth.speed_kn += ds.clamp(-0.05 * dt / KN_MS, 0.05 * dt / KN_MS);
            t.truth.position = t.truth.position + EastNorth::from_polar(t.truth.speed_kn * KN_MS, t.truth.course_deg) * dt;
        }
        self.tick_time = UtcTime(self.tick_time.0 + TICK_US);
    }

    /// Wheel-over onto the next leg, or on the last one the stop alongside; true while stopping.
    fn next_leg_or_stop(&mut self, leg_vec: EastNorth, b: EastNorth, to_go: f64, last: bool) -> bool {
        let spec = &self.sc.own_ship;
        let plane = &self.sc.plane;
        let wps = &self.sc.route.waypoints;
        // wheel-over: start the turn a turn-radius × tan(Δ/2) before the waypoint
        if self.fault_track_deg.is_some() {
            // the faulty autopilot no longer follows the route
        } else if !last {
            let c = plane.to_local(wps[self.leg + 1].position);
            let delta = wrap_180((c - b).bearing_deg() - leg_vec.bearing_deg()).abs().to_radians();
            let radius = self.own.speed_ms / (spec.max_turn_rate_deg_s * 0.7).to_radians();
            if to_go < radius * (delta / 2.0).tan() + self.own.speed_ms * 5.0 {
                self.leg += 1;
            }
        } else {
            let stop_dist = self.own.speed_ms.powi(2) / (2.0 * spec.max_accel_ms2) + 20.0;
            // once the ship starts to stop it stays stopping: alongside, the current must not
            // push it back into "under way"
            if to_go < stop_dist {
                self.arriving = true;
            }
            if self.arriving && self.own.speed_ms < 0.05 {
                self.finished = true;
            }
        }

        self.arriving
    }

    fn steer_own_ship(&mut self, dt: f64) {
        let spec = self.sc.own_ship.clone();
        let plane = self.sc.plane;
        let route = self.sc.route.clone();
        let wps = &route.waypoints;
        let current = set_and_drift(&self.sc, self.own.position, self.tick_time, self.own.heading_deg, self.stream_factor);
        let mut wanted_speed = (self.sc.leg_speed_ms[self.leg] * spec.speed_factor).min(spec.max_speed_kn * KN_MS);
        let a = plane.to_local(wps[self.leg - 1].position);
        let b = plane.to_local(wps[self.leg].position);
        let leg_vec = b - a;
        let leg_len = leg_vec.norm_m().max(1.0);
        let u = leg_vec * (1.0 / leg_len);
        let r = self.own.position - a;
        let along = r.east_m * u.east_m + r.north_m * u.north_m;
        let xtd = r.east_m * u.north_m - r.north_m * u.east_m - spec.track_offset_m;
        let to_go = leg_len - along;
        let last = self.leg + 1 == wps.len();
        if let Some(fault) = spec.steering_fault {
            if self.fault_track_deg.is_none() && self.tick_time.seconds_since(self.sc.start) >= fault.at_min * 60.0 {
                self.fault_track_deg = Some(wrap_360(leg_vec.bearing_deg() + fault.course_offset_deg));
            }
        }

        if self.next_leg_or_stop(leg_vec, b, to_go, last) {
            wanted_speed = 0.0;
        }

        // line-of-sight guidance on the ground track, allowing for the current
        let lookahead = (self.own.speed_ms * 60.0).max(300.0);
        let track = self
            .fault_track_deg
            .unwrap_or_else(|| wrap_360(leg_vec.bearing_deg() + (-xtd / lookahead).atan().to_degrees()));
        let tu = EastNorth::from_polar(1.0, track);
        let c_perp = current.east_m * tu.north_m - current.north_m * tu.east_m;
        let crab = if self.own.speed_ms > 0.3 {
            (-c_perp / self.own.speed_ms).clamp(-0.5, 0.5).asin().to_degrees()
        } else {
            0.0
        };
        if !self.arriving {
            // a ferry keeps its timetable: the engine makes up for the stream along the track
            let along = current.east_m * tu.east_m + current.north_m * tu.north_m;
            wanted_speed = (wanted_speed - along).clamp(0.3 * wanted_speed, spec.max_speed_kn * KN_MS);
        }
        // head up into the stream: a stream setting to starboard needs a heading to port of the track
        let wanted_heading = wrap_360(track + crab);
        let err = wrap_180(wanted_heading - self.own.heading_deg);
        let max_rot = spec.max_turn_rate_deg_s;
        let wanted_rot = (err * 0.2).clamp(-max_rot, max_rot);
        // rudder/yaw lag: rate of turn follows the order with a 5 s time constant
        self.own.rate_of_turn_deg_s += (wanted_rot - self.own.rate_of_turn_deg_s) * (dt / 5.0);
        self.own.heading_deg = wrap_360(self.own.heading_deg + self.own.rate_of_turn_deg_s * dt);
        let dv = (wanted_speed - self.own.speed_ms).clamp(-spec.max_accel_ms2 * dt, spec.max_accel_ms2 * dt);
        self.own.speed_ms = (self.own.speed_ms + dv).max(0.0);
        let drift = if self.arriving {
            current * (self.own.speed_ms / (self.sc.leg_speed_ms[self.leg] + 0.1)).min(1.0)
        } else {
            current
        };
        self.own.velocity = EastNorth::from_polar(self.own.speed_ms, self.own.heading_deg) + drift;
        self.own.position = self.own.position + self.own.velocity * dt;
    }
}

#[cfg(test)]
pub(crate) mod tests;
