//! `cargo xtask export-model` as a user runs it: the exported M, K, F (and C)
//! with their `config.json` are the same study as the original — the same
//! best placement, J of every placement to 1e-9 relative, the same natural
//! frequencies and x(0) — for beams, a chain and the paper's study; an
//! invalid config gives exit status 2 and writes nothing.

// Test helpers may panic: clippy.toml allows it in #[test] functions only.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

mod common;
use common::{read, xtask};

use serde_json::{json, Value};

fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/examples")
}

/// Runs xtask, asserting success; returns stdout.
fn ok(args: &[&str]) -> String {
    let output = xtask(args);
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// `study --quiet` of `config` (`None`: the paper's) into `out`; results.json.
fn study(config: Option<&Path>, out: &Path) -> Value {
    let mut args = vec!["study", "--quiet", "--out", out.to_str().unwrap()];
    if let Some(c) = config {
        args.extend(["--config", c.to_str().unwrap()]);
    }
    ok(&args);
    serde_json::from_str(&read(&out.join("results.json"))).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()) || a == b
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not a list: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// Exports `config` (`None`: the paper's), runs both studies, compares.
fn export_and_compare(name: &str, config: Option<&Path>, damped: bool) -> (Value, Value) {
    let root = tempfile::tempdir().unwrap();
    let exported = root.path().join("exported");
    let mut args = vec!["export-model", "--out", exported.to_str().unwrap()];
    if let Some(c) = config {
        args.extend(["--config", c.to_str().unwrap()]);
    }
    let stdout = ok(&args);
    assert!(stdout.contains("wrote"), "{name}: {stdout}");

    // The files, and a config that reads them.
    for file in ["M.mtx", "K.mtx", "F.mtx", "config.json"] {
        assert!(exported.join(file).is_file(), "{name}: no {file}");
    }
    assert_eq!(exported.join("C.mtx").is_file(), damped, "{name}: C.mtx");
    let written: Value = serde_json::from_str(&read(&exported.join("config.json"))).unwrap();
    let fe = &written["plant"]["fe_model"];
    assert_eq!(
        (&fe["mass"], &fe["stiffness"], &fe["influence"]),
        (&json!("M.mtx"), &json!("K.mtx"), &json!("F.mtx")),
        "{name}: {fe}"
    );
    assert_eq!(fe.get("damping").is_some(), damped, "{name}: {fe}");
    assert!(read(&exported.join("K.mtx"))
        .starts_with("%%MatrixMarket matrix coordinate real symmetric"));
    assert!(read(&exported.join("F.mtx")).starts_with("%%MatrixMarket matrix array real general"));

    let original = study(config, &root.path().join("original-out"));
    let again = study(
        Some(&exported.join("config.json")),
        &root.path().join("exported-out"),
    );
    compare(name, &original, &again);
    (original, again)
}

fn compare(name: &str, original: &Value, again: &Value) {
    assert_eq!(again["model"]["kind"], "fe_model", "{name}");
    assert_eq!(
        original["best"]["locations"], again["best"]["locations"],
        "{name}: best"
    );
    assert!(original["best"]["cost"].is_number(), "{name}");
    for key in ["dofs", "states"] {
        assert_eq!(original["model"][key], again["model"][key], "{name}: {key}");
    }
    assert_eq!(original["samples"], again["samples"], "{name}");
    let (f0, f1) = (
        floats(&original["model"]["natural_frequencies_hz"]),
        floats(&again["model"]["natural_frequencies_hz"]),
    );
    assert_eq!(f0.len(), f1.len(), "{name}");
    for (a, b) in f0.iter().zip(&f1) {
        assert!(close(*a, *b, 1e-9), "{name}: frequencies {f0:?} vs {f1:?}");
    }
    let (x0, x1) = (
        floats(&original["initial_state"]),
        floats(&again["initial_state"]),
    );
    let scale = x0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0, "{name}");
    for (a, b) in x0.iter().zip(&x1) {
        assert!(
            (a - b).abs() <= 1e-9 * scale,
            "{name}: x(0) {x0:?} vs {x1:?}"
        );
    }
    let cost_of = |r: &Value| -> Vec<(Value, f64)> {
        let mut v: Vec<(Value, f64)> = r["evaluated"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| {
                let cost = e["cost"].as_f64().unwrap_or_else(|| panic!("{name}: {e}"));
                (e["locations"].clone(), cost)
            })
            .collect();
        v.sort_by_key(|(l, _)| l.to_string());
        v
    };
    let (j0, j1) = (cost_of(original), cost_of(again));
    assert_eq!(j0.len(), j1.len(), "{name}");
    assert!(!j0.is_empty());
    for ((l0, a), (l1, b)) in j0.iter().zip(&j1) {
        assert_eq!(l0, l1, "{name}");
        assert!(close(*a, *b, 1e-9), "{name}: J{l0} = {a} vs {b}");
    }
}

