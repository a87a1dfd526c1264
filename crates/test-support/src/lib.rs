//! What quell's tests and benches share: the property-test harness, and
//! generated study configs ([`force_patterns_config`]).
//!
//! * [`config`]: `cases` cases (or `PROPTEST_CASES` from the environment), no
//!   failure persistence files.
//! * [`runner`]: a runner with a fixed seed, so CI runs the same cases every time.
//! * [`run`]: runs a property whose value is its error in units of its
//!   tolerance (≤ 1 passes), with shrinking, and prints the worst ratio.
//! * [`BEAM_SUPPORTS`] and [`FREE_BEAM_SUPPORTS`]: every support pair a
//!   beam accepts, held and free, for the tests that try them all.
#![allow(clippy::panic)]

use std::cell::Cell;

use proptest::prelude::ProptestConfig;
use proptest::prop_assert;
use proptest::strategy::Strategy;
use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};

/// `default` cases, or `PROPTEST_CASES` when set; no persistence files.
pub fn config(default: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A runner of [`config`]`(default)` with a fixed ChaCha seed.
pub fn runner(default: u32) -> TestRunner {
    TestRunner::new_with_rng(
        config(default),
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    )
}

/// Runs `property` on `cases` values of `strategy`; it returns the error in
/// units of its tolerance (≤ 1 passes). Panics with the shrunk failure; prints
/// the worst ratio seen.
pub fn run<S: Strategy>(name: &str, cases: u32, strategy: S, property: impl Fn(S::Value) -> f64)
where
    S::Value: std::fmt::Debug,
{
    let worst = Cell::new(0.0f64);
    let result = runner(cases).run(&strategy, |v| {
        let ratio = property(v);
        worst.set(worst.get().max(ratio));
        prop_assert!(ratio <= 1.0, "error / tolerance = {ratio:e}");
        Ok(())
    });
    eprintln!("{name}: worst error / tolerance = {:.3e}", worst.get());
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

/// Every `supports` value of a beam held against rigid motion (the free
/// ones, with rigid-body modes, are [`FREE_BEAM_SUPPORTS`]).
pub const BEAM_SUPPORTS: [&str; 6] = [
    "clamped-free",
    "free-clamped",
    "pinned-pinned",
    "clamped-clamped",
    "clamped-pinned",
    "pinned-clamped",
];

/// The `supports` values that leave a beam rigid-body modes (two, one, one).
pub const FREE_BEAM_SUPPORTS: [&str; 3] = ["free-free", "pinned-free", "free-pinned"];

/// A study with many placements and cheap ones: a 2-DOF plant (two masses,
/// coupled springs, light damping) with `patterns` candidate force patterns
/// fℓ = aℓ (cos θℓ, sin θℓ), θℓ = π (ℓ − ½)/patterns, and 2 actuators;
/// `quadratic_cost` (no simulation) and exhaustive search: C(patterns, 2)
/// placements (1 124 250 for 1 500 patterns). Any two distinct patterns
/// span the plane, so every placement is controllable; J varies smoothly
/// with the angles, with many near-ties, as real force-pattern studies do.
pub fn force_patterns_config(patterns: usize) -> String {
    let influence: Vec<Vec<f64>> = (0..2)
        .map(|row| {
            (0..patterns)
                .map(|l| {
                    let theta = std::f64::consts::PI * (l as f64 + 0.5) / patterns as f64;
                    let amplitude = 1.0 + 0.5 * (3.0 * theta).sin();
                    amplitude * if row == 0 { theta.cos() } else { theta.sin() }
                })
                .collect()
        })
        .collect();
    serde_json::json!({
        "plant": {"second_order": {
            "mass": [[2.0, 0.0], [0.0, 1.0]],
            "damping": [[0.4, -0.1], [-0.1, 0.2]],
            "stiffness": [[1500.0, -500.0], [-500.0, 500.0]],
            "influence": influence
        }},
        "actuators": {"candidates": (1..=patterns).collect::<Vec<_>>(), "count": 2},
        "control": {"dt": 0.001, "q": 1.0, "r": 0.01},
        "simulation": {"horizon": 1.0, "initial_state": [0.001, 0.0, 0.0, 0.0]},
        "criterion": "quadratic_cost",
        "search": {"strategy": "exhaustive"}
    })
    .to_string()
}

/// The cantilever of branch and bound's targets: a clamped-free aluminium
/// beam of `elements` patch sites (0.5 m, 6 modes, modal damping 1 %, the
/// examples' piezo patches), `count` patches on any of them, ZOH at
/// 0.2 ms, Q = "energy", R = 1e-6, x(0) the first mode at 1 mm, ranked by
/// `criterion`, exhaustive search (a test or bench sets `search`).
pub fn cantilever_config(elements: usize, count: usize, criterion: &str) -> serde_json::Value {
    serde_json::json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002,
            "youngs_modulus": 70e9, "density": 2700, "supports": "clamped-free",
            "elements": elements, "modes": 6, "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}
        }},
        "actuators": {"candidates": "all", "count": count},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-6},
        "simulation": {"horizon": 0.01, "initial_state": {"mode": 1, "peak_displacement": 1e-3}},
        "criterion": criterion,
        "search": {"strategy": "exhaustive"}
    })
}

/// The stored nonzeros of a dense matrix, full storage: the sparse M, K of
/// the FE tests.
pub fn sparse(a: faer::MatRef<'_, f64>) -> faer::sparse::SparseColMat<usize, f64> {
    let mut t = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != 0.0 {
                t.push(faer::sparse::Triplet::new(i, j, a[(i, j)]));
            }
        }
    }
    faer::sparse::SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &t)
        .unwrap_or_else(|e| panic!("a {}×{} matrix: {e:?}", a.nrows(), a.ncols()))
}
