//! The front end of `quell` and `cargo xtask`: one implementation of each
//! command, called by both binaries.
//!
//! * [`study`]: `quell study` — validate a config, run the search, write the outputs.
//! * [`export_model`]: `quell export-model` — a plant's matrices as Matrix Market files.
//! * [`merge`]: `quell merge` — the full outputs from the parts of a sharded study.
//! * [`shard`]: `--shard I/N | auto`.
//! * [`progress`]: the search's progress bar.
//! * [`Shared`]: the subcommands both binaries have.
//!
//! Exit statuses: 0 success, 1 no feasible placement or I/O failure, 2
//! invalid input (config, arguments, parts to merge). Output folders come
//! from the arguments only; the caller supplies the default `--out`.

use std::path::Path;
use std::process::ExitCode;

pub mod export_model;
pub mod merge;
pub mod progress;
pub mod shard;
pub mod study;

/// The subcommands `quell` and `cargo xtask` both have, flattened into each
/// binary's own list (`#[command(flatten)]`) so that they are declared and
/// documented once.
#[derive(clap::Subcommand)]
pub enum Shared {
    /// Run a placement study: without --config, the paper's.
    Study(study::Args),
    /// Write a plant's M, K, F (and C) as Matrix Market files with a config reading them back.
    ExportModel(export_model::Args),
}

impl Shared {
    /// Runs the command; `default_out` is the study's `--out` when none is given.
    pub fn run(&self, default_out: &Path) -> ExitCode {
        match self {
            Shared::Study(args) => study::run(args, default_out),
            Shared::ExportModel(args) => export_model::run(args),
        }
    }
}
