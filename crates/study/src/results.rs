//! The results of a study: the results.json schema and the Table 1 layout.
//!
//! The schema is documented in `docs/results.md`; fields are only ever added.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

use quell_search::SearchReport;
use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::model::ModelSummary;
use crate::pipeline::{rows, PlacementDesign, Study};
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
    #[serde(default = "minimise")]
    pub sense: String,
    /// N, samples of the transient (k = 0 … N−1).
    pub samples: usize,
    /// The structure: kind, DOFs, states, natural frequencies of the kept modes.
    pub model: ModelSummary,
    /// x(0) as simulated (2n entries; a mode or static load made explicit).
    pub initial_state: Vec<f64>,
    /// One entry per distinct placement evaluated, in the order first asked.
    pub evaluated: Vec<EvaluatedPlacement>,
    /// The feasible placement with the least cost (`null` if none is feasible).
    pub best: Option<BestPlacement>,
    /// How the search went.
    pub search: SearchSummary,
    /// The config, as read (with defaults filled in).
    pub config: Config,
    /// A shard's part (`quell study --shard I/N`): which shard, of which config; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<crate::shard::ShardInfo>,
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

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn minimise() -> String {
    "minimise".to_string()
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

/// What the study keeps of a design for the results.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct DesignSummary {
    gain: Vec<Vec<f64>>,
    spectral_radius: f64,
    residual: f64,
    criteria: BTreeMap<String, Option<f64>>,
}

