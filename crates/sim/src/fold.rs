//! The folding hot path.

use faer::MatRef;

use crate::{Result, SimError};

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
/// as [`fold_naive`]'s.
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
    let a = dense(phi);
    // The first block, x(0) … x(7), column j = x(j), by plain steps.
    let mut block = vec![0.0; n * BLOCK];
    block[..n].copy_from_slice(x0);
    for j in 1..BLOCK {
        let (done, rest) = block.split_at_mut(j * n);
        mat_vec(&a, n, &done[(j - 1) * n..], &mut rest[..n]);
    }
    // Φ⁸ by three squarings.
    let mut power = a.clone();
    let mut tmp = vec![0.0; n * n];
    for _ in 0..3 {
        mat_mat(&power, n, &power, n, &mut tmp);
        std::mem::swap(&mut power, &mut tmp);
    }
    let mut next = vec![0.0; n * BLOCK];
    let mut acc = 0.0;
    let mut start = 0;
    while start < steps {
        let live = (steps - start).min(BLOCK);
        for j in 0..live {
            acc += f(&block[j * n..(j + 1) * n]);
        }
        start += BLOCK;
        if start < steps {
            mat_mat(&power, n, &block, BLOCK, &mut next);
            std::mem::swap(&mut block, &mut next);
        }
    }
    Ok(acc)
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
    for (col, &xj) in a.chunks_exact(n).zip(x) {
        for (yi, &aij) in y[..n].iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}

/// C = A X for column-major n×n A and n×cols X.
#[inline]
fn mat_mat(a: &[f64], n: usize, x: &[f64], cols: usize, c: &mut [f64]) {
    for j in 0..cols {
        mat_vec(a, n, &x[j * n..(j + 1) * n], &mut c[j * n..(j + 1) * n]);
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
