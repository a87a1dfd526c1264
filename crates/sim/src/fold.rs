//! The folding hot path.

use faer::MatRef;
use quell_linalg::dense::{gemm, has_fma, Op};

use crate::{Result, SimError};

/// Calls `$kernel::<N, FUSED>(args…)` for the compile-time sizes N ∈ {2, 4,
/// 6, 8, 12, 16} of the state, `$fallback` for any other n.
macro_rules! by_size {
    ($n:expr, $fused:expr, $kernel:ident, ($($arg:expr),*), $fallback:expr) => {
        match ($n, $fused) {
            (2, true) => $kernel::<2, true>($($arg),*),
            (2, false) => $kernel::<2, false>($($arg),*),
            (4, true) => $kernel::<4, true>($($arg),*),
            (4, false) => $kernel::<4, false>($($arg),*),
            (6, true) => $kernel::<6, true>($($arg),*),
            (6, false) => $kernel::<6, false>($($arg),*),
            (8, true) => $kernel::<8, true>($($arg),*),
            (8, false) => $kernel::<8, false>($($arg),*),
            (12, true) => $kernel::<12, true>($($arg),*),
            (12, false) => $kernel::<12, false>($($arg),*),
            (16, true) => $kernel::<16, true>($($arg),*),
            (16, false) => $kernel::<16, false>($($arg),*),
            _ => $fallback,
        }
    };
}

/// Samples per block in [`fold`]. Eight independent columns give the CPU
/// enough independent multiply–adds to hide their latency.
const BLOCK: usize = 8;

/// N = round(horizon / dt), the number of samples k = 0 … N−1.
///
/// Fails unless dt > 0, horizon ≥ dt (at least one sample) and N ≤ 10⁹.
pub fn samples(horizon: f64, dt: f64) -> Result<usize> {
    let err = |rule| SimError::Horizon { horizon, dt, rule };
    if !(dt.is_finite() && dt > 0.0) {
        return Err(err("dt must be finite and > 0"));
    }
    if !(horizon.is_finite() && horizon >= dt) {
        return Err(err("the horizon must be finite and ≥ dt"));
    }
    let n = (horizon / dt).round();
    if n > 1e9 {
        return Err(err("more than 10⁹ samples"));
    }
    Ok(n as usize)
}

fn check(phi: MatRef<'_, f64>, x0: &[f64]) -> Result<()> {
    let n = phi.nrows();
    if phi.ncols() != n {
        return Err(SimError::Dimension {
            what: "transition matrix",
            expected: "square".into(),
            got: format!("{}×{}", phi.nrows(), phi.ncols()),
        });
    }
    if x0.len() != n {
        return Err(SimError::Dimension {
            what: "initial state",
            expected: format!("{n} entries"),
            got: format!("{} entries", x0.len()),
        });
    }
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(SimError::NonFinite {
            what: "initial state",
        });
    }
    if !(0..n).all(|j| (0..n).all(|i| phi[(i, j)].is_finite())) {
        return Err(SimError::NonFinite {
            what: "transition matrix",
        });
    }
    Ok(())
}

/// Σₖ₌₀^{N−1} f(x(k)) with x(k+1) = Φ x(k), by the straightforward loop.
///
/// The reference for [`fold`]; also the faster choice for very short horizons.
pub fn fold_naive(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    f: impl Fn(&[f64]) -> f64,
) -> Result<f64> {
    check(phi, x0)?;
    let n = x0.len();
    let a = dense(phi);
    let mut x = x0.to_vec();
    let mut next = vec![0.0; n];
    let mut acc = 0.0;
    for _ in 0..steps {
        acc += f(&x);
        mat_vec(&a, n, &x, &mut next);
        std::mem::swap(&mut x, &mut next);
    }
    Ok(acc)
}

