//! `lookout chart info` and `lookout chart depth` on the real NOAA cell, checked against a second,
//! minimal reading of its bytes written here: ISO 8211 leaders and directories, then the fixed
//! binary layouts of four S-57 fields (S-57 3.1 Part 3 §7): DSPM (COMF, SOMF), FRID (class and
//! update instruction), VRID and SG3D (soundings as 3-D nodes). It shares nothing with
//! `lookout::core::enc` but the catalogue's names of the class codes.

use crate::util::{lookout, root};
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

fn cell_file(n: u32) -> PathBuf {
    root().join(format!("assets/charts/US4MD81M/US4MD81M.{n:03}"))
}

/// One data record's fields, by tag.
type Fields<'a> = Vec<(&'a str, &'a [u8])>;

/// Every record's fields after the DDR (the first record).
fn records(bytes: &[u8]) -> Vec<Fields<'_>> {
    let num = |b: &[u8]| std::str::from_utf8(b).unwrap().trim().parse::<usize>().unwrap();
    let mut out = Vec::new();
    let mut at = 0;
    while at + 24 <= bytes.len() {
        let leader = &bytes[at..at + 24];
        let (len, base) = (num(&leader[0..5]), num(&leader[12..17]));
        let (size_len, size_pos, size_tag) = (num(&leader[20..21]), num(&leader[21..22]), num(&leader[23..24]));
        let entry = size_tag + size_len + size_pos;
        let mut fields = Vec::new();
        let mut d = at + 24;
        while bytes[d] != 0x1e {
            let tag = std::str::from_utf8(&bytes[d..d + size_tag]).unwrap();
            let flen = num(&bytes[d + size_tag..d + size_tag + size_len]);
            let fpos = num(&bytes[d + size_tag + size_len..d + entry]);
            fields.push((tag, &bytes[at + base + fpos..at + base + fpos + flen]));
            d += entry;
        }
        if at > 0 {
            out.push(fields);
        }
        at += len;
    }
    out
}

fn u32_at(b: &[u8], i: usize) -> u32 {
    u32::from_le_bytes(b[i..i + 4].try_into().unwrap())
}
fn i32_at(b: &[u8], i: usize) -> i32 {
    i32::from_le_bytes(b[i..i + 4].try_into().unwrap())
}

fn field<'a>(r: &Fields<'a>, tag: &str) -> Option<&'a [u8]> {
    r.iter().find(|(t, _)| *t == tag).map(|(_, b)| *b)
}

/// Feature records per class code, the base and its first `updates` updates applied (RUIN 1
/// insert, 2 delete, 3 modify).
fn classes_after_updates(updates: u32) -> BTreeMap<u16, usize> {
    let mut features: HashMap<u32, u16> = HashMap::new();
    for n in 0..=updates {
        let bytes = std::fs::read(cell_file(n)).unwrap();
        for r in records(&bytes) {
            let Some(frid) = field(&r, "FRID") else { continue };
            let (rcid, objl, ruin) = (u32_at(frid, 1), u16::from_le_bytes([frid[7], frid[8]]), frid[11]);
            match ruin {
                1 => assert!(features.insert(rcid, objl).is_none(), "feature {rcid} inserted twice"),
                2 => assert!(features.remove(&rcid).is_some(), "feature {rcid} deleted but absent"),
                _ => {}
            }
        }
    }
    let mut by_class = BTreeMap::new();
    for objl in features.values() {
        *by_class.entry(*objl).or_default() += 1;
    }
    by_class
}

/// The base cell's soundings: latitude, longitude, depth in metres.
fn soundings_of_the_base() -> Vec<(f64, f64, f64)> {
    let bytes = std::fs::read(cell_file(0)).unwrap();
    let recs = records(&bytes);
    let dspm = recs.iter().find_map(|r| field(r, "DSPM")).unwrap();
    let (comf, somf) = (u32_at(dspm, 16) as f64, u32_at(dspm, 20) as f64);
    let mut out = Vec::new();
    for r in &recs {
        let Some(sg3d) = field(r, "SG3D") else { continue };
        // 12 bytes a sounding, then the field terminator
        for s in sg3d[..sg3d.len() - 1].chunks_exact(12) {
            out.push((i32_at(s, 0) as f64 / comf, i32_at(s, 4) as f64 / comf, i32_at(s, 8) as f64 / somf));
        }
    }
    out
}

