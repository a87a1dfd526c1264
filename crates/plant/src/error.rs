use thiserror::Error;

/// Errors of the plant models. Field names are those of the config.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    /// A list has the wrong number of entries.
    #[error("{field}: expected {expected} entries, got {got}")]
    Length {
        /// Which list.
        field: &'static str,
        /// Entries needed.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A scalar parameter breaks its rule.
    #[error("{field}[{index}]: {rule}, got {value}")]
    Parameter {
        /// Which list.
        field: &'static str,
        /// Index within the list (0-based, as in the JSON).
        index: usize,
        /// The rule, in words.
        rule: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A matrix has the wrong shape.
    #[error("{field}: expected {expected_rows}×{expected_cols}, got {rows}×{cols}")]
    Shape {
        /// Which matrix.
        field: &'static str,
        /// Rows needed.
        expected_rows: usize,
        /// Columns needed.
        expected_cols: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// A matrix breaks a structural rule (symmetry, definiteness, finiteness).
    #[error("{field}: {rule}")]
    Matrix {
        /// Which matrix.
        field: &'static str,
        /// The rule it breaks.
        rule: String,
    },
    /// A chain needs at least one mass.
    #[error("a chain needs at least one mass")]
    Empty,
    /// A placement names a location the plant does not have.
    #[error("location {location} does not exist: the plant has locations 1 … {count}")]
    LocationOutOfRange {
        /// The location asked for (1-based).
        location: usize,
        /// How many locations the plant has.
        count: usize,
    },
    /// A placement names one location twice.
    #[error("location {location} appears more than once in the placement")]
    RepeatedLocation {
        /// The repeated location.
        location: usize,
    },
    /// A scalar config field breaks its rule (the field as the config spells
    /// it, e.g. `"patch.d31"`, `"elements"`, `"modes"`, `"damping_ratio"`).
    #[error("{field}: {rule}, got {value}")]
    Value {
        /// Which field.
        field: &'static str,
        /// The rule, in words.
        rule: &'static str,
        /// The offending value (counts converted to f64).
        value: f64,
    },
    /// A config field names a choice that is not accepted (e.g. `"supports"`).
    #[error("{field}: \"{given}\" is not accepted; expected one of {accepted}")]
    Choice {
        /// Which field.
        field: &'static str,
        /// The value given.
        given: String,
        /// The accepted values, and why others are refused.
        accepted: &'static str,
    },
    /// More of something is asked for than the model has (e.g. `"modes"`
    /// beyond the free DOFs).
    #[error("{field}: {requested} requested, but there are only {available} {of}")]
    TooMany {
        /// Which field.
        field: &'static str,
        /// How many were asked for.
        requested: usize,
        /// How many there are.
        available: usize,
        /// Of what, in words ("free DOFs", "eigenpairs").
        of: &'static str,
    },
    /// Damping sized for `modes` modes, when a degenerate cluster at the
    /// truncation made the reduction keep `kept` > `modes` (a cluster is never split).
    #[error(
        "{field}: sized for {modes} modes, but mode {modes} has the frequency of mode {next} \
         and a degenerate cluster is never split, so {kept} modes are kept: give {kept} \
         (or, for ratios, one for every mode)"
    )]
    SplitCluster {
        /// Which field (`"damping_ratio"` or the projected damping matrix).
        field: &'static str,
        /// Modes asked for (and entries given).
        modes: usize,
        /// modes + 1, the first mode of the cluster beyond the truncation.
        next: usize,
        /// Modes kept.
        kept: usize,
    },
    /// An index list points beyond what it indexes.
    #[error("{field}: index {index} is out of range (there are {count})")]
    IndexOutOfRange {
        /// Which list.
        field: &'static str,
        /// The offending index (0-based).
        index: usize,
        /// How many entries it may index.
        count: usize,
    },
    /// A model with more degrees of freedom in the controller's coordinates
    /// than are supported.
    #[error("{field}: {dofs} degrees of freedom; at most {max} are supported")]
    TooManyDofs {
        /// Which list or matrix sets the size.
        field: &'static str,
        /// Degrees of freedom given.
        dofs: usize,
        /// Most supported.
        max: usize,
    },
    /// The number of modes to keep is outside 1 … `max`.
    #[error(
        "{field}: must be in 1 … {max}{}, got {got}",
        .dofs.map_or(String::new(), |n| format!(" (the model has {n} DOFs)"))
    )]
    ModeCount {
        /// Which field (`"modes"`).
        field: &'static str,
        /// Most modes allowed.
        max: usize,
        /// The model's DOFs, when they bound `max`.
        dofs: Option<usize>,
        /// Modes asked for.
        got: usize,
    },
    /// A number (a 1-based DOF or mass, a node) outside its range.
    #[error(
        "{field}{}: must be a {what} in {first} … {last}, got {got}",
        .index.map_or(String::new(), |i| format!("[{i}]"))
    )]
    NotIn {
        /// Which field (e.g. `"displacement_dofs"`, `"static_load.node"`).
        field: &'static str,
        /// The entry of a list (0-based), `None` for a scalar.
        index: Option<usize>,
        /// What it numbers (`"DOF"`, `"mass"`, `"node"`).
        what: &'static str,
        /// Lowest accepted.
        first: usize,
        /// Highest accepted.
        last: usize,
        /// The number given.
        got: usize,
    },
    /// A list names one thing twice.
    #[error("{field}[{index}]: {what} {value} is listed twice")]
    Repeated {
        /// Which list.
        field: &'static str,
        /// The entry that repeats an earlier one (0-based).
        index: usize,
        /// What the list holds (`"DOF"`).
        what: &'static str,
        /// The repeated value, as given.
        value: usize,
    },
    /// A list that must not be empty is.
    #[error("{field}: needs at least one {what}")]
    NoEntries {
        /// Which list.
        field: &'static str,
        /// What it holds (`"DOF"`).
        what: &'static str,
    },
    /// A static load on a node a support holds.
    #[error("{field}: node {node} is held by a support: a force there does nothing")]
    HeldNode {
        /// Which field (`"static_load.node"`).
        field: &'static str,
        /// The node.
        node: usize,
    },
    /// A static load on a structure that is not held against rigid motion.
    #[error(
        "{field}: the stiffness matrix is not positive definite (the structure can move as a \
         rigid body), so a static deflection does not exist"
    )]
    NotHeld {
        /// Which field (`"static_load"`).
        field: &'static str,
    },
    /// The sparse static solve K⁻¹f failed.
    #[error("{field}: the static deflection K⁻¹f: {error}")]
    StaticDeflection {
        /// Which field (`"static_load"`).
        field: &'static str,
        /// Why.
        error: quell_linalg::LinalgError,
    },
    /// Modal damping ratios for an unreduced model: one, or one per mode.
    #[error(
        "{field}: the unreduced model has {modes} modes: give one ratio, or {modes}, got {got}"
    )]
    RatioCount {
        /// Which field (`"damping_ratio"`).
        field: &'static str,
        /// Modes (= DOFs) of the model.
        modes: usize,
        /// Ratios given.
        got: usize,
    },
    /// The eigenpairs of (K, M) could not be computed.
    #[error("the modes of (K, M): {0}")]
    Modes(quell_linalg::LinalgError),
    /// The eigensolver refused the model or did not converge.
    #[error("eigensolver: {0}")]
    Eigensolver(#[from] quell_linalg::LinalgError),
}

/// Result alias of this crate.
pub type Result<T, E = PlantError> = std::result::Result<T, E>;

/// `Err` naming the first of `fields` (as the config spells it) that is not
/// finite and > 0: the one rule every structure's dimensions and materials share.
pub(crate) fn check_positive(fields: &[(&'static str, f64)]) -> Result<()> {
    match fields
        .iter()
        .find(|(_, value)| !(value.is_finite() && *value > 0.0))
    {
        Some(&(field, value)) => Err(PlantError::Value {
            field,
            rule: "must be finite and > 0",
            value,
        }),
        None => Ok(()),
    }
}
