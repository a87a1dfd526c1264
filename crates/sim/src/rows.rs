//! The row-layout kernel behind [`crate::fold_entries`],
//! [`crate::fold_outputs`] and [`crate::output_stats`].
//!
//! A block of B = C·L consecutive samples (L SIMD lanes, C independent
//! chains) is kept as C sets of N SIMD rows: row i of chain c holds state i
//! of samples k + cL … k + cL + L − 1. The block advances by x ← Φᴮ x, one
//! broadcast multiply–add per entry of Φᴮ and row, and the summand is
//! formed on whole rows. The C chains are independent, so the multiply–add
//! latency of one row product (N deep) overlaps with the others'. The
//! blocks are written into a buffer of some 16 KB, each from the one
//! before, and reduced from it a buffer at a time (the time loop inside
//! the loop over rows): the advance then runs with nothing else in the
//! registers, and the reduction keeps its accumulators in registers
//! whatever the number and kind of blocks of rows.
//!
//! One kernel ([`Rows`]) serves them all: it reduces up to [`MAX_BLOCKS`]
//! blocks of rows — the leading states themselves, or outputs y = C x
//! formed from the state rows — in one pass, through a [`Reducer`]: Σ h(v)
//! for the folds ([`Map`]), or Σ|v|, Σv², max|v| at once ([`Stats`]).

use pulp::Simd;

use crate::compiled::{at_size, Kernel, ROW_MAX};
use crate::double_double::power_dd;
use crate::matrix::mat_vec;

/// The largest block: 8 lanes × 4 chains.
pub(crate) const MAX_ROW_BLOCK: usize = 32;

/// The most row blocks one pass reduces separately (e.g. the displacements
/// C x and the inputs K x of a closed loop).
pub(crate) const MAX_BLOCKS: usize = 4;

/// How the row kernel reduces the values it forms, one SIMD row (L
/// consecutive samples of one state or output) at a time: a sum of h(v)
/// ([`Map`]), or Σ|v|, Σv² and max|v| at once ([`Stats`]).
pub(crate) trait Reducer: Copy {
    /// The reduced value of one block.
    type Total: Copy;
    /// One accumulator (a SIMD row, or several).
    type Acc<S: Simd>: Copy;
    /// The empty accumulator.
    fn zero<S: Simd>(self, simd: S) -> Self::Acc<S>;
    /// `acc` with the row `v` added.
    fn add<S: Simd>(self, simd: S, acc: Self::Acc<S>, v: S::f64s) -> Self::Acc<S>;
    /// The total of the accumulators, in their order.
    fn total<S: Simd>(self, simd: S, accs: &[Self::Acc<S>]) -> Self::Total;
    /// `total` with one more sample's value `v`.
    fn add_scalar(self, total: &mut Self::Total, v: f64);
}

/// Σ h(v).
pub(crate) struct Map<'a, H>(pub &'a H);

// Only a reference: copyable whatever H is.
impl<H> Clone for Map<'_, H> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<H> Copy for Map<'_, H> {}

impl<H: Fn(f64) -> f64> Reducer for Map<'_, H> {
    type Total = f64;
    type Acc<S: Simd> = S::f64s;

    #[inline(always)]
    fn zero<S: Simd>(self, simd: S) -> S::f64s {
        simd.splat_f64s(0.0)
    }
    #[inline(always)]
    fn add<S: Simd>(self, simd: S, acc: S::f64s, v: S::f64s) -> S::f64s {
        simd.add_f64s(acc, mapped::<S>(v, self.0))
    }
    #[inline(always)]
    fn total<S: Simd>(self, simd: S, accs: &[S::f64s]) -> f64 {
        accs.iter().map(|&a| simd.reduce_sum_f64s(a)).sum()
    }
    #[inline(always)]
    fn add_scalar(self, total: &mut f64, v: f64) {
        *total += (self.0)(v);
    }
}

