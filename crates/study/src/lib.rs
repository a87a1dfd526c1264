//! The placement study: reads a JSON [`Config`], builds the plant, and for
//! each placement the search asks for discretises (ZOH), designs the LQR gain
//! (`dlqr`) and scores the closed loop with the chosen criterion; then writes
//! the results.
//!
//! * [`config`]: the config schema and its validation, with JSON paths in errors.
//! * [`pipeline`]: [`Study`], one placement → gain and cost, and the search over them.
//! * [`results`]: the results.json schema; `assemble` fills it from a search,
//!   `merge` from shards' parts ([`Study::merge`]).
//! * [`table`]: the paper's Table 1 for any study, as Markdown, text and HTML.
//! * [`format`](mod@format): how J, gains, placements and the config's numbers are printed.
//! * [`model`]: the structure every plant kind becomes (system, displacement outputs, modes).
//! * [`output`]: writing an output folder atomically.

mod assemble;
mod bound;
mod certificate;
pub mod config;
mod error;
pub mod format;
mod infeasible;
mod merge;
pub mod model;
pub mod output;
pub mod pipeline;
pub mod results;
pub mod shard;
mod summary;
pub mod table;

pub use config::Config;
pub use error::{ConfigError, Result, StudyError};
pub use model::{Model, ModelKind, ModelSummary};
pub use pipeline::Study;
pub use quell_design::{DesignError, PlacementDesign};
pub use results::StudyResults;

/// The paper's study (Singhal, Sharma & Mangal), embedded; also shipped as
/// `docs/examples/paper.json`.
pub const PAPER_CONFIG: &str = include_str!("paper.json");
