//! The front end of `quell` and `cargo xtask`: one implementation of each
//! command, called by both binaries.
//!
//! * [`study`]: `quell study` — validate a config, run the search, write the outputs.
//! * [`export_model`]: `quell export-model` — a plant's matrices as Matrix Market files.
//! * [`merge`]: `quell merge` — the full outputs from the parts of a sharded study.
//! * [`shard`]: `--shard I/N | auto`.
//! * [`progress`]: the search's progress bar.
//!
//! Exit statuses: 0 success, 1 no feasible placement or I/O failure, 2
//! invalid input (config, arguments, parts to merge). Output folders come
//! from the arguments only; the caller supplies the default `--out`.

pub mod export_model;
pub mod merge;
pub mod progress;
pub mod shard;
pub mod study;