/// Σ|v|, Σv² and max|v| of a block of outputs over the samples.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OutputStats {
    /// Σₖ Σᵢ |yᵢ(k)|.
    pub sum_abs: f64,
    /// Σₖ Σᵢ yᵢ(k)².
    pub sum_squares: f64,
    /// maxₖ maxᵢ |yᵢ(k)| (0 for no outputs or no samples).
    pub max_abs: f64,
}

/// The three lanes of [`OutputStats`]. Σ|v| and Σv² are formed exactly as
/// [`Map`] forms them for h = |·| and h = v·v (no fused square), so they
/// are the same to the bit.
#[derive(Clone, Copy)]
pub(crate) struct Stats;

impl Reducer for Stats {
    type Total = OutputStats;
    type Acc<S: Simd> = [S::f64s; 3];

    #[inline(always)]
    fn zero<S: Simd>(self, simd: S) -> [S::f64s; 3] {
        [simd.splat_f64s(0.0); 3]
    }
    #[inline(always)]
    fn add<S: Simd>(self, simd: S, [abs, sq, max]: [S::f64s; 3], v: S::f64s) -> [S::f64s; 3] {
        let a = simd.abs_f64s(v);
        [
            simd.add_f64s(abs, a),
            simd.add_f64s(sq, simd.mul_f64s(v, v)),
            simd.max_f64s(max, a),
        ]
    }
    #[inline(always)]
    fn total<S: Simd>(self, simd: S, accs: &[[S::f64s; 3]]) -> OutputStats {
        OutputStats {
            sum_abs: accs.iter().map(|a| simd.reduce_sum_f64s(a[0])).sum(),
            sum_squares: accs.iter().map(|a| simd.reduce_sum_f64s(a[1])).sum(),
            max_abs: accs
                .iter()
                .map(|a| simd.reduce_max_f64s(a[2]))
                .fold(0.0, f64::max),
        }
    }
    #[inline(always)]
    fn add_scalar(self, total: &mut OutputStats, v: f64) {
        total.sum_abs += v.abs();
        total.sum_squares += v * v;
        total.max_abs = total.max_abs.max(v.abs());
    }
}

/// One block of rows the kernel reduces on its own.
#[derive(Debug, Clone, Copy)]
pub(crate) enum RowBlock<'a> {
    /// The leading `count` states themselves (C = [I 0]), one accumulator
    /// per state row.
    Leading(usize),
    /// Outputs y = C x: `c` row-major m × N (N = the compiled size), output
    /// i = Σ_{j<used} c[i·N + j] xⱼ, reduced in four accumulators.
    Combined {
        /// The rows of C, row-major, N wide.
        c: &'a [f64],
        /// The leading states the rows read.
        used: usize,
    },
}

/// The reduction of every block of rows over x(k+1) = Φ x(k), k < steps, as
/// a pulp operation compiled for the instruction set found at run time; the
/// preparation (Φᴮ in double-double) runs inside it too, so its fused
/// multiply–adds are single instructions.
pub(crate) struct Rows<'a, R> {
    /// Column-major, at a compiled size N = x0.len().
    pub phi: &'a [f64],
    pub x0: &'a [f64],
    pub steps: usize,
    /// At most [`MAX_BLOCKS`].
    pub blocks: &'a [RowBlock<'a>],
    pub reducer: R,
}

impl<R: Reducer> pulp::WithSimd for Rows<'_, R> {
    type Output = Vec<R::Total>;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Vec<R::Total> {
        // The callers pad to a compiled size and pass at most MAX_BLOCKS.
        at_size(self.x0.len(), (simd, self)).unwrap_or_default()
    }
}

impl<S: Simd, R: Reducer> Kernel for (S, Rows<'_, R>) {
    type Output = Vec<R::Total>;

    #[inline(always)]
    fn run<const N: usize, const C: usize>(self) -> Vec<R::Total> {
        rows_simd::<S, N, C, R>(self.0, self.1)
    }
}

