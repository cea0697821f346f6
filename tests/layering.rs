//! The layers of DESIGN.md, checked in the source, and the size of the code's units.
//!
//! - `src/core` is headless: no egui, eframe, wgpu, winit or rfd, no `crate::ui`, no sockets
//!   (`crate::live`).
//! - Algorithm modules know neither the engine, nor the Picture, nor the voyage store, nor the
//!   simulator, nor the session and its sources.
//! - The voyage store knows neither the engine nor the simulator nor the session.
//! - The simulator knows neither the engine nor the store.
//! - The UI uses the Picture, the Commands, the session API and the types the Picture carries.
//! - No source file over 600 lines, no function over 80.

use crate::util::root;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The algorithm modules (DESIGN.md's list, with the own-ship estimator and the target watch
/// that the engine was split into).
const ALGORITHMS: [&str; 24] = [
    "acquisition",
    "ais",
    "alerts",
    "ata",
    "capture",
    "chart",
    "csvutil",
    "current",
    // where the user's cache is: below everything that keeps one
    "dirs",
    "enc",
    "fix",
    "geo",
    "gnss",
    "monitor",
    "nmea",
    "own_ship",
    "radar",
    "radar_tools",
    "relpos",
    "rng",
    "route",
    "sensors",
    "time",
    "truth",
];
/// What ties the algorithms together: no algorithm may use these.
const ABOVE_ALGORITHMS: [&str; 11] = [
    "debrief", "drill", "engine", "import", "library", "picture", "replay", "report", "session", "sim", "voyage",
];
/// What the store may not use.
const ABOVE_STORE: [&str; 9] = ["debrief", "drill", "engine", "import", "library", "replay", "report", "session", "sim"];
/// What the simulator may not use.
const ABOVE_SIM: [&str; 9] = ["debrief", "drill", "engine", "import", "library", "replay", "report", "session", "voyage"];
/// What the UI may use: the Picture and the types it carries, Commands, the sessions.
const UI_MAY_USE: [&str; 16] = [
    "ais",
    "alerts",
    "ata",
    "chart",
    // the ENC and its portrayal: what the chart layer draws
    "enc",
    "drill",
    "fix",
    "geo",
    "monitor",
    "picture",
    "radar",
    "radar_tools",
    "replay",
    "sensors",
    "session",
    "truth",
];

fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The code of a line, without its comment.
fn code(line: &str) -> &str {
    line.split("//").next().unwrap_or("")
}

/// The core modules a file names (`crate::core::x`).
fn core_modules_used(text: &str) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    for line in text.lines().map(code) {
        let mut rest = line;
        while let Some(i) = rest.find("crate::core::") {
            rest = &rest[i + "crate::core::".len()..];
            let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            used.insert(name);
        }
    }
    used
}

/// The core module a file under `src/core` belongs to.
fn core_module_of(file: &Path) -> String {
    let rel = file.strip_prefix(root().join("src/core")).unwrap();
    let first = rel.components().next().unwrap().as_os_str().to_string_lossy().to_string();
    first.trim_end_matches(".rs").to_string()
}

