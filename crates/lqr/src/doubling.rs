//! The SDA loop, written once over a [`Kernel`] with two implementations:
//! [`Fixed`] keeps n×n matrices in stack arrays of a compile-time size (n ∈
//! {2, 4, 6, 8, 12, 16, 24, 32}, other n ≤ 32 padded with zero states:
//! unrolled, no allocation, no bounds checks, fused multiply–adds where the
//! CPU has them); [`Dyn`] works on column-major buffers with
//! `quell_linalg::dense` (faer above 8 rows) for n > 32.

use quell_linalg::dense::{gemm, has_fma, norm_1_slice, solve_in_place, symmetrise_slice, Op};

use crate::{DareOptions, LqrError, Result};

/// The n×n operations the doubling step needs.
trait Kernel {
    /// An n×n matrix.
    type M: Clone;
    fn load(&self, v: &[f64]) -> Self::M;
    fn store(&self, m: &Self::M) -> Vec<f64>;
    /// c ← op(a)·op(b), or c + op(a)·op(b) when `acc`.
    fn gemm(&self, c: &mut Self::M, acc: bool, a: &Self::M, ta: Op, b: &Self::M, tb: Op);
    fn add_identity(&self, m: &mut Self::M);
    fn add_assign(&self, m: &mut Self::M, d: &Self::M);
    fn symmetrise(&self, m: &mut Self::M);
    fn norm_1(&self, m: &Self::M) -> f64;
    fn finite(&self, m: &Self::M) -> bool;
    /// Solves W X = B for the two right-hand sides in place (W is destroyed); `false` if singular.
    fn solve2(&self, w: &mut Self::M, b1: &mut Self::M, b2: &mut Self::M) -> bool;
}

/// Stack matrices of compile-time size N, column-major: `m[j][i]` is (i, j).
struct Fixed<const N: usize, const FUSED: bool>;

impl<const N: usize, const FUSED: bool> Kernel for Fixed<N, FUSED> {
    type M = [[f64; N]; N];

    #[inline(always)]
    fn load(&self, v: &[f64]) -> Self::M {
        let mut m = [[0.0; N]; N];
        for (j, col) in m.iter_mut().enumerate() {
            col.copy_from_slice(&v[j * N..(j + 1) * N]);
        }
        m
    }

    #[inline(always)]
    fn store(&self, m: &Self::M) -> Vec<f64> {
        m.iter().flatten().copied().collect()
    }

