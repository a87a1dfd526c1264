//! `cargo xtask study` as a user runs it: the default study's outputs, and one
//! malformed config per class of mistake — exit status 2, a message naming
//! the JSON path and the rule, no panic, and no output folder.

// Test helpers may panic: clippy.toml allows it in #[test] functions only.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::process::Output;

mod common;
use common::{read, xtask};

use serde_json::{json, Value};

fn paper() -> Value {
    serde_json::from_str(quell_study::PAPER_CONFIG).unwrap()
}

/// Runs `study` on `config_text` into a fresh folder; returns (output, out dir, temp root).
fn study_with(config_text: &str) -> (Output, PathBuf, tempfile::TempDir) {
    let root = tempfile::tempdir().unwrap();
    let config = root.path().join("config.json");
    std::fs::write(&config, config_text).unwrap();
    let out = root.path().join("out");
    let output = xtask(&[
        "study",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    (output, out, root)
}

/// Asserts a config error: status 2, `path: …rule…` on stderr, nothing written.
fn assert_config_error(case: &str, config_text: &str, path: &str, rule: &str) {
    let (output, out, root) = study_with(config_text);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(2),
        "{case}: status; stderr: {stderr}"
    );
    assert!(
        stderr.contains(&format!("{path}: ")),
        "{case}: stderr should name the path `{path}`: {stderr}"
    );
    assert!(
        stderr.contains(rule),
        "{case}: stderr should state the rule `{rule}`: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{case}: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{case}: one message: {stderr}"
    );
    assert!(output.stdout.is_empty(), "{case}: stdout should be empty");
    assert!(!out.exists(), "{case}: --out must not exist");
    // No staging folder left beside it either: only the config.
    let left: Vec<_> = std::fs::read_dir(root.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "{case}: {left:?}");
}

fn edited(edit: impl Fn(&mut Value)) -> String {
    let mut v = paper();
    edit(&mut v);
    serde_json::to_string_pretty(&v).unwrap()
}

#[test]
fn every_class_of_config_error_names_path_and_rule() {
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "type error",
            edited(|v| v["control"]["dt"] = json!("fast")),
            "control.dt",
            "invalid type: string \"fast\", expected f64",
        ),
        (
            "type error in the search settings",
            edited(|v| v["search"] = json!({"strategy": "ga", "population": "ten"})),
            "search.population",
            "invalid type: string \"ten\", expected usize",
        ),
        (
            "type error in a weight",
            edited(|v| v["control"]["q"] = json!("I")),
            "control.q",
            "expected a number s (meaning s·I), a matrix",
        ),
        (
            "unknown field",
            edited(|v| v["plant"]["chain"]["bogus"] = json!(1)),
            "plant.chain.bogus",
            "unknown field `bogus`",
        ),
        (
            "stiffness length",
            edited(|v| v["plant"]["chain"]["stiffness"] = json!([1000, 500])),
            "plant.chain.stiffness",
            "needs 3 entries (one per element, n+1), got 2",
        ),
        (
            "damping length",
            edited(|v| v["plant"]["chain"]["damping"] = json!([0.3, 0.25, 0.2, 0.1])),
            "plant.chain.damping",
            "needs 3 entries (one per element, n+1), got 4",
        ),
        (
            "negative mass",
            edited(|v| v["plant"]["chain"]["masses"][1] = json!(-5)),
            "plant.chain.masses[1]",
            "a mass must be finite and > 0, got -5",
        ),
        (
            "zero mass",
            edited(|v| v["plant"]["chain"]["masses"][0] = json!(0)),
            "plant.chain.masses[0]",
            "a mass must be finite and > 0, got 0",
        ),
        (
            "negative stiffness",
            edited(|v| v["plant"]["chain"]["stiffness"][2] = json!(-1)),
            "plant.chain.stiffness[2]",
            "a stiffness must be finite and ≥ 0, got -1",
        ),
        (
            "negative damping",
            edited(|v| v["plant"]["chain"]["damping"][0] = json!(-0.1)),
            "plant.chain.damping[0]",
            "a damping must be finite and ≥ 0, got -0.1",
        ),
        (
            "dt = 0",
            edited(|v| v["control"]["dt"] = json!(0.0)),
            "control.dt",
            "must be finite and > 0, got 0",
        ),
        (
            "dt < 0",
            edited(|v| v["control"]["dt"] = json!(-0.001)),
            "control.dt",
            "must be finite and > 0, got -0.001",
        ),
        (
            "horizon < dt",
            edited(|v| v["simulation"]["horizon"] = json!(0.0005)),
            "simulation.horizon",
            "must be finite and ≥ control.dt = 0.001, got 0.0005",
        ),
        (
            "Q of the wrong size",
            edited(|v| v["control"]["q"] = json!([[1, 0], [0, 1]])),
            "control.q",
            "Q must be 4×4 (one row and column per state, 2n = 4), got 2 rows",
        ),
        (
            "Q with a short row",
            edited(|v| v["control"]["q"][3] = json!([0, 0, 1])),
            "control.q[3]",
            "Q must be 4×4",
        ),
        (
            "Q not symmetric",
            edited(|v| v["control"]["q"][0][1] = json!(0.5)),
            "control.q",
            "Q must be symmetric",
        ),
        (
            "Q not positive semidefinite",
            edited(|v| v["control"]["q"] = json!(-1)),
            "control.q",
            "Q must be positive semidefinite",
        ),
        (
            "R of the wrong size",
            edited(|v| v["control"]["r"] = json!([[0.01, 0], [0, 0.01]])),
            "control.r",
            "R must be 1×1 (one row and column per actuator, actuators.count = 1), got 2 rows",
        ),
        (
            "R not positive definite",
            edited(|v| v["control"]["r"] = json!([[0]])),
            "control.r",
            "R must be positive definite",
        ),
        (
            "candidate out of range",
            edited(|v| v["actuators"]["candidates"] = json!([1, 2, 4])),
            "actuators.candidates[2]",
            "a location must be in 1 … 3 for this plant, got 4",
        ),
        (
            "candidate 0",
            edited(|v| v["actuators"]["candidates"] = json!([0, 1])),
            "actuators.candidates[0]",
            "a location must be in 1 … 3 for this plant, got 0",
        ),
        (
            "repeated candidate",
            edited(|v| v["actuators"]["candidates"] = json!([1, 2, 2])),
            "actuators.candidates[2]",
            "location 2 is listed twice",
        ),
        (
            "count larger than the candidates",
            edited(|v| v["actuators"]["count"] = json!(4)),
            "actuators.count",
            "must be in 1 … 3 (the number of candidates), got 4",
        ),
        (
            "initial state of the wrong length",
            edited(|v| v["simulation"]["initial_state"] = json!([0.001, 0])),
            "simulation.initial_state",
            "needs 4 entries (n displacements then n velocities), got 2",
        ),
        (
            "non-finite number",
            quell_study::PAPER_CONFIG.replacen("[10, 5]", "[10, 1e999]", 1),
            "plant.chain.masses[1]",
            "a number must be finite",
        ),
        (
            "malformed JSON (truncated)",
            quell_study::PAPER_CONFIG[..40].to_string(),
            "plant.chain.masses",
            "malformed JSON: EOF while parsing",
        ),
        (
            "malformed JSON (trailing text)",
            format!("{} }}", quell_study::PAPER_CONFIG),
            ".",
            "malformed JSON: trailing characters at line",
        ),
        (
            "malformed JSON (NaN literal)",
            quell_study::PAPER_CONFIG.replacen("0.3,", "NaN,", 1),
            "plant.chain.damping[0]",
            "malformed JSON: expected value at line",
        ),
        (
            "unknown criterion",
            edited(|v| v["criterion"] = json!("sum_of_everything")),
            "criterion",
            "unknown criterion \"sum_of_everything\"",
        ),
        (
            "unknown strategy",
            edited(|v| v["search"] = json!({"strategy": "annealing"})),
            "search.strategy",
            "unknown strategy `annealing`",
        ),
        (
            "GA setting out of range",
            edited(|v| v["search"] = json!({"strategy": "ga", "elite": 10})),
            "search.elite",
            "must be < population, got 10",
        ),
    ];
    for (case, text, path, rule) in &cases {
        assert_config_error(case, text, path, rule);
    }
}

