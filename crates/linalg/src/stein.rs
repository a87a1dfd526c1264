//! The discrete Lyapunov (Stein) equation X = A X Aᵀ + Q for a Schur-stable
//! A (ρ(A) < 1), by Smith's doubling: X = Σₖ Aᵏ Q Aᵀᵏ, summed as
//! X ← X + Aₖ X Aₖᵀ, Aₖ₊₁ = Aₖ², so ⌈log₂(log ε / log ρ)⌉ steps (about 25
//! for ρ = 1 − 10⁻⁶). Used for the steady-state covariance of a noisy loop
//! and the cost-to-go of a given gain, and by the Riccati solver's Newton
//! correction (the transposed form, [`stein_transposed_slice`]).

use faer::{Mat, MatRef};

use crate::dense::{from_col_major, gemm, norm_1_slice, norm_fro_slice, to_col_major, Op};
use crate::norm::{ensure_finite, ensure_shape, ensure_square};
use crate::{LinalgError, Result};

/// At most this many doublings (each squares A: ρ^(2⁶⁴) underflows for any
/// ρ < 1 − 10⁻¹⁸).
const MAX_DOUBLINGS: usize = 64;

/// X with X = Φᵀ X Φ + W for column-major n×n Φ and W (Smith's doubling);
/// `None` when it diverges (ρ(Φ) ≥ 1) or does not settle in 64 doublings.
/// The slice form the Riccati solver's refinement calls.
pub fn stein_transposed_slice(mut phi: Vec<f64>, w: Vec<f64>, n: usize) -> Option<Vec<f64>> {
    let dims = (n, n, n);
    let mut x = w;
    let mut t = vec![0.0; n * n];
    let mut term = vec![0.0; n * n];
    for _ in 0..MAX_DOUBLINGS {
        // X ← X + Φᵀ X Φ, Φ ← Φ².
        gemm(&mut t, false, &x, Op::N, &phi, Op::N, dims);
        gemm(&mut term, false, &phi, Op::T, &t, Op::N, dims);
        let add = norm_1_slice(&term, n);
        for (xi, ti) in x.iter_mut().zip(&term) {
            *xi += ti;
        }
        if !add.is_finite() {
            return None;
        }
        if add <= f64::EPSILON * norm_1_slice(&x, n) {
            return Some(x);
        }
        gemm(&mut t, false, &phi, Op::N, &phi, Op::N, dims);
        std::mem::swap(&mut phi, &mut t);
    }
    None
}

/// X with X = A X Aᵀ + Q, for a Schur-stable n×n A and an n×n Q (X is
/// symmetric when Q is): the steady-state covariance of x(k+1) = A x(k) + w(k),
/// E[w wᵀ] = Q. With Aᵀ for A it is the cost-to-go Σₖ x(k)ᵀ Q x(k) = x₀ᵀ X x₀.
///
/// Fails with [`LinalgError::NotSquare`], [`LinalgError::DimensionMismatch`]
/// or [`LinalgError::NonFinite`] for bad input and with
/// [`LinalgError::NoConvergence`] when the doubling diverges or does not
/// settle (ρ(A) ≥ 1, or so close to 1 that 64 doublings do not reach it).
/// The relative residual ‖A X Aᵀ + Q − X‖_F / ‖X‖_F is
/// [`stein_residual`]'s; tested below 10⁻¹³ against SciPy's
/// `solve_discrete_lyapunov` on lightly damped loops.
pub fn lyapunov_discrete(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    ensure_square("A", a)?;
    let n = a.nrows();
    ensure_shape("Q", q, n, n)?;
    ensure_finite("A", a)?;
    ensure_finite("Q", q)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    // The doubling of an unstable A can settle on a meaningless X once its
    // terms overflow: refuse ρ(A) ≥ 1 first.
    let rho = crate::spectral_radius("A", a)?;
    if rho.is_nan() || rho >= 1.0 {
        return Err(LinalgError::NoConvergence {
            what: "the discrete Lyapunov doubling (ρ(A) ≥ 1)",
            iterations: 0,
        });
    }
    // X = A X Aᵀ + Q is X = Φᵀ X Φ + Q with Φ = Aᵀ.
    let x = stein_transposed_slice(to_col_major(a.transpose()), to_col_major(q), n).ok_or(
        LinalgError::NoConvergence {
            what: "the discrete Lyapunov doubling (is ρ(A) < 1?)",
            iterations: MAX_DOUBLINGS,
        },
    )?;
    let mut x = from_col_major(&x, n, n);
    if q == q.transpose() {
        crate::symmetrise_in_place(x.as_mut());
    }
    Ok(x)
}

/// ‖A X Aᵀ + Q − X‖_F / max(‖X‖_F, ‖Q‖_F): how well X solves the discrete
/// Lyapunov equation; NaN unless A, X, Q are n×n.
pub fn stein_residual(a: MatRef<'_, f64>, x: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
    let n = a.nrows();
    let square = |m: MatRef<'_, f64>| m.nrows() == n && m.ncols() == n;
    if !(square(a) && square(x) && square(q)) {
        return f64::NAN;
    }
    let r = &(&(&(a * x) * a.transpose()) + q) - x;
    let scale =
        norm_fro_slice(&to_col_major(x.as_ref())).max(norm_fro_slice(&to_col_major(q.as_ref())));
    if scale == 0.0 {
        return 0.0;
    }
    norm_fro_slice(&to_col_major(r.as_ref())) / scale
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use faer::mat;

    /// Scalar: x = a²x + q → x = q / (1 − a²).
    #[test]
    fn scalar_closed_form() {
        for a0 in [0.0, 0.5, -0.9, 0.999_99] {
            let x = lyapunov_discrete(mat![[a0]].as_ref(), mat![[2.0]].as_ref()).unwrap();
            let want = 2.0 / (1.0 - a0 * a0);
            assert!(
                (x[(0, 0)] / want - 1.0).abs() < 1e-10,
                "{a0}: {}",
                x[(0, 0)]
            );
        }
    }

    /// A rotation with radius 0.999: residual at rounding level, and an
    /// unstable A is an error rather than a number.
    #[test]
    fn lightly_damped_rotation_and_unstable() {
        let (s, c) = 0.1f64.sin_cos();
        let r = 0.999;
        let a = mat![[r * c, -r * s], [r * s, r * c]];
        let q = mat![[1.0, 0.2], [0.2, 0.5]];
        let x = lyapunov_discrete(a.as_ref(), q.as_ref()).unwrap();
        assert!(stein_residual(a.as_ref(), x.as_ref(), q.as_ref()) < 1e-13);
        let unstable = mat![[1.01, 0.0], [0.0, 0.5]];
        assert!(matches!(
            lyapunov_discrete(unstable.as_ref(), q.as_ref()),
            Err(LinalgError::NoConvergence { .. })
        ));
        assert!(lyapunov_discrete(a.as_ref(), mat![[1.0]].as_ref()).is_err());
    }
}
