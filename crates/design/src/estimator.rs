//! The estimator of an output-feedback (LQG) design: its sensors, its noise,
//! the steady-state Kalman filter of a placement and the loop it closes.
//!
//! With sensors y = C_s x + v and process noise w entering as forces,
//! x(k+1) = A x + B u + w, the filter x̂(k+1) = A x̂ + B u + L (y − C_s x̂)
//! and u = −K x̂ close the loop on z = [x; x̂] (2·states):
//!
//! ```text
//!     z(k+1) = Φ z(k) + ξ(k),   Φ = [[A, −BK], [L C_s, A − BK − L C_s]],
//!     u = −[0 K] z,   E[ξ ξᵀ] = blkdiag(W, L V Lᵀ),   z(0) = [x(0); 0].
//! ```
//!
//! Its eigenvalues are those of A − BK and of A − L C_s (the separation
//! principle; tested), so a certified K and a certified L give a stable loop.

use faer::{Mat, MatRef};
use quell_lqr::{kalman_with, DareOptions, Kalman, Weights};

use crate::{DesignError, Result};

/// Where the sensors are.
#[derive(Debug, Clone, PartialEq)]
pub enum Sensors {
    /// Row ℓ − 1 (L × states) is location ℓ's own sensor: a placement
    /// measures at its actuators, in their order.
    Collocated(Mat<f64>),
    /// The same sensors (p × states) for every placement.
    Fixed(Mat<f64>),
}

/// An estimator spec: sensors, process noise, measurement noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimator {
    /// The sensors' output rows over the plant's states.
    pub sensors: Sensors,
    /// The process-noise input (states × d): the continuous input matrix of
    /// d unit forces, zero-order held by the designer like the actuators
    /// (Γ_d = Γ·B_w); for a designer built from a discrete model, Γ_d itself.
    pub process_noise: Mat<f64>,
    /// σ_w (> 0): W = σ_w² Γ_d Γ_dᵀ.
    pub force_std: f64,
    /// σ_v (> 0): V = σ_v² I.
    pub measurement_noise_std: f64,
}

/// An estimator checked against its designer's model, its noise weights
/// (W with V for each sensor count) made once.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    sensors: Sensors,
    /// (W, σ_v² I_p) for p = 1 … (index p − 1); one entry for fixed sensors.
    noise: Vec<Weights>,
}

/// One placement's filter and the LQG loop it closes.
#[derive(Debug, Clone, PartialEq)]
pub struct LqgLoop {
    /// The certified filter: L, P_e, A − LC, ρ(A − LC).
    pub kalman: Kalman,
    /// The placement's sensor rows C_s (sensors × states).
    pub sensors: Mat<f64>,
    /// Φ of z = [x; x̂] (2·states square).
    pub closed_loop: Mat<f64>,
    /// [0 K] (inputs × 2·states): u = −[0 K] z.
    pub gain: Mat<f64>,
    /// blkdiag(W, L V Lᵀ).
    pub noise_covariance: Mat<f64>,
}

impl Estimator {
    /// Checks the spec against a model of `states` states, `locations`
    /// locations and at most `actuators` actuators per placement, with its
    /// discrete noise input `gamma_d`; errors name `estimator.<field>`.
    pub(crate) fn prepare(
        self,
        states: usize,
        locations: usize,
        actuators: usize,
        gamma_d: Mat<f64>,
    ) -> Result<Prepared> {
        let invalid = |field, rule: String| DesignError::Invalid { field, rule };
        for (field, s) in [
            ("estimator.force_std", self.force_std),
            (
                "estimator.measurement_noise_std",
                self.measurement_noise_std,
            ),
        ] {
            if !(s.is_finite() && s > 0.0) {
                return Err(invalid(field, format!("must be finite and > 0, got {s}")));
            }
        }
        let (rows, sizes) = match &self.sensors {
            Sensors::Collocated(c) => {
                if c.nrows() != locations {
                    return Err(invalid(
                        "estimator.sensors",
                        format!(
                            "needs one collocated row per location ({locations}), got {}",
                            c.nrows()
                        ),
                    ));
                }
                (c, (1..=actuators).collect::<Vec<_>>())
            }
            Sensors::Fixed(c) => {
                if c.nrows() == 0 {
                    return Err(invalid(
                        "estimator.sensors",
                        "needs at least one sensor".into(),
                    ));
                }
                (c, vec![c.nrows()])
            }
        };
        if rows.ncols() != states || !quell_linalg::is_finite(rows.as_ref()) {
            return Err(invalid(
                "estimator.sensors",
                format!(
                    "must be finite with {states} columns (one per state), got {}×{}",
                    rows.nrows(),
                    rows.ncols()
                ),
            ));
        }
        if gamma_d.nrows() != states || !quell_linalg::is_finite(gamma_d.as_ref()) {
            return Err(invalid(
                "estimator.process_noise",
                format!(
                    "must be finite with {states} rows (one per state), got {}×{}",
                    gamma_d.nrows(),
                    gamma_d.ncols()
                ),
            ));
        }
        let sw2 = self.force_std * self.force_std;
        let mut w = faer::Scale(sw2) * (&gamma_d * gamma_d.transpose());
        quell_linalg::symmetrise_in_place(w.as_mut());
        let sv2 = self.measurement_noise_std * self.measurement_noise_std;
        let noise = sizes
            .iter()
            .map(|&p| {
                let v = faer::Scale(sv2) * Mat::<f64>::identity(p, p);
                Weights::new(w.as_ref(), v.as_ref())
                    .map_err(|e| invalid("estimator.process_noise", e.to_string()))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Prepared {
            sensors: self.sensors,
            noise,
        })
    }
}

impl Prepared {
    /// The placement's filter on (A, C_s) and its loop with gain K (u = −K x̂).
    pub(crate) fn close(
        &self,
        a: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        k: MatRef<'_, f64>,
        locations: &[usize],
        options: &DareOptions,
    ) -> Result<LqgLoop> {
        let (c, noise) = match &self.sensors {
            Sensors::Collocated(rows) => (
                Mat::from_fn(locations.len(), rows.ncols(), |i, j| {
                    rows[(locations[i] - 1, j)]
                }),
                &self.noise[locations.len() - 1],
            ),
            Sensors::Fixed(rows) => (rows.clone(), &self.noise[0]),
        };
        let kalman = kalman_with(a, c.as_ref(), noise, options)?;
        let n = a.nrows();
        let bk = b * k;
        let lc = &kalman.l * &c;
        let closed_loop = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => a[(i, j)],
            (true, false) => -bk[(i, j - n)],
            (false, true) => lc[(i - n, j)],
            (false, false) => a[(i - n, j - n)] - bk[(i - n, j - n)] - lc[(i - n, j - n)],
        });
        let m = k.nrows();
        let gain = Mat::from_fn(m, 2 * n, |i, j| if j < n { 0.0 } else { k[(i, j - n)] });
        let lvl = &(&kalman.l * noise.r()) * kalman.l.transpose();
        let w = noise.q();
        let noise_covariance = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => w[(i, j)],
            (false, false) => lvl[(i - n, j - n)],
            _ => 0.0,
        });
        Ok(LqgLoop {
            kalman,
            sensors: c,
            closed_loop,
            gain,
            noise_covariance,
        })
    }
}