#[test]
fn unreadable_config_is_a_config_error() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let missing = root.path().join("missing.json");
    let output = xtask(&[
        "study",
        "--config",
        missing.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("cannot read config"));
    assert!(!out.exists());
}

#[test]
fn default_run_prints_table_1_and_writes_every_output() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("study");
    let output = xtask(&["study", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    // Not a terminal: no progress bar, nothing on stderr.
    assert!(stderr.is_empty(), "{stderr}");
    for (placement, j, ratio) in [
        ("1", "2.24", "1.31"),
        ("2", "4.90", "2.87"),
        ("3", "1.71", "1.00"),
    ] {
        let line = stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(placement))
            .unwrap_or_else(|| panic!("no row {placement}: {stdout}"));
        let cells: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(&cells[1..3], &[j, ratio], "{line}");
    }
    assert!(stdout.contains("best: 3"), "{stdout}");
    assert!(
        stdout.contains(&out.display().to_string()),
        "the folder is printed: {stdout}"
    );

    let mut expected = vec![
        "results.json".to_string(),
        "table.md".to_string(),
        "report.html".to_string(),
        "figures/cost.svg".to_string(),
        "figures/modes.svg".to_string(),
    ];
    expected.push("trajectories/open_loop.csv".to_string());
    for p in 1..=3 {
        expected.push(format!("trajectories/{p}.csv"));
        for m in 1..=2 {
            expected.push(format!("figures/response-{p}-m{m}.svg"));
        }
    }
    for file in &expected {
        assert!(out.join(file).is_file(), "missing {file}");
    }
    // Exhaustive search: no convergence plot.
    assert!(!out.join("figures/convergence.svg").exists());

    let table = read(&out.join("table.md"));
    assert!(table.contains("| 3 (best) | 1.71 | 1.00 |"), "{table}");
    let results: Value = serde_json::from_str(&read(&out.join("results.json"))).unwrap();
    assert_eq!(results["best"]["locations"], json!([3]));

    let csv = read(&out.join("trajectories/3.csv"));
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,q1,q2,v1,v2,u1"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 10_000);
    assert!(rows[0].starts_with("0,1e-3,0,0,0,"), "{}", rows[0]);
    let last: Vec<f64> = rows[9_999].split(',').map(|c| c.parse().unwrap()).collect();
    assert_eq!(last.len(), 6);
    assert!((last[0] - 9.999).abs() < 1e-9);
    let open = read(&out.join("trajectories/open_loop.csv"));
    let mut lines = open.lines();
    assert_eq!(lines.next(), Some("t,q1_open,q2_open,v1_open,v2_open"));
    assert_eq!(lines.next(), Some("0,1e-3,0,0,0"));
    assert_eq!(lines.count(), 9_999);

    let svg = read(&out.join("figures/response-3-m1.svg"));
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("time (s)") && svg.contains("displacement of M1 (mm)"));
    assert!(svg.contains("controlled (LQR)") && svg.contains("uncontrolled"));

    let html = read(&out.join("report.html"));
    assert!(html.starts_with("<!DOCTYPE html>"));
    let figures = std::fs::read_dir(out.join("figures")).unwrap().count();
    // J per placement, 3 × 2 responses, the mode shapes.
    assert_eq!(figures, 8);
    assert_eq!(html.matches("<svg").count(), figures, "every figure inline");
    assert!(html.contains("href=\"trajectories/3.csv\""));
    assert!(html.contains("1.71") && html.contains("2.24") && html.contains("4.90"));
    assert!(!html.contains("<script"), "self-contained, no scripts");

    // Nothing else beside the output folder.
    let left: Vec<_> = std::fs::read_dir(root.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "{left:?}");

    // A second, quiet run replaces the first and prints nothing.
    let again = xtask(&["study", "--quiet", "--out", out.to_str().unwrap()]);
    assert!(again.status.success());
    assert!(again.stdout.is_empty() && again.stderr.is_empty());
    assert!(out.join("report.html").is_file());
}
