//! The plot extractor's tests (`plots.rs`).

use super::*;

/// A synthetic echo with known weights: the centre of gravity of eq. 26–27.
#[test]
fn centre_of_gravity_of_a_blob() {
    let mut ex = PlotExtractor::new(ExtractorConfig {
        min_level: 50,
        cfar_factor: 1.5,
        azimuth_integration: 1,
        ..ExtractorConfig::default()
    });
    let mut out = Vec::new();
    let t0 = UtcTime(1_000_000_000);
    let strengths = [[0u8, 100, 200, 100], [0, 200, 250, 200], [0, 100, 200, 100]];
    for (i, row) in strengths.iter().enumerate().chain([(3, &[0u8; 4]), (4, &[0u8; 4]), (5, &[0u8; 4])]) {
        let mut s = vec![10u8; 1024];
        s[500..504].copy_from_slice(row);
        ex.push_spoke(
            &s,
            90.0 + i as f64 * 0.2,
            t0.plus_seconds(i as f64 * 0.001),
            EastNorth::new(i as f64, 0.0),
            10.0,
            1800,
            &mut out,
        );
    }
    assert_eq!(out.len(), 1, "{out:?}");
    let p = out[0];
    // weights per spoke: 400, 650, 400 -> bearing centre is the middle spoke
    assert!((p.bearing_deg - 90.2).abs() < 1e-9, "{}", p.bearing_deg);
    // range: cells 501..503 at (c + 0.5) * 10 m with weights 400, 650, 400 by range column
    let (w, wr): (f64, f64) = [(400.0, 5015.0), (650.0, 5025.0), (400.0, 5035.0)]
        .iter()
        .fold((0.0, 0.0), |a, (x, r)| (a.0 + x, a.1 + x * r));
    assert!((p.range_m - wr / w).abs() < 1e-9, "{}", p.range_m);
    assert!((p.antenna.east_m - 1.0).abs() < 1e-9, "antenna position is weighted too");
    assert!((p.time.seconds_since(t0) - 0.001).abs() < 1e-6, "so is the time");
}

#[test]
fn a_blob_through_north_is_one_plot() {
    let mut ex = PlotExtractor::new(ExtractorConfig::default());
    let mut out = Vec::new();
    // the echo fills five spokes; binary integration over three keeps the middle three
    for (i, b) in [359.2f64, 359.4, 359.6, 359.8, 0.0, 0.2, 0.4, 0.6, 0.8, 1.0].iter().enumerate() {
        let mut s = vec![5u8; 1024];
        if (2..7).contains(&i) {
            s[300..306].fill(220);
        }
        ex.push_spoke(&s, *b, UtcTime(i as i64), EastNorth::default(), 10.0, 1800, &mut out);
    }
    assert_eq!(out.len(), 1);
    assert!(wrap_180(out[0].bearing_deg - 0.0).abs() < 0.05, "{}", out[0].bearing_deg);
}

/// A range change mid-scan: the ship seen before and after it is one plot at the right
/// range each time, never a blob joined across two scales.
#[test]
fn a_range_change_rescales_extraction() {
    let mut ex = PlotExtractor::new(ExtractorConfig::default());
    let mut out = Vec::new();
    // a ship at 1000 m: 12 spokes at 10 m cells, then the range doubles (20 m cells)
    for (i, m) in [(0..40, 10.0), (40..80, 20.0)].into_iter().flat_map(|(r, m)| r.map(move |i| (i, m))) {
        let mut s = vec![0u8; 512];
        if (14..26).contains(&(i % 40)) {
            let c = (1000.0 / m) as usize;
            s[c..c + 4].fill(200);
        }
        ex.push_spoke(&s, i as f64 * 0.2, UtcTime(i as i64), EastNorth::default(), m, 1800, &mut out);
    }
    assert_eq!(out.len(), 2, "{out:?}");
    // four cells from the one at 1000 m: their centre two cells out, at each scale
    for (p, m) in out.iter().zip([10.0, 20.0]) {
        assert!((p.range_m - (1000.0 + 2.0 * m)).abs() <= 0.5 * m, "{m} m cells: {p:?}");
    }
}