impl DesignSummary {
    pub(crate) fn of(d: &PlacementDesign) -> Self {
        Self {
            gain: rows(&d.lqr.k),
            spectral_radius: d.lqr.spectral_radius,
            residual: d.lqr.residual,
            criteria: d.criteria.iter().cloned().collect(),
        }
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl StudyResults {
    pub(crate) fn assemble(
        study: &Study,
        report: &SearchReport,
        seed: Option<u64>,
        designs: HashMap<Vec<usize>, DesignSummary>,
    ) -> Self {
        // The search minimised −J for a maximised criterion: back to J.
        let sign = if study.maximises() { -1.0 } else { 1.0 };
        let mut evaluated: Vec<EvaluatedPlacement> = report
            .evaluated
            .iter()
            .map(|e| {
                let locations = study.locations_of(&e.placement);
                let d = designs.get(&locations);
                EvaluatedPlacement {
                    gain: d.map(|d| d.gain.clone()),
                    cost: e.cost.as_ref().ok().map(|c| sign * c),
                    error: e.cost.as_ref().err().map(|i| i.0.clone()),
                    spectral_radius: d.map(|d| d.spectral_radius),
                    riccati_residual: d.map(|d| d.residual),
                    criteria: d.map(|d| d.criteria.clone()).unwrap_or_default(),
                    pareto: false,
                    locations,
                }
            })
            .collect();
        if !study.config().criteria.is_empty() {
            mark_pareto(study, &mut evaluated);
        }
        let best = report.best.as_ref().map(|b| BestPlacement {
            locations: study.locations_of(&b.placement),
            cost: sign * b.cost,
        });
        let space = SearchSpaceSize::of(study);
        Self {
            quell_version: env!("CARGO_PKG_VERSION").to_string(),
            criterion: study.criterion().name().to_string(),
            sense: study.criterion().sense().as_str().to_string(),
            samples: study.samples(),
            model: study.model().summary(),
            initial_state: study.initial_state().to_vec(),
            evaluated,
            best,
            search: SearchSummary {
                strategy: report.strategy.to_string(),
                seed,
                evaluations: report.evaluations,
                unique_evaluations: report.unique_evaluations,
                partial_evaluations: report.partial_evaluations,
                space_size: space.0,
                termination: report.termination.as_str().to_string(),
                history: report
                    .history
                    .iter()
                    .map(|g| GenerationSummary {
                        generation: g.iteration,
                        best: finite(sign * g.best),
                        mean: finite(sign * g.mean),
                        infeasible: g.infeasible,
                    })
                    .collect(),
            },
            config: study.config().clone(),
            shard: None,
        }
    }

    /// results.json's text (pretty-printed), as `cargo xtask study` writes it.
    pub fn to_json(&self) -> Result<String> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Whether the criterion is maximised.
    pub fn maximises(&self) -> bool {
        self.sense == "maximise"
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
        if self.maximises() {
            let key = |e: &EvaluatedPlacement| e.cost.map_or(f64::INFINITY, |c| -c);
            key(a)
                .total_cmp(&key(b))
                .then_with(|| a.locations.cmp(&b.locations))
        } else {
            by_cost(a, b)
        }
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
    /// there are at most `limit`, else the `limit` best by J.
    pub fn table_rows(&self, limit: usize) -> Vec<&EvaluatedPlacement> {
        let mut rows: Vec<&EvaluatedPlacement> = self.evaluated.iter().collect();
        if rows.len() <= limit {
            rows.sort_by(|a, b| a.locations.cmp(&b.locations));
        } else {
            rows.sort_by(|a, b| self.by_rank(a, b));
            rows.truncate(limit);
        }
        rows
    }

    /// The paper's Table 1 as Markdown: placement, J (three significant
    /// digits), J / J_best, the gain K (four decimals, as the paper prints
    /// eqs. 9, 11, 13), or the reason a placement failed.
    pub fn table_markdown(&self, limit: usize) -> String {
        let best = self.best.as_ref().map(|b| b.cost);
        let mut out = String::new();
        let ratio = if self.maximises() {
            "J_best / J"
        } else {
            "J / J_best"
        };
        let _ = writeln!(out, "| placement | J | {ratio} | gain K (u = −Kx) |");
        let _ = writeln!(out, "|---|---|---|---|");
        for r in self.table_rows(limit) {
            let locs = placement_label(&r.locations);
            let mark = if self
                .best
                .as_ref()
                .is_some_and(|b| b.locations == r.locations)
            {
                " (best)"
            } else {
                ""
            };
            match (r.cost, &r.gain) {
                (Some(j), Some(k)) => {
                    let ratio = best.map_or("–".to_string(), |b| self.ratio(j, b));
                    let _ = writeln!(
                        out,
                        "| {locs}{mark} | {} | {ratio} | {} |",
                        sig3(j),
                        gain_label(k)
                    );
                }
                _ => {
                    let reason = r.error.as_deref().unwrap_or("infeasible");
                    let _ = writeln!(
                        out,
                        "| {locs} | – | – | failed: {} |",
                        reason.replace('|', "\\|")
                    );
                }
            }
        }
        if self.evaluated.len() > limit {
            let _ = writeln!(
                out,
                "\n{} of {} placements shown, best first.",
                limit,
                self.evaluated.len()
            );
        }
        out
    }

    /// The same table as aligned plain text, for a terminal.
    pub fn table_text(&self, limit: usize) -> String {
        let best = self.best.as_ref().map(|b| b.cost);
        let body: Vec<[String; 4]> = self
            .table_rows(limit)
            .into_iter()
            .map(|r| match (r.cost, &r.gain) {
                (Some(j), Some(k)) => [
                    placement_label(&r.locations),
                    sig3(j),
                    best.map_or("–".into(), |b| self.ratio(j, b)),
                    gain_label(k),
                ],
                _ => [
                    placement_label(&r.locations),
                    "–".into(),
                    "–".into(),
                    format!("failed: {}", r.error.as_deref().unwrap_or("infeasible")),
                ],
            })
            .collect();
        let ratio = if self.maximises() {
            "J_best/J"
        } else {
            "J/J_best"
        };
        let head = ["placement", "J", ratio, "gain K (u = -Kx)"].map(String::from);
        let width: Vec<usize> = (0..4)
            .map(|c| {
                body.iter()
                    .chain(std::iter::once(&head))
                    .map(|r| r[c].chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        for row in std::iter::once(&head).chain(body.iter()) {
            let line: Vec<String> = row
                .iter()
                .zip(&width)
                .map(|(cell, w)| format!("{cell}{}", " ".repeat(w - cell.chars().count())))
                .collect();
            let _ = writeln!(out, "{}", line.join("  ").trim_end());
        }
        if self.evaluated.len() > limit {
            let _ = writeln!(
                out,
                "({} of {} placements shown, best first)",
                limit,
                self.evaluated.len()
            );
        }
        out
    }
}

struct SearchSpaceSize(Option<u64>);

impl SearchSpaceSize {
    fn of(study: &Study) -> Self {
        let a = &study.config().actuators;
        let size = quell_search::SearchSpace::new(a.candidates.len(), a.count)
            .ok()
            .and_then(|s| s.size())
            .and_then(|s| u64::try_from(s).ok());
        Self(size)
    }
}

/// Marks the Pareto front over the ranking criterion and the extra ones,
/// each in its sense, among feasible placements with every value. Sorted by
/// the ranking criterion first, a placement can only be dominated by one
/// before it, so each is compared with the front found so far.
fn mark_pareto(study: &Study, evaluated: &mut [EvaluatedPlacement]) {
    let mut senses = vec![study.maximises()];
    let names = &study.config().criteria;
    senses.extend(names.iter().map(|n| {
        quell_criterion::by_name(n).is_ok_and(|c| c.sense() == quell_criterion::Sense::Maximise)
    }));
    // Each value as "lower is better".
    let point = |e: &EvaluatedPlacement| -> Option<Vec<f64>> {
        let mut v = vec![e.cost?];
        for n in names {
            v.push((*e.criteria.get(n)?)?);
        }
        Some(
            v.iter()
                .zip(&senses)
                .map(|(x, &max)| if max { -x } else { *x })
                .collect(),
        )
    };
    let mut order: Vec<(usize, Vec<f64>)> = evaluated
        .iter()
        .enumerate()
        .filter_map(|(i, e)| point(e).map(|p| (i, p)))
        .collect();
    order.sort_by(|a, b| {
        a.1.iter()
            .zip(&b.1)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let dominates = |p: &[f64], q: &[f64]| {
        p.iter().zip(q).all(|(a, b)| a <= b) && p.iter().zip(q).any(|(a, b)| a < b)
    };
    let mut front: Vec<Vec<f64>> = Vec::new();
    for (i, p) in order {
        if !front.iter().any(|f| dominates(f, &p)) {
            evaluated[i].pareto = true;
            front.push(p);
        }
    }
}

/// Orders placements by J (infeasible last), ties by location.
pub fn by_cost(a: &EvaluatedPlacement, b: &EvaluatedPlacement) -> std::cmp::Ordering {
    let (x, y) = (
        a.cost.unwrap_or(f64::INFINITY),
        b.cost.unwrap_or(f64::INFINITY),
    );
    x.total_cmp(&y).then_with(|| a.locations.cmp(&b.locations))
}

/// "3" or "2+5".
pub fn placement_label(locations: &[usize]) -> String {
    locations
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join("+")
}

/// A gain K as the table prints it: rows `[k₁, k₂, …]` with four decimals,
/// separated by `; `.
pub fn gain_label(k: &[Vec<f64>]) -> String {
    k.iter()
        .map(|row| {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
            format!("[{}]", cells.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Three significant digits, as the paper prints J (2.24, 4.90, 1.71).
pub fn sig3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..5).contains(&mag) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_significant_digits() {
        assert_eq!(sig3(2.239152), "2.24");
        assert_eq!(sig3(4.896266), "4.90");
        assert_eq!(sig3(1.707476), "1.71");
        assert_eq!(sig3(12.345), "12.3");
        assert_eq!(sig3(0.012345), "0.0123");
        assert_eq!(sig3(123456.0), "1.23e5");
    }
}
