//! Zero-order-hold discretisation.
//!
//! For the continuous model ẋ = A_c x + B_c u with u held constant over each
//! sample of length dt, x(k+1) = A x(k) + B u(k) with
//!
//! ```text
//!     exp([[A_c, B_c], [0, 0]]·dt) = [[A, B], [0, I]],   A = e^{A_c dt},   B = ∫₀^dt e^{A_c s} ds · B_c.
//! ```
//!
//! One exponential of the augmented (n+m)×(n+m) matrix gives both, without
//! inverting A_c (which is singular for free–free structures). This is
//! MATLAB's `c2d(…, 'zoh')` and SciPy's `cont2discrete(…, method='zoh')`.

use faer::{Mat, MatRef};

use crate::expm::expm;
use crate::norm::{ensure_finite, ensure_shape, ensure_square};
use crate::{LinalgError, Result};

/// Zero-order-hold discretisation of the continuous pair (A_c, B_c) with
/// sample time `dt` (seconds): the pair (A, B), A = e^{A_c dt},
/// B = ∫₀^dt e^{A_c s} ds · B_c — MATLAB's `[Phi, Gamma] = c2d(A, B, dt)`.
/// [`crate::StateSpace::zoh`] gives the whole [`crate::DiscreteStateSpace`]
/// (with C and dt).
///
/// ```
/// use quell_linalg::{zoh, Mat};
/// // A single integrator ẋ = u: A = 1, B = dt.
/// let a_c = Mat::<f64>::zeros(1, 1);
/// let b_c = Mat::<f64>::from_fn(1, 1, |_, _| 1.0);
/// let (a, b) = zoh(a_c.as_ref(), b_c.as_ref(), 0.25).unwrap();
/// assert_eq!(a[(0, 0)], 1.0);
/// assert!((b[(0, 0)] - 0.25).abs() < 1e-16);
/// ```
pub fn zoh(a_c: MatRef<'_, f64>, b_c: MatRef<'_, f64>, dt: f64) -> Result<(Mat<f64>, Mat<f64>)> {
    ensure_square("A_c", a_c)?;
    let n = a_c.nrows();
    ensure_shape("B_c", b_c, n, b_c.ncols())?;
    ensure_finite("A_c", a_c)?;
    ensure_finite("B_c", b_c)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(LinalgError::InvalidScalar {
            what: "dt",
            rule: "finite and > 0",
            value: dt,
        });
    }
    let m = b_c.ncols();
    let aug = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => a_c[(i, j)] * dt,
        (true, false) => b_c[(i, j - n)] * dt,
        _ => 0.0,
    });
    let e = expm(aug.as_ref())?;
    Ok((
        e.as_ref().submatrix(0, 0, n, n).to_owned(),
        e.as_ref().submatrix(0, n, n, m).to_owned(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn harmonic_oscillator_matches_closed_form() {
        // ẍ = −ω² x + u: A = [[cos ωt, sin ωt/ω], [−ω sin ωt, cos ωt]],
        // B = [(1 − cos ωt)/ω², sin ωt/ω].
        let w: f64 = 3.0;
        let dt = 0.01;
        let a_c = mat![[0.0, 1.0], [-w * w, 0.0]];
        let b_c = mat![[0.0], [1.0]];
        let (a, b) = zoh(a_c.as_ref(), b_c.as_ref(), dt).unwrap();
        let (s, c) = (w * dt).sin_cos();
        let want_a = mat![[c, s / w], [-w * s, c]];
        let want_b = mat![[(1.0 - c) / (w * w)], [s / w]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((a[(i, j)] - want_a[(i, j)]).abs() < 1e-15);
            }
            assert!((b[(i, 0)] / want_b[(i, 0)] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn rejects_bad_dt_and_shapes() {
        let a_c = mat![[0.0, 1.0], [-1.0, 0.0]];
        let b_c = mat![[0.0], [1.0]];
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                zoh(a_c.as_ref(), b_c.as_ref(), dt),
                Err(LinalgError::InvalidScalar { what: "dt", .. })
            ));
        }
        let b3 = Mat::<f64>::zeros(3, 1);
        assert!(matches!(
            zoh(a_c.as_ref(), b3.as_ref(), 0.1),
            Err(LinalgError::DimensionMismatch { what: "B_c", .. })
        ));
    }
}
