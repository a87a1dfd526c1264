//! `quell study` and `quell export-model` as a user runs them: the same
//! results as the library's `Study::run`, the default output folder in the
//! current folder, exit status 2 and nothing written for a bad config.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{chain_2_of_8, ok, quell_in, read_json};
use quell_study::Study;
use serde_json::{json, Value};

/// The library's results of a config file, as JSON.
fn library(config: &std::path::Path) -> Value {
    let study = Study::from_file(config).unwrap();
    serde_json::from_str(&study.run(None).unwrap().to_json().unwrap()).unwrap()
}

#[test]
fn study_without_out_writes_quell_study_in_the_current_folder() {
    let root = tempfile::tempdir().unwrap();
    let stdout = ok(root.path(), &["study"]);
    let out = root.path().join("quell-study");
    for f in ["results.json", "table.md", "report.html"] {
        assert!(out.join(f).is_file(), "{f} missing; stdout: {stdout}");
    }
    let results = read_json(&out.join("results.json"));
    let expected: Value = serde_json::from_str(
        &Study::from_json(quell_study::PAPER_CONFIG)
            .unwrap()
            .run(None)
            .unwrap()
            .to_json()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(results, expected);
    // The paper's Table 1: J = 2.24, 4.90, 1.71 for an actuator at 1, 2, 3.
    let j: Vec<String> = results["evaluated"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| quell_study::results::sig3(e["cost"].as_f64().unwrap()))
        .collect();
    assert_eq!(j, ["2.24", "4.90", "1.71"]);
    assert_eq!(results["best"]["locations"], json!([3]));
    assert!(stdout.contains("best: 3"), "{stdout}");
}

#[test]
fn study_with_config_and_out_equals_the_library_run() {
    let root = tempfile::tempdir().unwrap();
    let config = root.path().join("chain.json");
    std::fs::write(&config, chain_2_of_8(json!({"strategy": "exhaustive"}))).unwrap();
    let out = root.path().join("deep/out");
    let stdout = ok(
        root.path(),
        &[
            "study",
            "--quiet",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(stdout.is_empty(), "--quiet prints nothing: {stdout}");
    let results = read_json(&out.join("results.json"));
    assert_eq!(results, library(&config));
    assert_eq!(results["evaluated"].as_array().unwrap().len(), 28);
    assert!(!root.path().join("quell-study").exists());
}

#[test]
fn an_invalid_config_exits_2_and_writes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let config = root.path().join("bad.json");
    std::fs::write(
        &config,
        chain_2_of_8(json!({"strategy": "exhaustive"})).replace("\"count\": 2", "\"count\": 9"),
    )
    .unwrap();
    let output = quell_in(
        root.path(),
        &["study", "--config", config.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("actuators.count"), "{stderr}");
    assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
}

/// A bad value in one of the LQG / validation / robust sections is a
/// config error too: exit 2, its JSON path on stderr.
#[test]
fn a_bad_estimator_exits_2() {
    let root = tempfile::tempdir().unwrap();
    let config = root.path().join("bad.json");
    let mut v: serde_json::Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    v["sensors"] = json!({"collocated": "displacement"});
    v["estimator"] =
        json!({"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": -1.0});
    std::fs::write(&config, v.to_string()).unwrap();
    let output = quell_in(
        root.path(),
        &["study", "--config", config.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("estimator.measurement_noise_std"),
        "{stderr}"
    );
}

/// `validation.modes: "all"` on an FE model of more than 2 000 DOFs (a
/// 2 001-mass chain written as Matrix Market files): exit 2, the JSON path
/// and the limit on stderr, nothing written.
#[test]
fn validation_of_every_mode_beyond_2000_dofs_exits_2() {
    let root = tempfile::tempdir().unwrap();
    let n = 2001;
    // M = I, K = 1000·tridiag(−1, 2, −1), F: point forces at DOFs 501 and 1501.
    let mut m = format!("%%MatrixMarket matrix coordinate real symmetric\n{n} {n} {n}\n");
    let mut k = format!(
        "%%MatrixMarket matrix coordinate real symmetric\n{n} {n} {}\n",
        2 * n - 1
    );
    for i in 1..=n {
        m += &format!("{i} {i} 1\n");
        k += &format!("{i} {i} 2000\n");
        if i > 1 {
            k += &format!("{i} {} -1000\n", i - 1);
        }
    }
    let f = format!("%%MatrixMarket matrix coordinate real general\n{n} 2 2\n501 1 1\n1501 2 1\n");
    for (name, text) in [("M.mtx", m), ("K.mtx", k), ("F.mtx", f)] {
        std::fs::write(root.path().join(name), text).unwrap();
    }
    let config = root.path().join("all.json");
    let v = json!({
        "plant": {"fe_model": {"mass": "M.mtx", "stiffness": "K.mtx", "influence": "F.mtx",
                               "damping_ratio": 0.01, "modes": 4}},
        "actuators": {"candidates": "all", "count": 1},
        "control": {"dt": 1e-3, "q": 1, "r": 1e-4},
        "simulation": {"horizon": 0.05, "initial_state": {"static_load": {"node": 700, "force": 1.0}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
        "validation": {"modes": "all"}
    });
    std::fs::write(&config, v.to_string()).unwrap();
    let output = quell_in(
        root.path(),
        &["study", "--config", config.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("validation.modes") && stderr.contains("2000"),
        "{stderr}"
    );
    assert!(!root.path().join("quell-study").exists());
}

#[test]
fn export_model_then_study_is_the_same_study() {
    let root = tempfile::tempdir().unwrap();
    let config = root.path().join("chain.json");
    std::fs::write(&config, chain_2_of_8(json!({"strategy": "exhaustive"}))).unwrap();
    let model = root.path().join("model");
    ok(
        root.path(),
        &[
            "export-model",
            "--config",
            config.to_str().unwrap(),
            "--out",
            model.to_str().unwrap(),
        ],
    );
    for f in ["M.mtx", "K.mtx", "F.mtx", "C.mtx", "config.json"] {
        assert!(model.join(f).is_file(), "{f}");
    }
    let original = library(&config);
    let out = root.path().join("again");
    ok(
        root.path(),
        &[
            "study",
            "--quiet",
            "--config",
            model.join("config.json").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let again = read_json(&out.join("results.json"));
    assert_eq!(again["best"]["locations"], original["best"]["locations"]);
    let costs = |v: &Value| -> Vec<f64> {
        v["evaluated"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["cost"].as_f64().unwrap())
            .collect()
    };
    let (a, b) = (costs(&original), costs(&again));
    assert_eq!(a.len(), 28);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{x} vs {y}");
    }
}

/// A plate with 208 displacement outputs: the CSVs carry the modal
/// coordinates and the 64 outputs of largest open-loop peak, which
/// results.json (`model.written_outputs`) and stderr say; J uses all 208.
#[test]
fn many_outputs_are_cut_to_64_in_the_csvs() {
    let root = tempfile::tempdir().unwrap();
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/examples/cantilever-plate-greedy.json");
    let mut config: Value = read_json(&example);
    config["actuators"] = json!({"candidates": [1, 6, 97], "count": 1});
    config["search"] = json!({"strategy": "exhaustive"});
    let path = root.path().join("plate.json");
    std::fs::write(&path, config.to_string()).unwrap();
    let output = quell_in(
        root.path(),
        &["study", "--config", "plate.json", "--out", "out"],
    );
    assert!(output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("carry 64 of the 208 displacement outputs"),
        "{stderr}"
    );
    let results = read_json(&root.path().join("out/results.json"));
    let written = &results["model"]["written_outputs"];
    assert_eq!(written["count"], 64);
    assert_eq!(written["of"], 208);
    let labels: Vec<String> = written["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap().to_string())
        .collect();
    let csv = std::fs::read_to_string(root.path().join("out/trajectories/open_loop.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    // t, 10 η, 10 η̇, then the 64 outputs.
    assert_eq!(header.len(), 1 + 20 + 64);
    let outputs: Vec<String> = header[21..]
        .iter()
        .map(|c| c.trim_end_matches("_open").to_string())
        .collect();
    assert_eq!(outputs, labels);
    // J is the library's, over every output.
    let library = library(&path);
    assert_eq!(results["evaluated"], library["evaluated"]);
}
