//! `lookout match`: the radar fix's matching (seed 000 Ph2-C) of two images.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum MatchMethod {
    Exhaustive,
    Ordered,
}

#[derive(Debug, clap::Args)]
pub struct MatchArgs {
    /// Current radar image (PNG; echo = opaque and bright, e.g. blue on transparent).
    #[arg(long)]
    pub current: PathBuf,
    /// Reference radar image of an earlier voyage, north up, same scale.
    #[arg(long)]
    pub reference: PathBuf,
    #[arg(long)]
    pub metres_per_pixel: f64,
    /// The estimated position, metres east/north of the reference centre: the exhaustive search
    /// is centred on it; the paper's ordered search starts at the reference centre (the recorded
    /// edge) and goes toward it first, within ± --search-m of the centre.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub start_dx_m: f64,
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub start_dy_m: f64,
    /// Search ± this many metres (around the estimate, or the centre for the ordered search).
    #[arg(long, default_value_t = 1000.0)]
    pub search_m: f64,
    /// exhaustive (coarse to fine, ±3° heading) or the paper's ordered search.
    #[arg(long, value_enum, default_value = "exhaustive")]
    pub method: MatchMethod,
    /// Write the coarse score map as a PNG.
    #[arg(long)]
    pub score_map: Option<PathBuf>,
}

pub fn run(a: MatchArgs) -> Result<()> {
    match_images(
        &a.current,
        &a.reference,
        a.metres_per_pixel,
        (a.start_dx_m, a.start_dy_m),
        a.search_m,
        a.method,
        a.score_map.as_deref(),
    )
}

fn match_images(current: &Path, reference: &Path, mpp: f64, start_m: (f64, f64), search_m: f64, method: MatchMethod, map: Option<&Path>) -> Result<()> {
    use lookout::core::fix::image::BinaryImage;
    use lookout::core::fix::matching::{MatchConfig, exhaustive_search, ordered_search};
    if !(mpp > 0.0 && mpp <= 1000.0) {
        anyhow::bail!("--metres-per-pixel {mpp}: expected (0, 1000]");
    }
    // an image is at most MAX_SIDE pixels a side: a start farther than that matches nothing
    let side = lookout::core::fix::image::MAX_SIDE;
    let far_px = side as f64 * mpp;
    if !(start_m.0.is_finite() && start_m.1.is_finite() && start_m.0.abs() <= far_px && start_m.1.abs() <= far_px) {
        anyhow::bail!(
            "--start-dx-m {} --start-dy-m {}: expected metres within ±{far_px:.0} ({side} pixels of {mpp} m) of the reference centre",
            start_m.0,
            start_m.1
        );
    }
    let search_px = (search_m / mpp).round();
    if !(1.0..=2048.0).contains(&search_px) {
        anyhow::bail!("--search-m {search_m}: at {mpp} m/px that is {search_px} px; expected 1 … 2048 px");
    }
    let cur = BinaryImage::read(current)?;
    let refi = BinaryImage::read(reference)?;
    // image y grows south
    let start = ((start_m.0 / mpp).round() as i32, (-start_m.1 / mpp).round() as i32);
    let cfg = MatchConfig {
        search_px: search_px as usize,
        ..MatchConfig::default()
    };
    let r = match method {
        MatchMethod::Exhaustive => exhaustive_search(&cur, &refi, start, &cfg),
        MatchMethod::Ordered => ordered_search(&cur, &refi, (0, 0), start, &cfg),
    }
    .map_err(|e| anyhow::anyhow!("{} against {}: {e}", current.display(), reference.display()))?;
    println!("dx_m,dy_m,jaccard,candidates,heading_deg,runner_up_dx_m,runner_up_dy_m,runner_up_jaccard");
    let ru = r.runner_up;
    println!(
        "{:.1},{:.1},{:.4},{},{:.1},{},{},{}",
        r.best.dx_px as f64 * mpp,
        -r.best.dy_px as f64 * mpp,
        r.best.jaccard,
        r.evaluated,
        r.best.heading_deg,
        ru.map(|c| format!("{:.1}", c.dx_px as f64 * mpp)).unwrap_or_default(),
        ru.map(|c| format!("{:.1}", -c.dy_px as f64 * mpp)).unwrap_or_default(),
        ru.map(|c| format!("{:.4}", c.jaccard)).unwrap_or_default(),
    );
    if let (Some(path), Some(m)) = (map, &r.score_map) {
        let side = m.side() as u32;
        let img = image::GrayImage::from_fn(side, side, |x, y| image::Luma([(m.at(x as i32 - m.half, y as i32 - m.half) * 255.0) as u8]));
        img.save(path).with_context(|| format!("{}: cannot write the score map", path.display()))?;
    }
    Ok(())
}
