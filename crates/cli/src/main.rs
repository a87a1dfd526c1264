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
use quell_cli::{merge, study, Shared};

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
    #[command(flatten)]
    Shared(Shared),
    /// Merge the parts of a sharded study (`study --shard I/N`) into its full outputs.
    Merge(merge::Args),
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Shared(shared) => shared.run(Path::new(study::DEFAULT_OUT)),
        Command::Merge(args) => merge::run(&args),
    }
}
