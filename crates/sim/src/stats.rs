//! Several statistics of several output blocks from ONE simulation:
//! [`output_stats`], for criteria that read the same transient (the
//! displacements C x and the inputs u = −K x of a closed loop).

use faer::{Mat, MatRef};

use crate::columns::Accumulate;
use crate::compiled::{pad, ROW_MAX};
use crate::fold::{check, compressed, finite, fold_checked, is_leading_selection};
pub use crate::rows::OutputStats;
use crate::rows::{RowBlock, Rows, Stats, MAX_BLOCKS, MAX_ROW_BLOCK};
use crate::{Result, SimError};

/// The most output blocks [`output_stats`] takes.
pub const MAX_OUTPUT_BLOCKS: usize = MAX_BLOCKS;

/// Per output block b (C_b, m_b × n), over x(k+1) = Φ x(k), k = 0 … N−1
/// (N = `steps`): Σₖ Σᵢ |yᵢ(k)|, Σₖ Σᵢ yᵢ(k)² and maxₖ maxᵢ |yᵢ(k)| of
/// y(k) = C_b x(k), all blocks from one simulation. Nothing is stored.
///
/// The blocks are the row blocks of one stacked output matrix, e.g. the
/// displacements C = [D 0] and the gain K of u = −K x (|u| and u² do not
/// depend on the sign, so K serves for −K). Block 0 decides the layout as
/// in [`crate::fold_outputs`]: the states it reads first, C = [I_m 0] taken
/// as state rows directly. So **block 0's Σ|y| and Σy² are those of
/// [`crate::fold_outputs`] with h = |·| and h = y², to the bit**, on every
/// path (row kernel for n ≤ 32 and N ≥ 128, column folds otherwise);
/// every other block costs m_b·u_b more multiply–adds per sample (u_b the
/// states it reads, in block 0's order). Agrees with the naive loop to
/// rounding (tested to 1e-12 relative; the maxima exactly up to the
/// rounding of y).
///
/// Fails with [`SimError::Dimension`] unless Φ is square, x(0) has n
/// entries, every block has n columns and there are at most
/// [`MAX_OUTPUT_BLOCKS`] blocks; with [`SimError::NonFinite`] for NaN or
/// ±∞ in any of them. No blocks give an empty vector.
pub fn output_stats(
    phi: MatRef<'_, f64>,
    blocks: &[MatRef<'_, f64>],
    x0: &[f64],
    steps: usize,
) -> Result<Vec<OutputStats>> {
    check(phi, x0)?;
    let n = x0.len();
    if blocks.len() > MAX_BLOCKS {
        return Err(SimError::Dimension {
            what: "output blocks",
            expected: format!("at most {MAX_BLOCKS}"),
            got: blocks.len().to_string(),
        });
    }
    for c in blocks {
        if c.ncols() != n {
            return Err(SimError::Dimension {
                what: "output matrix",
                expected: format!("{n} columns (one per state)"),
                got: format!("{}×{}", c.nrows(), c.ncols()),
            });
        }
        if !finite(*c) {
            return Err(SimError::NonFinite {
                what: "output matrix",
            });
        }
    }
    let Some(first) = blocks.first() else {
        return Ok(Vec::new());
    };
    // The states block 0 reads first, then the others, each in their order
    // (the identity for C = [I_m 0]).
    let reads = |c: &MatRef<'_, f64>, j: usize| (0..c.nrows()).any(|i| c[(i, j)] != 0.0);
    let (mut order, rest): (Vec<usize>, Vec<usize>) = (0..n).partition(|&j| reads(first, j));
    order.extend(rest);
    // No copy for the identity (a short run spends more on copies than on
    // the arithmetic).
    let identity = order.iter().enumerate().all(|(i, &j)| i == j);
    let permuted_copy;
    let permuted = if identity {
        phi
    } else {
        permuted_copy = Mat::from_fn(n, n, |i, j| phi[(order[i], order[j])]);
        permuted_copy.as_ref()
    };
    let x: Vec<f64> = order.iter().map(|&j| x0[j]).collect();
    // Per block: a leading selection in the permuted states, or the number
    // of leading permuted states its rows read.
    let leading: Vec<bool> = blocks
        .iter()
        .map(|c| {
            if identity {
                is_leading_selection(*c)
            } else {
                is_leading_selection(Mat::from_fn(c.nrows(), n, |i, j| c[(i, order[j])]).as_ref())
            }
        })
        .collect();
    let used: Vec<usize> = blocks
        .iter()
        .map(|c| {
            (0..n)
                .rev()
                .find(|&t| reads(c, order[t]))
                .map_or(0, |t| t + 1)
        })
        .collect();

    let padded = pad(permuted, &x, ROW_MAX).filter(|_| steps >= 4 * MAX_ROW_BLOCK);
    let Some(p) = padded else {
        // The column folds, one per-sample value for all blocks.
        let rows: Vec<Vec<f64>> = blocks
            .iter()
            .zip(&used)
            .map(|(c, &u)| compressed(*c, &order[..u], u))
            .collect();
        let per_sample = |x: &[f64]| {
            let mut s = Stacked::zero();
            for (b, c) in blocks.iter().enumerate() {
                s.0[b] = if leading[b] {
                    sample(x[..c.nrows()].iter().copied())
                } else {
                    let u = used[b];
                    let y = |i: usize| -> f64 {
                        let row = &rows[b][i * u..(i + 1) * u];
                        row.iter().zip(x).map(|(c, x)| c * x).sum()
                    };
                    sample((0..c.nrows()).map(y))
                };
            }
            s
        };
        let total = fold_checked(permuted, &x, steps, per_sample);
        return Ok(total.0[..blocks.len()].to_vec());
    };
    let rows: Vec<Vec<f64>> = blocks
        .iter()
        .zip(&used)
        .map(|(c, &u)| compressed(*c, &order[..u], p.size))
        .collect();
    let kinds: Vec<RowBlock<'_>> = blocks
        .iter()
        .enumerate()
        .map(|(b, c)| {
            if leading[b] {
                RowBlock::Leading(c.nrows())
            } else {
                RowBlock::Combined {
                    c: &rows[b],
                    used: used[b],
                }
            }
        })
        .collect();
    Ok(pulp::Arch::new().dispatch(Rows {
        phi: &p.phi,
        x0: &p.x0,
        steps,
        blocks: &kinds,
        reducer: Stats,
    }))
}

/// One sample's statistics of outputs `y`, summed as [`crate::fold_outputs`]'s
/// fallback sums h(yᵢ) (so Σ|y| and Σy² are its values to the bit).
fn sample(y: impl Iterator<Item = f64> + Clone) -> OutputStats {
    OutputStats {
        sum_abs: y.clone().map(f64::abs).sum(),
        sum_squares: y.clone().map(|v| v * v).sum(),
        max_abs: y.map(f64::abs).fold(0.0, f64::max),
    }
}

/// Every block's statistics, for the column folds.
#[derive(Clone, Copy)]
struct Stacked([OutputStats; MAX_BLOCKS]);

impl Accumulate for Stacked {
    fn zero() -> Self {
        Self([OutputStats::default(); MAX_BLOCKS])
    }
    fn add(&mut self, other: Self) {
        for (s, o) in self.0.iter_mut().zip(other.0) {
            s.sum_abs += o.sum_abs;
            s.sum_squares += o.sum_squares;
            s.max_abs = s.max_abs.max(o.max_abs);
        }
    }
    fn sum(parts: &[Self]) -> Self {
        // Component by component, as f64's sum adds the partial sums.
        let mut out = Self::zero();
        for b in 0..MAX_BLOCKS {
            out.0[b] = OutputStats {
                sum_abs: parts.iter().map(|p| p.0[b].sum_abs).sum(),
                sum_squares: parts.iter().map(|p| p.0[b].sum_squares).sum(),
                max_abs: parts.iter().map(|p| p.0[b].max_abs).fold(0.0, f64::max),
            };
        }
        out
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fold::tests::{moved_back, outputs_naive, rotations, shapes};
    use crate::fold::{fold_naive, fold_outputs};
    use crate::rows::tests::on_every_isa;

    /// (Σ|y|, Σy², max|y|) of y = C x by the naive loop.
    fn naive(phi: MatRef<'_, f64>, c: MatRef<'_, f64>, x0: &[f64], steps: usize) -> OutputStats {
        let max = std::cell::Cell::new(0.0f64);
        fold_naive(phi, x0, steps, |x| {
            for i in 0..c.nrows() {
                let y: f64 = (0..x.len()).map(|j| c[(i, j)] * x[j]).sum();
                max.set(max.get().max(y.abs()));
            }
            0.0
        })
        .unwrap();
        OutputStats {
            sum_abs: outputs_naive(phi, c, x0, steps, f64::abs),
            sum_squares: outputs_naive(phi, c, x0, steps, |v| v * v),
            max_abs: max.get(),
        }
    }

    /// Every statistic within 1e-12 relative.
    pub(crate) fn close(got: OutputStats, want: OutputStats, case: &str) {
        let rel = |g: f64, w: f64| (g - w).abs() <= 1e-12 * w.abs();
        assert!(
            rel(got.sum_abs, want.sum_abs)
                && rel(got.sum_squares, want.sum_squares)
                && rel(got.max_abs, want.max_abs),
            "{case}: {got:?} vs {want:?}"
        );
    }

    /// Every n up to 33 (compiled, padded, general path), block 0 leading,
    /// trailing or scattered, a dense "gain" block, all horizons.
    #[test]
    fn agrees_with_naive_and_block_0_with_fold_outputs_bit_for_bit() {
        for n in 1..=33usize {
            let phi = rotations(n, 0.015, 0.999, 1e-3);
            let x0: Vec<f64> = (0..n).map(|i| 0.8 - 0.05 * i as f64).collect();
            let dof = n.div_ceil(2);
            let lead = Mat::from_fn(dof, n, |i, j| f64::from(u8::from(i == j)));
            let modal = shapes(3, n, dof);
            let back = moved_back(&shapes(2, n, dof), dof);
            let gain = Mat::from_fn(2, n, |i, j| ((i + 2 * j) as f64 * 0.37).cos());
            for c in [&lead, &modal, &back] {
                for steps in [0, 5, 127, 128, 1001] {
                    let got = output_stats(phi.as_ref(), &[c.as_ref(), gain.as_ref()], &x0, steps)
                        .unwrap();
                    let case = format!("n = {n}, m = {}, {steps} steps", c.nrows());
                    close(got[0], naive(phi.as_ref(), c.as_ref(), &x0, steps), &case);
                    close(
                        got[1],
                        naive(phi.as_ref(), gain.as_ref(), &x0, steps),
                        &case,
                    );
                    let abs = fold_outputs(phi.as_ref(), c.as_ref(), &x0, steps, f64::abs).unwrap();
                    let sq = fold_outputs(phi.as_ref(), c.as_ref(), &x0, steps, |v| v * v).unwrap();
                    assert_eq!(got[0].sum_abs.to_bits(), abs.to_bits(), "{case}");
                    assert_eq!(got[0].sum_squares.to_bits(), sq.to_bits(), "{case}");
                }
            }
        }
    }

    /// The kernel on every instruction set (1, 4 and 8 lanes: different
    /// blocks and tails), with the maximum in a partial last block.
    #[test]
    fn kernel_agrees_on_every_instruction_set() {
        let n = 6;
        let phi = rotations(n, 0.02, 0.999, 2e-3);
        let p = pad(phi.as_ref(), &[0.0; 6], 32).unwrap();
        // x(0) = 0 but for a kick that makes the maximum late: a growing
        // first block would put it in the first samples.
        let x0 = [0.0, 0.3, -0.2, 0.0, 0.1, 0.0];
        let gain = shapes(2, n, n);
        let c: Vec<f64> = (0..2 * p.size)
            .map(|k| {
                if k % p.size < n {
                    gain[(k / p.size, k % p.size)]
                } else {
                    0.0
                }
            })
            .collect();
        for steps in [128, 129, 1000, 4099] {
            let blocks = [RowBlock::Leading(3), RowBlock::Combined { c: &c, used: n }];
            let op = || Rows {
                phi: &p.phi,
                x0: &x0,
                steps,
                blocks: &blocks,
                reducer: Stats,
            };
            let lead = Mat::from_fn(3, n, |i, j| f64::from(u8::from(i == j)));
            let want = [
                naive(phi.as_ref(), lead.as_ref(), &x0, steps),
                naive(phi.as_ref(), gain.as_ref(), &x0, steps),
            ];
            for (isa, got) in on_every_isa(op) {
                for b in 0..2 {
                    close(got[b], want[b], &format!("{isa}, block {b}, {steps} steps"));
                }
            }
        }
    }

    #[test]
    fn rejects_bad_blocks() {
        let phi = Mat::<f64>::identity(2, 2);
        let c = Mat::<f64>::identity(1, 2);
        let five = [c.as_ref(); 5];
        assert!(matches!(
            output_stats(phi.as_ref(), &five, &[1.0, 0.0], 10),
            Err(SimError::Dimension {
                what: "output blocks",
                ..
            })
        ));
        let wide = Mat::<f64>::zeros(1, 3);
        assert!(matches!(
            output_stats(phi.as_ref(), &[c.as_ref(), wide.as_ref()], &[1.0, 0.0], 10),
            Err(SimError::Dimension {
                what: "output matrix",
                ..
            })
        ));
        assert!(output_stats(phi.as_ref(), &[], &[1.0, 0.0], 10)
            .unwrap()
            .is_empty());
        // A decaying scalar: Σ|y| = Σ 0.5ᵏ, max at k = 0.
        let half = Mat::from_fn(1, 1, |_, _| 0.5);
        let one = Mat::from_fn(1, 1, |_, _| -2.0);
        let s = output_stats(half.as_ref(), &[one.as_ref()], &[1.0], 3).unwrap();
        assert_eq!(
            s[0],
            OutputStats {
                sum_abs: 3.5,
                sum_squares: 4.0 + 1.0 + 0.25,
                max_abs: 2.0
            }
        );
    }
}
