//! The library of earlier voyages: reference voyages in a voyage database.
//!
//! Route monitoring Step B needs the positions earlier voyages of the same route had at each
//! elapsed time. The demo has no real history of the Incheon route, so Lookout simulates one:
//! [`simulate_reference_voyages`] sails the scenario's route again and again, each time with a
//! different seed and the spread real ferries show — a habitual offset from the planned track
//! (σ 30 m), a speed a little off the schedule (σ 1.5 %), a weaker or stronger tidal stream
//! (0.5–1.5×), a departure a minute or two off — and records each as a reference voyage
//! (GNSS positions as the engine saw them). [`load_history`] reads the reference voyages of any
//! voyage database, simulated or recorded, into a [`HistoryLibrary`].
//!
//! [`default_library`] keeps the demo's library in the user's cache directory, keyed by the
//! scenario's contents, and builds it on first use, reporting progress. The first two voyages
//! also record a geo-referenced radar frame every minute (the radar fix's library, Ph2-B).

use crate::core::drill::DrillSource;
use crate::core::engine::Engine;
use crate::core::fix::FrameRecorder;
use crate::core::monitor::HistoryLibrary;
use crate::core::session::{NavSampling, RecorderSink, Session};
use crate::core::sim::Scenario;
use crate::core::voyage::{VoyageDb, VoyageError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::path::{Path, PathBuf};

/// Bumped when the simulated library changes, so cached libraries are rebuilt.
pub const LIBRARY_VERSION: u32 = 5;

/// How the simulated voyages spread.
#[derive(Debug, Clone, PartialEq)]
pub struct LibrarySpread {
    pub voyages: usize,
    pub seed: u64,
    pub track_offset_sigma_m: f64,
    pub speed_sigma: f64,
    /// The tidal stream is scaled by a factor drawn from this range.
    pub current_scale: (f64, f64),
    /// Departure offset drawn from this range, seconds.
    pub departure_s: (f64, f64),
    /// Stop each voyage after this many minutes (the whole route when `None`).
    pub minutes: Option<f64>,
    /// The first this many voyages also record geo-referenced radar frames (Ph2-B) …
    pub radar_voyages: usize,
    /// … one every this many seconds.
    pub frames_every_s: f64,
}

impl Default for LibrarySpread {
    fn default() -> Self {
        Self {
            voyages: 10,
            seed: 1000,
            track_offset_sigma_m: 30.0,
            speed_sigma: 0.015,
            current_scale: (0.5, 1.5),
            departure_s: (-60.0, 120.0),
            minutes: None,
            radar_voyages: 2,
            frames_every_s: 60.0,
        }
    }
}

/// The scenario of reference voyage `k`.
pub fn reference_scenario(sc: &Scenario, spread: &LibrarySpread, k: usize) -> Scenario {
    let mut rng = ChaCha8Rng::seed_from_u64(spread.seed.wrapping_mul(1_000_003).wrapping_add(k as u64));
    let n = Normal::new(0.0, 1.0).expect("unit normal");
    let mut v = sc.clone();
    v.name = format!("{} — reference voyage {}", sc.name, k + 1);
    v.seed = sc.seed ^ (0xA11CE + k as u64 * 7919);
    v.own_ship.track_offset_m = spread.track_offset_sigma_m * n.sample(&mut rng);
    v.own_ship.speed_factor = (1.0 + spread.speed_sigma * n.sample(&mut rng)).clamp(0.8, 1.2);
    v.own_ship.steering_fault = None;
    // earlier voyages sailed with a working receiver, whatever the drill does to this one
    v.gnss_faults.clear();
    v.current.drift_kn *= rng.random_range(spread.current_scale.0..=spread.current_scale.1);
    v.start = sc.start.plus_seconds(rng.random_range(spread.departure_s.0..=spread.departure_s.1));
    v
}

/// Sails one scenario and records it (GNSS positions at each RMC). The radar runs only in
/// bursts around each frame when `frames_every_s` is given (video is what costs), and not at all
/// otherwise.
pub fn record_voyage(sc: Scenario, db: &mut VoyageDb, kind: &str, reference: bool, minutes: Option<f64>) -> Result<i64, VoyageError> {
    record_voyage_with_frames(sc, db, kind, reference, minutes, None)
}

pub fn record_voyage_with_frames(
    sc: Scenario,
    db: &mut VoyageDb,
    kind: &str,
    reference: bool,
    minutes: Option<f64>,
    frames_every_s: Option<f64>,
) -> Result<i64, VoyageError> {
    let planned_s = match (sc.route.waypoints[0].scheduled_time(), sc.route.waypoints.last().and_then(|w| w.eta)) {
        (Some(a), Some(b)) => b.seconds_since(a),
        _ => sc.route.length_m() / 3.0,
    };
    let limit_s = minutes.map_or(planned_s * 1.5 + 600.0, |m| m * 60.0);
    let (name, start) = (sc.name.clone(), sc.start);
    let sweep_s = 60.0 / sc.radar.rpm;
    // the own-ship track only: a plain engine, no chart, no monitor
    let mut drill = Session::start(Engine::default(), DrillSource::new(sc));
    drill.sim_mut().set_radar(false);
    if let Some(e) = frames_every_s {
        drill.record_frames(FrameRecorder::new(start.plus_seconds(e), e, sweep_s));
    }
    // a second connection to the same file: the session's recorder owns its own
    let recorder = VoyageDb::create(db.file())?.into_recorder(&name, kind, None, start)?;
    let id = recorder.voyage_id;
    drill.add_sink(Box::new(RecorderSink::new(recorder, NavSampling::AtEachGnssFix).without_input()));
    let mut t = 0.0;
    while t < limit_s && !drill.sim().finished() {
        t += 1.0;
        // the video (what costs) only around each frame
        let wanted = drill.radar_wanted_for_frames(start.plus_seconds(t));
        drill.sim_mut().set_radar(wanted);
        drill.run(1.0);
        if let Some(why) = drill.take_failure() {
            return Err(VoyageError::NotAVoyageDb {
                file: db.file().to_path_buf(),
                why,
            });
        }
    }
    drill.finish().map_err(|e| VoyageError::NotAVoyageDb {
        file: db.file().to_path_buf(),
        why: format!("{e:#}"),
    })?;
    db.set_reference(id, reference)?;
    Ok(id)
}

/// A radar library from a real recording (the ship's own voyage, a capture, a log): voyage
/// `voyage` of `recording` replayed through the engine, a geo-referenced frame taken every
/// `every_s` while its GNSS was trusted, written as a new voyage of `out` (its navigation
/// samples and frames, not its input). Returns the new voyage's id and how many frames it has.
pub fn frames_from_recording(recording: &Path, voyage: Option<i64>, out: &Path, every_s: f64) -> anyhow::Result<(i64, u64)> {
    let mut r = crate::core::replay::Replay::open(recording, voyage)?;
    let (first, _) = r.span();
    let name = format!("{} (radar frames)", r.info().name);
    // two looks a sweep apart make a frame; at 24 rpm or faster 2.5 s covers one
    let sweep_s = 2.5;
    r.record_frames(FrameRecorder::new(first.plus_seconds(sweep_s), every_s, sweep_s));
    let recorder = VoyageDb::create(out)?.into_recorder(&name, "library", None, first)?;
    let id = recorder.voyage_id;
    r.add_sink(Box::new(RecorderSink::new(recorder, NavSampling::AtEachGnssFix).without_input()));
    // the frames are looked at after each advance: half a second at a time
    while !r.at_end() {
        r.advance(0.5)?;
        if let Some(why) = r.take_failure() {
            anyhow::bail!("{}: writing the frames: {why}", out.display());
        }
    }
    r.finish()?;
    let frames = VoyageDb::open_read_only(out)?.count("radar_frames", id)?;
    Ok((id, frames.max(0) as u64))
}

/// Simulates `spread.voyages` reference voyages of the scenario's route into `db`;
/// `progress(done, total)` after each.
pub fn simulate_reference_voyages(sc: &Scenario, spread: &LibrarySpread, db: &mut VoyageDb, mut progress: impl FnMut(usize, usize)) -> Result<(), VoyageError> {
    for k in 0..spread.voyages {
        let frames = (k < spread.radar_voyages).then_some(spread.frames_every_s);
        record_voyage_with_frames(reference_scenario(sc, spread, k), db, "sim", true, spread.minutes, frames)?;
        progress(k + 1, spread.voyages);
    }
    Ok(())
}

/// The reference voyages of a database as a library (elapsed time from each voyage's first fix).
pub fn load_history(db: &VoyageDb) -> Result<HistoryLibrary, VoyageError> {
    let mut lib = HistoryLibrary::default();
    for (name, fixes) in db.reference_tracks()? {
        let Some(&(t0, _)) = fixes.first() else { continue };
        lib.push(&name, fixes.into_iter().map(|(t, p)| (t.seconds_since(t0), p)));
    }
    Ok(lib)
}

/// FNV-1a over `bytes`, from `h`: a stable hash of names and contents, not a defence.
pub(crate) fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100_0000_01b3);
    }
    h
}

