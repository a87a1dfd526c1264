//! `cargo xtask …`: the project's automation, run through the alias in
//! `.cargo/config.toml` (built with optimisations).
//!
//! * `cargo xtask study [--config FILE] [--out DIR] [--quiet]`: a placement study.
//! * `cargo xtask export-model [--config FILE] --out DIR`: a plant's matrices as
//!   Matrix Market files, with a config that reads them back.
//! * `cargo xtask bench-compare [--quick] [--study all|paper|beam] [--python PATH]
//!   [--venv DIR]`: the paper's study and the beam study timed in quell,
//!   python-control and SciPy, with a check that J agrees.

mod bench_compare;
mod export_model;
mod progress;
mod study;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "quell project automation")]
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
    /// Time the paper's and the beam study in quell, python-control and SciPy; check they agree on J.
    BenchCompare(bench_compare::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Study(args) => study::run(&args),
        Command::BenchCompare(args) => bench_compare::run(&args),
        Command::ExportModel(args) => export_model::run(&args),
    }
}
