//! The portrayal rules on their own figures and on the real NOAA cell US4MD81M, whose depth
//! contours are the fathom and foot lines in metres: 1.8, 3.6, 5.4, 9.1, 10.9, 18.2 m.

use super::*;
use crate::core::enc::tests::cell_path;

fn real() -> (Cell, SeabedIndex) {
    let cell = Cell::open(&cell_path()).unwrap();
    let seabed = SeabedIndex::new(&cell);
    (cell, seabed)
}

#[test]
fn depth_areas_are_shaded_by_the_shallow_safety_and_deep_contours() {
    use ChartColour::*;
    let four = Mariner::default(); // shallow 2, safety 5, deep 10
    let two = Mariner { four_shades: false, ..four };
    let cases = [
        ((-1.2, 0.0), DEPIT, DEPIT),
        ((0.0, 1.8), DEPVS, DEPVS),
        ((1.8, 3.6), DEPVS, DEPVS),
        ((3.6, 5.4), DEPMS, DEPVS),
        ((5.4, 9.1), DEPMD, DEPDW),
        ((9.1, 10.9), DEPMD, DEPDW),
        ((10.9, 18.2), DEPDW, DEPDW),
    ];
    for ((d1, d2), in_four, in_two) in cases {
        assert_eq!(depth_shade(Some(d1), Some(d2), &four), in_four, "{d1}–{d2} m, four shades");
        assert_eq!(depth_shade(Some(d1), Some(d2), &two), in_two, "{d1}–{d2} m, two shades");
    }
}

#[test]
fn the_safety_contour_is_the_next_deeper_contour_the_chart_has() {
    let (cell, seabed) = real();
    for (wanted, drawn) in [(5.0, 5.4), (5.4, 5.4), (6.0, 9.1), (12.0, 18.2)] {
        let m = Mariner {
            safety_contour_m: wanted,
            ..Mariner::default()
        };
        let p = portray(&cell, &seabed, &m);
        assert_eq!(p.safety_contour_m, Some(drawn), "wanted {wanted} m");
        // the line runs along the natural depth areas of that contour: the shallowest of them
        // on its deep side starts at `drawn`
        let deep_sides = p
            .safety_edges
            .iter()
            .flat_map(|&e| &cell.area_edges[e].areas)
            .map(|&a| &cell.features[a])
            .filter(|f| f.acronym == "DEPARE")
            .filter_map(|f| f.number("DRVAL1"))
            .filter(|d| *d >= wanted);
        assert_eq!(deep_sides.min_by(f64::total_cmp), Some(drawn), "wanted {wanted} m");
        // the safety contour is in the base display, the other contours only in "all"
        assert!(
            p.items
                .iter()
                .filter(|i| cell.features[i.index].acronym == "DEPCNT")
                .all(|i| i.category == DisplayCategory::All
                    && matches!(
                        i.style,
                        Style::Line {
                            colour: ChartColour::DEPCN,
                            ..
                        }
                    ))
        );
    }
}

/// Each edge drawn as the safety contour parts water at least as deep as it from water that is
/// not, as the independent point-in-area search finds a few metres either side of it. For a
/// boat with a 2 m safety contour the cell's small-craft channels, dredged to 2.4 and 2.5 m,
/// are safe: their limits are the safety contour, where the cell has no 2 m line (DEPCNT
/// would have drawn 3.6 m round them, shutting the boat out).
#[test]
fn the_safety_contour_runs_along_the_depth_areas_edges_between_safe_and_unsafe_water() {
    let (cell, seabed) = real();
    for safety_m in [2.0, 9.0] {
        let edges = safety_edges(&cell, safety_m);
        let deep_sides = |i: usize| probe_either_side(&cell, &seabed, i, safety_m);
        let checked = edges
            .iter()
            .filter_map(|&i| deep_sides(i).map(|n| assert_eq!(n, 1, "{safety_m} m: edge {i}")))
            .count();
        assert!(checked >= 30, "{safety_m} m: {checked} of {} edges checked", edges.len());
        let along_dredged = edges
            .iter()
            .filter(|&&i| cell.area_edges[i].areas.iter().any(|&a| cell.features[a].acronym == "DRGARE"))
            .count();
        assert_eq!(along_dredged > 0, safety_m == 2.0, "{safety_m} m: {along_dredged} dredged limits");
        // and every other edge between two areas within the cell has the same water either side
        let others = (0..cell.area_edges.len())
            .filter(|i| !edges.contains(i) && !cell.area_edges[*i].cell_limit && cell.area_edges[*i].areas.len() == 2)
            .filter_map(|i| deep_sides(i).map(|n| assert_ne!(n, 1, "{safety_m} m: edge {i} is not drawn")))
            .count();
        assert!(others >= 30, "{safety_m} m: {others} other edges checked");
    }
}

