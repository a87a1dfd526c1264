//! The full matrix from the stored entries, and the symmetry check.

use std::fmt;

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::Mat;

use crate::{Entry, MatrixMarket, MtxError, Result, Symmetry};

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
    /// triangles of a `symmetric` file), duplicates summed in file order,
    /// row indices sorted within each column; explicit zeros of the file are
    /// kept as stored entries. O(nnz + n) memory and time, plus sorting each
    /// column's rows.
    ///
    /// # Errors
    /// [`MtxError`] if an entry lies outside the matrix (only a hand-built
    /// value can hold one).
    pub fn to_sparse(&self) -> Result<SparseColMat<usize, f64>> {
        if let Some(e) = self
            .entries
            .iter()
            .find(|e| e.row >= self.nrows || e.col >= self.ncols)
        {
            return Err(MtxError::at(
                &self.path,
                e.line,
                format!(
                    "entry ({}, {}) lies outside the {}×{} matrix",
                    e.row + 1,
                    e.col + 1,
                    self.nrows,
                    self.ncols
                ),
            ));
        }
        let mirrored = self.symmetry == Symmetry::Symmetric;
        let csc = Compressed::new(self.nrows, self.ncols, &self.entries, mirrored);
        let symbolic = SymbolicSparseColMat::new_checked(
            self.nrows,
            self.ncols,
            csc.col_ptr,
            None,
            csc.row_idx,
        );
        Ok(SparseColMat::new(symbolic, csc.val))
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
    /// O(nnz log nnz) time at worst and O(nnz + n) memory: the summed entries
    /// are compressed by columns once and each mirror is found by binary
    /// search within its column, so a 20 000-DOF sparse `K` needs no dense
    /// n × n.
    ///
    /// # Panics
    /// As [`MatrixMarket::to_dense`].
    pub fn asymmetry(&self, tol: f64) -> Option<Asymmetric> {
        if self.symmetry == Symmetry::Symmetric {
            return None;
        }
        let csc = Compressed::new(self.nrows, self.ncols, &self.entries, false);
        let scale = csc.val.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let threshold = tol * scale;
        let at = |i: usize, j: usize| {
            if i >= self.nrows || j >= self.ncols {
                return 0.0; // outside a non-square matrix: its zero padding
            }
            let range = csc.col_ptr[j]..csc.col_ptr[j + 1];
            csc.row_idx[range.clone()]
                .binary_search(&i)
                .map_or(0.0, |k| csc.val[range.start + k])
        };
        self.entries.iter().find_map(|e| {
            let (a_ij, a_ji) = (at(e.row, e.col), at(e.col, e.row));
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

/// Compressed sparse columns: rows sorted within each column, duplicates
/// summed in the order given.
struct Compressed {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    val: Vec<f64>,
}

impl Compressed {
    /// From `entries`, all inside nrows × ncols, each off-diagonal one
    /// also mirrored to (col, row) if `mirrored`.
    ///
    /// A counting sort by column keeps the file order within each column,
    /// so a stable sort of each (short) column by row sums duplicates in
    /// file order: O(nnz + ncols) plus the per-column sorts, against the
    /// O(nnz log nnz) of one global sort.
    fn new(nrows: usize, ncols: usize, entries: &[Entry], mirrored: bool) -> Self {
        debug_assert!(entries.iter().all(|e| e.row < nrows && e.col < ncols));
        let mirror = |e: &Entry| mirrored && e.row != e.col;
        let mut start = vec![0usize; ncols + 1];
        for e in entries {
            start[e.col + 1] += 1;
            if mirror(e) {
                start[e.row + 1] += 1;
            }
        }
        for j in 0..ncols {
            start[j + 1] += start[j];
        }
        let nnz = start[ncols];
        let mut next = start.clone();
        let mut placed = vec![(0usize, 0.0f64); nnz];
        for e in entries {
            placed[next[e.col]] = (e.row, e.value);
            next[e.col] += 1;
            if mirror(e) {
                placed[next[e.row]] = (e.col, e.value);
                next[e.row] += 1;
            }
        }
        let mut col_ptr = Vec::with_capacity(ncols + 1);
        let mut row_idx = Vec::with_capacity(nnz);
        let mut val: Vec<f64> = Vec::with_capacity(nnz);
        col_ptr.push(0);
        for j in 0..ncols {
            let column = &mut placed[start[j]..start[j + 1]];
            column.sort_by_key(|&(i, _)| i);
            let first = row_idx.len();
            for &(i, v) in column.iter() {
                if row_idx.len() > first && row_idx.last() == Some(&i) {
                    if let Some(sum) = val.last_mut() {
                        *sum += v;
                    }
                } else {
                    row_idx.push(i);
                    val.push(v);
                }
            }
            col_ptr.push(row_idx.len());
        }
        Self {
            col_ptr,
            row_idx,
            val,
        }
    }
}
