//! Lookout: a radar and chart display for navigators.
//!
//! [`core`] is headless and holds every algorithm; [`ui`] draws the core's `Picture` with
//! eframe/egui on wgpu and sends `Command`s back.

pub mod core;
pub mod fleet;
pub mod live;
pub mod ui;

use std::path::PathBuf;

/// Where the bundled assets (coastline, routes, scenarios) are: `$LOOKOUT_ASSETS`, an `assets/`
/// folder beside the executable, or the source tree's.
pub fn assets_dir() -> PathBuf {
    if let Some(p) = std::env::var_os("LOOKOUT_ASSETS") {
        return PathBuf::from(p);
    }
    if let Some(dir) = std::env::current_exe().ok().and_then(|e| e.parent().map(|p| p.join("assets"))) {
        if dir.join("scenarios").is_dir() {
            return dir;
        }
    }
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

/// The built-in Incheon–Deokjeokdo drill.
pub fn demo_scenario() -> PathBuf {
    assets_dir().join("scenarios/incheon_deokjeokdo.toml")
}
