//! The reader: what exporters write is accepted, and every refusal names the
//! right line.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: a failure stops the test

use std::path::Path;

use quell_mtx::{parse, read, Field, Format, MatrixMarket, MtxError, Symmetry};

fn mm(text: &str) -> Result<MatrixMarket, MtxError> {
    parse(text, Path::new("K.mtx"))
}

/// The error of `text`, checked to sit at `line` and to say `needle`.
fn refused(text: &str, line: Option<usize>, needle: &str) -> MtxError {
    let err = match mm(text) {
        Ok(m) => panic!("accepted {text:?} as {m:?}"),
        Err(e) => e,
    };
    assert_eq!(err.line, line, "{err}");
    assert!(err.message.contains(needle), "{err:?} lacks {needle:?}");
    err
}

fn dense(m: &MatrixMarket) -> Vec<Vec<f64>> {
    let a = m.to_dense();
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)]).collect())
        .collect()
}

const GENERAL: &str = "%%MatrixMarket matrix coordinate real general\n";
const SYMMETRIC: &str = "%%MatrixMarket matrix coordinate real symmetric\n";

// ---------------------------------------------------------------- accepted

#[test]
fn exporter_quirks_are_read() {
    // BOM, mixed-case keywords, CRLF, tabs, padding, comments and blank
    // lines between everything, Fortran exponents.
    let text = "\u{feff}%%matrixmarket MATRIX Coordinate REAL General\r\n\
                % exported by an FE code\r\n\
                \r\n\
                \t 2   3   4 \r\n\
                %% a comment that looks like a banner\r\n\
                1 1 1.5D+03\r\n\
                \r\n\
                  2\t3  -2.5d-1  \r\n\
                % another\r\n\
                1 3 1.25-300\r\n\
                2 1 +7E0\r\n\
                \r\n";
    let m = mm(text).unwrap();
    assert_eq!((m.nrows, m.ncols), (2, 3));
    assert_eq!(
        (m.format, m.field, m.symmetry),
        (Format::Coordinate, Field::Real, Symmetry::General)
    );
    let lines: Vec<usize> = m.entries.iter().map(|e| e.line).collect();
    assert_eq!(lines, [6, 8, 10, 11]);
    assert_eq!(m.entries[1].row, 1);
    assert_eq!(m.entries[1].col, 2);
    assert_eq!(
        dense(&m),
        [vec![1500.0, 0.0, 1.25e-300], vec![7.0, 0.0, -0.25]]
    );
}

#[test]
fn duplicates_are_summed() {
    let m = mm(&format!(
        "{GENERAL}2 2 4\n1 2 1.5\n2 2 1\n1 2 2.25\n2 1 -1\n"
    ))
    .unwrap();
    assert_eq!(m.entries.len(), 4);
    assert_eq!(dense(&m), [vec![0.0, 3.75], vec![-1.0, 1.0]]);
    let s = m.to_sparse().unwrap();
    assert_eq!(s.compute_nnz(), 3);
    assert_eq!(s.to_dense(), m.to_dense());
}

#[test]
fn symmetric_lower_triangle_is_mirrored() {
    let m = mm(&format!(
        "{SYMMETRIC}3 3 4\n1 1 4\n3 1 -1\n2 2 5\n3 2 0.5\n"
    ))
    .unwrap();
    assert_eq!(m.symmetry, Symmetry::Symmetric);
    assert_eq!(m.entries.len(), 4, "entries are kept as stored");
    let want = [
        vec![4.0, 0.0, -1.0],
        vec![0.0, 5.0, 0.5],
        vec![-1.0, 0.5, 0.0],
    ];
    assert_eq!(dense(&m), want);
    let s = m.to_sparse().unwrap();
    assert_eq!(s.compute_nnz(), 6, "full storage: both triangles");
    assert_eq!(s.to_dense(), m.to_dense());
}

#[test]
fn symmetric_all_upper_triangle_is_accepted() {
    // Some exporters write the upper triangle; all off-diagonal entries are
    // above the diagonal, so it is unambiguous.
    let lower = mm(&format!(
        "{SYMMETRIC}3 3 4\n1 1 4\n3 1 -1\n2 2 5\n3 2 0.5\n"
    ))
    .unwrap();
    let upper = mm(&format!(
        "{SYMMETRIC}3 3 4\n1 1 4\n1 3 -1\n2 2 5\n2 3 0.5\n"
    ))
    .unwrap();
    assert_eq!(upper.to_dense(), lower.to_dense());
    assert_eq!(upper.to_sparse().unwrap().to_dense(), lower.to_dense());
}

