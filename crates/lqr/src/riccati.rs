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

use std::sync::Arc;

use faer::{Mat, MatRef, Side};
use quell_linalg::dense::{
    cholesky_in_place, from_col_major, gemm, norm_fro_slice, solve_in_place, symmetrise_slice,
    to_col_major, Op,
};

use crate::doubling::doubling;
use quell_linalg::{
    asymmetry, norm_fro, radius_of, spectral_radius, stein_transposed_slice, DiscreteStateSpace,
};

use crate::{LqrError, Result};

/// Tuning of [`dare`], validated by [`DareOptions::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DareOptions {
    /// Upper bound on doubling steps (each squares the convergence factor).
    pub max_iterations: usize,
    /// Stop when ‖Hₖ₊₁ − Hₖ‖₁ ≤ `tolerance` · ‖Hₖ₊₁‖₁, or when the quadratic
    /// rate of the last two changes predicts the next one ≤ `tolerance`/10.
    pub tolerance: f64,
    /// Reject a solution whose relative residual exceeds this.
    pub residual_tolerance: f64,
    /// Require ρ(A − BK) < 1 − `stability_margin`. A mode that no actuator
    /// reaches and that has no damping stays on the unit circle, where
    /// rounding puts ρ a few ε either side of 1; such a loop never settles.
    pub stability_margin: f64,
}

