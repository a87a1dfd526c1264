use thiserror::Error;

/// Errors of the linear-algebra helpers.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LinalgError {
    /// A matrix that must be square is not.
    #[error("{what} must be square, got {rows}×{cols}")]
    NotSquare {
        /// Which matrix.
        what: &'static str,
        /// Its number of rows.
        rows: usize,
        /// Its number of columns.
        cols: usize,
    },
    /// Two matrices whose sizes must agree do not.
    #[error("{what}: expected {expected_rows}×{expected_cols}, got {rows}×{cols}")]
    DimensionMismatch {
        /// Which matrix.
        what: &'static str,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// A matrix holds NaN or ±∞.
    #[error("{what} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
    },
    /// A scalar parameter is out of its domain.
    #[error("{what} must be {rule}, got {value}")]
    InvalidScalar {
        /// Which parameter.
        what: &'static str,
        /// The rule it breaks.
        rule: &'static str,
        /// The value given.
        value: f64,
    },
    /// The Padé denominator `q(A)` could not be solved: numerically singular.
    #[error("the Padé denominator of expm is singular (‖A‖₁ = {norm:e})")]
    PadeSingular {
        /// The 1-norm of the argument.
        norm: f64,
    },
    /// The eigenvalue iteration did not converge.
    #[error("the eigenvalue iteration did not converge for {what}")]
    EigenNoConvergence {
        /// Which matrix.
        what: &'static str,
    },
    /// A matrix that must be symmetric positive definite is not.
    #[error("{what} must be positive definite")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
    },
    /// The result overflowed.
    #[error("{what} overflowed (‖A‖₁ = {norm:e} is too large for exp)")]
    Overflow {
        /// Which result.
        what: &'static str,
        /// The 1-norm of the argument.
        norm: f64,
    },
    /// A sparse symmetric matrix is numerically singular: a pivot of its
    /// LLᵀ / LDLᵀ factorisation is negligible next to the matrix diagonal.
    #[error("{what} is numerically singular (smallest |pivot| / diagonal = {ratio:e}){hint}")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Smallest |dᵢ| / |aᵢᵢ| over the pivots dᵢ of the factorisation.
        ratio: f64,
        /// What the caller can do about it (may be empty).
        hint: &'static str,
    },
    /// Memory for a factorisation could not be had, or its indices overflow.
    #[error("out of memory (or index overflow) while factorising {what}")]
    OutOfMemory {
        /// Which matrix.
        what: &'static str,
    },
    /// The Lanczos iteration did not reach the residual tolerance.
    #[error(
        "shift-invert Lanczos did not converge in {restarts} restarts: worst relative residual \
         {worst_residual:e} > tol {tol:e}"
    )]
    LanczosNoConvergence {
        /// Restarts performed.
        restarts: usize,
        /// max over the wanted pairs of ‖Kφ − λMφ‖₂ / ((‖K‖₁ + |λ|‖M‖₁)‖φ‖₂).
        worst_residual: f64,
        /// The tolerance asked for.
        tol: f64,
    },
    /// A matrix that must be asymptotically stable (every eigenvalue with a
    /// negative real part) is not: a continuous Lyapunov equation with it
    /// has no (unique, positive semi-definite) solution.
    #[error(
        "{what} is not asymptotically stable: an eigenvalue has real part {max_real_part:e} \
         ≥ −{tolerance:e} (an undamped or unstable mode)"
    )]
    NotStable {
        /// Which matrix.
        what: &'static str,
        /// The largest real part of its eigenvalues.
        max_real_part: f64,
        /// The margin below zero required, scaled to ‖A‖_F.
        tolerance: f64,
    },
    /// An iteration did not converge.
    #[error("{what} did not converge in {iterations} iterations")]
    NoConvergence {
        /// Which iteration.
        what: &'static str,
        /// Iterations performed.
        iterations: usize,
    },
}

/// Result alias of this crate.
pub type Result<T, E = LinalgError> = std::result::Result<T, E>;
