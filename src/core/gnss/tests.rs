use super::*;

fn t(s: f64) -> UtcTime {
    UtcTime::from_seconds(1.78e9 + s)
}

#[test]
fn jump_beyond_reach_is_flagged_on_the_first_fix_and_stays() {
    let mut g = GnssIntegrity::new(GnssConfig::default());
    let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
    let at = |e: f64, n: f64| plane.to_latlon(EastNorth::new(e, n));
    for s in 0..10 {
        g.fix(t(s as f64), at(0.0, 5.0 * s as f64), Some(10.0), Some(0.0), Some(0.9), Some(9), None);
        assert!(g.flags().trusted());
    }
    // 25 NM inland, as in the Black Sea 2017
    g.fix(t(10.0), at(-40_000.0, 20_000.0), Some(10.0), Some(0.0), Some(0.9), Some(9), None);
    assert!(g.flags().jump_m.unwrap() > 44_000.0);
    assert!(!g.flags().trusted());
    // the spoofed track goes on smoothly from there: still untrusted
    g.fix(t(11.0), at(-40_000.0, 20_005.0), Some(10.0), Some(0.0), Some(0.9), Some(9), Some(at(0.0, 55.0)));
    assert!(!g.flags().trusted());
    // the true position again (within the dead reckoning's uncertainty): trusted
    g.fix(t(12.0), at(0.0, 60.0), Some(10.0), Some(0.0), Some(0.9), Some(9), Some(at(0.0, 58.0)));
    assert!(g.flags().trusted());
    // a fast but possible move is no jump: 25 kn for 1 s is 12.9 m, plus 3σ
    g.fix(t(13.0), at(0.0, 60.0 + 40.0), Some(10.0), Some(0.0), Some(0.9), Some(9), None);
    assert!(g.flags().trusted(), "{:?}", g.flags());
}

#[test]
fn loss_after_five_seconds_or_when_the_receiver_says_so() {
    let mut g = GnssIntegrity::new(GnssConfig::default());
    let p = LatLon::new(37.0, 126.0);
    g.fix(t(0.0), p, None, None, None, None, None);
    g.tick(t(5.0));
    assert!(!g.flags().lost);
    g.tick(t(5.1));
    assert!(g.flags().lost && !g.flags().trusted());
    g.fix(t(6.0), p, None, None, None, None, None);
    assert!(!g.flags().lost);
    g.no_fix(t(6.5));
    assert!(g.flags().lost);
}

#[test]
fn degraded_by_hdop_or_satellites() {
    let mut g = GnssIntegrity::new(GnssConfig::default());
    let p = LatLon::new(37.0, 126.0);
    g.fix(t(0.0), p, None, None, Some(5.5), Some(9), None);
    assert!(g.flags().degraded && g.flags().trusted(), "degraded is a caution, not distrust");
    g.fix(t(1.0), p, None, None, Some(1.0), Some(3), None);
    assert!(g.flags().degraded);
    g.fix(t(2.0), p, None, None, Some(1.0), Some(8), None);
    assert!(!g.flags().degraded);
    g.fix(t(3.0), p, None, None, Some(1.1), Some(0), None);
    assert!(!g.flags().degraded, "a fix with 0 satellites: the count is not reported");
}

#[test]
fn a_slow_drift_shows_as_a_step_in_the_apparent_current() {
    let mut g = GnssIntegrity::new(GnssConfig::default());
    let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
    let current = EastNorth::from_polar(0.4 * KN_MS, 110.0);
    let water = EastNorth::from_polar(10.0 * KN_MS, 0.0);
    let mut pos = EastNorth::default();
    let mut flagged = None;
    for s in 0..1800 {
        // from minute 20 the receiver adds 0.2 kn towards 270° (the check is armed once the
        // sea's wander is judged, after about a quarter of an hour)
        let spoof = if s >= 1200 {
            EastNorth::from_polar(0.2 * KN_MS, 270.0)
        } else {
            EastNorth::default()
        };
        let v = water + current + spoof;
        pos = pos + v;
        g.heading(0.0);
        g.water_speed(10.0);
        let (sog, cog) = (v.norm_m() / KN_MS, v.bearing_deg());
        g.fix(t(s as f64), plane.to_latlon(pos), Some(sog), Some(cog), Some(0.9), Some(9), None);
        if flagged.is_none() && g.flags().drift_kn.is_some() {
            flagged = Some(s);
        }
    }
    let s = flagged.expect("drift flagged");
    assert!((1200..1200 + 300).contains(&s), "flagged at {s} s");
}

