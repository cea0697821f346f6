//! The radar fix (seed 000 Ph2-C) on radar pictures from the simulator, with ground truth.

use crate::util::demo_scenario;
use lookout::core::drill::Drill;
use lookout::core::fix::image::BinaryImage;
use lookout::core::fix::matching::{MatchConfig, exhaustive_search, ordered_search};
use lookout::core::fix::{WindowConfig, capture_frame, image_window};
use lookout::core::geo::EastNorth;
use lookout::core::sim::Scenario;

pub const MPP: f64 = 10.0;
pub const THRESHOLD: u8 = 140;
/// The reference frame: the whole 3 NM picture.
pub const REFERENCE_PX: usize = 1100;

/// The radar picture of a drill (own scenario seed) at `minute`, and own ship's true position.
pub fn frame_at(seed: u64, minute: f64, side_px: usize) -> (BinaryImage, EastNorth) {
    let mut sc = Scenario::load(&demo_scenario()).unwrap();
    sc.seed = seed;
    let mut d = Drill::new(sc);
    d.fast_forward(minute * 60.0);
    d.advance(2.5);
    let first = capture_frame(d.engine().radar_image(), MPP, side_px, THRESHOLD);
    d.advance(2.5);
    // echoes in two sweeps running: land, not clutter
    let img = first.and(&capture_frame(d.engine().radar_image(), MPP, side_px, THRESHOLD));
    (img, d.sim().truth().own.position)
}

#[test]
fn current_picture_is_found_in_an_earlier_voyages_picture() {
    // the current voyage at minute 21, an earlier voyage (another seed) at minute 20.5
    let (current, at) = frame_at(11, 25.0, REFERENCE_PX);
    let (reference, ref_at) = frame_at(2026, 24.5, REFERENCE_PX);
    let window = image_window(&current, MPP, 3.0 * lookout::core::geo::NM_M, &WindowConfig::default());
    assert!(window.count_ones() > 200, "the window holds echoes: {}", window.count_ones());
    eprintln!("window {} px, {} echo pixels", window.width, window.count_ones());
    let truth = at - ref_at;
    let truth_px = ((truth.east_m / MPP).round() as i32, (-truth.north_m / MPP).round() as i32);
    let cfg = MatchConfig::default();
    let ex = exhaustive_search(&window, &reference, (0, 0), &cfg).unwrap();
    let err_m = ((ex.best.dx_px as f64 * MPP - truth.east_m).powi(2) + (-ex.best.dy_px as f64 * MPP - truth.north_m).powi(2)).sqrt();
    eprintln!(
        "truth {:.0} m E {:.0} m N ({truth_px:?} px); exhaustive {:?} J {:.3} (runner-up {:?}), error {err_m:.1} m, {} placements",
        truth.east_m,
        truth.north_m,
        (ex.best.dx_px, ex.best.dy_px),
        ex.best.jaccard,
        ex.runner_up.map(|r| r.jaccard),
        ex.evaluated
    );
    assert!(err_m < 30.0, "exhaustive fix {err_m:.1} m from truth");
    let ord = ordered_search(&window, &reference, (0, 0), truth_px, &cfg).unwrap();
    eprintln!(
        "ordered: {:?} J {:.3} after {} placements",
        (ord.best.dx_px, ord.best.dy_px),
        ord.best.jaccard,
        ord.evaluated
    );
}

#[test]
fn dump_frames() {
    for (seed, m, name) in [(11u64, 25.0, "cur"), (2026, 24.5, "ref")] {
        let (img, _) = frame_at(seed, m, 1100);
        img.write_png(std::path::Path::new(&format!("/tmp/{name}.png")), [0, 0, 255, 255]).unwrap();
    }
}
