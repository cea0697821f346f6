//! `lookout radars`: the radars on the network, found from their beacons and heartbeats, each
//! with the `[[source]]` that shows it in `lookout live` or `gui --live`.

use anyhow::Result;
use std::net::Ipv4Addr;
use std::time::Duration;

#[derive(Debug, clap::Args)]
pub struct RadarsArgs {
    /// Listen this long (radars announce themselves every 1–5 s).
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// The address of the interface the radars are on.
    #[arg(long, default_value = "0.0.0.0")]
    pub interface: Ipv4Addr,
}

pub fn run(a: RadarsArgs) -> Result<()> {
    eprintln!("listening {:.0} s for Navico, Garmin and Raymarine radars on {} …", a.seconds, a.interface);
    let (found, notes) = lookout::live::discover(a.interface, Duration::from_secs_f64(a.seconds.max(0.0)));
    for n in &notes {
        eprintln!("radars: {n}");
    }
    if found.is_empty() {
        println!("no radar announced itself on {} in {:.0} s", a.interface, a.seconds);
        return Ok(());
    }
    for f in &found {
        println!("{}: spokes on {}\n{}", f.radar, f.spokes, f.config(a.interface));
    }
    Ok(())
}
