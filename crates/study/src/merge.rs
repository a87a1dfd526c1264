//! Shards' parts (`Study::run_shard`) merged into the results one process
//! would give, by the rules `assemble` applies to one search.

use quell_search::{rank_order, Cost, Infeasible, Placement};

use crate::config::SearchConfig;
use crate::pipeline::Study;
use crate::results::{CostSummary, EvaluatedPlacement, GenerationSummary, StudyResults};

impl Study {
    /// Merges shards' parts (in shard order) into the results one process
    /// would give: for exhaustive and random search the same results.json
    /// (the parts hold consecutive slices of the one run's sequence); for
    /// the GA every island's placements and the best of all.
    ///
    /// `output.keep_evaluated` applies to the merged count as it would to one
    /// run: the best of the parts' best are the one run's best.
    ///
    /// GA islands may meet the same placement: it is listed, and counted in
    /// `unique_evaluations` and `costs`, once for every island's list it is
    /// seen in. That is exact when every part kept all its placements
    /// (`kept_all`), whatever the merge keeps. A part that kept only its
    /// best may have dropped a placement another island also met; that one
    /// is then counted once per island, so the counts are an upper bound
    /// (and the merged `kept_all` is false).
    ///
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
        let mut certificates = vec![merged.search.certificate.clone()];
        let mut histogram = merged.costs.histogram().unwrap_or_default();
        let mut seen: std::collections::HashSet<Vec<usize>> = merged
            .evaluated
            .iter()
            .map(|e| e.locations.clone())
            .collect();
        for mut p in parts {
            histories.push(std::mem::take(&mut p.search.history));
            if !terminations.contains(&p.search.termination) {
                terminations.push(p.search.termination.clone());
            }
            certificates.push(p.search.certificate.clone());
            merged.search.bound_evaluations += p.search.bound_evaluations;
            merged.search.evaluations += p.search.evaluations;
            merged.search.unique_evaluations += p.search.unique_evaluations;
            merged.search.partial_evaluations += p.search.partial_evaluations;
            merged.search.kept_all &= p.search.kept_all;
            merged.costs.feasible += p.costs.feasible;
            merged.costs.infeasible += p.costs.infeasible;
            histogram.merge(&p.costs.histogram().unwrap_or_default());
            for e in p.evaluated {
                // Exhaustive and random parts are disjoint slices of one run.
                if !ga || seen.insert(e.locations.clone()) {
                    merged.evaluated.push(e);
                    continue;
                }
                // Two islands met it: both counted it, the merge counts it once.
                let s = &mut merged.search;
                s.unique_evaluations = s.unique_evaluations.saturating_sub(1);
                let c = &mut merged.costs;
                match e.cost {
                    Some(j) => {
                        c.feasible = c.feasible.saturating_sub(1);
                        histogram.remove(j);
                    }
                    None => c.infeasible = c.infeasible.saturating_sub(1),
                }
            }
            if let Some(b) = p.best {
                // Ties keep the earlier shard's, as one run keeps the earlier placement.
                let better = merged
                    .best
                    .as_ref()
                    .is_none_or(|m| merged.sense.better(b.cost, m.cost));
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
        merged.costs = CostSummary::of(merged.costs.feasible, merged.costs.infeasible, &histogram);
        merged.search.termination = terminations.join(",");
        merged.search.history = merge_histories(&histories, self.maximises());
        self.mark_pareto(&mut merged.evaluated);
        // Exhaustive and branch-and-bound parts each proved their range.
        let ranges = matches!(
            self.config().search.strategy,
            SearchConfig::Exhaustive(_) | SearchConfig::BranchAndBound(_)
        );
        merged.search.certificate = self.merge_certificates(&certificates, ranges, &merged);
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
        let cost = match e.cost {
            Some(j) => Ok(self.sense().minimised(j)),
            None => Err(Infeasible(e.error.clone().unwrap_or_default())),
        };
        Some((placement, cost))
    }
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
