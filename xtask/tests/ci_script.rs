//! `.ci/run`'s check of what `cargo xtask study` wrote: its lines, run by
//! bash under the script's `set -euo pipefail` against an output folder,
//! stop the script when a file is missing or empty, and let it go on when
//! both are there.

// Test helpers may panic: clippy.toml allows it in #[test] functions only.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The lines of .ci/run after `cargo xtask study --out "$out"`, up to the
/// next step's `echo "== …"`.
fn check_lines() -> String {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.ci/run");
    let text = std::fs::read_to_string(&script).unwrap();
    let mut lines = text
        .lines()
        .skip_while(|l| !l.starts_with("cargo xtask study --out \"$out\""))
        .skip(1)
        .take_while(|l| !l.starts_with("echo \"=="))
        .peekable();
    assert!(
        lines.peek().is_some(),
        "no check after the study in .ci/run"
    );
    lines.collect::<Vec<_>>().join("\n")
}

const NEXT_STEP: &str = "the next step runs";

/// The check as the script runs it, with a step after it (a failure in the
/// last line of a script would fail it whatever set -e does).
fn run_check(out: &Path) -> Output {
    let script = format!("set -euo pipefail\n{}\necho '{NEXT_STEP}'\n", check_lines());
    Command::new("bash")
        .arg("-c")
        .arg(script)
        .env("out", out)
        .output()
        .expect("bash runs")
}

#[test]
fn the_ci_check_stops_on_a_missing_or_empty_output() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("study");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("report.html"), "<html></html>").unwrap();

    // results.json missing: the old `test -s results.json && test -s report.html` let this pass.
    let output = run_check(&out);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "missing results.json: {stderr}");
    assert!(
        !String::from_utf8_lossy(&output.stdout).contains(NEXT_STEP),
        "the script went on"
    );
    assert!(stderr.contains("results.json"), "{stderr}");

    // Both present and non-empty: CI goes on.
    std::fs::write(out.join("results.json"), "{}").unwrap();
    let output = run_check(&out);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(String::from_utf8_lossy(&output.stdout).contains(NEXT_STEP));

    // An empty report.html.
    std::fs::write(out.join("report.html"), "").unwrap();
    let output = run_check(&out);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "empty report.html: {stderr}");
    assert!(stderr.contains("report.html"), "{stderr}");
}
