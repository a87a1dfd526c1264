//! The continuous Lyapunov equation A X + X Aᵀ + Q = 0 for asymptotically
//! stable A (every eigenvalue in the open left half-plane), e.g. the
//! controllability gramian W of a continuous plant (A_c, B_c):
//! A_c W + W A_cᵀ + B_c B_cᵀ = 0, W = ∫₀^∞ e^{A_c t} B_c B_cᵀ e^{A_cᵀ t} dt.
//!
//! faer 0.24 keeps its real Schur form crate-private, so Bartels–Stewart is
//! not at hand; the solver is the **matrix sign function** iteration of
//! Roberts (1980) with Byers' scaling (1987), a standard, numerically
//! reliable Lyapunov solver (Benner & Quintana-Ortí 1999):
//!
//! sign([[A, Q], [0, −Aᵀ]]) = [[−I, 2X], [0, I]], and Newton's iteration
//! Z ← (cZ + Z⁻¹/c)/2 on that block-triangular Z splits into
//!
//! * A_{k+1} = (c_k A_k + A_k⁻¹ / c_k) / 2 → −I,
//! * Q_{k+1} = (c_k Q_k + A_k⁻¹ Q_k A_k⁻ᵀ / c_k) / 2 → 2X,
//!
//! with the Frobenius scaling c_k = √(‖A_k⁻¹‖_F / ‖A_k‖_F) while far from
//! convergence (quadratic once close). The sequence (c_k, A_k⁻¹) depends on
//! A only, so it is kept and reused by iterative refinement: the residual
//! R = A X + X Aᵀ + Q gives the correction E of A E + E Aᵀ + R = 0 for two
//! matrix products per step. Refinement runs while the relative residual
//! ([`lyapunov_residual`]) exceeds 16·n·ε and still decreases.
//!
//! Stability is checked first from the eigenvalues of A (the same solver as
//! [`crate::spectral_radius`]): max Re λ must be below −100·n·ε·‖A‖_F,
//! a margin above the eigenvalue solver's backward error, so an undamped
//! mode (Re λ = 0 exactly, ±ε‖A‖ computed) is refused with
//! [`LinalgError::NotStable`] rather than solved into a meaningless X.

use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, MatRef};

use crate::eigen::{eigenvalues_small, SMALL_MAX};
use crate::norm::{ensure_finite, ensure_shape, ensure_square, norm_fro};
use crate::{LinalgError, Result};

/// At most this many sign-function steps (lightly damped systems with
/// ζ = 10⁻³ need about 15–25).
const MAX_STEPS: usize = 100;

/// Refinement sweeps at most.
const MAX_REFINEMENTS: usize = 3;

/// X with A X + X Aᵀ + Q = 0, for an asymptotically stable n×n A and an
/// n×n Q; X is symmetric (exactly, by construction) when Q is.
///
/// Fails with [`LinalgError::NotSquare`], [`LinalgError::DimensionMismatch`]
/// or [`LinalgError::NonFinite`] for bad input, [`LinalgError::NotStable`]
/// when an eigenvalue of A has a real part ≥ −100·n·ε·‖A‖_F (an undamped or
/// unstable mode: no gramian exists), [`LinalgError::NoConvergence`] if the
/// sign iteration does not settle. The relative residual of the result is
/// [`lyapunov_residual`]; the tests hold it below 10⁻¹³ on lightly damped
/// modal systems and random stable matrices up to 40×40.
pub fn lyapunov_continuous(a: MatRef<'_, f64>, q: MatRef<'_, f64>) -> Result<Mat<f64>> {
    ensure_square("A", a)?;
    let n = a.nrows();
    ensure_shape("Q", q, n, n)?;
    ensure_finite("A", a)?;
    ensure_finite("Q", q)?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    ensure_stable(a)?;
    let sign = Sign::of(a)?;
    let mut x = sign.solve(q);
    let tol = 16.0 * n as f64 * f64::EPSILON;
    let mut res = lyapunov_residual(a, x.as_ref(), q);
    for _ in 0..MAX_REFINEMENTS {
        if res <= tol {
            break;
        }
        let r = &(&(a * &x) + &(&x * a.transpose())) + q;
        let better = &x + &sign.solve(r.as_ref());
        let better_res = lyapunov_residual(a, better.as_ref(), q);
        if better_res >= res {
            break;
        }
        x = better;
        res = better_res;
    }
    if q == q.transpose() {
        crate::symmetrise_in_place(x.as_mut());
    }
    Ok(x)
}

