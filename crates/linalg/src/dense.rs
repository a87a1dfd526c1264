//! Column-major kernels on plain slices, for iterations that must not allocate.
//!
//! At 4×4 a faer dynamic-matrix operation costs more in allocation and
//! dispatch than in arithmetic (docs/performance.md has the measurements). These kernels work in
//! caller-owned buffers and pick their path by size: loops the compiler
//! vectorises for small matrices, faer's blocked `matmul` above
//! [`SMALL`] rows. The Riccati iteration in quell-lqr is written once on them.
//!
//! Every matrix is a column-major slice: entry (i, j) of an m×n matrix is
//! `a[i + j·m]`. Sizes are checked with `debug_assert!` only: these are
//! building blocks for the other quell crates, whose callers own (and have
//! validated) the shapes.
//!
//! # Panics
//!
//! Like faer's low-level kernels, these panic (index out of bounds) when a
//! slice is shorter than the sizes passed say. The typed-error APIs —
//! [`crate::expm()`], [`crate::zoh()`], `quell_lqr::dare` — check shapes first.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, MatMut, MatRef, Par};

/// Up to this many rows the hand-written loops beat faer (measured: at 4×4
/// faer's per-call overhead dominates; from 16×16 on its SIMD kernels win).
pub const SMALL: usize = 8;

/// Whether op(A) is A or Aᵀ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// A.
    N,
    /// Aᵀ.
    T,
}

/// C ← op(A)·op(B) (`accumulate = false`) or C ← C + op(A)·op(B), with
/// op(A) m×k and op(B) k×n; `a`, `b` hold A and B as stored (before op).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn gemm(
    c: &mut [f64],
    accumulate: bool,
    a: &[f64],
    op_a: Op,
    b: &[f64],
    op_b: Op,
    (m, k, n): (usize, usize, usize),
) {
    debug_assert_eq!(c.len(), m * n);
    debug_assert_eq!(a.len(), m * k);
    debug_assert_eq!(b.len(), k * n);
    if m > SMALL || n > SMALL || k > SMALL {
        let (ar, ac) = if op_a == Op::N { (m, k) } else { (k, m) };
        let (br, bc) = if op_b == Op::N { (k, n) } else { (n, k) };
        let av = MatRef::from_column_major_slice(a, ar, ac);
        let bv = MatRef::from_column_major_slice(b, br, bc);
        let av = if op_a == Op::N { av } else { av.transpose() };
        let bv = if op_b == Op::N { bv } else { bv.transpose() };
        let cv = MatMut::from_column_major_slice_mut(c, m, n);
        let beta = if accumulate {
            Accum::Add
        } else {
            Accum::Replace
        };
        matmul(cv, beta, av, bv, 1.0, Par::Seq);
        return;
    }
    // Literal sizes let the compiler unroll the common small cases fully.
    match (m, k, n) {
        (2, 2, 2) => gemm_small(c, accumulate, a, op_a, b, op_b, (2, 2, 2)),
        (4, 4, 4) => gemm_small(c, accumulate, a, op_a, b, op_b, (4, 4, 4)),
        (6, 6, 6) => gemm_small(c, accumulate, a, op_a, b, op_b, (6, 6, 6)),
        (8, 8, 8) => gemm_small(c, accumulate, a, op_a, b, op_b, (8, 8, 8)),
        dims => gemm_small(c, accumulate, a, op_a, b, op_b, dims),
    }
}

#[inline(always)]
fn gemm_small(
    c: &mut [f64],
    accumulate: bool,
    a: &[f64],
    op_a: Op,
    b: &[f64],
    op_b: Op,
    (m, k, n): (usize, usize, usize),
) {
    if !accumulate {
        c.fill(0.0);
    }
    match op_a {
        Op::N => {
            // C[:, j] += Σ_p A[:, p] · op(B)[p, j]: axpy on columns, vectorised.
            for j in 0..n {
                let cj = &mut c[j * m..(j + 1) * m];
                for p in 0..k {
                    let bpj = match op_b {
                        Op::N => b[p + j * k],
                        Op::T => b[j + p * n],
                    };
                    for (ci, &ai) in cj.iter_mut().zip(&a[p * m..(p + 1) * m]) {
                        *ci += ai * bpj;
                    }
                }
            }
        }
        Op::T => {
            // C[i, j] += A[:, i] · op(B)[:, j]: dot products of columns.
            for j in 0..n {
                for i in 0..m {
                    let ai = &a[i * k..(i + 1) * k];
                    let dot: f64 = match op_b {
                        Op::N => ai
                            .iter()
                            .zip(&b[j * k..(j + 1) * k])
                            .map(|(x, y)| x * y)
                            .sum(),
                        Op::T => ai.iter().enumerate().map(|(p, x)| x * b[j + p * n]).sum(),
                    };
                    c[i + j * m] += dot;
                }
            }
        }
    }
}