#[test]
fn core_imports_no_ui_crate_and_no_sockets() {
    let mut bad = Vec::new();
    let files = rust_files(&root().join("src/core"));
    assert!(files.len() > 10, "scanned only {} files", files.len());
    for p in &files {
        for (n, line) in std::fs::read_to_string(p).unwrap().lines().enumerate() {
            let c = code(line);
            for forbidden in ["egui", "eframe", "wgpu", "winit", "rfd", "crate::ui", "crate::live"] {
                if c.contains(&format!("{forbidden}::")) || c.contains(&format!("use {forbidden}")) {
                    bad.push(format!("{}:{}: {}", p.display(), n + 1, line.trim()));
                }
            }
            // addresses are data; sockets are I/O, which is `crate::live`'s
            if ["UdpSocket", "TcpStream", "TcpListener"].iter().any(|s| c.contains(s)) {
                bad.push(format!("{}:{}: {}", p.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(bad.is_empty(), "core imports the UI stack or sockets:\n{}", bad.join("\n"));
}

fn layer_violations(files: &[PathBuf], of: impl Fn(&Path) -> Option<&'static [&'static str]>) -> Vec<String> {
    let mut bad = Vec::new();
    for p in files {
        let Some(forbidden) = of(p) else { continue };
        let used = core_modules_used(&std::fs::read_to_string(p).unwrap());
        for m in used.iter().filter(|m| forbidden.contains(&m.as_str())) {
            bad.push(format!("{} uses crate::core::{m}", p.strip_prefix(root()).unwrap().display()));
        }
    }
    bad
}

#[test]
fn algorithms_store_and_simulator_keep_to_their_layers() {
    let files = rust_files(&root().join("src/core"));
    let bad = layer_violations(&files, |p| {
        let m = core_module_of(p);
        if ALGORITHMS.contains(&m.as_str()) {
            Some(&ABOVE_ALGORITHMS[..])
        } else if m == "voyage" {
            Some(&ABOVE_STORE[..])
        } else if m == "sim" {
            Some(&ABOVE_SIM[..])
        } else {
            None
        }
    });
    assert!(bad.is_empty(), "layers crossed:\n{}", bad.join("\n"));
    // every core module is placed in a layer or named as one that ties them together
    let modules: BTreeSet<String> = files.iter().map(|p| core_module_of(p)).filter(|m| m != "mod").collect();
    let unplaced: Vec<&String> = modules
        .iter()
        .filter(|m| !ALGORITHMS.contains(&m.as_str()) && !ABOVE_ALGORITHMS.contains(&m.as_str()))
        .collect();
    assert!(unplaced.is_empty(), "core modules in no layer: {unplaced:?}");
}

#[test]
fn the_ui_uses_the_picture_commands_and_sessions_only() {
    let files = rust_files(&root().join("src/ui"));
    let mut bad = Vec::new();
    for p in &files {
        for m in core_modules_used(&std::fs::read_to_string(p).unwrap()) {
            if !UI_MAY_USE.contains(&m.as_str()) {
                bad.push(format!("{} uses crate::core::{m}", p.strip_prefix(root()).unwrap().display()));
            }
        }
    }
    assert!(bad.is_empty(), "the UI reaches behind the Picture:\n{}", bad.join("\n"));
}

#[test]
fn the_layering_check_finds_what_it_looks_for() {
    let text = "use crate::core::engine::Engine; // crate::core::voyage in a comment\nlet x = crate::core::sim::Sim::new(sc);";
    let used = core_modules_used(text);
    assert_eq!(used.into_iter().collect::<Vec<_>>(), ["engine", "sim"]);
}

/// Lengths of the functions in a file: (first line, name, lines), found by indentation (the
/// code is rustfmt-formatted: a function's closing brace is at its `fn`'s indentation).
fn function_lengths(text: &str) -> Vec<(usize, String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let head = t.trim_start_matches("pub(crate) ").trim_start_matches("pub(super) ").trim_start_matches("pub ");
        let head = head.trim_start_matches("const ").trim_start_matches("async ").trim_start_matches("unsafe ");
        let Some(sig) = head.strip_prefix("fn ") else { continue };
        if t.ends_with(';') {
            continue;
        }
        let indent = l.len() - t.len();
        let close = format!("{}}}", " ".repeat(indent));
        let Some(end) = lines[i + 1..]
            .iter()
            .position(|x| x.starts_with(&close) && x.len() - x.trim_start().len() == indent)
        else {
            continue;
        };
        let name: String = sig.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        out.push((i + 1, name, end + 2));
    }
    out
}

#[test]
fn no_file_over_600_lines_and_no_function_over_80() {
    let mut bad = Vec::new();
    for dir in ["src", "tests", "benches", "examples"] {
        for p in rust_files(&root().join(dir)) {
            let text = std::fs::read_to_string(&p).unwrap();
            let rel = p.strip_prefix(root()).unwrap().display().to_string();
            if dir != "tests" && text.lines().count() > 600 {
                bad.push(format!("{rel}: {} lines", text.lines().count()));
            }
            for (line, name, n) in function_lengths(&text) {
                if n > 80 {
                    bad.push(format!("{rel}:{line}: fn {name} is {n} lines"));
                }
            }
        }
    }
    assert!(bad.is_empty(), "units too large:\n{}", bad.join("\n"));
}

#[test]
fn function_lengths_are_measured_from_fn_to_its_brace() {
    let text = "impl X {\n    pub fn a(&self) {\n        let y = 1;\n    }\n\n    fn b() -> u8 {\n        2\n    }\n}\nfn c();\n";
    assert_eq!(function_lengths(text), [(2, "a".to_string(), 3), (6, "b".to_string(), 3)]);
}
