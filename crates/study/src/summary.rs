//! What results.json keeps of one placement's design, and the bound on how
//! many are kept while a search runs.

use std::collections::BTreeMap;

use faer::Mat;
use quell_design::Evaluation;

use crate::results::{RobustSummary, ValidationSummary};

/// Designs kept while the search runs, at most this many; a kept placement
/// beyond them is designed again for the results (a design is a pure
/// function of the placement), so memory stays bounded.
pub(crate) const DESIGN_CACHE: usize = 100_000;

/// What the results keep of a design.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DesignSummary {
    pub(crate) gain: Vec<Vec<f64>>,
    pub(crate) spectral_radius: f64,
    pub(crate) residual: f64,
    pub(crate) criteria: BTreeMap<String, Option<f64>>,
    /// L (states × sensors) of an LQG design.
    pub(crate) filter_gain: Option<Vec<Vec<f64>>>,
    /// ρ(A − LC) of an LQG design.
    pub(crate) estimator_spectral_radius: Option<f64>,
    /// J on the design model, when something else ranks (validation).
    pub(crate) nominal_cost: Option<f64>,
    /// The spillover validation.
    pub(crate) validation: Option<ValidationSummary>,
    /// J over the sampled plants.
    pub(crate) robust: Option<RobustSummary>,
}

impl DesignSummary {
    /// The summary of a design's LQR solution and its other criteria.
    pub(crate) fn of(d: &Evaluation) -> Self {
        let Evaluation {
            lqr,
            criteria,
            lqg,
            nominal_cost,
            validation,
            robust,
            ..
        } = d;
        let (nominal_cost, validation) = (*nominal_cost, *validation);
        Self {
            gain: rows(&lqr.k),
            spectral_radius: lqr.spectral_radius,
            residual: lqr.residual,
            criteria: criteria.iter().cloned().collect(),
            filter_gain: lqg.as_ref().map(|l| rows(&l.kalman.l)),
            estimator_spectral_radius: lqg.as_ref().map(|l| l.kalman.spectral_radius),
            nominal_cost: (validation.is_some() || robust.is_some()).then_some(nominal_cost),
            robust: robust.as_ref().map(|r| RobustSummary {
                nominal: r.nominal,
                mean: r.mean,
                worst: r.worst,
                quantile_90: r.quantile_90,
                stable_fraction: r.stable_fraction,
            }),
            validation: validation.map(|v| ValidationSummary {
                stable: v.stable,
                spectral_radius: v.spectral_radius,
                cost: v.cost,
                residual_share: v.residual_share,
            }),
        }
    }
}

/// Rows of a matrix as nested vectors, for JSON.
pub(crate) fn rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}