    #[inline(always)]
    fn gemm(&self, c: &mut Self::M, acc: bool, a: &Self::M, ta: Op, b: &Self::M, tb: Op) {
        // op(a) = aᵀ read along rows would be strided, one scalar at a time:
        // above 8 rows a copy of aᵀ keeps the loop on contiguous columns,
        // with the same products summed in the same order.
        let at: Self::M;
        let a = if ta == Op::T && N > 8 {
            at = std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]));
            &at
        } else {
            a
        };
        let strided = ta == Op::T && N <= 8;
        let at = |i: usize, p: usize| if strided { a[i][p] } else { a[p][i] };
        let bt = |p: usize, j: usize| if tb == Op::N { b[j][p] } else { b[p][j] };
        if N > 8 {
            // Two columns of c at a time: each entry's sum over p is a chain
            // of dependent multiply–adds, and one column of N > 8 rows is
            // only a few SIMD chains; two columns double them, each entry
            // summed in the same order as alone.
            for (q, pair) in c.chunks_exact_mut(2).enumerate() {
                let (j0, j1) = (2 * q, 2 * q + 1);
                let (o0, o1) = pair.split_at_mut(1);
                let (o0, o1) = (&mut o0[0], &mut o1[0]);
                let first = if acc {
                    0
                } else {
                    let (b0, b1) = (bt(0, j0), bt(0, j1));
                    for i in 0..N {
                        o0[i] = at(i, 0) * b0;
                        o1[i] = at(i, 0) * b1;
                    }
                    1
                };
                for p in first..N {
                    let (b0, b1) = (bt(p, j0), bt(p, j1));
                    for i in 0..N {
                        let x = at(i, p);
                        o0[i] = mul_add::<FUSED>(x, b0, o0[i]);
                        o1[i] = mul_add::<FUSED>(x, b1, o1[i]);
                    }
                }
            }
            return;
        }
        for (j, out) in c.iter_mut().enumerate() {
            // Without `acc` the p = 0 products are written (x·y + 0 = x·y):
            // the same sums, and no zeroed N×N array first.
            let first = if acc {
                0
            } else {
                let b0j = bt(0, j);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = at(i, 0) * b0j;
                }
                1
            };
            for p in first..N {
                let bpj = bt(p, j);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = mul_add::<FUSED>(at(i, p), bpj, *o);
                }
            }
        }
    }

    #[inline(always)]
    fn add_identity(&self, m: &mut Self::M) {
        for (i, col) in m.iter_mut().enumerate() {
            col[i] += 1.0;
        }
    }

    #[inline(always)]
    fn add_assign(&self, m: &mut Self::M, d: &Self::M) {
        for (mc, dc) in m.iter_mut().zip(d) {
            for (x, y) in mc.iter_mut().zip(dc) {
                *x += y;
            }
        }
    }

    #[inline(always)]
    fn symmetrise(&self, m: &mut Self::M) {
        for j in 0..N {
            for i in 0..j {
                let s = 0.5 * (m[j][i] + m[i][j]);
                m[j][i] = s;
                m[i][j] = s;
            }
        }
    }

    #[inline(always)]
    fn norm_1(&self, m: &Self::M) -> f64 {
        m.iter()
            .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    #[inline(always)]
    fn finite(&self, m: &Self::M) -> bool {
        m.iter().flatten().all(|v| v.is_finite())
    }

    #[inline(always)]
    fn solve2(&self, w: &mut Self::M, b1: &mut Self::M, b2: &mut Self::M) -> bool {
        // LU with partial pivoting of W alone; `order[i]` is the original row
        // now at position i. The pivot indices are only known at run time,
        // so the right-hand sides are permuted once afterwards instead of
        // swapped at every step: the substitutions below then use only
        // compile-time indices and stay in registers.
        let mut order: [usize; N] = std::array::from_fn(|i| i);
        for k in 0..N {
            let mut p = k;
            for i in k + 1..N {
                if w[k][i].abs() > w[k][p].abs() {
                    p = i;
                }
            }
            let pivot = w[k][p];
            if !(pivot.is_finite() && pivot != 0.0) {
                return false;
            }
            if p != k {
                for col in w.iter_mut() {
                    col.swap(k, p);
                }
                order.swap(k, p);
            }
            let inv = 1.0 / pivot;
            if N > 8 {
                // Column by column: contiguous and vectorised; each entry
                // gets the same single update as row by row below.
                for i in k + 1..N {
                    w[k][i] *= inv;
                }
                let (left, right) = w.split_at_mut(k + 1);
                let lk = &left[k];
                for col in right.iter_mut() {
                    let ukj = col[k];
                    for i in k + 1..N {
                        col[i] = mul_add::<FUSED>(-lk[i], ukj, col[i]);
                    }
                }
            } else {
                // Row by row, which unrolls best at these sizes.
                for i in k + 1..N {
                    let l = w[k][i] * inv;
                    w[k][i] = l;
                    for j in k + 1..N {
                        w[j][i] = mul_add::<FUSED>(-l, w[j][k], w[j][i]);
                    }
                }
            }
        }
        // Row-major copies of P·B: the row operations of the substitutions
        // are then SIMD operations across the 2N right-hand sides.
        let mut x1: [[f64; N]; N] =
            std::array::from_fn(|i| std::array::from_fn(|c| b1[c][order[i]]));
        let mut x2: [[f64; N]; N] =
            std::array::from_fn(|i| std::array::from_fn(|c| b2[c][order[i]]));
        // L Y = P B (unit lower).
        for k in 0..N {
            for i in k + 1..N {
                let l = w[k][i];
                for c in 0..N {
                    x1[i][c] = mul_add::<FUSED>(-l, x1[k][c], x1[i][c]);
                    x2[i][c] = mul_add::<FUSED>(-l, x2[k][c], x2[i][c]);
                }
            }
        }
        // U X = Y, one reciprocal per pivot (N divisions instead of 2N²).
        for k in (0..N).rev() {
            for j in k + 1..N {
                let u = w[j][k];
                for c in 0..N {
                    x1[k][c] = mul_add::<FUSED>(-u, x1[j][c], x1[k][c]);
                    x2[k][c] = mul_add::<FUSED>(-u, x2[j][c], x2[k][c]);
                }
            }
            let inv = 1.0 / w[k][k];
            for c in 0..N {
                x1[k][c] *= inv;
                x2[k][c] *= inv;
            }
        }
        for c in 0..N {
            for i in 0..N {
                b1[c][i] = x1[i][c];
                b2[c][i] = x2[i][c];
            }
        }
        true
    }
}

