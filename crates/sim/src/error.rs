use thiserror::Error;

/// Errors of the simulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A matrix or vector has the wrong size.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// Which argument.
        what: &'static str,
        /// Size needed, in words ("4×4", "4 entries").
        expected: String,
        /// Size given.
        got: String,
    },
    /// An argument holds NaN or ±∞.
    #[error("{what} has a non-finite entry")]
    NonFinite {
        /// Which argument.
        what: &'static str,
    },
    /// The horizon and sample time give no sample, or too many.
    #[error("horizon {horizon} s with dt {dt} s: {rule}")]
    Horizon {
        /// Horizon (s).
        horizon: f64,
        /// Sample time (s).
        dt: f64,
        /// The rule broken.
        rule: &'static str,
    },
    /// A structured eigenvalue computation could not certify its result
    /// (a root did not converge, two met, or one is ill-conditioned).
    #[error("the spectrum could not be certified: {reason}")]
    Uncertified {
        /// What failed, with the numbers.
        reason: String,
    },
}

/// Result alias of this crate.
pub type Result<T, E = SimError> = std::result::Result<T, E>;