/// Whether `f64::mul_add` compiles to one instruction on this CPU (inside
/// code compiled for its instruction set, e.g. under pulp's dispatch). Where
/// it does not, `mul_add` is a slow library call and the kernels that pick a
/// path by this use a plain multiply and add.
#[cfg(target_arch = "x86_64")]
pub fn has_fma() -> bool {
    std::arch::is_x86_feature_detected!("fma")
}

/// Whether `f64::mul_add` compiles to one instruction on this CPU (inside
/// code compiled for its instruction set, e.g. under pulp's dispatch). Where
/// it does not, `mul_add` is a slow library call and the kernels that pick a
/// path by this use a plain multiply and add.
#[cfg(not(target_arch = "x86_64"))]
pub fn has_fma() -> bool {
    false
}

/// LU factorisation with partial pivoting, in place: on return `a` holds L
/// (unit lower, below the diagonal) and U, and `perm[i]` is the row swapped
/// with row i at step i. Returns `false` if a pivot is exactly zero or not
/// finite (the matrix is singular to working precision).
#[inline(always)]
pub fn lu_in_place(a: &mut [f64], n: usize, perm: &mut [usize]) -> bool {
    debug_assert_eq!(a.len(), n * n);
    debug_assert_eq!(perm.len(), n);
    match n {
        2 => lu_impl(a, 2, perm),
        4 => lu_impl(a, 4, perm),
        6 => lu_impl(a, 6, perm),
        8 => lu_impl(a, 8, perm),
        _ => lu_impl(a, n, perm),
    }
}