/// Where the demo keeps its library.
pub use crate::core::dirs::cache_dir;

/// The library file for a scenario: the name carries a hash of everything that shapes it.
pub fn library_path(sc: &Scenario, spread: &LibrarySpread, dir: &Path) -> PathBuf {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    h = fnv1a(std::fs::read(&sc.file).unwrap_or_default().as_slice(), h);
    h = fnv1a(format!("{:?}{:?}{LIBRARY_VERSION}", sc.route.waypoints, spread).as_bytes(), h);
    let stem = sc
        .file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scenario".into());
    dir.join(format!("library-{stem}-{h:016x}.db"))
}

/// Removes half-built copies of `path` left by a build that was killed: those whose process is
/// gone (where the system says so; elsewhere they are left).
fn remove_abandoned_builds(path: &Path) {
    let (Some(dir), Some(stem)) = (path.parent(), path.file_stem().and_then(|s| s.to_str())) else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let prefix = format!("{stem}.building-");
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix(&prefix)).and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        let proc_dir = Path::new("/proc");
        if proc_dir.is_dir() && !proc_dir.join(pid.to_string()).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Opens the scenario's library in `dir`, building it first if it is not there.
pub fn default_library(
    sc: &Scenario,
    spread: &LibrarySpread,
    dir: &Path,
    progress: impl FnMut(usize, usize),
) -> anyhow::Result<(PathBuf, HistoryLibrary, crate::core::fix::RadarLibrary)> {
    use anyhow::Context;
    let path = library_path(sc, spread, dir);
    if !path.exists() {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the library directory", dir.display()))?;
        // build beside it and rename, so an interrupted build leaves no half library
        remove_abandoned_builds(&path);
        let tmp = path.with_extension(format!("building-{}", std::process::id()));
        let _ = std::fs::remove_file(&tmp);
        {
            let mut db = VoyageDb::create(&tmp)?;
            simulate_reference_voyages(sc, spread, &mut db, progress)?;
            db.checkpoint()?;
        }
        std::fs::rename(&tmp, &path).with_context(|| format!("{}: cannot move the new library into place", path.display()))?;
    }
    let db = VoyageDb::open_read_only(&path)?;
    let (history, radar) = (load_history(&db)?, db.radar_library()?);
    Ok((path, history, radar))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_killed_builds_half_library_is_removed_a_running_ones_is_not() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("library-demo-0123.db");
        // no process has a PID above the kernel's limit (2^22)
        let killed = dir.path().join("library-demo-0123.building-4999999");
        let running = dir.path().join(format!("library-demo-0123.building-{}", std::process::id()));
        let other = dir.path().join("library-other-4567.building-4999999");
        for f in [&killed, &running, &other] {
            std::fs::write(f, b"half").unwrap();
        }
        remove_abandoned_builds(&path);
        assert!(!killed.exists());
        assert!(running.exists() && other.exists());
    }
}
