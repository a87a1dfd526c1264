//! The study config (JSON) and its validation.
//!
//! Every error names the JSON path of the offending value and the rule, e.g.
//! `plant.chain.masses[1]: a mass must be finite and > 0, got -5`; errors in
//! a Matrix Market file also name the file and line. Unknown fields are
//! rejected. See `docs/config.md` for the whole schema.
//!
//! * [`schema`]: the types of every field.
//! * `parse`: JSON text to [`Config`], with paths.
//! * `search`: the `search` object (strategy, settings, budget), with paths.
//! * `path`: the JSON path and message of a serde error, for both readers.
//! * `validate`: the rules the types cannot say, to [`Validated`].
//! * `plant`: each plant kind to its builder in quell-plant and its
//!   [`Model`](crate::model::Model), errors under their JSON paths.
//! * `lqg`: `sensors` and `estimator` (their schema) to the design's
//!   estimator, the matrices from the plant crate.
//! * `validation`: `validation` and `rank_by`, the validation model's plant config.
//! * `uncertainty`: `uncertainty` and `robust`, the seeded draws and the sampled plants.
//! * `inputs`: the files a config reads ([`Config::input_files`]).

mod inputs;
mod lqg;
mod parse;
mod path;
mod plant;
pub mod schema;
mod search;
mod uncertainty;
mod validate;
mod validation;

pub use inputs::InputFile;
pub use lqg::{EstimatorConfig, NoiseAt, ProcessNoiseConfig, SensorKindConfig, SensorsConfig};
pub use parse::parse;
pub use plant::{Exported, DENSE_EIGEN_LIMIT, MAX_DOF, MAX_FE_DOF};
pub use schema::*;
pub use validate::{Validated, MAX_SAMPLES};

/// An `fe_model`'s matrices given in memory rather than as files, by the
/// field they stand for (`mass`, `stiffness`, `influence`, `damping`): each
/// is used instead of the file its field names, and checked as that file
/// would be (e.g. from NumPy or SciPy arrays, with the entry number as the
/// "line" of messages).
pub type Matrices = std::collections::BTreeMap<String, quell_mtx::MatrixMarket>;
