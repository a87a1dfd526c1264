//! Spillover: the controller designed on the kept modes of a cantilever,
//! run on the same beam with 30 modes (`validation`). Both cases the issue
//! asks for, found by a parameter sweep (documented in docs/results.md):
//!
//! * a non-collocated displacement sensor (midspan, node 10) and lightly
//!   damped residual modes (ζ = 0.002): every nominal loop is stable (the
//!   certified K and L), on 30 modes only the patch at element 5 stays
//!   stable; the nominally best placement (element 1) is reported unstable
//!   and is never best when ranking by validation;
//! * collocated velocity sensing (σ_v = 10⁻⁴ V·…, R = 10⁻⁶): stable on 30
//!   modes at every site. Not guaranteed with an estimator: the same loops
//!   with σ_v = 10⁻⁶ and R = 10⁻⁸ are unstable at every site (tested too).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell::study::Study;
use serde_json::{json, Value};

fn cantilever(sensors: Value, zeta: f64, sigma_v: f64, r: f64) -> Value {
    json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002, "youngs_modulus": 70e9,
            "density": 2700, "supports": "clamped-free", "elements": 20, "modes": 4,
            "damping_ratio": zeta,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}
        }},
        "actuators": {"candidates": [1, 5, 10, 15, 19], "count": 1},
        "control": {"dt": 1e-4, "q": "energy", "r": r},
        "simulation": {"horizon": 0.5, "initial_state": {"static_load": {"node": 20, "force": 0.05}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
        "sensors": sensors,
        "estimator": {"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": sigma_v},
        "validation": {"modes": 30}
    })
}

fn run(config: &Value) -> quell::study::StudyResults {
    Study::from_json(&config.to_string())
        .unwrap()
        .run(None)
        .unwrap()
}

#[test]
fn non_collocated_sensor_destabilises_the_nominally_best_placement() {
    let config = cantilever(
        json!({"dofs": [10], "kind": "displacement"}),
        0.002,
        1e-7,
        1e-9,
    );
    // Ranked nominally: every placement feasible, its validation reported.
    let mut nominal = config.clone();
    nominal["rank_by"] = json!("nominal");
    let r = run(&nominal);
    assert_eq!(r.best.as_ref().unwrap().locations, [1]);
    for e in &r.evaluated {
        let v = e.validation.expect("validated");
        assert_eq!(
            e.cost, e.nominal_cost,
            "ranked nominally: cost is the nominal J"
        );
        assert!(e.spectral_radius.unwrap() < 1.0 && e.estimator_spectral_radius.unwrap() < 1.0);
        assert_eq!(v.stable, e.locations == [5], "{:?}: {v:?}", e.locations);
        if v.stable {
            assert!(v.spectral_radius < 1.0);
            let share = v.residual_share.unwrap();
            assert!(share > 0.0 && share < 1.0, "{share}");
        } else {
            assert!(v.spectral_radius > 1.0 && v.cost.is_none());
        }
    }
    // Ranked by validation (the default): the unstable ones are infeasible
    // with the reason, and the best is the one that holds.
    let r = run(&config);
    let best = r.best.as_ref().unwrap();
    assert_eq!(best.locations, [5]);
    for e in &r.evaluated {
        if e.locations == [5] {
            let v = e.validation.unwrap();
            assert_eq!(
                e.cost, v.cost,
                "ranked by validation: cost is the validated J"
            );
            assert_eq!(best.cost, v.cost.unwrap());
            assert_ne!(e.cost, e.nominal_cost);
        } else {
            let reason = e.error.as_deref().unwrap();
            assert!(reason.starts_with("spillover:"), "{reason}");
            assert!(reason.contains("nominal J"), "{reason}");
        }
    }
}

#[test]
fn collocated_velocity_sensing_holds_on_thirty_modes_here() {
    let r = run(&cantilever(
        json!({"collocated": "velocity"}),
        0.01,
        1e-4,
        1e-6,
    ));
    for e in &r.evaluated {
        let v = e.validation.unwrap();
        assert!(
            v.stable && v.spectral_radius < 1.0,
            "{:?}: {v:?}",
            e.locations
        );
        assert_eq!(e.cost, v.cost);
    }
    // Not a guarantee: a more aggressive filter and gain lose it everywhere.
    let mut hot = cantilever(json!({"collocated": "velocity"}), 0.01, 1e-6, 1e-8);
    hot["rank_by"] = json!("nominal");
    for e in &run(&hot).evaluated {
        assert!(!e.validation.unwrap().stable, "{:?}", e.locations);
    }
}

/// Full-state feedback of the kept modes cannot be destabilised by the
/// added ones (the loop is block triangular in modal coordinates): stable,
/// and ρ is the larger of the nominal loop's and the residual modes' own.
#[test]
fn full_state_validation_is_block_triangular() {
    let mut config = cantilever(json!(null), 0.01, 1.0, 1e-8);
    let o = config.as_object_mut().unwrap();
    o.remove("sensors");
    o.remove("estimator");
    let study = Study::from_json(&config.to_string()).unwrap();
    let r = study.run(None).unwrap();
    for e in &r.evaluated {
        let v = e.validation.unwrap();
        assert!(v.stable);
        let nominal = e.spectral_radius.unwrap();
        assert!(
            v.spectral_radius >= nominal - 1e-9,
            "{} < {nominal}",
            v.spectral_radius
        );
        assert!(v.residual_share.unwrap() > 0.0);
    }
}
