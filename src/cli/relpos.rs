//! `lookout relpos`: the relative-position format of seed 001 and its study.

use anyhow::Result;
use std::path::PathBuf;

/// The most Monte-Carlo targets per radius asked for: the default's figures are already good
/// to three digits, and a mistyped 10¹² would run for days.
const MAX_SAMPLES: usize = 10_000_000;

#[derive(Debug, clap::Args)]
pub struct RelposArgs {
    /// Largest range sent, metres.
    #[arg(long, default_value_t = 1000.0)]
    pub dmax: f64,
    /// Distance bits M.
    #[arg(long, default_value_t = 8)]
    pub range_bits: u32,
    /// Bearing bits N.
    #[arg(long, default_value_t = 8)]
    pub bearing_bits: u32,
    /// Total bits K (checked against M + N when given).
    #[arg(long)]
    pub bits: Option<u32>,
    /// Ratio α of the look-up table (eq. 1), > 1.
    #[arg(long, default_value_t = lookout::core::relpos::study::FIG3_ALPHA)]
    pub alpha: f64,
    /// CSV with own_lat,own_lon,lat,lon rows: print their codes and decoded positions.
    #[arg(long)]
    pub targets: Option<PathBuf>,
    /// Write the MSE curves as a PNG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Monte-Carlo targets per radius.
    #[arg(long, default_value_t = 200_000)]
    pub samples: usize,
    /// Print the whole study (best α, Lloyd–Max, message capacity) as Markdown instead.
    #[arg(long)]
    pub study: bool,
    /// With --study: AIS tracks (CSV: Time,MMSI,Latitude_degrees,Longitude_degrees,COG_degrees,SOG_knots) for the real-range case.
    #[arg(long)]
    pub ais: Option<PathBuf>,
}

pub fn run(a: RelposArgs) -> Result<()> {
    if a.study {
        return relpos_study(a.dmax, a.samples, a.ais.as_deref(), a.plot.as_deref());
    }
    relpos(
        a.dmax,
        a.range_bits,
        a.bearing_bits,
        a.bits,
        a.alpha,
        a.targets.as_deref(),
        a.plot.as_deref(),
        a.samples,
    )
}

#[allow(clippy::too_many_arguments)]
fn relpos(
    dmax: f64,
    m: u32,
    n: u32,
    k: Option<u32>,
    alpha: f64,
    targets: Option<&std::path::Path>,
    plot: Option<&std::path::Path>,
    samples: usize,
) -> Result<()> {
    use lookout::core::geo::{LatLon, LocalPlane, distance_m, geodesic_inverse};
    use lookout::core::relpos::{LatLonGrid, PolarQuantiser, RelPosFormat, uniform_levels};
    let format = match k {
        Some(k) => RelPosFormat::with_total_bits(k, dmax, m, n, alpha)?,
        None => RelPosFormat::new(dmax, m, n, alpha)?,
    };
    if !(1..=MAX_SAMPLES).contains(&samples) {
        anyhow::bail!("--samples {samples}: expected 1 to {MAX_SAMPLES} targets per radius");
    }
    let half = (m + n) / 2;
    let grid = LatLonGrid { dmax_m: dmax, bits: half };
    let uniform = PolarQuantiser::new(uniform_levels(dmax, m), n, dmax, "polar uniform");
    let table = lookout::core::relpos::study::mse_table(&[&grid, &uniform, &format], dmax, samples, 1);
    println!(
        "# mean square error (m^2) of positions within discs; {samples} targets per radius, seed 1; K = {} (M = {m}, N = {n}), alpha = {alpha}, Dmax = {dmax} m",
        m + n
    );
    println!("radius_m,latlon_{half}+{half}_uniform,polar_uniform,polar_lut");
    for (r, row) in table.radii_m.iter().zip(&table.mse_m2) {
        println!("{r:.0},{:.4},{:.4},{:.4}", row[0], row[1], row[2]);
    }
    if let Some(path) = plot {
        lookout::core::relpos::plot::write_mse_plot(&table, &format!("Relative position, K = {} bits, Dmax = {dmax} m", m + n), path)
            .map_err(|e| anyhow::anyhow!("{}: cannot write the plot: {e}", path.display()))?;
        eprintln!("plot written to {}", path.display());
    }
    if let Some(path) = targets {
        let (table, cols) = lookout::core::csvutil::read_table(path, &["own_lat", "own_lon", "lat", "lon"])?;
        let file = &table.file;
        println!("own_lat,own_lon,lat,lon,range_m,bearing_deg,code,decoded_range_m,decoded_bearing_deg,decoded_lat,decoded_lon,error_m");
        for row in &table.rows {
            let line = row.0;
            let mut v = [0.0f64; 4];
            for (x, &c) in v.iter_mut().zip(&cols) {
                *x = table.num(row, c)?;
            }
            let (own, tgt) = (LatLon::new(v[0], v[1]), LatLon::new(v[2], v[3]));
            if !own.is_valid() || !tgt.is_valid() {
                anyhow::bail!("{file}:{line}: a position is out of range");
            }
            let g = geodesic_inverse(own, tgt);
            match format.encode(g.distance_m, g.initial_bearing_deg) {
                Some(code) => {
                    let (r, b) = format.decode(code);
                    let decoded = LocalPlane::new(own).to_latlon(lookout::core::geo::EastNorth::from_polar(r, b));
                    println!(
                        "{},{},{},{},{:.1},{:.2},{code},{r:.2},{b:.3},{:.7},{:.7},{:.2}",
                        v[0],
                        v[1],
                        v[2],
                        v[3],
                        g.distance_m,
                        g.initial_bearing_deg,
                        decoded.lat_deg,
                        decoded.lon_deg,
                        distance_m(decoded, tgt)
                    );
                }
                None => println!(
                    "{},{},{},{},{:.1},{:.2},,,,,,beyond Dmax",
                    v[0], v[1], v[2], v[3], g.distance_m, g.initial_bearing_deg
                ),
            }
        }
    }
    Ok(())
}

fn relpos_study(dmax: f64, samples: usize, ais: Option<&std::path::Path>, plot: Option<&std::path::Path>) -> Result<()> {
    if !(dmax.is_finite() && dmax > 0.0) || !(1..=MAX_SAMPLES).contains(&samples) {
        anyhow::bail!("--dmax {dmax} --samples {samples}: expected a positive Dmax and 1 to {MAX_SAMPLES} samples");
    }
    let (report, table) = lookout::core::relpos::report::study_report(dmax, samples, ais).map_err(|e| anyhow::anyhow!(e))?;
    print!("{report}");
    if let Some(path) = plot {
        lookout::core::relpos::plot::write_mse_plot(&table, &format!("Seed 001 Fig. 3: K = 16 bits, Dmax = {dmax} m"), path)
            .map_err(|e| anyhow::anyhow!("{}: cannot write the plot: {e}", path.display()))?;
    }
    Ok(())
}
