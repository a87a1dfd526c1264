//! Output-feedback (LQG) designs against an independent numpy/SciPy/mpmath
//! reference (`tests/fixtures/lqg.json`, made by `scripts/reference/lqg.py`
//! on the beam model of `scripts/reference/beams.py` and a chain written
//! there): sensors, process noise, the Kalman filter L and P_e, and the
//! LQG loop's J, `lqg_cost` and `quadratic_cost`.
//!
//! The reference P_e is SciPy's `solve_discrete_are` on the dual, refined
//! by Newton steps whose residual is computed in mpmath at 40 digits (SciPy
//! alone was 1.1e-7 off on the two-patch cantilever; `newton_residuals`
//! records the residuals before and after). Tolerances:
//!
//! * L and P_e, 1e-9 (relative, Frobenius), both from quell's whole
//!   pipeline (plant sensors and noise, ZOH, dual DARE) and from quell-lqr's
//!   `kalman` on the fixture's own (A, C, W, V);
//! * J of the loop (10⁴ samples of a recursion with ρ < 1), `lqg_cost` and
//!   `quadratic_cost` (discrete Lyapunov solves), 1e-9.
//!
//! Also here, needing no fixture: the separation principle (the loop's
//! eigenvalues are those of A − BK and A − LC, to 1e-10) and undetectable
//! sensors making a placement infeasible with the reason.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::collections::BTreeMap;

use common::{load, rel_err_fro, rel_err_scalar, to_mat, Rows};
use quell::linalg::eigen::eigenvalues_small;
use quell::linalg::Mat;
use quell::lqr::{kalman, DareOptions};
use quell::study::Study;
use serde::Deserialize;

const TOL_FILTER: f64 = 1e-9;
const TOL_J: f64 = 1e-9;

#[derive(Deserialize)]
struct Fixture {
    generator: BTreeMap<String, String>,
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    config: serde_json::Value,
    placements: Vec<Placement>,
}

#[derive(Deserialize)]
struct Placement {
    locations: Vec<usize>,
    a: Rows,
    c: Rows,
    w: Rows,
    v: Rows,
    p_e: Rows,
    l: Rows,
    k: Rows,
    j: BTreeMap<String, f64>,
}

#[test]
fn filter_and_loop_match_the_reference() {
    let f: Fixture = load("lqg.json");
    assert!(f.generator["reference"].contains("Newton"));
    let mut worst: (f64, String) = (0.0, String::new());
    for case in &f.cases {
        let study = Study::from_json(&case.config.to_string()).unwrap();
        for p in &case.placements {
            let at = format!("{} {:?}", case.name, p.locations);
            let d = study.design(&p.locations).unwrap();
            let lqg = d.lqg.as_ref().expect("an LQG design");
            let check = |what: &str, err: f64, tol: f64, worst: &mut (f64, String)| {
                assert!(
                    err <= tol,
                    "{at}: {what} off by {err:e} (tolerance {tol:e})"
                );
                if err > worst.0 {
                    *worst = (err, format!("{at} {what}"));
                }
            };
            let a = to_mat(&p.a);
            check(
                "A",
                rel_err_fro(d.discrete.a.as_ref(), a.as_ref()),
                1e-12,
                &mut worst,
            );
            check(
                "K",
                rel_err_fro(d.lqr.k.as_ref(), to_mat(&p.k).as_ref()),
                TOL_FILTER,
                &mut worst,
            );
            check(
                "C_s",
                rel_err_fro(lqg.sensors.as_ref(), to_mat(&p.c).as_ref()),
                1e-12,
                &mut worst,
            );
            check(
                "L",
                rel_err_fro(lqg.kalman.l.as_ref(), to_mat(&p.l).as_ref()),
                TOL_FILTER,
                &mut worst,
            );
            check(
                "P_e",
                rel_err_fro(lqg.kalman.p.as_ref(), to_mat(&p.p_e).as_ref()),
                TOL_FILTER,
                &mut worst,
            );
            check(
                "rho(A - LC)",
                rel_err_scalar(lqg.kalman.spectral_radius, p.j["estimator_spectral_radius"]),
                1e-9,
                &mut worst,
            );
            check(
                "J",
                rel_err_scalar(d.cost, p.j["sum_abs_displacement"]),
                TOL_J,
                &mut worst,
            );
            for (name, value) in &d.criteria {
                let got = value.expect("criterion evaluated");
                check(name, rel_err_scalar(got, p.j[name]), TOL_J, &mut worst);
            }
            // quell-lqr alone on the fixture's matrices.
            let k = kalman(
                a.as_ref(),
                to_mat(&p.c).as_ref(),
                to_mat(&p.w).as_ref(),
                to_mat(&p.v).as_ref(),
                &DareOptions::default(),
            )
            .unwrap();
            check(
                "L (lqr)",
                rel_err_fro(k.l.as_ref(), to_mat(&p.l).as_ref()),
                TOL_FILTER,
                &mut worst,
            );
            check(
                "P_e (lqr)",
                rel_err_fro(k.p.as_ref(), to_mat(&p.p_e).as_ref()),
                TOL_FILTER,
                &mut worst,
            );
        }
    }
    println!("worst: {:e} at {}", worst.0, worst.1);
}

