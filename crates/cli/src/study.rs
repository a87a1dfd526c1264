//! `quell study` (and `cargo xtask study`, which runs this same code).
//!
//! Validates the config, runs the search (with a progress bar on a terminal),
//! and writes the outputs of `docs/results.md` into a staging folder beside
//! `--out`, which is moved into place only when complete.
//!
//! Exit status: 0 when at least one placement is feasible; 1 when none is or
//! the outputs cannot be written; 2 when the config is invalid or cannot be
//! sharded as asked (nothing is written then — the config is validated before
//! any folder is created).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use quell_search::SearchError;
use quell_study::output::Staging;
use quell_study::results::placement_label;
use quell_study::{Study, StudyError, StudyResults, PAPER_CONFIG};

use crate::progress::SearchProgress;

/// Rows of the printed table and table.md before they switch to "best N".
const TABLE_ROWS: usize = 30;

/// The output folder of `quell study` without `--out`: `./quell-study`,
/// relative to the current folder (never to where the program was built).
pub const DEFAULT_OUT: &str = "quell-study";

/// Arguments of `quell study` / `cargo xtask study`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The study config (JSON); default: the paper's study (docs/examples/paper.json).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder; default: ./quell-study (`cargo xtask study`: target/quell-study in the workspace).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print only errors (no table, no progress bar).
    #[arg(long)]
    pub quiet: bool,
    /// Run only shard I of N (`I/N`, 0 ≤ I < N) or `auto` (Slurm array / Kubernetes
    /// Indexed Job environment); --out then gets a part (results.json only) for `quell merge`.
    #[arg(long, value_name = "I/N|auto")]
    pub shard: Option<String>,
}

