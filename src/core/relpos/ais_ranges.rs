//! Real ranges between ships, from recorded AIS tracks (the Solent case of the study).
//!
//! Reads a CSV of AIS position reports with the columns `Time, MMSI, Latitude_degrees,
//! Longitude_degrees, COG_degrees, SOG_knots` (the Stone Soup Solent extract). Every minute,
//! each vessel's position is its nearest report within a minute, moved on by its COG/SOG to
//! the minute; then every vessel in turn is own ship and the ranges to all the others are
//! taken. A row that cannot be used (a longitude out of range, a missing field) is skipped and
//! reported with its line, and does not stop the rest; so is a report that puts its vessel
//! where it cannot be — farther from both its neighbouring reports than [`MAX_PLAUSIBLE_KN`]
//! allows (the Solent file has one such longitude, 54.8° E among reports at 1.1° W).

use crate::core::geo::{EastNorth, KN_MS, LatLon, LocalPlane, distance_m};
use crate::core::sensors::UtcTime;
use std::collections::BTreeMap;
use std::path::Path;

/// Errors that stop reading an AIS file (the shared CSV table error).
pub type AisCsvError = crate::core::csvutil::CsvError;

/// Faster than any ship: a report implying this speed from both its neighbours is a bad fix.
pub const MAX_PLAUSIBLE_KN: f64 = 60.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AisReport {
    /// Line in the CSV file.
    pub line: u64,
    pub time: UtcTime,
    pub mmsi: u32,
    pub position: LatLon,
    pub cog_deg: f64,
    pub sog_kn: f64,
}

/// Reports read, and the rows skipped with why.
#[derive(Debug, Clone, Default)]
pub struct AisTracks {
    pub reports: Vec<AisReport>,
    pub skipped: Vec<String>,
}

pub fn read_ais_csv(path: &Path) -> Result<AisTracks, AisCsvError> {
    let (table, c) = crate::core::csvutil::read_table(path, &["Time", "MMSI", "Latitude_degrees", "Longitude_degrees", "COG_degrees", "SOG_knots"])?;
    let file = table.file.clone();
    let mut out = AisTracks::default();
    for row in &table.rows {
        let line = row.0;
        let field = |i: usize| row.1.get(c[i]).map(String::as_str).unwrap_or("");
        let parsed = (|| -> Result<AisReport, String> {
            let time = UtcTime::parse_iso(field(0)).ok_or_else(|| format!("{file}:{line}: Time '{}' is not a date and time", field(0)))?;
            let mmsi = field(1)
                .parse::<u32>()
                .map_err(|_| format!("{file}:{line}: MMSI '{}' is not a number", field(1)))?;
            let num = |i: usize| table.num(row, c[i]).map_err(|e| e.to_string());
            let position = LatLon::new(num(2)?, num(3)?);
            if !position.is_valid() {
                return Err(format!(
                    "{file}:{line}: position lat {} lon {} is out of range",
                    position.lat_deg, position.lon_deg
                ));
            }
            Ok(AisReport {
                line,
                time,
                mmsi,
                position,
                cog_deg: num(4)?,
                sog_kn: num(5)?,
            })
        })();
        match parsed {
            Ok(r) => out.reports.push(r),
            Err(e) => out.skipped.push(e),
        }
    }
    drop_impossible_jumps(&mut out, &file);
    Ok(out)
}

fn drop_impossible_jumps(tracks: &mut AisTracks, file: &str) {
    let mut by_ship: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (i, r) in tracks.reports.iter().enumerate() {
        by_ship.entry(r.mmsi).or_default().push(i);
    }
    let mut bad = vec![false; tracks.reports.len()];
    let speed_kn = |a: &AisReport, b: &AisReport| distance_m(a.position, b.position) / (b.time.seconds_since(a.time).abs().max(1.0)) / KN_MS;
    for idx in by_ship.values_mut() {
        idx.sort_by_key(|&i| tracks.reports[i].time);
        for k in 0..idx.len() {
            let r = &tracks.reports[idx[k]];
            let prev = k.checked_sub(1).map(|j| &tracks.reports[idx[j]]);
            let next = idx.get(k + 1).map(|&j| &tracks.reports[j]);
            let too_fast = |o: Option<&AisReport>| o.is_none_or(|o| speed_kn(o, r) > MAX_PLAUSIBLE_KN);
            if (prev.is_some() || next.is_some()) && too_fast(prev) && too_fast(next) {
                bad[idx[k]] = true;
            }
        }
    }
    let mut i = 0;
    tracks.reports.retain(|r| {
        let keep = !bad[i];
        i += 1;
        if !keep {
            tracks.skipped.push(format!(
                "{file}:{}: MMSI {} at lat {} lon {} is farther from its neighbouring reports than {MAX_PLAUSIBLE_KN} kn allows",
                r.line, r.mmsi, r.position.lat_deg, r.position.lon_deg
            ));
        }
        keep
    });
}

