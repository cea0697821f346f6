//! The `lookout track` files: plots and own ship in, tracks out (DESIGN.md, headless verbs).
//!
//! - plots: `scan,time_s,range_m,bearing_deg[,amplitude]`, bearing true from own ship; one scan
//!   is the rows with one `scan` value, and scans must not go backwards;
//! - own ship: `time_s,x_m,y_m,hdg_deg` in a local east/north plane (no file: stationary at the
//!   origin); its position at a plot's time is interpolated, its velocity the slope between
//!   the samples around that time;
//! - tracks: `scan,time_s,track_id,status,x_m,y_m,range_m,bearing_deg,course_deg,speed_kn,
//!   rel_course_deg,rel_speed_kn,cpa_nm,tcpa_min,frame`, one row per track per scan. `frame`
//!   says what the positions and directions are in (the engine's `RadarFrame::csv_name`): `chart` (the
//!   plane, true motion), `north_up` (around the antenna, relative motion) or `head_up`
//!   (around the antenna, bearings and courses from the bow).
//!
//! A missing column or a malformed number is a [`TrackCsvError`] naming the file, line and field.

use super::{OwnMotion, Plot, TrackReport, Tracker, TrackerConfig};
use crate::core::csvutil::{CsvError, read_table};
use crate::core::geo::{EastNorth, NM_M};
use crate::core::sensors::UtcTime;
use std::path::Path;

/// Errors of the track files (the shared CSV table error).
pub type TrackCsvError = CsvError;

/// Own ship samples, sorted by time.
#[derive(Debug, Clone, Default)]
pub struct OwnTrack {
    pub samples: Vec<(f64, EastNorth, f64)>,
}

impl OwnTrack {
    pub fn motion_at(&self, t: f64) -> OwnMotion {
        let s = &self.samples;
        if s.is_empty() {
            return OwnMotion {
                position: EastNorth::default(),
                velocity: EastNorth::default(),
            };
        }
        if s.len() == 1 {
            return OwnMotion {
                position: s[0].1,
                velocity: EastNorth::default(),
            };
        }
        let k = s.partition_point(|x| x.0 <= t).clamp(1, s.len() - 1);
        let (a, b) = (&s[k - 1], &s[k]);
        let dt = (b.0 - a.0).max(1e-9);
        let v = (b.1 - a.1) * (1.0 / dt);
        OwnMotion {
            position: a.1 + v * (t - a.0),
            velocity: v,
        }
    }
}

pub fn read_own(path: &Path) -> Result<OwnTrack, TrackCsvError> {
    let (t, c) = read_table(path, &["time_s", "x_m", "y_m", "hdg_deg"])?;
    let mut samples = Vec::new();
    for row in &t.rows {
        samples.push((t.num(row, c[0])?, EastNorth::new(t.num(row, c[1])?, t.num(row, c[2])?), t.num(row, c[3])?));
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(OwnTrack { samples })
}

/// Plots grouped by scan, in file order; each plot placed at own ship's interpolated position.
pub fn read_plots(path: &Path, own: &OwnTrack) -> Result<Vec<(i64, Vec<Plot>)>, TrackCsvError> {
    let (t, c) = read_table(path, &["scan", "time_s", "range_m", "bearing_deg"])?;
    let amp = t.header.iter().position(|h| h == "amplitude");
    let mut scans: Vec<(i64, Vec<Plot>)> = Vec::new();
    for row in &t.rows {
        let scan_f = t.num(row, c[0])?;
        if scan_f.fract() != 0.0 {
            return Err(TrackCsvError::Bad {
                file: t.file.clone(),
                line: row.0,
                what: format!("scan '{scan_f}' is not a whole number"),
            });
        }
        let scan = scan_f as i64;
        let time_s = t.num(row, c[1])?;
        let range_m = t.num(row, c[2])?;
        let bearing_deg = t.num(row, c[3])?;
        if range_m < 0.0 {
            return Err(TrackCsvError::Bad {
                file: t.file.clone(),
                line: row.0,
                what: format!("range_m {range_m} is negative"),
            });
        }
        let amplitude = match amp {
            Some(a) => t.num(row, a)?,
            None => 0.0,
        };
        match scans.last() {
            Some((last, _)) if scan < *last => {
                return Err(TrackCsvError::Bad {
                    file: t.file.clone(),
                    line: row.0,
                    what: format!("scan {scan} comes after scan {last}: scans must not go backwards"),
                });
            }
            Some((last, _)) if scan == *last => {}
            _ => scans.push((scan, Vec::new())),
        }
        let antenna = own.motion_at(time_s).position;
        if let Some(s) = scans.last_mut() {
            s.1.push(Plot {
                amplitude,
                ..Plot::measured(UtcTime::from_seconds(time_s), range_m, bearing_deg, antenna)
            });
        }
    }
    Ok(scans)
}

/// Runs the tracker over the scans and writes the tracks CSV.
/// The header of T.csv (`lookout track --out`, `lookout replay --tracks`).
pub const TRACK_CSV_HEADER: &str =
    "scan,time_s,track_id,status,x_m,y_m,range_m,bearing_deg,course_deg,speed_kn,rel_course_deg,rel_speed_kn,cpa_nm,tcpa_min,frame";

/// One track of one scan as a T.csv row (with its line end), in the tracker's frame (named as
/// the `frame` column says it).
pub fn track_csv_row(scan: i64, time_s: f64, r: &TrackReport, frame: &str) -> String {
    format!(
        "{scan},{time_s:.3},{},{},{:.1},{:.1},{:.1},{:.2},{:.2},{:.2},{:.2},{:.2},{:.3},{:.2},{}\n",
        r.id,
        r.status.label(),
        r.position.east_m,
        r.position.north_m,
        r.range_m,
        r.bearing_deg,
        r.course_deg,
        r.speed_kn,
        r.rel_course_deg,
        r.rel_speed_kn,
        r.cpa_m / NM_M,
        r.tcpa_s / 60.0,
        frame
    )
}

pub fn track_to_csv(scans: &[(i64, Vec<Plot>)], own: &OwnTrack, config: TrackerConfig) -> String {
    let mut out = format!("{TRACK_CSV_HEADER}\n");
    let mut tracker = Tracker::new(config);
    for (scan, plots) in scans {
        let Some(t) = plots.iter().map(|p| p.time).max() else { continue };
        let om = own.motion_at(t.seconds());
        tracker.step(plots, &om);
        for r in tracker.reports(t, &om) {
            // true bearings from own ship in the own-ship file's plane
            out.push_str(&track_csv_row(*scan, t.seconds(), &r, "chart"));
        }
    }
    out
}
