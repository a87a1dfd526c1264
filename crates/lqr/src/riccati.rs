//! The discrete algebraic Riccati equation by structure-preserving doubling.
//!
//! SDA (Chu, Fan & Lin, "A structure-preserving doubling algorithm for
//! discrete-time algebraic Riccati equations", Linear Algebra Appl. 396, 2005)
//! starts from A₀ = A, G₀ = B R⁻¹ Bᵀ, H₀ = Q and iterates
//!
//! ```text
//!     Wₖ   = I + Gₖ Hₖ
//!     Aₖ₊₁ = Aₖ Wₖ⁻¹ Aₖ
//!     Gₖ₊₁ = Gₖ + Aₖ Wₖ⁻¹ Gₖ Aₖᵀ
//!     Hₖ₊₁ = Hₖ + Aₖᵀ Hₖ Wₖ⁻¹ Aₖ
//! ```
//!
//! Hₖ → P quadratically, with error O(ρ(A − BK)^{2^{k+1}}): a closed-loop pole
//! at 1 − 10⁻⁴ costs about 18 doublings. Each step is one LU factorisation and
//! a few n×n products, and the iterates stay symmetric (we re-symmetrise Gₖ and
//! Hₖ against rounding). Breakdown (a singular Wₖ, or Hₖ blowing up) means the
//! stabilising solution does not exist.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use quell_linalg::{asymmetry, norm_1, norm_fro, spectral_radius, symmetrise_in_place};

use crate::{LqrError, Result};

/// Tuning of [`dare`], validated by [`DareOptions::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DareOptions {
    /// Upper bound on doubling steps (each squares the convergence factor).
    pub max_iterations: usize,
    /// Stop when ‖Hₖ₊₁ − Hₖ‖₁ ≤ `tolerance` · ‖Hₖ₊₁‖₁.
    pub tolerance: f64,
    /// Reject a solution whose relative residual exceeds this.
    pub residual_tolerance: f64,
}

impl Default for DareOptions {
    fn default() -> Self {
        Self {
            max_iterations: 64,
            tolerance: 1e-14,
            residual_tolerance: 1e-8,
        }
    }
}

impl DareOptions {
    /// Checks every option.
    pub fn validate(&self) -> Result<()> {
        if self.max_iterations == 0 {
            return Err(LqrError::Option {
                what: "max_iterations",
                rule: "≥ 1",
                value: 0.0,
            });
        }
        for (what, value) in [
            ("tolerance", self.tolerance),
            ("residual_tolerance", self.residual_tolerance),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(LqrError::Option {
                    what,
                    rule: "finite and > 0",
                    value,
                });
            }
        }
        Ok(())
    }
}

/// The stabilising solution of the DARE with its certificates.
#[derive(Debug, Clone, PartialEq)]
pub struct DareSolution {
    /// P, symmetric positive semidefinite.
    pub p: Mat<f64>,
    /// Doubling steps taken.
    pub iterations: usize,
    /// ‖AᵀPA − P − AᵀPB(R+BᵀPB)⁻¹BᵀPA + Q‖_F / ‖P‖_F.
    pub residual: f64,
}

/// A discrete LQR design: gain, Riccati solution and closed loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Dlqr {
    /// The gain K (m × n) of u = −K x.
    pub k: Mat<f64>,
    /// The Riccati solution P (n × n).
    pub p: Mat<f64>,
    /// The closed-loop matrix A − BK.
    pub closed_loop: Mat<f64>,
    /// ρ(A − BK) < 1.
    pub spectral_radius: f64,
    /// Relative Riccati residual, see [`DareSolution::residual`].
    pub residual: f64,
    /// Doubling steps taken.
    pub iterations: usize,
}

