//! Sparse-matrix and column helpers of the solver and the iteration: Y = A X,
//! dot products, checks, norms, the shifted pencil K − σM.

use faer::reborrow::ReborrowMut;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{MatMut, MatRef};

use crate::{LinalgError, Result};

/// Y = A X for sparse *symmetric* A (full storage) and dense X.
///
/// Row i of Y is column i of A (= row i, by symmetry) times X, gathered over
/// up to [`GATHER`] columns of X at once from a row-major copy: one pass
/// over A for every [`GATHER`] columns, where faer's column-by-column
/// scatter makes one a column (20 passes over the 9 M entries of a
/// 250 000-DOF plate's K for 20 Ritz vectors; docs/performance.md).
pub(super) fn spmm(a: SparseColMatRef<'_, usize, f64>, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
    debug_assert!(a.nrows() == a.ncols() && x.nrows() == a.ncols());
    let mut c0 = 0;
    while c0 < x.ncols() {
        let w = (x.ncols() - c0).min(GATHER);
        let (xs, ys) = (x.subcols(c0, w), y.rb_mut().subcols_mut(c0, w));
        match w {
            1 => gather::<1>(a, xs, ys),
            2 => gather::<2>(a, xs, ys),
            3 | 4 => gather::<4>(a, xs, ys),
            _ => gather::<GATHER>(a, xs, ys),
        }
        c0 += w;
    }
}

/// Columns of X a pass of [`spmm`] over A serves: a row of the packed copy
/// is one 64-byte cache line.
const GATHER: usize = 8;

/// Y = A X for the w ≤ W columns of X, A symmetric: X packed row-major with
/// W lanes (zero-padded), each row of Y accumulated in registers.
fn gather<const W: usize>(
    a: SparseColMatRef<'_, usize, f64>,
    x: MatRef<'_, f64>,
    mut y: MatMut<'_, f64>,
) {
    let (n, w) = (x.nrows(), x.ncols());
    let mut packed = vec![0.0; n * W];
    for c in 0..w {
        for (i, v) in x.col(c).iter().enumerate() {
            packed[i * W + c] = *v;
        }
    }
    for i in 0..a.ncols() {
        let mut acc = [0.0; W];
        for (&j, &v) in a.row_idx_of_col_raw(i).iter().zip(a.val_of_col(i)) {
            let row = &packed[j * W..j * W + W];
            for l in 0..W {
                acc[l] += v * row[l];
            }
        }
        for c in 0..w {
            y[(i, c)] = acc[c];
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::linalg::matmul::sparse_dense_matmul;
    use faer::{Accum, Mat, Par};

    #[test]
    fn gathered_products_match_faers() {
        // A symmetric pattern with empty columns, a dense row and repeated
        // values; every width from 1 to 19 (each kernel, tails of 8).
        let n = 37;
        let mut t = Vec::new();
        for j in 0..n {
            if j % 7 == 3 {
                continue;
            }
            t.push(Triplet::new(j, j, 2.0 + j as f64));
            for i in (j + 1..n).filter(|i| (i * 5 + j * 3) % 11 == 0 || *i == n - 1) {
                let v = ((i * j) % 13) as f64 - 6.5;
                t.push(Triplet::new(i, j, v));
                t.push(Triplet::new(j, i, v));
            }
        }
        let a = SparseColMat::try_new_from_triplets(n, n, &t).unwrap();
        for w in 1..20 {
            let x = Mat::from_fn(n, w, |i, c| ((i * 7 + c * 3) % 17) as f64 / 17.0 - 0.4);
            let mut want = Mat::zeros(n, w);
            sparse_dense_matmul(
                want.as_mut(),
                Accum::Replace,
                a.as_ref(),
                x.as_ref(),
                1.0,
                Par::Seq,
            );
            let mut got = Mat::from_fn(n, w, |_, _| f64::NAN);
            spmm(a.as_ref(), x.as_ref(), got.as_mut());
            for c in 0..w {
                for i in 0..n {
                    let (g, e) = (got[(i, c)], want[(i, c)]);
                    assert!(
                        (g - e).abs() <= 1e-13 * (1.0 + e.abs()),
                        "w {w} ({i}, {c}): {g} vs {e}"
                    );
                }
            }
        }
    }
}
