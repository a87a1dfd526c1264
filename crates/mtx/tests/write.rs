//! The writers: every value reads back bit for bit, in the shape written,
//! and a refused or failed write leaves nothing behind.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: a failure stops the test

use std::fs;

use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use quell_mtx::{read, write_array, write_coordinate, write_sparse, Format, Symmetry};

/// Values that need all 17 significant digits, span the f64 range and
/// include exact zeros (which the coordinate writer drops).
fn awkward(i: usize, j: usize) -> f64 {
    match (i * 7 + j * 3) % 9 {
        0 => 0.0,
        1 => 1.0 / 3.0 + i as f64,
        2 => -(0.1 + 0.2) * 1e300,
        3 => std::f64::consts::PI * 1e-300,
        4 => 5e-324,
        5 => -1.7976931348623157e308,
        6 => -0.0,
        7 => (j as f64 + 1.0).sqrt(),
        _ => -2.5e-7 * (i + j) as f64,
    }
}

fn general(nrows: usize, ncols: usize) -> Mat<f64> {
    Mat::from_fn(nrows, ncols, awkward)
}

fn symmetric(n: usize) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| awkward(i.max(j), i.min(j)))
}

/// Bitwise equality, so -0.0 vs 0.0 and the last ulp count.
fn assert_bits_eq(got: &Mat<f64>, want: &Mat<f64>) {
    assert_eq!((got.nrows(), got.ncols()), (want.nrows(), want.ncols()));
    for j in 0..want.ncols() {
        for i in 0..want.nrows() {
            // A dropped -0.0 reads back as +0.0: equal as numbers.
            let (g, w) = (got[(i, j)], want[(i, j)]);
            assert!(
                g.to_bits() == w.to_bits() || (g == 0.0 && w == 0.0),
                "({i}, {j}): {g:e} vs {w:e}"
            );
        }
    }
}

fn nonzeros(a: &Mat<f64>, lower_only: bool) -> usize {
    (0..a.ncols())
        .map(|j| {
            let first = if lower_only { j } else { 0 };
            (first..a.nrows()).filter(|&i| a[(i, j)] != 0.0).count()
        })
        .sum()
}

#[test]
fn dense_general_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("F.mtx");
    let a = general(7, 4);
    write_coordinate(&path, a.as_ref(), false).unwrap();
    let m = read(&path).unwrap();
    assert_eq!(
        (m.format, m.symmetry),
        (Format::Coordinate, Symmetry::General)
    );
    assert_eq!(m.entries.len(), nonzeros(&a, false));
    assert_bits_eq(&m.to_dense(), &a);

    let text = fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("%%MatrixMarket matrix coordinate real general")
    );
    assert!(lines.next().unwrap().starts_with("% written by quell"));
    assert_eq!(
        lines.next(),
        Some(format!("7 4 {}", m.entries.len()).as_str())
    );
}

#[test]
fn dense_symmetric_round_trip_writes_the_lower_triangle() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("K.mtx");
    let a = symmetric(9);
    write_coordinate(&path, a.as_ref(), true).unwrap();
    let m = read(&path).unwrap();
    assert_eq!(m.symmetry, Symmetry::Symmetric);
    assert_eq!(m.entries.len(), nonzeros(&a, true));
    assert!(m.entries.iter().all(|e| e.row >= e.col));
    assert_bits_eq(&m.to_dense(), &a);
    assert_bits_eq(&m.to_sparse().unwrap().to_dense(), &a);
}

#[test]
fn array_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("F.mtx");
    let a = general(5, 3);
    write_array(&path, a.as_ref()).unwrap();
    let m = read(&path).unwrap();
    assert_eq!((m.format, m.symmetry), (Format::Array, Symmetry::General));
    assert_eq!(m.entries.len(), 15, "zeros included");
    // -0.0 survives an array file bit for bit.
    for (e, k) in m.entries.iter().zip(0..) {
        assert_eq!(e.value.to_bits(), a[(k % 5, k / 5)].to_bits());
    }
}

