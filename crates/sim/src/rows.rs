//! The row-layout kernels behind [`crate::fold_entries`] and
//! [`crate::fold_outputs`].
//!
//! A block of B = C·L consecutive samples (L SIMD lanes, C independent
//! chains) is kept as C sets of N SIMD rows: row i of chain c holds state i
//! of samples k + cL … k + cL + L − 1. The block advances by x ← Φᴮ x, one
//! broadcast multiply–add per entry of Φᴮ and row, and the summand is
//! formed on whole rows. The C chains are independent, so the multiply–add
//! latency of one row product (N deep) overlaps with the others'.

use pulp::Simd;

use crate::compiled::{at_size, Kernel};
use crate::double_double::power_dd;
use crate::fold::mat_vec;

/// The largest block: 8 lanes × 4 chains.
pub(crate) const MAX_ROW_BLOCK: usize = 32;

/// Σₖ Σ_{i<entries} h(xᵢ(k)) as a pulp operation, compiled for the
/// instruction set found at run time; the preparation (Φᴮ in double-double)
/// runs inside it too, so its fused multiply–adds are single instructions.
pub(crate) struct Entries<'a, H> {
    /// Column-major, at a compiled size (x0.len()).
    pub phi: &'a [f64],
    pub x0: &'a [f64],
    pub steps: usize,
    pub entries: usize,
    pub h: &'a H,
}

/// Σₖ Σᵢ h(yᵢ(k)), y(k) = C x(k), as a pulp operation. The states are
/// ordered so that the columns of C that are not zero come first.
pub(crate) struct Outputs<'a, H> {
    /// Column-major, at a compiled size N = x0.len().
    pub phi: &'a [f64],
    pub x0: &'a [f64],
    pub steps: usize,
    /// m × N, row-major: output i is Σ_{j<used} c[i·N + j] xⱼ.
    pub c: &'a [f64],
    /// The leading states the outputs read; the rest are skipped.
    pub used: usize,
    pub h: &'a H,
}

impl<H: Fn(f64) -> f64> pulp::WithSimd for Entries<'_, H> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> f64 {
        // The callers pad to a compiled size.
        at_size(self.x0.len(), (simd, self)).unwrap_or(f64::NAN)
    }
}

impl<H: Fn(f64) -> f64> pulp::WithSimd for Outputs<'_, H> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> f64 {
        at_size(self.x0.len(), (simd, self)).unwrap_or(f64::NAN)
    }
}

impl<S: Simd, H: Fn(f64) -> f64> Kernel for (S, Entries<'_, H>) {
    type Output = f64;

    #[inline(always)]
    fn run<const N: usize, const C: usize>(self) -> f64 {
        entries_simd::<S, N, C>(self.0, self.1)
    }
}

impl<S: Simd, H: Fn(f64) -> f64> Kernel for (S, Outputs<'_, H>) {
    type Output = f64;

    #[inline(always)]
    fn run<const N: usize, const C: usize>(self) -> f64 {
        outputs_simd::<S, N, C>(self.0, self.1)
    }
}

/// Σ over the leading `entries` state rows.
#[inline(always)]
fn entries_simd<S: Simd, const N: usize, const C: usize>(
    simd: S,
    Entries {
        phi,
        x0,
        steps,
        entries,
        h,
    }: Entries<'_, impl Fn(f64) -> f64>,
) -> f64 {
    let zero = simd.splat_f64s(0.0);
    // One accumulator per row: the sums' add chains stay short.
    let mut acc = [zero; N];
    let (last, live) = drive::<S, N, C>(simd, phi, x0, steps, |chain| {
        for i in 0..N {
            if i < entries {
                acc[i] = simd.add_f64s(acc[i], mapped::<S>(chain[i], h));
            }
        }
    });
    let mut total: f64 = acc[..entries]
        .iter()
        .map(|&a| simd.reduce_sum_f64s(a))
        .sum();
    for (c, chain) in last.iter().enumerate() {
        for &row in &chain[..entries] {
            add_live::<S>(&mut total, row, c, live, h);
        }
    }
    total
}