/// eig(Φ) of the loop on [x; x̂] = eig(A − BK) ∪ eig(A − LC), matched
/// greedily, to 1e-10.
#[test]
fn separation_principle() {
    let f: Fixture = load("lqg.json");
    for case in &f.cases {
        let study = Study::from_json(&case.config.to_string()).unwrap();
        for p in &case.placements {
            let d = study.design(&p.locations).unwrap();
            let lqg = d.lqg.as_ref().unwrap();
            // Balanced Francis QR (quell-linalg's, as LAPACK's dgeev): the
            // loop's blocks differ in scale by orders of magnitude (BK, LC).
            let eig = |m: &Mat<f64>| eigenvalues_small(m.as_ref()).unwrap();
            let mut want = eig(&d.lqr.closed_loop);
            want.extend(eig(&lqg.kalman.estimator));
            let mut got = eig(&lqg.closed_loop);
            assert_eq!(got.len(), want.len());
            let mut worst = 0.0f64;
            for w in &want {
                let (i, dist) = got
                    .iter()
                    .enumerate()
                    .map(|(i, g)| (i, (g.0 - w.0).hypot(g.1 - w.1)))
                    .min_by(|x, y| x.1.total_cmp(&y.1))
                    .unwrap();
                worst = worst.max(dist);
                got.swap_remove(i);
            }
            println!("{} {:?}: {worst:e}", case.name, p.locations);
            assert!(worst <= 1e-10, "{} {:?}: {worst:e}", case.name, p.locations);
        }
    }
}

/// A pinned-pinned beam whose second (antisymmetric) mode has no damping,
/// measured at midspan only, a node of that mode: no filter converges on
/// it (not detectable), so every placement is infeasible with that reason
/// (the patches at elements 2 and 3 do reach it: the LQR gain exists).
#[test]
fn undetectable_sensors_make_a_placement_infeasible() {
    let config = serde_json::json!({
        "plant": {"beam": {
            "length": 0.6, "width": 0.025, "thickness": 0.003, "youngs_modulus": 70e9,
            "density": 2700, "supports": "pinned-pinned", "elements": 10, "modes": 4,
            "damping_ratio": [0.01, 0.0, 0.01, 0.01],
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}
        }},
        "actuators": {"candidates": [2, 3], "count": 1},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-7},
        "simulation": {"horizon": 0.5, "initial_state": {"mode": 1, "peak_displacement": 0.001}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
        "sensors": {"dofs": [5], "kind": "displacement"},
        "estimator": {"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": 1e-6}
    });
    let study = Study::from_json(&config.to_string()).unwrap();
    let results = study.run(None).unwrap();
    assert_eq!(results.evaluated.len(), 2);
    for e in &results.evaluated {
        let reason = e.error.as_deref().expect("infeasible");
        assert!(reason.contains("not detectable"), "{reason}");
        assert!(e.cost.is_none() && e.filter_gain.is_none());
    }
    // Sensors at a quarter span see every mode: feasible.
    let mut seen = config.clone();
    seen["sensors"]["dofs"] = serde_json::json!([3, 5]);
    let results = Study::from_json(&seen.to_string())
        .unwrap()
        .run(None)
        .unwrap();
    for e in &results.evaluated {
        assert!(e.error.is_none(), "{:?}", e.error);
        let l = e.filter_gain.as_ref().unwrap();
        assert_eq!((l.len(), l[0].len()), (8, 2));
        assert!(e.estimator_spectral_radius.unwrap() < 1.0);
    }
}
