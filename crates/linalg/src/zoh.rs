//! Zero-order-hold discretisation.
//!
//! For ẋ = G x + H u with u held constant over each sample of length dt,
//! x(k+1) = A x(k) + B u(k) with
//!
//! ```text
//!     exp([[G, H], [0, 0]]·dt) = [[A, B], [0, I]],   A = e^{G dt},   B = ∫₀^dt e^{G s} ds · H.
//! ```
//!
//! One exponential of the augmented (n+m)×(n+m) matrix gives both, without
//! inverting G (which is singular for free–free structures). This is
//! MATLAB's `c2d(…, 'zoh')` and SciPy's `cont2discrete(…, method='zoh')`.

use faer::{Mat, MatRef};

use crate::expm::expm;
use crate::norm::{ensure_finite, ensure_shape, ensure_square};
use crate::{LinalgError, Result};

/// A discrete-time pair (A, B) of x(k+1) = A x(k) + B u(k).
#[derive(Debug, Clone, PartialEq)]
pub struct Discretised {
    /// State transition matrix e^{G dt}, n×n.
    pub a: Mat<f64>,
    /// Input matrix ∫₀^dt e^{G s} ds H, n×m.
    pub b: Mat<f64>,
}

/// Zero-order-hold discretisation of (G, H) with sample time `dt` (seconds).
///
/// ```
/// use quell_linalg::{zoh, Mat};
/// // A single integrator ẋ = u: A = 1, B = dt.
/// let g = Mat::<f64>::zeros(1, 1);
/// let h = Mat::<f64>::from_fn(1, 1, |_, _| 1.0);
/// let d = zoh(g.as_ref(), h.as_ref(), 0.25).unwrap();
/// assert_eq!(d.a[(0, 0)], 1.0);
/// assert!((d.b[(0, 0)] - 0.25).abs() < 1e-16);
/// ```
pub fn zoh(g: MatRef<'_, f64>, h: MatRef<'_, f64>, dt: f64) -> Result<Discretised> {
    ensure_square("G", g)?;
    let n = g.nrows();
    ensure_shape("H", h, n, h.ncols())?;
    ensure_finite("G", g)?;
    ensure_finite("H", h)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(LinalgError::InvalidScalar {
            what: "dt",
            rule: "finite and > 0",
            value: dt,
        });
    }
    let m = h.ncols();
    let aug = Mat::from_fn(n + m, n + m, |i, j| match (i < n, j < n) {
        (true, true) => g[(i, j)] * dt,
        (true, false) => h[(i, j - n)] * dt,
        _ => 0.0,
    });
    let e = expm(aug.as_ref())?;
    Ok(Discretised {
        a: e.as_ref().submatrix(0, 0, n, n).to_owned(),
        b: e.as_ref().submatrix(0, n, n, m).to_owned(),
    })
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
        let g = mat![[0.0, 1.0], [-w * w, 0.0]];
        let h = mat![[0.0], [1.0]];
        let d = zoh(g.as_ref(), h.as_ref(), dt).unwrap();
        let (s, c) = (w * dt).sin_cos();
        let want_a = mat![[c, s / w], [-w * s, c]];
        let want_b = mat![[(1.0 - c) / (w * w)], [s / w]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((d.a[(i, j)] - want_a[(i, j)]).abs() < 1e-15);
            }
            assert!((d.b[(i, 0)] / want_b[(i, 0)] - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn rejects_bad_dt_and_shapes() {
        let g = mat![[0.0, 1.0], [-1.0, 0.0]];
        let h = mat![[0.0], [1.0]];
        for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                zoh(g.as_ref(), h.as_ref(), dt),
                Err(LinalgError::InvalidScalar { what: "dt", .. })
            ));
        }
        let h3 = Mat::<f64>::zeros(3, 1);
        assert!(matches!(
            zoh(g.as_ref(), h3.as_ref(), 0.1),
            Err(LinalgError::DimensionMismatch { what: "H", .. })
        ));
    }
}
