//! A 20 000-DOF sparse stiffness, the size quell's users bring: read,
//! converted to full storage and checked for symmetry without any dense
//! n × n (which would be 3.2 GB).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code: a failure stops the test

use std::fmt::Write;
use std::path::Path;

use quell_mtx::{parse, Symmetry};

const N: usize = 20_000;
/// Couplings of DOF j to j + d: near neighbours and three far blocks, as
/// an FE mesh numbered without bandwidth reduction gives; 20 per column
/// below the diagonal away from the end.
const OFFSETS: [usize; 20] = [
    1, 2, 3, 4, 5, 60, 61, 62, 63, 64, 3000, 3001, 3002, 3003, 3004, 9000, 9001, 9002, 9003, 9004,
];

/// The stiffness a_ij of the model (symmetric; 0 where not coupled).
fn a(i: usize, j: usize) -> f64 {
    let (lo, hi) = (i.min(j), i.max(j));
    if lo == hi {
        return 1e7 + lo as f64 / 3.0;
    }
    let d = hi - lo;
    if OFFSETS.contains(&d) {
        -1e5 / (d as f64) - (lo % 17) as f64 * 0.1
    } else {
        0.0
    }
}

/// The lower triangle (i ≥ j) in a scrambled order, as a file stores it.
fn lower_entries() -> Vec<(usize, usize)> {
    let e: Vec<(usize, usize)> = (0..N)
        .flat_map(|j| {
            std::iter::once((j, j)).chain(
                OFFSETS
                    .iter()
                    .filter(move |&&d| j + d < N)
                    .map(move |&d| (j + d, j)),
            )
        })
        .collect();
    // A stride coprime with the length visits every entry once, out of order.
    let len = e.len();
    let stride = (1..)
        .map(|k| 7919 * k + 1)
        .find(|s| gcd(*s, len) == 1)
        .unwrap_or(1);
    (0..len).map(|k| e[(k * stride) % len]).collect()
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

fn file(symmetry: &str, entries: &[(usize, usize)]) -> String {
    let mut text = format!(
        "%%MatrixMarket matrix coordinate real {symmetry}\n% 20 000 DOFs\n{N} {N} {}\n",
        entries.len()
    );
    for &(i, j) in entries {
        writeln!(text, "{} {} {:e}", i + 1, j + 1, a(i, j)).unwrap();
    }
    text
}

#[test]
fn symmetric_20000_dofs_to_full_sparse_storage() {
    let lower = lower_entries();
    let m = parse(&file("symmetric", &lower), Path::new("K.mtx")).unwrap();
    assert_eq!(m.symmetry, Symmetry::Symmetric);
    assert_eq!(m.entries.len(), lower.len());
    assert!(m.asymmetry(0.0).is_none());

    let k = m.to_sparse().unwrap();
    let off_diagonal: usize = OFFSETS.iter().map(|d| N - d).sum();
    assert_eq!(k.compute_nnz(), N + 2 * off_diagonal);
    // Every stored entry is the model's, rows sorted, none missing.
    let symbolic = k.symbolic();
    for j in 0..N {
        let rows = symbolic.row_idx_of_col_raw(j);
        assert!(rows.windows(2).all(|w| w[0] < w[1]), "column {j} sorted");
        let coupled = 1
            + OFFSETS.iter().filter(|&&d| j + d < N).count()
            + OFFSETS.iter().filter(|&&d| d <= j).count();
        assert_eq!(rows.len(), coupled, "column {j}");
        for (&i, &v) in rows.iter().zip(k.val_of_col(j)) {
            assert_eq!(v, a(i, j), "({i}, {j})");
        }
    }
}

#[test]
fn general_20000_dofs_asymmetry_is_found_without_dense_storage() {
    let lower = lower_entries();
    let mut full: Vec<(usize, usize)> = lower
        .iter()
        .flat_map(|&(i, j)| {
            let mirror = (i != j).then_some((j, i));
            std::iter::once((i, j)).chain(mirror)
        })
        .collect();
    let m = parse(&file("general", &full), Path::new("K.mtx")).unwrap();
    assert!(m.asymmetry(0.0).is_none());

    // Break one mirror pair: drop a_ji of an off-diagonal (i, j) deep in
    // the file; (i, j) is then the only entry without its mirror.
    let (i, j) = full[100_000..]
        .iter()
        .copied()
        .find(|&(i, j)| i != j)
        .unwrap();
    full.retain(|&e| e != (j, i));
    let m = parse(&file("general", &full), Path::new("K.mtx")).unwrap();
    let found = m.asymmetry(1e-12).unwrap();
    let at = full.iter().position(|&e| e == (i, j)).unwrap();
    assert_eq!(
        (found.row, found.col, found.a_ij, found.a_ji),
        (i, j, a(i, j), 0.0)
    );
    // Banner, comment and size line come before the first entry.
    assert_eq!(found.line, at + 4);
}
