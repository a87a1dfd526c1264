//! `cargo xtask …`: the project's automation, run through the alias in
//! `.cargo/config.toml` (built with optimisations). `study` and
//! `export-model` are the `quell` binary's code (crate `quell-cli`).
//!
//! * `cargo xtask study [--config FILE] [--out DIR] [--quiet]`: a placement study.
//! * `cargo xtask export-model [--config FILE] --out DIR`: a plant's matrices as
//!   Matrix Market files, with a config that reads them back.
//! * `cargo xtask bench-compare [--quick] [--study all|paper|beam] [--python PATH]
//!   [--venv DIR]`: the paper's study and the beam study timed in quell,
//!   python-control and SciPy, with a check that J agrees.
//! * `cargo xtask bench-placements [--patterns P] [--shards N]`: the
//!   million-placement study's time and peak memory, and its shards merged.

mod bench_compare;
mod bench_placements;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use quell_cli::Shared;

#[derive(Parser)]
#[command(name = "cargo xtask", about = "quell project automation")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    #[command(flatten)]
    Shared(Shared),
    /// Time the paper's and the beam study in quell, python-control and SciPy; check they agree on J.
    BenchCompare(bench_compare::Args),
    /// The million-placement target: time and peak memory of a 2-of-1500 study, and its shards merged.
    BenchPlacements(bench_placements::Args),
}

/// `cargo xtask study`'s default `--out`: target/quell-study in the workspace
/// (an xtask-only default; `quell study` writes ./quell-study).
fn default_out() -> PathBuf {
    // xtask lives one level below the workspace root.
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .unwrap_or(manifest)
        .join("target")
        .join("quell-study")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Shared(shared) => shared.run(&default_out()),
        Command::BenchCompare(args) => bench_compare::run(&args),
        Command::BenchPlacements(args) => bench_placements::run(&args),
    }
}
