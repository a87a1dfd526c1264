//! From a search report to [`StudyResults`]: the criterion's sign undone,
//! each kept placement's design (gain, certificates, extra criteria), the
//! Pareto front; and the same rules applied when shards' parts are merged.

use std::collections::{BTreeMap, HashMap, HashSet};

use quell_search::{rank_order, Cost, Infeasible, Placement, SearchReport};

use crate::config::SearchConfig;
use crate::pipeline::{rows, PlacementDesign, Study};
use crate::results::{
    BestPlacement, CostSummary, EvaluatedPlacement, GenerationSummary, SearchSummary, StudyResults,
};

/// Designs kept while the search runs, at most this many; a kept placement
/// beyond them is designed again for the results (a design is a pure
/// function of the placement), so memory stays bounded.
pub(crate) const DESIGN_CACHE: usize = 100_000;

/// What the results keep of a design.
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

impl Study {
    /// The results of a search: `designs` holds the designs computed during
    /// it (any subset); kept placements missing from it are designed again.
    pub(crate) fn assemble(
        &self,
        report: &SearchReport,
        seed: Option<u64>,
        mut designs: HashMap<Vec<usize>, DesignSummary>,
    ) -> StudyResults {
        // The search minimised −J for a maximised criterion: back to J.
        let sign = if self.maximises() { -1.0 } else { 1.0 };
        let locations: Vec<Vec<usize>> = report
            .evaluated
            .iter()
            .map(|e| self.locations_of(&e.placement))
            .collect();
        let missing: Vec<&Vec<usize>> = report
            .evaluated
            .iter()
            .zip(&locations)
            .filter(|(e, l)| e.cost.is_ok() && !designs.contains_key(*l))
            .map(|(_, l)| l)
            .collect();
        designs.extend(redesign(self, &missing));
        let mut evaluated: Vec<EvaluatedPlacement> = report
            .evaluated
            .iter()
            .zip(locations)
            .map(|(e, locations)| {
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
        self.mark_pareto(&mut evaluated);
        let histogram = if self.maximises() {
            report.costs.histogram.negated()
        } else {
            report.costs.histogram.clone()
        };
        StudyResults {
            quell_version: env!("CARGO_PKG_VERSION").to_string(),
            criterion: self.criterion().name().to_string(),
            sense: self.criterion().sense().as_str().to_string(),
            samples: self.samples(),
            model: self.model().summary(),
            initial_state: self.initial_state().to_vec(),
            evaluated,
            costs: CostSummary::of(report.costs.feasible, report.costs.infeasible, &histogram),
            best: report.best.as_ref().map(|b| BestPlacement {
                locations: self.locations_of(&b.placement),
                cost: sign * b.cost,
            }),
            search: SearchSummary {
                strategy: report.strategy.to_string(),
                seed,
                evaluations: report.evaluations,
                unique_evaluations: report.unique_evaluations,
                kept_all: report.kept_all,
                partial_evaluations: report.partial_evaluations,
                space_size: self.space().size().and_then(|s| u64::try_from(s).ok()),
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
            config: self.config().clone(),
            shard: None,
        }
    }

    /// Marks the Pareto front over the ranking criterion and the extra ones,
    /// each in its sense, among feasible placements with every value. Sorted
    /// by the ranking criterion first, a placement can only be dominated by
    /// one before it, so each is compared with the front found so far.
    fn mark_pareto(&self, evaluated: &mut [EvaluatedPlacement]) {
        let names = &self.config().criteria;
        if names.is_empty() {
            return;
        }
        let mut senses = vec![self.maximises()];
        senses.extend(
            self.extra_criteria()
                .map(|c| c.sense() == quell_criterion::Sense::Maximise),
        );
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
        for e in evaluated.iter_mut() {
            e.pareto = false;
        }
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

    /// A placement of results.json as the search saw it: candidate indices
    /// and the minimised cost (−J for a maximised criterion).
    fn as_searched(&self, e: &EvaluatedPlacement) -> Option<(Placement, Cost)> {
        let cand = &self.validated().candidates;
        let indices: Option<Vec<usize>> = e
            .locations
            .iter()
            .map(|l| cand.iter().position(|c| c == l))
            .collect();
        let placement = Placement::new(indices?).ok()?;
        let sign = if self.maximises() { -1.0 } else { 1.0 };
        let cost = match e.cost {
            Some(j) => Ok(sign * j),
            None => Err(Infeasible(e.error.clone().unwrap_or_default())),
        };
        Some((placement, cost))
    }

    /// Merges shards' parts (in shard order) into the results one process
    /// would give: for exhaustive and random search the same results.json
    /// apart from nothing (the parts hold consecutive slices of the one run's
    /// sequence); for the GA every island's placements and the best of all.
    ///
    /// `output.keep_evaluated` applies to the merged count as it would to one
    /// run: the best of the parts' best are the one run's best.
    /// `None` without parts.
    pub fn merge(&self, parts: Vec<StudyResults>) -> Option<StudyResults> {
        let mut parts = parts.into_iter();
        let mut merged = parts.next()?;
        let ga = matches!(self.config().search.strategy, SearchConfig::Ga(_));
        merged.search.seed = match &self.config().search.strategy {
            SearchConfig::Random(p) => Some(p.seed),
            SearchConfig::Ga(p) => Some(p.seed),
            _ => None,
        };
        let mut histories = vec![std::mem::take(&mut merged.search.history)];
        let mut terminations = vec![merged.search.termination.clone()];
        let mut histogram = merged.costs.histogram().unwrap_or_default();
        let mut seen: HashSet<Vec<usize>> = merged
            .evaluated
            .iter()
            .map(|e| e.locations.clone())
            .collect();
        for mut p in parts {
            histories.push(std::mem::take(&mut p.search.history));
            if !terminations.contains(&p.search.termination) {
                terminations.push(p.search.termination.clone());
            }
            merged.search.evaluations += p.search.evaluations;
            merged.search.unique_evaluations += p.search.unique_evaluations;
            merged.search.partial_evaluations += p.search.partial_evaluations;
            merged.search.kept_all &= p.search.kept_all;
            merged.costs.feasible += p.costs.feasible;
            merged.costs.infeasible += p.costs.infeasible;
            histogram.merge(&p.costs.histogram().unwrap_or_default());
            for e in p.evaluated {
                // GA islands may meet the same placement; it is listed once.
                if !ga || seen.insert(e.locations.clone()) {
                    merged.evaluated.push(e);
                }
            }
            if let Some(b) = p.best {
                // Ties keep the earlier shard's, as one run keeps the earlier placement.
                let better = merged.best.as_ref().is_none_or(|m| {
                    if merged.sense == "maximise" {
                        b.cost > m.cost
                    } else {
                        b.cost < m.cost
                    }
                });
                if better {
                    merged.best = Some(b);
                }
            }
        }
        let keep = self.config().output.keep();
        if !merged.search.kept_all || merged.search.unique_evaluations > keep.all_up_to {
            self.keep_best(&mut merged.evaluated, keep.best);
            merged.search.kept_all = false;
        }
        if ga && merged.search.kept_all {
            merged.search.unique_evaluations = merged.evaluated.len();
        }
        merged.costs = CostSummary::of(merged.costs.feasible, merged.costs.infeasible, &histogram);
        merged.search.termination = terminations.join(",");
        merged.search.history = merge_histories(&histories, self.maximises());
        self.mark_pareto(&mut merged.evaluated);
        merged.shard = None;
        Some(merged)
    }

    /// Keeps the best `n` of `evaluated`, best first, in the executor's
    /// order ([`rank_order`]).
    fn keep_best(&self, evaluated: &mut Vec<EvaluatedPlacement>, n: usize) {
        let mut ranked: Vec<((Placement, Cost), EvaluatedPlacement)> = std::mem::take(evaluated)
            .into_iter()
            .filter_map(|e| self.as_searched(&e).map(|k| (k, e)))
            .collect();
        ranked.sort_by(|a, b| rank_order((&a.0 .0, &a.0 .1), (&b.0 .0, &b.0 .1)));
        ranked.truncate(n);
        *evaluated = ranked.into_iter().map(|(_, e)| e).collect();
    }
}

/// Designs `placements` again (in parallel: they are independent).
fn redesign(study: &Study, placements: &[&Vec<usize>]) -> Vec<(Vec<usize>, DesignSummary)> {
    use rayon::prelude::*;
    placements
        .par_iter()
        .filter_map(|l| {
            study
                .design(l)
                .ok()
                .map(|d| (l.to_vec(), DesignSummary::of(&d)))
        })
        .collect()
}

/// One history entry per generation: the best over the islands in the
/// criterion's sense (an island that stopped early keeps its last best), the
/// mean of their means, the sum of their infeasible counts.
fn merge_histories(
    histories: &[Vec<GenerationSummary>],
    maximises: bool,
) -> Vec<GenerationSummary> {
    let len = histories.iter().map(Vec::len).max().unwrap_or(0);
    (0..len)
        .map(|g| {
            let best = histories
                .iter()
                .filter_map(|h| h.get(g).or(h.last()).and_then(|s| s.best))
                .reduce(if maximises { f64::max } else { f64::min });
            let means: Vec<f64> = histories
                .iter()
                .filter_map(|h| h.get(g).and_then(|s| s.mean))
                .collect();
            GenerationSummary {
                generation: g,
                best,
                mean: (!means.is_empty()).then(|| means.iter().sum::<f64>() / means.len() as f64),
                infeasible: histories
                    .iter()
                    .filter_map(|h| h.get(g))
                    .map(|s| s.infeasible)
                    .sum(),
            }
        })
        .collect()
}
