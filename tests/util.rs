//! Shared fixtures.

use std::path::PathBuf;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn demo_scenario() -> PathBuf {
    root().join("assets/scenarios/incheon_deokjeokdo.toml")
}

/// A scratch folder holding a copy of the demo scenario with one text replaced, so a test can
/// break one thing and leave the rest valid. Relative paths in it point back to the assets.
pub fn broken_scenario(dir: &std::path::Path, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(demo_scenario()).unwrap();
    assert!(text.contains(from), "fixture text '{from}' not in the scenario");
    let assets = root().join("assets");
    let text = text
        .replace(from, to)
        .replace("../routes/", &format!("{}/routes/", assets.display()))
        .replace("../coast/", &format!("{}/coast/", assets.display()));
    let p = dir.join("broken.toml");
    std::fs::write(&p, text).unwrap();
    p
}
