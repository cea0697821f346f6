//! The demo drill's whole voyage, berth to berth, on many seeds with the radar off: the GNSS
//! alarms each raises. For tuning the integrity checks against the drill's sea (BENCHMARKS.md,
//! "False drift alarms over whole voyages").
//!
//! `cargo run --release --example drift_voyages -- [SEED …]` (default: 7, 17 … 77), about 0.4 s a
//! voyage. `PULL_AT_MIN=45` adds a 0.2 kn spoofed pull from that minute for 15 minutes;
//! `EDDIES=0` sails the atlas's smooth stream instead of the drill's eddies; `ALL_EVENTS=1`
//! lists every change of a GNSS alert (raised, rectified, …), not only when each is raised.
use lookout::core::drill::Drill;
use lookout::core::sim::Scenario;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let seeds: Vec<u64> = if args.len() > 1 {
        args[1..].iter().map(|s| s.parse().unwrap()).collect()
    } else {
        vec![7, 17, 27, 37, 47, 57, 67, 77]
    };
    let pull_at_min: Option<f64> = std::env::var("PULL_AT_MIN").ok().map(|v| v.parse().unwrap());
    for seed in seeds {
        let mut sc = Scenario::load(std::path::Path::new("assets/scenarios/incheon_deokjeokdo.toml"))?;
        sc.seed = seed;
        if let Ok(e) = std::env::var("EDDIES") {
            sc.eddy_fraction = e.parse().unwrap();
        }
        sc.gnss_faults.clear();
        if let Some(at) = pull_at_min {
            sc.gnss_faults.push(lookout::core::truth::GnssFault::drift(at, 15.0, 0.2, 300.0));
        }
        let start = sc.start;
        let mut d = Drill::new(sc);
        d.sim_mut().set_radar(false);
        let mut seq = 0;
        let mut raised = Vec::new();
        let mut elapsed_s = 0;
        let all_events = std::env::var("ALL_EVENTS").is_ok();
        while !d.sim().finished() {
            d.run(1.0);
            elapsed_s += 1;
            for e in d.engine().alert_events_since(seq) {
                seq = e.seq + 1;
                if all_events && e.key.is_gnss() {
                    raised.push(format!("{} {} at {:.1} min", e.key, e.what, e.time.seconds_since(start) / 60.0));
                } else if e.what == "raised" && e.key.is_gnss() {
                    raised.push(format!("{} at {:.1} min", e.key, e.time.seconds_since(start) / 60.0));
                }
            }
        }
        println!("seed {seed}: {:.0} min, {:?}", elapsed_s as f64 / 60.0, raised);
    }
    Ok(())
}