/// a·b + c, fused (one rounding, one instruction) when the CPU has FMA.
#[inline(always)]
fn mul_add<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// Column-major buffers of run-time size n.
struct Dyn(usize);

impl Kernel for Dyn {
    type M = Vec<f64>;

    fn load(&self, v: &[f64]) -> Self::M {
        v.to_vec()
    }

    fn store(&self, m: &Self::M) -> Vec<f64> {
        m.clone()
    }

    fn gemm(&self, c: &mut Self::M, acc: bool, a: &Self::M, ta: Op, b: &Self::M, tb: Op) {
        let n = self.0;
        gemm(c, acc, a, ta, b, tb, (n, n, n));
    }

    fn add_identity(&self, m: &mut Self::M) {
        for i in 0..self.0 {
            m[i + i * self.0] += 1.0;
        }
    }

    fn add_assign(&self, m: &mut Self::M, d: &Self::M) {
        for (x, y) in m.iter_mut().zip(d) {
            *x += y;
        }
    }

    fn symmetrise(&self, m: &mut Self::M) {
        symmetrise_slice(m, self.0);
    }

    fn norm_1(&self, m: &Self::M) -> f64 {
        norm_1_slice(m, self.0)
    }

    fn finite(&self, m: &Self::M) -> bool {
        m.iter().all(|v| v.is_finite())
    }

    fn solve2(&self, w: &mut Self::M, b1: &mut Self::M, b2: &mut Self::M) -> bool {
        solve_in_place(w, self.0, &mut [b1, b2])
    }
}

/// Runs SDA from A₀ = `a`, G₀ = `g`, H₀ = `h` (column-major n×n); returns (P, steps).
///
/// Compiled for the best instruction set the CPU has (pulp's runtime
/// dispatch), with the stack kernel for n ∈ {2, 4, 6, 8}.
pub(crate) fn doubling(
    a: &[f64],
    g: &[f64],
    h: &[f64],
    n: usize,
    options: &DareOptions,
) -> Result<(Vec<f64>, usize)> {
    pulp::Arch::new().dispatch(Sda {
        a,
        g,
        h,
        n,
        options,
    })
}

struct Sda<'a> {
    a: &'a [f64],
    g: &'a [f64],
    h: &'a [f64],
    n: usize,
    options: &'a DareOptions,
}

impl pulp::WithSimd for Sda<'_> {
    type Output = Result<(Vec<f64>, usize)>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let Self {
            a,
            g,
            h,
            n,
            options,
        } = self;
        let Some(&size) = FIXED_SIZES.iter().find(|&&s| s >= n) else {
            return run(&Dyn(n), a, g, h, options);
        };
        if size == n {
            return fixed(size, a, g, h, options);
        }
        // A ⊕ 0, G ⊕ 0, H ⊕ 0: the padding stays zero in every iterate (the
        // padded block of W = I + GH is I), and P = Pₙ ⊕ 0.
        let pad = |x: &[f64]| {
            let mut y = vec![0.0; size * size];
            for j in 0..n {
                y[j * size..j * size + n].copy_from_slice(&x[j * n..(j + 1) * n]);
            }
            y
        };
        let (p, iterations) = fixed(size, &pad(a), &pad(g), &pad(h), options)?;
        let mut out = vec![0.0; n * n];
        for j in 0..n {
            out[j * n..(j + 1) * n].copy_from_slice(&p[j * size..j * size + n]);
        }
        Ok((out, iterations))
    }
}

/// The sizes the stack kernel is compiled for; other n ≤ 32 are padded to
/// the next one (at most (n+8)²/n² more work), larger n use the buffers.
const FIXED_SIZES: [usize; 8] = [2, 4, 6, 8, 12, 16, 24, 32];

/// [`run`] with the stack kernel of one of [`FIXED_SIZES`].
#[inline(always)]
fn fixed(
    size: usize,
    a: &[f64],
    g: &[f64],
    h: &[f64],
    options: &DareOptions,
) -> Result<(Vec<f64>, usize)> {
    macro_rules! sizes {
        ($($n:literal),*) => {
            match (size, has_fma()) {
                $(
                    ($n, true) => run(&Fixed::<$n, true>, a, g, h, options),
                    ($n, false) => run(&Fixed::<$n, false>, a, g, h, options),
                )*
                _ => run(&Dyn(size), a, g, h, options),
            }
        };
    }
    sizes!(2, 4, 6, 8, 12, 16, 24, 32)
}