/// Σₖ₌₀^{N−1} f(x(k)) with x(k+1) = Φ x(k), nothing stored.
///
/// f must not depend on the order in which samples are visited: the samples
/// k, k+8, k+16, … are advanced together as columns of one block by Φ⁸, so
/// the sum is the same to rounding (≲ 10⁻¹³ relative for stable Φ; tested)
/// as [`fold_naive`]'s. Eight independent columns, eight partial sums,
/// fixed-size kernels for n ≤ 16 and AVX2/FMA when the CPU has them keep the
/// loop bound by throughput rather than latency: about 1 ns per step at n = 4.
pub fn fold(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    f: impl Fn(&[f64]) -> f64,
) -> Result<f64> {
    check(phi, x0)?;
    let n = x0.len();
    if steps < 4 * BLOCK || n == 0 {
        return fold_naive(phi, x0, steps, f);
    }
    Ok(pulp::Arch::new().dispatch(Blocked {
        phi,
        x0,
        steps,
        fused: has_fma(),
        f: &f,
    }))
}

/// The blocked loop as a pulp operation, so that it is compiled for the
/// instruction set found at run time (AVX2 and FMA where available); the
/// preparation (Φ⁸ in double-double) runs inside it too, so that its fused
/// multiply–adds are single instructions rather than library calls.
struct Blocked<'a, F> {
    phi: MatRef<'a, f64>,
    x0: &'a [f64],
    steps: usize,
    fused: bool,
    f: &'a F,
}

impl<F: Fn(&[f64]) -> f64> pulp::WithSimd for Blocked<'_, F> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        let Self {
            phi,
            x0,
            steps,
            fused,
            f,
        } = self;
        let n = x0.len();
        let (first, power) = prepare(phi, x0);
        let (power, block) = (&power[..], &first[..]);
        by_size!(
            n,
            fused,
            blocked_fixed,
            (power, block, steps, f),
            blocked_dyn(power, block, n, steps, f)
        )
    }
}

/// The blocked loop for a compile-time size N: the block lives in registers.
#[inline(always)]
fn blocked_fixed<const N: usize, const FUSED: bool>(
    power: &[f64],
    first: &[f64],
    steps: usize,
    f: &impl Fn(&[f64]) -> f64,
) -> f64 {
    let mut p = [[0.0; N]; N];
    for (j, col) in p.iter_mut().enumerate() {
        col.copy_from_slice(&power[j * N..(j + 1) * N]);
    }
    let mut x = [[0.0; N]; BLOCK];
    for (c, col) in x.iter_mut().enumerate() {
        col.copy_from_slice(&first[c * N..(c + 1) * N]);
    }
    let mut acc = [0.0; BLOCK];
    let mut start = 0;
    while start + BLOCK <= steps {
        for c in 0..BLOCK {
            acc[c] += f(&x[c]);
        }
        let mut next = [[0.0; N]; BLOCK];
        for c in 0..BLOCK {
            for j in 0..N {
                let s = x[c][j];
                for i in 0..N {
                    next[c][i] = if FUSED {
                        p[j][i].mul_add(s, next[c][i])
                    } else {
                        next[c][i] + p[j][i] * s
                    };
                }
            }
        }
        x = next;
        start += BLOCK;
    }
    for c in 0..steps - start {
        acc[c] += f(&x[c]);
    }
    acc.iter().sum()
}

/// The blocked loop for any n, with the block product by `quell_linalg::dense::gemm`.
#[inline(always)]
fn blocked_dyn(
    power: &[f64],
    first: &[f64],
    n: usize,
    steps: usize,
    f: &impl Fn(&[f64]) -> f64,
) -> f64 {
    let mut block = first.to_vec();
    let mut next = vec![0.0; n * BLOCK];
    let mut acc = [0.0; BLOCK];
    let mut start = 0;
    while start < steps {
        let live = (steps - start).min(BLOCK);
        for (c, a) in acc.iter_mut().enumerate().take(live) {
            *a += f(&block[c * n..(c + 1) * n]);
        }
        start += BLOCK;
        if start < steps {
            gemm(&mut next, false, power, Op::N, &block, Op::N, (n, n, BLOCK));
            std::mem::swap(&mut block, &mut next);
        }
    }
    acc.iter().sum()
}

