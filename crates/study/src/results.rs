//! The results of a study: the results.json schema. Filling it from a search
//! is `assemble`'s job, rendering its table [`crate::table`]'s, and printing
//! its numbers and placements [`crate::format`]'s.
//!
//! The schema is documented in `docs/results.md`; fields are only ever added.

use std::collections::BTreeMap;

use quell_criterion::Sense;
use serde::{Deserialize, Serialize};

use crate::config::Config;
/// Their home was this module; the paths `results::sig3` etc. stay.
pub use crate::format::{gain_label, placement_label, sig3};
use crate::model::ModelSummary;
use crate::{Result, StudyError};

/// results.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResults {
    /// The quell version that wrote the file.
    pub quell_version: String,
    /// The criterion's name.
    pub criterion: String,
    /// `minimise` or `maximise`: which way the criterion ranks (`best`, the
    /// table's ratio and the bar chart follow it; `cost` is J as defined).
    #[serde(default)]
    pub sense: Sense,
    /// N, samples of the transient (k = 0 … N−1).
    pub samples: usize,
    /// The structure: kind, DOFs, states, natural frequencies of the kept modes.
    pub model: ModelSummary,
    /// x(0) as simulated (2n entries; a mode or static load made explicit).
    pub initial_state: Vec<f64>,
    /// The placements kept (`output.keep_evaluated`): every distinct one
    /// evaluated, in the order first asked, when `search.kept_all`; else the
    /// best, best first in the criterion's sense.
    pub evaluated: Vec<EvaluatedPlacement>,
    /// The costs of every distinct placement evaluated, kept or not.
    #[serde(default)]
    pub costs: CostSummary,
    /// The feasible placement with the least cost (`null` if none is feasible).
    pub best: Option<BestPlacement>,
    /// How the search went.
    pub search: SearchSummary,
    /// The config, as read (with defaults filled in).
    pub config: Config,
    /// A shard's part (`quell study --shard I/N`): which shard, of which config; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<crate::shard::ShardInfo>,
    /// The samples of a robust study (with `uncertainty`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<UncertaintyResults>,
}

/// One evaluated placement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvaluatedPlacement {
    /// Locations, 1-based, ascending.
    pub locations: Vec<usize>,
    /// K (count rows × 2n columns) of u = −Kx; `null` if infeasible.
    pub gain: Option<Vec<Vec<f64>>>,
    /// J; `null` if infeasible.
    pub cost: Option<f64>,
    /// Why the placement is infeasible; `null` if it is feasible.
    pub error: Option<String>,
    /// ρ(A − BK); `null` if infeasible.
    pub spectral_radius: Option<f64>,
    /// Relative Riccati residual; `null` if infeasible.
    pub riccati_residual: Option<f64>,
    /// The Kalman filter gain L (states × sensors, list of rows) of an LQG
    /// design (`estimator` given); absent otherwise or when infeasible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter_gain: Option<Vec<Vec<f64>>>,
    /// ρ(A − LC) of an LQG design; absent otherwise or when infeasible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator_spectral_radius: Option<f64>,
    /// J on the design model when the search ranks something else (the
    /// validated J); absent otherwise or when infeasible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_cost: Option<f64>,
    /// The spillover validation (with `validation`); absent otherwise or
    /// when infeasible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<ValidationSummary>,
    /// J over the sampled plants (with `uncertainty`); absent otherwise or
    /// when infeasible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<RobustSummary>,
    /// The config's extra `criteria` (name → value; `null` where one could
    /// not be evaluated); absent without extra criteria or when infeasible.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub criteria: BTreeMap<String, Option<f64>>,
    /// `true` when no other evaluated placement is at least as good on every
    /// criterion (the ranking one and the extra ones, each in its sense) and
    /// better on one; absent (false) otherwise and without extra criteria.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub pareto: bool,
}

/// `evaluated[].validation`: the controller on the validation model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValidationSummary {
    /// Whether the validation loop is stable (ρ < 1).
    pub stable: bool,
    /// ρ of the validation loop.
    pub spectral_radius: f64,
    /// The ranked criterion on the validation model; `null` when unstable.
    pub cost: Option<f64>,
    /// Σ|w_added| / (Σ|w_kept| + Σ|w_added|): the part of Σ|w| the added
    /// modes carry; `null` when unstable.
    pub residual_share: Option<f64>,
}

/// `evaluated[].robust`: J of the nominal controller over the samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobustSummary {
    /// J on the nominal model.
    pub nominal: f64,
    /// The mean over the stable samples; `null` if none is.
    pub mean: Option<f64>,
    /// The worst J; `null` when a sample's loop is unstable.
    pub worst: Option<f64>,
    /// The 90 % quantile over the stable samples (linear interpolation, NumPy's default).
    pub quantile_90: Option<f64>,
    /// The stable samples' share.
    pub stable_fraction: f64,
}

/// `uncertainty`: every sample drawn, so that anyone can recompute the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertaintyResults {
    /// One object per sample.
    pub drawn: Vec<crate::config::Drawn>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn yes() -> bool {
    true
}

/// The costs of every distinct placement evaluated (kept in `evaluated` or not).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CostSummary {
    /// Placements with a cost J.
    pub feasible: usize,
    /// Placements without one.
    pub infeasible: usize,
    /// J of the feasible ones on fixed logarithmic bins, ten per decade
    /// ([`quell_search::Histogram`]): the bins of separate shards add up.
    pub histogram: Vec<HistogramBin>,
}

