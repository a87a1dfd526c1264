//! `cargo xtask bench-compare`: quell's studies timed in quell, python-control
//! and SciPy in one run, with a check that all three agree on J. Two studies
//! ([`Case`]), both single-actuator: the paper's (3 locations on a 2-mass
//! chain) and the beam's (docs/examples/cantilever-one-patch.json: one patch
//! on any of 20 elements of a cantilever, 12 modal states, 20 outputs).
//!
//! 1. The Python venv at `target/reference-venv` (the one of
//!    `scripts/reference/run.sh`): created with `python3 -m venv` if missing, then
//!    `pip install -r scripts/reference/requirements.txt` (pinned versions).
//!
//! Then for each study:
//!
//! 2. J per location from quell, in-process (`Study::run` on the config).
//! 3. `scripts/bench/<study>.py`: the study with python-control and with
//!    SciPy, timed with `time.perf_counter`, as JSON on stdout.
//! 4. `cargo bench -p quell --bench study -- --exact <bench>` (criterion), whose
//!    median is read from `target/criterion/<bench>/new/estimates.json`.
//! 5. The tables: median per study, ratio to quell, best location; J per
//!    location; then the agreement check (1e-6 relative, and the same best
//!    location).
//!
//! Everything is single-threaded: `RAYON_NUM_THREADS=1` for the bench (the
//! beam bench also installs a 1-thread pool itself) and
//! `OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=MKL_NUM_THREADS=1` for Python.
//!
//! Exit status: 0 when every step ran and all implementations agree; 1 otherwise.

mod criterion;
mod error;
mod python;
mod table;
mod venv;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::SystemTime;

use quell_study::{Study, PAPER_CONFIG};

use error::{BenchCompareError, Result};
use table::{disagreements, largest_difference, Row, J_TOLERANCE};

/// Arguments of `cargo xtask bench-compare`.
#[derive(clap::Args)]
pub struct Args {
    /// Smoke run: the fewest Python repetitions (3 of the paper's study, 1 of
    /// the beam's) with no minimum time, and criterion with `--warm-up-time 1
    /// --measurement-time 2`.
    #[arg(long)]
    quick: bool,
    /// Which studies to compare.
    #[arg(long, value_enum, default_value_t = Which::All)]
    study: Which,
    /// The Python 3 (3.11 or later) that creates the venv when it is missing.
    #[arg(long, default_value = "python3")]
    python: PathBuf,
    /// The venv; default: target/reference-venv in the workspace.
    #[arg(long)]
    venv: Option<PathBuf>,
}

/// The `--study` choices.
#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
enum Which {
    /// Both studies.
    All,
    /// The paper's 2-mass chain.
    Paper,
    /// The 20-element cantilever.
    Beam,
}

/// One study compared across the implementations.
#[derive(Debug, Clone, Copy)]
struct Case {
    /// Its name in messages (`the paper's study`).
    name: &'static str,
    /// The first line of its table.
    title: &'static str,
    /// The study config (single-actuator, exhaustive).
    config: &'static str,
    /// The timing script in `scripts/bench/`.
    script: &'static str,
    /// The criterion bench id in `benches/study.rs` (also its folder under
    /// `target/criterion`).
    bench: &'static str,
    /// `--min-reps` and `--min-time` (s) of the script: normal, then quick.
    python_reps: [(&'static str, &'static str); 2],
}

/// The paper's study (Singhal, Sharma & Mangal).
const PAPER: Case = Case {
    name: "the paper's study",
    title: "the paper's study (3 placements, each ZOH + DLQR + 10 000-sample closed loop)",
    config: PAPER_CONFIG,
    script: "paper_study.py",
    bench: "paper_study",
    python_reps: [("20", "2"), ("3", "0")],
};

/// The cantilever with one patch; benches/study.rs embeds the same file.
const BEAM: Case = Case {
    name: "the beam study",
    title: "the beam study (20-element cantilever, 12 states, 20 outputs; 20 placements, \
            each ZOH + DLQR + 10 000-sample closed loop)",
    config: include_str!("../../../docs/examples/cantilever-one-patch.json"),
    script: "beam_study.py",
    bench: "beam_study",
    // One Python study takes 0.5–1 s.
    python_reps: [("3", "5"), ("1", "0")],
};

impl Which {
    /// The studies chosen, in the order they run.
    fn cases(self) -> Vec<Case> {
        match self {
            Which::All => vec![PAPER, BEAM],
            Which::Paper => vec![PAPER],
            Which::Beam => vec![BEAM],
        }
    }
}

/// Runs the comparison and maps failures to exit status 1.
pub fn run(args: &Args) -> ExitCode {
    match execute(args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// The workspace root: xtask lives one level below it.
fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).to_path_buf()
}

