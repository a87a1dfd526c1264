//! Sparse-matrix and column helpers of the solver and the iteration: Y = A X,
//! dot products, checks, norms, the shifted pencil K − σM.

use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Accum, MatMut, MatRef, Par};

use crate::{LinalgError, Result};

/// Y = A X for sparse A and dense X.
pub(super) fn spmm(a: SparseColMatRef<'_, usize, f64>, x: MatRef<'_, f64>, y: MatMut<'_, f64>) {
    sparse_dense_matmul(y, Accum::Replace, a, x, 1.0, Par::Seq);
}

/// ‖a‖₂ as √(aᵀa): the vectors here are far from overflow, and faer's
/// scaled norm costs a tenth of the whole iteration.
pub(super) fn norm2(a: faer::ColRef<'_, f64>) -> f64 {
    dot(a, a).sqrt()
}

pub(super) fn dot(a: faer::ColRef<'_, f64>, b: faer::ColRef<'_, f64>) -> f64 {
    a.iter().zip(b.iter()).map(|(x, y)| x * y).sum()
}

/// Entries of column j of A as (row, value).
fn col_entries(
    a: SparseColMatRef<'_, usize, f64>,
    j: usize,
) -> impl Iterator<Item = (usize, f64)> + '_ {
    a.row_idx_of_col(j).zip(a.val_of_col(j).iter().copied())
}

pub(super) fn check_finite(a: SparseColMatRef<'_, usize, f64>, what: &'static str) -> Result<()> {
    for j in 0..a.ncols() {
        if let Some((row, _)) = col_entries(a, j).find(|(_, v)| !v.is_finite()) {
            return Err(LinalgError::NonFinite { what, row, col: j });
        }
    }
    Ok(())
}

pub(super) fn diagonal(a: SparseColMatRef<'_, usize, f64>) -> Vec<f64> {
    let mut d = vec![0.0; a.nrows()];
    for j in 0..a.ncols() {
        for (i, v) in col_entries(a, j) {
            if i == j {
                d[j] += v;
            }
        }
    }
    d
}

/// ‖A‖₁ = maxⱼ Σᵢ |aᵢⱼ|.
pub(super) fn norm_1(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| col_entries(a, j).map(|(_, v)| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The lower triangle of K − σM.
pub(super) fn shifted_lower(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    sigma: f64,
) -> Result<SparseColMat<usize, f64>> {
    let mut t = Vec::with_capacity(k.compute_nnz() / 2 + m.compute_nnz() / 2 + k.ncols());
    for j in 0..k.ncols() {
        for (i, v) in col_entries(k, j).filter(|&(i, _)| i >= j) {
            t.push(Triplet::new(i, j, v));
        }
        for (i, v) in col_entries(m, j).filter(|&(i, _)| i >= j) {
            t.push(Triplet::new(i, j, -sigma * v));
        }
    }
    SparseColMat::try_new_from_triplets(k.nrows(), k.ncols(), &t)
        .map_err(|_| LinalgError::OutOfMemory { what: "K − σM" })
}