/// Solves P = AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q for the stabilising P.
///
/// Q must be symmetric positive semidefinite and R symmetric positive
/// definite; both are checked. The result is checked too: relative residual
/// ≤ `options.residual_tolerance`, P symmetric positive semidefinite.
pub fn dare(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &DareOptions,
) -> Result<DareSolution> {
    options.validate()?;
    let (n, m) = (a.nrows(), b.ncols());
    check_shape("A", a, n, n)?;
    check_shape("B", b, n, m)?;
    check_shape("Q", q, n, n)?;
    check_shape("R", r, m, m)?;
    for (what, x) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        if !quell_linalg::is_finite(x) {
            return Err(LqrError::NonFinite { what });
        }
    }
    check_weight("Q", q, false)?;
    check_weight("R", r, true)?;

    let r_llt = r.llt(Side::Lower).map_err(|_| LqrError::NotDefinite {
        what: "R",
        kind: "definite",
        min_eigenvalue: 0.0,
    })?;
    // G₀ = B R⁻¹ Bᵀ
    let r_inv_bt = r_llt.solve(b.transpose());
    let mut g = b * &r_inv_bt;
    symmetrise_in_place(g.as_mut());
    let mut h = q.to_owned();
    let mut ak = a.to_owned();
    let eye = Mat::<f64>::identity(n, n);

    let mut change = f64::INFINITY;
    for iteration in 1..=options.max_iterations {
        let w = &eye + &g * &h;
        let lu = w.partial_piv_lu();
        let w_inv_a = lu.solve(&ak);
        let w_inv_g = lu.solve(&g);
        if !quell_linalg::is_finite(w_inv_a.as_ref()) || !quell_linalg::is_finite(w_inv_g.as_ref())
        {
            return Err(LqrError::Breakdown {
                iteration,
                reason: "I + GH is singular",
            });
        }
        let h_next = {
            let mut x = &h + ak.transpose() * (&h * &w_inv_a);
            symmetrise_in_place(x.as_mut());
            x
        };
        let g_next = {
            let mut x = &g + &ak * (&w_inv_g * ak.transpose());
            symmetrise_in_place(x.as_mut());
            x
        };
        let a_next = &ak * &w_inv_a;
        let h_norm = norm_1(h_next.as_ref());
        if !h_norm.is_finite() || !quell_linalg::is_finite(g_next.as_ref()) {
            return Err(LqrError::Breakdown {
                iteration,
                reason: "the iterates overflowed",
            });
        }
        change = norm_1((&h_next - &h).as_ref()) / h_norm.max(f64::MIN_POSITIVE);
        h = h_next;
        g = g_next;
        ak = a_next;
        if change <= options.tolerance {
            return certify(a, b, q, r, h, iteration, options);
        }
    }
    Err(LqrError::NoConvergence {
        iterations: options.max_iterations,
        change,
    })
}

/// The checks every returned P passes.
fn certify(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    p: Mat<f64>,
    iterations: usize,
    options: &DareOptions,
) -> Result<DareSolution> {
    let residual = riccati_residual(a, b, q, r, p.as_ref());
    // NaN fails too.
    if residual.is_nan() || residual > options.residual_tolerance {
        return Err(LqrError::Residual {
            residual,
            tolerance: options.residual_tolerance,
        });
    }
    let min_eig = min_eigenvalue("P", p.as_ref())?;
    let p_norm = norm_fro(p.as_ref());
    if min_eig < -1e3 * f64::EPSILON * p.nrows() as f64 * p_norm {
        return Err(LqrError::NotStabilising {
            min_eigenvalue: min_eig,
        });
    }
    Ok(DareSolution {
        p,
        iterations,
        residual,
    })
}

/// The relative residual ‖AᵀPA − P − AᵀPB(R+BᵀPB)⁻¹BᵀPA + Q‖_F / ‖P‖_F of a candidate P.
pub fn riccati_residual(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    p: MatRef<'_, f64>,
) -> f64 {
    let pa = p * a;
    let pb = p * b;
    let s = r + b.transpose() * &pb;
    let bt_pa = b.transpose() * &pa;
    let gain = s.partial_piv_lu().solve(&bt_pa);
    let res = a.transpose() * &pa - p - (a.transpose() * &pb) * &gain + q;
    norm_fro(res.as_ref()) / norm_fro(p).max(f64::MIN_POSITIVE)
}

/// Discrete LQR: solves the DARE and returns K = (R + BᵀPB)⁻¹BᵀPA for u = −Kx.
///
/// Fails with [`LqrError::Unstable`] if ρ(A − BK) ≥ 1, so a returned gain
/// always stabilises the model it was designed on.
pub fn dlqr(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &DareOptions,
) -> Result<Dlqr> {
    let sol = dare(a, b, q, r, options)?;
    let pb = &sol.p * b;
    let s = r + b.transpose() * &pb;
    let k = s.partial_piv_lu().solve(pb.transpose() * a);
    let closed_loop = a - b * &k;
    let rho = spectral_radius("A − BK", closed_loop.as_ref())?;
    if rho.is_nan() || rho >= 1.0 {
        return Err(LqrError::Unstable {
            spectral_radius: rho,
        });
    }
    Ok(Dlqr {
        k,
        p: sol.p,
        closed_loop,
        spectral_radius: rho,
        residual: sol.residual,
        iterations: sol.iterations,
    })
}

fn check_shape(what: &'static str, x: MatRef<'_, f64>, rows: usize, cols: usize) -> Result<()> {
    if x.nrows() == rows && x.ncols() == cols {
        Ok(())
    } else {
        Err(LqrError::Shape {
            what,
            expected_rows: rows,
            expected_cols: cols,
            rows: x.nrows(),
            cols: x.ncols(),
        })
    }
}

