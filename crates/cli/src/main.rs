//! `quell`: the placement study's command line.
//!
//! * `quell study [--config FILE] [--out DIR] [--quiet]`: a placement study
//!   (without `--out`: `./quell-study`).
//! * `quell export-model [--config FILE] --out DIR`: a plant's matrices as
//!   Matrix Market files, with a config that reads them back.
//! * `quell study --shard I/N|auto --out PART` then `quell merge --out DIR PART...`:
//!   one study split over N processes (docs/cluster.md).

use std::path::Path;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use quell_cli::{export_model, merge, study};

#[derive(Parser)]
#[command(
    name = "quell",
    version,
    about = "Optimal actuator placement for LQR vibration suppression"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a placement study: without --config, the paper's.
    Study(study::Args),
    /// Write a plant's M, K, F (and C) as Matrix Market files with a config reading them back.
    ExportModel(export_model::Args),
    /// Merge the parts of a sharded study (`study --shard I/N`) into its full outputs.
    Merge(merge::Args),
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Study(args) => study::run(&args, Path::new(study::DEFAULT_OUT)),
        Command::ExportModel(args) => export_model::run(&args),
        Command::Merge(args) => merge::run(&args),
    }
}
