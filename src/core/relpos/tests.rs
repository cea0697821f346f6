use super::message::*;
use super::study::*;
use super::*;
use crate::core::geo::LatLon;
use proptest::prelude::*;

#[test]
fn lut_is_equation_1() {
    let f = RelPosFormat::new(1000.0, 3, 5, 1.05).unwrap();
    let l = f.levels_m();
    assert_eq!(l.len(), 8);
    assert_eq!(l[0], 0.0);
    // a_i = Dmax / alpha^(2^M - 1 - i)
    let hand = [746.215_396, 783.526_166, 822.702_475, 863.837_599, 907.029_478, 952.380_952, 1000.0];
    for (i, h) in hand.iter().enumerate() {
        assert!((l[i + 1] - h).abs() < 1e-5, "a_{} = {} expected {h}", i + 1, l[i + 1]);
    }
    assert!(l.windows(2).all(|w| w[1] > w[0]));
}

#[test]
fn codes_pack_distance_high_and_bearing_low() {
    let f = RelPosFormat::new(1000.0, 8, 8, 1.02).unwrap();
    let c = f.encode(1000.0, 90.0).unwrap();
    assert_eq!(c >> 8, 255);
    assert_eq!(c & 0xFF, 64);
    assert_eq!(f.decode(c), (1000.0, 90.0));
    assert_eq!(f.encode(0.0, 0.0), Some(0));
    assert_eq!(f.encode(1000.5, 0.0), None, "beyond Dmax is not sent");
    assert_eq!(f.encode(f64::NAN, 0.0), None);
    // 359.9 degrees rounds to code 0 (north), not 256
    assert_eq!(f.encode(500.0, 359.9).unwrap() & 0xFF, 0);
}

#[test]
fn bad_parameters_get_clear_errors() {
    assert_eq!(
        RelPosFormat::with_total_bits(16, 1000.0, 8, 7, 1.02).unwrap_err().to_string(),
        "range bits M = 8 plus bearing bits N = 7 is 15, but K = 16"
    );
    assert!(RelPosFormat::new(1000.0, 8, 8, 1.0).unwrap_err().to_string().contains("greater than 1"));
    assert!(RelPosFormat::new(1000.0, 8, 8, 0.5).is_err());
    assert!(RelPosFormat::new(1000.0, 8, 8, f64::NAN).is_err());
    assert!(RelPosFormat::new(0.0, 8, 8, 1.02).unwrap_err().to_string().contains("Dmax = 0"));
    assert!(RelPosFormat::new(-5.0, 8, 8, 1.02).is_err());
    assert!(RelPosFormat::new(1000.0, 0, 8, 1.02).is_err());
    assert!(RelPosFormat::new(1000.0, 16, 8, 2.0).unwrap_err().to_string().contains("underflow"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, .. ProptestConfig::default() })]

    /// The decoded position is never farther from the target than half its cell: half the
    /// distance interval along the coded ray, and the half bearing step across it.
    #[test]
    fn error_never_exceeds_the_half_cell(m in 2u32..12, n in 2u32..12, alpha_m1 in 0.001f64..0.3, d01 in 0.0f64..1.0, b in 0.0f64..360.0) {
        let Ok(f) = RelPosFormat::new(1000.0, m, n, 1.0 + alpha_m1) else { return Ok(()) };
        let d = d01 * 1000.0;
        let code = f.encode(d, b).unwrap();
        let (r, bb) = f.decode(code);
        let (e, no) = (d * b.to_radians().sin(), d * b.to_radians().cos());
        let (qe, qn) = (r * bb.to_radians().sin(), r * bb.to_radians().cos());
        let err = (qe - e).hypot(qn - no);
        let half_step = (180.0 / (1u64 << n) as f64).to_radians();
        let delta = crate::core::geo::wrap_180(b - bb).to_radians();
        prop_assert!(delta.abs() <= half_step + 1e-12);
        let along = f.quantiser().half_cell_m(d * delta.cos());
        let bound = along.hypot(d * half_step.sin());
        prop_assert!(err <= bound + 1e-9, "err {err} > half cell {bound}");
    }

    /// The encoding rule picks the code whose decoded position is nearest (brute force).
    #[test]
    fn encode_minimises_the_error(alpha_m1 in 0.01f64..0.5, d01 in 0.0f64..1.0, b in 0.0f64..360.0) {
        let f = RelPosFormat::new(1000.0, 4, 5, 1.0 + alpha_m1).unwrap();
        let d = d01 * 1000.0;
        let (e, no) = (d * b.to_radians().sin(), d * b.to_radians().cos());
        let err = |c: u32| { let (r, bb) = f.decode(c); (r * bb.to_radians().sin() - e).hypot(r * bb.to_radians().cos() - no) };
        let best = (0..(1u32 << 9)).map(err).fold(f64::MAX, f64::min);
        prop_assert!(err(f.encode(d, b).unwrap()) <= best + 1e-9);
    }

    /// Messages round-trip bit-exactly, and any truncation is a clear error, never a panic.
    #[test]
    fn messages_round_trip(lat in -90.0f64..90.0, lon in -180.0f64..180.0, n in 0usize..20, seed in 0u32..1000, m in 1u32..16, nb in 1u32..16, cut in 0usize..400) {
        let f = if seed % 2 == 0 { default_format() } else {
            match RelPosFormat::new(500.0 + seed as f64, m, nb, 1.0 + (seed as f64 + 1.0) / 65536.0) { Ok(f) => wire_format(&f).unwrap(), Err(_) => return Ok(()) }
        };
        let k = f.total_bits();
        let codes: Vec<u32> = (0..n).map(|i| ((seed as u64 * 2654435761 + i as u64 * 40503) as u32) & ((1u64 << k) - 1) as u32).collect();
        let own = LatLon::new((lat * 600_000.0).round() / 600_000.0, (lon * 600_000.0).round() / 600_000.0);
        let msg = NearbyShips { format: f.clone(), own, codes };
        let bits = msg.encode().unwrap();
        prop_assert_eq!(bits.len, NearbyShips::header_bits(&f) + n * k as usize);
        let back = NearbyShips::decode(&bits).unwrap();
        prop_assert_eq!(&back.codes, &msg.codes);
        prop_assert!((back.own.lat_deg - own.lat_deg).abs() < 1e-9 && (back.own.lon_deg - own.lon_deg).abs() < 1e-9);
        prop_assert_eq!(&back.format, &f);
        let mut short = bits.clone();
        short.len = cut.min(bits.len.saturating_sub(1));
        prop_assert!(NearbyShips::decode(&short).is_err());
    }
}

