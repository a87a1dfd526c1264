//! From a search report to [`StudyResults`]: the criterion's sign undone,
//! each kept placement's design (gain, certificates, extra criteria), the
//! Pareto front (which `merge` marks again over the merged parts).

use std::collections::HashMap;

use quell_search::SearchReport;

use crate::pipeline::Study;
use crate::results::{
    BestPlacement, CostSummary, EvaluatedPlacement, GenerationSummary, SearchSummary, StudyResults,
};
use crate::summary::DesignSummary;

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
        let j = |c: f64| self.sense().minimised(c);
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
                    cost: e.cost.as_ref().ok().map(|&c| j(c)),
                    error: e.cost.as_ref().err().map(|i| i.0.clone()),
                    spectral_radius: d.map(|d| d.spectral_radius),
                    riccati_residual: d.map(|d| d.residual),
                    criteria: d.map(|d| d.criteria.clone()).unwrap_or_default(),
                    filter_gain: d.and_then(|d| d.filter_gain.clone()),
                    estimator_spectral_radius: d.and_then(|d| d.estimator_spectral_radius),
                    nominal_cost: d.and_then(|d| d.nominal_cost),
                    validation: d.and_then(|d| d.validation),
                    robust: d.and_then(|d| d.robust),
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
            sense: self.sense(),
            samples: self.samples(),
            model: self.model().summary(),
            initial_state: self.initial_state().to_vec(),
            evaluated,
            costs: CostSummary::of(report.costs.feasible, report.costs.infeasible, &histogram),
            best: report.best.as_ref().map(|b| BestPlacement {
                locations: self.locations_of(&b.placement),
                cost: j(b.cost),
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
                        best: finite(j(g.best)),
                        mean: finite(j(g.mean)),
                        infeasible: g.infeasible,
                    })
                    .collect(),
                bound_evaluations: 0,
                certificate: None,
            },
            config: self.config().clone(),
            shard: None,
            uncertainty: self.validated().uncertainty.as_ref().map(|(drawn, _)| {
                crate::results::UncertaintyResults {
                    drawn: drawn.clone(),
                }
            }),
        }
    }

    /// Marks the Pareto front over the ranking criterion and the extra ones,
    /// each in its sense, among feasible placements with every value. Sorted
    /// by the ranking criterion first, a placement can only be dominated by
    /// one before it, so each is compared with the front found so far.
    pub(crate) fn mark_pareto(&self, evaluated: &mut [EvaluatedPlacement]) {
        let names = &self.config().criteria;
        if names.is_empty() {
            return;
        }
        let mut senses = vec![self.sense()];
        senses.extend(self.extra_criteria().map(|c| c.sense()));
        // Each value as "lower is better".
        let point = |e: &EvaluatedPlacement| -> Option<Vec<f64>> {
            let mut v = vec![e.cost?];
            for n in names {
                v.push((*e.criteria.get(n)?)?);
            }
            Some(
                v.iter()
                    .zip(&senses)
                    .map(|(&x, s)| s.minimised(x))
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
}

/// Designs `placements` again (in parallel: they are independent).
fn redesign(study: &Study, placements: &[&Vec<usize>]) -> Vec<(Vec<usize>, DesignSummary)> {
    use rayon::prelude::*;
    placements
        .par_iter()
        .filter_map(|l| {
            study
                .designer()
                .evaluate(l)
                .ok()
                .map(|d| (l.to_vec(), DesignSummary::of(&d)))
        })
        .collect()
}
