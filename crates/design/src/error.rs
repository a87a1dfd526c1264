use thiserror::Error;

/// Why a design failed: a spec field, or the step that rejected the
/// problem. The one error of a placement's failure: a study reports its
/// text as the placement's reason.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DesignError {
    /// A required field of the spec was not given.
    #[error("design spec: `{field}` is required")]
    Missing {
        /// The builder method that sets it: `dt`, `weights`, `criterion`,
        /// `initial_state`, `horizon` (or `samples`).
        field: &'static str,
    },
    /// A spec field breaks its rule, on its own or for this plant and placement.
    #[error("design spec: `{field}` {rule}")]
    Invalid {
        /// `dt`, `q`, `r`, `criteria`, `initial_state`, `horizon`,
        /// `samples`, `max_input` or `options`.
        field: &'static str,
        /// The rule broken and the value found.
        rule: String,
    },
    /// The plant rejected the placement.
    #[error("plant: {0}")]
    Plant(#[from] quell_plant::PlantError),
    /// The zero-order hold failed.
    #[error("discretisation: {0}")]
    Discretisation(#[from] quell_linalg::LinalgError),
    /// No stabilising LQR gain (not stabilisable, no convergence, unstable loop).
    #[error("LQR: {0}")]
    Lqr(#[from] quell_lqr::LqrError),
    /// The transient's peak input exceeds the spec's `max_input`.
    #[error("peak input {peak:.1} {unit} exceeds max_input {max} {unit}")]
    InputLimit {
        /// maxₖ maxⱼ |uⱼ(k)| (NaN when the transient did not stay finite).
        peak: f64,
        /// The limit.
        max: f64,
        /// The plant's input unit, `N` or `V` ([`quell_plant::Plant::input_unit`]).
        unit: &'static str,
    },
    /// The LQG loop's cost-to-go could not be solved (its discrete Lyapunov equation).
    #[error("the LQG loop's cost-to-go: {0}")]
    Loop(#[source] quell_linalg::LinalgError),
    /// The controller, run on the validation model (the truncated modes put
    /// back), does not stabilise it: spillover.
    #[error("spillover: the validation loop (the controller on the structure with the truncated modes put back) is unstable, ρ = {spectral_radius} (nominal J = {nominal_cost})")]
    ValidationUnstable {
        /// ρ of the validation loop (≥ 1).
        spectral_radius: f64,
        /// The ranked criterion's J on the design model.
        nominal_cost: f64,
    },
    /// The ranked robust statistic does not exist: a sampled plant's loop
    /// is unstable (under `worst`) or none is stable.
    #[error("robust: the nominal controller does not stabilise every sampled plant (stable fraction {stable_fraction}; nominal J = {nominal_cost})")]
    NotRobust {
        /// The stable samples' share.
        stable_fraction: f64,
        /// The ranked criterion's J on the nominal model.
        nominal_cost: f64,
    },
    /// The criterion could not be evaluated.
    #[error("criterion: {0}")]
    Criterion(#[from] quell_criterion::CriterionError),
}

/// Result alias of this crate.
pub type Result<T, E = DesignError> = std::result::Result<T, E>;
