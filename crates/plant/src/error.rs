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
    /// The eigensolver refused the model or did not converge.
    #[error("eigensolver: {0}")]
    Eigensolver(#[from] quell_linalg::LinalgError),
}

/// Result alias of this crate.
pub type Result<T, E = PlantError> = std::result::Result<T, E>;
