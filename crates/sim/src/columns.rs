//! The column-block loop behind [`crate::fold`]: blocks of 8 consecutive
//! samples as the columns of an n×8 matrix, advanced together by Φ⁸.

use quell_linalg::dense::{gemm, has_fma, Op};

use crate::compiled::{at_size, pad, Kernel};
use crate::double_double::power_dd;
use crate::matrix::{dense, mat_vec};
use faer::MatRef;

/// What the column folds add up per sample: f64, or several statistics
/// at once ([`crate::stats`]).
pub(crate) trait Accumulate: Copy {
    /// The empty sum.
    fn zero() -> Self;
    /// self += other.
    fn add(&mut self, other: Self);
    /// The sum of partial sums, in order.
    fn sum(parts: &[Self]) -> Self;
}

impl Accumulate for f64 {
    #[inline(always)]
    fn zero() -> f64 {
        0.0
    }
    #[inline(always)]
    fn add(&mut self, other: f64) {
        *self += other;
    }
    #[inline(always)]
    fn sum(parts: &[f64]) -> f64 {
        parts.iter().sum()
    }
}

/// Samples per block. Eight independent columns give the CPU enough
/// independent multiply–adds to hide their latency.
pub(crate) const BLOCK: usize = 8;

/// Σₖ f(x(k)) by blocks of [`BLOCK`] samples, for checked input with n ≥ 1
/// and steps ≥ 1. n ≤ 32 take a fixed-size kernel (padded to a compiled
/// size; f sees only the n real states), larger n the gemm loop.
pub(crate) fn fold_blocked<T: Accumulate>(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    f: &impl Fn(&[f64]) -> T,
) -> T {
    let n = x0.len();
    let fused = has_fma();
    let op = |phi: &[f64], x0: &[f64]| {
        pulp::Arch::new().dispatch(Blocked {
            phi,
            x0,
            n,
            steps,
            fused,
            f,
        })
    };
    match pad(phi, x0, usize::MAX) {
        Some(p) => op(&p.phi, &p.x0),
        None => op(&dense(phi), x0),
    }
}

/// The blocked loop as a pulp operation, so that it is compiled for the
/// instruction set found at run time (AVX2 and FMA where available); the
/// preparation (Φ⁸ in double-double) runs inside it too, so that its fused
/// multiply–adds are single instructions rather than library calls.
struct Blocked<'a, F> {
    /// Column-major, x0.len() square (padded or not).
    phi: &'a [f64],
    x0: &'a [f64],
    /// The real states, the first n of x0.
    n: usize,
    steps: usize,
    fused: bool,
    f: &'a F,
}

impl<T: Accumulate, F: Fn(&[f64]) -> T> pulp::WithSimd for Blocked<'_, F> {
    type Output = T;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> T {
        let (first, power) = prepare(self.phi, self.x0);
        let run = Run {
            power: &power,
            first: &first,
            size: self.x0.len(),
            op: &self,
        };
        at_size(run.size, run).unwrap_or_else(|| blocked_dyn(run))
    }
}

/// The prepared loop: Φ⁸ and the first block (column-major, `size` rows).
struct Run<'a, F> {
    power: &'a [f64],
    first: &'a [f64],
    size: usize,
    op: &'a Blocked<'a, F>,
}

// Only references: copyable whatever F is (a derive would ask F: Copy).
impl<F> Clone for Run<'_, F> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<F> Copy for Run<'_, F> {}

impl<T: Accumulate, F: Fn(&[f64]) -> T> Kernel for Run<'_, F> {
    type Output = T;

    #[inline(always)]
    fn run<const N: usize, const C: usize>(self) -> T {
        if self.op.fused {
            blocked_fixed::<N, true, T, F>(self)
        } else {
            blocked_fixed::<N, false, T, F>(self)
        }
    }
}

/// The blocked loop for a compile-time size N: the block lives in registers.
/// f sees the first n ≤ N states.
#[inline(always)]
fn blocked_fixed<const N: usize, const FUSED: bool, T: Accumulate, F: Fn(&[f64]) -> T>(
    Run {
        power, first, op, ..
    }: Run<'_, F>,
) -> T {
    let Blocked { n, steps, f, .. } = *op;
    let mut p = [[0.0; N]; N];
    for (j, col) in p.iter_mut().enumerate() {
        col.copy_from_slice(&power[j * N..(j + 1) * N]);
    }
    let mut x = [[0.0; N]; BLOCK];
    for (c, col) in x.iter_mut().enumerate() {
        col.copy_from_slice(&first[c * N..(c + 1) * N]);
    }
    let mut acc = [T::zero(); BLOCK];
    let mut start = 0;
    while start + BLOCK <= steps {
        for c in 0..BLOCK {
            acc[c].add(f(&x[c][..n]));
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
        acc[c].add(f(&x[c][..n]));
    }
    T::sum(&acc)
}

/// The blocked loop for any n, with the block product by `quell_linalg::dense::gemm`.
#[inline(always)]
fn blocked_dyn<T: Accumulate, F: Fn(&[f64]) -> T>(
    Run {
        power, first, op, ..
    }: Run<'_, F>,
) -> T {
    // Unpadded here: n = size.
    let Blocked { n, steps, f, .. } = *op;
    let mut block = first.to_vec();
    let mut next = vec![0.0; n * BLOCK];
    let mut acc = [T::zero(); BLOCK];
    let mut start = 0;
    while start < steps {
        let live = (steps - start).min(BLOCK);
        for (c, a) in acc.iter_mut().enumerate().take(live) {
            a.add(f(&block[c * n..(c + 1) * n]));
        }
        start += BLOCK;
        if start < steps {
            gemm(&mut next, false, power, Op::N, &block, Op::N, (n, n, BLOCK));
            std::mem::swap(&mut block, &mut next);
        }
    }
    T::sum(&acc)
}

/// The first block x(0) … x(7) (column j = x(j), by plain steps) and Φ⁸ in
/// double-double (see [`crate::double_double`]), for column-major Φ.
#[inline(always)]
fn prepare(phi: &[f64], x0: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = x0.len();
    let mut block = vec![0.0; n * BLOCK];
    block[..n].copy_from_slice(x0);
    for j in 1..BLOCK {
        let (done, rest) = block.split_at_mut(j * n);
        mat_vec(phi, n, &done[(j - 1) * n..], &mut rest[..n]);
    }
    let mut hi = phi.to_vec();
    let (mut lo, mut h2, mut l2) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
    power_dd(
        &mut hi,
        &mut lo,
        &mut h2,
        &mut l2,
        n,
        BLOCK.trailing_zeros(),
    );
    (block, hi)
}