#[test]
fn symmetric_file_with_both_triangles_names_the_line() {
    let text = format!("{SYMMETRIC}3 3 4\n1 1 4\n3 1 -1\n% c\n2 2 5\n2 3 0.5\n");
    let err = refused(&text, Some(7), "above the diagonal");
    assert!(err.message.contains("(3, 1) on line 4"), "{err}");
    // The first off-diagonal entry decides: upper first, lower later.
    refused(
        &format!("{SYMMETRIC}3 3 2\n1 3 -1\n3 2 0.5\n"),
        Some(4),
        "below the diagonal",
    );
}

#[test]
fn array_general_is_column_major() {
    let text = "%%MatrixMarket matrix array real general\n% c\n2 3\n1\n2\n\n3\n4\n% c\n5\n6\n";
    let m = mm(text).unwrap();
    assert_eq!(m.format, Format::Array);
    assert_eq!(dense(&m), [vec![1.0, 3.0, 5.0], vec![2.0, 4.0, 6.0]]);
    let lines: Vec<usize> = m.entries.iter().map(|e| e.line).collect();
    assert_eq!(lines, [4, 5, 7, 8, 10, 11]);
}

#[test]
fn array_symmetric_is_packed_lower_column_major() {
    // a11 a21 a31 a22 a32 a33
    let text = "%%MatrixMarket matrix array real symmetric\n3 3\n1\n2\n3\n4\n5\n6\n";
    let m = mm(text).unwrap();
    assert_eq!(
        dense(&m),
        [
            vec![1.0, 2.0, 3.0],
            vec![2.0, 4.0, 5.0],
            vec![3.0, 5.0, 6.0]
        ]
    );
    assert_eq!(m.to_sparse().unwrap().to_dense(), m.to_dense());
}

#[test]
fn integer_field_is_read_as_f64() {
    let m =
        mm("%%MatrixMarket matrix coordinate integer general\n2 2 2\n1 1 -7\n2 2 +12\n").unwrap();
    assert_eq!(m.field, Field::Integer);
    assert_eq!(dense(&m), [vec![-7.0, 0.0], vec![0.0, 12.0]]);
    refused(
        "%%MatrixMarket matrix array integer general\n1 1\n1.5\n",
        Some(3),
        "not an integer",
    );
    refused(
        "%%MatrixMarket matrix array integer general\n1 1\nseven\n",
        Some(3),
        "not a number",
    );
}

#[test]
fn empty_matrix_reads() {
    let m = mm(&format!("{GENERAL}3 2 0\n")).unwrap();
    assert!(m.entries.is_empty());
    assert_eq!(m.to_sparse().unwrap().compute_nnz(), 0);
    assert_eq!(dense(&m), vec![vec![0.0; 2]; 3]);
}

// ---------------------------------------------------------------- refused

#[test]
fn missing_file_reports_the_os_error() {
    let err = read(Path::new("/nonexistent-quell-dir/M.mtx")).unwrap_err();
    assert_eq!(err.line, None);
    assert!(err.message.contains("cannot read"), "{err}");
    let os = std::io::Error::from(std::io::ErrorKind::NotFound).to_string();
    assert!(err
        .to_string()
        .starts_with("/nonexistent-quell-dir/M.mtx: "));
    assert!(
        err.message.contains("No such file") || err.message.contains(&os),
        "{err}"
    );
}

#[test]
fn display_has_path_and_line() {
    let err = mm(&format!("{GENERAL}2 2 1\n1 1 x\n")).unwrap_err();
    assert_eq!(err.to_string(), "K.mtx:3: value `x` is not a number");
    let err = mm("").unwrap_err();
    assert!(
        err.to_string().starts_with("K.mtx: the file is empty"),
        "{err}"
    );
}

#[test]
fn empty_file() {
    refused("", None, "empty");
    refused(" \r\n\n\t\n", None, "empty");
    refused("\u{feff}", None, "empty");
}

#[test]
fn missing_or_malformed_banner() {
    refused("3 3 1\n1 1 1\n", Some(1), "not a Matrix Market file");
    refused(
        "% comment first\n%%MatrixMarket matrix coordinate real general\n",
        Some(1),
        "first line must be",
    );
    refused(
        "%MatrixMarket matrix coordinate real general\n",
        Some(1),
        "not a Matrix Market file",
    );
    refused(
        "%%MatrixMarket matrix coordinate real\n1 1 0\n",
        Some(1),
        "malformed banner",
    );
    refused(
        "%%MatrixMarket matrix coordinate real general extra\n1 1 0\n",
        Some(1),
        "malformed banner",
    );
}