/// Σₖ₌₀^{N−1} Σᵢ₌₀^{m−1} h(xᵢ(k)) with x(k+1) = Φ x(k): a separable sum over
/// the first `entries` = m states, e.g. h = |·| over the displacements for
/// the paper's J. Nothing is stored.
///
/// This is the fastest path. A block of B = C·L consecutive samples (L SIMD
/// lanes, C independent chains) is kept as C sets of n SIMD rows: row i of
/// chain c holds state i of samples k + cL … k + cL + L − 1. The block
/// advances by x ← Φᴮ x, one broadcast multiply–add per entry of Φᴮ and row,
/// and h is applied to whole rows. The C chains are independent, so the
/// multiply–add latency of one row product (n deep) overlaps with the
/// others'. Agrees with [`fold_naive`] to rounding (tested to 1e-12 relative).
pub fn fold_entries(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    entries: usize,
    h: impl Fn(f64) -> f64,
) -> Result<f64> {
    check(phi, x0)?;
    let n = x0.len();
    if entries > n {
        return Err(SimError::Dimension {
            what: "entries",
            expected: format!("at most {n}"),
            got: entries.to_string(),
        });
    }
    let sum = |x: &[f64]| x[..entries].iter().map(|&v| h(v)).sum::<f64>();
    let size = ROW_SIZES.iter().copied().find(|&s| s >= n);
    let Some(size) = size.filter(|_| n > 0 && steps >= 4 * MAX_ROW_BLOCK) else {
        return fold(phi, x0, steps, sum);
    };
    // Other n are padded to the next compiled size with zero states: Φ ⊕ 0
    // keeps them zero, and h sees only the first `entries` ≤ n states.
    let mut padded = vec![0.0; size * size];
    for j in 0..n {
        for i in 0..n {
            padded[i + j * size] = phi[(i, j)];
        }
    }
    let mut x = x0.to_vec();
    x.resize(size, 0.0);
    Ok(pulp::Arch::new().dispatch(Rows {
        phi: &padded,
        x0: &x,
        steps,
        entries,
        h: &h,
    }))
}

/// The state sizes the row kernel is compiled for; other n ≤ 32 are padded
/// to the next one (at most (n+4)²/n² more work), larger n take [`fold`].
const ROW_SIZES: [usize; 10] = [2, 4, 6, 8, 12, 16, 20, 24, 28, 32];

/// The largest block [`fold_entries`] uses: 8 lanes × 4 chains.
const MAX_ROW_BLOCK: usize = 32;

/// The row-layout blocked loop as a pulp operation, compiled for the
/// instruction set found at run time; the preparation (Φᴮ in double-double)
/// runs inside it too, so its fused multiply–adds are single instructions.
struct Rows<'a, H> {
    phi: &'a [f64],
    x0: &'a [f64],
    steps: usize,
    entries: usize,
    h: &'a H,
}

impl<H: Fn(f64) -> f64> pulp::WithSimd for Rows<'_, H> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> f64 {
        // Chains per size: enough independent rows to cover the n-deep
        // multiply–add latency, few enough to stay in the 16/32 registers.
        match self.x0.len() {
            2 => rows_simd::<S, 2, 4>(simd, self),
            4 => rows_simd::<S, 4, 2>(simd, self),
            6 => rows_simd::<S, 6, 2>(simd, self),
            8 => rows_simd::<S, 8, 1>(simd, self),
            12 => rows_simd::<S, 12, 1>(simd, self),
            16 => rows_simd::<S, 16, 1>(simd, self),
            20 => rows_simd::<S, 20, 1>(simd, self),
            24 => rows_simd::<S, 24, 1>(simd, self),
            28 => rows_simd::<S, 28, 1>(simd, self),
            32 => rows_simd::<S, 32, 1>(simd, self),
            // fold_entries dispatches only ROW_SIZES.
            _ => f64::NAN,
        }
    }
}