/// Ranges, metres, from every vessel to every other, once a minute (each vessel in turn as own
/// ship, so each pair appears twice).
pub fn ranges_between_ships(tracks: &AisTracks) -> Vec<f64> {
    let mut by_ship: BTreeMap<u32, Vec<AisReport>> = BTreeMap::new();
    for r in &tracks.reports {
        by_ship.entry(r.mmsi).or_default().push(*r);
    }
    for v in by_ship.values_mut() {
        v.sort_by_key(|r| r.time);
    }
    let (Some(t0), Some(t1)) = (tracks.reports.iter().map(|r| r.time).min(), tracks.reports.iter().map(|r| r.time).max()) else {
        return Vec::new();
    };
    let mut ranges = Vec::new();
    let mut t = t0;
    while t <= t1 {
        let mut here: Vec<LatLon> = Vec::new();
        for reps in by_ship.values() {
            let k = reps.partition_point(|r| r.time < t);
            let near = [k.checked_sub(1), Some(k)]
                .into_iter()
                .flatten()
                .filter_map(|i| reps.get(i))
                .min_by_key(|r| (r.time.0 - t.0).abs());
            if let Some(r) = near.filter(|r| (r.time.0 - t.0).abs() <= 60_000_000) {
                let dt = t.seconds_since(r.time);
                let moved = if r.sog_kn < 50.0 {
                    EastNorth::from_polar(r.sog_kn * KN_MS * dt, r.cog_deg)
                } else {
                    EastNorth::default()
                };
                here.push(LocalPlane::new(r.position).to_latlon(moved));
            }
        }
        for (i, a) in here.iter().enumerate() {
            for (j, b) in here.iter().enumerate() {
                if i != j {
                    ranges.push(distance_m(*a, *b));
                }
            }
        }
        t = t.plus_seconds(60.0);
    }
    ranges
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solent_file_reads_and_its_bad_longitude_is_skipped_by_line() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ais/solent_ais_20160112_part_a.csv");
        let t = read_ais_csv(&p).unwrap();
        assert_eq!(t.reports.len(), 9146);
        assert_eq!(t.skipped.len(), 1, "{:?}", t.skipped);
        assert!(
            t.skipped[0].contains(":3965: MMSI 245188000") && t.skipped[0].contains("lon 54.83172"),
            "{}",
            t.skipped[0]
        );
        let ranges = ranges_between_ships(&t);
        assert!(ranges.iter().all(|d| d.is_finite() && *d >= 0.0));
        assert!(ranges.iter().filter(|d| **d <= 1000.0).count() > 1000);
    }

    #[test]
    fn broken_rows_are_reported_not_fatal() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        std::fs::write(&p, "Time,MMSI,Latitude_degrees,Longitude_degrees,COG_degrees,SOG_knots\n2016-01-12 13:02:11,1,50.7,-1.1,10,5\nnot a time,2,50.7,-1.1,10,5\n2016-01-12 13:02:12,3,50.7,west,10,5\n2016-01-12 13:02:13,4,50.7\n").unwrap();
        let t = read_ais_csv(&p).unwrap();
        assert_eq!(t.reports.len(), 1);
        assert!(t.skipped[0].contains("a.csv:3: Time 'not a time'"), "{:?}", t.skipped);
        assert!(t.skipped[1].contains("a.csv:4: Longitude_degrees 'west' is not a number"), "{:?}", t.skipped);
        assert!(
            t.skipped[2].contains("a.csv:5: Longitude_degrees '' is not a number"),
            "a short row is skipped too: {:?}",
            t.skipped
        );
        std::fs::write(&p, "time,mmsi\n").unwrap();
        assert!(read_ais_csv(&p).unwrap_err().to_string().contains("no column 'Time'"));
    }
}
