//! `cargo xtask study`.
//!
//! Exit status: 0 when at least one placement is feasible; 1 when none is or
//! the outputs cannot be written; 2 when the config is invalid (nothing is
//! written then).

use std::path::PathBuf;
use std::process::ExitCode;

use quell_study::output::Staging;
use quell_study::{Study, StudyError, PAPER_CONFIG};

/// Rows of the printed table before it switches to "best N".
const TABLE_ROWS: usize = 30;

/// Arguments of `cargo xtask study`.
#[derive(clap::Args)]
pub struct Args {
    /// The study config (JSON); default: the paper's study (docs/examples/paper.json).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output folder; default: target/quell-study in the workspace.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print only errors.
    #[arg(long)]
    quiet: bool,
}

fn default_out() -> PathBuf {
    // xtask lives one level below the workspace root.
    let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).join("target").join("quell-study")
}

/// Runs the study and maps failures to exit statuses.
pub fn run(args: &Args) -> ExitCode {
    let (text, source) = match &args.config {
        None => (PAPER_CONFIG.to_string(), "the paper's study (embedded)".to_string()),
        Some(path) => match std::fs::read_to_string(path) {
            Ok(t) => (t, path.display().to_string()),
            Err(e) => {
                eprintln!("error: cannot read config {}: {e}", path.display());
                return ExitCode::from(2);
            }
        },
    };
    let study = match Study::from_json(&text) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: invalid config {source}: {e}");
            return ExitCode::from(2);
        }
    };
    let out = args.out.clone().unwrap_or_else(default_out);
    match execute(&study, &out, args.quiet) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn execute(study: &Study, out: &std::path::Path, quiet: bool) -> Result<(), StudyError> {
    let staging = Staging::new(out)?;
    let results = study.run(None)?;
    staging.write("results.json", serde_json::to_string_pretty(&results)?)?;
    staging.write("table.md", results.table_markdown(TABLE_ROWS))?;
    let written = staging.commit()?;
    if !quiet {
        print!("{}", results.table_text(TABLE_ROWS));
        if let Some(best) = &results.best {
            println!(
                "\nbest: {} (J = {:.6}, criterion {}, {} samples)",
                quell_study::results::placement_label(&best.locations),
                best.cost,
                results.criterion,
                results.samples
            );
        }
        println!("wrote {}", written.display());
    }
    results.require_feasible()
}