/// The blocks' reductions: leading state rows directly, output rows formed
/// from the first `used` state rows after every block (N² + m·used
/// multiply–adds per sample), all from one run of [`drive`].
///
/// The state rows of up to [`BUFFERED`] f64s' worth of blocks are kept in
/// a buffer and reduced block of rows by block of rows, the time loop
/// inside: the accumulators of one block are then registers whatever the
/// number and kind of blocks, and the advance runs with no reduction state
/// beside it. Each accumulator still receives its values in the order of
/// the samples, so the sums are those of reducing every block as it comes.
#[inline(always)]
fn rows_simd<S: Simd, const N: usize, const C: usize, R: Reducer>(
    simd: S,
    Rows {
        phi,
        x0,
        steps,
        blocks,
        reducer: r,
    }: Rows<'_, R>,
) -> Vec<R::Total> {
    if blocks.len() > MAX_BLOCKS {
        return Vec::new();
    }
    let zero = r.zero(simd);
    let mut accs = vec![Accs::<R::Acc<S>, N>::new(zero); blocks.len()];
    let (last, live) = drive::<S, N, C>(simd, phi, x0, steps, |buffer| {
        reduce::<S, N, R>(simd, r, buffer, blocks, &mut accs);
    });
    blocks
        .iter()
        .zip(&accs)
        .map(|(block, acc)| match *block {
            RowBlock::Leading(count) => {
                let mut total = r.total(simd, &acc.lead[..count.min(N)]);
                for (c, chain) in last.iter().enumerate() {
                    for &row in &chain[..count.min(N)] {
                        add_live::<S, R>(&mut total, row, c, live, r);
                    }
                }
                total
            }
            RowBlock::Combined { c, used } => {
                let mut total = r.total(simd, &acc.outputs);
                for (ch, chain) in last.iter().enumerate() {
                    for row in rows_of::<N>(c) {
                        let y = output::<S, N>(simd, row, chain, used);
                        add_live::<S, R>(&mut total, y, ch, live, r);
                    }
                }
                total
            }
        })
        .collect()
}

/// f64s of state rows buffered between reductions: 16 KB, half an L1 data
/// cache.
const BUFFERED: usize = 2048;

/// One block of rows' accumulators: one per leading row, or four for
/// outputs (taken four at a time: short add chains whatever the sizes).
#[derive(Clone, Copy)]
struct Accs<A, const N: usize> {
    lead: [A; N],
    outputs: [A; 4],
}

impl<A: Copy, const N: usize> Accs<A, N> {
    fn new(zero: A) -> Self {
        Self {
            lead: [zero; N],
            outputs: [zero; 4],
        }
    }
}

