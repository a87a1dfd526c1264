//! docs/architecture.md stays a true code map: every crate under `crates/`
//! and `xtask` has its section, and each section names every source module
//! of its crate (as `path.rs` relative to `src/`). A crate or a module added
//! without a line in the map fails here. `lib.rs`, `main.rs`, `mod.rs` and
//! `error.rs` (every crate's one error enum, said once in the doc) are not
//! listed one by one.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

const DOC: &str = include_str!("../docs/architecture.md");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The text of the section whose heading starts with "### `heading`", up to the next heading.
fn section(heading: &str) -> Option<&'static str> {
    let marker = format!("### `{heading}`");
    let start = DOC.find(&marker)?;
    let rest = &DOC[start + marker.len()..];
    let end = rest
        .find("\n### ")
        .or_else(|| rest.find("\n## "))
        .unwrap_or(rest.len());
    Some(&rest[..end])
}

/// Source modules under `src`, as paths relative to it (`config/parse.rs`).
fn modules(src: &Path) -> Vec<String> {
    fn walk(dir: &Path, src: &Path, out: &mut Vec<String>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, src, out);
            } else if p.extension().is_some_and(|e| e == "rs") {
                let name = p.file_name().unwrap().to_str().unwrap();
                if !["lib.rs", "main.rs", "mod.rs", "error.rs"].contains(&name) {
                    let rel = p.strip_prefix(src).unwrap();
                    out.push(rel.to_str().unwrap().replace('\\', "/"));
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(src, src, &mut out);
    out
}

#[test]
fn every_crate_and_module_is_in_the_code_map() {
    let mut crates: Vec<(String, PathBuf)> = std::fs::read_dir(Path::new(ROOT).join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").exists())
        .map(|p| {
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            (format!("crates/{name}"), p.join("src"))
        })
        .collect();
    crates.sort();
    assert!(crates.len() >= 12, "found {} crates", crates.len());
    crates.push(("xtask".into(), Path::new(ROOT).join("xtask/src")));
    let mut missing = Vec::new();
    for (heading, src) in &crates {
        let Some(text) = section(heading) else {
            missing.push(format!("no section \"### `{heading}`\""));
            continue;
        };
        for m in modules(src) {
            if !text.contains(&format!("`{m}`")) {
                missing.push(format!("{heading}: `{m}` is not named"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs/architecture.md is out of date:\n{}",
        missing.join("\n")
    );
}

#[test]
fn the_map_names_no_module_that_is_gone() {
    // Every `something.rs` the map names in a crate's section exists in that crate.
    let mut stale = Vec::new();
    for heading in DOC.lines().filter_map(|l| l.strip_prefix("### `")) {
        let Some(name) = heading.split('`').next() else {
            continue;
        };
        let src = Path::new(ROOT).join(name).join("src");
        if !src.is_dir() {
            continue;
        }
        let text = section(name).unwrap();
        for token in text.split('`').skip(1).step_by(2) {
            if token.ends_with(".rs") && !token.contains(' ') && !src.join(token).exists() {
                stale.push(format!("{name}: `{token}`"));
            }
        }
    }
    assert!(stale.is_empty(), "named but missing:\n{}", stale.join("\n"));
}
