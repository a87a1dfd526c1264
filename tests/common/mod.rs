//! Helpers shared by the reference-fixture integration tests: loading the JSON
//! fixtures written by `scripts/reference/generate.py` and comparing matrices.
//!
//! Every test binary includes this module but uses only part of it.
#![allow(dead_code)]

use std::path::PathBuf;

use quell::linalg::{norm_1, norm_fro, Mat, MatRef};
use serde::de::DeserializeOwned;
use serde::Deserialize;

/// A matrix as the fixtures store it: a list of rows.
pub type Rows = Vec<Vec<f64>>;

/// The versions that produced a fixture (checked to be present, printed on failure).
#[derive(Debug, Deserialize)]
pub struct Generator {
    pub numpy: String,
    pub scipy: String,
    pub control: String,
}

/// Reads and parses `tests/fixtures/<name>`.
pub fn load<T: DeserializeOwned>(name: &str) -> T {
    let path: PathBuf = [env!("CARGO_MANIFEST_DIR"), "tests", "fixtures", name]
        .iter()
        .collect();
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read {}: {e}; regenerate with `bash scripts/reference/run.sh`",
            path.display()
        )
    });
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("cannot parse {}: {e}", path.display()))
}

/// A faer matrix from fixture rows (all rows must have the same length).
pub fn to_mat(rows: &Rows) -> Mat<f64> {
    let r = rows.len();
    let c = rows.first().map_or(0, Vec::len);
    assert!(
        rows.iter().all(|row| row.len() == c),
        "ragged fixture matrix"
    );
    Mat::from_fn(r, c, |i, j| rows[i][j])
}

/// ‖ours − reference‖₁ / ‖reference‖₁ (induced 1-norm); shapes must agree.
pub fn rel_err_1(ours: MatRef<'_, f64>, reference: MatRef<'_, f64>) -> f64 {
    rel_err(ours, reference, norm_1)
}

/// ‖ours − reference‖_F / ‖reference‖_F; shapes must agree.
pub fn rel_err_fro(ours: MatRef<'_, f64>, reference: MatRef<'_, f64>) -> f64 {
    rel_err(ours, reference, norm_fro)
}

/// ‖ours − reference‖ / ‖reference‖ in `norm`; shapes must agree.
fn rel_err(
    ours: MatRef<'_, f64>,
    reference: MatRef<'_, f64>,
    norm: fn(MatRef<'_, f64>) -> f64,
) -> f64 {
    assert_eq!(
        (ours.nrows(), ours.ncols()),
        (reference.nrows(), reference.ncols()),
        "shape mismatch"
    );
    let d = ours - reference;
    norm(d.as_ref()) / norm(reference).max(f64::MIN_POSITIVE)
}

/// |ours − reference| / |reference|.
pub fn rel_err_scalar(ours: f64, reference: f64) -> f64 {
    (ours - reference).abs() / reference.abs().max(f64::MIN_POSITIVE)
}

/// The largest error seen for one quantity, and where, for the summary line.
#[derive(Debug, Default)]
pub struct Worst {
    pub value: f64,
    pub at: String,
}

impl Worst {
    pub fn record(&mut self, value: f64, at: impl FnOnce() -> String) {
        if value > self.value || self.at.is_empty() {
            self.value = value;
            self.at = at();
        }
    }
}

/// `err ≤ tol`, false for a NaN error.
pub fn within(err: f64, tol: f64) -> bool {
    err <= tol
}