#[inline(always)]
fn lu_impl(a: &mut [f64], n: usize, perm: &mut [usize]) -> bool {
    for kk in 0..n {
        let col = &a[kk * n..(kk + 1) * n];
        let (p, pivot) = (kk..n)
            .map(|i| (i, col[i].abs()))
            .fold((kk, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        perm[kk] = p;
        if !(pivot.is_finite() && pivot > 0.0) {
            return false;
        }
        if p != kk {
            for j in 0..n {
                a.swap(kk + j * n, p + j * n);
            }
        }
        let inv = 1.0 / a[kk + kk * n];
        for i in kk + 1..n {
            a[i + kk * n] *= inv;
        }
        // Rank-1 update of the trailing block, column by column.
        let (left, right) = a.split_at_mut((kk + 1) * n);
        let lcol = &left[kk * n..];
        for j in 0..n - kk - 1 {
            let cj = &mut right[j * n..(j + 1) * n];
            let ukj = cj[kk];
            if ukj != 0.0 {
                for (ci, &li) in cj[kk + 1..].iter_mut().zip(&lcol[kk + 1..]) {
                    *ci -= li * ukj;
                }
            }
        }
    }
    true
}

/// Solves A X = B in place (B is n×nrhs, overwritten by X) from [`lu_in_place`]'s output.
#[inline(always)]
pub fn lu_solve_in_place(lu: &[f64], n: usize, perm: &[usize], b: &mut [f64], nrhs: usize) {
    debug_assert_eq!(b.len(), n * nrhs);
    match n {
        2 => lu_solve_impl(lu, 2, perm, b, nrhs),
        4 => lu_solve_impl(lu, 4, perm, b, nrhs),
        6 => lu_solve_impl(lu, 6, perm, b, nrhs),
        8 => lu_solve_impl(lu, 8, perm, b, nrhs),
        _ => lu_solve_impl(lu, n, perm, b, nrhs),
    }
}

#[inline(always)]
fn lu_solve_impl(lu: &[f64], n: usize, perm: &[usize], b: &mut [f64], nrhs: usize) {
    for j in 0..nrhs {
        let x = &mut b[j * n..(j + 1) * n];
        for (i, &p) in perm.iter().enumerate() {
            x.swap(i, p);
        }
        // L y = P b (unit lower), column-oriented.
        for kk in 0..n {
            let xk = x[kk];
            if xk != 0.0 {
                for (xi, &l) in x[kk + 1..]
                    .iter_mut()
                    .zip(&lu[kk * n + kk + 1..(kk + 1) * n])
                {
                    *xi -= l * xk;
                }
            }
        }
        // U x = y.
        for kk in (0..n).rev() {
            x[kk] /= lu[kk + kk * n];
            let xk = x[kk];
            if xk != 0.0 {
                for (xi, &u) in x[..kk].iter_mut().zip(&lu[kk * n..kk * n + kk]) {
                    *xi -= u * xk;
                }
            }
        }
    }
}

/// Solves A X = B in place for each right-hand side block in `rhs` (each
/// n×k, column-major, overwritten by X), factoring A once: [`lu_in_place`]
/// up to [`SMALL`] rows, faer's blocked LU above. A is overwritten. Returns
/// `false` if A is singular or a solution is not finite.
pub fn solve_in_place(a: &mut [f64], n: usize, rhs: &mut [&mut [f64]]) -> bool {
    debug_assert_eq!(a.len(), n * n);
    if n <= SMALL {
        let mut perm = [0usize; SMALL];
        let perm = &mut perm[..n];
        if !lu_in_place(a, n, perm) {
            return false;
        }
        for b in rhs.iter_mut() {
            let k = b.len() / n.max(1);
            lu_solve_in_place(a, n, perm, b, k);
        }
    } else {
        let lu = MatRef::from_column_major_slice(a, n, n).partial_piv_lu();
        for b in rhs.iter_mut() {
            let k = b.len() / n;
            lu.solve_in_place(MatMut::from_column_major_slice_mut(b, n, k));
        }
    }
    rhs.iter().all(|b| b.iter().all(|v| v.is_finite()))
}

/// Cholesky factorisation A = L Lᵀ in place (L in the lower triangle; the
/// strict upper triangle is left as it was), for a symmetric n×n A whose
/// lower triangle is read. Hand loops up to [`SMALL`] rows, faer's blocked
/// factorisation above. Returns `false` unless A is positive definite to
/// working precision (a pivot ≤ 0 or not finite).
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    debug_assert_eq!(a.len(), n * n);
    if n > SMALL {
        let Ok(llt) = MatRef::from_column_major_slice(a, n, n).llt(faer::Side::Lower) else {
            return false;
        };
        let l = llt.L();
        for j in 0..n {
            for i in j..n {
                a[i + j * n] = l[(i, j)];
            }
        }
        return true;
    }
    // Left-looking: column j from the columns before it.
    for j in 0..n {
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if !(d.is_finite() && d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        a[j + j * n] = d;
        for i in j + 1..n {
            let mut s = a[i + j * n];
            for k in 0..j {
                s -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = s / d;
        }
    }
    true
}

/// ‖A‖_F of a matrix stored as a slice (any layout), scaled against overflow.
pub fn norm_fro_slice(a: &[f64]) -> f64 {
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return scale;
    }
    let inv = 1.0 / scale;
    scale * a.iter().map(|v| (v * inv) * (v * inv)).sum::<f64>().sqrt()
}

/// ‖A‖₁ (largest absolute column sum) of an m×n column-major matrix.
#[inline(always)]
pub fn norm_1_slice(a: &[f64], m: usize) -> f64 {
    a.chunks_exact(m.max(1))
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// (A + Aᵀ)/2 in place for an n×n column-major matrix.
#[inline(always)]
pub fn symmetrise_slice(a: &mut [f64], n: usize) {
    for j in 0..n {
        for i in 0..j {
            let m = 0.5 * (a[i + j * n] + a[j + i * n]);
            a[i + j * n] = m;
            a[j + i * n] = m;
        }
    }
}

/// Column-major copy of a faer view.
pub fn to_col_major(a: MatRef<'_, f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(a.nrows() * a.ncols());
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            v.push(a[(i, j)]);
        }
    }
    v
}

/// A faer matrix from a column-major slice.
pub fn from_col_major(a: &[f64], m: usize, n: usize) -> faer::Mat<f64> {
    MatRef::from_column_major_slice(a, m, n).to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn random(rng: &mut rand_chacha::ChaCha8Rng, m: usize, n: usize) -> Vec<f64> {
        (0..m * n).map(|_| rng.random_range(-1.0..1.0)).collect()
    }

    #[test]
    fn gemm_matches_faer_for_every_op_and_size() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for (m, k, n) in [
            (1, 1, 1),
            (4, 4, 4),
            (4, 1, 4),
            (3, 5, 2),
            (24, 24, 24),
            (30, 7, 31),
            (64, 64, 64),
        ] {
            for op_a in [Op::N, Op::T] {
                for op_b in [Op::N, Op::T] {
                    let (ar, ac) = if op_a == Op::N { (m, k) } else { (k, m) };
                    let (br, bc) = if op_b == Op::N { (k, n) } else { (n, k) };
                    let a = random(&mut rng, ar, ac);
                    let b = random(&mut rng, br, bc);
                    let mut c = random(&mut rng, m, n);
                    let c0 = from_col_major(&c, m, n);
                    gemm(&mut c, true, &a, op_a, &b, op_b, (m, k, n));
                    let fa = from_col_major(&a, ar, ac);
                    let fb = from_col_major(&b, br, bc);
                    let fa = if op_a == Op::N {
                        fa
                    } else {
                        fa.transpose().to_owned()
                    };
                    let fb = if op_b == Op::N {
                        fb
                    } else {
                        fb.transpose().to_owned()
                    };
                    let want = &c0 + &fa * &fb;
                    let got = from_col_major(&c, m, n);
                    let err = (&got - &want).norm_max();
                    assert!(
                        err <= 4.0 * k as f64 * f64::EPSILON * (1.0 + want.norm_max()),
                        "{m}×{k}×{n} {op_a:?}{op_b:?}: {err}"
                    );
                }
            }
        }
    }

    #[test]
    fn lu_solves_with_small_residual_on_random_matrices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        for n in [1, 2, 4, 7, 16, 40, 100] {
            let a = random(&mut rng, n, n);
            let b = random(&mut rng, n, 3);
            let mut lu = a.clone();
            let mut perm = vec![0; n];
            assert!(lu_in_place(&mut lu, n, &mut perm));
            let mut x = b.clone();
            lu_solve_in_place(&lu, n, &perm, &mut x, 3);
            // ‖AX − B‖ / (‖A‖‖X‖) ≤ c·n·ε: backward stability of partial pivoting.
            let mut r = b.clone();
            let neg: Vec<f64> = a.iter().map(|v| -v).collect();
            gemm(&mut r, true, &neg, Op::N, &x, Op::N, (n, n, 3));
            let scale = norm_1_slice(&a, n) * norm_1_slice(&x, n);
            let rel = norm_1_slice(&r, n) / scale;
            assert!(rel < 10.0 * n as f64 * f64::EPSILON, "n = {n}: {rel:e}");
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!lu_in_place(&mut singular, 2, &mut [0, 0]));
    }

    #[test]
    fn cholesky_reconstructs_spd_and_rejects_indefinite() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // Both paths: hand loops to SMALL rows, faer above.
        for n in [1usize, 2, 3, 4, 7, 8, 9, 16, 33] {
            // A = MᵀM + n·I: symmetric positive definite, well conditioned.
            let m = random(&mut rng, n, n);
            let mut a = vec![0.0; n * n];
            gemm(&mut a, false, &m, Op::T, &m, Op::N, (n, n, n));
            for i in 0..n {
                a[i + i * n] += n as f64;
            }
            let mut l = a.clone();
            assert!(cholesky_in_place(&mut l, n), "n = {n}");
            for j in 0..n {
                for i in 0..j {
                    l[i + j * n] = 0.0;
                }
            }
            let mut llt = vec![0.0; n * n];
            gemm(&mut llt, false, &l, Op::N, &l, Op::T, (n, n, n));
            let err: f64 = llt
                .iter()
                .zip(&a)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            let scale = norm_fro_slice(&a);
            assert!(
                err <= 10.0 * n as f64 * f64::EPSILON * scale,
                "n = {n}: {err:e}"
            );
            // A − 2λ_max·e₁e₁ᵀ is indefinite.
            let mut bad = a.clone();
            bad[0] -= 2.0 * scale;
            assert!(!cholesky_in_place(&mut bad, n), "n = {n}");
        }
        assert!(!cholesky_in_place(&mut [f64::NAN], 1));
        assert!(!cholesky_in_place(&mut [0.0], 1));
    }

    #[test]
    fn frobenius_norm_is_scaled_against_overflow() {
        let a = [3.0, -4.0, 0.0, 12.0];
        assert!((norm_fro_slice(&a) - 13.0).abs() <= 4.0 * f64::EPSILON * 13.0);
        let huge = [3e300, 4e300];
        assert!((norm_fro_slice(&huge) / 5e300 - 1.0).abs() <= 4.0 * f64::EPSILON);
        let tiny = [3e-300, 4e-300];
        assert!((norm_fro_slice(&tiny) / 5e-300 - 1.0).abs() <= 4.0 * f64::EPSILON);
        assert_eq!(norm_fro_slice(&[]), 0.0);
        assert!(norm_fro_slice(&[1.0, f64::INFINITY]).is_infinite());
        assert!(norm_fro_slice(&[1.0, f64::NAN]).is_nan());
    }
}
