//! Shift-invert Lanczos against the dense solver, analytical FE pencils and
//! its own residuals.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;

use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use quell_linalg::lanczos::{nested_dissection, NESTED_DISSECTION_MIN_DIM};
use quell_linalg::{
    eigh_generalized, eigsh_factored, eigsh_shift_invert, factor_shifted, FillOrdering,
    LanczosOptions, LinalgError, SparseSymmetricSolver,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

type Sp = SparseColMat<usize, f64>;

fn sparse(n: usize, t: &[(usize, usize, f64)]) -> Sp {
    let t: Vec<_> = t.iter().map(|&(i, j, v)| Triplet::new(i, j, v)).collect();
    SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
}

/// Linear-element 1-D pencil on (0, 1) with `nel` elements; with `fixed`
/// both ends clamped (n = nel − 1 interior nodes), else free-free (n = nel + 1).
fn bar(nel: usize, fixed: bool) -> (Sp, Sp) {
    let h = 1.0 / nel as f64;
    let nodes = nel + 1;
    let (mut kt, mut mt) = (Vec::new(), Vec::new());
    for e in 0..nel {
        for (a, b, kv, mv) in [
            (0, 0, 1.0, 2.0),
            (1, 1, 1.0, 2.0),
            (0, 1, -1.0, 1.0),
            (1, 0, -1.0, 1.0),
        ] {
            kt.push((e + a, e + b, kv / h));
            mt.push((e + a, e + b, mv * h / 6.0));
        }
    }
    if fixed {
        let keep = |t: Vec<(usize, usize, f64)>| -> Vec<_> {
            t.into_iter()
                .filter(|&(i, j, _)| i > 0 && j > 0 && i < nodes - 1 && j < nodes - 1)
                .map(|(i, j, v)| (i - 1, j - 1, v))
                .collect()
        };
        let n = nodes - 2;
        (sparse(n, &keep(kt)), sparse(n, &keep(mt)))
    } else {
        (sparse(nodes, &kt), sparse(nodes, &mt))
    }
}

/// λ_j = (6/h²)(1 − cos jπh)/(2 + cos jπh) of the fixed-fixed linear-element pencil.
fn bar_eigenvalue(nel: usize, j: usize) -> f64 {
    let h = 1.0 / nel as f64;
    let c = (j as f64 * PI * h).cos();
    6.0 / (h * h) * (1.0 - c) / (2.0 + c)
}

fn kron(a: &Sp, b: &Sp) -> Vec<(usize, usize, f64)> {
    let nb = b.nrows();
    let mut t = Vec::new();
    for ja in 0..a.ncols() {
        for (ia, va) in a.row_idx_of_col(ja).zip(a.val_of_col(ja)) {
            for jb in 0..nb {
                for (ib, vb) in b.row_idx_of_col(jb).zip(b.val_of_col(jb)) {
                    t.push((ia * nb + ib, ja * nb + jb, va * vb));
                }
            }
        }
    }
    t
}

/// Square membrane: K = K1⊗M1 + M1⊗K1, M = M1⊗M1, so λ_ij = λ_i + λ_j.
fn membrane(nel: usize) -> (Sp, Sp) {
    let (k1, m1) = bar(nel, true);
    let n = k1.nrows() * k1.nrows();
    let mut kt = kron(&k1, &m1);
    kt.extend(kron(&m1, &k1));
    (sparse(n, &kt), sparse(n, &kron(&m1, &m1)))
}

fn membrane_eigenvalues(nel: usize, count: usize) -> Vec<f64> {
    let m = nel - 1;
    let mut all: Vec<f64> = (1..=m.min(count + 1))
        .flat_map(|i| (1..=m.min(count + 1)).map(move |j| (i, j)))
        .map(|(i, j)| bar_eigenvalue(nel, i) + bar_eigenvalue(nel, j))
        .collect();
    all.sort_by(f64::total_cmp);
    all.truncate(count);
    all
}

/// Seeded random sparse SPD pencil: a symmetric random pattern (~6 entries
/// a row), diagonally dominant; M the same kind with a larger diagonal.
fn random_pencil(n: usize, seed: u64) -> (Sp, Sp) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut gen = |diag: f64| {
        let mut t = Vec::new();
        let mut row_sum = vec![0.0f64; n];
        for i in 0..n {
            for _ in 0..3 {
                let j = rng.random_range(0..n);
                if j == i {
                    continue;
                }
                let v: f64 = rng.random_range(-1.0..1.0);
                t.push((i, j, v));
                t.push((j, i, v));
                row_sum[i] += v.abs();
                row_sum[j] += v.abs();
            }
        }
        for (i, s) in row_sum.iter().enumerate() {
            let d: f64 = rng.random_range(0.1..diag);
            t.push((i, i, s + d));
        }
        sparse(n, &t)
    };
    let k = gen(5.0);
    let m = gen(50.0);
    (k, m)
}