/// A 10-element beam study; `initial_state` and `supports` vary.
fn beam(supports: &str, initial_state: Value, damping_ratio: Value) -> String {
    json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002,
            "youngs_modulus": 70e9, "density": 2700,
            "supports": supports, "elements": 10, "modes": 4, "damping_ratio": damping_ratio,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005}
        }},
        "actuators": {"candidates": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10], "count": 1},
        "control": {"dt": 0.0002, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": 0.2, "initial_state": initial_state},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
    .to_string()
}

/// [`beam`] written to a temporary config, exported and compared (no C.mtx:
/// a beam is damped by modal ratios).
fn export_beam(
    name: &str,
    supports: &str,
    initial_state: Value,
    damping_ratio: Value,
) -> (Value, Value) {
    let root = tempfile::tempdir().unwrap();
    let config = root.path().join("beam.json");
    std::fs::write(&config, beam(supports, initial_state, damping_ratio)).unwrap();
    export_and_compare(name, Some(&config), false)
}

/// `export-model --config config --out out`, whatever its exit status.
fn export(config: &Path, out: &Path) -> std::process::Output {
    xtask(&[
        "export-model",
        "--config",
        config.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn an_exported_beam_is_the_same_study() {
    let (_, again) = export_beam(
        "beam, mode 2",
        "pinned-clamped",
        json!({"mode": 2, "peak_displacement": 0.002}),
        json!([0.01, 0.02, 0.015, 0.01]),
    );
    // The beam's 19 free DOFs: w and θ at nodes 1 … 9, θ at the pin (node 0).
    assert_eq!(again["model"]["dofs"], 19);
    assert_eq!(again["config"]["plant"]["fe_model"]["modes"], 4);
}

#[test]
fn an_exported_cantilever_under_a_static_load_is_the_same_study() {
    // The beam's static-load node (0 … E) must become the DOF of its w in
    // the exported model (DOF 1 … n).
    export_beam(
        "cantilever, tip load",
        "clamped-free",
        json!({"static_load": {"node": 10, "force": 0.05}}),
        json!(0.01),
    );
}

#[test]
fn an_exported_chain_is_the_same_study() {
    let config = examples().join("five-mass-chain.json");
    let (_, again) = export_and_compare("five-mass chain", Some(&config), true);
    assert_eq!(again["model"]["dofs"], 5);
    assert!(again["config"]["plant"]["fe_model"].get("modes").is_none());
}

#[test]
fn the_exported_paper_study_is_the_same_study() {
    let (original, _) = export_and_compare("paper", None, true);
    // Table 1 of the paper: J = 2.24, 4.90, 1.71.
    let j: Vec<f64> = original["evaluated"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["cost"].as_f64().unwrap())
        .collect();
    for (got, want) in j.iter().zip([2.24, 4.90, 1.71]) {
        assert!((got - want).abs() < 0.005, "{j:?}");
    }
}

#[test]
fn an_invalid_config_exports_nothing() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("exported");
    let mut bad: Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    bad["plant"]["chain"]["masses"][1] = json!(-5);
    let config = root.path().join("bad.json");
    std::fs::write(&config, bad.to_string()).unwrap();
    for case in [config.clone(), root.path().join("missing.json")] {
        let output = export(&case, &out);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(output.stdout.is_empty());
        assert!(!out.exists(), "nothing written");
    }
    let output = export(&config, &out);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("plant.chain.masses[1]: a mass must be finite and > 0, got -5"),
        "{stderr}"
    );
    // Only the config is left in the folder: no staging folder either.
    let left: Vec<_> = std::fs::read_dir(root.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "{left:?}");

    // A whole-study rule (not the plant's) is checked too.
    let mut bad: Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    bad["control"]["dt"] = json!(0);
    std::fs::write(&config, bad.to_string()).unwrap();
    let output = export(&config, &out);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("control.dt"));
    assert!(!out.exists());
}
