//! Moments saved from replays as regression tests ("Save this moment as a test" in the
//! inspector, or `lookout inspect V.db --at S --save-moment tests/regressions/NAME`): each
//! directory in `tests/regressions/` holds the recording up to the moment, the picture then and
//! the moment; one line, `moment!(NAME);`, replays it and asks for the same picture.

use lookout::core::replay::moment::replay_moment;
use std::path::Path;

/// The first place where two JSON values differ, as a path, or `None`.
fn first_difference(path: &str, a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    use serde_json::Value::{Array, Object};
    match (a, b) {
        (Object(x), Object(y)) => x.keys().chain(y.keys()).find_map(|k| match (x.get(k), y.get(k)) {
            (Some(p), Some(q)) => first_difference(&format!("{path}.{k}"), p, q),
            _ => Some(format!("{path}.{k}: present in one only")),
        }),
        (Array(x), Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (p, q))| first_difference(&format!("{path}[{i}]"), p, q)),
        _ if a == b => None,
        _ => Some(format!("{path}: now {a}, saved {b}")),
    }
}

/// The moment in `dir` replays to the picture saved with it.
fn check(dir: &Path) -> Result<(), String> {
    let (now, saved) = replay_moment(dir).map_err(|e| format!("{e:#}"))?;
    match first_difference("picture", &now, &saved) {
        None => Ok(()),
        Some(d) => Err(format!("{}: the picture differs from the saved one at {d}", dir.display())),
    }
}

macro_rules! moment {
    ($name:ident) => {
        #[test]
        fn $name() {
            let dir = crate::util::root().join("tests/regressions").join(stringify!($name));
            check(&dir).unwrap();
        }
    };
}

// the Navico HALO capture's first scans, own ship from its GLL (a moment saved with the tool)
moment!(halo_first_scans);

/// The tool itself: a moment saved from the faded-ferry recording replays to the same picture,
/// and a saved picture that is not what the replay gives is caught, with where.
#[test]
fn a_moment_saved_from_a_replay_is_a_test_that_passes_and_can_fail() {
    use lookout::core::replay::Replay;
    let dir = tempfile::tempdir().unwrap();
    let db = crate::inspect::faded_recording(dir.path());
    let mut r = Replay::open(&db, None).unwrap();
    r.command(&lookout::core::sensors::Command::Inspect { on: true, track: None });
    r.advance_to(r.span().0.plus_seconds(125.0)).unwrap();
    let moment_dir = dir.path().join("moment");
    let m = r.save_moment(&db, &moment_dir).unwrap();
    assert_eq!(m.at_s, 125.0);
    check(&moment_dir).unwrap();
    assert!(
        r.save_moment(&db, &moment_dir)
            .unwrap_err()
            .to_string()
            .contains("already holds a saved moment")
    );
    // a picture other than the replay's: one track's range changed
    let path = moment_dir.join("picture.json");
    let mut saved: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let range = &mut saved["targets"]["targets"][0]["track"]["range_m"];
    *range = serde_json::json!(range.as_f64().unwrap() + 1.0);
    std::fs::write(&path, saved.to_string()).unwrap();
    let e = check(&moment_dir).unwrap_err();
    assert!(e.contains("picture.targets.targets[0].track.range_m"), "{e}");
}
