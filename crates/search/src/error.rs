use thiserror::Error;

/// Errors of the search.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SearchError {
    /// The search space is empty or malformed.
    #[error("cannot choose {count} of {candidates} candidates: {rule}")]
    Space {
        /// Locations to choose.
        count: usize,
        /// Candidates available.
        candidates: usize,
        /// The rule broken.
        rule: &'static str,
    },
    /// A placement is not in canonical form or not in the space.
    #[error("invalid placement {indices:?}: {rule}")]
    Placement {
        /// The indices given.
        indices: Vec<usize>,
        /// The rule broken.
        rule: &'static str,
    },
    /// A strategy parameter is out of range.
    #[error("{field}: {rule}, got {value}")]
    Parameter {
        /// The parameter, as named in the config.
        field: &'static str,
        /// The rule broken.
        rule: &'static str,
        /// The value given.
        value: String,
    },
    /// A strategy asked for a placement outside the space.
    #[error("strategy {strategy} asked for {placement:?}, which is outside the space")]
    StrategyBug {
        /// The strategy's name.
        strategy: String,
        /// What it asked for.
        placement: Vec<usize>,
    },
}

/// Result alias of this crate.
pub type Result<T, E = SearchError> = std::result::Result<T, E>;
