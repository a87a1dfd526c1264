//! The folds' public entry points: input checks, the choice of path, and
//! the naive reference loop. The kernels are in [`crate::columns`] (any
//! f(x)) and [`crate::rows`] (separable sums over states or outputs).

use faer::{Mat, MatRef};

use crate::columns::{fold_blocked, Accumulate, BLOCK};
use crate::compiled::{pad, ROW_MAX};
use crate::matrix::{dense, mat_vec};
use crate::rows::{Map, RowBlock, Rows, MAX_ROW_BLOCK};
use crate::{Result, SimError};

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

pub(crate) fn check(phi: MatRef<'_, f64>, x0: &[f64]) -> Result<()> {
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
    if !finite(phi) {
        return Err(SimError::NonFinite {
            what: "transition matrix",
        });
    }
    Ok(())
}

pub(crate) fn finite(a: MatRef<'_, f64>) -> bool {
    (0..a.ncols()).all(|j| (0..a.nrows()).all(|i| a[(i, j)].is_finite()))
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
    Ok(naive(phi, x0, steps, f))
}

/// [`fold_naive`] of any [`Accumulate`], for checked input.
pub(crate) fn naive<T: Accumulate>(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    f: impl Fn(&[f64]) -> T,
) -> T {
    let n = x0.len();
    let a = dense(phi);
    let mut x = x0.to_vec();
    let mut next = vec![0.0; n];
    let mut acc = T::zero();
    for _ in 0..steps {
        acc.add(f(&x));
        mat_vec(&a, n, &x, &mut next);
        std::mem::swap(&mut x, &mut next);
    }
    acc
}

/// Σₖ₌₀^{N−1} f(x(k)) with x(k+1) = Φ x(k), nothing stored.
///
/// f must not depend on the order in which samples are visited: the samples
/// k, k+8, k+16, … are advanced together as columns of one block by Φ⁸, so
/// the sum is the same to rounding (≲ 10⁻¹³ relative for stable Φ; tested)
/// as [`fold_naive`]'s. Eight independent columns, eight partial sums,
/// fixed-size kernels for n ≤ 32 (padded to a compiled size) and AVX2/FMA
/// when the CPU has them keep the loop bound by throughput rather than
/// latency (docs/performance.md: the `simulate/*` benches).
pub fn fold(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    f: impl Fn(&[f64]) -> f64,
) -> Result<f64> {
    check(phi, x0)?;
    Ok(fold_checked(phi, x0, steps, f))
}

/// [`fold`] of any [`Accumulate`], for checked input.
pub(crate) fn fold_checked<T: Accumulate>(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    f: impl Fn(&[f64]) -> T,
) -> T {
    if steps < 4 * BLOCK || x0.is_empty() {
        return naive(phi, x0, steps, f);
    }
    fold_blocked(phi, x0, steps, &f)
}

/// Σₖ₌₀^{N−1} Σᵢ₌₀^{m−1} h(xᵢ(k)) with x(k+1) = Φ x(k): a separable sum over
/// the first `entries` = m states, e.g. h = |·| over the displacements for
/// the paper's J. Nothing is stored.
///
/// This is the fastest path: blocks of B = C·L consecutive samples (L SIMD
/// lanes, C independent chains, 8 lanes on AVX-512) as SIMD rows, row i of
/// a chain holding state i of L consecutive samples, advanced by Φᴮ (the
/// crate's row kernels); any n ≤ 32 (padded to a compiled size), larger n and
/// horizons under 128 samples take [`fold`]. Agrees with [`fold_naive`] to
/// rounding (tested to 1e-12 relative).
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
    // The padding stays zero under Φ ⊕ 0, and h sees only the first
    // `entries` ≤ n states.
    let padded = pad(phi, x0, ROW_MAX).filter(|_| steps >= 4 * MAX_ROW_BLOCK);
    let Some(p) = padded else {
        return fold(phi, x0, steps, sum);
    };
    let blocks = [RowBlock::Leading(entries)];
    Ok(pulp::Arch::new()
        .dispatch(Rows {
            phi: &p.phi,
            x0: &p.x0,
            steps,
            blocks: &blocks,
            reducer: Map(&h),
        })
        .first()
        .copied()
        .unwrap_or(f64::NAN))
}