#[test]
fn chart_info_counts_each_class_as_a_second_reading_of_the_bytes_does() {
    let expected = classes_after_updates(3);
    let (code, out, err) = lookout(&["chart", "info", cell_file(0).to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("class,count"));
    let got: BTreeMap<u16, usize> = lines
        .map(|l| {
            let (class, n) = l.split_once(',').unwrap();
            let code = lookout::core::enc::catalogue::class_code(class).unwrap_or_else(|| panic!("class {class}"));
            (code, n.parse().unwrap())
        })
        .collect();
    assert_eq!(got, expected);
    assert_eq!(expected.values().sum::<usize>(), 7339);
    // the updates are in it: the base alone has 7 334 records, and other counts
    let base = classes_after_updates(0);
    assert_eq!(base.values().sum::<usize>(), 7334);
    assert_ne!(base, expected);
}

#[test]
fn chart_depth_puts_every_sounding_in_water_no_shallower_than_it() {
    // the base cell alone, as the soundings read here are the base's (update 1 moves a few)
    let soundings = soundings_of_the_base();
    assert!(soundings.len() > 3000, "{}", soundings.len());
    let sample: Vec<&(f64, f64, f64)> = soundings.iter().step_by(7).collect();
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("US4MD81M.000");
    std::fs::copy(cell_file(0), &base).unwrap();
    let points = dir.path().join("p.csv");
    let mut csv = String::from("lat,lon\n");
    for (lat, lon, _) in &sample {
        csv += &format!("{lat},{lon}\n");
    }
    // beyond the cell's extent (38.35–39.05 N, 76.62–76.00 W)
    csv += "38.0,-76.3\n";
    std::fs::write(&points, csv).unwrap();
    let (code, out, err) = lookout(&["chart", "depth", base.to_str().unwrap(), "--points", points.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<Vec<&str>> = out.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(out.lines().next(), Some("lat,lon,area,drval1_m,drval2_m"));
    assert_eq!(rows.len(), sample.len() + 1);
    for (row, (lat, lon, depth_m)) in rows.iter().zip(&sample) {
        assert_eq!((row[0].parse::<f64>().unwrap(), row[1].parse::<f64>().unwrap()), (*lat, *lon));
        assert_eq!(row[2], "depth", "sounding {depth_m} m at {lat},{lon}: {row:?}");
        let least: f64 = row[3].parse().unwrap();
        assert!(*depth_m >= least - 0.05, "sounding {depth_m} m at {lat},{lon} in an area from {least} m");
    }
    assert_eq!(rows.last().unwrap()[2..], ["none", "", ""]);
}

#[test]
fn chart_depth_names_a_bad_row_by_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("p.csv");
    std::fs::write(&points, "lat,lon\n38.7,-76.4\n38.7,west\n").unwrap();
    let (code, _, err) = lookout(&["chart", "depth", cell_file(0).to_str().unwrap(), "--points", points.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("p.csv:3: lon 'west' is not a number"), "{err}");
}

/// Land where the world says it is: the Maryland State House in Annapolis (38.9787° N,
/// 76.4911° W) and Stevensville on Kent Island (38.98° N, 76.32° W).
#[test]
fn chart_depth_finds_annapolis_and_kent_island_on_land() {
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("p.csv");
    std::fs::write(&points, "lat,lon\n38.9787,-76.4911\n38.98,-76.32\n").unwrap();
    let (code, out, err) = lookout(&["chart", "depth", cell_file(0).to_str().unwrap(), "--points", points.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "lat,lon,area,drval1_m,drval2_m\n38.9787,-76.4911,land,,\n38.98,-76.32,land,,\n");
}

/// Update 1 sets the dredged area 4367's least depth to 1.6 m: `chart depth` says so inside it
/// with the updates beside the cell, and not with the base alone.
#[test]
fn an_update_changes_the_depth_chart_depth_gives() {
    use lookout::core::enc::seabed::{Seabed, SeabedIndex};
    use lookout::core::enc::{Cell, Geometry};
    let cell = Cell::open(&cell_file(0)).unwrap();
    let index = SeabedIndex::new(&cell);
    let area = cell.features.iter().find(|f| f.id == 4367).unwrap();
    let Geometry::Area(rings) = &area.geometry else { panic!("{area:?}") };
    let ring = &rings[0].points;
    let inside = (0..ring.len())
        .flat_map(|i| (1..8).map(move |k| (i, (i + k * ring.len() / 8) % ring.len())))
        .map(|(i, j)| lookout::core::geo::LatLon::new((ring[i].lat_deg + ring[j].lat_deg) / 2.0, (ring[i].lon_deg + ring[j].lon_deg) / 2.0))
        .find(|p| matches!(index.at(*p), Seabed::Depth { feature: 4367, .. }))
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("US4MD81M.000");
    std::fs::copy(cell_file(0), &base).unwrap();
    let points = dir.path().join("p.csv");
    std::fs::write(&points, format!("lat,lon\n{},{}\n", inside.lat_deg, inside.lon_deg)).unwrap();
    let depth_of = |cell: &std::path::Path| {
        let (code, out, err) = lookout(&["chart", "depth", cell.to_str().unwrap(), "--points", points.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        out.lines().nth(1).unwrap().split(',').nth(3).unwrap().to_string()
    };
    assert_eq!(depth_of(&cell_file(0)), "1.6");
    let before = depth_of(&base);
    assert_ne!(before, "1.6", "the base alone");
    assert!(!before.is_empty());
}

/// A copy of the cell renamed US5MD81X with its compilation scale (DSPM CSCL, bytes 8–11)
/// set to `scale`, written byte for byte beside its updates.
fn renamed_copy(dir: &std::path::Path, scale: u32) -> PathBuf {
    for n in 0..=3 {
        let mut bytes = std::fs::read(cell_file(n)).unwrap();
        for i in 0..bytes.len().saturating_sub(8) {
            if &bytes[i..i + 8] == b"US4MD81M" {
                bytes[i..i + 8].copy_from_slice(b"US5MD81X");
            }
        }
        if n == 0 {
            let at = {
                let recs = records(&bytes);
                let dspm = recs.iter().find_map(|r| field(r, "DSPM")).unwrap();
                dspm.as_ptr() as usize - bytes.as_ptr() as usize + 8
            };
            assert_eq!(u32_at(&bytes, at), 80_000);
            bytes[at..at + 4].copy_from_slice(&scale.to_le_bytes());
        }
        std::fs::write(dir.join(format!("US5MD81X.{n:03}")), bytes).unwrap();
    }
    dir.join("US5MD81X.000")
}

/// Given two cells over the same water, the larger scale answers, whichever is named first.
#[test]
fn chart_depth_over_two_cells_answers_from_the_larger_scale() {
    let dir = tempfile::tempdir().unwrap();
    let points = dir.path().join("p.csv");
    std::fs::write(&points, "lat,lon\n38.9787,-76.4911\n38.7,-76.4\n").unwrap();
    for (scale, answers) in [(20_000, "US5MD81X.000"), (200_000, "US4MD81M.000")] {
        let copy = renamed_copy(dir.path(), scale);
        for cells in [[&copy, &cell_file(0)], [&cell_file(0), &copy]] {
            let (code, out, err) = lookout(&[
                "chart",
                "depth",
                cells[0].to_str().unwrap(),
                cells[1].to_str().unwrap(),
                "--points",
                points.to_str().unwrap(),
            ]);
            assert_eq!(code, 0, "{err}");
            let lines: Vec<&str> = out.lines().collect();
            assert_eq!(lines[0], "lat,lon,area,drval1_m,drval2_m,cell");
            assert!(lines[1].starts_with("38.9787,-76.4911,land,,,"), "{out}");
            assert!(lines[1..].iter().all(|l| l.ends_with(answers)), "1:{scale}: {out}");
        }
    }
}
