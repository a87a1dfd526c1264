//! The steady-state discrete Kalman filter in predictor form, by the dual
//! of the control Riccati equation.
//!
//! For x(k+1) = A x(k) + B u(k) + w(k), y(k) = C x(k) + v(k) with
//! E[w wᵀ] = W, E[v vᵀ] = V, the stabilising P_e of
//!
//! ```text
//!     P = A P Aᵀ − A P Cᵀ (C P Cᵀ + V)⁻¹ C P Aᵀ + W
//! ```
//!
//! is the control DARE's P for (Aᵀ, Cᵀ, Q = W, R = V), and its gain
//! K_d = (V + C P Cᵀ)⁻¹ C P Aᵀ is Lᵀ, L = A P_e Cᵀ (C P_e Cᵀ + V)⁻¹; the
//! dual closed loop Aᵀ − Cᵀ K_d is (A − L C)ᵀ, with the same spectrum. So
//! the filter is solved and certified by exactly the code of the control
//! gain ([`crate::dlqr_with`]): residual, P_e ⪰ 0, ρ(A − LC) < 1 − margin.
//! A mode the sensors cannot see and that is not damped enough (not
//! detectable) fails there, and the error says so.

use faer::{Mat, MatRef};

use crate::riccati::{dlqr_with, DareOptions, Weights};
use crate::{LqrError, Result};

/// A certified steady-state Kalman filter x̂(k+1) = A x̂ + B u + L (y − C x̂).
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    /// The filter gain L (states × sensors).
    pub l: Mat<f64>,
    /// The stabilising solution P_e of the dual DARE (the one-step
    /// prediction error covariance), states × states.
    pub p: Mat<f64>,
    /// The estimator's error dynamics A − LC.
    pub estimator: Mat<f64>,
    /// ρ(A − LC) < 1.
    pub spectral_radius: f64,
    /// The dual DARE's relative residual.
    pub residual: f64,
    /// Doubling steps taken.
    pub iterations: usize,
}

/// The Kalman filter of (A, C) with noise covariances `noise` = (W as Q,
/// V as R: W ⪰ 0 states × states, V ≻ 0 sensors × sensors), checked once.
///
/// Fails with [`LqrError::Filter`] (wrapping the dual problem's error)
/// when (A, C) is not detectable or the dual DARE cannot be certified.
pub fn kalman_with(
    a: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    noise: &Weights,
    options: &DareOptions,
) -> Result<Kalman> {
    if c.ncols() != a.nrows() {
        return Err(LqrError::Shape {
            what: "C",
            expected_rows: c.nrows(),
            expected_cols: a.nrows(),
            rows: c.nrows(),
            cols: c.ncols(),
        });
    }
    let dual = dlqr_with(a.transpose(), c.transpose(), noise, options)
        .map_err(|e| LqrError::Filter(Box::new(e)))?;
    Ok(Kalman {
        l: dual.k.transpose().to_owned(),
        p: dual.p,
        estimator: dual.closed_loop.transpose().to_owned(),
        spectral_radius: dual.spectral_radius,
        residual: dual.residual,
        iterations: dual.iterations,
    })
}

/// [`kalman_with`] with W and V checked here: MATLAB's `dlqe(A, I, C, W, V)`
/// gain in predictor form (L = A·M of MATLAB's filter-form M).
pub fn kalman(
    a: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    w: MatRef<'_, f64>,
    v: MatRef<'_, f64>,
    options: &DareOptions,
) -> Result<Kalman> {
    kalman_with(a, c, &Weights::new(w, v)?, options)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use faer::mat;

    /// Scalar: p = a²p − a²p²/(p + v) + w, i.e. p² + (v − a²v − w)p − wv = 0,
    /// l = a p / (p + v).
    #[test]
    fn scalar_filter_matches_closed_form() {
        for (a0, w0, v0) in [(0.9f64, 1.0f64, 0.1f64), (1.1, 0.5, 2.0)] {
            let b = v0 - a0 * a0 * v0 - w0;
            let p = (-b + (b * b + 4.0 * w0 * v0).sqrt()) / 2.0;
            let f = kalman(
                mat![[a0]].as_ref(),
                mat![[1.0]].as_ref(),
                mat![[w0]].as_ref(),
                mat![[v0]].as_ref(),
                &DareOptions::default(),
            )
            .unwrap();
            assert!((f.p[(0, 0)] / p - 1.0).abs() < 1e-13);
            assert!((f.l[(0, 0)] / (a0 * p / (p + v0)) - 1.0).abs() < 1e-13);
            assert!((f.estimator[(0, 0)] - (a0 - f.l[(0, 0)])).abs() < 1e-15);
        }
    }

    /// An unstable mode the sensor does not see: not detectable.
    #[test]
    fn undetectable_is_an_error() {
        let a = mat![[1.2, 0.0], [0.0, 0.5]];
        let c = mat![[0.0, 1.0]];
        let e = kalman(
            a.as_ref(),
            c.as_ref(),
            Mat::<f64>::identity(2, 2).as_ref(),
            mat![[1.0]].as_ref(),
            &DareOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, LqrError::Filter(_)), "{e}");
        assert!(e.to_string().contains("detectable"), "{e}");
    }
}