fn dense(a: &Sp) -> Mat<f64> {
    a.to_dense()
}

/// max ‖Kφ − λMφ‖ / ((‖K‖₁ + |λ|‖M‖₁)‖φ‖) and max |φᵀMφ − I|.
fn quality(k: &Sp, m: &Sp, e: &quell_linalg::Eigenpairs) -> (f64, f64) {
    let (kd, md) = (dense(k), dense(m));
    let n1 = |a: &Mat<f64>| {
        (0..a.ncols())
            .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let (nk, nm) = (n1(&kd), n1(&md));
    let phi = &e.vectors;
    let kp = &kd * phi;
    let mp = &md * phi;
    let mut res = 0.0f64;
    for (c, &l) in e.values.iter().enumerate() {
        let r = (kp.col(c) - mp.col(c) * faer::Scale(l)).norm_l2();
        res = res.max(r / ((nk + l.abs() * nm) * phi.col(c).norm_l2()));
    }
    let g = phi.transpose() * &mp;
    let mut orth = 0.0f64;
    for i in 0..g.nrows() {
        for j in 0..g.ncols() {
            orth = orth.max((g[(i, j)] - f64::from(u8::from(i == j))).abs());
        }
    }
    (res, orth)
}

#[test]
fn random_pencils_match_the_dense_solver() {
    for (n, count, seed) in [(50, 6, 1), (200, 12, 2), (500, 20, 3)] {
        let (k, m) = random_pencil(n, seed);
        let want = eigh_generalized(dense(&k).as_ref(), dense(&m).as_ref(), count).unwrap();
        let got =
            eigsh_shift_invert(k.as_ref(), m.as_ref(), count, &LanczosOptions::default()).unwrap();
        assert_eq!(got.len(), count);
        for (g, w) in got.values.iter().zip(&want.values) {
            assert!((g - w).abs() <= 1e-10 * w.abs(), "n={n}: {g} vs {w}");
        }
        assert!(got.values.windows(2).all(|w| w[0] <= w[1]));
        let (res, orth) = quality(&k, &m, &got);
        assert!(res <= 1e-10, "n={n}: residual {res:e}");
        assert!(orth <= 1e-12, "n={n}: φᵀMφ − I = {orth:e}");
        // Each vector is the dense one up to sign (the eigenvalues are simple).
        for c in 0..count {
            let d: f64 = (0..n)
                .map(|i| got.vectors[(i, c)] * want.vectors[(i, c)])
                .sum();
            let (g2, w2) = (got.vectors.col(c).norm_l2(), want.vectors.col(c).norm_l2());
            assert!((d.abs() / (g2 * w2) - 1.0).abs() < 1e-8, "n={n} mode {c}");
        }
    }
}

#[test]
fn fixed_fixed_bar_has_the_analytical_eigenvalues() {
    let nel = 400;
    let (k, m) = bar(nel, true);
    let count = 15;
    let e = eigsh_shift_invert(k.as_ref(), m.as_ref(), count, &LanczosOptions::default()).unwrap();
    for (j, &l) in e.values.iter().enumerate() {
        let want = bar_eigenvalue(nel, j + 1);
        assert!(
            (l - want).abs() <= 1e-10 * want,
            "mode {}: {l} vs {want}",
            j + 1
        );
    }
    let (res, orth) = quality(&k, &m, &e);
    assert!(res <= 1e-10 && orth <= 1e-12, "{res:e} {orth:e}");
}

#[test]
fn square_membrane_double_modes_have_full_multiplicity() {
    let nel = 24; // 23 × 23 = 529 DOFs
    let (k, m) = membrane(nel);
    let count = 12; // λ11, λ12 = λ21, λ22, λ13 = λ31, λ23 = λ32, …
    let want = membrane_eigenvalues(nel, count);
    // At least three double eigenvalues among the wanted.
    let doubles = want
        .windows(2)
        .filter(|w| (w[1] - w[0]).abs() < 1e-9 * w[0])
        .count();
    assert!(doubles >= 3, "{want:?}");
    let e = eigsh_shift_invert(k.as_ref(), m.as_ref(), count, &LanczosOptions::default()).unwrap();
    for (g, w) in e.values.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-10 * w, "{g} vs {w}");
    }
    let (res, orth) = quality(&k, &m, &e);
    assert!(res <= 1e-10 && orth <= 1e-12, "{res:e} {orth:e}");
}

