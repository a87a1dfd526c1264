//! `cargo xtask bench-placements [--patterns P] [--shards N]`: the
//! million-placement target of docs/performance.md, measured as a user runs
//! it: a 2-DOF plant with P candidate force patterns, 2 actuators
//! (C(P, 2) placements; 1 124 250 for the default 1 500), `quadratic_cost`,
//! exhaustive search, the outputs written; wall time and the process's peak
//! resident memory (VmHWM). Then the same study as N shards merged, which
//! must give the same best and the same kept placements.
//!
//! Peak memory cannot be measured by criterion (the bench `study/force_patterns`
//! times the search alone), hence this command.

use std::process::ExitCode;
use std::time::Instant;

use quell_search::Shard;
use quell_study::Study;

/// Arguments of `cargo xtask bench-placements`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Candidate force patterns P (C(P, 2) placements).
    #[arg(long, default_value_t = 1500)]
    pub patterns: usize,
    /// Shards for the merge check (0: skip it).
    #[arg(long, default_value_t = 4)]
    pub shards: usize,
}

/// The process's peak resident set (kB), from /proc/self/status; `None`
/// where there is no such file.
fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// Runs the measurement; exit 1 when the shards disagree with the one run.
pub fn run(args: &Args) -> ExitCode {
    match measure(args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn measure(args: &Args) -> Result<bool, Box<dyn std::error::Error>> {
    let config = quell_test_support::force_patterns_config(args.patterns);
    let start = Instant::now();
    let study = Study::from_json(&config)?;
    let mut results = study.run(None)?;
    let searched = start.elapsed();
    let out = tempfile::tempdir()?;
    quell_cli::study::write_outputs(&study, &mut results, &out.path().join("study"), true)?;
    let total = start.elapsed();
    let rss = peak_rss_kb();
    let best = results.best.as_ref().ok_or("no feasible placement")?;
    println!(
        "{} placements ({} patterns, 2 actuators), {} threads: search {:.2} s, with outputs {:.2} s, peak RSS {}",
        results.search.unique_evaluations,
        args.patterns,
        rayon::current_num_threads(),
        searched.as_secs_f64(),
        total.as_secs_f64(),
        rss.map_or("unknown".to_string(), |kb| format!("{:.0} MB", kb as f64 / 1024.0)),
    );
    println!(
        "best {:?}, J = {:.12e}; results.json keeps {} ({} feasible, {} histogram bins)",
        best.locations,
        best.cost,
        results.evaluated.len(),
        results.costs.feasible,
        results.costs.histogram.len()
    );
    if args.shards == 0 {
        return Ok(true);
    }
    let start = Instant::now();
    let parts = (0..args.shards)
        .map(|i| Ok(study.run_shard(Shard::new(i, args.shards)?, None)?))
        .collect::<Result<Vec<_>, Box<dyn std::error::Error>>>()?;
    let merged = study.merge(parts).ok_or("no parts")?;
    let same = merged.best == results.best
        && merged.evaluated == results.evaluated
        && merged.costs == results.costs;
    println!(
        "{} shards merged in {:.2} s: {}",
        args.shards,
        start.elapsed().as_secs_f64(),
        if same {
            "the same best, kept placements and histogram"
        } else {
            "DIFFERENT from the one run"
        }
    );
    Ok(same)
}
