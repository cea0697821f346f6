//! `src/core` must never import the UI stack (DESIGN.md: the headless core).

use crate::util::root;

#[test]
fn core_imports_no_ui_crate() {
    let mut bad = Vec::new();
    let mut stack = vec![root().join("src/core")];
    let mut files = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                files += 1;
                for (n, line) in std::fs::read_to_string(&p).unwrap().lines().enumerate() {
                    let code = line.split("//").next().unwrap_or("");
                    for forbidden in ["egui", "eframe", "wgpu", "winit", "rfd", "crate::ui"] {
                        let hit = code.contains(&format!("{forbidden}::")) || code.contains(&format!("use {forbidden}"));
                        if hit {
                            bad.push(format!("{}:{}: {}", p.display(), n + 1, line.trim()));
                        }
                    }
                }
            }
        }
    }
    assert!(files > 10, "scanned only {files} files");
    assert!(bad.is_empty(), "core imports the UI stack:\n{}", bad.join("\n"));
}
