//! Robust statistics against NumPy: for each case, every placement's
//! `robust` {nominal, mean, worst, quantile_90, stable_fraction} recomputed
//! by `scripts/reference/robust.py` from the study's own `uncertainty.drawn`
//! and gains (K, and L for the LQG case), on the plant written
//! independently in numpy (beams.py's beam, a chain assembled there), to
//! 1e-8 (`tests/fixtures/robust.json`). The draws themselves must be the
//! fixture's to rounding: the samples are a pure function of the seed.
//!
//! Regenerate: `QUELL_ROBUST_RESULTS=/tmp/robust cargo test --test
//! reference_robust` (writes each case's results.json there, then fails on
//! a stale fixture), then `python scripts/reference/robust.py /tmp/robust`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::collections::BTreeMap;

use common::{load, rel_err_scalar};
use quell::study::Study;
use serde::Deserialize;
use serde_json::{json, Value};

fn cases() -> Vec<(&'static str, Value)> {
    let beam = json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002, "youngs_modulus": 70e9,
            "density": 2700, "supports": "clamped-free", "elements": 20, "modes": 4,
            "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}
        }},
        "actuators": {"candidates": [1, 5, 10, 19], "count": 2},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": 0.1, "initial_state": {"static_load": {"node": 20, "force": 0.05}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
        "uncertainty": {"samples": 8, "seed": 1, "natural_frequency_std": 0.03,
                        "damping_ratio_range": [0.005, 0.02], "actuator_gain_std": 0.05},
        "robust": "worst"
    });
    let mut chain: Value = serde_json::from_str(quell::study::PAPER_CONFIG).unwrap();
    chain["simulation"]["horizon"] = json!(2.0);
    chain["sensors"] = json!({"collocated": "displacement"});
    chain["estimator"] =
        json!({"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": 1e-3});
    chain["uncertainty"] =
        json!({"samples": 8, "seed": 5, "mass_std": 0.1, "stiffness_std": 0.1, "damping_std": 0.3});
    chain["robust"] = json!({"quantile": 0.75});
    vec![("beam", beam), ("chain_lqg", chain)]
}

#[derive(Deserialize)]
struct Fixture {
    generator: BTreeMap<String, String>,
    cases: BTreeMap<String, Case>,
}

#[derive(Deserialize)]
struct Case {
    drawn: Value,
    placements: Vec<Stats>,
}

#[derive(Deserialize)]
struct Stats {
    locations: Vec<usize>,
    nominal: f64,
    mean: Option<f64>,
    worst: Option<f64>,
    quantile_90: Option<f64>,
    stable_fraction: f64,
    ranked: Option<f64>,
}

#[test]
fn robust_statistics_match_numpy() {
    let out = std::env::var_os("QUELL_ROBUST_RESULTS");
    let mut results = Vec::new();
    for (name, config) in cases() {
        let r = Study::from_json(&config.to_string())
            .unwrap()
            .run(None)
            .unwrap();
        if let Some(dir) = &out {
            let dir = std::path::Path::new(dir);
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join(format!("{name}.json")), r.to_json().unwrap()).unwrap();
        }
        results.push((name, r));
    }
    let f: Fixture = load("robust.json");
    assert!(f.generator.contains_key("numpy"));
    let close = |a: Option<f64>, b: Option<f64>, what: &str| match (a, b) {
        (Some(a), Some(b)) => assert!(rel_err_scalar(a, b) <= 1e-8, "{what}: {a} vs {b}"),
        (a, b) => assert_eq!(a, b, "{what}"),
    };
    for (name, r) in &results {
        let case = &f.cases[*name];
        let drawn = serde_json::to_value(&r.uncertainty.as_ref().unwrap().drawn).unwrap();
        assert_eq!(
            drawn, case.drawn,
            "{name}: the draws changed; regenerate the fixture"
        );
        assert_eq!(r.evaluated.len(), case.placements.len());
        for want in &case.placements {
            let e = r
                .evaluated
                .iter()
                .find(|e| e.locations == want.locations)
                .unwrap();
            let at = format!("{name} {:?}", want.locations);
            let got = e.robust.unwrap_or_else(|| panic!("{at}: {:?}", e.error));
            close(
                Some(got.nominal),
                Some(want.nominal),
                &format!("{at} nominal"),
            );
            close(got.mean, want.mean, &format!("{at} mean"));
            close(got.worst, want.worst, &format!("{at} worst"));
            close(
                got.quantile_90,
                want.quantile_90,
                &format!("{at} quantile_90"),
            );
            assert_eq!(got.stable_fraction, want.stable_fraction, "{at}");
            // The ranked statistic is the cost.
            close(e.cost, want.ranked, &format!("{at} cost"));
        }
    }
}

/// `quell study --shard I/N` then `quell merge` of a robust study (the
/// library's `run_shard`, each part through its JSON, and `merge`): the merged results keep
/// `uncertainty.drawn` and are the one-process run's, for 1 to 3 shards
/// (3 does not divide the beam's 6 placements evenly, the chain's 3 once).
#[test]
fn shards_of_a_robust_study_merge_to_the_one_run() {
    for (name, config) in cases() {
        let study = Study::from_json(&config.to_string()).unwrap();
        let one = serde_json::to_value(study.run(None).unwrap()).unwrap();
        assert!(
            one["uncertainty"]["drawn"].as_array().unwrap().len() == 8,
            "{name}"
        );
        for shards in 1..=3 {
            let parts = (0..shards)
                .map(|i| {
                    let shard = quell::search::Shard::new(i, shards).unwrap();
                    let part = study.run_shard(shard, None).unwrap();
                    // As `quell merge` reads it: from its results.json.
                    serde_json::from_str(&serde_json::to_string(&part).unwrap()).unwrap()
                })
                .collect();
            let merged = serde_json::to_value(study.merge(parts).unwrap()).unwrap();
            assert_eq!(
                merged["uncertainty"], one["uncertainty"],
                "{name}, {shards} shards: the draws"
            );
            assert_eq!(merged, one, "{name}, {shards} shards");
        }
    }
}