#[test]
fn unsupported_banner_words() {
    let cases = [
        ("vector coordinate real general", "object `vector`"),
        ("tensor coordinate real general", "unknown object `tensor`"),
        ("matrix sparse real general", "unknown format `sparse`"),
        (
            "matrix coordinate complex general",
            "field `complex` is not supported",
        ),
        (
            "matrix coordinate pattern general",
            "field `pattern` is not supported",
        ),
        ("matrix coordinate double general", "unknown field `double`"),
        (
            "matrix coordinate real skew-symmetric",
            "symmetry `skew-symmetric` is not supported",
        ),
        (
            "matrix coordinate real Hermitian",
            "symmetry `hermitian` is not supported",
        ),
        (
            "matrix coordinate real diagonal",
            "unknown symmetry `diagonal`",
        ),
    ];
    for (words, needle) in cases {
        refused(&format!("%%MatrixMarket {words}\n1 1 0\n"), Some(1), needle);
    }
}

#[test]
fn missing_size_line() {
    refused(GENERAL, Some(1), "ends before the size line");
    refused(
        &format!("{GENERAL}% only comments\n\n"),
        Some(3),
        "ends before the size line",
    );
}

#[test]
fn malformed_size_line() {
    let cases = [
        (format!("{GENERAL}% c\n3 3\n"), "rows cols entries"),
        (format!("{GENERAL}% c\n3 x 2\n"), "malformed size line"),
        (format!("{GENERAL}% c\n3 3 -1\n"), "malformed size line"),
        (format!("{GENERAL}% c\n3 3 2 1\n"), "malformed size line"),
        (format!("{GENERAL}% c\n3.0 3 2\n"), "malformed size line"),
        (
            "%%MatrixMarket matrix array real general\n% c\n3 3 9\n".to_string(),
            "`rows cols` (2 non-negative integers) for a `array` file",
        ),
        (format!("{SYMMETRIC}% c\n3 4 2\n"), "must be square"),
        (
            "%%MatrixMarket matrix array real symmetric\n% c\n2 3\n".to_string(),
            "must be square",
        ),
        (
            "%%MatrixMarket matrix array real general\n% c\n18446744073709551615 2\n".to_string(),
            "too large",
        ),
    ];
    for (text, needle) in cases {
        refused(&text, Some(3), needle);
    }
}

#[test]
fn too_few_entries_name_where_the_data_ended() {
    let text = format!("{GENERAL}3 3 3\n1 1 1\n% c\n2 2 1\n% trailing comment\n\n");
    let err = refused(&text, Some(5), "after 2 of the 3 entries");
    assert!(err.message.contains("(line 2)"), "{err}");
    // No entry at all: the data ended at the size line.
    refused(
        &format!("{GENERAL}% c\n3 3 1\n\n"),
        Some(3),
        "after 0 of the 1",
    );
    refused(
        "%%MatrixMarket matrix array real symmetric\n2 2\n1\n2\n",
        Some(4),
        "after 2 of the 3",
    );
}

#[test]
fn too_many_entries_name_the_extra_line() {
    let text = format!("{GENERAL}3 3 1\n1 1 1\n% c\n\n2 2 1\n3 3 1\n");
    let err = refused(&text, Some(6), "one entry too many");
    assert!(err.message.contains("(line 2) declares 1 entries"), "{err}");
    refused(
        "%%MatrixMarket matrix array real general\n1 2\n1\n2\n3\n",
        Some(5),
        "one entry too many",
    );
}

#[test]
fn index_out_of_range_names_index_and_size() {
    let base = format!("{GENERAL}3 2 2\n1 1 1\n");
    let err = refused(
        &format!("{base}4 1 1\n"),
        Some(4),
        "row index 4 is out of range",
    );
    assert!(err.message.contains("3×2"), "{err}");
    refused(
        &format!("{base}1 3 1\n"),
        Some(4),
        "column index 3 is out of range",
    );
    refused(
        &format!("{base}0 1 1\n"),
        Some(4),
        "row index 0 is out of range",
    );
    refused(
        &format!("{base}1 -1 1\n"),
        Some(4),
        "column index `-1` is not a positive",
    );
    refused(
        &format!("{base}1.0 1 1\n"),
        Some(4),
        "row index `1.0` is not a positive",
    );
}

