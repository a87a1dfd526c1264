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

/// Each source file of every crate's `src/` (and xtask's), with its module path.
fn crate_sources() -> Vec<(String, Vec<(String, String)>)> {
    let mut roots: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    roots.sort();
    roots.push(Path::new(ROOT).join("xtask/src"));
    roots.push(Path::new(ROOT).join("src"));
    roots
        .into_iter()
        .map(|src| {
            let mut files = Vec::new();
            collect(&src, &src, &mut files);
            (src.display().to_string(), files)
        })
        .collect()
}

fn collect(dir: &Path, src: &Path, out: &mut Vec<(String, String)>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            collect(&p, src, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p.strip_prefix(src).unwrap().with_extension("");
            let parts: Vec<&str> = rel
                .iter()
                .map(|s| s.to_str().unwrap())
                .filter(|s| !["lib", "main", "mod"].contains(s))
                .collect();
            out.push((parts.join("::"), std::fs::read_to_string(&p).unwrap()));
        }
    }
}

/// The code of a file before its test module, without comment lines.
fn non_test_code(text: &str) -> String {
    let body = text.split("#[cfg(test)]").next().unwrap_or("");
    body.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules of `mods` that `text` (module `me`, parent `parent`) names
/// through `crate::…` or `super::…` paths: the longest known prefix of each.
fn uses(text: &str, me: &str, mods: &[String]) -> Vec<String> {
    let parent = me.rsplit_once("::").map_or("", |(p, _)| p);
    let mut out = Vec::new();
    for (prefix, base) in [("crate::", ""), ("super::", parent)] {
        for (i, _) in text.match_indices(prefix) {
            let before = text[..i].chars().last();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let path: String = text[i + prefix.len()..]
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            let mut segs: Vec<&str> = if base.is_empty() {
                vec![]
            } else {
                base.split("::").collect()
            };
            segs.extend(path.split("::").filter(|s| !s.is_empty()));
            for n in (1..=segs.len()).rev() {
                let t = segs[..n].join("::");
                if mods.contains(&t) && t != me {
                    out.push(t);
                    break;
                }
            }
        }
    }
    out
}

#[test]
fn no_two_modules_of_a_crate_import_each_other() {
    let mut circles = Vec::new();
    for (root, files) in crate_sources() {
        let mods: Vec<String> = files.iter().map(|(m, _)| m.clone()).collect();
        let edges: Vec<(String, Vec<String>)> = files
            .iter()
            .map(|(m, text)| (m.clone(), uses(&non_test_code(text), m, &mods)))
            .collect();
        let reach = |from: &str, to: &str| -> bool {
            // Depth-first over the import edges.
            let mut seen = vec![from.to_string()];
            let mut stack = vec![from.to_string()];
            while let Some(v) = stack.pop() {
                for w in edges
                    .iter()
                    .find(|(m, _)| *m == v)
                    .map_or(&[][..], |e| &e.1)
                {
                    if w == to {
                        return true;
                    }
                    if !seen.contains(w) {
                        seen.push(w.clone());
                        stack.push(w.clone());
                    }
                }
            }
            false
        };
        for (m, targets) in &edges {
            for t in targets {
                if m < t && reach(t, m) {
                    circles.push(format!(
                        "{root}: {} <-> {t}",
                        if m.is_empty() { "lib" } else { m }
                    ));
                }
            }
        }
    }
    assert!(
        circles.is_empty(),
        "modules in a circle:\n{}",
        circles.join("\n")
    );
}

#[test]
fn no_source_file_is_over_800_lines_before_its_tests() {
    let long: Vec<String> = crate_sources()
        .into_iter()
        .flat_map(|(root, files)| {
            files.into_iter().filter_map(move |(m, text)| {
                let n = text
                    .split("#[cfg(test)]")
                    .next()
                    .unwrap_or("")
                    .lines()
                    .count();
                (n > 800).then(|| format!("{root} {m}: {n} lines"))
            })
        })
        .collect();
    assert!(long.is_empty(), "over 800 lines:\n{}", long.join("\n"));
}