/// Σₖ₌₀^{N−1} Σᵢ₌₀^{m−1} h(yᵢ(k)) with y(k) = C x(k), x(k+1) = Φ x(k): a
/// separable sum over linear outputs, e.g. h = |·| over the displacements
/// w = Φ_w η of a beam reduced to modes, x = [η; η̇], C = [Φ_w 0]. Nothing
/// is stored.
///
/// C (`output`) is m × n for n states, any m (m = 0 gives 0). Only the
/// columns of C that hold a nonzero matter: the states are reordered so
/// that those u columns come first, and per sample the cost is n² + m·u
/// multiply–adds. When C is exactly a leading selection [I_m 0] this is
/// [`fold_entries`] with `entries` = m, bit for bit. Otherwise, for n ≤ 32
/// and at least 128 samples, the row kernel of [`fold_entries`] forms the m
/// output rows from the state rows after each block (the row kernels);
/// larger n and shorter horizons take [`fold`] with y = C x per sample.
/// Agrees with the naive loop (x(k), then C x(k), then h) to rounding
/// (tested to 1e-12 relative).
///
/// Fails with [`SimError::Dimension`] unless Φ is square and C and x(0)
/// have n columns and entries, with [`SimError::NonFinite`] for NaN or ±∞
/// in any of them.
pub fn fold_outputs(
    phi: MatRef<'_, f64>,
    output: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    h: impl Fn(f64) -> f64,
) -> Result<f64> {
    check(phi, x0)?;
    let n = x0.len();
    let m = output.nrows();
    if output.ncols() != n {
        return Err(SimError::Dimension {
            what: "output matrix",
            expected: format!("{n} columns (one per state)"),
            got: format!("{}×{}", m, output.ncols()),
        });
    }
    if !finite(output) {
        return Err(SimError::NonFinite {
            what: "output matrix",
        });
    }
    if is_leading_selection(output) {
        return fold_entries(phi, x0, steps, m, h);
    }
    // The states C reads first, then the others, each in their order.
    let (mut order, rest): (Vec<usize>, Vec<usize>) =
        (0..n).partition(|&j| (0..m).any(|i| output[(i, j)] != 0.0));
    let used = order.len();
    order.extend(rest);
    let permuted = Mat::from_fn(n, n, |i, j| phi[(order[i], order[j])]);
    let x: Vec<f64> = order.iter().map(|&j| x0[j]).collect();
    let padded = pad(permuted.as_ref(), &x, ROW_MAX).filter(|_| steps >= 4 * MAX_ROW_BLOCK);
    let Some(p) = padded else {
        let c = compressed(output, &order[..used], used);
        let y = |x: &[f64], i: usize| -> f64 {
            let row = &c[i * used..(i + 1) * used];
            row.iter().zip(x).map(|(c, x)| c * x).sum()
        };
        return fold(permuted.as_ref(), &x, steps, |x| {
            (0..m).map(|i| h(y(x, i))).sum()
        });
    };
    let c = compressed(output, &order[..used], p.size);
    let blocks = [RowBlock::Combined { c: &c, used }];
    Ok(pulp::Arch::new()
        .dispatch(Rows {
            phi: &p.phi,
            x0: &p.x0,
            steps,
            blocks: &blocks,
            reducer: Map(&h),
        })
        .first()
        .copied()
        .unwrap_or(f64::NAN))
}

/// C = [I_m 0] exactly (m ≤ n): the outputs are the leading states.
pub(crate) fn is_leading_selection(c: MatRef<'_, f64>) -> bool {
    c.nrows() <= c.ncols()
        && (0..c.ncols())
            .all(|j| (0..c.nrows()).all(|i| c[(i, j)] == if i == j { 1.0 } else { 0.0 }))
}