#[test]
fn entry_with_wrong_word_count() {
    let base = format!("{GENERAL}3 3 2\n1 1 1\n");
    refused(&format!("{base}2 2\n"), Some(4), "found 2 words");
    refused(&format!("{base}2 2 1 0\n"), Some(4), "found 4 words");
    refused(
        "%%MatrixMarket matrix array real general\n1 2\n1\n2 3\n",
        Some(4),
        "one value per line",
    );
}

#[test]
fn non_numbers_and_non_finite_values() {
    let base = format!("{GENERAL}3 3 2\n1 1 1\n% c\n");
    let cases = [
        ("abc", "is not a number"),
        ("1.5.3", "is not a number"),
        ("1,5", "is not a number"),
        ("nan", "is NaN"),
        ("NaN", "is NaN"),
        ("inf", "is infinite"),
        ("-Infinity", "is infinite"),
        ("1e400", "is infinite"),
        ("1D400", "is infinite"),
    ];
    for (value, needle) in cases {
        refused(&format!("{base}2 2 {value}\n"), Some(5), needle);
    }
    refused(
        "%%MatrixMarket matrix array real general\n2 1\n1\n-inf\n",
        Some(4),
        "is infinite",
    );
}

// ---------------------------------------------------------------- asymmetry

#[test]
fn asymmetry_finds_the_first_differing_pair_with_its_line() {
    let text = format!("{GENERAL}3 3 6\n1 1 4\n2 1 -1\n1 2 -1\n% c\n3 2 0.5\n2 3 0.75\n3 3 1\n");
    let m = mm(&text).unwrap();
    let a = m.asymmetry(1e-12).unwrap();
    assert_eq!((a.row, a.col, a.a_ij, a.a_ji, a.line), (2, 1, 0.5, 0.75, 7));
    assert_eq!(a.to_string(), "a(3, 2) = 0.5 but a(2, 3) = 0.75");
    // |0.5 − 0.75| = 0.25 = 0.0625·max|a|: below a 0.1 tolerance, above 0.05.
    assert!(m.asymmetry(0.1).is_none());
    assert!(m.asymmetry(0.05).is_some());
}

#[test]
fn asymmetry_counts_a_missing_mirror_as_zero() {
    let m = mm(&format!("{GENERAL}2 2 3\n1 1 1\n2 2 1\n2 1 1e-3\n")).unwrap();
    let a = m.asymmetry(1e-6).unwrap();
    assert_eq!((a.row, a.col, a.a_ij, a.a_ji, a.line), (1, 0, 1e-3, 0.0, 5));
}

#[test]
fn asymmetry_sums_duplicates_first() {
    // a12 = 1 + 1 = 2 = a21: symmetric once summed.
    let m = mm(&format!("{GENERAL}2 2 3\n1 2 1\n2 1 2\n1 2 1\n")).unwrap();
    assert!(m.asymmetry(0.0).is_none());
}

#[test]
fn asymmetry_of_symmetric_general_and_symmetric_files() {
    let general = mm(&format!("{GENERAL}2 2 4\n1 1 2\n2 1 -1\n1 2 -1\n2 2 2\n")).unwrap();
    assert!(general.asymmetry(0.0).is_none());
    let symmetric = mm(&format!("{SYMMETRIC}2 2 2\n1 1 2\n2 1 -1\n")).unwrap();
    assert!(symmetric.asymmetry(0.0).is_none());
    let zero = mm(&format!("{GENERAL}2 2 1\n1 2 0\n")).unwrap();
    assert!(zero.asymmetry(0.0).is_none());
}

#[test]
fn asymmetry_of_a_non_square_matrix_pads_with_zeros() {
    let m = mm(&format!("{GENERAL}2 3 2\n1 1 1\n1 3 2\n")).unwrap();
    let a = m.asymmetry(0.0).unwrap();
    assert_eq!((a.row, a.col, a.a_ji, a.line), (0, 2, 0.0, 4));
}

#[test]
fn to_sparse_refuses_a_hand_built_entry_outside_the_matrix() {
    let mut m = mm(&format!("{GENERAL}2 2 1\n1 1 1\n")).unwrap();
    m.entries.push(quell_mtx::Entry {
        row: 2,
        col: 0,
        value: 1.0,
        line: 9,
    });
    let err = m.to_sparse().unwrap_err();
    assert_eq!(err.line, Some(9));
    assert!(err.message.contains("(3, 1) lies outside the 2×2"), "{err}");
}
