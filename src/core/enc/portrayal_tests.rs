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
        let bold: Vec<f64> = p
            .items
            .iter()
            .filter(|i| {
                matches!(
                    i.style,
                    Style::Line {
                        colour: ChartColour::DEPSC,
                        ..
                    }
                )
            })
            .map(|i| cell.features[i.index].number("VALDCO").unwrap())
            .collect();
        assert!(!bold.is_empty() && bold.iter().all(|v| *v == drawn), "wanted {wanted} m: {bold:?}");
        // the safety contour is in the base display, the other contours only in "all"
        assert!(
            p.items
                .iter()
                .filter(|i| matches!(
                    i.style,
                    Style::Line {
                        colour: ChartColour::DEPCN,
                        ..
                    }
                ))
                .all(|i| i.category == DisplayCategory::All)
        );
    }
}

/// The fish haven OBSTRN 3479 (an area with 4.5 m over it) lies in the 10.9 m channel: an
/// isolated danger for a safety contour of 5 m (taken as 5.4 m), drawn in the base display in
/// magenta; for 3 m (3.6 m) an ordinary obstruction, shown only with "all".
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
        let deep_around = seabed.least_depth_m(at).is_some_and(|d| d >= 5.4);
        let little_over = f.number("VALSOU").is_none_or(|d| d < 5.4);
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
    // bottom to top: filled areas, area limits, lines (the safety contour last of them),
    // soundings, symbols
    let rank = |i: &Portrayed| match &i.style {
        Style::Area { fill: Some(_), .. } => 0,
        Style::Area { fill: None, .. } => 1,
        Style::Line { colour, .. } => 2 + u8::from(*colour == ChartColour::DEPSC),
        Style::Soundings(_) => 4,
        Style::Point(_) => 5,
    };
    let ranks: Vec<u8> = p.items.iter().map(rank).collect();
    assert!(ranks.windows(2).all(|w| w[0] <= w[1]));
    assert!((0..=5).all(|r| ranks.contains(&r)), "every layer has something");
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
