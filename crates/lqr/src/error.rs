use thiserror::Error;

/// Errors of the Riccati solver and the LQR synthesis.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LqrError {
    /// A matrix has the wrong shape.
    #[error("{what}: expected {expected_rows}×{expected_cols}, got {rows}×{cols}")]
    Shape {
        /// Which matrix.
        what: &'static str,
        /// Rows needed.
        expected_rows: usize,
        /// Columns needed.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// A matrix has NaN or ±∞ entries.
    #[error("{what} has a non-finite entry")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
    },
    /// A weight is not symmetric.
    #[error("{what} must be symmetric (relative asymmetry {asymmetry:.3e})")]
    NotSymmetric {
        /// Which weight.
        what: &'static str,
        /// ‖W − Wᵀ‖_F / ‖W‖_F.
        asymmetry: f64,
    },
    /// A weight is not positive (semi)definite.
    #[error("{what} must be positive {kind} (smallest eigenvalue {min_eigenvalue:e})")]
    NotDefinite {
        /// Which weight.
        what: &'static str,
        /// "definite" or "semidefinite".
        kind: &'static str,
        /// The smallest eigenvalue found.
        min_eigenvalue: f64,
    },
    /// The doubling iteration broke down: (A, B) is not stabilisable or the
    /// problem has closed-loop eigenvalues on the unit circle.
    #[error(
        "the Riccati iteration broke down at step {iteration}: {reason} (is (A, B) stabilisable?)"
    )]
    Breakdown {
        /// Doubling step at which it happened.
        iteration: usize,
        /// What went wrong.
        reason: &'static str,
    },
    /// (A, B) is not stabilisable: a failed solve's cause, found by the
    /// Hautus test ([`crate::pbh`]).
    #[error("(A, B) is not stabilisable: {0}")]
    NotStabilisable(Box<crate::pbh::Unreachable>),
    /// The doubling iteration did not converge in the allowed steps.
    #[error("the Riccati iteration did not converge in {iterations} steps (last relative change {change:e})")]
    NoConvergence {
        /// Steps taken.
        iterations: usize,
        /// Last relative change ‖Hₖ₊₁ − Hₖ‖₁ / ‖Hₖ₊₁‖₁.
        change: f64,
    },
    /// The converged P does not satisfy the Riccati equation closely enough.
    #[error("the Riccati residual {residual:e} (relative to ‖P‖) exceeds {tolerance:e}")]
    Residual {
        /// ‖AᵀPA − P − AᵀPB(R+BᵀPB)⁻¹BᵀPA + Q‖_F / max(‖P‖_F, ‖Q‖_F).
        residual: f64,
        /// The accepted bound.
        tolerance: f64,
    },
    /// P is not positive semidefinite: not the stabilising solution.
    #[error("the Riccati solution is not positive semidefinite (smallest eigenvalue {min_eigenvalue:e})")]
    NotStabilising {
        /// Smallest eigenvalue of P.
        min_eigenvalue: f64,
    },
    /// The closed loop A − BK is not Schur stable with the required margin.
    #[error("the closed loop is not asymptotically stable: ρ(A − BK) = {spectral_radius} is not below 1 − {margin:e} (a mode on or outside the unit circle that the actuators cannot reach?)")]
    Unstable {
        /// ρ(A − BK).
        spectral_radius: f64,
        /// The required margin below 1.
        margin: f64,
    },
    /// A tuning option is out of range.
    #[error("option {what} must be {rule}, got {value}")]
    Option {
        /// Which option.
        what: &'static str,
        /// Its rule.
        rule: &'static str,
        /// The value given.
        value: f64,
    },
    /// The Kalman filter's dual Riccati equation failed: the sensors do not
    /// detect every mode (or the filter could not be certified).
    #[error("Kalman filter (the dual Riccati equation): {0}; the sensors do not detect every kept mode (not detectable) or the filter could not be certified")]
    Filter(Box<LqrError>),
    /// An eigenvalue computation failed.
    #[error(transparent)]
    Linalg(#[from] quell_linalg::LinalgError),
}

/// Result alias of this crate.
pub type Result<T, E = LqrError> = std::result::Result<T, E>;