/// Sails `seconds` at 1 Hz from `from_s`: water velocity `water(s)` as the log reads it
/// (`scale_error` low), a current `current(s)`, a spoofer adding `spoof(s)` to GNSS, and
/// `noise()` (knots, degrees) added to the speed and course the receiver reports; the seconds
/// at which a drift alarm is raised.
#[allow(clippy::too_many_arguments)]
fn sail(
    g: &mut GnssIntegrity,
    pos: &mut EastNorth,
    from_s: u32,
    seconds: u32,
    water: impl Fn(u32) -> EastNorth,
    current: impl Fn(u32) -> EastNorth,
    spoof: impl Fn(u32) -> EastNorth,
    scale_error: f64,
    mut noise: impl FnMut() -> (f64, f64),
) -> Vec<u32> {
    let plane = LocalPlane::new(LatLon::new(37.0, 126.0));
    let (mut raised, mut was) = (Vec::new(), g.flags().drift_kn.is_some());
    for s in from_s..from_s + seconds {
        let v = water(s) + current(s) + spoof(s);
        *pos = *pos + v;
        let read = water(s) * (1.0 / (1.0 + scale_error));
        g.heading(read.bearing_deg());
        g.water_speed(read.norm_m() / KN_MS);
        let (sog_noise_kn, cog_noise_deg) = noise();
        g.fix(
            t(s as f64),
            plane.to_latlon(*pos),
            Some(v.norm_m() / KN_MS + sog_noise_kn),
            Some(v.bearing_deg() + cog_noise_deg),
            Some(0.9),
            Some(9),
            None,
        );
        let now = g.flags().drift_kn.is_some();
        if now && !was {
            raised.push(s);
        }
        was = now;
    }
    raised
}

/// A receiver that reports its velocity exactly.
fn quiet() -> (f64, f64) {
    (0.0, 0.0)
}

/// Normal life that the step detector on a long-run mean took for a spoofer: a log 5 % low
/// when the ship slows from 12 to 5 kn, and a tide turning at 3 kn an hour. Neither is a
/// drift; a 0.2 kn spoofer's pull on top of them still is, within 5 minutes.
#[test]
fn a_wrong_log_and_a_turning_tide_are_no_drift_a_spoofer_is() {
    let none = |_| EastNorth::default();
    let tide = |s: u32| EastNorth::from_polar(1.5 * KN_MS * (1.0 - 2.0 * s as f64 / 3600.0), 45.0);
    let speed = |s: u32| if (1200..2400).contains(&s) { 5.0 } else { 12.0 };
    let water = move |s: u32| EastNorth::from_polar(speed(s) * KN_MS, 300.0);
    for (what, current) in [("log 5 % low", None), ("and the tide turning", Some(tide))] {
        let current = move |s: u32| current.map_or(EastNorth::from_polar(0.4 * KN_MS, 110.0), |c| c(s));
        let (mut g, mut pos) = (GnssIntegrity::new(GnssConfig::default()), EastNorth::default());
        assert_eq!(
            sail(&mut g, &mut pos, 0, 3600, water, current, none, 0.05, quiet),
            Vec::<u32>::new(),
            "{what}: a drift alarm"
        );
        assert!((g.log_scale_error().unwrap() - 0.05).abs() < 0.01, "{what}: {:?}", g.log_scale_error());
        let spoof = |_| EastNorth::from_polar(0.2 * KN_MS, 200.0);
        let flagged = *sail(&mut g, &mut pos, 3600, 600, water, current, spoof, 0.05, quiet)
            .first()
            .unwrap_or_else(|| panic!("{what}: the spoofer's pull is not flagged"));
        assert!(flagged - 3600 <= 300, "{what}: flagged {} s after the pull began", flagged - 3600);
    }
}

