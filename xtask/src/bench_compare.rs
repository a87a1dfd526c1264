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

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, ExitStatus, Stdio};
use std::time::SystemTime;

use quell_study::{Study, PAPER_CONFIG};
use serde_json::Value;

/// Largest relative difference in J allowed between two implementations.
const J_TOLERANCE: f64 = 1e-6;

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
    config: include_str!("../../docs/examples/cantilever-one-patch.json"),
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

/// Why bench-compare failed.
#[derive(Debug)]
enum Error {
    /// A program could not be started at all.
    Spawn {
        program: String,
        purpose: &'static str,
        hint: String,
        source: io::Error,
    },
    /// A program ran and failed; its own output went to the terminal.
    Failed {
        step: String,
        status: ExitStatus,
        hint: String,
    },
    /// The interpreter is older than the pinned packages need.
    OldPython { python: String, version: String },
    /// A file the command needs is missing or unreadable.
    Read { path: PathBuf, source: io::Error },
    /// Criterion did not write a fresh estimate.
    StaleEstimate { path: PathBuf },
    /// Some output is not what was expected.
    Malformed { what: String, detail: String },
    /// quell's own study failed.
    Study { case: &'static str, detail: String },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Spawn {
                program,
                purpose,
                hint,
                source,
            } => write!(f, "cannot run `{program}` ({purpose}): {source}; {hint}"),
            Error::Failed { step, status, hint } => {
                write!(f, "{step} failed ({status}); see its output above")?;
                if !hint.is_empty() {
                    write!(f, "; {hint}")?;
                }
                Ok(())
            }
            Error::OldPython { python, version } => write!(
                f,
                "`{python}` is Python {version}, but the pinned numpy/scipy/control need \
                 Python 3.11 or later; pass --python PATH to a newer one"
            ),
            Error::Read { path, source } => write!(f, "cannot read {}: {source}", path.display()),
            Error::StaleEstimate { path } => write!(
                f,
                "criterion did not write a new {} (is CRITERION_HOME or CARGO_TARGET_DIR \
                 pointing elsewhere?)",
                path.display()
            ),
            Error::Malformed { what, detail } => write!(f, "unexpected {what}: {detail}"),
            Error::Study { case, detail } => write!(f, "quell: {case} failed: {detail}"),
        }
    }
}

impl std::error::Error for Error {}

/// One implementation's row of the table.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    /// `quell`, `python-control` or `scipy`.
    name: String,
    /// Median time of one study, ns.
    median_ns: f64,
    /// How the median was measured.
    measured: String,
    /// J per location of `locations`.
    j: Vec<f64>,
    /// The best location.
    best: usize,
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
fn execute(args: &Args) -> Result<bool, Error> {
    let root = workspace_root();
    let venv = args
        .venv
        .clone()
        .unwrap_or_else(|| root.join("target").join("reference-venv"));
    let python = prepare_venv(&args.python, &venv, &root)?;
    let mut agree = true;
    for case in args.study.cases() {
        agree &= compare(&case, &python, &root, args.quick)?;
    }
    Ok(agree)
}

