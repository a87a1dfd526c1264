//! quell's `expm` against `scipy.linalg.expm` (`tests/fixtures/expm.json`).
//!
//! Tolerance. Both implementations are Padé-13 scaling and squaring (Al-Mohy
//! & Higham 2009); quell bounds ‖A⁸‖, ‖A¹⁰‖ where SciPy estimates them, so the
//! two may pick different degrees or squarings and their results then differ
//! by the sum of their forward errors. For the well-conditioned random cases
//! that is a small multiple of n·u·max(1, ‖A‖₁): the relative condition number
//! of e^A is ≥ ‖A‖ with equality for normal A, and the s ≈ log₂‖A‖ squarings
//! each add O(n·u). So those cases get
//!
//! ```text
//!     tol = 64 · n · u · max(1, ‖A‖₁).
//! ```
//!
//! The badly scaled cases have condition numbers (SciPy's `expm_cond`) up to
//! 10¹³, which would make a κ·u bound vacuous, yet both algorithms are far
//! more accurate on them than κ·u because the rounding errors they commit are
//! structured (triangular, or diagonal similarities that the Padé evaluation
//! and the squaring commute with). For them the tolerance is the same formula
//! with ‖A‖₁ replaced by min(‖A‖₁, κ) and a cap of 1e-9, and, where the
//! fixture carries a closed form ("exact"), quell must also be within that
//! tolerance of it, which SciPy itself meets.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{load, rel_err_1, to_mat, Generator, Rows, Worst};
use quell::linalg::expm;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
struct Case {
    name: String,
    kind: String,
    n: usize,
    norm_1: f64,
    cond: f64,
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
    match case.kind.as_str() {
        "random" => 64.0 * n * U * case.norm_1.max(1.0),
        "badly_scaled" => (64.0 * n * U * case.norm_1.min(case.cond).max(1.0)).min(1e-9),
        other => panic!("{}: unknown kind {other:?}", case.name),
    }
}

#[test]
fn every_case_matches_scipy() {
    let f: Fixture = load("expm.json");
    assert!(f.cases.len() >= 20, "only {} cases", f.cases.len());
    let mut worst_random = Worst::default();
    let mut worst_scaled = Worst::default();
    let mut failures = Vec::new();
    for case in &f.cases {
        let a = to_mat(&case.input);
        assert_eq!(a.nrows(), case.n, "{}", case.name);
        let ours = expm(a.as_ref()).unwrap_or_else(|e| panic!("{}: expm failed: {e}", case.name));
        let err = rel_err_1(ours.as_ref(), to_mat(&case.expm).as_ref());
        let tol = tolerance(case);
        eprintln!(
            "{:<52} ‖A‖₁ {:>9.3e}  κ {:>9.3e}  err {:>9.3e}  tol {:>9.3e}",
            case.name, case.norm_1, case.cond, err, tol
        );
        let worst = if case.kind == "random" {
            &mut worst_random
        } else {
            &mut worst_scaled
        };
        worst.record(err / tol, || case.name.clone());
        if !(err <= tol) {
            failures.push(format!("{}: vs SciPy {err:.3e} > {tol:.3e}", case.name));
        }
        if let Some(exact) = &case.exact {
            let err_exact = rel_err_1(ours.as_ref(), to_mat(exact).as_ref());
            let err_scipy = rel_err_1(to_mat(&case.expm).as_ref(), to_mat(exact).as_ref());
            eprintln!("{:<52} vs closed form: quell {err_exact:.3e}, SciPy {err_scipy:.3e}", "");
            if !(err_exact <= tol) {
                failures.push(format!("{}: vs closed form {err_exact:.3e} > {tol:.3e}", case.name));
            }
        }
    }
    eprintln!(
        "worst err/tol: random {:.3} ({}), badly scaled {:.3} ({}); SciPy {}",
        worst_random.value, worst_random.at, worst_scaled.value, worst_scaled.at, f.generator.scipy
    );
    assert!(failures.is_empty(), "expm mismatches:\n{}", failures.join("\n"));
}
