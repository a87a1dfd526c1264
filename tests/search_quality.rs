//! The search-quality claims of docs/search.md, asserted (deterministic: every
//! run is seeded; this is not a timing test).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "common/quality.rs"]
mod quality;

use quell::search::{Executor, Ga, GaParams, Greedy, Placement};

#[test]
fn ga_finds_the_3_of_16_optimum_for_most_seeds_within_40_percent_of_the_space() {
    let (space, table) = quality::cost_table();
    assert_eq!(table.len(), 560);
    let optimum = table
        .iter()
        .filter_map(|(p, c)| c.as_ref().ok().map(|c| (p.clone(), *c)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let lookup = |p: &Placement| table[p].clone();
    let mut hits = 0;
    for seed in 0..10 {
        let params = GaParams {
            seed,
            population: 20,
            generations: 30,
            ..GaParams::default()
        };
        let r = Executor::new(&space, &lookup)
            .run(Ga::new(params).unwrap())
            .unwrap();
        assert!(
            r.unique_evaluations <= 224,
            "seed {seed}: {} evaluations",
            r.unique_evaluations
        );
        if r.best.unwrap().placement == optimum.0 {
            hits += 1;
        }
    }
    eprintln!("the GA found the optimum for {hits} of 10 seeds");
    assert!(hits >= 8, "the GA found the optimum for {hits} of 10 seeds");
}

#[test]
fn greedy_reaches_a_local_optimum_of_the_3_of_16_problem_and_the_study_agrees() {
    let (space, table) = quality::cost_table();
    let partial = quality::partial_table();
    let lookup = |p: &Placement| table.get(p).or_else(|| partial.get(p)).unwrap().clone();
    let r = Executor::new(&space, &lookup).run(Greedy::new()).unwrap();
    assert_eq!(r.termination.as_str(), "local_optimum");
    assert_eq!(r.partial_evaluations, 16 + 15, "16 singles, 15 pairs");
    let best = r.best.clone().unwrap();
    // A local optimum: no 1-swap neighbour is better.
    for n in space.neighbours(&best.placement) {
        let c = table[&n].clone().map_or(f64::INFINITY, |c| c);
        assert!(c >= best.cost, "{n:?} improves on {best:?}");
    }
    let optimum = table
        .values()
        .filter_map(|c| c.as_ref().ok().copied())
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "greedy: J = {} (optimum {optimum}), {} placements + {} partial",
        best.cost, r.unique_evaluations, r.partial_evaluations
    );
    // docs/search.md's row: on this problem greedy ends at the global optimum
    // after 40 placements and 31 partial ones.
    assert_eq!(best.cost, optimum);
    assert_eq!(r.unique_evaluations, 40);
    // The same search through the study (`"strategy": "greedy"`).
    let mut v: serde_json::Value = serde_json::from_str(&quality::config()).unwrap();
    v["search"] = serde_json::json!({"strategy": "greedy"});
    let study = quell::study::Study::from_json(&v.to_string()).unwrap();
    let results = study.run(None).unwrap();
    assert_eq!(results.search.strategy, "greedy");
    assert_eq!(results.search.partial_evaluations, 31);
    assert_eq!(results.best.unwrap().cost, best.cost);
    assert!(results.evaluated.iter().all(|e| e.locations.len() == 3));
}
