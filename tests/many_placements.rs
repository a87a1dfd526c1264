//! The million-placement target run small: C(60, 2) = 1 770 placements of
//! two force patterns on a 2-DOF plant (`quell_test_support::force_patterns_config`,
//! the study `cargo xtask bench-placements` runs with 1 500 patterns).
//!
//! results.json keeps a bounded list (`output.keep_evaluated`) in a total
//! rank order, counts every cost on fixed bins, and shards merged give
//! exactly the one run's kept list, best and histogram, whether each part
//! was cut to the best N or not.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use quell::search::Shard;
use quell::study::{Study, StudyResults};

const PATTERNS: usize = 60;
const PLACEMENTS: usize = 60 * 59 / 2;

fn study(keep: serde_json::Value) -> Study {
    let mut config: serde_json::Value =
        serde_json::from_str(&quell_test_support::force_patterns_config(PATTERNS)).unwrap();
    if !keep.is_null() {
        config["output"] = serde_json::json!({ "keep_evaluated": keep });
    }
    Study::from_json(&config.to_string()).unwrap()
}

fn merged(study: &Study, shards: usize) -> StudyResults {
    let parts = (0..shards)
        .map(|i| {
            study
                .run_shard(Shard::new(i, shards).unwrap(), None)
                .unwrap()
        })
        .collect();
    study.merge(parts).unwrap()
}

#[test]
fn keeping_all_lists_every_placement_in_enumeration_order() {
    let s = study(serde_json::json!("all"));
    let r = s.run(None).unwrap();
    assert!(r.search.kept_all);
    assert_eq!(r.evaluated.len(), PLACEMENTS);
    assert_eq!(r.search.unique_evaluations, PLACEMENTS);
    assert_eq!(r.evaluated[0].locations, [1, 2]);
    assert_eq!(r.evaluated[1].locations, [1, 3]);
    assert_eq!(r.costs.feasible, PLACEMENTS);
    let counted: u64 = r.costs.histogram.iter().map(|b| b.count).sum();
    assert_eq!(counted as usize, PLACEMENTS);
    // Every J lies in its bin, and the best J in the lowest bin.
    let best = r.best.as_ref().unwrap();
    let first = r.costs.histogram[0];
    assert!(first.lower <= best.cost && best.cost < first.upper);
    for e in &r.evaluated {
        let j = e.cost.unwrap();
        assert!(j >= first.lower && j > 0.0);
    }
    // The best is the least J of all, and J = x₀ᵀ P x₀ > 0.
    let least = r
        .evaluated
        .iter()
        .map(|e| e.cost.unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best.cost, least);
    assert_eq!(merged(&s, 4), r, "4 shards merged = one run");
}

#[test]
fn keeping_the_best_n_is_the_one_runs_best_n_in_rank_order() {
    let all = study(serde_json::json!("all")).run(None).unwrap();
    let mut ranked = all.evaluated.clone();
    ranked.sort_by(|a, b| all.by_rank(a, b));
    for n in [1, 100, 500] {
        let s = study(serde_json::json!(n));
        let r = s.run(None).unwrap();
        assert!(!r.search.kept_all);
        assert_eq!(r.evaluated.len(), n);
        assert_eq!(r.search.unique_evaluations, PLACEMENTS);
        assert_eq!(r.costs, all.costs, "the histogram counts every placement");
        assert_eq!(r.best, all.best);
        assert_eq!(r.evaluated, ranked[..n], "keep {n}");
        // 500: each of 4 parts (~442) keeps all, the merge cuts to 500;
        // 100: every part is cut, the merge picks the best of their best.
        for shards in [3, 4] {
            assert_eq!(merged(&s, shards), r, "keep {n}, {shards} shards");
        }
    }
}

#[test]
fn bad_keep_evaluated_names_its_path() {
    for bad in [
        serde_json::json!(0),
        serde_json::json!("most"),
        serde_json::json!(-3),
    ] {
        let mut config: serde_json::Value =
            serde_json::from_str(&quell_test_support::force_patterns_config(4)).unwrap();
        config["output"] = serde_json::json!({ "keep_evaluated": bad });
        let e = Study::from_json(&config.to_string()).err().unwrap();
        assert_eq!(e.path, "output.keep_evaluated", "{e}");
    }
    let mut config: serde_json::Value =
        serde_json::from_str(&quell_test_support::force_patterns_config(4)).unwrap();
    config["output"] = serde_json::json!({ "trajectories": "some" });
    let e = Study::from_json(&config.to_string()).err().unwrap();
    assert_eq!(e.path, "output.trajectories", "{e}");
}
