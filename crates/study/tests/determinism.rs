//! The same seed gives the same results.json on 1 and on 2 rayon threads.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // integration tests fail by panicking

use quell_study::Study;

fn results_json(config: &str, threads: usize) -> String {
    let study = Study::from_json(config).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let results = pool.install(|| study.run(None)).unwrap();
    serde_json::to_string_pretty(&results).unwrap()
}

#[test]
fn ga_and_random_results_do_not_depend_on_the_thread_count() {
    let base = include_str!("../../../docs/examples/six-mass-two-actuators.json");
    let mut doc: serde_json::Value = serde_json::from_str(base).unwrap();
    for search in [
        serde_json::json!({"strategy": "ga", "seed": 7, "population": 12, "generations": 8}),
        serde_json::json!({"strategy": "random", "seed": 7, "samples": 9}),
        serde_json::json!({"strategy": "exhaustive"}),
    ] {
        doc["search"] = search.clone();
        let text = doc.to_string();
        let one = results_json(&text, 1);
        let two = results_json(&text, 2);
        assert_eq!(one, two, "{search}");
        // A different seed draws different placements (the test can fail).
        if search["strategy"] == "random" {
            doc["search"]["seed"] = 8.into();
            assert_ne!(one, results_json(&doc.to_string(), 1));
        }
    }
}
