//! The 3-of-16 placement problem of docs/search.md: a 15-mass chain, three
//! actuators on any of its 16 elements (560 placements). Shared by the
//! search-quality test and the `search_quality` example.

#![allow(clippy::expect_used)] // test support: a broken fixture must stop the run loudly

use std::collections::HashMap;

use quell::search::{Cost, Placement, SearchSpace};
use quell::study::Study;

/// The study config: masses, springs and dampers vary along the chain so that
/// the optimum is not obvious by symmetry.
pub fn config() -> String {
    let n = 15;
    let masses: Vec<f64> = (0..n).map(|i| 2.0 + ((i * 7) % 5) as f64).collect();
    let stiffness: Vec<f64> = (0..=n)
        .map(|i| 400.0 + 150.0 * ((i * 5) % 7) as f64)
        .collect();
    let damping: Vec<f64> = (0..=n).map(|i| 0.1 + 0.05 * ((i * 3) % 4) as f64).collect();
    let mut x0 = vec![0.0; 2 * n];
    x0[0] = 1e-3;
    x0[7] = -0.5e-3;
    serde_json::json!({
        "plant": {"chain": {"masses": masses, "stiffness": stiffness, "damping": damping}},
        "actuators": {"candidates": (1..=n + 1).collect::<Vec<_>>(), "count": 3},
        "control": {"dt": 0.002, "q": 1.0, "r": 0.01},
        "simulation": {"horizon": 4.0, "initial_state": x0},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
    .to_string()
}

/// Every placement's cost, by exhaustive study, keyed by search placement.
pub fn cost_table() -> (SearchSpace, HashMap<Placement, Cost>) {
    (
        SearchSpace::new(16, 3).expect("3 of 16"),
        costs_of(&config()),
    )
}

/// The costs of the partial placements of 1 and 2 actuators (greedy's
/// forward steps), by exhaustive studies of the same chain with fewer
/// actuators (R's leading block, as the study weights a partial placement).
pub fn partial_table() -> HashMap<Placement, Cost> {
    let mut table = HashMap::new();
    for count in [1, 2] {
        let mut v: serde_json::Value = serde_json::from_str(&config()).expect("JSON");
        v["actuators"]["count"] = count.into();
        table.extend(costs_of(&v.to_string()));
    }
    table
}

fn costs_of(config: &str) -> HashMap<Placement, Cost> {
    let study = Study::from_json(config).expect("the quality config is valid");
    let results = study.run(None).expect("the exhaustive study runs");
    let mut table = HashMap::new();
    for e in &results.evaluated {
        // Candidates are 1 … 16 in order, so index = location − 1.
        let idx: Vec<usize> = e.locations.iter().map(|l| l - 1).collect();
        let cost = e
            .cost
            .ok_or_else(|| quell::search::Infeasible(e.error.clone().unwrap_or_default()));
        table.insert(Placement::new(idx).expect("distinct"), cost);
    }
    table
}