/// One study in all implementations; `Ok(false)` when they disagree.
fn compare(case: &Case, python: &Path, root: &Path, quick: bool) -> Result<bool, Error> {
    let (locations, quell_j, quell_best) = quell_costs(case)?;
    let python_rows = run_python(case, python, root, quick, &locations)?;

    let started = SystemTime::now();
    let quell_ns = run_criterion(case, root, quick, started)?;

    let mut rows = vec![Row {
        name: "quell".to_string(),
        median_ns: quell_ns,
        measured: "criterion median".to_string(),
        j: quell_j,
        best: quell_best,
    }];
    rows.extend(python_rows);
    print!("{}", table(case.title, &rows, &locations));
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
fn quell_costs(case: &Case) -> Result<(Vec<usize>, Vec<f64>, usize), Error> {
    let fail = |detail: String| Error::Study {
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

/// The venv's interpreter.
fn venv_python(venv: &Path) -> PathBuf {
    if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    }
}

/// Creates the venv if it is missing and installs the pinned requirements;
/// returns the venv's interpreter.
fn prepare_venv(base_python: &Path, venv: &Path, root: &Path) -> Result<PathBuf, Error> {
    let requirements = root
        .join("scripts")
        .join("reference")
        .join("requirements.txt");
    if let Err(source) = std::fs::metadata(&requirements) {
        return Err(Error::Read {
            path: requirements,
            source,
        });
    }
    let python = venv_python(venv);
    if !python.exists() {
        check_python_version(base_python)?;
        eprintln!("bench-compare: creating venv at {}", venv.display());
        let status = Command::new(base_python)
            .arg("-m")
            .arg("venv")
            .arg(venv)
            .status()
            .map_err(|source| Error::Spawn {
                program: base_python.display().to_string(),
                purpose: "to create the venv",
                hint: "install Python 3.11+ with its venv module, or pass --python PATH".into(),
                source,
            })?;
        if !status.success() {
            return Err(Error::Failed {
                step: format!("`{} -m venv {}`", base_python.display(), venv.display()),
                status,
                hint: "on Debian/Ubuntu install the python3-venv package".into(),
            });
        }
    }
    eprintln!(
        "bench-compare: pip install -r {} (the first run downloads numpy, scipy, control)",
        requirements.display()
    );
    let status = Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .arg("-r")
        .arg(&requirements)
        .status()
        .map_err(|source| Error::Spawn {
            program: python.display().to_string(),
            purpose: "the venv's Python, for pip",
            hint: format!("delete {} to have it rebuilt", venv.display()),
            source,
        })?;
    if !status.success() {
        return Err(Error::Failed {
            step: "pip install".into(),
            status,
            hint: format!(
                "check the network or the package index; delete {} to rebuild the venv",
                venv.display()
            ),
        });
    }
    Ok(python)
}

/// Fails unless `python` runs and is 3.11 or later.
fn check_python_version(python: &Path) -> Result<(), Error> {
    let out = Command::new(python)
        .args([
            "-c",
            "import sys; print('%d.%d' % sys.version_info[:2]); sys.exit(sys.version_info < (3, 11))",
        ])
        .stderr(Stdio::inherit())
        .output()
        .map_err(|source| Error::Spawn {
            program: python.display().to_string(),
            purpose: "to create the venv",
            hint: "install Python 3.11+ or pass --python PATH".into(),
            source,
        })?;
    let version = String::from_utf8_lossy(&out.stdout).trim().to_string();
    match out.status.code() {
        Some(0) => Ok(()),
        Some(1) if !version.is_empty() => Err(Error::OldPython {
            python: python.display().to_string(),
            version,
        }),
        _ => Err(Error::Failed {
            step: format!("`{}` (version check)", python.display()),
            status: out.status,
            hint: "pass --python PATH to a working Python 3.11+".into(),
        }),
    }
}

/// Runs the case's script in `scripts/bench/` and returns its two rows.
fn run_python(
    case: &Case,
    python: &Path,
    root: &Path,
    quick: bool,
    locations: &[usize],
) -> Result<Vec<Row>, Error> {
    let script = root.join("scripts").join("bench").join(case.script);
    if let Err(source) = std::fs::metadata(&script) {
        return Err(Error::Read {
            path: script,
            source,
        });
    }
    let (reps, seconds) = case.python_reps[usize::from(quick)];
    eprintln!(
        "bench-compare: {}: timing python-control and SciPy (at least {reps} studies and \
         {seconds} s each)",
        case.name
    );
    let out = Command::new(python)
        .arg(&script)
        .args(["--min-reps", reps, "--min-time", seconds])
        .envs(single_thread_blas())
        .current_dir(root)
        .stderr(Stdio::inherit())
        .output()
        .map_err(|source| Error::Spawn {
            program: python.display().to_string(),
            purpose: "the venv's Python",
            hint: "delete the venv to have it rebuilt".into(),
            source,
        })?;
    if !out.status.success() {
        return Err(Error::Failed {
            step: format!("`{} {}`", python.display(), script.display()),
            status: out.status,
            hint: String::new(),
        });
    }
    parse_python(&String::from_utf8_lossy(&out.stdout), locations).map_err(|e| match e {
        Error::Malformed { detail, .. } => Error::Malformed {
            what: format!("output of {}", case.script),
            detail,
        },
        other => other,
    })
}

/// One thread for every BLAS numpy may be built with.
fn single_thread_blas() -> [(&'static str, &'static str); 3] {
    [
        ("OPENBLAS_NUM_THREADS", "1"),
        ("OMP_NUM_THREADS", "1"),
        ("MKL_NUM_THREADS", "1"),
    ]
}

fn malformed(detail: impl Into<String>) -> Error {
    Error::Malformed {
        what: "output of the timing script".into(),
        detail: detail.into(),
    }
}

/// The rows of a timing script's JSON, checked to cover `locations` in order.
fn parse_python(text: &str, locations: &[usize]) -> Result<Vec<Row>, Error> {
    let v: Value = serde_json::from_str(text).map_err(|e| malformed(e.to_string()))?;
    let versions: Vec<String> = ["python", "numpy", "scipy", "control"]
        .iter()
        .map(|k| format!("{k} {}", v[*k].as_str().unwrap_or("?")))
        .collect();
    let versions = versions.join(", ");
    let Some(items) = v["implementations"].as_array() else {
        return Err(malformed("no `implementations` array"));
    };
    let mut rows = Vec::new();
    for item in items {
        let name = item["name"]
            .as_str()
            .ok_or_else(|| malformed("an implementation without a `name`"))?
            .to_string();
        let field = |k: &str| {
            item[k]
                .as_f64()
                .ok_or_else(|| malformed(format!("{name}: `{k}` is not a number")))
        };
        let median_us = field("median_us")?;
        let reps = field("reps")?;
        let best = field("best")?;
        let locs: Option<Vec<usize>> = item["locations"].as_array().and_then(|a| {
            a.iter()
                .map(|x| x.as_u64().and_then(|u| usize::try_from(u).ok()))
                .collect()
        });
        if locs.as_deref() != Some(locations) {
            return Err(malformed(format!(
                "{name}: locations {} instead of {locations:?}",
                item["locations"]
            )));
        }
        let j: Option<Vec<f64>> = item["j"]
            .as_array()
            .and_then(|a| a.iter().map(Value::as_f64).collect());
        let Some(j) = j.filter(|j| j.len() == locations.len()) else {
            return Err(malformed(format!(
                "{name}: `j` is not {} numbers",
                locations.len()
            )));
        };
        rows.push(Row {
            name,
            median_ns: median_us * 1e3,
            measured: format!("median of {reps} (perf_counter; {versions})"),
            j,
            best: best as usize,
        });
    }
    if rows.is_empty() {
        return Err(malformed("no implementations"));
    }
    Ok(rows)
}

/// Where criterion writes its estimates, as criterion itself decides it.
fn criterion_home(root: &Path) -> PathBuf {
    if let Some(home) = std::env::var_os("CRITERION_HOME") {
        return PathBuf::from(home);
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(|t| root.join(t))
        .unwrap_or_else(|| root.join("target"));
    target.join("criterion")
}

/// Runs the case's criterion bench and returns its median, ns.
fn run_criterion(case: &Case, root: &Path, quick: bool, started: SystemTime) -> Result<f64, Error> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(&cargo);
    // --exact: `beam_study` alone, not `beam_study_2of40/…` too.
    let bench_args = [
        "bench", "-p", "quell", "--bench", "study", "--", "--exact", case.bench,
    ];
    cmd.args(bench_args);
    if quick {
        cmd.args(["--warm-up-time", "1", "--measurement-time", "2"]);
    }
    let shown = format!("`cargo {}`", bench_args.join(" "));
    eprintln!("bench-compare: {shown}");
    let status = cmd
        .env("RAYON_NUM_THREADS", "1")
        .current_dir(root)
        .status()
        .map_err(|source| Error::Spawn {
            program: PathBuf::from(&cargo).display().to_string(),
            purpose: "for the criterion bench",
            hint: "run through `cargo xtask bench-compare`".into(),
            source,
        })?;
    if !status.success() {
        return Err(Error::Failed {
            step: shown,
            status,
            hint: String::new(),
        });
    }
    let path = criterion_home(root)
        .join(case.bench)
        .join("new")
        .join("estimates.json");
    let fresh = std::fs::metadata(&path)
        .and_then(|m| m.modified())
        .map_err(|source| Error::Read {
            path: path.clone(),
            source,
        })?;
    if fresh < started {
        return Err(Error::StaleEstimate { path });
    }
    let text = std::fs::read_to_string(&path).map_err(|source| Error::Read {
        path: path.clone(),
        source,
    })?;
    parse_estimate(&text).map_err(|detail| Error::Malformed {
        what: path.display().to_string(),
        detail,
    })
}

/// `median.point_estimate` (ns) of criterion's estimates.json.
fn parse_estimate(text: &str) -> Result<f64, String> {
    let v: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    match v["median"]["point_estimate"].as_f64() {
        Some(ns) if ns.is_finite() && ns > 0.0 => Ok(ns),
        _ => Err("no positive `median.point_estimate`".into()),
    }
}

/// A duration in ns with a readable unit.
fn human(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.2} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.1} µs", ns / 1e3)
    } else {
        format!("{ns:.0} ns")
    }
}