/// Adds the buffered blocks of samples (`buffer`, in order) to every block
/// of rows' accumulators, one block of rows at a time.
#[inline(always)]
fn reduce<S: Simd, const N: usize, R: Reducer>(
    simd: S,
    r: R,
    buffer: &[S::f64s],
    blocks: &[RowBlock<'_>],
    accs: &mut [Accs<R::Acc<S>, N>],
) {
    for (block, accs) in blocks.iter().zip(accs) {
        match *block {
            RowBlock::Leading(count) => {
                // A local copy, indexed by constants only: registers.
                let mut acc = accs.lead;
                for chain in chains::<S, N>(buffer) {
                    for i in 0..N {
                        if i < count {
                            acc[i] = r.add(simd, acc[i], chain[i]);
                        }
                    }
                }
                accs.lead = acc;
            }
            RowBlock::Combined { c, used } if c.len() <= 4 * N => {
                // One row per accumulator: each receives its samples in
                // order whatever the loop order, so the time loop goes
                // inside and the row's coefficients stay in registers.
                for (acc, row) in accs.outputs.iter_mut().zip(rows_of::<N>(c)) {
                    let row = row.map(|v| simd.splat_f64s(v));
                    let mut a = *acc;
                    for chain in chains::<S, N>(buffer) {
                        a = r.add(simd, a, output_of::<S, N>(simd, &row, chain, used));
                    }
                    *acc = a;
                }
            }
            RowBlock::Combined { c, used } => {
                let mut acc = accs.outputs;
                let groups = c.chunks_exact(4 * N);
                let tail = groups.remainder();
                for chain in chains::<S, N>(buffer) {
                    for group in groups.clone() {
                        for (a, row) in rows_of::<N>(group).enumerate() {
                            let y = output::<S, N>(simd, row, chain, used);
                            acc[a] = r.add(simd, acc[a], y);
                        }
                    }
                    for (a, row) in rows_of::<N>(tail).enumerate() {
                        let y = output::<S, N>(simd, row, chain, used);
                        acc[a] = r.add(simd, acc[a], y);
                    }
                }
                accs.outputs = acc;
            }
        }
    }
}

/// The rows of C (row-major, N wide), in order.
#[inline(always)]
fn rows_of<const N: usize>(c: &[f64]) -> impl Iterator<Item = &[f64; N]> {
    c.chunks_exact(N).filter_map(|r| r.try_into().ok())
}

/// The chains of a buffer of blocks (N rows each), in order.
#[inline(always)]
fn chains<S: Simd, const N: usize>(buffer: &[S::f64s]) -> impl Iterator<Item = &[S::f64s; N]> {
    buffer.chunks_exact(N).filter_map(|c| c.try_into().ok())
}

/// Σ_{j<used} row[j]·xⱼ on whole rows (row[0]·x₀ at least, 0 when used = 0
/// since the row is then zero): [`output_of`]'s arithmetic, splatting only
/// the `used` coefficients (`row.map(splat)` was an out-of-line call
/// building all N splats per row and block: at N = 24 most of the LQG
/// loop's time, docs/performance.md).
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

/// [`output`] of a row given as splats.
#[inline(always)]
fn output_of<S: Simd, const N: usize>(
    simd: S,
    row: &[S::f64s; N],
    chain: &[S::f64s; N],
    used: usize,
) -> S::f64s {
    let mut y = simd.mul_f64s(row[0], chain[0]);
    for j in 1..N {
        if j < used {
            y = simd.mul_add_e_f64s(row[j], chain[j], y);
        }
    }
    y
}

/// The row-layout loop for N states and C chains of L = `S::F64_LANES`
/// lanes: calls `flush` on the complete blocks, in order, up to
/// [`BUFFERED`] f64s of them at a time, and returns the last (partial) block with the number of its samples
/// that are within the horizon, `steps` − its first sample.
#[inline(always)]
fn drive<S: Simd, const N: usize, const C: usize>(
    simd: S,
    phi: &[f64],
    x0: &[f64],
    steps: usize,
    mut flush: impl FnMut(&[S::f64s]),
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
    // A block of at most IN_REGISTERS SIMD rows is advanced in registers
    // and copied into the buffer (a block read back from memory would put a
    // store-to-load forward on the recurrence's critical path); a larger
    // one would spill, and is written straight into the buffer from the one
    // before it. The buffer is on the stack: a heap buffer's malloc and free
    // cost more than a short run. Both paths do the same arithmetic.
    let stride = C * N;
    let whole = steps / block;
    let mut storage = [0.0; BUFFERED];
    let (buffer, _) = S::as_mut_simd_f64s(&mut storage);
    let capacity = (buffer.len() / stride).min(whole).max(1);
    let mut done = 0;
    while done < whole {
        let count = (whole - done).min(capacity);
        let filled = &mut buffer[..count * stride];
        if stride <= IN_REGISTERS {
            for out in filled.chunks_exact_mut(stride) {
                out.copy_from_slice(x.as_flattened());
                let mut next = [[zero; N]; C];
                advance::<S, N, C>(simd, &p, x.as_flattened(), next.as_flattened_mut());
                x = next;
            }
        } else {
            filled[..stride].copy_from_slice(x.as_flattened());
            for t in 1..count {
                let (before, after) = filled.split_at_mut(t * stride);
                advance::<S, N, C>(simd, &p, &before[(t - 1) * stride..], after);
            }
            advance::<S, N, C>(
                simd,
                &p,
                &filled[(count - 1) * stride..],
                x.as_flattened_mut(),
            );
        }
        flush(filled);
        done += count;
    }
    (x, steps - whole * block)
}

/// SIMD rows of a block (C·N) up to which [`drive`] advances it in
/// registers: the block and the next take 16 registers, all of AVX2's (the
/// paper's N = 4, C = 2). Measured with interleaved runs on AVX2: 13 %
/// faster on the paper's fold that way, while N = 12 (12 rows) lost 5–19 %.
const IN_REGISTERS: usize = 8;

/// The rows of a buffer of blocks are `stride` = C·N SIMD rows apart; the
/// largest block of the largest compiled size must fit.
const _: () = assert!(BUFFERED >= MAX_ROW_BLOCK * ROW_MAX);

/// The next block, Φᴮ x on every chain (`p` = Φᴮ by rows): the first C·N
/// rows of `next` from the first C·N of `x`, chain by chain.
#[inline(always)]
fn advance<S: Simd, const N: usize, const C: usize>(
    simd: S,
    p: &[[f64; N]; N],
    x: &[S::f64s],
    next: &mut [S::f64s],
) {
    for (out, chain) in next.chunks_exact_mut(N).zip(x.chunks_exact(N)).take(C) {
        for (o, p_row) in out.iter_mut().zip(p) {
            let mut s = simd.mul_f64s(simd.splat_f64s(p_row[0]), chain[0]);
            for j in 1..N {
                s = simd.mul_add_e_f64s(simd.splat_f64s(p_row[j]), chain[j], s);
            }
            *o = s;
        }
    }
}

/// total += the reduced v for the lanes of `row` (chain `chain` of the
/// last block) whose samples are among the first `live` of the block, one
/// at a time.
#[inline(always)]
fn add_live<S: Simd, R: Reducer>(
    total: &mut R::Total,
    row: S::f64s,
    chain: usize,
    live: usize,
    r: R,
) {
    let lanes = S::F64_LANES;
    let row: &[f64] = pulp::bytemuck::cast_slice(std::slice::from_ref(&row));
    for (l, &v) in row.iter().enumerate() {
        if chain * lanes + l < live {
            r.add_scalar(total, v);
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
pub(crate) mod tests {
    use super::*;
    use crate::compiled::SIZES;
    use crate::fold::fold_naive;
    use crate::fold::tests::{outputs_naive, rotations, shapes};
    use crate::matrix::dense;

    /// `op()` on every instruction set this CPU can run, not only the one
    /// `Arch::new()` picks: the scalar fallback (1 lane), AVX2 (4) and
    /// AVX-512 (8) have different block sizes and tails.
    pub(crate) fn on_every_isa<T, O: pulp::WithSimd<Output = T>>(
        op: impl Fn() -> O,
    ) -> Vec<(&'static str, T)> {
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
    fn assert_agree(got: Vec<(&str, Vec<f64>)>, want: f64, case: &str) {
        for (isa, g) in got {
            assert_eq!(g.len(), 1, "{isa}, {case}");
            let g = g[0];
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
                let blocks = [RowBlock::Leading(entries)];
                let op = || Rows {
                    phi: a,
                    x0,
                    steps,
                    blocks: &blocks,
                    reducer: Map(&f64::abs),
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
                    let blocks = [RowBlock::Combined { c: &c, used }];
                    let op = || Rows {
                        phi: a,
                        x0,
                        steps,
                        blocks: &blocks,
                        reducer: Map(&square),
                    };
                    let want = outputs_naive(phi, shape.as_ref(), x0, steps, square);
                    let case = format!("n = {n}, u = {used}, m = {m}, {steps} steps");
                    assert_agree(on_every_isa(op), want, &case);
                }
            }
        });
    }
}
