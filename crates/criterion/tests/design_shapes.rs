//! A criterion given an inconsistent `Design` returns a typed error, never panics.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use faer::Mat;
use quell_criterion::{by_name, Design, BUILT_IN};

fn evaluate_all(d: &Design<'_>) -> Vec<(&'static str, bool)> {
    // Also through the shared transient: no panic either.
    let all: Vec<_> = BUILT_IN.iter().map(|n| by_name(n).unwrap()).collect();
    let refs: Vec<&dyn quell_criterion::Criterion> = all.iter().map(|c| c.as_ref()).collect();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        quell_criterion::evaluate_all(&refs, d)
    }));
    assert!(r.is_ok(), "evaluate_all panicked on {d:?}");
    BUILT_IN
        .iter()
        .map(|name| {
            let c = by_name(name).unwrap();
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| c.evaluate(d)));
            assert!(r.is_ok(), "{name} panicked on {d:?}");
            (*name, r.unwrap().is_ok())
        })
        .collect()
}

#[test]
fn inconsistent_designs_are_errors() {
    let p_rect = Mat::<f64>::zeros(4, 6);
    let p_tall = Mat::<f64>::zeros(6, 4);
    let f = Fixture::new();
    // Consistent but for the one field each case changes.
    let base = f.design(&[1.0, 0.0, 0.0, 0.0], 100);
    // An output map with more columns than states: the displacement criteria must refuse.
    let c_wide = lead(2, 5);
    let d = Design {
        displacements: c_wide.as_ref(),
        noise: None,
        ..base
    };
    for (name, ok) in evaluate_all(&d) {
        if name.ends_with("displacement") {
            assert!(!ok, "{name} accepted a 2×5 output map for 4 states");
        }
    }
    // A non-square P: the quadratic cost must refuse (it used to index x out of range).
    for p in [&p_rect, &p_tall] {
        let d = Design {
            riccati: p.as_ref(),
            ..base
        };
        let results = evaluate_all(&d);
        assert!(
            results.iter().any(|&(n, ok)| n == "quadratic_cost" && !ok),
            "{results:?}"
        );
    }
    // x(0) of the wrong length.
    let d = Design {
        initial_state: &[1.0, 0.0],
        ..base
    };
    for (name, ok) in evaluate_all(&d) {
        // tr P and the gramian criteria do not read x(0).
        if !["expected_quadratic_cost", "hac_liu", "open_loop_h2"].contains(&name) {
            assert!(!ok, "{name} accepted a 2-entry x(0) for 4 states");
        }
    }
}

#[test]
fn consistent_design_evaluates() {
    let f = Fixture::new();
    let d = f.design(&[1.0, -1.0, 0.0, 0.0], 60);
    for (name, ok) in evaluate_all(&d) {
        // lqg_cost needs the noise of an estimator, which this design has not.
        assert!(ok || name == "lqg_cost", "{name}");
    }
    // Σₖ (|1| + |−1|)·0.5ᵏ over 60 samples ≈ 4.
    let j = by_name("sum_abs_displacement")
        .unwrap()
        .evaluate(&d)
        .unwrap();
    assert!((j - 4.0 * (1.0 - 0.5f64.powi(60))).abs() < 1e-14, "{j}");
}

/// Φ = I/2, P = I, K (1 × 4), a damped 2-mass (A_c, B_c) with one actuator
/// and its two displacements: a consistent design of 4 states.
struct Fixture {
    phi: Mat<f64>,
    p: Mat<f64>,
    k: Mat<f64>,
    g: Mat<f64>,
    h: Mat<f64>,
    c: Mat<f64>,
}

impl Fixture {
    fn new() -> Self {
        Self {
            phi: Mat::<f64>::identity(4, 4) * faer::Scale(0.5),
            p: Mat::<f64>::identity(4, 4),
            k: Mat::from_fn(1, 4, |_, j| 1.0 + j as f64),
            g: Mat::from_fn(4, 4, |i, j| match (i, j) {
                (0, 2) | (1, 3) => 1.0,
                (2, 0) | (3, 1) => -2.0,
                (2, 1) | (3, 0) => 1.0,
                (2, 2) | (3, 3) => -0.1,
                _ => 0.0,
            }),
            h: Mat::from_fn(4, 1, |i, _| f64::from(u8::from(i == 2))),
            c: lead(2, 4),
        }
    }

    fn design<'a>(&'a self, initial_state: &'a [f64], samples: usize) -> Design<'a> {
        Design {
            closed_loop: self.phi.as_ref(),
            gain: self.k.as_ref(),
            riccati: self.p.as_ref(),
            continuous_a: self.g.as_ref(),
            continuous_b: self.h.as_ref(),
            initial_state,
            samples,
            displacements: self.c.as_ref(),
            noise: None,
        }
    }
}

/// [I 0], m × states: the leading m states are the displacements.
fn lead(m: usize, states: usize) -> Mat<f64> {
    Mat::from_fn(m, states, |i, j| f64::from(u8::from(i == j)))
}