/// A ratio to quell's time.
fn ratio(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.0}×")
    } else {
        format!("{x:.2}×")
    }
}

/// The tables: time and best location per implementation, then J per
/// location (one column per implementation); `rows[0]` is quell.
fn table(title: &str, rows: &[Row], locations: &[usize]) -> String {
    let base = rows.first().map_or(f64::NAN, |r| r.median_ns);
    let mut s = format!("\n{title}, one thread\n");
    s.push_str(&format!(
        "{:<16} {:>12} {:>9}  best\n",
        "implementation", "median/study", "vs quell"
    ));
    for r in rows {
        s.push_str(&format!(
            "{:<16} {:>12} {:>9}  {:>4}\n",
            r.name,
            human(r.median_ns),
            ratio(r.median_ns / base),
            r.best
        ));
    }
    s.push('\n');
    s.push_str(&format!("{:<8}", "J"));
    for r in rows {
        s.push_str(&format!("  {:>16}", r.name));
    }
    s.push('\n');
    for (i, l) in locations.iter().enumerate() {
        s.push_str(&format!("{:<8}", format!("J({l})")));
        for r in rows {
            match r.j.get(i) {
                Some(j) => s.push_str(&format!("  {j:>16.10}")),
                None => s.push_str(&format!("  {:>16}", "—")),
            }
        }
        s.push('\n');
    }
    s.push('\n');
    for r in rows {
        s.push_str(&format!("{}: {}\n", r.name, r.measured));
    }
    s
}