impl Default for DareOptions {
    fn default() -> Self {
        Self {
            max_iterations: 64,
            tolerance: 1e-14,
            residual_tolerance: 1e-8,
            stability_margin: 1e-10,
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
            ("stability_margin", self.stability_margin),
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
    /// The gain K = (R + BᵀPB)⁻¹BᵀPA, a by-product of the residual check.
    pub k: Mat<f64>,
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

/// Validated LQR weights: Q (n×n) symmetric positive semidefinite, R (m×m)
/// symmetric positive definite, checked once. A placement study designs one
/// gain per placement with the same weights; validating them once keeps the
/// eigenvalue checks out of the per-placement path.
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    /// Shared: the weights of a placement's fewer actuators ([`Weights::leading`]) keep Q.
    q: Arc<Mat<f64>>,
    r: Mat<f64>,
}

impl Weights {
    /// Checks Q and R (finite, symmetric, definiteness).
    pub fn new(q: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Result<Self> {
        for (what, x) in [("Q", q), ("R", r)] {
            check_shape(what, x, x.nrows(), x.nrows())?;
            if !quell_linalg::is_finite(x) {
                return Err(LqrError::NonFinite { what });
            }
        }
        check_weight("Q", q, false)?;
        check_weight("R", r, true)?;
        Ok(Self {
            q: Arc::new(q.to_owned()),
            r: r.to_owned(),
        })
    }

    /// The weights of the first `m` inputs: the same Q and R's leading m×m
    /// block, 1 ≤ m ≤ R's size (a principal block of a positive definite R
    /// is positive definite; it is checked all the same). Q is shared, not
    /// copied or checked again.
    pub fn leading(&self, m: usize) -> Result<Self> {
        let size = self.r.nrows();
        if m == 0 || m > size {
            return Err(LqrError::Shape {
                what: "R",
                expected_rows: m,
                expected_cols: m,
                rows: size,
                cols: size,
            });
        }
        let r = self.r.as_ref().submatrix(0, 0, m, m);
        check_weight("R", r, true)?;
        Ok(Self {
            q: Arc::clone(&self.q),
            r: r.to_owned(),
        })
    }

    /// Q.
    pub fn q(&self) -> MatRef<'_, f64> {
        (*self.q).as_ref()
    }

    /// R.
    pub fn r(&self) -> MatRef<'_, f64> {
        self.r.as_ref()
    }
}

/// Solves P = AᵀPA − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q for the stabilising P.
///
/// Q must be symmetric positive semidefinite and R symmetric positive
/// definite; both are checked (see [`Weights`] to check them once for many
/// solves). The result is checked too: relative residual ≤
/// `options.residual_tolerance`, P symmetric positive semidefinite.
pub fn dare(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &DareOptions,
) -> Result<DareSolution> {
    dare_with(a, b, &Weights::new(q, r)?, options)
}

/// [`dare`] with weights validated beforehand.
pub fn dare_with(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    weights: &Weights,
    options: &DareOptions,
) -> Result<DareSolution> {
    options.validate()?;
    for (what, x) in [("A", a), ("B", b)] {
        if !quell_linalg::is_finite(x) {
            return Err(LqrError::NonFinite { what });
        }
    }
    let sys = Columns::new(a, b, weights.q(), weights.r())?;
    let (n, m) = (sys.n, sys.m);
    // G₀ = B R⁻¹ Bᵀ
    let mut r_inv_bt = transpose(&sys.b, n, m);
    if !solve_in_place(&mut sys.r.clone(), m, &mut [&mut r_inv_bt]) {
        return Err(LqrError::NotDefinite {
            what: "R",
            kind: "definite",
            min_eigenvalue: 0.0,
        });
    }
    let mut g0 = vec![0.0; n * n];
    gemm(&mut g0, false, &sys.b, Op::N, &r_inv_bt, Op::N, (n, m, n));
    symmetrise_slice(&mut g0, n);
    doubling(&sys.a, &g0, &sys.q, n, options)
        .and_then(|(p, iterations)| certify(&sys, p, iterations, options))
        .map_err(|e| diagnosed(a, b, e))
}

/// A failed solve's error, replaced by its cause when the Hautus test finds
/// a non-decaying mode that no input reaches ([`crate::pbh`]).
fn diagnosed(a: MatRef<'_, f64>, b: MatRef<'_, f64>, e: LqrError) -> LqrError {
    match e {
        LqrError::Breakdown { .. }
        | LqrError::NoConvergence { .. }
        | LqrError::Residual { .. }
        | LqrError::NotStabilising { .. }
        | LqrError::Unstable { .. } => match crate::pbh::unreachable(a, b) {
            Some(u) => LqrError::NotStabilisable(Box::new(u)),
            None => e,
        },
        other => other,
    }
}

/// A, B, Q, R as column-major buffers.
struct Columns {
    n: usize,
    m: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
    r: Vec<f64>,
}

impl Columns {
    /// Checks the shapes (A n×n, B n×m, Q n×n, R m×m) and copies.
    fn new(
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        q: MatRef<'_, f64>,
        r: MatRef<'_, f64>,
    ) -> Result<Self> {
        let (n, m) = (a.nrows(), b.ncols());
        check_shape("A", a, n, n)?;
        check_shape("B", b, n, m)?;
        check_shape("Q", q, n, n)?;
        check_shape("R", r, m, m)?;
        Ok(Self {
            n,
            m,
            a: to_col_major(a),
            b: to_col_major(b),
            q: to_col_major(q),
            r: to_col_major(r),
        })
    }
}

fn transpose(x: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    let mut t = vec![0.0; rows * cols];
    for j in 0..cols {
        for i in 0..rows {
            t[j + i * cols] = x[i + j * rows];
        }
    }
    t
}

/// The checks every returned P passes; computes K on the way.
fn certify(
    sys: &Columns,
    p: Vec<f64>,
    iterations: usize,
    options: &DareOptions,
) -> Result<DareSolution> {
    let (p, residual, k) = refine(sys, p);
    // NaN fails too.
    if residual.is_nan() || residual > options.residual_tolerance {
        return Err(LqrError::Residual {
            residual,
            tolerance: options.residual_tolerance,
        });
    }
    let (n, m) = (sys.n, sys.m);
    // P ⪰ −τI to rounding, τ = 10³·n·ε·‖P‖_F: P + τI must admit a Cholesky
    // factor. Cheaper than eigenvalues; those are computed only to report a failure.
    let tau = 1e3 * f64::EPSILON * n as f64 * norm_fro_slice(&p);
    let mut shifted = p.clone();
    for i in 0..n {
        shifted[i + i * n] += tau;
    }
    let p = from_col_major(&p, n, n);
    if !cholesky_in_place(&mut shifted, n) {
        let min_eig = min_eigenvalue("P", p.as_ref())?;
        if min_eig < -tau {
            return Err(LqrError::NotStabilising {
                min_eigenvalue: min_eig,
            });
        }
    }
    Ok(DareSolution {
        p,
        k: from_col_major(&k, m, n),
        iterations,
        residual,
    })
}

/// (‖AᵀPA − P − AᵀPB K + Q‖_F / ‖P‖_F, K) with K = (R + BᵀPB)⁻¹BᵀPA.
fn residual_and_gain(sys: &Columns, p: &[f64]) -> (f64, Vec<f64>) {
    let (rel, k, _) = residual_gain_matrix(sys, p);
    (rel, k)
}

/// As [`residual_and_gain`], with the residual matrix itself.
fn residual_gain_matrix(sys: &Columns, p: &[f64]) -> (f64, Vec<f64>, Vec<f64>) {
    let (n, m) = (sys.n, sys.m);
    let mut pa = vec![0.0; n * n];
    gemm(&mut pa, false, p, Op::N, &sys.a, Op::N, (n, n, n));
    let mut pb = vec![0.0; n * m];
    gemm(&mut pb, false, p, Op::N, &sys.b, Op::N, (n, n, m));
    let mut s = sys.r.clone();
    gemm(&mut s, true, &sys.b, Op::T, &pb, Op::N, (m, n, m));
    let mut k = vec![0.0; m * n];
    gemm(&mut k, false, &sys.b, Op::T, &pa, Op::N, (m, n, n));
    if !solve_in_place(&mut s, m, &mut [&mut k]) {
        return (f64::NAN, k, Vec::new());
    }
    // Res = Q − P + AᵀPA − (AᵀPB) K
    let mut res: Vec<f64> = sys.q.iter().zip(p).map(|(q, p)| q - p).collect();
    gemm(&mut res, true, &sys.a, Op::T, &pa, Op::N, (n, n, n));
    let mut at_pb = vec![0.0; n * m];
    gemm(&mut at_pb, false, &sys.a, Op::T, &pb, Op::N, (n, n, m));
    let neg: Vec<f64> = at_pb.iter().map(|v| -v).collect();
    gemm(&mut res, true, &neg, Op::N, &k, Op::N, (n, m, n));
    (
        norm_fro_slice(&res) / norm_fro_slice(p).max(f64::MIN_POSITIVE),
        k,
        res,
    )
}

/// Residuals above this get Newton refinement.
const REFINE_ABOVE: f64 = 1e-12;

/// Newton–Hewer steps on a converged SDA solution (a no-op when it is
/// already accurate to 1e-12). When ‖P‖ is large (10⁵–10⁸, lightly damped
/// or badly scaled plants) SDA's last doublings lose digits; one Newton step
/// in defect-correction form, ΔP = Φᵀ ΔP Φ + Res(P) with Φ = A − BK(P),
/// restores them. The Stein equation is solved by Smith's doubling,
/// ΔP = Σₖ Φᵀᵏ Res Φᵏ. Returns the most accurate (P, residual, K) seen.
fn refine(sys: &Columns, p: Vec<f64>) -> (Vec<f64>, f64, Vec<f64>) {
    let n = sys.n;
    let (mut rel, mut k, mut res) = residual_gain_matrix(sys, &p);
    let mut p = p;
    for _ in 0..3 {
        // NaN stops too.
        if rel.is_nan() || rel <= REFINE_ABOVE || res.is_empty() {
            break;
        }
        let phi = closed_loop(&sys.a, &sys.b, &k, n, sys.m);
        let Some(delta) = stein_transposed_slice(phi, res, n) else {
            break;
        };
        let candidate: Vec<f64> = p.iter().zip(&delta).map(|(a, b)| a + b).collect();
        let mut candidate = candidate;
        symmetrise_slice(&mut candidate, n);
        let (rel2, k2, res2) = residual_gain_matrix(sys, &candidate);
        if rel2.is_nan() || rel2 >= rel {
            break;
        }
        (p, rel, k, res) = (candidate, rel2, k2, res2);
    }
    (p, rel, k)
}

/// Φ = A − BK for column-major A (n×n), B (n×m) and K (m×n).
fn closed_loop(a: &[f64], b: &[f64], k: &[f64], n: usize, m: usize) -> Vec<f64> {
    let mut phi = a.to_vec();
    let neg_b: Vec<f64> = b.iter().map(|v| -v).collect();
    gemm(&mut phi, true, &neg_b, Op::N, k, Op::N, (n, m, n));
    phi
}

/// The relative residual ‖AᵀPA − P − AᵀPB(R+BᵀPB)⁻¹BᵀPA + Q‖_F / ‖P‖_F of
/// a candidate P (e.g. one from another solver). Shapes are checked; a
/// singular R + BᵀPB gives NaN.
pub fn riccati_residual(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    p: MatRef<'_, f64>,
) -> Result<f64> {
    let sys = Columns::new(a, b, q, r)?;
    check_shape("P", p, sys.n, sys.n)?;
    Ok(residual_and_gain(&sys, &to_col_major(p)).0)
}

/// Discrete LQR: solves the DARE and returns K = (R + BᵀPB)⁻¹BᵀPA for u = −Kx.
///
/// MATLAB's `dlqr(A, B, Q, R)` on views; [`dlqr_discrete`] takes the
/// [`DiscreteStateSpace`] of a zero-order hold and weights checked once.
///
/// Fails with [`LqrError::Unstable`] if ρ(A − BK) ≥ 1 − `stability_margin`,
/// so a returned gain always stabilises the model it was designed on.
pub fn dlqr(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &DareOptions,
) -> Result<Dlqr> {
    dlqr_with(a, b, &Weights::new(q, r)?, options)
}

/// [`dlqr`] with weights validated beforehand; [`dlqr`] and
/// [`dlqr_discrete`] delegate here.
pub fn dlqr_with(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    weights: &Weights,
    options: &DareOptions,
) -> Result<Dlqr> {
    certified(a, b, weights, options, None)
}

/// [`dlqr`] with the closed loop's eigenvalues λᵢ(A − BK) as (re, im)
/// pairs (in no particular order; python-control's `E`): the stability
/// certificate computes them anyway, so they cost nothing more than ρ.
pub fn dlqr_eigenvalues(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    q: MatRef<'_, f64>,
    r: MatRef<'_, f64>,
    options: &DareOptions,
) -> Result<(Dlqr, Vec<(f64, f64)>)> {
    let mut eigenvalues = Vec::new();
    let lqr = certified(a, b, &Weights::new(q, r)?, options, Some(&mut eigenvalues))?;
    Ok((lqr, eigenvalues))
}

/// The certified design: the DARE, K, A − BK and ρ(A − BK) < 1 −
/// `stability_margin`; with `eigenvalues`, ρ comes from all of them, kept
/// there (else from [`spectral_radius`], which keeps none and allocates nothing).
fn certified(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    weights: &Weights,
    options: &DareOptions,
    eigenvalues: Option<&mut Vec<(f64, f64)>>,
) -> Result<Dlqr> {
    let sol = dare_with(a, b, weights, options)?;
    // On column-major buffers: faer's operators allocate and dispatch more
    // than the 4×4 arithmetic costs.
    let (n, m) = (a.nrows(), b.ncols());
    let phi = closed_loop(
        &to_col_major(a),
        &to_col_major(b),
        &to_col_major(sol.k.as_ref()),
        n,
        m,
    );
    let closed_loop = from_col_major(&phi, n, n);
    let rho = match eigenvalues {
        Some(out) => {
            *out = quell_linalg::eigenvalues("A − BK", closed_loop.as_ref())?;
            radius_of(out)
        }
        None => spectral_radius("A − BK", closed_loop.as_ref())?,
    };
    if rho.is_nan() || rho >= 1.0 - options.stability_margin {
        return Err(diagnosed(
            a,
            b,
            LqrError::Unstable {
                spectral_radius: rho,
                margin: options.stability_margin,
            },
        ));
    }
    Ok(Dlqr {
        k: sol.k,
        p: sol.p,
        closed_loop,
        spectral_radius: rho,
        residual: sol.residual,
        iterations: sol.iterations,
    })
}

/// [`dlqr_with`] on a discrete model, e.g. the zero-order hold
/// [`quell_linalg::StateSpace::zoh`] returns: the gain of
/// x(k+1) = A x(k) + B u(k) sampled at `sys.dt`.
///
/// ```
/// use quell_linalg::{Mat, StateSpace};
/// use quell_lqr::{dlqr_discrete, DareOptions, Weights};
/// // A sampled integrator ẋ = u, y = x with Q = R = 1.
/// let sys = StateSpace::new(Mat::zeros(1, 1), Mat::identity(1, 1), Mat::identity(1, 1))
///     .unwrap()
///     .zoh(0.1)
///     .unwrap();
/// let weights = Weights::new(Mat::identity(1, 1).as_ref(), Mat::identity(1, 1).as_ref()).unwrap();
/// let lqr = dlqr_discrete(&sys, &weights, &DareOptions::default()).unwrap();
/// assert!(lqr.spectral_radius < 1.0);
/// ```
pub fn dlqr_discrete(
    sys: &DiscreteStateSpace,
    weights: &Weights,
    options: &DareOptions,
) -> Result<Dlqr> {
    dlqr_with(sys.a.as_ref(), sys.b.as_ref(), weights, options)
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
    // A diagonal matrix's eigenvalues are its diagonal entries, exactly: the
    // common weights (s·I, a modal blockdiag(Ω², I), a scalar R) skip the
    // solver, which costs more than the rest of a small design's setup.
    if let Some(min) = diagonal_minimum(w) {
        return Ok(min);
    }
    let eig = w
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|_| quell_linalg::LinalgError::EigenNoConvergence { what })?;
    Ok(eig.iter().copied().fold(f64::INFINITY, f64::min))
}

