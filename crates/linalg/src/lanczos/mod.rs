//! The lowest eigenpairs of large sparse K φ = λ M φ by shift-invert Lanczos.
//!
//! * [`SparseSymmetricSolver`]: one sparse factorisation of a symmetric
//!   matrix A (faer's supernodal or simplicial Cholesky after an AMD or a
//!   nested-dissection fill-reducing ordering, [`FillOrdering`]): LLᵀ when A is positive definite, else LDLᵀ
//!   (pivots only in the fill-reducing order). It refuses numerically singular
//!   matrices, and solves A X = B for many right-hand sides. The study uses it
//!   for static deflections K⁻¹f; [`eigsh_shift_invert`] for K − σM.
//! * [`eigsh_shift_invert`]: the `count` eigenpairs nearest σ. The operator
//!   S = (K − σM)⁻¹M is self-adjoint in the M-inner product ⟨x, y⟩ = xᵀMy, and
//!   its eigenvalues θ = 1/(λ − σ) are largest in modulus for the λ nearest
//!   σ. A block Krylov basis of S (block size [`BLOCK`], so eigenvalues of
//!   multiplicity up to [`BLOCK`] are seen from the first cycle, larger ones
//!   through restarts), M-orthonormal by block classical Gram–Schmidt applied
//!   twice (a third pass when the second still took more than half of a
//!   column: Kahan's "twice is enough"), with Z = MV stored so that inner
//!   products need no product by M (one product by M a block: the in-block
//!   projections are applied to M W too, unless they cancelled half of a
//!   column), gives by Rayleigh–Ritz the Ritz pairs
//!   (θ, u). Their residuals follow from the residual block V_r:
//!   S u − θ u = V_r s gives K u − λ M u = −(1/θ)(K − σM) V_r s, a handful of
//!   products by K and M per cycle. The basis is thick-restarted (Wu & Simon
//!   2000) from the Ritz vectors nearest σ until every wanted pair has an
//!   eigenvalue error bound min(‖s‖, ‖s‖²/gap) ≤ eigenvalue_tol · |θ|
//!   (‖s‖ = ‖S u − θ u‖_M, gap to the nearest other Ritz value: a relative
//!   bound on λ − σ, as ARPACK's test in the shift-invert space) and
//!   satisfies, recomputed at the end *with the real K and M*,
//!
//!   ‖Kφ − λMφ‖₂ ≤ tol · (‖K‖₁ + |λ| ‖M‖₁) · ‖φ‖₂
//!
//!   (‖·‖₁ the largest absolute column sum, an upper bound of the 2-norm of a
//!   symmetric matrix). Pairs are returned only when all pass; otherwise
//!   [`LinalgError::LanczosNoConvergence`] reports the worst residual.
//! * [`factor_shifted`] and [`eigsh_factored`]: the same in two steps, for a
//!   caller that needs the factorisation of K − σM anyway (with σ = 0, the
//!   test that K is positive definite and its static solves), so that a big
//!   model is factored once.
//!
//! Inside: `solver.rs` holds [`SparseSymmetricSolver`], `ordering.rs`
//! [`nested_dissection`], `iteration.rs` the
//! block Lanczos iteration, `restart.rs` the Rayleigh–Ritz step, residual
//! checks and thick restarts, `sparse.rs` the sparse helpers they share.

mod iteration;
mod ordering;
mod restart;
mod rng;
mod solver;
mod sparse;

pub use iteration::BLOCK;
pub use ordering::nested_dissection;
pub use solver::{FillOrdering, SparseSymmetricSolver, NESTED_DISSECTION_MIN_DIM};

use faer::sparse::SparseColMatRef;
use faer::Par;

use crate::{Eigenpairs, LinalgError, Result};
use iteration::Lanczos;
use sparse::{check_finite, norm_1, shifted_lower};

