//! quell's `expm` against `scipy.linalg.expm` (`tests/fixtures/expm.json`).
//!
//! Tolerance. Both implementations are Padé-13 scaling and squaring (Al-Mohy
//! & Higham 2009), so their results differ by the sum of their forward
//! errors. The Padé step has backward error ≤ u; each of the s squarings adds
//! O(n·u) and amplifies what came before, and s grows like log₂ of the norm,
//! so the error is a small multiple of n·u·max(1, ‖A‖)·2^{extra} where
//! `extra` counts squarings beyond what the norm requires. For a diagonal
//! similarity D A D⁻¹ what matters is the norm of the balanced matrix, β =
//! ‖balance(A)‖₁ (LAPACK gebal, computed by the generator): D e^A D⁻¹ inherits
//! the accuracy of e^A. The relative condition number κ (SciPy's
//! `expm_cond`, up to 10¹³ here) would give vacuous bounds, and both codes do
//! far better than κ·u. Hence, for every case,
//!
//! ```text
//!     tol = 64 · n · u · max(1, β).
//! ```
//!
//! This bound leaves no room for overscaling: quell computes ‖A⁸‖₁ and
//! ‖A¹⁰‖₁ exactly (an early version bounded them by ‖A⁴‖², took 3 needless
//! squarings on the diagonally scaled n = 10 case and was 650× less accurate).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{load, rel_err_1, to_mat, within, Generator, Rows, Worst};
use quell::linalg::expm;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
struct Case {
    name: String,
    kind: String,
    n: usize,
    norm_1: f64,
    cond: f64,
    balanced_norm_1: f64,
    input: Rows,
    expm: Rows,
    exact: Option<Rows>,
}

#[derive(Debug, Deserialize)]
struct Fixture {
    generator: Generator,
    cases: Vec<Case>,
}

const U: f64 = f64::EPSILON / 2.0;

fn tolerance(case: &Case) -> f64 {
    let n = case.n as f64;
    64.0 * n * U * case.balanced_norm_1.max(1.0)
}

fn fixture() -> Fixture {
    let f: Fixture = load("expm.json");
    assert!(f.cases.len() >= 20, "only {} cases", f.cases.len());
    for case in &f.cases {
        assert!(
            matches!(case.kind.as_str(), "random" | "badly_scaled"),
            "{}: unknown kind {:?}",
            case.name,
            case.kind
        );
        assert_eq!(case.input.len(), case.n, "{}", case.name);
    }
    f
}

/// Checks every case; returns the failures.
fn check(f: &Fixture) -> Vec<String> {
    let mut worst_random = Worst::default();
    let mut worst_scaled = Worst::default();
    let mut failures = Vec::new();
    for case in &f.cases {
        let a = to_mat(&case.input);
        let ours = expm(a.as_ref()).unwrap_or_else(|e| panic!("{}: expm failed: {e}", case.name));
        let scipy = to_mat(&case.expm);
        let tol = tolerance(case);
        let err = rel_err_1(ours.as_ref(), scipy.as_ref());
        eprintln!(
            "{:<52} ‖A‖₁ {:>9.3e}  β {:>9.3e}  κ {:>9.3e}  err {:>9.3e}  tol {:>9.3e}",
            case.name, case.norm_1, case.balanced_norm_1, case.cond, err, tol
        );
        let worst = if case.kind == "random" {
            &mut worst_random
        } else {
            &mut worst_scaled
        };
        worst.record(err, || case.name.clone());
        if !within(err, tol) {
            failures.push(format!("{}: vs SciPy {err:.3e} > {tol:.3e}", case.name));
        }
        if let Some(exact) = &case.exact {
            let exact = to_mat(exact);
            let err_exact = rel_err_1(ours.as_ref(), exact.as_ref());
            let err_scipy = rel_err_1(scipy.as_ref(), exact.as_ref());
            eprintln!(
                "{:<52} vs closed form: quell {err_exact:.3e}, SciPy {err_scipy:.3e}",
                ""
            );
            // The reference itself must meet the bound it is used to enforce.
            assert!(
                err_scipy <= tolerance(case),
                "{}: SciPy {err_scipy:e}",
                case.name
            );
            if !within(err_exact, tol) {
                failures.push(format!(
                    "{}: vs closed form {err_exact:.3e} > {tol:.3e}",
                    case.name
                ));
            }
        }
    }
    eprintln!(
        "largest error vs SciPy {}: random {:.3e} ({}), badly scaled {:.3e} ({})",
        f.generator.scipy, worst_random.value, worst_random.at, worst_scaled.value, worst_scaled.at
    );
    failures
}

#[test]
fn every_case_matches_scipy() {
    let f = fixture();
    let failures = check(&f);
    assert!(
        failures.is_empty(),
        "expm mismatches:\n{}",
        failures.join("\n")
    );
}
