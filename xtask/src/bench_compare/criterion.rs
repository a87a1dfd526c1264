//! quell's time: the case's criterion bench, run through cargo, and the
//! median criterion writes to `estimates.json`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

use serde_json::Value;

use super::error::{BenchCompareError, Result};
use super::Case;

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
pub(super) fn run(case: &Case, root: &Path, quick: bool, started: SystemTime) -> Result<f64> {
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
        .map_err(|source| BenchCompareError::Spawn {
            program: PathBuf::from(&cargo).display().to_string(),
            purpose: "for the criterion bench",
            hint: "run through `cargo xtask bench-compare`".into(),
            source,
        })?;
    if !status.success() {
        return Err(BenchCompareError::Failed {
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
        .map_err(|source| BenchCompareError::Read {
            path: path.clone(),
            source,
        })?;
    if fresh < started {
        return Err(BenchCompareError::StaleEstimate { path });
    }
    let text = std::fs::read_to_string(&path).map_err(|source| BenchCompareError::Read {
        path: path.clone(),
        source,
    })?;
    parse_estimate(&text).map_err(|detail| BenchCompareError::Malformed {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_criterions_median() {
        let text = r#"{"mean": {"point_estimate": 126295.6},
            "median": {"confidence_interval": {"lower_bound": 1, "upper_bound": 2},
                       "point_estimate": 112954.5, "standard_error": 2496.8}}"#;
        assert_eq!(parse_estimate(text), Ok(112954.5));
        assert!(parse_estimate(r#"{"mean": {"point_estimate": 1}}"#).is_err());
        assert!(parse_estimate("{").is_err());
    }
}