/// How many sides, probed 4 m either side of the middle of edge `i`'s longest segment (one of
/// 20 m or more), are at least `safety_m` deep; `None` where no segment is long enough.
fn probe_either_side(cell: &Cell, seabed: &SeabedIndex, i: usize, safety_m: f64) -> Option<usize> {
    use crate::core::geo::{EastNorth, LocalPlane};
    let e = &cell.area_edges[i];
    let len = |w: &&[LatLon]| LocalPlane::new(w[0]).to_local(w[1]).norm_m();
    let w = e.points.windows(2).max_by(|x, y| len(x).total_cmp(&len(y)))?;
    let plane = LocalPlane::new(w[0]);
    let d = plane.to_local(w[1]);
    if d.norm_m() < 20.0 {
        return None;
    }
    let across = EastNorth::new(-d.north_m, d.east_m) * (4.0 / d.norm_m());
    let depth_at = |p: EastNorth| match seabed.at(plane.to_latlon(p)) {
        Seabed::Depth { drval1_m, .. } => Some(drval1_m.unwrap_or(-1.0)),
        _ => None,
    };
    let sides = [depth_at(d * 0.5 + across), depth_at(d * 0.5 - across)];
    Some(sides.iter().filter(|s| s.is_some_and(|d| d >= safety_m)).count())
}

/// The fish haven OBSTRN 3479 (an area with 4.5 m over it) lies in the 10.9 m channel: an
/// isolated danger for a safety contour of 5 m, drawn in the base display in magenta; for 3 m
/// (or 4 m: the mariner's value decides, as in S-52's UDWHAZ05) an ordinary obstruction, shown
/// only with "all".
#[test]
fn an_obstruction_is_an_isolated_danger_only_when_shallower_than_the_safety_contour() {
    let (cell, seabed) = real();
    let of = |safety: f64| {
        let m = Mariner {
            safety_contour_m: safety,
            ..Mariner::default()
        };
        portray(&cell, &seabed, &m)
            .items
            .into_iter()
            .find(|i| cell.features[i.index].id == 3479)
            .unwrap()
    };
    let deep_ship = of(5.0);
    assert_eq!(
        deep_ship.style,
        Style::Area {
            fill: None,
            edge: Some((ChartColour::CHMGD, 2.0, Dash::Dotted))
        }
    );
    assert_eq!(deep_ship.category, DisplayCategory::Base);
    assert_eq!(of(4.0).category, DisplayCategory::All);
    let shallow_ship = of(3.0);
    assert_eq!(
        shallow_ship.style,
        Style::Area {
            fill: None,
            edge: Some((ChartColour::CHBLK, 1.0, Dash::Dotted))
        }
    );
    assert_eq!(shallow_ship.category, DisplayCategory::All);
    // every point danger called isolated has less water than the contour, in deeper water; and
    // there are some, and some that are not
    let p = portray(&cell, &seabed, &Mariner::default());
    let dangers: Vec<(&Feature, bool)> = p
        .items
        .iter()
        .filter_map(|i| match i.style {
            Style::Point(Symbol::Danger { isolated, .. }) => Some((&cell.features[i.index], isolated)),
            _ => None,
        })
        .collect();
    assert!(dangers.iter().any(|d| d.1) && dangers.iter().any(|d| !d.1), "{} dangers", dangers.len());
    for (f, isolated) in dangers {
        let Geometry::Point(at) = f.geometry else { panic!() };
        // the default safety contour, 5 m
        let deep_around = seabed.least_depth_m(at).is_some_and(|d| d >= 5.0);
        let little_over = f.number("VALSOU").is_none_or(|d| d < 5.0);
        assert_eq!(isolated, deep_around && little_over, "{f:?}");
    }
}

#[test]
fn soundings_are_emphasised_at_the_safety_depth_and_shown_only_with_all() {
    let (cell, seabed) = real();
    let m = Mariner {
        safety_depth_m: 4.0,
        ..Mariner::default()
    };
    let p = portray(&cell, &seabed, &m);
    let soundings: Vec<&Portrayed> = p.items.iter().filter(|i| matches!(i.style, Style::Soundings(_))).collect();
    assert_eq!(soundings.len(), 56);
    for s in &soundings {
        let Style::Soundings(v) = &s.style else { unreachable!() };
        assert!(v.iter().all(|(_, d, shallow)| *shallow == (*d <= 4.0)));
        assert!(shown(s, DisplayCategory::All, 50_000.0) && !shown(s, DisplayCategory::Standard, 50_000.0));
    }
    // buoys: standard, with their SCAMIN (179 999 on this cell)
    let buoy = p.items.iter().find(|i| matches!(i.style, Style::Point(Symbol::Buoy { .. }))).unwrap();
    assert!(shown(buoy, DisplayCategory::Standard, 100_000.0) && !shown(buoy, DisplayCategory::Base, 100_000.0));
    assert!(!shown(buoy, DisplayCategory::All, 250_000.0), "beyond its SCAMIN");
    // bottom to top: filled areas, area limits, lines,
    // soundings, symbols
    let rank = |i: &Portrayed| match &i.style {
        Style::Area { fill: Some(_), .. } => 0,
        Style::Area { fill: None, .. } => 1,
        Style::Line { .. } => 2,
        Style::Soundings(_) => 3,
        Style::Point(_) => 4,
    };
    let ranks: Vec<u8> = p.items.iter().map(rank).collect();
    assert!(ranks.windows(2).all(|w| w[0] <= w[1]));
    assert!((0..=4).all(|r| ranks.contains(&r)), "every layer has something");
}