/// The doubling iteration (see the module docs of `riccati`).
#[inline(always)]
fn run<K: Kernel>(
    k: &K,
    a: &[f64],
    g: &[f64],
    h: &[f64],
    options: &DareOptions,
) -> Result<(Vec<f64>, usize)> {
    iterate(k, a, g, h, options, true)
}

/// [`run`]; without `predict`, only a change ≤ the tolerance stops it (the
/// tests' reference for [`converged`]).
#[inline(always)]
fn iterate<K: Kernel>(
    k: &K,
    a: &[f64],
    g: &[f64],
    h: &[f64],
    options: &DareOptions,
    predict: bool,
) -> Result<(Vec<f64>, usize)> {
    let mut ak = k.load(a);
    let mut g = k.load(g);
    let mut h = k.load(h);
    let mut w = k.load(a);
    let mut w_inv_a = k.load(a);
    let mut w_inv_g = k.load(a);
    let mut t = k.load(a);
    let mut delta = k.load(a);
    let mut change = f64::INFINITY;
    for iteration in 1..=options.max_iterations {
        // W = I + G H
        k.gemm(&mut w, false, &g, Op::N, &h, Op::N);
        k.add_identity(&mut w);
        // W⁻¹Aₖ and W⁻¹Gₖ from one factorisation.
        w_inv_a.clone_from(&ak);
        w_inv_g.clone_from(&g);
        if !k.solve2(&mut w, &mut w_inv_a, &mut w_inv_g) {
            return Err(LqrError::Breakdown {
                iteration,
                reason: "I + GH is singular",
            });
        }
        // ΔH = Aₖᵀ Hₖ W⁻¹Aₖ
        k.gemm(&mut t, false, &h, Op::N, &w_inv_a, Op::N);
        k.gemm(&mut delta, false, &ak, Op::T, &t, Op::N);
        // Gₖ₊₁ = Gₖ + Aₖ (W⁻¹Gₖ) Aₖᵀ
        k.gemm(&mut t, false, &w_inv_g, Op::N, &ak, Op::T);
        k.gemm(&mut g, true, &ak, Op::N, &t, Op::N);
        k.symmetrise(&mut g);
        // Aₖ₊₁ = Aₖ W⁻¹Aₖ
        k.gemm(&mut t, false, &ak, Op::N, &w_inv_a, Op::N);
        std::mem::swap(&mut ak, &mut t);
        k.add_assign(&mut h, &delta);
        k.symmetrise(&mut h);
        let h_norm = k.norm_1(&h);
        if !h_norm.is_finite() || !k.finite(&g) {
            return Err(LqrError::Breakdown {
                iteration,
                reason: "the iterates overflowed",
            });
        }
        let previous = change;
        change = k.norm_1(&delta) / h_norm.max(f64::MIN_POSITIVE);
        if change <= options.tolerance
            || (predict && converged(change, previous, options.tolerance))
        {
            return Ok((k.store(&h), iteration));
        }
    }
    Err(LqrError::NoConvergence {
        iterations: options.max_iterations,
        change,
    })
}

