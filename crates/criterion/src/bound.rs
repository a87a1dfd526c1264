//! The criteria's side of the modal-decoupling bound: what a node of a
//! branch-and-bound search knows of each mode ([`ModalRiccati`]), and the
//! lower bounds of the quadratic costs built from it (proofs in
//! docs/search.md).
//!
//! With A and Q block-diagonal by mode and each mode's input matrix of rank
//! one, dropping the other modes' (non-negative) state cost leaves a
//! one-input problem per mode whose Riccati solution Pᵢ(sᵢ) depends on the
//! placement only through sᵢ and does not increase with it. Splitting R
//! between the modes, R = Σᵢ wᵢ R (wᵢ ≥ 0, Σ wᵢ = 1), splits the cost too:
//! for every u, J(u) = Σᵢ [Σₖ xᵢᵀQᵢxᵢ + wᵢ uᵀRu] ≥ Σᵢ x₀ᵢᵀ Pᵢ(sᵢ/wᵢ) x₀ᵢ.

use faer::Mat;

/// What the modal-decoupling bound gives a criterion at one node: per
/// mode, a matrix below its single-mode Riccati solution for every
/// placement of the node.
pub trait ModalRiccati {
    /// x(0) of the design.
    fn initial_state(&self) -> &[f64];
    /// The number of modes (blocks).
    fn modes(&self) -> usize;
    /// The states of mode `mode` (indices into x).
    fn states(&self, mode: usize) -> &[usize];
    /// L with L ⪯ Pᵢ(sᵢ/`share`) for every placement of the node: the
    /// mode's single-mode Riccati solution with the fraction `share` ∈ (0, 1]
    /// of R; `None` when none is known (0 ⪯ Pᵢ is all that is).
    fn riccati(&self, mode: usize, share: f64) -> Option<Mat<f64>>;
}

/// x_bᵀ L x_b over the states of one mode.
fn form(l: &Mat<f64>, x: &[f64], states: &[usize]) -> f64 {
    let mut j = 0.0;
    for (a, &sa) in states.iter().enumerate() {
        for (b, &sb) in states.iter().enumerate() {
            j += x[sa] * l[(a, b)] * x[sb];
        }
    }
    j
}

/// x₀ᵀ P x₀ ≥ Σᵢ x₀ᵢᵀ Pᵢ(sᵢ/wᵢ) x₀ᵢ for any split w of R: the best of the
/// splits that give one mode all of R, and the split in proportion to the
/// modes' own bounds.
pub(crate) fn quadratic(modes: &dyn ModalRiccati) -> Option<f64> {
    let x = modes.initial_state();
    let active: Vec<usize> = (0..modes.modes())
        .filter(|&i| {
            modes
                .states(i)
                .iter()
                .any(|&s| x.get(s).is_some_and(|v| *v != 0.0))
        })
        .collect();
    let fits = (0..modes.modes()).all(|i| modes.states(i).iter().all(|&s| s < x.len()));
    if !fits {
        return None;
    }
    let term = |i: usize, share: f64| {
        modes
            .riccati(i, share)
            .map_or(0.0, |l| form(&l, x, modes.states(i)).max(0.0))
    };
    let whole: Vec<f64> = active.iter().map(|&i| term(i, 1.0)).collect();
    let mut best = whole.iter().copied().fold(0.0, f64::max);
    let total: f64 = whole.iter().sum();
    if active.len() > 1 && total > 0.0 {
        let split: f64 = active
            .iter()
            .zip(&whole)
            .filter(|(_, &t)| t > 0.0)
            .map(|(&i, &t)| term(i, t / total))
            .sum();
        best = best.max(split);
    }
    Some(best)
}

/// tr P = Σⱼ eⱼᵀ P eⱼ ≥ Σᵢ tr Pᵢ(sᵢ): each unit state lies on one mode.
pub(crate) fn expected(modes: &dyn ModalRiccati) -> Option<f64> {
    let mut j = 0.0;
    for i in 0..modes.modes() {
        if let Some(l) = modes.riccati(i, 1.0) {
            j += (0..l.nrows()).map(|d| l[(d, d)]).sum::<f64>().max(0.0);
        }
    }
    Some(j)
}