/// The smallest diagonal entry of a square `w` whose off-diagonal entries
/// are all zero and whose diagonal is finite; `None` otherwise.
fn diagonal_minimum(w: MatRef<'_, f64>) -> Option<f64> {
    let n = w.nrows();
    let mut min = f64::INFINITY;
    for j in 0..w.ncols() {
        for i in 0..n {
            let v = w[(i, j)];
            if i == j {
                if !v.is_finite() {
                    return None;
                }
                min = min.min(v);
            } else if v != 0.0 {
                return None;
            }
        }
    }
    Some(min)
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

    /// λ(A − BK) handed back by the certificate: the gain of [`dlqr`], all n
    /// eigenvalues, those of faer's independent solver, ρ as certified; for
    /// n = 1 the closed-form a − bk. n = 24 takes the small QR, n = 40 faer.
    #[test]
    fn eigenvalues_come_with_the_certified_gain() {
        let o = DareOptions::default();
        let d = dlqr_eigenvalues(
            mat![[1.2]].as_ref(),
            mat![[0.5]].as_ref(),
            mat![[2.0]].as_ref(),
            mat![[0.1]].as_ref(),
            &o,
        )
        .unwrap();
        let want = 1.2 - 0.5 * d.0.k[(0, 0)];
        assert_eq!(d.1, vec![(want, 0.0)]);
        for n in [24usize, 40] {
            // Lightly damped rotations coupled along a chain, one input at the end.
            let mut a = Mat::<f64>::zeros(n, n);
            for blk in 0..n / 2 {
                let (s, c) = (0.05 * (1 + blk) as f64).sin_cos();
                let i = 2 * blk;
                a[(i, i)] = 0.999 * c;
                a[(i + 1, i + 1)] = 0.999 * c;
                a[(i, i + 1)] = -0.999 * s;
                a[(i + 1, i)] = 0.999 * s;
                if i + 2 < n {
                    a[(i, i + 2)] = 0.01;
                }
            }
            let mut b = Mat::<f64>::zeros(n, 1);
            b[(n - 1, 0)] = 1.0;
            let (q, r) = (Mat::<f64>::identity(n, n), mat![[0.01]]);
            let plain = dlqr(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &o).unwrap();
            let (lqr, eig) =
                dlqr_eigenvalues(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref(), &o).unwrap();
            assert_eq!(lqr.k, plain.k);
            assert_eq!(lqr.p, plain.p);
            assert!((lqr.spectral_radius - plain.spectral_radius).abs() <= 1e-15);
            assert_eq!(lqr.spectral_radius, radius_of(&eig));
            let faer_eig = lqr.closed_loop.as_ref().eigenvalues().unwrap();
            let mut want: Vec<(f64, f64)> = faer_eig.iter().map(|z| (z.re, z.im)).collect();
            assert_eq!(eig.len(), n);
            // Each eigenvalue matched to (and removed from) faer's nearest.
            for g in &eig {
                let dist = |w: &(f64, f64)| (g.0 - w.0).hypot(g.1 - w.1);
                let nearest = (0..want.len())
                    .min_by(|&i, &j| dist(&want[i]).total_cmp(&dist(&want[j])))
                    .unwrap();
                assert!(dist(&want[nearest]) < 1e-10, "n = {n}: {g:?}");
                want.swap_remove(nearest);
            }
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

    /// The diagonal shortcut gives the solver's smallest eigenvalue, and so
    /// the same decisions; anything not exactly diagonal takes the solver.
    #[test]
    fn diagonal_weights_skip_the_solver_with_the_same_answer() {
        let solver = |w: MatRef<'_, f64>| {
            w.self_adjoint_eigenvalues(Side::Lower)
                .unwrap()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        };
        for d in [
            vec![2.0],
            vec![1.0, 1.0, 1.0, 1.0],
            vec![3.0, 1e-300, 0.5, 7.0],
            vec![4.0, -1e-20, 2.0],
            vec![4.0, -1.0, 2.0],
        ] {
            let n = d.len();
            let w = Mat::<f64>::from_fn(n, n, |i, j| if i == j { d[i] } else { 0.0 });
            assert_eq!(diagonal_minimum(w.as_ref()), Some(solver(w.as_ref())));
            assert_eq!(min_eigenvalue("Q", w.as_ref()).unwrap(), solver(w.as_ref()));
        }
        let q = Mat::<f64>::from_fn(
            3,
            3,
            |i, j| if i == j { [4.0, -1e-20, 2.0][i] } else { 0.0 },
        );
        check_weight("Q", q.as_ref(), false).unwrap();
        assert!(check_weight("R", q.as_ref(), true).is_err());
        let q = mat![[1.0, 0.0], [0.0, -1.0]];
        assert!(matches!(
            check_weight("Q", q.as_ref(), false),
            Err(LqrError::NotDefinite { min_eigenvalue, .. }) if min_eigenvalue == -1.0
        ));
        // One off-diagonal entry, however small, or a non-finite diagonal: the solver.
        let mut w = Mat::<f64>::identity(3, 3);
        w[(2, 0)] = 1e-300;
        assert_eq!(diagonal_minimum(w.as_ref()), None);
        w[(2, 0)] = 0.0;
        w[(1, 1)] = f64::NAN;
        assert_eq!(diagonal_minimum(w.as_ref()), None);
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
