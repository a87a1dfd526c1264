//! Matrix Market files as FE software writes them: the `M.mtx`, `K.mtx`,
//! `C.mtx` (n×n, symmetric) and `F.mtx` (n×L influence) a user gives quell,
//! and the ones `export-model` writes back.
//!
//! The format (NIST, Boisvert, Pozo & Remington 1996) is a banner
//!
//! ```text
//! %%MatrixMarket matrix <coordinate|array> <real|integer> <general|symmetric>
//! ```
//!
//! then `%` comment lines, a size line (`rows cols entries` for
//! `coordinate`, `rows cols` for `array`) and the data: one `i j a_ij` per
//! line with 1-based indices for `coordinate`, one value per line in
//! column-major order for `array`. A `symmetric` file stores one triangle:
//! `coordinate` the lower one (i ≥ j) in any order, `array` the packed
//! lower triangle column by column (a₁₁ … aₙ₁, a₂₂ … aₙ₂, …, aₙₙ).
//!
//! What is accepted beyond the letter of the spec, because exporters write it
//! (ANSYS, Abaqus, Nastran, SciPy's `mmwrite`, MATLAB's `mmwrite.m`):
//!
//! * keywords in any case, a UTF-8 byte-order mark, Windows line endings,
//!   leading and trailing blanks, tabs, blank and `%` lines anywhere after
//!   the banner;
//! * Fortran numbers: `1.5D+03`, `1.5d3` and the letterless three-digit
//!   exponent `1.5-300`;
//! * duplicate `coordinate` entries, which are summed (as SciPy and MATLAB do);
//! * a `symmetric` `coordinate` file whose off-diagonal entries are *all*
//!   above the diagonal (some exporters write the upper triangle). A file
//!   with entries on both sides is refused, naming the line, because it
//!   cannot be told apart from a general matrix mislabelled `symmetric`
//!   (whose entries would be counted twice).
//!
//! What is refused, with the file, the line and the reason ([`MtxError`]):
//! `complex` and `pattern` fields, `skew-symmetric` and `hermitian`
//! symmetry, `vector` objects, NaN and ±∞ (the spec allows the text
//! `nan`/`inf`; quell's matrices must be finite), a wrong entry count, an
//! index out of range.
//!
//! Written files are full precision (the shortest decimal that reads back to
//! the same `f64`), 1-based, with the banner and a `%` line naming quell, and
//! appear atomically (a temporary file in the same folder, then renamed).
//!
//! Conventions: [`Entry`] indices are 0-based, file indices 1-based, line
//! numbers 1-based lines of the file.

mod error;
mod matrix;
mod read;
mod write;

use std::fmt;
use std::path::PathBuf;

pub use error::{MtxError, Result};
pub use faer::sparse::{SparseColMat, SparseColMatRef};
pub use faer::{Mat, MatRef};
pub use matrix::Asymmetric;
pub use read::{parse, read};
pub use write::{write_array, write_coordinate, write_sparse};

/// The `field` word of the banner: what kind of number each value is.
///
/// `complex` and `pattern` exist in the spec but are refused when read
/// (quell's matrices are real and need their values), so they have no
/// variant here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// `real`: floating-point values (what quell writes).
    Real,
    /// `integer`: whole-number values, held as `f64` once read.
    Integer,
}

/// The `symmetry` word of the banner: which entries the file stores.
///
/// `skew-symmetric` and `hermitian` exist in the spec but are refused when
/// read, so they have no variant here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Symmetry {
    /// `general`: every entry is stored.
    General,
    /// `symmetric`: a_ij = a_ji, and only one triangle is stored (the lower,
    /// i ≥ j, by the spec; see the crate documentation for upper-triangle
    /// files).
    Symmetric,
}

/// The `format` word of the banner: how the data is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// `coordinate`: sparse, one `i j a_ij` per line, in any order.
    Coordinate,
    /// `array`: dense, one value per line, column-major (the packed lower
    /// triangle for `symmetric`).
    Array,
}

/// One value as stored in the file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// 0-based row index.
    pub row: usize,
    /// 0-based column index.
    pub col: usize,
    /// The value, finite.
    pub value: f64,
    /// The 1-based line of the file that holds it.
    pub line: usize,
}

/// A Matrix Market file as read: its header and its entries exactly as
/// stored (one triangle of a `symmetric` file, duplicates kept), so that
/// every later complaint can name a line. [`MatrixMarket::to_dense`] and
/// [`MatrixMarket::to_sparse`] give the full matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixMarket {
    /// Number of rows.
    pub nrows: usize,
    /// Number of columns.
    pub ncols: usize,
    /// How the data was laid out.
    pub format: Format,
    /// What kind of number the file declared.
    pub field: Field,
    /// Which entries the file stores.
    pub symmetry: Symmetry,
    /// The entries as stored in the file, in file order: 0-based row and
    /// column, value, 1-based line number of the file. For `array` files
    /// every position is listed, zeros included.
    pub entries: Vec<Entry>,
    /// The file, for messages.
    pub path: PathBuf,
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Field::Real => "real",
            Field::Integer => "integer",
        })
    }
}

impl fmt::Display for Symmetry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Symmetry::General => "general",
            Symmetry::Symmetric => "symmetric",
        })
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Coordinate => "coordinate",
            Format::Array => "array",
        })
    }
}
