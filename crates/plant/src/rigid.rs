//! Rigid-body modes of structures no support holds (free–free beams,
//! free plates, FE models without boundary conditions).
//!
//! K is then singular, positive semi-definite. The dense eigensolver needs
//! only M positive definite; the solves of [`crate::refine`] and of sparse
//! shift-invert Lanczos use K − σM with σ = −[`SHIFT`]·λₛ < 0, where
//! λₛ = tr K / tr M is the model's own eigenvalue scale (the mean DOF
//! stiffness over the mean DOF mass): positive definite, and its pivots are
//! at least ~[`SHIFT`] of their diagonal, well above the singularity test.
//!
//! A mode is rigid when ω < [`RIGID_BODY_RTOL`]·ωₛ, ωₛ = √λₛ: a rigid-body
//! mode computed in double precision has ω ≈ √u·ωₘₐₓ-ish (1e-8 ωₛ), an
//! elastic mode of any sane mesh has ω ≳ 1e-5 ωₛ. Rigid modes are reported
//! with frequency exactly 0 and, by [`RigidBodyModes::Exclude`] (the
//! default), left out of the controlled model.

use faer::Mat;
use quell_linalg::Eigenpairs;
use serde::{Deserialize, Serialize};

/// What a model keeps of its rigid-body modes (`rigid_body_modes`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RigidBodyModes {
    /// The controlled model keeps the elastic modes only: vibration, not drift.
    #[default]
    Exclude,
    /// They stay, at frequency 0 (a placement that cannot stabilise them is infeasible).
    Include,
}

/// ω below this fraction of ωₛ = √(tr K / tr M) is a rigid-body mode.
pub const RIGID_BODY_RTOL: f64 = 1e-6;

/// The shift of a singular K: σ = −SHIFT·tr K / tr M.
pub const SHIFT: f64 = 1e-9;

/// Most rigid-body modes a structure has (three translations, three rotations).
pub const MAX_RIGID_BODY_MODES: usize = 6;

/// λₛ = tr K / tr M from the diagonals' sums (1 when either is not positive).
pub(crate) fn lambda_scale(k_trace: f64, m_trace: f64) -> f64 {
    let s = k_trace / m_trace;
    if s.is_finite() && s > 0.0 {
        s
    } else {
        1.0
    }
}

/// σ for a singular K of scale λₛ.
pub(crate) fn shift(lambda_scale: f64) -> f64 {
    -SHIFT * lambda_scale
}

/// How many of the (ascending) eigenvalues are rigid-body modes.
pub(crate) fn count(values: &[f64], lambda_scale: f64) -> usize {
    let limit = RIGID_BODY_RTOL * RIGID_BODY_RTOL * lambda_scale;
    values.iter().take_while(|&&l| l < limit).count()
}

/// The pairs with their `rigid` leading ones excluded, or kept at λ = 0.
pub(crate) fn treat(pairs: Eigenpairs, rigid: usize, policy: RigidBodyModes) -> Eigenpairs {
    if rigid == 0 {
        return pairs;
    }
    match policy {
        RigidBodyModes::Include => {
            let mut pairs = pairs;
            pairs.values[..rigid].fill(0.0);
            pairs
        }
        RigidBodyModes::Exclude => {
            let v = &pairs.vectors;
            let kept = pairs.values.len() - rigid;
            Eigenpairs {
                values: pairs.values[rigid..].to_vec(),
                vectors: Mat::from_fn(v.nrows(), kept, |i, j| v[(i, j + rigid)]),
            }
        }
    }
}

/// What results.json says of a model's rigid-body modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RigidBodySummary {
    /// Rigid-body modes found (ω < [`RIGID_BODY_RTOL`]·ωₛ).
    pub found: usize,
    /// How many of them the controlled model leaves out (all, or none).
    pub excluded: usize,
}

impl RigidBodySummary {
    /// `found` modes under `policy`; `None` when there are none.
    pub fn of(found: usize, policy: RigidBodyModes) -> Option<Self> {
        (found > 0).then_some(Self {
            found,
            excluded: if policy == RigidBodyModes::Exclude {
                found
            } else {
                0
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_treats_the_leading_rigid_modes() {
        let pairs = Eigenpairs {
            values: vec![-1e-9, 1e-8, 4.0, 9.0],
            vectors: Mat::from_fn(4, 4, |i, j| f64::from(u8::from(i == j))),
        };
        // λₛ = 1e6: limit 1e-12 · 1e6 = 1e-6.
        assert_eq!(count(&pairs.values, 1e6), 2);
        let kept = treat(pairs.clone(), 2, RigidBodyModes::Exclude);
        assert_eq!(kept.values, [4.0, 9.0]);
        assert_eq!(kept.vectors[(2, 0)], 1.0);
        let all = treat(pairs, 2, RigidBodyModes::Include);
        assert_eq!(all.values, [0.0, 0.0, 4.0, 9.0]);
        assert_eq!(
            RigidBodySummary::of(2, RigidBodyModes::Exclude),
            Some(RigidBodySummary {
                found: 2,
                excluded: 2
            })
        );
        assert_eq!(RigidBodySummary::of(0, RigidBodyModes::Include), None);
    }
}