/// |a − b| / max(|a|, |b|), 0 when both are 0.
fn relative(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale == 0.0 {
        0.0
    } else {
        (a - b).abs() / scale
    }
}

/// The largest relative difference in J of any row to `rows[0]`.
fn largest_difference(rows: &[Row]) -> f64 {
    let Some((base, rest)) = rows.split_first() else {
        return 0.0;
    };
    rest.iter()
        .flat_map(|r| r.j.iter().zip(&base.j).map(|(&a, &b)| relative(a, b)))
        .fold(0.0, f64::max)
}

/// Every disagreement of a row with `rows[0]` (quell): J beyond the tolerance
/// (or not finite), or another best location.
fn disagreements(rows: &[Row], locations: &[usize]) -> Vec<String> {
    let Some((base, rest)) = rows.split_first() else {
        return vec!["no implementations".into()];
    };
    let mut out = Vec::new();
    for r in rest {
        if r.j.len() != base.j.len() {
            out.push(format!(
                "{}: {} values of J, {} has {}",
                r.name,
                r.j.len(),
                base.name,
                base.j.len()
            ));
            continue;
        }
        for (i, (&a, &b)) in r.j.iter().zip(&base.j).enumerate() {
            let d = relative(a, b);
            if d.is_nan() || d > J_TOLERANCE {
                out.push(format!(
                    "{}: J({}) = {a:.12} but {} has {b:.12} (relative difference {d:.2e})",
                    r.name,
                    locations.get(i).map_or(i + 1, |&l| l),
                    base.name
                ));
            }
        }
        if r.best != base.best {
            out.push(format!(
                "{}: best location {} but {} has {}",
                r.name, r.best, base.name, base.best
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(name: &str, j: Vec<f64>, best: usize) -> Row {
        Row {
            name: name.into(),
            median_ns: 1e5,
            measured: String::new(),
            j,
            best,
        }
    }

    #[test]
    fn parses_the_scripts_json() {
        let text = r#"{"python": "3.11.7", "numpy": "2.4.6", "scipy": "1.17.1", "control": "0.10.2",
            "implementations": [
              {"name": "python-control", "reps": 20, "median_us": 47000.5, "min_us": 40000,
               "locations": [1, 2, 3], "j": [2.2391, 4.8963, 1.7075], "best": 3},
              {"name": "scipy", "reps": 21, "median_us": 250000, "min_us": 240000,
               "locations": [1, 2, 3], "j": [2.2391, 4.8963, 1.7075], "best": 3}]}"#;
        let rows = parse_python(text, &[1, 2, 3]).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].name, "python-control");
        assert!((rows[0].median_ns - 47_000_500.0).abs() < 1e-6);
        assert_eq!(rows[1].best, 3);
        assert!(rows[1].measured.contains("median of 21"));
        assert!(rows[1].measured.contains("scipy 1.17.1"));
    }

    #[test]
    fn rejects_malformed_json() {
        assert!(parse_python("not json", &[1, 2, 3]).is_err());
        assert!(parse_python(r#"{"implementations": []}"#, &[1, 2, 3]).is_err());
        let wrong_locations = r#"{"implementations": [{"name": "x", "reps": 1, "median_us": 1,
            "locations": [1, 2], "j": [1, 2], "best": 1}]}"#;
        let e = parse_python(wrong_locations, &[1, 2, 3]).unwrap_err();
        assert!(e.to_string().contains("locations"), "{e}");
        let short_j = r#"{"implementations": [{"name": "x", "reps": 1, "median_us": 1,
            "locations": [1, 2, 3], "j": [1, 2], "best": 1}]}"#;
        assert!(parse_python(short_j, &[1, 2, 3]).is_err());
    }

    #[test]
    fn reads_criterions_median() {
        let text = r#"{"mean": {"point_estimate": 126295.6},
            "median": {"confidence_interval": {"lower_bound": 1, "upper_bound": 2},
                       "point_estimate": 112954.5, "standard_error": 2496.8}}"#;
        assert_eq!(parse_estimate(text), Ok(112954.5));
        assert!(parse_estimate(r#"{"mean": {"point_estimate": 1}}"#).is_err());
        assert!(parse_estimate("{").is_err());
    }

    #[test]
    fn agreement_and_disagreement() {
        let quell = row("quell", vec![2.2391521236, 4.896266299, 1.707476002], 3);
        let close = row(
            "scipy",
            vec![2.2391521236 * (1.0 + 1e-9), 4.896266299, 1.707476002],
            3,
        );
        assert!(disagreements(&[quell.clone(), close.clone()], &[1, 2, 3]).is_empty());
        assert!(largest_difference(&[quell.clone(), close]) < 2e-9);

        let far = row(
            "python-control",
            vec![2.2391521236 * (1.0 + 1e-5), 4.896266299, f64::NAN],
            2,
        );
        let problems = disagreements(&[quell, far], &[1, 2, 3]);
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert!(problems[0].contains("J(1)"));
        assert!(problems[1].contains("J(3)"));
        assert!(problems[2].contains("best location 2"));
    }

    #[test]
    fn table_has_ratios_and_units() {
        let mut quell = row("quell", vec![2.2, 4.9, 1.7], 3);
        quell.median_ns = 100_000.0;
        let mut pc = row("python-control", vec![2.2, 4.9, 1.7], 3);
        pc.median_ns = 47_000_000.0;
        let t = table("the paper's study", &[quell, pc], &[1, 2, 3]);
        assert!(t.contains("100.0 µs"), "{t}");
        assert!(t.contains("47.00 ms"), "{t}");
        assert!(t.contains("470×"), "{t}");
        assert!(t.contains("1.00×"), "{t}");
        assert!(t.contains("J(3)"), "{t}");
        assert!(t.starts_with("\nthe paper's study, one thread\n"), "{t}");
        // J(2) of both implementations on one line.
        let line = t.lines().find(|l| l.starts_with("J(2)")).unwrap();
        assert_eq!(line.matches("4.9000000000").count(), 2, "{t}");
    }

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

    #[test]
    fn missing_python_is_a_clear_error() {
        let e = check_python_version(Path::new("/nonexistent/python3")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("cannot run `/nonexistent/python3`"), "{msg}");
        assert!(msg.contains("--python"), "{msg}");
    }
}