/// Options of [`eigsh_shift_invert`].
#[derive(Debug, Clone, PartialEq)]
pub struct LanczosOptions {
    /// Shift σ (same units as λ = ω², rad²/s²): the pairs nearest σ are
    /// returned. 0 gives the lowest modes of a supported structure; a
    /// free-free one (singular K) needs σ < 0.
    pub sigma: f64,
    /// Relative residual tolerance: every pair returned has
    /// ‖Kφ − λMφ‖₂ ≤ tol (‖K‖₁ + |λ|‖M‖₁) ‖φ‖₂. Default 1e-10.
    pub tol: f64,
    /// Relative eigenvalue tolerance: every pair returned also has the
    /// bound |δθ| / |θ| ≤ `eigenvalue_tol` on the error of its Ritz value θ
    /// of (K − σM)⁻¹M (first order, the relative error of λ − σ), from the
    /// Lanczos residual (see the module docs). Default 1e-10: the
    /// backward-error test `tol` alone does not bound the lowest λ of a
    /// fine mesh (‖K‖₁ ≫ λ).
    pub eigenvalue_tol: f64,
    /// Thick restarts allowed before [`LinalgError::LanczosNoConvergence`].
    /// Default 300.
    pub max_restarts: usize,
    /// Size of the Krylov basis (including the residual block); default
    /// min(n, max(2·count + 28, count + 2·BLOCK + 4)): for 20 modes of a
    /// 250 000-DOF plate, 68 converges in one cycle where 60 needed a
    /// restart and two more solves (docs/performance.md). Must be at least
    /// count + 2·[`BLOCK`] (or ≥ n, then the whole space is used).
    pub krylov_dim: Option<usize>,
    /// Fill-reducing ordering of K − σM. Default [`FillOrdering::Auto`].
    pub ordering: FillOrdering,
}

impl Default for LanczosOptions {
    fn default() -> Self {
        Self {
            sigma: 0.0,
            tol: 1e-10,
            eigenvalue_tol: 1e-10,
            max_restarts: 300,
            krylov_dim: None,
            ordering: FillOrdering::Auto,
        }
    }
}

/// The `count` eigenpairs of K φ = λ M φ nearest σ = `options.sigma` (the
/// lowest for σ = 0 and K positive definite), eigenvalues ascending, vectors
/// mass-normalised (φᵀMφ = I).
///
/// K and M are sparse symmetric in full storage (both triangles), M positive
/// definite. K − σM is factored once ([`SparseSymmetricSolver`]); see the
/// module docs for the method and the convergence test.
///
/// Errors: shapes, non-finite entries or options, `count` not in 1..n,
/// [`LinalgError::Singular`] when K − σM is singular (σ is an eigenvalue; a
/// free-free structure with σ = 0), [`LinalgError::LanczosNoConvergence`].
pub fn eigsh_shift_invert(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    count: usize,
    options: &LanczosOptions,
) -> Result<Eigenpairs> {
    let n = check_pencil(k, m, options.sigma)?;
    // The options are checked before the factorisation, which is the cost.
    let p_max = basis_size(n, count, options)?;
    let solver = factor(k, m, options)?;
    iterate(k, m, count, options, p_max, &solver)
}

/// K − σM (σ = `options.sigma`, K and M as for [`eigsh_shift_invert`])
/// factored as [`eigsh_shift_invert`] factors it (`options.ordering`, every
/// core), for [`eigsh_factored`]: a caller that needs the factorisation
/// anyway — with σ = 0, K's LLᵀ is the test that K is positive definite and
/// the solver of static deflections K⁻¹f — factors a big model once.
///
/// Errors: shapes, non-finite entries or σ, out of memory,
/// [`LinalgError::Singular`] when K − σM is singular.
pub fn factor_shifted(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    options: &LanczosOptions,
) -> Result<SparseSymmetricSolver> {
    check_pencil(k, m, options.sigma)?;
    factor(k, m, options)
}