fn sparse_symmetric(n: usize) -> SparseColMat<usize, f64> {
    // A chain with a long-range coupling, both triangles, an explicit zero.
    let mut t = Vec::new();
    for i in 0..n {
        t.push(Triplet::new(i, i, 2.0 + awkward(i, i).abs().min(1e3)));
        for (d, v) in [(1, -1.0 / 3.0), (5, 0.0), (7, 1e-17 * i as f64)] {
            if i + d < n {
                t.push(Triplet::new(i + d, i, v));
                t.push(Triplet::new(i, i + d, v));
            }
        }
    }
    SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
}

#[test]
fn sparse_round_trip_general_and_symmetric() {
    let dir = tempfile::tempdir().unwrap();
    let a = sparse_symmetric(12);
    for symmetric in [false, true] {
        let path = dir.path().join(format!("K-{symmetric}.mtx"));
        write_sparse(&path, a.as_ref(), symmetric).unwrap();
        let m = read(&path).unwrap();
        let lower = (a.compute_nnz() + 12) / 2;
        assert_eq!(
            m.entries.len(),
            if symmetric { lower } else { a.compute_nnz() }
        );
        let b = m.to_sparse().unwrap();
        // Same structure (explicit zeros kept) and the same bits.
        assert_eq!(b.symbolic().col_ptr(), a.symbolic().col_ptr());
        assert_eq!(b.symbolic().row_idx(), a.symbolic().row_idx());
        let bits =
            |s: &SparseColMat<usize, f64>| s.val().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&b), bits(&a));
        assert!(m.asymmetry(0.0).is_none());
    }
}

#[test]
fn read_write_read_is_stable() {
    // A file as an exporter writes it, through quell and back.
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("in.mtx");
    fs::write(
        &src,
        "%%MatrixMarket matrix coordinate real symmetric\r\n3 3 4\r\n1 1 1.5D+03\r\n2 1 -2.5d-1\r\n2 2 1\r\n3 3 7\r\n",
    )
    .unwrap();
    let m = read(&src).unwrap();
    let out = dir.path().join("out.mtx");
    write_sparse(&out, m.to_sparse().unwrap().as_ref(), true).unwrap();
    let again = read(&out).unwrap();
    assert_eq!(again.to_dense(), m.to_dense());
    assert_eq!(again.entries.len(), 4);
}

#[test]
fn refused_writes_leave_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("K.mtx");
    fs::write(&path, "old").unwrap();

    let mut a = symmetric(4);
    a[(2, 1)] = f64::NAN;
    let err = write_coordinate(&path, a.as_ref(), false).unwrap_err();
    assert!(err.message.contains("(3, 2) = NaN"), "{err}");
    assert_eq!(err.line, None);
    let err = write_array(&path, a.as_ref()).unwrap_err();
    assert!(err.message.contains("must be finite"), "{err}");
    a[(2, 1)] = f64::INFINITY;
    assert!(write_coordinate(&path, a.as_ref(), true).is_err());

    let err = write_coordinate(&path, general(3, 2).as_ref(), true).unwrap_err();
    assert!(err.message.contains("3×2 matrix as symmetric"), "{err}");

    assert_eq!(fs::read_to_string(&path).unwrap(), "old");
    let names: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["K.mtx"], "no temporary file is left");
}

#[test]
fn failed_write_names_the_path_and_os_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing-dir").join("K.mtx");
    let err = write_array(&path, general(2, 2).as_ref()).unwrap_err();
    assert_eq!(err.path, path);
    assert!(err.message.contains("cannot create"), "{err}");
    assert!(!path.exists());
    assert!(!dir.path().join("missing-dir").exists());
}

#[test]
fn successful_write_replaces_and_leaves_no_temporary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("M.mtx");
    fs::write(&path, "old").unwrap();
    write_coordinate(&path, symmetric(3).as_ref(), true).unwrap();
    assert_bits_eq(&read(&path).unwrap().to_dense(), &symmetric(3));
    let names: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["M.mtx"]);
}
