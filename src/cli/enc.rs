//! `lookout enc CELL.000`: what an S-57 ENC cell holds once its updates are applied — its
//! edition and update, its scale, its extent, its features by class, and what was skipped.

use anyhow::Result;
use lookout::core::enc::Cell;
use std::collections::BTreeMap;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct EncArgs {
    /// The base cell (…000); its updates (.001, .002 …) beside it are applied in order.
    pub cell: PathBuf,
}

pub fn run(a: EncArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let c = Cell::open(&a.cell)?;
    let took_ms = t0.elapsed().as_secs_f64() * 1e3;
    println!(
        "{}: edition {} update {} of {} (1:{}), {} files read in {took_ms:.0} ms",
        c.info.name,
        c.info.edition,
        c.info.update,
        c.info.issue_date,
        c.info.compilation_scale,
        c.files.len()
    );
    if let Some((sw, ne)) = c.bounds() {
        println!("extent {:.4}° … {:.4}° N, {:.4}° … {:.4}° E", sw.lat_deg, ne.lat_deg, sw.lon_deg, ne.lon_deg);
    }
    let mut by_class: BTreeMap<&str, usize> = BTreeMap::new();
    for f in &c.features {
        *by_class.entry(f.acronym.as_str()).or_default() += 1;
    }
    println!("{} features:", c.features.len());
    for (class, n) in by_class {
        println!("  {class:8} {n}");
    }
    for n in &c.notes {
        eprintln!("lookout: note: {n}");
    }
    Ok(())
}
