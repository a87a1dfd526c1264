//! `quell merge --out DIR PART...`: the full outputs of a sharded study.
//!
//! Every part is read and checked before anything is written: each must be a
//! shard part (results.json with `shard`) of a shard that exists (index < N)
//! whose digests are its own (`config_digest` of its config and input files,
//! `results_digest` of its entries: a part edited or truncated by hand is
//! damaged), all of one config and inputs, and together exactly shards 0 … N−1
//! once each; the files the config reads (an `fe_model`'s matrices) must
//! still be as the shards read them, in the folder shard 0 resolved them
//! against (`shard.folder`), whatever folder the merge runs in. Any refusal
//! is exit status 2, naming the part.
//!
//! Exhaustive and random: the parts' evaluations concatenated in shard order
//! are one run's (same order, same best — the first of least cost — same
//! counts). GA: every island's distinct placements (first island first), the
//! best over all islands, the evaluations summed, and per generation the best
//! over the islands so far, the mean of their means and the infeasible summed.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use quell_study::results::StudyResults;
use quell_study::shard::check_part;
use quell_study::Study;

/// Arguments of `quell merge`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Output folder for the merged study (results.json, table.md, figures, report.html).
    #[arg(long)]
    pub out: PathBuf,
    /// Print only errors.
    #[arg(long)]
    pub quiet: bool,
    /// The part folders written by `quell study --shard I/N --out PART`, any order.
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,
}

/// Merges and maps failures to exit statuses (2: the parts; 1: no feasible
/// placement or the outputs cannot be written).
pub fn run(args: &Args) -> ExitCode {
    let (study, merged) = match load(&args.parts) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut merged = merged;
    let outcome =
        crate::study::write_outputs(&study, &mut merged, &args.out, args.quiet).map(|_| merged);
    crate::study::finish(outcome)
}

/// Reads and checks the parts; the study (file names in its config resolved
/// against the folder shard 0 resolved them against) and the merged results.
pub fn load(parts: &[PathBuf]) -> Result<(Study, StudyResults), String> {
    let mut read: Vec<(usize, &Path, StudyResults)> = Vec::with_capacity(parts.len());
    for part in parts {
        let file = part.join("results.json");
        let damaged = |why: String| format!("part {}: damaged: {why}", part.display());
        let text = std::fs::read_to_string(&file)
            .map_err(|e| damaged(format!("cannot read {}: {e}", file.display())))?;
        let mut results: StudyResults = serde_json::from_str(&text).map_err(|e| {
            damaged(format!(
                "{} is not a study's results.json: {e}",
                file.display()
            ))
        })?;
        let Some(info) = results.shard.clone() else {
            return Err(format!(
                "part {}: not a shard part (results.json has no `shard`; write it with `quell study --shard I/N`)",
                part.display()
            ));
        };
        check_part(&mut results).map_err(damaged)?;
        if let Some((_, first_part, first)) = read.first() {
            let expected = first
                .shard
                .as_ref()
                .map(|s| (s.config_digest.clone(), s.count));
            if expected.as_ref().map(|e| &e.0) != Some(&info.config_digest) {
                return Err(format!(
                    "part {}: a different config or different input files from part {} (digest {} vs {})",
                    part.display(),
                    first_part.display(),
                    info.config_digest,
                    expected.map(|e| e.0).unwrap_or_default()
                ));
            }
            if expected.map(|e| e.1) != Some(info.count) {
                return Err(format!(
                    "part {}: shard {}/{}, but part {} is of {} shards",
                    part.display(),
                    info.index,
                    info.count,
                    first_part.display(),
                    first.shard.as_ref().map_or(0, |s| s.count)
                ));
            }
        }
        if let Some((_, other, _)) = read.iter().find(|(i, _, _)| *i == info.index) {
            return Err(format!(
                "part {}: shard {} of {} repeated (also part {})",
                part.display(),
                info.index,
                info.count,
                other.display()
            ));
        }
        read.push((info.index, part.as_path(), results));
    }
    let count = read
        .first()
        .and_then(|r| r.2.shard.as_ref())
        .map_or(0, |s| s.count);
    let missing: Vec<String> = (0..count)
        .filter(|i| !read.iter().any(|r| r.0 == *i))
        .map(|i| format!("{i}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(format!("missing shard part(s) {}", missing.join(", ")));
    }
    read.sort_by_key(|r| r.0);
    let (_, first_part, first) = read
        .first()
        .ok_or_else(|| "no parts to merge".to_string())?;
    let info = first
        .shard
        .as_ref()
        .ok_or_else(|| "no parts to merge".to_string())?;
    // The parts agree on the inputs' digests (their config_digest); the files
    // must still be those.
    info.check_inputs(&first.config)
        .map_err(|e| format!("part {}: {e}", first_part.display()))?;
    let study = Study::in_folder(first.config.clone(), &info.folder)
        .map_err(|e| format!("the parts' config is invalid here: {e}"))?;
    let parts: Vec<StudyResults> = read.into_iter().map(|r| r.2).collect();
    let merged = study
        .merge(parts)
        .ok_or_else(|| "no parts to merge".to_string())?;
    Ok((study, merged))
}