/// Row-major m × width: row i holds C(i, columns[t]) at t, zeros after.
pub(crate) fn compressed(c: MatRef<'_, f64>, columns: &[usize], width: usize) -> Vec<f64> {
    let mut out = vec![0.0; c.nrows() * width];
    for (i, row) in out.chunks_exact_mut(width.max(1)).enumerate() {
        for (v, &j) in row.iter_mut().zip(columns) {
            *v = c[(i, j)];
        }
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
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
    pub(crate) fn rotations(n: usize, theta: f64, r: f64, coupling: f64) -> Mat<f64> {
        Mat::from_fn(n, n, |i, j| {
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

    /// m × n with the first `used` columns filled by a smooth pattern of
    /// both signs (mode shapes at m nodes), the rest zero.
    pub(crate) fn shapes(m: usize, n: usize, used: usize) -> Mat<f64> {
        Mat::from_fn(m, n, |i, j| {
            if j < used {
                ((i + 1) as f64 * (j + 1) as f64 * 0.7).sin()
            } else {
                0.0
            }
        })
    }

    /// `lead` (its first `used` columns nonzero) with those columns moved
    /// to the back: outputs that read the trailing states.
    pub(crate) fn moved_back(lead: &Mat<f64>, used: usize) -> Mat<f64> {
        let n = lead.ncols();
        Mat::from_fn(lead.nrows(), n, |i, j| {
            if j + used >= n {
                lead[(i, j + used - n)]
            } else {
                0.0
            }
        })
    }

    /// Σₖ Σᵢ h((C x(k))ᵢ) by the naive loop: the reference for [`fold_outputs`].
    pub(crate) fn outputs_naive(
        phi: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        x0: &[f64],
        steps: usize,
        h: impl Fn(f64) -> f64,
    ) -> f64 {
        fold_naive(phi, x0, steps, |x: &[f64]| {
            (0..c.nrows())
                .map(|i| h((0..x.len()).map(|j| c[(i, j)] * x[j]).sum()))
                .sum()
        })
        .unwrap()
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

    /// Every n up to 33 (compiled, padded and the general path), outputs
    /// in leading, trailing and scattered columns, several m.
    #[test]
    fn outputs_agree_with_naive_at_every_size() {
        for n in 1..=33usize {
            let phi = rotations(n, 0.015, 0.999, 1e-3);
            let x0: Vec<f64> = (0..n).map(|i| 0.8 - 0.05 * i as f64).collect();
            let used = n.div_ceil(2);
            for m in [1, 3, 2 * n + 1] {
                let lead = shapes(m, n, used);
                // The same columns moved to the back, and every third column.
                let back = moved_back(&lead, used);
                let third =
                    Mat::from_fn(m, n, |i, j| if j % 3 == 1 { lead[(i, j / 3)] } else { 0.0 });
                for c in [&lead, &back, &third] {
                    for steps in [0, 5, 127, 128, 1001] {
                        let got =
                            fold_outputs(phi.as_ref(), c.as_ref(), &x0, steps, f64::abs).unwrap();
                        let want = outputs_naive(phi.as_ref(), c.as_ref(), &x0, steps, f64::abs);
                        assert!(
                            (got - want).abs() <= 1e-12 * want,
                            "n = {n}, m = {m}, {steps} steps: {got} vs {want}"
                        );
                    }
                }
            }
        }
    }

    /// C = [I_m 0] is `fold_entries`, to the bit; a C that only looks like
    /// one (a 1 off the diagonal, a scaled row) is not.
    #[test]
    fn leading_selection_is_fold_entries_bit_for_bit() {
        let n = 6;
        let phi = rotations(n, 0.02, 0.9995, 2e-3);
        let x0 = [1e-3, 0.0, -2e-3, 5e-4, 0.0, 1e-4];
        for m in 0..=n {
            let c = Mat::from_fn(m, n, |i, j| if i == j { 1.0 } else { 0.0 });
            for steps in [10, 10_000] {
                let a = fold_outputs(phi.as_ref(), c.as_ref(), &x0, steps, f64::abs).unwrap();
                let b = fold_entries(phi.as_ref(), &x0, steps, m, f64::abs).unwrap();
                assert_eq!(a.to_bits(), b.to_bits(), "m = {m}, {steps} steps");
            }
        }
        assert!(is_leading_selection(Mat::<f64>::zeros(0, 3).as_ref()));
        assert!(!is_leading_selection(mat![[0.0, 1.0]].as_ref()));
        assert!(!is_leading_selection(mat![[2.0, 0.0]].as_ref()));
        assert!(!is_leading_selection(Mat::<f64>::identity(3, 2).as_ref()));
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
        let wide = Mat::<f64>::zeros(4, 3);
        assert!(matches!(
            fold_outputs(phi.as_ref(), wide.as_ref(), &[1.0, 0.0], 200, f64::abs),
            Err(SimError::Dimension {
                what: "output matrix",
                ..
            })
        ));
        let nan = mat![[0.0, f64::INFINITY]];
        assert!(matches!(
            fold_outputs(phi.as_ref(), nan.as_ref(), &[1.0, 0.0], 200, f64::abs),
            Err(SimError::NonFinite {
                what: "output matrix"
            })
        ));
    }
}