/// ‖A X + X Aᵀ + Q‖_F / (2‖A‖_F‖X‖_F + ‖Q‖_F): the backward error of X as a
/// solution of the continuous Lyapunov equation (0 for the exact X in exact
/// arithmetic; a backward-stable solver reaches a small multiple of n·ε).
/// NaN unless A, X, Q are n×n.
pub fn lyapunov_residual(a: MatRef<'_, f64>, x: MatRef<'_, f64>, q: MatRef<'_, f64>) -> f64 {
    let n = a.nrows();
    let square = |m: MatRef<'_, f64>| m.nrows() == n && m.ncols() == n;
    if !(square(a) && square(x) && square(q)) {
        return f64::NAN;
    }
    let r = &(&(a * x) + &(x * a.transpose())) + q;
    let scale = 2.0 * norm_fro(a) * norm_fro(x) + norm_fro(q);
    if scale == 0.0 {
        return 0.0;
    }
    norm_fro(r.as_ref()) / scale
}

/// [`LinalgError::NotStable`] unless max Re λ(A) < −100·n·ε·‖A‖_F.
fn ensure_stable(a: MatRef<'_, f64>) -> Result<()> {
    let n = a.nrows();
    let small = if n <= SMALL_MAX {
        eigenvalues_small(a).map(|e| e.into_iter().map(|(re, _)| re).collect::<Vec<_>>())
    } else {
        None
    };
    let re = match small {
        Some(re) => re,
        None => a
            .eigenvalues()
            .map_err(|_| LinalgError::EigenNoConvergence { what: "A" })?
            .into_iter()
            .map(|z| z.re)
            .collect(),
    };
    let max_real_part = re.into_iter().fold(f64::NEG_INFINITY, f64::max);
    let tolerance = 100.0 * n as f64 * f64::EPSILON * norm_fro(a);
    // NaN (not expected from finite input) is refused too.
    if max_real_part < -tolerance {
        Ok(())
    } else {
        Err(LinalgError::NotStable {
            what: "A",
            max_real_part,
            tolerance,
        })
    }
}

/// The sign-function sequence of A: (c_k, A_k⁻¹) for every step.
struct Sign {
    steps: Vec<(f64, Mat<f64>)>,
}

impl Sign {
    fn of(a: MatRef<'_, f64>) -> Result<Self> {
        let n = a.nrows();
        let mut ak = a.to_owned();
        let mut steps = Vec::new();
        let mut scaled = true;
        let mut close = false;
        for _ in 0..MAX_STEPS {
            let inv = ak.partial_piv_lu().inverse();
            if !crate::is_finite(inv.as_ref()) {
                break;
            }
            let c = if scaled {
                (norm_fro(inv.as_ref()) / norm_fro(ak.as_ref())).sqrt()
            } else {
                1.0
            };
            let next = faer::Scale(0.5 * c) * &ak + faer::Scale(0.5 / c) * &inv;
            let change = norm_fro((&next - &ak).as_ref());
            let size = norm_fro(next.as_ref());
            steps.push((c, inv));
            ak = next;
            if close {
                // One unscaled step after the change fell below √ε:
                // quadratic convergence puts A_k at −I to rounding.
                return Ok(Self { steps });
            }
            // Scaling helps far from −I and only slows the final
            // quadratic phase.
            if change <= 1e-2 * size {
                scaled = false;
            }
            if change <= 1e-8 * size.max(n as f64) {
                close = true;
            }
        }
        Err(LinalgError::NoConvergence {
            what: "the matrix sign iteration of the Lyapunov solver",
            iterations: MAX_STEPS,
        })
    }

