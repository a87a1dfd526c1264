//! Behaviour of every strategy through the executor, on synthetic cost tables.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // integration tests fail by panicking

use proptest::prelude::*;
use quell_search::{
    Cost, Executor, Exhaustive, Ga, GaParams, Infeasible, Placement, RandomParams, RandomSearch,
    SearchReport, SearchSpace, Strategy,
};
use std::collections::HashSet;
use std::sync::Mutex;
use std::time::Duration;

/// A deterministic pseudo-random landscape over placements.
fn landscape(seed: u64) -> impl Fn(&Placement) -> Cost + Sync {
    move |p: &Placement| {
        let mut h = seed ^ 0x9e37_79b9_7f4a_7c15;
        for &i in p.indices() {
            h = (h ^ i as u64).wrapping_mul(0x100_0000_01b3);
            h ^= h >> 29;
        }
        Ok((h % 10_000) as f64 / 100.0)
    }
}

fn run<S: Strategy>(
    space: &SearchSpace,
    problem: &(impl Fn(&Placement) -> Cost + Sync),
    s: S,
) -> SearchReport {
    Executor::new(space, problem).run(s).unwrap()
}

fn check_valid(space: &SearchSpace, report: &SearchReport) {
    let mut seen = HashSet::new();
    for e in &report.evaluated {
        let idx = e.placement.indices();
        assert_eq!(idx.len(), space.count());
        assert!(
            idx.windows(2).all(|w| w[0] < w[1]),
            "canonical, no repeats: {idx:?}"
        );
        assert!(
            idx.iter().all(|&i| i < space.candidates()),
            "in range: {idx:?}"
        );
        assert!(
            seen.insert(e.placement.clone()),
            "each placement evaluated once"
        );
    }
    assert_eq!(report.unique_evaluations, report.evaluated.len());
    assert!(report.evaluations >= report.unique_evaluations);
}