/// The membrane's lowest eigenvalues to 1e-12 relative whichever the
/// fill-reducing ordering; nested
/// dissection is a permutation; below `NESTED_DISSECTION_MIN_DIM` the
/// default takes AMD, whose fill is lower there (178 777 entries against
/// 213 045 on this grid; the bench checks the 250 000-DOF plate).
#[test]
fn orderings_give_the_same_eigenpairs() {
    let nel = 80; // 79 × 79 = 6 241 DOFs, 9 couplings a row
    let (k, m) = membrane(nel);
    let n = k.nrows();
    let count = 10;
    let want = membrane_eigenvalues(nel, count);
    let order = nested_dissection(k.symbolic()).unwrap();
    let mut seen = vec![false; n];
    assert!(
        order.len() == n
            && order
                .iter()
                .all(|&i| !std::mem::replace(&mut seen[i], true))
    );
    let fill = |o| {
        SparseSymmetricSolver::with_ordering(k.as_ref(), o)
            .unwrap()
            .factor_entries()
    };
    assert!(n < NESTED_DISSECTION_MIN_DIM);
    assert_eq!(fill(FillOrdering::Auto), fill(FillOrdering::Amd));
    assert!(fill(FillOrdering::NestedDissection) < 2 * fill(FillOrdering::Amd));
    for ordering in [FillOrdering::Amd, FillOrdering::NestedDissection] {
        let opts = LanczosOptions {
            ordering,
            ..LanczosOptions::default()
        };
        let e = eigsh_shift_invert(k.as_ref(), m.as_ref(), count, &opts).unwrap();
        for (g, w) in e.values.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-12 * w, "{ordering:?}: {g} vs {w}");
        }
        let (res, orth) = quality(&k, &m, &e);
        assert!(
            res <= 1e-12 && orth <= 1e-12,
            "{ordering:?}: {res:e} {orth:e}"
        );
    }
}

#[test]
fn interior_shift_finds_the_pairs_nearest_sigma() {
    let (k, m) = random_pencil(200, 7);
    let all = eigh_generalized(dense(&k).as_ref(), dense(&m).as_ref(), 200).unwrap();
    let sigma = 0.5 * (all.values[40] + all.values[41]);
    let count = 8;
    let mut want: Vec<f64> = all.values.clone();
    want.sort_by(|a, b| (a - sigma).abs().total_cmp(&(b - sigma).abs()));
    want.truncate(count);
    want.sort_by(f64::total_cmp);
    let opts = LanczosOptions {
        sigma,
        ..LanczosOptions::default()
    };
    let e = eigsh_shift_invert(k.as_ref(), m.as_ref(), count, &opts).unwrap();
    for (g, w) in e.values.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-10 * w.abs(), "{g} vs {w}");
    }
    let (res, orth) = quality(&k, &m, &e);
    assert!(res <= 1e-10 && orth <= 1e-12, "{res:e} {orth:e}");
    // Sylvester: K − σM has as many negative pivots as eigenvalues below σ.
    let mut shifted = dense(&k) - dense(&m) * faer::Scale(sigma);
    for j in 0..200 {
        for i in 0..200 {
            shifted[(i, j)] = 0.5 * (shifted[(i, j)] + shifted[(j, i)]);
        }
    }
    let t: Vec<_> = (0..200)
        .flat_map(|j| (0..200).map(move |i| (i, j)))
        .filter(|&(i, j)| shifted[(i, j)] != 0.0)
        .map(|(i, j)| (i, j, shifted[(i, j)]))
        .collect();
    let solver = SparseSymmetricSolver::new(sparse(200, &t).as_ref()).unwrap();
    assert!(!solver.is_positive_definite());
    assert_eq!(solver.negative_pivots(), 41);
}