#[test]
fn lights_and_buoys_carry_their_chart_colours_and_description() {
    let (cell, seabed) = real();
    let p = portray(&cell, &seabed, &Mariner::default());
    let style = |id: u32| &p.items.iter().find(|i| cell.features[i.index].id == id).unwrap().style;
    // light 528: COLOUR 3, LITCHR 2, SIGGRP (1), SIGPER 4
    assert_eq!(
        style(528),
        &Style::Point(Symbol::Light {
            colour: ChartColour::LITRD,
            sector_deg: None,
            description: "Fl R 4s".into()
        })
    );
    assert_eq!(attribute_in_words("COLOUR", "3,1").as_deref(), Some("red, white"));
    assert_eq!(attribute_in_words("BOYSHP", "4").as_deref(), Some("pillar"));
    assert_eq!(attribute_in_words("COLOUR", "99"), None);
    let q = cell.features.iter().find(|f| f.id == 534).unwrap();
    assert_eq!(light_description(q), "Q G 1s");
    // "Annapolis Harbor Lighted Buoy 2": a red pillar buoy
    let buoy = cell
        .of_class("BOYLAT")
        .find(|f| f.attribute("OBJNAM") == Some("Annapolis Harbor Lighted Buoy 2"))
        .unwrap();
    assert_eq!(
        style(buoy.id),
        &Style::Point(Symbol::Buoy {
            shape: BuoyShape::Pillar,
            colours: vec![ChartColour::CHRED],
            cardinal: None
        })
    );
}

/// The cell has no traffic separation scheme: its parts, made here as a producer encodes them,
/// are portrayed in the base display — the separation zone filled, the separation line bold,
/// the boundary dashed, each lane part an arrow the way traffic goes.
#[test]
fn a_traffic_separation_scheme_is_drawn_in_the_base_display() {
    use crate::core::enc::Ring;
    let square = vec![
        LatLon::new(38.0, -76.0),
        LatLon::new(38.0, -75.99),
        LatLon::new(38.01, -75.99),
        LatLon::new(38.0, -76.0),
    ];
    let feature = |id: u32, acronym: &str, geometry: Geometry, attributes: &[(&str, &str)]| Feature {
        id,
        class: crate::core::enc::catalogue::class_code(acronym).unwrap(),
        acronym: acronym.into(),
        attributes: attributes.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        geometry,
    };
    let area = || {
        Geometry::Area(vec![Ring {
            exterior: true,
            points: square.clone(),
        }])
    };
    let line = || Geometry::Line(vec![square[..2].to_vec()]);
    let cell = Cell {
        features: vec![
            feature(1, "TSEZNE", area(), &[]),
            feature(2, "TSELNE", line(), &[]),
            feature(3, "TSSBND", line(), &[]),
            feature(4, "TSSLPT", area(), &[("ORIENT", "350")]),
            feature(5, "TSSLPT", area(), &[]),
        ],
        ..Cell::default()
    };
    let seabed = SeabedIndex::new(&cell);
    let p = portray(&cell, &seabed, &Mariner::default());
    let style = |id: u32| &p.items.iter().find(|i| cell.features[i.index].id == id).unwrap().style;
    use ChartColour::{CHMGF, TRFCD};
    assert_eq!(style(1), &Style::Area { fill: Some(CHMGF), edge: None });
    assert_eq!(
        style(2),
        &Style::Line {
            colour: TRFCD,
            width_px: 4.0,
            dash: Dash::Solid
        }
    );
    assert_eq!(
        style(3),
        &Style::Line {
            colour: TRFCD,
            width_px: 2.0,
            dash: Dash::Dashed
        }
    );
    assert_eq!(style(4), &Style::Point(Symbol::TrafficDirection { orient_deg: Some(350.0) }));
    assert_eq!(style(5), &Style::Point(Symbol::TrafficDirection { orient_deg: None }));
    assert!(p.items.iter().all(|i| i.category == DisplayCategory::Base));
    assert!(p.items.iter().filter(|i| matches!(i.style, Style::Point(_))).all(|i| i.over_radar));
}
