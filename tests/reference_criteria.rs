//! The criteria against SciPy (tests/fixtures/criteria.json, made by
//! scripts/reference/criteria.py): the paper chain's 3 placements, seeded
//! random chains and a modal cantilever with a piezo patch. Every criterion
//! of the fixture to 1e-9 relative, by `evaluate` and by `evaluate_all`
//! (one shared simulation); the gramian W against SciPy's
//! solve_continuous_lyapunov; the paper's (A_c, B_c) (the fixture's g, h)
//! against quell's plant.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::collections::BTreeMap;

use common::{load, rel_err_fro, rel_err_scalar, to_mat, Rows};
use quell::criterion::{by_name, controllability_gramian, evaluate_all, Criterion, Design};
use quell::plant::Chain;
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    cases: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    g: Rows,
    h: Rows,
    k: Rows,
    phi: Rows,
    p: Rows,
    c: Rows,
    x0: Vec<f64>,
    samples: usize,
    gramian: Rows,
    j: BTreeMap<String, f64>,
}

/// Relative tolerance on every criterion (the issue's).
const TOL: f64 = 1e-9;

#[test]
fn every_criterion_matches_scipy() {
    let f: Fixture = load("criteria.json");
    assert!(f.cases.len() >= 10, "{} cases", f.cases.len());
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for case in &f.cases {
        let (g, h, k, phi, p, c) = (
            to_mat(&case.g),
            to_mat(&case.h),
            to_mat(&case.k),
            to_mat(&case.phi),
            to_mat(&case.p),
            to_mat(&case.c),
        );
        let d = Design {
            closed_loop: phi.as_ref(),
            gain: k.as_ref(),
            riccati: p.as_ref(),
            continuous_a: g.as_ref(),
            continuous_b: h.as_ref(),
            initial_state: &case.x0,
            samples: case.samples,
            displacements: c.as_ref(),
            noise: None,
        };
        let w = controllability_gramian(g.as_ref(), h.as_ref()).unwrap();
        let err = rel_err_fro(w.as_ref(), to_mat(&case.gramian).as_ref());
        if err > TOL {
            failures.push(format!("{}: gramian error {err:.2e}", case.name));
        }
        let criteria: Vec<Box<dyn Criterion>> =
            case.j.keys().map(|n| by_name(n).unwrap()).collect();
        let refs: Vec<&dyn Criterion> = criteria.iter().map(|c| c.as_ref()).collect();
        let shared = evaluate_all(&refs, &d);
        for (c, all) in refs.iter().zip(shared) {
            let want = case.j[c.name()];
            for (path, got) in [
                ("evaluate", c.evaluate(&d).unwrap()),
                ("evaluate_all", all.unwrap()),
            ] {
                let err = rel_err_scalar(got, want);
                worst = worst.max(err);
                if err > 1e-11 {
                    eprintln!("{}: {} ({path}) error {err:.2e}", case.name, c.name());
                }
                if err > TOL {
                    failures.push(format!(
                        "{}: {} ({path}) = {got:e}, SciPy {want:e}, error {err:.2e}",
                        case.name,
                        c.name()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!("worst relative error over all criteria: {worst:.2e}");
}

/// The fixture's paper cases are quell's plant: A_c and B_c (g, h) of Chain::paper().
#[test]
fn paper_cases_are_quells_plant() {
    let f: Fixture = load("criteria.json");
    let sys = Chain::paper().build().unwrap();
    for loc in 1..=3 {
        let case = f
            .cases
            .iter()
            .find(|c| c.name == format!("paper, location {loc}"))
            .unwrap();
        let ss = sys.state_space(&[loc]).unwrap();
        assert!(rel_err_fro(ss.a.as_ref(), to_mat(&case.g).as_ref()) < 1e-15);
        assert!(rel_err_fro(ss.b.as_ref(), to_mat(&case.h).as_ref()) < 1e-15);
        assert_eq!(case.x0, [0.001, 0.0, 0.0, 0.0]);
        assert_eq!(case.samples, 10_000);
    }
    // Hac–Liu and H₂ both prefer location 3, as Table 1's J does.
    let best = |name: &str| {
        (1..=3)
            .max_by(|&a, &b| {
                let j = |l: usize| f.cases[l - 1].j[name];
                j(a).total_cmp(&j(b))
            })
            .unwrap()
    };
    assert_eq!(best("hac_liu"), 3);
    assert_eq!(best("open_loop_h2"), 3);
}
