//! The timing scripts of `scripts/bench/`: python-control and SciPy run on
//! one thread, their JSON on stdout read into table rows.

use std::path::Path;
use std::process::{Command, Stdio};

use serde_json::Value;

use super::error::{BenchCompareError, Result};
use super::table::Row;
use super::Case;

/// Runs the case's script in `scripts/bench/` and returns its two rows.
pub(super) fn run(
    case: &Case,
    python: &Path,
    root: &Path,
    quick: bool,
    locations: &[usize],
) -> Result<Vec<Row>> {
    let script = root.join("scripts").join("bench").join(case.script);
    if let Err(source) = std::fs::metadata(&script) {
        return Err(BenchCompareError::Read {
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
        .map_err(|source| BenchCompareError::Spawn {
            program: python.display().to_string(),
            purpose: "the venv's Python",
            hint: "delete the venv to have it rebuilt".into(),
            source,
        })?;
    if !out.status.success() {
        return Err(BenchCompareError::Failed {
            step: format!("`{} {}`", python.display(), script.display()),
            status: out.status,
            hint: String::new(),
        });
    }
    parse_python(&String::from_utf8_lossy(&out.stdout), locations).map_err(|e| match e {
        BenchCompareError::Malformed { detail, .. } => BenchCompareError::Malformed {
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

fn malformed(detail: impl Into<String>) -> BenchCompareError {
    BenchCompareError::Malformed {
        what: "output of the timing script".into(),
        detail: detail.into(),
    }
}

/// The rows of a timing script's JSON, checked to cover `locations` in order.
fn parse_python(text: &str, locations: &[usize]) -> Result<Vec<Row>> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
