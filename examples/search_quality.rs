//! Success rate against budget for the GA and random search on the 3-of-16
//! problem of docs/search.md. Prints the Markdown table that docs/search.md
//! records: `cargo run --release --example search_quality`.

#[path = "../tests/common/quality.rs"]
mod quality;

use quell::search::{Executor, Ga, GaParams, Greedy, Placement, RandomParams, RandomSearch};

fn main() {
    let (space, table) = quality::cost_table();
    let optimum = table
        .iter()
        .filter_map(|(p, c)| c.as_ref().ok().map(|c| (p.clone(), *c)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, _)| p);
    let Some(optimum) = optimum else {
        eprintln!("no feasible placement");
        return;
    };
    let partial = quality::partial_table();
    let lookup = |p: &Placement| {
        table
            .get(p)
            .or_else(|| partial.get(p))
            .cloned()
            .unwrap_or_else(|| Err(quell::search::Infeasible("not in the table".into())))
    };
    let seeds = 0..100u64;
    println!(
        "optimum (0-based element indices): {:?}\n",
        optimum.indices()
    );
    println!("| strategy | budget | success (100 seeds) | mean unique evaluations | max |");
    println!("|---|---|---|---|---|");
    let runs = [
        (10, 10, 0),
        (10, 30, 0),
        (20, 10, 0),
        (20, 20, 0),
        (20, 30, 0),
        (30, 30, 0),
        (40, 50, 0),
        (20, 10, 2),
        (20, 20, 2),
        (20, 30, 2),
    ];
    for (pop, gens, retries) in runs {
        let (mut hits, mut total, mut max) = (0, 0, 0);
        for seed in seeds.clone() {
            let params = GaParams {
                seed,
                population: pop,
                generations: gens,
                duplicate_retries: retries,
                ..GaParams::default()
            };
            let Ok(ga) = Ga::new(params) else { return };
            let Ok(r) = Executor::new(&space, &lookup).run(ga) else {
                return;
            };
            hits += usize::from(r.best.is_some_and(|b| b.placement == optimum));
            total += r.unique_evaluations;
            max = max.max(r.unique_evaluations);
        }
        println!(
            "| GA | population {pop}, {gens} generations, duplicate_retries {retries} | {hits} % | {:.1} | {max} |",
            total as f64 / 100.0
        );
    }
    if let Ok(r) = Executor::new(&space, &lookup).run(Greedy::new()) {
        let hit = r.best.is_some_and(|b| b.placement == optimum);
        println!(
            "| greedy | deterministic (forward, then 1-swap to a local optimum) | {} % | {} (+ {} partial) | {} |",
            if hit { 100 } else { 0 },
            r.unique_evaluations,
            r.partial_evaluations,
            r.unique_evaluations + r.partial_evaluations
        );
    }
    for samples in [28, 56, 112, 168, 224, 280] {
        let mut hits = 0;
        for seed in seeds.clone() {
            let Ok(s) = RandomSearch::new(RandomParams { seed, samples }) else {
                return;
            };
            let Ok(r) = Executor::new(&space, &lookup).run(s) else {
                return;
            };
            hits += usize::from(r.best.is_some_and(|b| b.placement == optimum));
        }
        println!("| random | {samples} samples | {hits} % | {samples} | {samples} |");
    }
}
