//! The gramian criteria: `hac_liu` and `open_loop_h2` read the
//! controllability gramian W of the continuous open loop (A_c, B_c). Both
//! are monotone in the placement: the gramian of a union of actuators is
//! the sum of theirs, W(S ∪ T) ⪰ W(S), and tr W, every eigenvalue of W
//! (Weyl) and tr(C W Cᵀ) grow with W.

use faer::{Mat, MatRef, Side};

use crate::{finite, Criterion, CriterionError, Design, Result, Sense};

/// Hac & Liu (1993): J = tr(W)·(∏ᵢ λᵢ(W))^{1/2n} with W the controllability
/// gramian of the continuous open loop, A_c W + W A_cᵀ + B_c B_cᵀ = 0, 2n states.
/// tr W rewards the energy the actuators put into the structure, the
/// geometric mean of the eigenvalues penalises a mode they barely reach.
///
/// (∏λ)^{1/2n} = exp(mean log λ), with no underflow of the product; an
/// eigenvalue ≤ 2n·ε·λ_max (an uncontrollable mode, numerically) gives 0.
/// Maximise.
#[derive(Debug, Clone, Copy, Default)]
pub struct HacLiu;

/// J = ‖C (sI − A_c)⁻¹ B_c‖₂² = tr(C W Cᵀ), the open-loop H₂ norm² from the
/// actuators to the displacements C ([`Design::displacements`]): the
/// displacement variance per unit white-noise input intensity. Maximise.
#[derive(Debug, Clone, Copy, Default)]
pub struct OpenLoopH2;

/// The controllability gramian W of (A_c, B_c): A_c W + W A_cᵀ + B_c B_cᵀ = 0.
pub fn controllability_gramian(a_c: MatRef<'_, f64>, b_c: MatRef<'_, f64>) -> Result<Mat<f64>> {
    if b_c.nrows() != a_c.nrows() {
        return Err(CriterionError::Dimension {
            what: "continuous input matrix B_c",
            expected: format!("{} rows (one per state)", a_c.nrows()),
            got: format!("{}×{}", b_c.nrows(), b_c.ncols()),
        });
    }
    let bb = b_c * b_c.transpose();
    quell_linalg::lyapunov_continuous(a_c, bb.as_ref()).map_err(CriterionError::NoGramian)
}

impl Criterion for HacLiu {
    fn name(&self) -> &str {
        "hac_liu"
    }
    fn monotone(&self) -> bool {
        true
    }
    fn sense(&self) -> Sense {
        Sense::Maximise
    }
    fn uses_continuous(&self) -> bool {
        true
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let w = controllability_gramian(d.continuous_a, d.continuous_b)?;
        let n = w.nrows();
        if n == 0 {
            return Ok(0.0);
        }
        let trace: f64 = (0..n).map(|i| w[(i, i)]).sum();
        let lambda = w.self_adjoint_eigenvalues(Side::Lower).map_err(|_| {
            CriterionError::NoGramian(quell_linalg::LinalgError::EigenNoConvergence {
                what: "the controllability gramian",
            })
        })?;
        let max = lambda.iter().copied().fold(0.0, f64::max);
        let floor = n as f64 * f64::EPSILON * max;
        let geometric = if lambda.iter().any(|&l| l <= floor) {
            0.0
        } else {
            (lambda.iter().map(|l| l.ln()).sum::<f64>() / n as f64).exp()
        };
        finite(self.name(), trace * geometric)
    }
}

impl Criterion for OpenLoopH2 {
    fn name(&self) -> &str {
        "open_loop_h2"
    }
    fn monotone(&self) -> bool {
        true
    }
    fn sense(&self) -> Sense {
        Sense::Maximise
    }
    fn uses_continuous(&self) -> bool {
        true
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let w = controllability_gramian(d.continuous_a, d.continuous_b)?;
        let c = d.displacements;
        if c.ncols() != w.nrows() {
            return Err(CriterionError::Dimension {
                what: "displacement map C",
                expected: format!("{} columns (one per state)", w.nrows()),
                got: format!("{}×{}", c.nrows(), c.ncols()),
            });
        }
        let cw = c * &w;
        let j = (0..c.nrows())
            .map(|i| (0..c.ncols()).map(|j| cw[(i, j)] * c[(i, j)]).sum::<f64>())
            .sum();
        finite(self.name(), j)
    }
}