/// The row-layout loop for n = N states and C chains of L = `S::F64_LANES`.
#[inline(always)]
fn rows_simd<S: pulp::Simd, const N: usize, const C: usize>(
    simd: S,
    Rows {
        phi,
        x0,
        steps,
        entries,
        h,
    }: Rows<'_, impl Fn(f64) -> f64>,
) -> f64 {
    let lanes = S::F64_LANES;
    let block = C * lanes;
    // x(0) … x(B−1) by plain steps, laid out as rows: first[(c·N + i)·L + l]
    // = state i of sample c·L + l.
    let mut first = [[0.0; N]; MAX_ROW_BLOCK];
    let first = first.as_flattened_mut();
    let mut x = [0.0; N];
    x.copy_from_slice(x0);
    for k in 0..block {
        let (c, l) = (k / lanes, k % lanes);
        for (i, &xi) in x.iter().enumerate() {
            first[(c * N + i) * lanes + l] = xi;
        }
        let mut next = [0.0; N];
        mat_vec(phi, N, &x, &mut next);
        x = next;
    }
    // p[i][j] = Φᴮ(i, j).
    let power = power_dd::<N>(phi, block.trailing_zeros());
    let mut p = [[0.0; N]; N];
    for (i, row) in p.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = power[j][i];
        }
    }

    let zero = simd.splat_f64s(0.0);
    let (rows_in, _) = S::as_simd_f64s(&first[..block * N]);
    let mut x = [[zero; N]; C];
    for (c, chain) in x.iter_mut().enumerate() {
        chain.copy_from_slice(&rows_in[c * N..(c + 1) * N]);
    }
    // One accumulator per row: the sums' add chains stay short.
    let mut acc = [zero; N];
    let mut start = 0;
    while start + block <= steps {
        for chain in &x {
            for i in 0..N {
                if i < entries {
                    acc[i] = simd.add_f64s(acc[i], mapped::<S>(chain[i], h));
                }
            }
        }
        let mut next = [[zero; N]; C];
        for (out, chain) in next.iter_mut().zip(&x) {
            for (o, p_row) in out.iter_mut().zip(&p) {
                let mut s = simd.mul_f64s(simd.splat_f64s(p_row[0]), chain[0]);
                for j in 1..N {
                    s = simd.mul_add_e_f64s(simd.splat_f64s(p_row[j]), chain[j], s);
                }
                *o = s;
            }
        }
        x = next;
        start += block;
    }
    let mut total: f64 = acc[..entries]
        .iter()
        .map(|&a| simd.reduce_sum_f64s(a))
        .sum();
    // The last, partial block: samples start … steps − 1.
    for (c, chain) in x.iter().enumerate() {
        for row in &chain[..entries] {
            let row: &[f64] = pulp::bytemuck::cast_slice(std::slice::from_ref(row));
            for (l, &v) in row.iter().enumerate() {
                if start + c * lanes + l < steps {
                    total += h(v);
                }
            }
        }
    }
    total
}

/// h(x), lane by lane.
#[inline(always)]
fn mapped<S: pulp::Simd>(mut x: S::f64s, h: &impl Fn(f64) -> f64) -> S::f64s {
    let lanes: &mut [f64] = pulp::bytemuck::cast_slice_mut(std::slice::from_mut(&mut x));
    for v in lanes {
        *v = h(*v);
    }
    x
}

/// Φ^(2^squarings) for a column-major N×N Φ, rounded once from double-double.
///
/// The power is applied N/B times, so its rounding error accumulates: it is
/// computed in double-double arithmetic (squarings with error-free products
/// and sums) and rounded once, which keeps the blocked folds as accurate as
/// the naive loop even for non-normal Φ.
#[inline(always)]
fn power_dd<const N: usize>(phi: &[f64], squarings: u32) -> [[f64; N]; N] {
    let mut hi = [[0.0; N]; N];
    hi.as_flattened_mut().copy_from_slice(&phi[..N * N]);
    let mut lo = [[0.0; N]; N];
    for _ in 0..squarings {
        let (mut h2, mut l2) = ([[0.0; N]; N], [[0.0; N]; N]);
        dd_square(
            hi.as_flattened(),
            lo.as_flattened(),
            h2.as_flattened_mut(),
            l2.as_flattened_mut(),
            N,
        );
        (hi, lo) = (h2, l2);
    }
    hi
}

/// The first block x(0) … x(7) (column j = x(j), by plain steps) and Φ⁸,
/// for [`fold`] at any n (see [`power_dd`] for why Φ⁸ is double-double).
#[inline(always)]
fn prepare(phi: MatRef<'_, f64>, x0: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = x0.len();
    let a = dense(phi);
    let mut block = vec![0.0; n * BLOCK];
    block[..n].copy_from_slice(x0);
    for j in 1..BLOCK {
        let (done, rest) = block.split_at_mut(j * n);
        mat_vec(&a, n, &done[(j - 1) * n..], &mut rest[..n]);
    }
    let mut hi = a;
    let mut lo = vec![0.0; n * n];
    let (mut h2, mut l2) = (vec![0.0; n * n], vec![0.0; n * n]);
    for _ in 0..BLOCK.trailing_zeros() {
        dd_square(&hi, &lo, &mut h2, &mut l2, n);
        std::mem::swap(&mut hi, &mut h2);
        std::mem::swap(&mut lo, &mut l2);
    }
    (block, hi)
}