/// Whether Hₖ₊₁ is converged although the step that made it changed H by
/// more than `tolerance`: in SDA's quadratic regime the error of Hₖ is
/// eₖ ≈ c·r^(2^k), so ΔHₖ ≈ eₖ and the next change is predicted without
/// the constant c as eₖ₊₁ ≈ eₖ·(eₖ/eₖ₋₁)². When that prediction is below
/// `tolerance` (with a factor 10 to spare), the step that would only confirm
/// it is skipped: one doubling fewer, and a P that differs from the
/// confirmed one at the level of the tolerance (tested). Only once the
/// changes fall fast (below 10⁻³ of ‖H‖ and below the previous, finite,
/// change): before the quadratic regime the ratio says nothing.
fn converged(change: f64, previous: f64, tolerance: f64) -> bool {
    change <= 1e-3 && previous.is_finite() && change < previous && {
        let rate = change / previous;
        change * rate * rate <= 0.1 * tolerance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lightly damped rotation per 2×2 block (a plain 0.99 for an odd last
    /// state), coupled to the next block; one input on the last state,
    /// R = 0.01 (G = 100·eₙeₙᵀ); H = Q = I.
    fn problem(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut a = vec![0.0; n * n];
        for b in 0..n / 2 {
            let (s, c) = (0.05 * (1 + b) as f64).sin_cos();
            let (i, r) = (2 * b, 0.999);
            a[i + i * n] = r * c;
            a[i + 1 + (i + 1) * n] = r * c;
            a[i + (i + 1) * n] = -r * s;
            a[i + 1 + i * n] = r * s;
            if i + 2 < n {
                a[i + (i + 2) * n] = 0.01;
            }
        }
        if n % 2 == 1 {
            a[n * n - 1] = 0.99;
        }
        let mut g = vec![0.0; n * n];
        g[n * n - 1] = 100.0;
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            h[i + i * n] = 1.0;
        }
        (a, g, h)
    }

    fn assert_close(p: &[f64], reference: &[f64], what: &str) {
        let norm = reference.iter().map(|v| v * v).sum::<f64>().sqrt();
        let diff = p
            .iter()
            .zip(reference)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt();
        assert_eq!(p.len(), reference.len(), "{what}");
        assert!(diff <= 1e-11 * norm, "{what}: {diff:e} vs ‖P‖ {norm:e}");
    }

    /// Every stack kernel, with and without FMA, gives the buffers' P to
    /// rounding, whichever the CPU running the tests would pick.
    #[test]
    fn every_kernel_agrees() {
        let o = DareOptions::default();
        macro_rules! check {
            ($($n:literal),*) => {$({
                let (a, g, h) = problem($n);
                let (p_dyn, _) = run(&Dyn($n), &a, &g, &h, &o).unwrap();
                let (p, _) = run(&Fixed::<$n, true>, &a, &g, &h, &o).unwrap();
                assert_close(&p, &p_dyn, concat!("fused, n = ", $n));
                let (p, _) = run(&Fixed::<$n, false>, &a, &g, &h, &o).unwrap();
                assert_close(&p, &p_dyn, concat!("unfused, n = ", $n));
            })*};
        }
        check!(2, 4, 6, 8, 12, 16, 24, 32);
    }

    /// The predicted stop ([`converged`]) saves the confirming doubling and
    /// returns the P of the plain rule (change ≤ 1e-14) to ≤ 1e-13 relative,
    /// on every kernel size, lightly damped (ρ ≈ 0.999) and less so.
    #[test]
    fn predicted_stop_saves_a_step_and_keeps_p() {
        let o = DareOptions::default();
        let mut saved = 0;
        macro_rules! check {
            ($($n:literal),*) => {$({
                for damping in [0.999, 0.9] {
                    let (mut a, g, h) = problem($n);
                    a.iter_mut().for_each(|v| *v *= damping / 0.999);
                    let k = Fixed::<$n, true>;
                    let (p, steps) = iterate(&k, &a, &g, &h, &o, true).unwrap();
                    let (p_ref, steps_ref) = iterate(&k, &a, &g, &h, &o, false).unwrap();
                    let what = format!("n = {}, damping {damping}", $n);
                    assert!(steps <= steps_ref, "{what}: {steps} vs {steps_ref} steps");
                    saved += steps_ref - steps;
                    let norm = p_ref.iter().map(|v| v * v).sum::<f64>().sqrt();
                    let diff = p.iter().zip(&p_ref).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
                    assert!(diff <= 1e-13 * norm, "{what}: {diff:e} vs ‖P‖ {norm:e}");
                }
            })*};
        }
        check!(2, 4, 6, 8, 12, 16, 24, 32);
        assert!(saved >= 8, "{saved} doublings saved in 16 problems");
        // Not before the quadratic regime, and never on a rising change.
        assert!(!converged(0.5, 1.0, 1e-14));
        assert!(!converged(1e-4, 1e-5, 1e-14));
        assert!(!converged(1e-4, f64::INFINITY, 1e-14));
        assert!(converged(1e-8, 1e-4, 1e-14));
        assert!(!converged(1e-6, 1e-3, 1e-14));
    }

    /// Sizes between the compiled ones are padded with zero states; the
    /// result is the unpadded problem's P.
    #[test]
    fn padded_sizes_agree_with_buffers() {
        let o = DareOptions::default();
        for n in [1usize, 3, 5, 7, 9, 10, 13, 17, 20, 23, 25, 31, 33] {
            let (a, g, h) = problem(n);
            let (p_dyn, _) = run(&Dyn(n), &a, &g, &h, &o).unwrap();
            let (p, _) = doubling(&a, &g, &h, n, &o).unwrap();
            assert_close(&p, &p_dyn, &format!("n = {n}"));
        }
    }
}
