//! A failed placement does not end a study.
//!
//! The symmetric two-mass chain without damping, masses [1, 1] and three equal
//! springs k, has an in-phase mode (q₁ = q₂, ω² = k) and an anti-phase mode
//! (q₁ = −q₂, ω² = 3k). An actuator on the middle element (location 2) pushes
//! the masses with −f and +f: its force pattern (−1, 1) is orthogonal to the
//! in-phase mode shape (1, 1), so that mode is uncontrollable. Undamped, the
//! mode sits on the unit circle after the zero-order hold (|λ| = 1), so (A, B)
//! is not stabilisable and no stabilising Riccati solution exists: the
//! placement must be reported with `cost: None` and a reason, never with a
//! gain. Locations 1 and 3 (a wall element) reach both modes.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell::study::{Study, StudyError};
use serde_json::json;

/// The undamped symmetric chain with the given candidate locations.
fn chain_config(k: f64, candidates: &[usize], count: usize) -> String {
    json!({
        "plant": {"chain": {"masses": [1.0, 1.0], "stiffness": [k, k, k], "damping": [0.0, 0.0, 0.0]}},
        "actuators": {"candidates": candidates, "count": count},
        "control": {"dt": 0.001, "q": 1.0, "r": 0.01},
        "simulation": {"horizon": 2.0, "initial_state": [0.001, 0.0, 0.0, 0.0]},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
    .to_string()
}

#[test]
fn middle_actuator_is_infeasible_and_walls_are_feasible() {
    // More stiffnesses and sample times: `middle_actuator_is_infeasible_for_every_stiffness`.
    for k in [1.0, 100.0] {
        let study = Study::from_json(&chain_config(k, &[1, 2, 3], 1)).unwrap();
        let results = study.run(None).unwrap();
        assert_eq!(results.evaluated.len(), 3, "k = {k}");
        results.require_feasible().unwrap();
        for e in &results.evaluated {
            match e.locations.as_slice() {
                [2] => {
                    assert_eq!(
                        e.cost, None,
                        "k = {k}: location 2 must be infeasible: {e:?}"
                    );
                    assert_eq!(e.gain, None, "k = {k}: no gain for location 2: {e:?}");
                    assert_eq!(e.spectral_radius, None, "k = {k}");
                    assert_eq!(e.riccati_residual, None, "k = {k}");
                    let reason = e.error.as_deref().unwrap_or("");
                    assert!(!reason.is_empty(), "k = {k}: location 2 needs a reason");
                    assert!(reason.starts_with("LQR: "), "k = {k}: {reason}");
                    eprintln!("k = {k}: location 2: {reason}");
                }
                [1] | [3] => {
                    let cost = e.cost.unwrap_or_else(|| {
                        panic!(
                            "k = {k}: location {:?} must be feasible: {e:?}",
                            e.locations
                        )
                    });
                    assert!(cost.is_finite() && cost > 0.0, "k = {k}: {cost}");
                    assert_eq!(e.error, None, "k = {k}");
                    assert!(e.gain.is_some(), "k = {k}");
                    let rho = e.spectral_radius.unwrap();
                    assert!(rho < 1.0, "k = {k}: ρ = {rho}");
                }
                other => panic!("unexpected placement {other:?}"),
            }
        }
        let best = results.best.as_ref().unwrap();
        assert!(
            best.locations == [1] || best.locations == [3],
            "k = {k}: best {:?}",
            best.locations
        );
        let feasible_min = results
            .evaluated
            .iter()
            .filter_map(|e| e.cost)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(best.cost, feasible_min, "k = {k}");
        // By the mirror symmetry of the chain, locations 1 and 3 cost the same
        // for a symmetric initial condition; ours (q₁(0) only) is not
        // symmetric, so only both being finite is asserted above.
        let table = results.table(10).to_text();
        assert!(table.contains("failed: LQR"), "{table}");
    }
}

#[test]
fn design_of_the_middle_actuator_is_an_error() {
    let study = Study::from_json(&chain_config(100.0, &[1, 2, 3], 1)).unwrap();
    let err = study.design(&[2]).unwrap_err();
    assert!(matches!(err, quell::design::DesignError::Lqr(_)), "{err:?}");
    assert!(study.design(&[1]).is_ok());
    assert!(study.design(&[3]).is_ok());
}

#[test]
fn every_placement_infeasible_fails_require_feasible() {
    // Only the middle element is a candidate: the one placement fails.
    let study = Study::from_json(&chain_config(100.0, &[2], 1)).unwrap();
    let results = study.run(None).unwrap();
    assert_eq!(results.evaluated.len(), 1);
    assert!(results.best.is_none());
    match results.require_feasible() {
        Err(StudyError::NoFeasible { count, first }) => {
            assert_eq!(count, 1);
            assert!(first.starts_with("LQR: "), "{first}");
        }
        other => panic!("expected NoFeasible, got {other:?}"),
    }
}

#[test]
fn every_placement_infeasible_with_two_dof_free_chain() {
    // Three masses, no wall springs, no damping: a free–free chain has a rigid
    // body mode (λ = 1 twice after ZOH, a Jordan block) that internal element
    // forces (locations 2 and 3) cannot move: the total momentum is conserved.
    let text = json!({
        "plant": {"chain": {"masses": [1.0, 2.0, 1.0], "stiffness": [0.0, 50.0, 50.0, 0.0], "damping": [0.0, 0.0, 0.0, 0.0]}},
        "actuators": {"candidates": [2, 3], "count": 1},
        "control": {"dt": 0.001, "q": 1.0, "r": 1.0},
        "simulation": {"horizon": 1.0, "initial_state": [0.001, 0.0, 0.0, 0.0, 0.0, 0.0]},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
    .to_string();
    let results = Study::from_json(&text).unwrap().run(None).unwrap();
    assert_eq!(results.evaluated.len(), 2);
    for e in &results.evaluated {
        assert_eq!(e.cost, None, "{e:?}");
        assert!(e.error.as_deref().is_some_and(|s| !s.is_empty()), "{e:?}");
    }
    assert!(matches!(
        results.require_feasible(),
        Err(StudyError::NoFeasible { count: 2, .. })
    ));
}

/// The same over stiffnesses and sample times: location 2 must never get a
/// gain. Without a stability margin this failed for some (k, dt), which
/// ones depending on rounding: (200, 1e-2) and (400, 1e-3) at commit
/// c43c4d0, (1000, 1e-3) during the doubling rewrite. The SDA
/// "converges" to ‖P‖ ≈ 1e11 … 7e12 once rounding has pushed the undamped
/// mode of Aₖ = A^(2ᵏ) inside the unit circle, and ρ(A − BK) comes out as
/// 1 − 3e-16, which passed `ρ < 1`; `DareOptions::stability_margin`
/// (ρ < 1 − 1e-10) rejects it.
#[test]
fn middle_actuator_is_infeasible_for_every_stiffness() {
    let mut accepted = Vec::new();
    for k in [1.0, 10.0, 50.0, 100.0, 200.0, 400.0, 1000.0, 2000.0] {
        for dt in [1e-3, 1e-2] {
            let text = chain_config(k, &[2], 1).replace("\"dt\":0.001", &format!("\"dt\":{dt}"));
            let study = Study::from_json(&text).unwrap();
            assert_eq!(study.config().control.dt, dt);
            if let Ok(d) = study.design(&[2]) {
                accepted.push((k, dt, d.lqr.spectral_radius));
            }
        }
    }
    assert!(
        accepted.is_empty(),
        "gains certified for (k, dt, ρ) = {accepted:?}"
    );
}