/// [`eigsh_shift_invert`] with K − σM already factored: `factor` must be
/// [`factor_shifted`]`(k, m, options)` (same K, M and σ; only its order can
/// be checked here), whose factorisation is then not repeated.
///
/// Errors: as [`eigsh_shift_invert`], and [`LinalgError::DimensionMismatch`]
/// when `factor` is not of K's order.
pub fn eigsh_factored(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    count: usize,
    options: &LanczosOptions,
    factor: &SparseSymmetricSolver,
) -> Result<Eigenpairs> {
    let n = check_pencil(k, m, options.sigma)?;
    if factor.dim() != n {
        return Err(LinalgError::DimensionMismatch {
            what: "factorisation of K − σM",
            expected_rows: n,
            expected_cols: n,
            rows: factor.dim(),
            cols: factor.dim(),
        });
    }
    let p_max = basis_size(n, count, options)?;
    iterate(k, m, count, options, p_max, factor)
}

/// Checks the pencil (square, same order, finite) and σ; returns n.
fn check_pencil(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    sigma: f64,
) -> Result<usize> {
    let n = crate::generalized_eigen::check_pencil_shape(
        (k.nrows(), k.ncols()),
        (m.nrows(), m.ncols()),
    )?;
    check_finite(k, "stiffness")?;
    check_finite(m, "mass")?;
    if !sigma.is_finite() {
        return Err(LinalgError::InvalidScalar {
            what: "sigma",
            rule: "finite",
            value: sigma,
        });
    }
    Ok(n)
}

/// Checks `count` and the tolerances; returns the size of the Krylov basis.
fn basis_size(n: usize, count: usize, options: &LanczosOptions) -> Result<usize> {
    if count == 0 || count >= n {
        return Err(LinalgError::InvalidScalar {
            what: "the number of eigenpairs",
            rule: "at least 1 and less than the matrix size",
            value: count as f64,
        });
    }
    for (what, value) in [
        ("tol", options.tol),
        ("eigenvalue_tol", options.eigenvalue_tol),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(LinalgError::InvalidScalar {
                what,
                rule: "finite and positive",
                value,
            });
        }
    }
    match options.krylov_dim {
        None => Ok((2 * count + 28).max(count + 2 * BLOCK + 4).min(n)),
        Some(d) if d >= n => Ok(n),
        Some(d) if d >= count + 2 * BLOCK => Ok(d),
        Some(d) => Err(LinalgError::InvalidScalar {
            what: "krylov_dim",
            rule: "at least count + 2·BLOCK, or at least n",
            value: d as f64,
        }),
    }
}

/// The factorisation of K − σM (pencil already checked).
fn factor(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    options: &LanczosOptions,
) -> Result<SparseSymmetricSolver> {
    let sigma = options.sigma;
    let shifted;
    let a = if sigma == 0.0 {
        k
    } else {
        shifted = shifted_lower(k, m, sigma)?;
        shifted.as_ref()
    };
    SparseSymmetricSolver::with_hint(
        a,
        "K − σM",
        ": σ is (nearly) an eigenvalue; a free-free structure (rigid-body modes, λ = 0) \
         needs a negative shift, e.g. σ = −1e-3 × the lowest elastic ω²",
        options.ordering,
        // Every core for the supernodal factorisation: the modal reduction
        // runs once, before the placements' own parallelism.
        Par::rayon(0),
    )
}

/// The Lanczos iteration on the factored K − σM.
fn iterate(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    count: usize,
    options: &LanczosOptions,
    p_max: usize,
    solver: &SparseSymmetricSolver,
) -> Result<Eigenpairs> {
    let norms = (norm_1(k), norm_1(m));
    let mut lz = Lanczos::new(k, m, solver, options.sigma, p_max, norms);
    lz.run(
        count,
        options.tol,
        options.eigenvalue_tol,
        options.max_restarts,
    )
}
