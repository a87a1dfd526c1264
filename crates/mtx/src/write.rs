//! The writers: full precision, 1-based, atomic.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use faer::sparse::SparseColMatRef;
use faer::MatRef;

use crate::{Field, Format, MtxError, Result, Symmetry};

/// The comment line under the banner of every file quell writes.
const WRITTEN_BY: &str = concat!(
    "% written by quell (quell-mtx ",
    env!("CARGO_PKG_VERSION"),
    ")"
);

/// Writes the dense `a` as a `coordinate real` file, leaving out exact
/// zeros (±0).
///
/// With `symmetric`, writes a `symmetric` file of the lower triangle
/// (i ≥ j) and does not read the upper one: the caller vouches that `a` is
/// symmetric (quell's plant checks that with a tolerance; mirror the lower
/// triangle first if the upper one differs). Entries go column by column,
/// rows ascending within a column.
///
/// # Errors
/// [`MtxError`] if `symmetric` and `a` is not square, if `a` holds NaN or
/// ±∞ (the reader would refuse the file), or if the file cannot be written;
/// then nothing is left at `path` (an existing file stays as it was).
pub fn write_coordinate(path: &Path, a: MatRef<'_, f64>, symmetric: bool) -> Result<()> {
    let (nrows, ncols) = (a.nrows(), a.ncols());
    check_square(path, nrows, ncols, symmetric)?;
    let entries = || {
        (0..ncols).flat_map(move |j| {
            let first = if symmetric { j } else { 0 };
            (first..nrows).map(move |i| (i, j, a[(i, j)]))
        })
    };
    check_finite(path, entries())?;
    let nonzero = || entries().filter(|&(_, _, v)| v != 0.0);
    write_entries(path, nrows, ncols, symmetric, nonzero().count(), nonzero())
}

/// Writes the sparse `a` as a `coordinate real` file, one line per stored
/// entry (explicit zeros included, so the structure reads back the same).
///
/// With `symmetric`, writes a `symmetric` file of the stored entries with
/// i ≥ j and skips the others: the caller vouches that `a` is symmetric
/// and stores both triangles (full storage, as
/// [`crate::MatrixMarket::to_sparse`] gives) or the lower one. Entries go
/// column by column, in the order stored.
///
/// # Errors
/// As [`write_coordinate`].
pub fn write_sparse(
    path: &Path,
    a: SparseColMatRef<'_, usize, f64>,
    symmetric: bool,
) -> Result<()> {
    let (nrows, ncols) = (a.nrows(), a.ncols());
    check_square(path, nrows, ncols, symmetric)?;
    let symbolic = a.symbolic();
    let entries = || {
        (0..ncols).flat_map(move |j| {
            symbolic
                .row_idx_of_col_raw(j)
                .iter()
                .zip(a.val_of_col(j))
                .map(move |(&i, &v)| (i, j, v))
                .filter(move |&(i, _, _)| !symmetric || i >= j)
        })
    };
    check_finite(path, entries())?;
    write_entries(path, nrows, ncols, symmetric, entries().count(), entries())
}

/// Writes the dense `a` as an `array real general` file: every value, zeros
/// included, one per line, column-major.
///
/// # Errors
/// As [`write_coordinate`] (NaN or ±∞, or a failed write).
pub fn write_array(path: &Path, a: MatRef<'_, f64>) -> Result<()> {
    let (nrows, ncols) = (a.nrows(), a.ncols());
    let values = || (0..ncols).flat_map(move |j| (0..nrows).map(move |i| (i, j, a[(i, j)])));
    check_finite(path, values())?;
    write_atomic(path, |w| {
        banner(w, Format::Array, Symmetry::General)?;
        writeln!(w, "{nrows} {ncols}")?;
        for (_, _, v) in values() {
            writeln!(w, "{v:e}")?;
        }
        Ok(())
    })
}

fn check_square(path: &Path, nrows: usize, ncols: usize, symmetric: bool) -> Result<()> {
    if symmetric && nrows != ncols {
        return Err(MtxError::file(
            path,
            format!("cannot write a {nrows}×{ncols} matrix as symmetric: it is not square"),
        ));
    }
    Ok(())
}

fn check_finite(path: &Path, mut entries: impl Iterator<Item = (usize, usize, f64)>) -> Result<()> {
    match entries.find(|&(_, _, v)| !v.is_finite()) {
        Some((i, j, v)) => Err(MtxError::file(
            path,
            format!(
                "cannot write entry ({}, {}) = {v}: Matrix Market files quell reads must be finite",
                i + 1,
                j + 1
            ),
        )),
        None => Ok(()),
    }
}

fn banner(w: &mut impl Write, format: Format, symmetry: Symmetry) -> io::Result<()> {
    writeln!(
        w,
        "%%MatrixMarket matrix {format} {} {symmetry}",
        Field::Real
    )?;
    writeln!(w, "{WRITTEN_BY}")
}

/// The `coordinate` file of `count` entries (0-based, written 1-based).
fn write_entries(
    path: &Path,
    nrows: usize,
    ncols: usize,
    symmetric: bool,
    count: usize,
    entries: impl Iterator<Item = (usize, usize, f64)>,
) -> Result<()> {
    let symmetry = if symmetric {
        Symmetry::Symmetric
    } else {
        Symmetry::General
    };
    write_atomic(path, |w| {
        banner(w, Format::Coordinate, symmetry)?;
        writeln!(w, "{nrows} {ncols} {count}")?;
        for (i, j, v) in entries {
            // `{:e}` is the shortest decimal that reads back to the same f64.
            writeln!(w, "{} {} {v:e}", i + 1, j + 1)?;
        }
        Ok(())
    })
}

/// Distinguishes the temporary files of one process's concurrent writes.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes through `body` into a temporary file beside `path`, synced, then
/// renamed over `path`; on any failure the temporary file is removed, so
/// `path` is either the complete new file or what it was before.
fn write_atomic(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> Result<()> {
    let fail = |what: &str, e: io::Error| MtxError::file(path, format!("cannot {what}: {e}"));
    let name = path
        .file_name()
        .ok_or_else(|| MtxError::file(path, "cannot write: the path names no file"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let temp: PathBuf = dir.join(format!(
        ".{}.{}-{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&temp)
        .map_err(|e| fail(&format!("create {}", temp.display()), e))?;
    let written = (|| {
        let mut w = BufWriter::new(file);
        body(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    let result = written
        .map_err(|e| fail("write", e))
        .and_then(|()| fs::rename(&temp, path).map_err(|e| fail("rename the temporary file", e)));
    if result.is_err() {
        // Best effort: the error already reported is the one that matters.
        let _ = fs::remove_file(&temp);
    }
    result
}
