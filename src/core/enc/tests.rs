//! The ENC reader on the real NOAA cell US4MD81M (Chesapeake Bay) and on damaged copies of it.
//! The figures checked were counted independently of this reader, from the files' bytes: 7 334
//! feature records in the base cell; update 1 inserts 6 and deletes 2, update 2 inserts 1, so
//! 7 339 after the three; update 1 sets the dredged area 4367's DRVAL1 to 1.6 m.

use super::*;
use proptest::prelude::*;

pub(crate) fn cell_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/charts/US4MD81M/US4MD81M.000")
}

/// The cell's files copied into a temporary folder, but those numbered in `leave_out`.
fn copy_without(leave_out: &[u32]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    for n in 0..=3u32 {
        if !leave_out.contains(&n) {
            let from = cell_path().with_extension(format!("{n:03}"));
            std::fs::copy(&from, dir.path().join(from.file_name().unwrap())).unwrap();
        }
    }
    let base = dir.path().join("US4MD81M.000");
    (dir, base)
}

#[test]
fn the_real_cell_reads_with_its_three_updates_applied() {
    let c = Cell::open(&cell_path()).unwrap();
    assert!(c.notes.is_empty(), "{:#?}", c.notes);
    assert_eq!((c.info.edition, c.info.update, c.info.compilation_scale, c.files.len()), (31, 3, 80_000, 4));
    assert_eq!(c.features.len(), 7339);
    let dredged = c.features.iter().find(|f| f.id == 4367).unwrap();
    assert_eq!((dredged.acronym.as_str(), dredged.number("DRVAL1")), ("DRGARE", Some(1.6)));
    // the base alone: the update's figures are not there
    let (_dir, base) = copy_without(&[1, 2, 3]);
    let b = Cell::open(&base).unwrap();
    assert_eq!((b.features.len(), b.info.update), (7334, 0));
    assert_ne!(b.features.iter().find(|f| f.id == 4367).unwrap().number("DRVAL1"), Some(1.6));
}

#[test]
fn features_have_their_geometry_and_attributes() {
    let c = Cell::open(&cell_path()).unwrap();
    // the chart lies in Chesapeake Bay between Cove Point and Hackett Point
    let (sw, ne) = c.bounds().unwrap();
    assert!(
        sw.lat_deg > 38.3 && ne.lat_deg < 39.1 && sw.lon_deg > -76.7 && ne.lon_deg < -75.9,
        "{sw:?} {ne:?}"
    );
    let mut depth_areas = 0;
    for f in c.of_class("DEPARE") {
        let Geometry::Area(rings) = &f.geometry else {
            panic!("DEPARE {} is not an area: {:?}", f.id, f.geometry)
        };
        assert!(
            rings[0].exterior && rings.iter().all(|r| r.points.len() >= 4 && r.points.first() == r.points.last()),
            "DEPARE {}",
            f.id
        );
        let (d1, d2) = (f.number("DRVAL1").unwrap(), f.number("DRVAL2").unwrap());
        assert!((-10.0..=60.0).contains(&d1) && d2 >= d1, "DEPARE {}: {d1} … {d2}", f.id);
        depth_areas += 1;
    }
    assert_eq!(depth_areas, 525);
    // soundings: depths in metres (SOMF), the bay's few to some 40 m
    let mut soundings: Vec<f64> = Vec::new();
    for f in c.of_class("SOUNDG") {
        let Geometry::Soundings(s) = &f.geometry else {
            panic!("SOUNDG {} is {:?}", f.id, f.geometry)
        };
        soundings.extend(s.iter().map(|(_, d)| *d));
    }
    assert!(
        soundings.len() > 1000 && soundings.iter().all(|d| (-5.0..60.0).contains(d)),
        "{} soundings",
        soundings.len()
    );
    assert!(
        c.of_class("BOYLAT")
            .all(|f| matches!(f.geometry, Geometry::Point(_)) && f.attribute("COLOUR").is_some())
    );
    assert!(
        c.of_class("COALNE")
            .all(|f| matches!(&f.geometry, Geometry::Line(parts) if parts.iter().all(|p| p.len() >= 2)))
    );
    assert!(c.of_class("LIGHTS").any(|f| f.attribute("LITCHR").is_some() && f.attribute("SIGPER").is_some()));
}