#[test]
fn exhaustive_visits_every_placement_once_and_finds_the_minimum() {
    let space = SearchSpace::new(9, 3).unwrap();
    let f = landscape(1);
    let r = run(&space, &f, Exhaustive::new());
    check_valid(&space, &r);
    assert_eq!(r.unique_evaluations, 84);
    assert_eq!(r.evaluations, 84);
    let min = space
        .combinations()
        .map(|p| f(&p).unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(r.best.unwrap().cost, min);
    assert_eq!(r.termination.as_str(), "exhausted");
}

#[test]
fn random_draws_distinct_placements_reproducibly() {
    let space = SearchSpace::new(12, 2).unwrap();
    let f = landscape(2);
    let a = run(
        &space,
        &f,
        RandomSearch::new(RandomParams {
            seed: 5,
            samples: 30,
        })
        .unwrap(),
    );
    let b = run(
        &space,
        &f,
        RandomSearch::new(RandomParams {
            seed: 5,
            samples: 30,
        })
        .unwrap(),
    );
    let c = run(
        &space,
        &f,
        RandomSearch::new(RandomParams {
            seed: 6,
            samples: 30,
        })
        .unwrap(),
    );
    check_valid(&space, &a);
    assert_eq!(a.unique_evaluations, 30);
    assert_eq!(a, b);
    assert_ne!(a.evaluated, c.evaluated);
    // More samples than placements: all 66, each once.
    let all = run(
        &space,
        &f,
        RandomSearch::new(RandomParams {
            seed: 5,
            samples: 1000,
        })
        .unwrap(),
    );
    assert_eq!(all.unique_evaluations, 66);
}

#[test]
fn random_is_uniform_over_placements() {
    // 4 of 6 → 15 placements; draw 3 per run over 3000 seeds: each placement
    // is drawn with probability 1/5, so ~600 times (σ ≈ 22).
    let space = SearchSpace::new(6, 4).unwrap();
    let f = landscape(3);
    let mut counts = std::collections::HashMap::new();
    for seed in 0..3000 {
        let r = run(
            &space,
            &f,
            RandomSearch::new(RandomParams { seed, samples: 3 }).unwrap(),
        );
        for e in r.evaluated {
            *counts.entry(e.placement).or_insert(0usize) += 1;
        }
    }
    assert_eq!(counts.len(), 15);
    for (p, c) in counts {
        assert!((500..=700).contains(&c), "{p:?} drawn {c} times");
    }
}

#[test]
fn ga_is_deterministic_across_thread_counts() {
    let space = SearchSpace::new(16, 3).unwrap();
    let f = landscape(4);
    // The landscape alone is so cheap that the executor would evaluate every
    // batch on the calling thread whatever the pool. A cost of 1 ms (5× the
    // executor's 200 µs serial budget) sends every batch of two or more fresh
    // placements to the pool; the threads that evaluated are recorded to
    // show that it did.
    let threads = Mutex::new(HashSet::new());
    let slow = |p: &Placement| {
        std::thread::sleep(Duration::from_millis(1));
        threads.lock().unwrap().insert(std::thread::current().id());
        f(p)
    };
    let params = GaParams {
        seed: 11,
        population: 20,
        generations: 30,
        ..GaParams::default()
    };
    let on = |n| {
        threads.lock().unwrap().clear();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        let report = pool.install(|| run(&space, &slow, Ga::new(params).unwrap()));
        (report, threads.lock().unwrap().len())
    };
    let (one, serial) = on(1);
    let (two, parallel) = on(2);
    assert_eq!(serial, 1);
    assert_eq!(
        parallel, 2,
        "both of the pool's threads evaluated placements"
    );
    check_valid(&space, &one);
    assert_eq!(one, two);
    assert!(!one.history.is_empty());
    // And the same as the plain landscape's run (the sleep changes no cost).
    assert_eq!(one, run(&space, &f, Ga::new(params).unwrap()));
}

#[test]
fn ga_on_the_papers_three_locations_picks_location_3_for_every_seed() {
    // Table 1's J for locations 1, 2, 3 (indices 0, 1, 2).
    let table = [2.239_152, 4.896_266, 1.707_476];
    let f = move |p: &Placement| Ok(table[p.indices()[0]]);
    let space = SearchSpace::new(3, 1).unwrap();
    for seed in 0..100 {
        let r = run(
            &space,
            &f,
            Ga::new(GaParams {
                seed,
                ..GaParams::default()
            })
            .unwrap(),
        );
        assert_eq!(
            r.best.as_ref().unwrap().placement.indices(),
            &[2],
            "seed {seed}"
        );
        assert!(r.unique_evaluations <= 3, "seed {seed}");
        assert_eq!(r.termination.as_str(), "stall_generations", "seed {seed}");
    }
}

#[test]
fn ga_stops_at_the_fitness_limit_and_skips_infeasible() {
    let space = SearchSpace::new(10, 2).unwrap();
    // Placements containing 0 are infeasible; the rest cost the sum of indices.
    let f = |p: &Placement| -> Cost {
        if p.indices().contains(&0) {
            Err(Infeasible("not stabilisable".into()))
        } else {
            Ok(p.indices().iter().sum::<usize>() as f64)
        }
    };
    let params = GaParams {
        seed: 3,
        fitness_limit: Some(3.0),
        generations: 200,
        stall_generations: 200,
        ..GaParams::default()
    };
    let r = run(&space, &f, Ga::new(params).unwrap());
    assert_eq!(r.termination.as_str(), "fitness_limit");
    assert_eq!(r.best.unwrap().cost, 3.0);
    let r = run(&space, &f, Exhaustive::new());
    assert_eq!(r.best.unwrap().placement.indices(), &[1, 2]);
}

#[test]
fn ga_parameters_are_validated_by_name() {
    let bad = [
        GaParams {
            population: 1,
            ..GaParams::default()
        },
        GaParams {
            elite: 10,
            ..GaParams::default()
        },
        GaParams {
            crossover_fraction: 1.5,
            ..GaParams::default()
        },
        GaParams {
            mutation_factor: 1.0,
            ..GaParams::default()
        },
        GaParams {
            fitness_limit: Some(f64::NAN),
            ..GaParams::default()
        },
    ];
    let fields = [
        "population",
        "elite",
        "crossover_fraction",
        "mutation_factor",
        "fitness_limit",
    ];
    for (p, field) in bad.iter().zip(fields) {
        match Ga::new(*p) {
            Err(quell_search::SearchError::Parameter { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn no_strategy_beats_exhaustive_and_all_stay_valid(
        n in 2usize..12, k_raw in 1usize..4, seed in 0u64..1000, samples in 1usize..40,
        pop in 2usize..16, gens in 1usize..20, elite_raw in 0usize..4,
    ) {
        let k = k_raw.min(n);
        let space = SearchSpace::new(n, k).unwrap();
        let f = landscape(seed);
        let best = run(&space, &f, Exhaustive::new()).best.unwrap().cost;
        let rnd = run(&space, &f, RandomSearch::new(RandomParams { seed, samples }).unwrap());
        check_valid(&space, &rnd);
        prop_assert!(rnd.best.unwrap().cost >= best);
        let params = GaParams { seed, population: pop, generations: gens, elite: elite_raw.min(pop - 1), ..GaParams::default() };
        let ga = run(&space, &f, Ga::new(params).unwrap());
        check_valid(&space, &ga);
        prop_assert!(ga.best.as_ref().unwrap().cost >= best);
        // The history's best never increases and ends at the report's best.
        prop_assert!(ga.history.windows(2).all(|w| w[1].best <= w[0].best));
        prop_assert_eq!(ga.history.last().unwrap().best, ga.best.unwrap().cost);
    }
}

/// An observer that stops the search after its `after`-th batch.
struct StopAfter {
    after: usize,
    batches: usize,
}

impl quell_search::Observer for StopAfter {
    fn observe(&mut self, _: &quell_search::Progress<'_>) {
        self.batches += 1;
    }
    fn stop(&mut self) -> Option<quell_search::Termination> {
        (self.batches >= self.after)
            .then(|| quell_search::Termination::Custom("interrupted".into()))
    }
}

#[test]
fn an_observer_stops_the_search_between_batches() {
    // C(30, 3) = 4060 placements: 16 batches of 256 for the exhaustive search.
    let space = SearchSpace::new(30, 3).unwrap();
    let problem = landscape(3);
    let mut observer = StopAfter {
        after: 2,
        batches: 0,
    };
    let report = Executor::new(&space, &problem)
        .observer(&mut observer)
        .run(Exhaustive::new())
        .unwrap();
    assert_eq!(report.termination.as_str(), "interrupted");
    assert_eq!(report.unique_evaluations, 512);
    assert_eq!(observer.batches, 2);
    check_valid(&space, &report);
    // An observer that never asks to stop: the whole space is evaluated.
    let mut never = StopAfter {
        after: usize::MAX,
        batches: 0,
    };
    let all = Executor::new(&space, &problem)
        .observer(&mut never)
        .run(Exhaustive::new())
        .unwrap();
    assert_eq!(all.unique_evaluations, 4060);
}