/// (out_hi + out_lo) = (hi + lo)² for column-major n×n double-double matrices.
///
/// Column j of the product accumulates over p = 0 … n−1 for all rows i at
/// once (the inner loop runs down contiguous columns), so the n TwoSum
/// chains of a column are independent and vectorise instead of waiting on
/// each other.
#[inline(always)]
fn dd_square(hi: &[f64], lo: &[f64], out_hi: &mut [f64], out_lo: &mut [f64], n: usize) {
    for j in 0..n {
        let s = &mut out_hi[j * n..(j + 1) * n];
        let e = &mut out_lo[j * n..(j + 1) * n];
        s.fill(0.0);
        e.fill(0.0);
        for p in 0..n {
            let (b_hi, b_lo) = (hi[p + j * n], lo[p + j * n]);
            let a_hi = &hi[p * n..(p + 1) * n];
            let a_lo = &lo[p * n..(p + 1) * n];
            for i in 0..n {
                // Error-free a_hi·b_hi = x + y, then the cross terms in the tail.
                let x = a_hi[i] * b_hi;
                let y = a_hi[i].mul_add(b_hi, -x);
                let (t, r) = two_sum(s[i], x);
                s[i] = t;
                e[i] += r + y + a_hi[i] * b_lo + a_lo[i] * b_hi;
            }
        }
        for i in 0..n {
            (s[i], e[i]) = two_sum(s[i], e[i]);
        }
    }
}

/// Knuth's TwoSum: a + b = s + e exactly.
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Column-major copy of Φ.
fn dense(phi: MatRef<'_, f64>) -> Vec<f64> {
    let n = phi.nrows();
    let mut a = Vec::with_capacity(n * n);
    for j in 0..phi.ncols() {
        for i in 0..n {
            a.push(phi[(i, j)]);
        }
    }
    a
}