/// Every step; `Ok(false)` when all ran but the implementations disagree on
/// some study.
fn execute(args: &Args) -> Result<bool> {
    let root = workspace_root();
    let venv = args
        .venv
        .clone()
        .unwrap_or_else(|| root.join("target").join("reference-venv"));
    let python = venv::prepare(&args.python, &venv, &root)?;
    let mut agree = true;
    for case in args.study.cases() {
        agree &= compare(&case, &python, &root, args.quick)?;
    }
    Ok(agree)
}

/// One study in all implementations; `Ok(false)` when they disagree.
fn compare(case: &Case, python: &Path, root: &Path, quick: bool) -> Result<bool> {
    let (locations, quell_j, quell_best) = quell_costs(case)?;
    let python_rows = python::run(case, python, root, quick, &locations)?;

    let started = SystemTime::now();
    let quell_ns = criterion::run(case, root, quick, started)?;

    let mut rows = vec![Row {
        name: "quell".to_string(),
        median_ns: quell_ns,
        measured: "criterion median".to_string(),
        j: quell_j,
        best: quell_best,
    }];
    rows.extend(python_rows);
    print!("{}", table::render(case.title, &rows, &locations));
    let problems = disagreements(&rows, &locations);
    if problems.is_empty() {
        println!(
            "{}: J agrees across all implementations to {J_TOLERANCE:e} relative \
             (largest difference {:.1e}); best location {quell_best} in all",
            case.name,
            largest_difference(&rows)
        );
        Ok(true)
    } else {
        eprintln!(
            "error: {}: the implementations disagree on J (tolerance {J_TOLERANCE:e} relative):",
            case.name
        );
        for p in problems {
            eprintln!("  {p}");
        }
        Ok(false)
    }
}

/// quell's J per single-actuator location of a study, ascending by
/// location, and the best location.
fn quell_costs(case: &Case) -> Result<(Vec<usize>, Vec<f64>, usize)> {
    let fail = |detail: String| BenchCompareError::Study {
        case: case.name,
        detail,
    };
    let study = Study::from_json(case.config).map_err(|e| fail(e.to_string()))?;
    let results = study.run(None).map_err(|e| fail(e.to_string()))?;
    let mut pairs = Vec::new();
    for e in &results.evaluated {
        let [location] = e.locations[..] else {
            return Err(fail(format!(
                "placement {:?} is not a single location",
                e.locations
            )));
        };
        let Some(cost) = e.cost else {
            return Err(fail(format!(
                "location {location} is infeasible: {}",
                e.error.as_deref().unwrap_or("no reason given")
            )));
        };
        pairs.push((location, cost));
    }
    pairs.sort_by_key(|&(l, _)| l);
    let best = match &results.best {
        Some(b) => match b.locations[..] {
            [l] => l,
            _ => return Err(fail(format!("best placement {:?}", b.locations))),
        },
        None => return Err(fail("no feasible placement".to_string())),
    };
    Ok((
        pairs.iter().map(|&(l, _)| l).collect(),
        pairs.iter().map(|&(_, c)| c).collect(),
        best,
    ))
}

#[cfg(test)]
mod tests {
    use serde_json::Value;

    use super::*;
    use table::relative;

    #[test]
    fn quell_finds_the_papers_costs() {
        let (locations, j, best) = quell_costs(&PAPER).unwrap();
        assert_eq!(locations, vec![1, 2, 3]);
        assert_eq!(best, 3);
        for (got, want) in j.iter().zip([2.2392, 4.8963, 1.7075]) {
            assert!((got - want).abs() < 1e-4, "{got} vs {want}");
        }
    }

    #[test]
    fn quell_finds_the_beams_costs() {
        // SciPy's J of the same cantilever (scripts/reference/beams.py), for the
        // locations the fixture covers.
        let path = workspace_root().join("tests/fixtures/beams.json");
        let fixture: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let case = &fixture["cases"][0];
        assert_eq!(case["name"], "cantilever, one patch");
        assert_eq!(
            case["initial_states"][0],
            serde_json::from_str::<Value>(BEAM.config).unwrap()["simulation"]["initial_state"]
        );
        let (locations, j, best) = quell_costs(&BEAM).unwrap();
        assert_eq!(locations, (1..=20).collect::<Vec<_>>());
        let placements = case["placements"].as_array().unwrap();
        assert_eq!(placements.len(), 3);
        for p in placements {
            let l = p["locations"][0].as_u64().unwrap() as usize;
            let want = p["j"]["sum_abs_displacement"][0].as_f64().unwrap();
            assert!(
                relative(j[l - 1], want) < 1e-9,
                "J({l}) = {} vs {want}",
                j[l - 1]
            );
        }
        let least = j.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(j[best - 1], least);
    }
}