#[test]
fn clutter_noise_and_large_blobs_give_no_plots() {
    let mut ex = PlotExtractor::new(ExtractorConfig::default());
    let mut out = Vec::new();
    let mut rng = crate::core::rng::FastRng::new(3);
    for i in 0..400 {
        // exponential noise around 10 and clutter around 40 close in
        let s: Vec<u8> = (0..1024)
            .map(|c| {
                let mean = if c < 150 { 45.0 } else { 10.0 };
                (-(rng.uniform().max(1e-9)).ln() * mean).min(255.0) as u8
            })
            .collect();
        // a coastline: 100 cells of strong echo on every spoke
        let mut s = s;
        s[700..800].fill(230);
        // and a ship inside the clutter: 10 spokes × 5 cells of 190
        if (200..210).contains(&i) {
            s[100..105].fill(190);
        }
        ex.push_spoke(&s, i as f64 * 0.1758, UtcTime(i), EastNorth::default(), 10.0, 2048, &mut out);
    }
    let ship = out
        .iter()
        .filter(|p| (p.range_m - 1025.0).abs() < 30.0 && (p.bearing_deg - 205.0 * 0.1758).abs() < 0.5)
        .count();
    assert_eq!(ship, 1, "the ship in the clutter: {out:?}");
    // heavy clutter close in still leaves a few plots (about 25 a revolution); that is
    // within what the tracker's confirmation rejects (its clutter test: 50 a scan)
    assert!(out.len() - ship <= 5, "clutter and noise made {} plots in 400 spokes", out.len() - ship);
    assert!(ex.live_blobs() < 50, "blob slots leak: {}", ex.live_blobs());
}

/// The video a radar sends after its own sea-clutter control (a Navico radar's, the
/// simulator's): the clutter is gone but for a sparse speckle of strong cells, which the
/// range CFAR cannot judge (its mean is near zero) and binary integration does.
#[test]
fn sparse_speckle_left_by_the_radars_sea_control_gives_no_plots_a_ship_in_it_does() {
    let mut ex = PlotExtractor::new(ExtractorConfig::default());
    let mut out = Vec::new();
    let mut rng = crate::core::rng::FastRng::new(11);
    let revolution = 2048;
    for i in 0..revolution {
        // 5 % of the cells out to 1.5 km survive, at 200 … 255, independently spoke to spoke
        let mut s: Vec<u8> = (0..1024)
            .map(|c| {
                if c < 150 && rng.uniform() < 0.05 {
                    (200.0 + 55.0 * rng.uniform()) as u8
                } else {
                    0
                }
            })
            .collect();
        // a ship in it: the beam width (10 spokes) × 5 cells of 204
        if (200..210).contains(&i) {
            s[100..105].fill(204);
        }
        ex.push_spoke(
            &s,
            i as f64 * 360.0 / revolution as f64,
            UtcTime(i as i64),
            EastNorth::default(),
            10.0,
            2048,
            &mut out,
        );
    }
    let is_ship = |p: &Plot| (p.range_m - 1025.0).abs() < 30.0 && (p.bearing_deg - 204.5 * 360.0 / 2048.0).abs() < 0.5;
    assert_eq!(out.iter().filter(|p| is_ship(p)).count(), 1, "the ship in the speckle: {out:?}");
    let speckle = out.iter().filter(|p| !is_ship(p)).count();
    assert!(speckle <= 2, "a revolution of speckle made {speckle} plots");
}

/// Charted land's echoes against ships near it: an island 1 km square 2 km east of the antenna
/// and a pier (a line) 1 km west. A plot on land, or just short of the island's face, is the
/// land's; one 40 m past the pier is the pier's smeared echo; one 40 m past the island's far
/// side is a ship, kept.
#[test]
fn a_plot_just_behind_a_pier_is_the_piers_one_behind_an_island_is_a_ship() {
    use crate::core::chart::{Coastline, LandMask, LandPolygon};
    use crate::core::geo::{LatLon, LocalPlane};
    let plane = LocalPlane::new(LatLon::new(38.7, -76.4));
    let en = |e: f64, n: f64| EastNorth::new(e, n);
    let island: Vec<LatLon> = [(2000.0, -500.0), (3000.0, -500.0), (3000.0, 500.0), (2000.0, 500.0), (2000.0, -500.0)]
        .iter()
        .map(|(e, n)| plane.to_latlon(en(*e, *n)))
        .collect();
    let coast = Coastline {
        polygons: vec![LandPolygon { rings: vec![island] }],
        attribution: String::new(),
    };
    let mut land = LandMask::new(&coast, &plane, 20.0);
    land.add_lines(&[vec![en(-1000.0, -500.0), en(-1000.0, 500.0)]]);
    let verdict = |range_m: f64, bearing_deg: f64| charted_land_verdict(&land, EastNorth::default(), range_m, bearing_deg);
    assert_eq!(verdict(2500.0, 90.0), Some("on charted land"));
    assert_eq!(verdict(1960.0, 90.0), Some("the face of a coast"));
    assert_eq!(verdict(3040.0, 90.0), None, "a ship past the island's far side");
    assert_eq!(verdict(1040.0, 270.0), Some("behind a charted structure"));
    assert_eq!(verdict(1100.0, 270.0), None, "100 m past the pier: a ship");
    assert_eq!(verdict(1000.0, 0.0), None, "open water");
}
