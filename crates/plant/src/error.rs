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
}

/// Result alias of this crate.
pub type Result<T, E = PlantError> = std::result::Result<T, E>;
