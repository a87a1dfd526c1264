use std::io;
use std::path::PathBuf;
use std::process::ExitStatus;

use thiserror::Error;

/// Why `cargo xtask bench-compare` failed.
#[derive(Debug, Error)]
pub enum BenchCompareError {
    /// A program could not be started at all.
    #[error("cannot run `{program}` ({purpose}): {source}; {hint}")]
    Spawn {
        /// The program, as it was invoked.
        program: String,
        /// What it was run for.
        purpose: &'static str,
        /// What to do about it.
        hint: String,
        /// Why it could not start.
        source: io::Error,
    },
    /// A program ran and failed; its own output went to the terminal.
    #[error("{step} failed ({status}); see its output above{}", then(hint))]
    Failed {
        /// The command line, or the step's name.
        step: String,
        /// Its exit status.
        status: ExitStatus,
        /// What to do about it; empty when there is nothing to add.
        hint: String,
    },
    /// The interpreter is older than the pinned packages need.
    #[error(
        "`{python}` is Python {version}, but the pinned numpy/scipy/control need \
         Python 3.11 or later; pass --python PATH to a newer one"
    )]
    OldPython {
        /// The interpreter given with `--python`.
        python: String,
        /// Its `major.minor`.
        version: String,
    },
    /// A file the command needs is missing or unreadable.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why it could not be read.
        source: io::Error,
    },
    /// Criterion did not write a fresh estimate.
    #[error(
        "criterion did not write a new {} (is CRITERION_HOME or CARGO_TARGET_DIR \
         pointing elsewhere?)",
        path.display()
    )]
    StaleEstimate {
        /// The estimates.json that is older than the run.
        path: PathBuf,
    },
    /// Some output is not what was expected.
    #[error("unexpected {what}: {detail}")]
    Malformed {
        /// Whose output: a script's, or a file's path.
        what: String,
        /// What is wrong with it.
        detail: String,
    },
    /// quell's own study failed.
    #[error("quell: {case} failed: {detail}")]
    Study {
        /// The study (`the paper's study`).
        case: &'static str,
        /// What failed.
        detail: String,
    },
}

/// `; hint`, or nothing for an empty hint.
fn then(hint: &str) -> String {
    if hint.is_empty() {
        String::new()
    } else {
        format!("; {hint}")
    }
}

/// Result alias of bench-compare.
pub type Result<T, E = BenchCompareError> = std::result::Result<T, E>;