    /// X of A X + X Aᵀ + Q = 0: Q_{k+1} = (c Q_k + A_k⁻¹ Q_k A_k⁻ᵀ / c) / 2, X = Q_∞ / 2.
    fn solve(&self, q: MatRef<'_, f64>) -> Mat<f64> {
        let mut qk = q.to_owned();
        for (c, inv) in &self.steps {
            let sandwich = &(inv * &qk) * inv.transpose();
            qk = faer::Scale(0.5 * c) * &qk + faer::Scale(0.5 / c) * &sandwich;
        }
        faer::Scale(0.5) * &qk
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use faer::mat;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// ẍ + 2ζω ẋ + ω² x = b u: W = b²/(4ζω) · diag(1/ω², 1).
    #[test]
    fn single_damped_oscillator_has_the_closed_form_gramian() {
        for (omega, zeta, b) in [(1.0, 0.05, 1.0), (30.0, 0.001, 0.2), (2000.0, 0.02, 3.0)] {
            let g = mat![[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]];
            let bb = mat![[0.0, 0.0], [0.0, b * b]];
            let w = lyapunov_continuous(g.as_ref(), bb.as_ref()).unwrap();
            let v = b * b / (4.0 * zeta * omega);
            let want = [v / (omega * omega), 0.0, 0.0, v];
            for (k, &wk) in want.iter().enumerate() {
                let got = w[(k % 2, k / 2)];
                assert!(
                    (got - wk).abs() <= 1e-13 * v.max(v / (omega * omega)),
                    "ω = {omega}, ζ = {zeta}: W[{k}] = {got} vs {wk}"
                );
            }
        }
    }

    /// Scalar: 2aX + q = 0.
    #[test]
    fn scalar_is_exact() {
        let x = lyapunov_continuous(mat![[-4.0]].as_ref(), mat![[2.0]].as_ref()).unwrap();
        assert!((x[(0, 0)] - 0.25).abs() <= 1e-16);
    }

    fn random_stable(n: usize, rng: &mut ChaCha8Rng) -> Mat<f64> {
        // A random matrix shifted left of its spectral abscissa.
        let m = Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let re = eigenvalues_small(m.as_ref()).unwrap();
        let abscissa = re.iter().map(|z| z.0).fold(f64::NEG_INFINITY, f64::max);
        let shift = abscissa + rng.random_range(0.05..1.0);
        Mat::from_fn(n, n, |i, j| m[(i, j)] - if i == j { shift } else { 0.0 })
    }

    #[test]
    fn random_stable_matrices_have_small_residuals() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in [1, 2, 3, 5, 8, 13, 24, 40] {
            for _ in 0..4 {
                let a = random_stable(n, &mut rng);
                let h = Mat::from_fn(n, 2, |_, _| rng.random_range(-1.0..1.0));
                let q = &h * h.transpose();
                let x = lyapunov_continuous(a.as_ref(), q.as_ref()).unwrap();
                let res = lyapunov_residual(a.as_ref(), x.as_ref(), q.as_ref());
                assert!(
                    res <= 16.0 * n as f64 * f64::EPSILON,
                    "n = {n}: residual {res:e}"
                );
                assert_eq!(x, x.transpose());
            }
        }
    }

    /// Modal systems in physical-like coordinates: blocks [[0, 1], [−ω², −2ζω]]
    /// mixed by a random orthogonal-ish similarity, ζ = 0.001 … 0.05,
    /// ω over three decades.
    #[test]
    fn lightly_damped_modal_systems_have_small_residuals() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for modes in [1, 3, 6, 12] {
            for zeta in [0.001, 0.01, 0.05] {
                let n = 2 * modes;
                let mut a = Mat::<f64>::zeros(n, n);
                for k in 0..modes {
                    let omega = 10f64.powf(rng.random_range(0.0..3.0));
                    a[(2 * k, 2 * k + 1)] = 1.0;
                    a[(2 * k + 1, 2 * k)] = -omega * omega;
                    a[(2 * k + 1, 2 * k + 1)] = -2.0 * zeta * omega;
                }
                // Couple the modes weakly (non-proportional damping).
                for i in 0..modes {
                    for j in 0..modes {
                        if i != j {
                            a[(2 * i + 1, 2 * j + 1)] = -1e-3 * zeta * rng.random_range(0.0..1.0);
                        }
                    }
                }
                let h = Mat::from_fn(n, 2, |i, _| {
                    if i % 2 == 1 {
                        rng.random_range(-1.0..1.0)
                    } else {
                        0.0
                    }
                });
                let q = &h * h.transpose();
                let x = lyapunov_continuous(a.as_ref(), q.as_ref()).unwrap();
                let res = lyapunov_residual(a.as_ref(), x.as_ref(), q.as_ref());
                assert!(
                    res <= 16.0 * n as f64 * f64::EPSILON,
                    "{modes} modes, ζ = {zeta}: residual {res:e}"
                );
            }
        }
    }

    #[test]
    fn undamped_and_unstable_are_refused() {
        let undamped = mat![[0.0, 1.0], [-4.0, 0.0]];
        let unstable = mat![[0.1, 1.0], [-4.0, 0.0]];
        let q = Mat::<f64>::identity(2, 2);
        for a in [&undamped, &unstable] {
            let err = lyapunov_continuous(a.as_ref(), q.as_ref()).unwrap_err();
            assert!(matches!(err, LinalgError::NotStable { .. }), "{err}");
            assert!(
                err.to_string().contains("not asymptotically stable"),
                "{err}"
            );
        }
        assert!(matches!(
            lyapunov_continuous(Mat::<f64>::zeros(2, 3).as_ref(), q.as_ref()),
            Err(LinalgError::NotSquare { .. })
        ));
        assert!(matches!(
            lyapunov_continuous(mat![[-1.0]].as_ref(), q.as_ref()),
            Err(LinalgError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            lyapunov_continuous(mat![[f64::NAN]].as_ref(), mat![[1.0]].as_ref()),
            Err(LinalgError::NonFinite { .. })
        ));
        assert_eq!(
            lyapunov_continuous(
                Mat::<f64>::zeros(0, 0).as_ref(),
                Mat::<f64>::zeros(0, 0).as_ref()
            )
            .unwrap()
            .nrows(),
            0
        );
    }
}