/// A receiver whose velocity is noisier than the drill's (σ `sog_kn` in speed and `cog_deg` in
/// course, white, seeded) for an hour at 10 kn on a steady current, with a spoofer's pull of
/// `pull_kn` from minute 40: the seconds at which a drift alarm is raised, and the drift limits
/// at the end.
fn noisy_receiver(sog_kn: f64, cog_deg: f64, seed: u64, pull_kn: f64) -> (Vec<u32>, GnssIntegrity) {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (n_sog, n_cog) = (Normal::new(0.0, sog_kn).unwrap(), Normal::new(0.0, cog_deg).unwrap());
    let (mut g, mut pos) = (GnssIntegrity::new(GnssConfig::default()), EastNorth::default());
    let water = |_| EastNorth::from_polar(10.0 * KN_MS, 300.0);
    let current = |_| EastNorth::from_polar(0.4 * KN_MS, 110.0);
    let pull = |s: u32| {
        if s >= 2400 {
            EastNorth::from_polar(pull_kn * KN_MS, 200.0)
        } else {
            EastNorth::default()
        }
    };
    let raised = sail(&mut g, &mut pos, 0, 3600, water, current, pull, 0.0, || {
        (n_sog.sample(&mut rng), n_cog.sample(&mut rng))
    });
    (raised, g)
}

/// A receiver with a noisier velocity than a good one's — a small boat's antenna swinging in a
/// seaway: with the configured 0.12 kn limit, 0.3 kn and 2° of noise raised a false drift
/// alarm in every hour sailed. The limits rise with the noise the calm fixes show: none in ten
/// hours, and a pull well over the noise is still found within 5 minutes (a small one is lost in
/// that noise: BENCHMARKS.md). A good receiver keeps the configured limit.
#[test]
fn a_noisy_receiver_raises_the_drift_limits_not_false_alarms() {
    let (_, good) = noisy_receiver(0.05, 0.4, 1, 0.0);
    assert_eq!(good.drift_limits_kn(), (0.12, 0.12), "a good receiver's limits");
    for (sog_kn, cog_deg) in [(0.3, 2.0), (0.5, 3.0)] {
        let limits = noisy_receiver(sog_kn, cog_deg, 1, 0.0).1.drift_limits_kn();
        // raised, the step's above the minute's, and neither over three times the configured step
        assert!(
            limits.0 > 0.12 && limits.1 >= limits.0 && limits.1 <= 0.36 + 1e-9,
            "σ {sog_kn} kn, {cog_deg}°: limits {limits:?}"
        );
        let false_alarms: usize = (0..10).map(|seed| noisy_receiver(sog_kn, cog_deg, seed, 0.0).0.len()).sum();
        assert_eq!(false_alarms, 0, "σ {sog_kn} kn, {cog_deg}°: false drift alarms in ten hours");
    }
    // the pulls still found in that noise: `noisy_receiver_table`
}

/// The navigator is told when the drift check has gone deaf to small pulls: a caution, with
/// the limit, while a noisy receiver holds it over the configured step; none for a good one.
#[test]
fn a_raised_drift_limit_is_a_caution_that_names_it() {
    use crate::core::alerts::{AlertKey, AlertManager, GnssAlert, Priority};
    let caution = |g: &GnssIntegrity| {
        let mut alerts = AlertManager::default();
        g.raise_alerts(Some(0.9), Some(9), &mut alerts, t(3600.0));
        alerts.get(AlertKey::Gnss(GnssAlert::DriftInsensitive)).map(|a| (a.priority, a.text.clone()))
    };
    assert_eq!(caution(&noisy_receiver(0.05, 0.4, 1, 0.0).1), None, "a good receiver");
    let noisy = noisy_receiver(0.5, 3.0, 1, 0.0).1;
    let limit_kn = noisy.drift_limits_kn().0;
    let (priority, text) = caution(&noisy).expect("a caution for a receiver with 0.5 kn and 3° of noise");
    assert_eq!(priority, Priority::Caution);
    assert!(text.contains(&format!("{limit_kn:.2} kn")), "{text}");
}

