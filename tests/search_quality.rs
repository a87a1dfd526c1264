//! The search-quality claims of docs/search.md, asserted (deterministic: every
//! run is seeded; this is not a timing test).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "common/quality.rs"]
mod quality;

use quell::search::{Executor, Ga, GaParams, Placement};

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
