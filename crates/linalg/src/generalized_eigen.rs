//! The symmetric-definite generalized eigenproblem K φ = λ M φ, dense.
//!
//! With M = L Lᵀ (Cholesky), the problem is the standard symmetric one
//! (L⁻¹ K L⁻ᵀ) ψ = λ ψ, φ = L⁻ᵀ ψ. faer's self-adjoint eigensolver gives ψ
//! orthonormal, so φᵀ M φ = ψᵀ ψ = I: the vectors come mass-normalised. This
//! is the method of LAPACK `dsygv` (itype 1); it is backward stable when M
//! is well conditioned, which mass matrices of structures are.
//!
//! For large sparse models see [`crate::lanczos`].

use faer::{Mat, MatRef, Side};

use crate::{LinalgError, Result};

/// Eigenpairs of K φ = λ M φ, eigenvalues ascending.
///
/// For a structure λ = ω² (rad²/s²) and the columns of `vectors` are mode
/// shapes, mass-normalised (φᵢᵀ M φⱼ = δᵢⱼ). Signs are the solver's: callers
/// that need a sign convention impose it.
#[derive(Debug, Clone, PartialEq)]
pub struct Eigenpairs {
    /// λ₁ ≤ λ₂ ≤ … (ω² for a structure).
    pub values: Vec<f64>,
    /// n × k, column i the vector of `values[i]`, φᵀ M φ = I.
    pub vectors: Mat<f64>,
}

impl Eigenpairs {
    /// Number of pairs k.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are no pairs.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// The `count` lowest eigenpairs of K φ = λ M φ for dense symmetric K and
/// symmetric positive definite M (every pair when `count` = n).
///
/// Errors: shapes, non-finite entries, `count` > n, M not positive definite,
/// or the eigensolver not converging. Symmetry is the caller's to check
/// (only the lower triangles are read).
pub fn eigh_generalized(
    k: MatRef<'_, f64>,
    m: MatRef<'_, f64>,
    count: usize,
) -> Result<Eigenpairs> {
    let n = check_pencil_shape((k.nrows(), k.ncols()), (m.nrows(), m.ncols()))?;
    if count > n {
        return Err(LinalgError::InvalidScalar {
            what: "the number of eigenpairs",
            rule: "at most the matrix size",
            value: count as f64,
        });
    }
    for (what, a) in [("stiffness", k), ("mass", m)] {
        if let Some((row, col)) = first_non_finite(a) {
            return Err(LinalgError::NonFinite { what, row, col });
        }
    }
    if n == 0 {
        return Ok(Eigenpairs {
            values: Vec::new(),
            vectors: Mat::zeros(0, 0),
        });
    }
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| LinalgError::NotPositiveDefinite { what: "mass" })?;
    let l = llt.L();
    // C = L⁻¹ K L⁻ᵀ, by two triangular solves; symmetrised against rounding.
    let mut c = k.to_owned();
    // Only the lower triangle of K is read: mirror it first.
    for j in 0..n {
        for i in 0..j {
            c[(i, j)] = c[(j, i)];
        }
    }
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, c.as_mut(), faer::Par::Seq);
    let mut ct = c.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, ct.as_mut(), faer::Par::Seq);
    for j in 0..n {
        for i in 0..j {
            let s = 0.5 * (ct[(i, j)] + ct[(j, i)]);
            ct[(i, j)] = s;
            ct[(j, i)] = s;
        }
    }
    let evd = ct
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| LinalgError::EigenNoConvergence {
            what: "L⁻¹ K L⁻ᵀ"
        })?;
    let s = evd.S();
    let values: Vec<f64> = (0..count).map(|i| s[i]).collect();
    // φ = L⁻ᵀ ψ: solve Lᵀ φ = ψ for the kept columns.
    let psi = evd.U().subcols(0, count).to_owned();
    let vectors = llt_back(&llt, psi);
    Ok(Eigenpairs { values, vectors })
}

/// Solves Lᵀ X = Ψ for the Cholesky factor of M.
fn llt_back(llt: &faer::linalg::solvers::Llt<f64>, mut psi: Mat<f64>) -> Mat<f64> {
    faer::linalg::triangular_solve::solve_upper_triangular_in_place(
        llt.L().transpose(),
        psi.as_mut(),
        faer::Par::Seq,
    );
    psi
}

/// n for an n×n stiffness and an n×n mass (dense or sparse, by their shapes).
pub(crate) fn check_pencil_shape(k: (usize, usize), m: (usize, usize)) -> Result<usize> {
    let n = k.0;
    if k.1 != n {
        return Err(LinalgError::NotSquare {
            what: "stiffness",
            rows: n,
            cols: k.1,
        });
    }
    if m != (n, n) {
        return Err(LinalgError::DimensionMismatch {
            what: "mass",
            expected_rows: n,
            expected_cols: n,
            rows: m.0,
            cols: m.1,
        });
    }
    Ok(n)
}

fn first_non_finite(a: MatRef<'_, f64>) -> Option<(usize, usize)> {
    (0..a.ncols())
        .flat_map(|j| (0..a.nrows()).map(move |i| (i, j)))
        .find(|&(i, j)| !a[(i, j)].is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    /// Two masses 2 and 1 kg, springs 3 (wall–1) and 1 (1–2): ω² are the
    /// roots of det(K − λM) = 2λ² − 6λ + 3.
    #[test]
    fn two_dof_against_the_characteristic_polynomial() {
        let m = mat![[2.0, 0.0], [0.0, 1.0]];
        let k = mat![[4.0, -1.0], [-1.0, 1.0]];
        // det(K − λM) = (4 − 2λ)(1 − λ) − 1 = 2λ² − 6λ + 3.
        let disc = (36.0f64 - 24.0).sqrt();
        let want = [(6.0 - disc) / 4.0, (6.0 + disc) / 4.0];
        let e = eigh_generalized(k.as_ref(), m.as_ref(), 2).unwrap();
        for (g, w) in e.values.iter().zip(want) {
            assert!((g - w).abs() < 1e-14, "{g} vs {w}");
        }
        let phi = &e.vectors;
        let mm = phi.transpose() * &m * phi;
        let kk = phi.transpose() * &k * phi;
        for i in 0..2 {
            for j in 0..2 {
                let id = f64::from(u8::from(i == j));
                assert!((mm[(i, j)] - id).abs() < 1e-14);
                assert!((kk[(i, j)] - id * e.values[i]).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn truncation_and_errors() {
        let m = Mat::<f64>::identity(3, 3);
        let k = mat![[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 2.0]];
        let e = eigh_generalized(k.as_ref(), m.as_ref(), 1).unwrap();
        assert_eq!(e.len(), 1);
        assert!((e.values[0] - (2.0 - 2f64.sqrt())).abs() < 1e-14);
        assert!(eigh_generalized(k.as_ref(), m.as_ref(), 4).is_err());
        let bad = mat![[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(
            eigh_generalized(k.as_ref(), bad.as_ref(), 1),
            Err(LinalgError::NotPositiveDefinite { what: "mass" })
        );
        let mut nan = k.clone();
        nan[(1, 0)] = f64::NAN;
        assert!(matches!(
            eigh_generalized(nan.as_ref(), m.as_ref(), 1),
            Err(LinalgError::NonFinite { row: 1, col: 0, .. })
        ));
    }
}