#[test]
fn a_missing_update_stops_the_updates_there_and_is_said() {
    let (_dir, base) = copy_without(&[2]);
    let c = Cell::open(&base).unwrap();
    assert_eq!(c.info.update, 1, "{:#?}", c.notes);
    assert_eq!(c.features.len(), 7334 + 6 - 2);
    assert!(
        c.notes.iter().any(|n| n.contains("US4MD81M.003") && n.contains("update 2 is missing")),
        "{:#?}",
        c.notes
    );
}

#[test]
fn a_truncated_cell_keeps_what_came_before_and_names_the_file_and_record() {
    let (dir, base) = copy_without(&[1, 2, 3]);
    let data = std::fs::read(&base).unwrap();
    // cut at 9/10, among the feature records (the vectors all come before them): the 5 468
    // feature records whole before the cut are kept, with their geometry
    std::fs::write(&base, &data[..data.len() * 9 / 10]).unwrap();
    let c = Cell::open(&base).unwrap();
    let note = c
        .notes
        .iter()
        .find(|n| n.contains("US4MD81M.000") && n.contains("truncated"))
        .unwrap_or_else(|| panic!("{:#?}", c.notes));
    assert!(note.contains("record ") && note.contains("byte "), "{note}");
    assert_eq!(c.features.len(), 5468);
    assert_eq!(c.notes.len(), 1, "{:#?}", c.notes);
    drop(dir);
    // not a cell at all
    let junk = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(junk.path(), b"hello").unwrap();
    let e = Cell::open(junk.path()).unwrap_err().to_string();
    assert!(e.contains("not an S-57 cell") && e.contains("record 0"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    /// Damaged bytes anywhere in an update, or in the first part of the cell, never panic.
    #[test]
    fn damaged_bytes_never_panic(flips in proptest::collection::vec((0usize..40_000, any::<u8>()), 1..12), cut in 0usize..40_000, which in 0u32..2) {
        let file = cell_path().with_extension(if which == 0 { "001" } else { "000" });
        let mut data = std::fs::read(file).unwrap();
        data.truncate(data.len().min(40_000));
        for (at, b) in flips {
            let n = data.len();
            data[at % n] = b;
        }
        data.truncate(cut.max(1).min(data.len()));
        let records = iso8211::read(&data);
        let mut ds = s57::Dataset { info: s57::DatasetInfo::of(&records).unwrap_or_default(), ..Default::default() };
        let _ = ds.apply(&records);
        for f in ds.features.values() {
            let _ = ds.geometry(f);
        }
    }
}

/// A pick report at "Annapolis Harbor Lighted Buoy 2": the buoy, its light, and the depth area
/// it lies in; nothing of the buoy 2 km away.
#[test]
fn a_pick_at_a_buoy_reports_the_buoy_its_light_and_the_area_under_it() {
    let c = Cell::open(&cell_path()).unwrap();
    let buoy = c
        .of_class("BOYLAT")
        .find(|f| f.attribute("OBJNAM") == Some("Annapolis Harbor Lighted Buoy 2"))
        .unwrap();
    let Geometry::Point(at) = buoy.geometry else { panic!() };
    let picked: Vec<&Feature> = c.features_at(at, 30.0).into_iter().map(|i| &c.features[i]).collect();
    let classes: Vec<&str> = picked.iter().map(|f| f.acronym.as_str()).collect();
    assert_eq!(picked[0].id, buoy.id, "{classes:?}");
    assert!(classes.contains(&"LIGHTS") && classes.contains(&"DEPARE"), "{classes:?}");
    // the points come first, then lines, then areas
    let first_area = picked.iter().position(|f| matches!(f.geometry, Geometry::Area(_))).unwrap();
    assert!(picked[first_area..].iter().all(|f| matches!(f.geometry, Geometry::Area(_))));
    let far = crate::core::geo::rhumb_direct(at, 90.0, 2000.0);
    assert!(c.features_at(far, 30.0).iter().all(|&i| c.features[i].id != buoy.id));
}

/// An update file given as the chart (a user picks US4MD81M.001 from the folder) is refused with
/// the base cell named: read alone it has no chart, and a route checked against it read clear.
#[test]
fn an_update_file_is_not_taken_for_the_cell() {
    let update = cell_path().with_extension("001");
    match Cell::open(&update) {
        Err(e @ EncError::UpdateNotCell { .. }) => {
            let text = e.to_string();
            assert!(text.contains("update 1") && text.contains("US4MD81M.000"), "{text}");
        }
        other => panic!("{:?}", other.map(|c| c.info.name)),
    }
    assert!(!Cell::open(&cell_path()).unwrap().info.revision);
}
