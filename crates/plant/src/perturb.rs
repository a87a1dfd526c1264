//! Sampled plants for robust evaluation: the nominal model with scaled
//! parameters, in the same coordinates and with the same locations.
//!
//! * A modal model (a beam, a reduced FE model; M = I, K = Ω²): mode i's
//!   ωᵢ·sᵢ and ζᵢ, location ℓ's modal input column times gₗ, so
//!   K = diag((ωᵢsᵢ)²), C = diag(2ζᵢωᵢsᵢ), F = F·diag(g).
//! * A chain: every mass, every element's stiffness and damping scaled
//!   ([`Chain::scaled`]).
//! * A second-order plant in physical coordinates: M, C, K by the
//!   congruence D^{1/2} X D^{1/2} with D the per-DOF scales (a diagonal X
//!   is scaled entry by entry, as a chain's masses).

use faer::Mat;

use crate::{Chain, Model, PlantError, Result, SecondOrderSystem};

impl Model {
    /// The undamped natural frequencies ωᵢ (rad/s) of a modal model's
    /// coordinates, √Kᵢᵢ; `None` for a physical model.
    pub fn modal_frequencies(&self) -> Option<Vec<f64>> {
        self.modal.then(|| {
            let k = self.system.stiffness();
            (0..self.coordinates())
                .map(|i| k[(i, i)].max(0.0).sqrt())
                .collect()
        })
    }

    /// The damping ratios ζᵢ = Cᵢᵢ / (2ωᵢ) of a modal model (0 for a rigid mode).
    pub fn modal_damping_ratios(&self) -> Option<Vec<f64>> {
        let omega = self.modal_frequencies()?;
        let c = self.system.damping();
        Some(
            omega
                .iter()
                .enumerate()
                .map(|(i, &w)| if w > 0.0 { c[(i, i)] / (2.0 * w) } else { 0.0 })
                .collect(),
        )
    }

    /// A sample of a modal model: ωᵢ·`frequency_scale`ᵢ, ζᵢ = `damping_ratio`ᵢ,
    /// column ℓ of F times `gain_scale`ℓ (one entry per mode, per mode, per
    /// location). A physical model is refused (field `uncertainty`).
    pub fn modal_sample(
        &self,
        frequency_scale: &[f64],
        damping_ratio: &[f64],
        gain_scale: &[f64],
    ) -> Result<SecondOrderSystem> {
        let omega = self.modal_frequencies().ok_or(PlantError::Matrix {
            field: "uncertainty",
            rule: "a modal sample needs a modal model".into(),
        })?;
        let (r, l) = (omega.len(), self.system.locations());
        for (field, got, want) in [
            ("uncertainty.frequency_scale", frequency_scale.len(), r),
            ("uncertainty.damping_ratio", damping_ratio.len(), r),
            ("uncertainty.actuator_gain_scale", gain_scale.len(), l),
        ] {
            if got != want {
                return Err(PlantError::Length {
                    field,
                    expected: want,
                    got,
                });
            }
        }
        let w: Vec<f64> = omega
            .iter()
            .zip(frequency_scale)
            .map(|(w, s)| w * s)
            .collect();
        let diag =
            |v: &dyn Fn(usize) -> f64| Mat::from_fn(r, r, |i, j| if i == j { v(i) } else { 0.0 });
        let f = self.system.influence();
        SecondOrderSystem::new(
            Mat::identity(r, r),
            diag(&|i| 2.0 * damping_ratio[i] * w[i]),
            diag(&|i| w[i] * w[i]),
            Mat::from_fn(r, l, |i, j| f[(i, j)] * gain_scale[j]),
        )
    }

    /// A sample of a physical second-order model: M, C, K by the congruence
    /// D^{1/2} X D^{1/2}, D the per-DOF scales of each (one entry per DOF).
    pub fn physical_sample(
        &self,
        mass_scale: &[f64],
        stiffness_scale: &[f64],
        damping_scale: &[f64],
    ) -> Result<SecondOrderSystem> {
        let n = self.coordinates();
        let scaled = |field, x: faer::MatRef<'_, f64>, s: &[f64]| {
            if s.len() != n {
                return Err(PlantError::Length {
                    field,
                    expected: n,
                    got: s.len(),
                });
            }
            Ok(Mat::from_fn(n, n, |i, j| (s[i] * s[j]).sqrt() * x[(i, j)]))
        };
        let sys = &self.system;
        SecondOrderSystem::new(
            scaled("uncertainty.mass_scale", sys.mass(), mass_scale)?,
            scaled("uncertainty.damping_scale", sys.damping(), damping_scale)?,
            scaled(
                "uncertainty.stiffness_scale",
                sys.stiffness(),
                stiffness_scale,
            )?,
            sys.influence().to_owned(),
        )
    }
}

impl Chain {
    /// The chain with each mass, element stiffness and element damping
    /// times its scale (n, n+1, n+1 entries).
    pub fn scaled(&self, mass: &[f64], stiffness: &[f64], damping: &[f64]) -> Result<Chain> {
        let times = |field, v: &[f64], s: &[f64]| {
            if v.len() != s.len() {
                return Err(PlantError::Length {
                    field,
                    expected: v.len(),
                    got: s.len(),
                });
            }
            Ok(v.iter().zip(s).map(|(a, b)| a * b).collect())
        };
        Ok(Chain {
            masses: times("uncertainty.mass_scale", &self.masses, mass)?,
            stiffness: times("uncertainty.stiffness_scale", &self.stiffness, stiffness)?,
            damping: times("uncertainty.damping_scale", &self.damping, damping)?,
        })
    }
}
