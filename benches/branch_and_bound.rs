//! Branch and bound's targets (issue 21) on the cantilever of
//! `quell_test_support::cantilever_config`: 3 of 40 (9 880 placements)
//! against exhaustive search of the same space, and 4 of 80 (1 581 580
//! placements), for `quadratic_cost` with a mode-1 x(0) and
//! `expected_quadratic_cost`. Each run is a whole `Study::run`: the modal
//! tables are built lazily inside it, so they are timed.

#![allow(missing_docs, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use quell::study::Study;

fn study(elements: usize, count: usize, criterion: &str, strategy: &str) -> Study {
    let mut c = quell_test_support::cantilever_config(elements, count, criterion);
    c["search"] = serde_json::json!({ "strategy": strategy });
    Study::from_json(&c.to_string()).expect("valid config")
}

fn three_of_forty(c: &mut Criterion) {
    let mut g = c.benchmark_group("branch_and_bound_3of40");
    g.sample_size(10);
    for criterion in ["quadratic_cost", "expected_quadratic_cost"] {
        for strategy in ["branch_and_bound", "exhaustive"] {
            let s = study(40, 3, criterion, strategy);
            g.bench_function(format!("{criterion}/{strategy}"), |b| {
                b.iter(|| s.run(None).map(|r| r.best.map(|b| b.cost)))
            });
        }
    }
    g.finish();
}

fn four_of_eighty(c: &mut Criterion) {
    let mut g = c.benchmark_group("branch_and_bound_4of80");
    g.sample_size(10);
    for criterion in ["quadratic_cost", "expected_quadratic_cost"] {
        let s = study(80, 4, criterion, "branch_and_bound");
        g.bench_function(criterion, |b| {
            b.iter(|| s.run(None).map(|r| r.best.map(|b| b.cost)))
        });
    }
    g.finish();
}

criterion_group!(benches, three_of_forty, four_of_eighty);
criterion_main!(benches);