/// Checks a weight: symmetric, and positive definite (`strict`, for R) or
/// semidefinite (for Q), to rounding. [`dare`] calls it on Q and R; callers
/// validating a config early call it too.
pub fn check_weight(what: &'static str, w: MatRef<'_, f64>, strict: bool) -> Result<()> {
    let asym = asymmetry(w);
    if asym > 1e-12 {
        return Err(LqrError::NotSymmetric {
            what,
            asymmetry: asym,
        });
    }
    let min_eig = min_eigenvalue(what, w)?;
    let floor = 16.0 * f64::EPSILON * w.nrows() as f64 * norm_fro(w);
    let ok = if strict {
        min_eig > floor
    } else {
        min_eig >= -floor
    };
    if ok {
        Ok(())
    } else {
        Err(LqrError::NotDefinite {
            what,
            kind: if strict { "definite" } else { "semidefinite" },
            min_eigenvalue: min_eig,
        })
    }
}

fn min_eigenvalue(what: &'static str, w: MatRef<'_, f64>) -> Result<f64> {
    if w.nrows() == 0 {
        return Ok(0.0);
    }
    let eig = w
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| quell_linalg::LinalgError::EigenNoConvergence { what })?;
    Ok(eig.iter().copied().fold(f64::INFINITY, f64::min))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn scalar_dare_matches_closed_form() {
        // n = m = 1: p = a²p − a²b²p²/(r + b²p) + q, i.e.
        // b²p² + (r − a²r − q b²) p − q r = 0, positive root.
        for (a0, b0, q0, r0) in [
            (0.9f64, 1.0f64, 1.0f64, 1.0f64),
            (1.2, 0.5, 2.0, 0.1),
            (1.0, 1.0, 1.0, 0.01),
        ] {
            let bq = r0 - a0 * a0 * r0 - q0 * b0 * b0;
            let p_want = (-bq + (bq * bq + 4.0 * b0 * b0 * q0 * r0).sqrt()) / (2.0 * b0 * b0);
            let d = dlqr(
                mat![[a0]].as_ref(),
                mat![[b0]].as_ref(),
                mat![[q0]].as_ref(),
                mat![[r0]].as_ref(),
                &DareOptions::default(),
            )
            .unwrap();
            assert!(
                (d.p[(0, 0)] / p_want - 1.0).abs() < 1e-13,
                "{} vs {p_want}",
                d.p[(0, 0)]
            );
            let k_want = b0 * p_want * a0 / (r0 + b0 * b0 * p_want);
            assert!((d.k[(0, 0)] / k_want - 1.0).abs() < 1e-13);
            assert!(d.spectral_radius < 1.0);
        }
    }

    #[test]
    fn unstabilisable_is_an_error() {
        // An unstable mode (2.0) that B cannot reach.
        let a = mat![[2.0, 0.0], [0.0, 0.5]];
        let b = mat![[0.0], [1.0]];
        let e = dlqr(
            a.as_ref(),
            b.as_ref(),
            Mat::<f64>::identity(2, 2).as_ref(),
            mat![[1.0]].as_ref(),
            &DareOptions::default(),
        );
        assert!(e.is_err(), "{e:?}");
    }

    #[test]
    fn weights_are_checked() {
        let a = mat![[0.5]];
        let b = mat![[1.0]];
        let o = DareOptions::default();
        assert!(matches!(
            dare(
                a.as_ref(),
                b.as_ref(),
                mat![[-1.0]].as_ref(),
                mat![[1.0]].as_ref(),
                &o
            ),
            Err(LqrError::NotDefinite { what: "Q", .. })
        ));
        assert!(matches!(
            dare(
                a.as_ref(),
                b.as_ref(),
                mat![[1.0]].as_ref(),
                mat![[0.0]].as_ref(),
                &o
            ),
            Err(LqrError::NotDefinite { what: "R", .. })
        ));
        let q2 = mat![[1.0, 0.5], [0.0, 1.0]];
        assert!(matches!(
            dare(
                Mat::<f64>::identity(2, 2).as_ref(),
                mat![[1.0], [0.0]].as_ref(),
                q2.as_ref(),
                mat![[1.0]].as_ref(),
                &o
            ),
            Err(LqrError::NotSymmetric { what: "Q", .. })
        ));
        assert!(matches!(
            dare(
                a.as_ref(),
                mat![[1.0, 2.0]].as_ref(),
                mat![[1.0]].as_ref(),
                mat![[1.0]].as_ref(),
                &o
            ),
            Err(LqrError::Shape { what: "R", .. })
        ));
    }
}