/// Runs the study into `args.out` (or `default_out`) and maps failures to
/// exit statuses.
pub fn run(args: &Args, default_out: &Path) -> ExitCode {
    // Validation comes first: an invalid config creates no folder at all.
    let study = match load(args.config.as_deref()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let shard = match args
        .shard
        .as_deref()
        .map(|s| crate::shard::parse(s, |k| std::env::var(k).ok()))
    {
        None => None,
        Some(Ok(s)) => Some(s),
        Some(Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out.to_path_buf());
    if let Some(shard) = shard {
        return run_part(&study, shard, &out, args.quiet);
    }
    let outcome = (|| -> Result<StudyResults, Box<dyn std::error::Error>> {
        let mut progress = SearchProgress::new(&study, !args.quiet);
        let results = study.run(Some(&mut progress));
        progress.finish();
        let mut results = results?;
        write_outputs(&study, &mut results, &out, args.quiet)?;
        Ok(results)
    })();
    finish(outcome)
}

/// One shard: its part folder holds results.json (with `shard`) and no report.
/// Exit status 0 even when none of the shard's placements is feasible: only
/// the merge can tell whether the study has a feasible placement; 2 when the
/// config cannot be sharded (greedy search) or its shard cannot be sliced.
fn run_part(study: &Study, shard: quell_search::Shard, out: &Path, quiet: bool) -> ExitCode {
    let mut progress = SearchProgress::new(study, !quiet);
    let results = study.run_shard(shard, Some(&mut progress));
    progress.finish();
    let results = match results {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            let invalid = matches!(
                e,
                StudyError::Config(_) | StudyError::Search(SearchError::Parameter { .. })
            );
            return ExitCode::from(if invalid { 2 } else { 1 });
        }
    };
    let outcome = (|| -> Result<PathBuf, Box<dyn std::error::Error>> {
        let staging = Staging::replacing(out, &["results.json"], "a previous shard part")?;
        staging.write("results.json", serde_json::to_string_pretty(&results)?)?;
        Ok(staging.commit()?)
    })();
    match outcome {
        Ok(dir) => {
            if !quiet {
                println!(
                    "wrote shard {} of {} to {}",
                    shard.index(),
                    shard.count(),
                    dir.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// The study of `--config` (the paper's when `None`), or the message of an
/// invalid or unreadable config.
pub fn load(config: Option<&Path>) -> Result<Study, String> {
    match config {
        None => Study::from_json(PAPER_CONFIG)
            .map_err(|e| format!("invalid config (the paper's study, embedded): {e}")),
        Some(path) => load_file(path).map_err(|e| e.message),
    }
}

/// Why a config file gives no study: the JSON path at fault (`.` for the
/// whole file, e.g. when it cannot be read) and the message `quell study`
/// prints after `error: `.
#[derive(Debug, Clone, PartialEq)]
pub struct InvalidConfig {
    /// JSON path of the offending value.
    pub path: String,
    /// The full message, naming the file.
    pub message: String,
}

/// The study of a config file; file names inside it are relative to its folder.
pub fn load_file(path: &Path) -> Result<Study, InvalidConfig> {
    // Read once: the text read here is the one validated.
    let text = std::fs::read_to_string(path).map_err(|e| InvalidConfig {
        path: ".".into(),
        message: format!("cannot read config {}: {e}", path.display()),
    })?;
    Study::from_json_in(&text, &Study::folder_of(path)).map_err(|e| InvalidConfig::of(path, e))
}

impl InvalidConfig {
    /// The error of the config file at `file`.
    pub fn of(file: &Path, e: quell_study::ConfigError) -> Self {
        Self {
            message: format!("invalid config {}: {e}", file.display()),
            path: e.path,
        }
    }
}

/// Exit status of a finished run: 0 if a placement is feasible, else 1.
pub(crate) fn finish(outcome: Result<StudyResults, Box<dyn std::error::Error>>) -> ExitCode {
    match outcome {
        Ok(results) => match results.require_feasible() {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Writes every output of a finished study into `out` atomically
/// (results.json, table.md, trajectories, figures, report.html); prints the
/// table unless `quiet`. Shared by `study`, `merge` and the Python package.
/// `results` gains what the writing decided (`model.written_outputs`), so
/// that it stays equal to the results.json written.
pub fn write_outputs(
    study: &Study,
    results: &mut StudyResults,
    out: &Path,
    quiet: bool,
) -> Result<PathBuf, Box<dyn std::error::Error>> {
    if !results.search.kept_all && results.config.output.keep_evaluated.is_none() {
        eprintln!(
            "note: results.json keeps the best {} of {} placements evaluated (more than {}; set output.keep_evaluated to change)",
            results.evaluated.len(),
            results.search.unique_evaluations,
            quell_study::config::KEEP_ALL_UP_TO
        );
    }
    let staging = Staging::new(out)?;
    let sim = quell_report::simulate(study, results, quell_report::SHOWN_PLACEMENTS)?;
    // Outputs sized for people: a model with many displacement outputs gets
    // the largest in its CSVs, which results.json and stderr say.
    if let Some(note) = sim.written_outputs_note() {
        eprintln!(
            "note: the trajectory CSVs carry {} of the {} displacement outputs (the largest open-loop peaks; the criteria use all), listed in results.json model.written_outputs",
            note.count, note.of
        );
        results.model.written_outputs = Some(note);
    }
    let results = &*results;
    staging.write("results.json", serde_json::to_string_pretty(results)?)?;
    let table = results.table(TABLE_ROWS);
    staging.write("table.md", table.to_markdown())?;
    let csvs = quell_report::csv::write(&staging, &sim, results.config.output.trajectories)?;
    let figures = quell_report::figures::all(&sim, results)?;
    quell_report::figures::write(&staging, &figures)?;
    let html = quell_report::html::report(study, results, &sim, &figures);
    staging.write("report.html", html)?;
    let written = staging.commit()?;
    if !quiet {
        print!("{}", table.to_text());
        if let Some(best) = &results.best {
            println!(
                "\nbest: {} (J = {:.6}, criterion {}, {} samples)",
                placement_label(&best.locations),
                best.cost,
                results.criterion,
                results.samples
            );
            if let Some(c) = &results.search.certificate {
                println!(
                    "{}",
                    quell_study::format::optimality(c.proved_optimal, c.gap)
                );
            }
        }
        println!(
            "wrote {} (report.html, results.json, table.md, {} figures, {} trajectory files)",
            written.display(),
            figures.len(),
            csvs.len()
        );
    }
    Ok(written)
}
