//! The SDA loop, written once over a [`Kernel`] with two implementations:
//! [`Fixed`] keeps n×n matrices in stack arrays of a compile-time size (n ≤ 8:
//! fully unrolled, no allocation, no bounds checks, fused multiply–adds where
//! the CPU has them), [`Dyn`] works on
//! column-major buffers with `quell_linalg::dense` (faer above 8 rows).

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
        let mut out = if acc { *c } else { [[0.0; N]; N] };
        for j in 0..N {
            for p in 0..N {
                let bpj = if tb == Op::N { b[j][p] } else { b[p][j] };
                for i in 0..N {
                    let aip = if ta == Op::N { a[p][i] } else { a[i][p] };
                    out[j][i] = mul_add::<FUSED>(aip, bpj, out[j][i]);
                }
            }
        }
        *c = out;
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
            for i in k + 1..N {
                let l = w[k][i] * inv;
                w[k][i] = l;
                for j in k + 1..N {
                    w[j][i] = mul_add::<FUSED>(-l, w[j][k], w[j][i]);
                }
            }
        }
        // Row-major copies of P·B: the row operations of the substitutions
        // are then SIMD operations across the 2N right-hand sides.
        let mut x1 = [[0.0; N]; N];
        let mut x2 = [[0.0; N]; N];
        for (i, &r) in order.iter().enumerate() {
            for c in 0..N {
                x1[i][c] = b1[c][r];
                x2[i][c] = b2[c][r];
            }
        }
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
        match (n, has_fma()) {
            (2, true) => run(&Fixed::<2, true>, a, g, h, options),
            (2, false) => run(&Fixed::<2, false>, a, g, h, options),
            (4, true) => run(&Fixed::<4, true>, a, g, h, options),
            (4, false) => run(&Fixed::<4, false>, a, g, h, options),
            (6, true) => run(&Fixed::<6, true>, a, g, h, options),
            (6, false) => run(&Fixed::<6, false>, a, g, h, options),
            (8, true) => run(&Fixed::<8, true>, a, g, h, options),
            (8, false) => run(&Fixed::<8, false>, a, g, h, options),
            _ => run(&Dyn(n), a, g, h, options),
        }
    }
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
        change = k.norm_1(&delta) / h_norm.max(f64::MIN_POSITIVE);
        if change <= options.tolerance {
            return Ok((k.store(&h), iteration));
        }
    }
    Err(LqrError::NoConvergence {
        iterations: options.max_iterations,
        change,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kernel (stack arrays with and without FMA, buffers) gives the
    /// same P to rounding, whichever the CPU running the tests would pick.
    #[test]
    fn every_kernel_agrees() {
        for n in [2usize, 4, 6, 8] {
            // A lightly damped rotation per 2×2 block, one input on the first state.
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
            // G = b bᵀ / r with b = (0, …, 0, 1): R = 0.01; H = Q = I.
            let mut g = vec![0.0; n * n];
            g[n * n - 1] = 100.0;
            let mut h = vec![0.0; n * n];
            for i in 0..n {
                h[i + i * n] = 1.0;
            }
            let o = DareOptions::default();
            let (p_dyn, _) = run(&Dyn(n), &a, &g, &h, &o).unwrap();
            let results = match n {
                2 => [
                    run(&Fixed::<2, true>, &a, &g, &h, &o),
                    run(&Fixed::<2, false>, &a, &g, &h, &o),
                ],
                4 => [
                    run(&Fixed::<4, true>, &a, &g, &h, &o),
                    run(&Fixed::<4, false>, &a, &g, &h, &o),
                ],
                6 => [
                    run(&Fixed::<6, true>, &a, &g, &h, &o),
                    run(&Fixed::<6, false>, &a, &g, &h, &o),
                ],
                _ => [
                    run(&Fixed::<8, true>, &a, &g, &h, &o),
                    run(&Fixed::<8, false>, &a, &g, &h, &o),
                ],
            };
            let norm = p_dyn.iter().map(|v| v * v).sum::<f64>().sqrt();
            for (fused, r) in [true, false].into_iter().zip(results) {
                let (p, _) = r.unwrap();
                let diff = p
                    .iter()
                    .zip(&p_dyn)
                    .map(|(x, y)| (x - y).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    diff <= 1e-11 * norm,
                    "n = {n}, fused = {fused}: {diff:e} vs ‖P‖ {norm:e}"
                );
            }
        }
    }
}