/// y = A x for column-major n×n A.
#[inline]
fn mat_vec(a: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    y[..n].fill(0.0);
    // n = 0: nothing to do (and chunks_exact needs a non-zero size).
    for (col, &xj) in a.chunks_exact(n.max(1)).zip(x) {
        for (yi, &aij) in y[..n].iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn samples_rounds_and_rejects() {
        assert_eq!(samples(10.0, 0.001).unwrap(), 10_000);
        assert_eq!(samples(0.001, 0.001).unwrap(), 1);
        assert!(samples(0.0005, 0.001).is_err());
        assert!(samples(1.0, 0.0).is_err());
        assert!(samples(f64::NAN, 0.1).is_err());
    }

    #[test]
    fn geometric_series_is_exact() {
        // Φ = 0.5: Σ 0.5ᵏ over N samples = 2 (1 − 0.5ᴺ).
        let phi = mat![[0.5]];
        for steps in [1, 7, 8, 9, 33, 100] {
            let want = 2.0 * (1.0 - 0.5f64.powi(steps as i32));
            let got = fold(phi.as_ref(), &[1.0], steps, |x| x[0]).unwrap();
            assert!((got - want).abs() < 1e-15, "{steps}: {got} vs {want}");
        }
    }

    #[test]
    fn blocked_agrees_with_naive_on_rotation() {
        let (s, c) = 0.01f64.sin_cos();
        let r = 0.9995;
        let phi = mat![[r * c, -r * s, 0.0], [r * s, r * c, 0.0], [0.0, 0.0, 0.3]];
        for steps in [32, 33, 1000, 10_001] {
            let f = |x: &[f64]| x[0].abs() + x[2].abs();
            let a = fold(phi.as_ref(), &[1.0, 0.0, 1.0], steps, f).unwrap();
            let b = fold_naive(phi.as_ref(), &[1.0, 0.0, 1.0], steps, f).unwrap();
            assert!((a - b).abs() <= 1e-12 * b.abs(), "{steps}: {a} vs {b}");
        }
    }

    /// n×n, a rotation by θ·(b+1) scaled by r in each 2×2 block b, coupled
    /// to the next block by `coupling`: a lightly damped closed loop, the
    /// paper's regime.
    fn rotations(n: usize, theta: f64, r: f64, coupling: f64) -> faer::Mat<f64> {
        faer::Mat::from_fn(n, n, |i, j| {
            let (s, c) = (theta * (1 + i / 2) as f64).sin_cos();
            match (i / 2 == j / 2, i % 2, j % 2) {
                (true, 0, 0) | (true, 1, 1) => r * c,
                (true, 0, 1) => -r * s,
                (true, 1, 0) => r * s,
                _ if j == i + 2 => coupling,
                _ => 0.0,
            }
        })
    }

    #[test]
    fn every_fixed_size_kernel_agrees_with_naive() {
        for n in [2usize, 4, 6, 8, 10, 12, 16, 18] {
            let phi = rotations(n, 0.01, 0.9995, 1e-3);
            let x0: Vec<f64> = (0..n).map(|i| 1.0 - 0.1 * i as f64).collect();
            let f = |x: &[f64]| x[..n / 2].iter().map(|v| v.abs()).sum::<f64>();
            for steps in [32, 37, 128, 161, 1003, 10_000] {
                let a = fold(phi.as_ref(), &x0, steps, f).unwrap();
                let b = fold_naive(phi.as_ref(), &x0, steps, f).unwrap();
                let c = fold_entries(phi.as_ref(), &x0, steps, n / 2, f64::abs).unwrap();
                assert!(
                    (a - b).abs() <= 1e-12 * b.abs(),
                    "n = {n}, {steps} steps: {a} vs {b}"
                );
                assert!(
                    (c - b).abs() <= 1e-12 * b.abs(),
                    "rows, n = {n}, {steps} steps: {c} vs {b}"
                );
            }
        }
    }

    /// The row kernel on every instruction set this CPU can run, not only
    /// the one `Arch::new()` picks: the scalar fallback (1 lane), AVX2 (4)
    /// and AVX-512 (8) have different block sizes and tails.
    #[test]
    fn row_kernel_agrees_with_naive_on_every_instruction_set() {
        for n in ROW_SIZES {
            let phi = rotations(n, 0.02, 0.999, 2e-3);
            let x0: Vec<f64> = (0..n).map(|i| 0.5 - 0.07 * i as f64).collect();
            let a = dense(phi.as_ref());
            for steps in [128, 129, 1000, 4099] {
                for entries in [1, n / 2, n] {
                    let want = fold_naive(phi.as_ref(), &x0, steps, |x: &[f64]| {
                        x[..entries].iter().map(|v| v.abs()).sum()
                    })
                    .unwrap();
                    let op = || Rows {
                        phi: &a,
                        x0: &x0,
                        steps,
                        entries,
                        h: &f64::abs,
                    };
                    let mut got =
                        vec![("scalar", pulp::Simd::vectorize(pulp::Scalar::new(), op()))];
                    #[cfg(target_arch = "x86_64")]
                    {
                        if let Some(v3) = pulp::x86::V3::try_new() {
                            got.push(("avx2", pulp::Simd::vectorize(v3, op())));
                        }
                        if let Some(v4) = pulp::x86::V4::try_new() {
                            got.push(("avx512", pulp::Simd::vectorize(v4, op())));
                        }
                    }
                    for (isa, g) in got {
                        assert!(
                            (g - want).abs() <= 1e-12 * want,
                            "{isa}, n = {n}, {steps} steps, {entries} entries: {g} vs {want}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn rejects_bad_shapes() {
        let phi = mat![[0.5, 0.0], [0.0, 0.5]];
        assert!(matches!(
            fold(phi.as_ref(), &[1.0], 10, |x| x[0]),
            Err(SimError::Dimension {
                what: "initial state",
                ..
            })
        ));
        assert!(matches!(
            fold(phi.as_ref(), &[1.0, f64::NAN], 10, |x| x[0]),
            Err(SimError::NonFinite { .. })
        ));
    }
}