/// One non-empty bin of [`CostSummary::histogram`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HistogramBin {
    /// The lower edge (J ≥ lower for J > 0).
    pub lower: f64,
    /// The upper edge (J < upper for J > 0).
    pub upper: f64,
    /// Placements in the bin.
    pub count: u64,
}

impl CostSummary {
    /// The histogram as [`quell_search::Histogram`]; `None` if a bin's edges are foreign.
    pub fn histogram(&self) -> Option<quell_search::Histogram> {
        let bins: Vec<quell_search::Bin> = self
            .histogram
            .iter()
            .map(|b| quell_search::Bin {
                lower: b.lower,
                upper: b.upper,
                count: b.count,
            })
            .collect();
        quell_search::Histogram::from_bins(&bins)
    }

    /// The summary of costs counted in `histogram`.
    pub fn of(feasible: usize, infeasible: usize, histogram: &quell_search::Histogram) -> Self {
        Self {
            feasible,
            infeasible,
            histogram: histogram
                .bins()
                .into_iter()
                .map(|b| HistogramBin {
                    lower: b.lower,
                    upper: b.upper,
                    count: b.count,
                })
                .collect(),
        }
    }
}

/// The best placement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestPlacement {
    /// Locations, 1-based, ascending.
    pub locations: Vec<usize>,
    /// J.
    pub cost: f64,
}

/// How the search went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchSummary {
    /// `exhaustive`, `random` or `ga`.
    pub strategy: String,
    /// The seed (`null` for exhaustive search).
    pub seed: Option<u64>,
    /// Placements asked for, repeats included.
    pub evaluations: usize,
    /// Distinct placements evaluated.
    pub unique_evaluations: usize,
    /// Whether `evaluated` lists every one of them (else the best, see `output.keep_evaluated`).
    #[serde(default = "yes")]
    pub kept_all: bool,
    /// Distinct partial placements (fewer actuators; greedy's forward steps)
    /// evaluated; not listed in `evaluated`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub partial_evaluations: usize,
    /// C(n, k), the size of the search space (`null` beyond 2⁶⁴).
    pub space_size: Option<u64>,
    /// Why the search stopped.
    pub termination: String,
    /// GA only: best-so-far and mean cost per generation.
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub history: Vec<GenerationSummary>,
    /// Riccati solves spent on bounds: branch and bound's monotone bounds,
    /// and for the other strategies every solve of the certificate's pass.
    #[serde(default)]
    pub bound_evaluations: usize,
    /// What is proved about `best`; `null` when the criterion has no bound.
    #[serde(default)]
    pub certificate: Option<Certificate>,
}

/// `search.certificate`: how far `best` can be from the optimum, proved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Certificate {
    /// Whether `best` is proved optimal (of the whole space; of the shard's
    /// range in a shard's part).
    pub proved_optimal: bool,
    /// The proven limit on the best J: a lower bound when minimised, an
    /// upper bound when maximised; `null` when nothing is feasible.
    pub bound: Option<f64>,
    /// |best − bound| / |best|; `null` without a best or when best is 0.
    pub gap: Option<f64>,
    /// `modal`, `monotone` or `exhaustive`: what proved it.
    pub kind: String,
    /// Single-mode (2-state) Riccati solves tabulated for the modal bound.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub single_mode_solves: usize,
}

/// One GA generation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationSummary {
    /// Generation (0 = initial population).
    pub generation: usize,
    /// Best cost so far.
    pub best: Option<f64>,
    /// Mean cost of the generation's feasible individuals.
    pub mean: Option<f64>,
    /// Infeasible individuals in the generation.
    pub infeasible: usize,
}

impl StudyResults {
    /// results.json's text (pretty-printed), as `cargo xtask study` writes it.
    pub fn to_json(&self) -> Result<String> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Whether the criterion is maximised.
    pub fn maximises(&self) -> bool {
        self.sense == Sense::Maximise
    }

    /// How much worse J is than J_best, ≥ 1: J / J_best when minimising,
    /// J_best / J when maximising; two decimals.
    pub fn ratio(&self, j: f64, best: f64) -> String {
        let r = if self.maximises() { best / j } else { j / best };
        format!("{r:.2}")
    }

    /// Orders placements best first in the criterion's sense (infeasible
    /// last), ties by location.
    pub fn by_rank(&self, a: &EvaluatedPlacement, b: &EvaluatedPlacement) -> std::cmp::Ordering {
        let key =
            |e: &EvaluatedPlacement| e.cost.map_or(f64::INFINITY, |c| self.sense.minimised(c));
        key(a)
            .total_cmp(&key(b))
            .then_with(|| a.locations.cmp(&b.locations))
    }

    /// Fails with [`StudyError::NoFeasible`] when no placement could be controlled.
    pub fn require_feasible(&self) -> Result<()> {
        if self.best.is_some() {
            return Ok(());
        }
        Err(StudyError::NoFeasible {
            count: self.evaluated.len(),
            first: self
                .evaluated
                .iter()
                .find_map(|e| e.error.clone())
                .unwrap_or_default(),
        })
    }

    /// The rows of the table: all placements in lexicographic order when
    /// there are at most `limit` and results.json keeps them all, else the
    /// `limit` best in the criterion's sense.
    pub fn table_rows(&self, limit: usize) -> Vec<&EvaluatedPlacement> {
        let mut rows: Vec<&EvaluatedPlacement> = self.evaluated.iter().collect();
        if rows.len() <= limit && self.search.kept_all {
            rows.sort_by(|a, b| a.locations.cmp(&b.locations));
        } else {
            rows.sort_by(|a, b| self.by_rank(a, b));
            rows.truncate(limit);
        }
        rows
    }
}