/// Σ over the output rows y = C x, formed from the first `used` state rows
/// after every block: N² + m·used multiply–adds per sample.
#[inline(always)]
fn outputs_simd<S: Simd, const N: usize, const C: usize>(
    simd: S,
    Outputs {
        phi,
        x0,
        steps,
        c,
        used,
        h,
    }: Outputs<'_, impl Fn(f64) -> f64>,
) -> f64 {
    let rows: Vec<[f64; N]> = c
        .chunks_exact(N)
        .map(|r| {
            let mut row = [0.0; N];
            row.copy_from_slice(r);
            row
        })
        .collect();
    let zero = simd.splat_f64s(0.0);
    // Four accumulators, outputs taken four at a time: short add chains
    // whatever m is.
    let mut acc = [zero; 4];
    let (last, live) = drive::<S, N, C>(simd, phi, x0, steps, |chain| {
        for group in rows.chunks(4) {
            for (a, row) in acc.iter_mut().zip(group) {
                *a = simd.add_f64s(*a, mapped::<S>(output::<S, N>(simd, row, chain, used), h));
            }
        }
    });
    let mut total: f64 = acc.iter().map(|&a| simd.reduce_sum_f64s(a)).sum();
    for (ch, chain) in last.iter().enumerate() {
        for row in &rows {
            add_live::<S>(
                &mut total,
                output::<S, N>(simd, row, chain, used),
                ch,
                live,
                h,
            );
        }
    }
    total
}

/// Σ_{j<used} row[j]·xⱼ on whole rows (row[0]·x₀ at least, 0 when used = 0
/// since the row is then zero).
#[inline(always)]
fn output<S: Simd, const N: usize>(
    simd: S,
    row: &[f64; N],
    chain: &[S::f64s; N],
    used: usize,
) -> S::f64s {
    let mut y = simd.mul_f64s(simd.splat_f64s(row[0]), chain[0]);
    for j in 1..N {
        if j < used {
            y = simd.mul_add_e_f64s(simd.splat_f64s(row[j]), chain[j], y);
        }
    }
    y
}