#[test]
fn free_free_bar_needs_a_negative_shift() {
    let (k, m) = bar(100, false);
    let err = eigsh_shift_invert(k.as_ref(), m.as_ref(), 3, &LanczosOptions::default());
    match err {
        Err(e @ LinalgError::Singular { .. }) => {
            assert!(e.to_string().contains("negative shift"), "{e}");
        }
        other => panic!("expected Singular, got {other:?}"),
    }
    // σ < 0: the rigid-body mode λ = 0 and the free-free elastic modes
    // (the same nonzero values as the fixed-fixed bar of the same mesh).
    let opts = LanczosOptions {
        sigma: -1.0,
        ..LanczosOptions::default()
    };
    let e = eigsh_shift_invert(k.as_ref(), m.as_ref(), 3, &opts).unwrap();
    assert!(e.values[0].abs() < 1e-9, "{}", e.values[0]);
    for j in 1..3 {
        let want = bar_eigenvalue(100, j);
        assert!(
            (e.values[j] - want).abs() <= 1e-9 * want,
            "{} vs {want}",
            e.values[j]
        );
    }
    let (res, orth) = quality(&k, &m, &e);
    assert!(res <= 1e-10 && orth <= 1e-12, "{res:e} {orth:e}");
}

#[test]
fn static_solve_matches_the_dense_one() {
    let (k, _) = membrane(16);
    let n = k.nrows();
    let solver = SparseSymmetricSolver::new(k.as_ref()).unwrap();
    assert!(solver.is_positive_definite());
    assert_eq!(solver.negative_pivots(), 0);
    let f = Mat::<f64>::from_fn(n, 2, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
    let mut x = f.clone();
    solver.solve_in_place(x.as_mut()).unwrap();
    let r = &dense(&k) * &x - &f;
    assert!(r.norm_max() <= 1e-12 * f.norm_max() * dense(&k).norm_max() * x.norm_max().max(1.0));
    let mut bad = Mat::<f64>::zeros(n + 1, 1);
    assert!(matches!(
        solver.solve_in_place(bad.as_mut()),
        Err(LinalgError::DimensionMismatch { .. })
    ));
}

#[test]
fn results_are_reproducible() {
    let (k, m) = membrane(14);
    let a = eigsh_shift_invert(k.as_ref(), m.as_ref(), 8, &LanczosOptions::default()).unwrap();
    let b = eigsh_shift_invert(k.as_ref(), m.as_ref(), 8, &LanczosOptions::default()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn unconverged_pairs_are_refused() {
    let (k, m) = bar(2000, true);
    let opts = LanczosOptions {
        tol: 1e-20, // below rounding: cannot be met
        max_restarts: 2,
        ..LanczosOptions::default()
    };
    match eigsh_shift_invert(k.as_ref(), m.as_ref(), 5, &opts) {
        Err(LinalgError::LanczosNoConvergence {
            restarts,
            worst_residual,
            tol,
        }) => {
            assert_eq!(restarts, 2);
            assert!(
                worst_residual > tol && worst_residual < 1e-6,
                "{worst_residual:e}"
            );
        }
        other => panic!("expected LanczosNoConvergence, got {other:?}"),
    }
}

#[test]
fn invalid_input_is_a_typed_error() {
    let (k, m) = bar(20, true);
    let n = k.nrows();
    let o = LanczosOptions::default();
    for count in [0, n, n + 3] {
        assert!(matches!(
            eigsh_shift_invert(k.as_ref(), m.as_ref(), count, &o),
            Err(LinalgError::InvalidScalar { .. })
        ));
    }
    let (k2, _) = bar(21, true);
    assert!(matches!(
        eigsh_shift_invert(k.as_ref(), k2.as_ref(), 2, &o),
        Err(LinalgError::DimensionMismatch { .. })
    ));
    let rect = SparseColMat::<usize, f64>::try_new_from_triplets(3, 2, &[Triplet::new(0, 0, 1.0)])
        .unwrap();
    assert!(matches!(
        eigsh_shift_invert(rect.as_ref(), m.as_ref(), 1, &o),
        Err(LinalgError::NotSquare { .. })
    ));
    assert!(matches!(
        SparseSymmetricSolver::new(rect.as_ref()),
        Err(LinalgError::NotSquare { .. })
    ));
    let mut t: Vec<_> = (0..n).map(|i| (i, i, 1.0)).collect();
    t[4].2 = f64::NAN;
    assert!(matches!(
        eigsh_shift_invert(k.as_ref(), sparse(n, &t).as_ref(), 2, &o),
        Err(LinalgError::NonFinite { row: 4, col: 4, .. })
    ));
    for bad in [
        LanczosOptions {
            sigma: f64::NAN,
            ..o.clone()
        },
        LanczosOptions {
            tol: 0.0,
            ..o.clone()
        },
        LanczosOptions {
            krylov_dim: Some(3),
            ..o.clone()
        },
        LanczosOptions {
            eigenvalue_tol: f64::NAN,
            ..o.clone()
        },
    ] {
        assert!(matches!(
            eigsh_shift_invert(k.as_ref(), m.as_ref(), 2, &bad),
            Err(LinalgError::InvalidScalar { .. })
        ));
    }
    // Small systems: the Krylov space is the whole space.
    let (k3, m3) = bar(6, true);
    let e = eigsh_shift_invert(k3.as_ref(), m3.as_ref(), 4, &o).unwrap();
    for (j, &l) in e.values.iter().enumerate() {
        let want = bar_eigenvalue(6, j + 1);
        assert!((l - want).abs() <= 1e-10 * want, "{l} vs {want}");
    }
}

/// A factorisation passed on (a caller that factored K anyway) gives the
/// pairs of the one-call path bit for bit, the analytical ones, also
/// shifted (a free-free bar); a factorisation of another order is refused.
#[test]
fn a_factorisation_passed_on_gives_the_same_pairs() {
    let nel = 400;
    let (k, m) = bar(nel, true);
    let o = LanczosOptions::default();
    let f = factor_shifted(k.as_ref(), m.as_ref(), &o).unwrap();
    assert!(f.is_positive_definite());
    let reused = eigsh_factored(k.as_ref(), m.as_ref(), 10, &o, &f).unwrap();
    assert_eq!(
        reused,
        eigsh_shift_invert(k.as_ref(), m.as_ref(), 10, &o).unwrap()
    );
    let worst = (0..10)
        .map(|j| (reused.values[j] / bar_eigenvalue(nel, j + 1) - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-10, "worst relative error {worst:e}");
    let (kf, mf) = bar(100, false);
    assert!(matches!(
        factor_shifted(kf.as_ref(), mf.as_ref(), &o),
        Err(LinalgError::Singular { .. })
    ));
    let shifted = LanczosOptions {
        sigma: -1.0,
        ..o.clone()
    };
    let ff = factor_shifted(kf.as_ref(), mf.as_ref(), &shifted).unwrap();
    let e = eigsh_factored(kf.as_ref(), mf.as_ref(), 3, &shifted, &ff).unwrap();
    assert!(e.values[0].abs() < 1e-9, "{}", e.values[0]);
    let want = bar_eigenvalue(100, 1);
    assert!(
        (e.values[1] - want).abs() <= 1e-9 * want,
        "{} vs {want}",
        e.values[1]
    );
    assert!(matches!(
        eigsh_factored(kf.as_ref(), mf.as_ref(), 3, &shifted, &f),
        Err(LinalgError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        eigsh_factored(k.as_ref(), m.as_ref(), 0, &o, &f),
        Err(LinalgError::InvalidScalar { .. })
    ));
}