/// The noisy-receiver table of BENCHMARKS.md (`cargo test --lib noisy_receiver_table --
/// --nocapture` prints it): per noise and pull, when each of five seeds found a pull begun at
/// 2 400 s. The rows are held at what they were measured (18 December): at 0.3 kn / 2° pulls of
/// 0.4 kn and more on every seed, 0.3 kn on three; at 0.5 kn / 3° pulls of 0.8 kn and more on
/// every seed; each within 5 min.
#[test]
fn noisy_receiver_table() {
    for (sog_kn, cog_deg, pulls, must) in [(0.3, 2.0, [0.6, 0.4, 0.3], [5, 5, 3]), (0.5, 3.0, [1.2, 1.0, 0.8], [5, 5, 5])] {
        for (pull_kn, must) in pulls.into_iter().zip(must) {
            let found: Vec<Option<u32>> = (0..5)
                .map(|seed| noisy_receiver(sog_kn, cog_deg, seed, pull_kn).0.first().map(|s| s.saturating_sub(2400)))
                .collect();
            let within: Vec<u32> = found.iter().flatten().copied().filter(|s| *s <= 300).collect();
            eprintln!(
                "{sog_kn} kn, {cog_deg}°: a {pull_kn} kn pull found {} of 5, s after it began: {found:?}",
                within.len()
            );
            assert!(within.len() >= must, "{sog_kn} kn, {cog_deg}°: a {pull_kn} kn pull found {found:?}");
        }
    }
}

/// An eddy's current changes over the water sailed: c = c₀ + G·x. At 5 kn northward the ship
/// meets G's northward change slowly (0.02 kn a minute); after speeding up to 10 kn and turning
/// to 040° she meets its eastward change too (0.13 kn a minute). Held to the rate learned on the
/// first leg, the filter fell behind and its lag was a drift alarm 5 minutes into the new leg
/// (as on the drill's seed 2 after WP2). No drift alarm; a spoofer's pull 10 minutes into the
/// new leg is still found within 5 minutes.
#[test]
fn a_new_leg_through_an_eddy_is_no_drift() {
    let gradient_kn_per_km = |x: EastNorth| EastNorth::new(0.0, -0.5 * x.east_m / 1000.0 - 0.15 * x.north_m / 1000.0);
    let leg = |s: u32| {
        if s < 1800 {
            (5.0, 0.0)
        } else {
            (5.0 + 5.0 * ((s - 1800) as f64 / 40.0).min(1.0), 40.0 * ((s - 1800) as f64 / 40.0).min(1.0))
        }
    };
    let water = move |s: u32| EastNorth::from_polar(leg(s).0 * KN_MS, leg(s).1);
    // where the water track has taken her by second s (the eddy's field is carried with the
    // water, so the current she meets is the field at her place in it)
    let sailed: Vec<EastNorth> = (0..3000).scan(EastNorth::default(), |x, s| Some(std::mem::replace(x, *x + water(s)))).collect();
    let current = |s: u32| EastNorth::from_polar(1.0 * KN_MS, 200.0) + gradient_kn_per_km(sailed[s as usize]) * KN_MS;
    let none = |_| EastNorth::default();
    let (mut g, mut pos) = (GnssIntegrity::new(GnssConfig::default()), EastNorth::default());
    let raised = sail(&mut g, &mut pos, 0, 2400, water, current, none, 0.01, quiet);
    assert_eq!(raised, Vec::<u32>::new(), "a drift alarm on the new leg");
    let spoof = |_| EastNorth::from_polar(0.2 * KN_MS, 300.0);
    let flagged = *sail(&mut g, &mut pos, 2400, 600, water, current, spoof, 0.01, quiet)
        .first()
        .expect("the pull is not flagged");
    assert!(flagged - 2400 <= 300, "flagged {} s after the pull began", flagged - 2400);
}
