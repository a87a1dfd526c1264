//! `Study::merge` of GA islands (`run_shard`): a placement two islands both
//! evaluated is one distinct evaluation of the merged study, whether the
//! parts or the merge keep every placement or only the best N.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // integration tests fail by panicking

use std::collections::HashSet;

use quell_search::Shard;
use quell_study::{Study, StudyResults};
use serde_json::{json, Value};

const ISLANDS: usize = 2;

/// The six-mass example (C(7, 2) = 21 placements) under a small GA whose two
/// islands meet many of the same placements, keeping `keep`.
fn study(keep: Value) -> Study {
    let base = include_str!("../../../docs/examples/six-mass-two-actuators.json");
    let mut doc: Value = serde_json::from_str(base).unwrap();
    doc["search"] = json!({"strategy": "ga", "seed": 3, "population": 6, "generations": 3});
    doc["output"] = json!({ "keep_evaluated": keep });
    Study::from_json(&doc.to_string()).unwrap()
}

fn islands(study: &Study) -> Vec<StudyResults> {
    (0..ISLANDS)
        .map(|i| {
            study
                .run_shard(Shard::new(i, ISLANDS).unwrap(), None)
                .unwrap()
        })
        .collect()
}

fn histogram_total(r: &StudyResults) -> usize {
    r.costs.histogram.iter().map(|b| b.count as usize).sum()
}

/// The merged counts agree with each other: every distinct placement is
/// feasible or not, and every feasible one is in the histogram once.
fn assert_consistent(r: &StudyResults, case: &str) {
    let s = &r.search;
    assert_eq!(
        r.costs.feasible + r.costs.infeasible,
        s.unique_evaluations,
        "{case}"
    );
    assert_eq!(histogram_total(r), r.costs.feasible, "{case}");
}

#[test]
fn islands_that_meet_a_placement_count_it_once() {
    let all = study(json!("all"));
    let parts = islands(&all);
    let sets: Vec<HashSet<Vec<usize>>> = parts
        .iter()
        .map(|p| p.evaluated.iter().map(|e| e.locations.clone()).collect())
        .collect();
    for (p, s) in parts.iter().zip(&sets) {
        assert!(p.search.kept_all);
        assert_eq!(p.search.unique_evaluations, s.len());
    }
    let union: HashSet<Vec<usize>> = sets.iter().flatten().cloned().collect();
    let summed: usize = parts.iter().map(|p| p.search.unique_evaluations).sum();
    let largest = sets.iter().map(HashSet::len).max().unwrap();
    // The islands share placements, and neither met them all (else the cases
    // below would not tell the counts apart).
    assert!(union.len() < summed, "{} vs {summed}", union.len());
    assert!(largest < union.len(), "{largest} vs {}", union.len());

    let merged = all.merge(parts.clone()).unwrap();
    assert!(merged.search.kept_all);
    assert_eq!(merged.search.unique_evaluations, union.len());
    assert_eq!(merged.evaluated.len(), union.len());
    assert_consistent(&merged, "all");

    // keep_evaluated: the union's size. Each island and the merge keep all.
    let exact = study(json!(union.len()));
    let r = exact.merge(islands(&exact)).unwrap();
    assert!(r.search.kept_all, "{} distinct fit", union.len());
    assert_eq!(r.search.unique_evaluations, union.len());
    assert_eq!(r.evaluated, merged.evaluated);
    assert_eq!(r.costs, merged.costs);

    // keep_evaluated between the largest island and the union: every island
    // keeps all, the merge its best N; the count is still exact.
    let cut = study(json!(largest));
    let r = cut.merge(islands(&cut)).unwrap();
    assert!(!r.search.kept_all);
    assert_eq!(r.evaluated.len(), largest);
    assert_eq!(r.search.unique_evaluations, union.len());
    assert_eq!(r.costs, merged.costs);
    let mut best: Vec<_> = merged.evaluated.clone();
    best.sort_by(|a, b| merged.by_rank(a, b));
    best.truncate(largest);
    assert_eq!(r.evaluated, best, "the best N of the union, best first");

    // keep_evaluated below an island's count: a placement one island did not
    // keep may have been met by the other, so the count is an upper bound,
    // never below the truth nor above the islands' sum.
    let small = study(json!(2));
    let parts = islands(&small);
    assert!(parts.iter().all(|p| !p.search.kept_all));
    let r = small.merge(parts).unwrap();
    assert!(!r.search.kept_all);
    assert!(
        (union.len()..=summed).contains(&r.search.unique_evaluations),
        "{} not in {}..={summed}",
        r.search.unique_evaluations,
        union.len()
    );
    assert_consistent(&r, "best 2");
}
