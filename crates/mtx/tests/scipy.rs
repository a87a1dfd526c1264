//! Files exactly as `scipy.io.mmwrite` writes them (made by
//! `tests/fixtures/generate.py`), against the dense matrices SciPy wrote
//! beside them with `%.17g`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: a failure stops the test

use std::path::{Path, PathBuf};

use faer::Mat;
use quell_mtx::{read, write_sparse, Field, Format, MatrixMarket, Symmetry};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// `NAME.expected.txt`: rows of numbers, `#` header.
fn expected(name: &str) -> Mat<f64> {
    let text = std::fs::read_to_string(fixture(&format!("{name}.expected.txt"))).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Reads `NAME.mtx`, checks its header and that it is SciPy's matrix to the
/// last bit, densely and sparsely.
fn check(name: &str, format: Format, field: Field, symmetry: Symmetry) -> MatrixMarket {
    let m = read(&fixture(&format!("{name}.mtx"))).unwrap();
    assert_eq!(
        (m.format, m.field, m.symmetry),
        (format, field, symmetry),
        "{name}"
    );
    let want = expected(name);
    assert_eq!(m.to_dense(), want, "{name}");
    assert_eq!(m.to_sparse().unwrap().to_dense(), want, "{name}");
    m
}

#[test]
fn coordinate_symmetric_stiffness() {
    let m = check(
        "scipy_k_coordinate_symmetric",
        Format::Coordinate,
        Field::Real,
        Symmetry::Symmetric,
    );
    // SciPy writes the lower triangle: 6 diagonal + 5 sub-diagonal entries.
    assert_eq!(m.entries.len(), 11);
    assert_eq!(m.to_sparse().unwrap().compute_nnz(), 16);
    // The first entry follows the banner, SciPy's `%` line and the size line.
    assert_eq!(m.entries[0].line, 4);
}

#[test]
fn coordinate_general_influence_with_extreme_values() {
    let m = check(
        "scipy_f_coordinate_general",
        Format::Coordinate,
        Field::Real,
        Symmetry::General,
    );
    assert_eq!((m.nrows, m.ncols), (6, 3));
    assert!(m.asymmetry(0.0).is_some(), "6×3 is not symmetric");
}

#[test]
fn array_general_influence() {
    let m = check(
        "scipy_f_array_general",
        Format::Array,
        Field::Real,
        Symmetry::General,
    );
    assert_eq!(m.entries.len(), 12);
}

#[test]
fn array_symmetric_mass_is_packed_lower() {
    let m = check(
        "scipy_m_array_symmetric",
        Format::Array,
        Field::Real,
        Symmetry::Symmetric,
    );
    assert_eq!(m.entries.len(), 10, "n(n+1)/2 for n = 4");
}

#[test]
fn integer_general() {
    check(
        "scipy_integer_general",
        Format::Coordinate,
        Field::Integer,
        Symmetry::General,
    );
}

#[test]
fn scipy_files_round_trip_through_quell() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["scipy_k_coordinate_symmetric", "scipy_f_coordinate_general"] {
        let m = read(&fixture(&format!("{name}.mtx"))).unwrap();
        let symmetric = m.symmetry == Symmetry::Symmetric;
        let out = dir.path().join(format!("{name}.mtx"));
        write_sparse(&out, m.to_sparse().unwrap().as_ref(), symmetric).unwrap();
        let again = read(&out).unwrap();
        assert_eq!(again.symmetry, m.symmetry);
        assert_eq!(again.entries.len(), m.entries.len());
        assert_eq!(again.to_dense(), expected(name));
    }
}