#[test]
fn uniform_schemes_match_their_analytic_mse_within_2_percent() {
    let polar = PolarQuantiser::new(uniform_levels(1000.0, 8), 8, 1000.0, "u");
    let grid = LatLonGrid { dmax_m: 1000.0, bits: 8 };
    for r in [200.0, 600.0, 1000.0] {
        let mc = mse_uniform_disc(&polar, r, 400_000, 11);
        let an = analytic_mse_polar_uniform(1000.0, 8, 8, r);
        assert!((mc / an - 1.0).abs() < 0.02, "polar uniform at {r} m: MC {mc:.4} analytic {an:.4}");
        let mc = mse_uniform_disc(&grid, r, 400_000, 12);
        let an = analytic_mse_latlon(1000.0, 8);
        assert!((mc / an - 1.0).abs() < 0.02, "lat/lon at {r} m: MC {mc:.4} analytic {an:.4}");
    }
}

/// Seed 001 Fig. 3: the look-up table wins near own ship and loses far away.
#[test]
fn figure_3_ordering_holds() {
    let lut = RelPosFormat::new(1000.0, 8, 8, FIG3_ALPHA).unwrap();
    let polar = PolarQuantiser::new(uniform_levels(1000.0, 8), 8, 1000.0, "u");
    let grid = LatLonGrid { dmax_m: 1000.0, bits: 8 };
    let t = mse_table(&[&grid, &polar, &lut], 1000.0, 100_000, 3);
    assert_eq!(t.radii_m, vec![200.0, 400.0, 600.0, 800.0, 1000.0]);
    let (near, far) = (&t.mse_m2[0], &t.mse_m2[4]);
    assert!(near[2] < near[0] && near[2] < near[1], "200 m: LUT should be best: {near:?}");
    assert!(t.mse_m2[1][2] < t.mse_m2[1][0], "400 m: LUT beats lat/lon: {:?}", t.mse_m2[1]);
    assert!(far[2] > far[0] && far[2] > far[1], "1000 m: LUT should be worst: {far:?}");
    // the LUT's error grows fastest with radius
    assert!(far[2] / near[2] > far[1] / near[1] && far[1] / near[1] > far[0] / near[0]);
}

#[test]
fn optimal_alpha_beats_neighbours_and_lloyd_max_beats_every_alpha() {
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(5);
    // targets mostly close: exponential ranges, mean 250 m, cut at Dmax
    let ranges: Vec<f64> = (0..40_000)
        .map(|_| -250.0 * rand::Rng::random::<f64>(&mut rng).ln())
        .filter(|d| *d <= 1000.0)
        .collect();
    let (alpha, mse) = optimal_alpha(&ranges, 1000.0, 8, 8);
    for a in [1.0 + (alpha - 1.0) * 0.7, 1.0 + (alpha - 1.0) * 1.4] {
        let other = mse_on_sample(&lut_levels(1000.0, 8, a), 8, &ranges);
        assert!(mse <= other + 1e-12, "alpha {alpha} mse {mse} vs alpha {a} mse {other}");
    }
    let lm = lloyd_max_levels(&ranges, 1000.0, 8, 200);
    let lm_mse = mse_on_sample(&lm, 8, &ranges);
    assert!(lm_mse <= mse * 1.001, "Lloyd-Max {lm_mse} vs best alpha {mse}");
}

#[test]
fn one_slot_capacity() {
    let f = default_format();
    assert_eq!(NearbyShips::header_bits(&f), 65);
    assert_eq!(targets_per_slot(&f), 2);
    let explicit = RelPosFormat::new(2000.0, 8, 8, 1.01).unwrap();
    assert_eq!(NearbyShips::header_bits(&explicit), 105);
    assert_eq!(targets_per_slot(&explicit), 0);
}
