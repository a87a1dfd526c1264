//! The full matrix from the stored entries, and the symmetry check.

use std::fmt;

use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;

use crate::{MatrixMarket, MtxError, Result, Symmetry};

/// A pair of mirror entries that differ: a_ij ≠ a_ji beyond the tolerance
/// (see [`MatrixMarket::asymmetry`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asymmetric {
    /// 0-based row i of the entry named.
    pub row: usize,
    /// 0-based column j of the entry named.
    pub col: usize,
    /// a_ij, duplicates summed.
    pub a_ij: f64,
    /// a_ji, duplicates summed (0 if the file has no such entry).
    pub a_ji: f64,
    /// The 1-based line of the file that holds (i, j) (its first, if the
    /// file repeats it).
    pub line: usize,
}

impl fmt::Display for Asymmetric {
    /// `a(3, 1) = 2 but a(1, 3) = 2.5`, with the 1-based indices of the file.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a({i}, {j}) = {} but a({j}, {i}) = {}",
            self.a_ij,
            self.a_ji,
            i = self.row + 1,
            j = self.col + 1
        )
    }
}

impl MatrixMarket {
    /// The dense nrows × ncols matrix: a `symmetric` file's triangle
    /// mirrored (a_ji = a_ij), duplicate entries summed, the rest zero.
    ///
    /// Costs nrows·ncols memory: for `F` and small models; use
    /// [`MatrixMarket::to_sparse`] for large `K` and `M`.
    ///
    /// # Panics
    /// If an entry lies outside nrows × ncols, which [`crate::parse`] never
    /// lets through (only a hand-built value can hold one).
    pub fn to_dense(&self) -> Mat<f64> {
        let mut a = Mat::<f64>::zeros(self.nrows, self.ncols);
        for e in &self.entries {
            a[(e.row, e.col)] += e.value;
            if self.symmetry == Symmetry::Symmetric && e.row != e.col {
                a[(e.col, e.row)] += e.value;
            }
        }
        a
    }

    /// The sparse matrix in compressed columns with full storage (both
    /// triangles of a `symmetric` file), duplicates summed, row indices
    /// sorted within each column; explicit zeros of the file are kept as
    /// stored entries. O(nnz + n) memory and O(nnz log nnz) time.
    ///
    /// # Errors
    /// [`MtxError`] if an entry lies outside the matrix (only a hand-built
    /// value can hold one) or the indices overflow faer's index type.
    pub fn to_sparse(&self) -> Result<SparseColMat<usize, f64>> {
        let mirrored = self.symmetry == Symmetry::Symmetric;
        let mut triplets = Vec::with_capacity(if mirrored { 2 } else { 1 } * self.entries.len());
        for e in &self.entries {
            triplets.push(Triplet::new(e.row, e.col, e.value));
            if mirrored && e.row != e.col {
                triplets.push(Triplet::new(e.col, e.row, e.value));
            }
        }
        SparseColMat::try_new_from_triplets(self.nrows, self.ncols, &triplets).map_err(|e| {
            MtxError::file(
                &self.path,
                format!(
                    "cannot build the {}×{} sparse matrix: {e:?}",
                    self.nrows, self.ncols
                ),
            )
        })
    }

    /// The first entry, in file order, whose mirror differs:
    /// |a_ij − a_ji| > tol · max|a| (duplicates summed, a missing entry
    /// counting as 0), with the line that holds it; `None` if there is none.
    ///
    /// Always `None` for a `symmetric` file, which is symmetric by
    /// construction, and for an all-zero matrix. A non-square matrix is
    /// judged as if padded with zeros to square (callers that need a square
    /// matrix check the size first). `tol` is relative, ≥ 0 (0 asks for
    /// exact symmetry; a NaN `tol` finds nothing).
    ///
    /// O(nnz log nnz) time and O(nnz) memory: the summed entries are sorted
    /// once and each mirror is found by binary search, so a 20 000-DOF
    /// sparse `K` needs no dense n × n.
    pub fn asymmetry(&self, tol: f64) -> Option<Asymmetric> {
        if self.symmetry == Symmetry::Symmetric {
            return None;
        }
        // Stable sort: duplicates are summed in file order, as in `to_dense`.
        let mut sorted: Vec<((usize, usize), f64)> = self
            .entries
            .iter()
            .map(|e| ((e.row, e.col), e.value))
            .collect();
        sorted.sort_by_key(|&(key, _)| key);
        let mut summed: Vec<((usize, usize), f64)> = Vec::with_capacity(sorted.len());
        for (key, value) in sorted {
            match summed.last_mut() {
                Some((last, sum)) if *last == key => *sum += value,
                _ => summed.push((key, value)),
            }
        }
        let scale = summed.iter().fold(0.0_f64, |m, &(_, v)| m.max(v.abs()));
        let threshold = tol * scale;
        let at = |key: (usize, usize)| {
            summed
                .binary_search_by_key(&key, |&(k, _)| k)
                .map_or(0.0, |i| summed[i].1)
        };
        self.entries.iter().find_map(|e| {
            let (a_ij, a_ji) = (at((e.row, e.col)), at((e.col, e.row)));
            ((a_ij - a_ji).abs() > threshold).then_some(Asymmetric {
                row: e.row,
                col: e.col,
                a_ij,
                a_ji,
                line: e.line,
            })
        })
    }
}