/// The row-layout loop for N states and C chains of L = `S::F64_LANES`
/// lanes: calls `whole` on every chain of every complete block, in order,
/// and returns the last (partial) block with the number of its samples
/// that are within the horizon, `steps` − its first sample.
#[inline(always)]
fn drive<S: Simd, const N: usize, const C: usize>(
    simd: S,
    phi: &[f64],
    x0: &[f64],
    steps: usize,
    mut whole: impl FnMut(&[S::f64s; N]),
) -> ([[S::f64s; N]; C], usize) {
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
    let mut power = [[0.0; N]; N];
    power.as_flattened_mut().copy_from_slice(&phi[..N * N]);
    let (mut lo, mut h2, mut l2) = ([[0.0; N]; N], [[0.0; N]; N], [[0.0; N]; N]);
    power_dd(
        power.as_flattened_mut(),
        lo.as_flattened_mut(),
        h2.as_flattened_mut(),
        l2.as_flattened_mut(),
        N,
        block.trailing_zeros(),
    );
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
    let mut start = 0;
    while start + block <= steps {
        for chain in &x {
            whole(chain);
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
    (x, steps - start)
}

/// total += h(v) for the lanes of `row` (chain `chain` of the last block)
/// whose samples are among the first `live` of the block, one at a time.
#[inline(always)]
fn add_live<S: Simd>(
    total: &mut f64,
    row: S::f64s,
    chain: usize,
    live: usize,
    h: &impl Fn(f64) -> f64,
) {
    let lanes = S::F64_LANES;
    let row: &[f64] = pulp::bytemuck::cast_slice(std::slice::from_ref(&row));
    for (l, &v) in row.iter().enumerate() {
        if chain * lanes + l < live {
            *total += h(v);
        }
    }
}

/// h(x), lane by lane.
#[inline(always)]
fn mapped<S: Simd>(mut x: S::f64s, h: &impl Fn(f64) -> f64) -> S::f64s {
    let lanes: &mut [f64] = pulp::bytemuck::cast_slice_mut(std::slice::from_mut(&mut x));
    for v in lanes {
        *v = h(*v);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compiled::SIZES;
    use crate::fold::tests::{outputs_naive, rotations, shapes};
    use crate::fold::{dense, fold_naive};

    /// `op()` on every instruction set this CPU can run, not only the one
    /// `Arch::new()` picks: the scalar fallback (1 lane), AVX2 (4) and
    /// AVX-512 (8) have different block sizes and tails.
    fn on_every_isa<O: pulp::WithSimd<Output = f64>>(
        op: impl Fn() -> O,
    ) -> Vec<(&'static str, f64)> {
        let mut got = vec![("scalar", Simd::vectorize(pulp::Scalar::new(), op()))];
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                got.push(("avx2", Simd::vectorize(v3, op())));
            }
            if let Some(v4) = pulp::x86::V4::try_new() {
                got.push(("avx512", Simd::vectorize(v4, op())));
            }
        }
        got
    }

    /// `test(Φ, x(0))` for every compiled size, Φ column-major, lightly damped.
    fn each_size(test: impl Fn(faer::MatRef<'_, f64>, &[f64], &[f64])) {
        for n in SIZES {
            let phi = rotations(n, 0.02, 0.999, 2e-3);
            let x0: Vec<f64> = (0..n).map(|i| 0.5 - 0.07 * i as f64).collect();
            test(phi.as_ref(), &dense(phi.as_ref()), &x0);
        }
    }

    /// Every instruction set's result within 1e-12 of `want`.
    fn assert_agree(got: Vec<(&str, f64)>, want: f64, case: &str) {
        for (isa, g) in got {
            assert!(
                (g - want).abs() <= 1e-12 * want,
                "{isa}, {case}: {g} vs {want}"
            );
        }
    }

    const STEPS: [usize; 4] = [128, 129, 1000, 4099];

    #[test]
    fn row_kernel_agrees_with_naive_on_every_instruction_set() {
        each_size(|phi, a, x0| {
            let n = x0.len();
            for (steps, entries) in STEPS
                .into_iter()
                .flat_map(|s| [1, n / 2, n].map(|e| (s, e)))
            {
                let sum = |x: &[f64]| x[..entries].iter().map(|v| v.abs()).sum();
                let op = || Entries {
                    phi: a,
                    x0,
                    steps,
                    entries,
                    h: &f64::abs,
                };
                let want = fold_naive(phi, x0, steps, sum).unwrap();
                assert_agree(
                    on_every_isa(op),
                    want,
                    &format!("n = {n}, {entries} entries, {steps} steps"),
                );
            }
        });
    }

    /// The output rows at every compiled size, m below, at and above n,
    /// u = n/2 (a beam's displacements) and u = n, every partial block.
    #[test]
    fn output_kernel_agrees_with_naive_on_every_instruction_set() {
        let square = |v: f64| v * v;
        each_size(|phi, a, x0| {
            let n = x0.len();
            for (used, m) in [n / 2, n]
                .into_iter()
                .flat_map(|u| [1, 5, n, 2 * n + 3].map(|m| (u, m)))
            {
                let shape = shapes(m, n, used);
                // Row-major m × n, as `fold_outputs` lays it out.
                let c: Vec<f64> = (0..m * n).map(|k| shape[(k / n, k % n)]).collect();
                for steps in STEPS {
                    let op = || Outputs {
                        phi: a,
                        x0,
                        steps,
                        c: &c,
                        used,
                        h: &square,
                    };
                    let want = outputs_naive(phi, shape.as_ref(), x0, steps, square);
                    let case = format!("n = {n}, u = {used}, m = {m}, {steps} steps");
                    assert_agree(on_every_isa(op), want, &case);
                }
            }
        });
    }
}
