use thiserror::Error;

/// A config that cannot be used: the JSON path and the rule it breaks.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{path}: {message}")]
pub struct ConfigError {
    /// JSON path of the offending value, e.g. `plant.chain.masses[1]` (`.` for the whole document).
    pub path: String,
    /// The rule broken and the value found.
    pub message: String,
}

impl ConfigError {
    pub(crate) fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            message: message.into(),
        }
    }
}

/// Errors of a study run.
#[derive(Debug, Error)]
pub enum StudyError {
    /// The config is invalid.
    #[error("invalid config: {0}")]
    Config(#[from] ConfigError),
    /// No placement could be controlled.
    #[error("no placement is feasible: {count} evaluated, all failed (first: {first})")]
    NoFeasible {
        /// Placements evaluated.
        count: usize,
        /// The first failure's reason.
        first: String,
    },
    /// The search failed (a strategy bug).
    #[error(transparent)]
    Search(#[from] quell_search::SearchError),
    /// Writing the outputs failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Serialising the results failed.
    #[error("serialising results: {0}")]
    Json(#[from] serde_json::Error),
}

/// Result alias of this crate.
pub type Result<T, E = StudyError> = std::result::Result<T, E>;
