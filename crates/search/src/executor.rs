//! The executor: owns the ask–tell loop, parallel memoised evaluation, the best so far.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::keep::Kept;
use crate::{
    Ask, Cost, Histogram, Infeasible, Iteration, Keep, Placement, Problem, Result, SearchError,
    SearchSpace, Strategy, Termination, Told,
};

/// Below this estimated batch time, a batch is evaluated on the calling thread.
pub const SERIAL_BUDGET: Duration = Duration::from_micros(200);

/// One evaluated placement.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// The placement.
    pub placement: Placement,
    /// Its cost.
    pub cost: Cost,
}

/// What a search found and how.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchReport {
    /// The strategy's name.
    pub strategy: String,
    /// The distinct placements kept ([`Executor::keep`]): every one, in the
    /// order first asked, when `kept_all`; else the best, best first.
    pub evaluated: Vec<Evaluated>,
    /// Whether `evaluated` holds every distinct placement evaluated.
    pub kept_all: bool,
    /// The costs of every distinct placement evaluated, kept or not.
    pub costs: CostSummary,
    /// The best feasible placement (ties go to the first evaluated), if any.
    pub best: Option<Best>,
    /// Placements asked for, repeats included.
    pub evaluations: usize,
    /// Distinct placements evaluated (= `evaluated.len()` when `kept_all`).
    pub unique_evaluations: usize,
    /// Distinct partial placements (fewer than k locations, e.g. greedy's
    /// forward steps) evaluated; they are not placements of the space, so
    /// they are neither in `evaluated` nor candidates for `best`.
    pub partial_evaluations: usize,
    /// Why the search stopped.
    pub termination: Termination,
    /// What the strategy reported after each batch (a GA's generations);
    /// empty for strategies that do not iterate.
    pub history: Vec<Iteration>,
}

/// The costs of every distinct placement a search evaluated.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CostSummary {
    /// Placements with a cost.
    pub feasible: usize,
    /// Placements without one.
    pub infeasible: usize,
    /// The feasible costs, on fixed logarithmic bins.
    pub histogram: Histogram,
}

/// The best placement and its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Best {
    /// The placement.
    pub placement: Placement,
    /// Its (finite) cost.
    pub cost: f64,
}

/// Progress after each batch.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// Placements asked for so far.
    pub evaluations: usize,
    /// Distinct placements evaluated so far.
    pub unique_evaluations: usize,
    /// C(n, k) if it fits in u128.
    pub space_size: Option<u128>,
    /// The best so far.
    pub best: Option<&'a Best>,
}

/// Watches a search; e.g. a progress bar.
pub trait Observer {
    /// Called after every batch.
    fn observe(&mut self, progress: &Progress<'_>);
    /// Called after every batch for which the strategy reported an
    /// [`Iteration`] (before [`Observer::observe`]).
    fn iteration(&mut self, _iteration: &Iteration) {}
    /// Asked after every batch (after [`Observer::observe`]): `Some(reason)`
    /// stops the search there, as its termination — how a caller outside
    /// the search stops it between batches (Ctrl-C, a failed callback).
    fn stop(&mut self) -> Option<Termination> {
        None
    }
}

/// Limits the executor enforces for every strategy; each that stops a
/// search is its own [`Termination`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Budget {
    /// Stop once this many distinct placements have been evaluated (a batch
    /// is cut to what is left, and the strategy is not told the cut batch).
    pub max_evaluations: Option<usize>,
    /// Stop after the first batch that ends past this much wall-clock time.
    pub time_limit: Option<Duration>,
    /// Stop as soon as the best cost is ≤ this.
    pub target_cost: Option<f64>,
}

impl Observer for () {
    fn observe(&mut self, _: &Progress<'_>) {}
}

/// Runs a strategy against a problem over a space.
pub struct Executor<'a, P: Problem + ?Sized> {
    space: &'a SearchSpace,
    problem: &'a P,
    observer: Option<&'a mut dyn Observer>,
    budget: Budget,
    keep: Keep,
}

impl<'a, P: Problem + ?Sized> Executor<'a, P> {
    /// An executor with no observer.
    pub fn new(space: &'a SearchSpace, problem: &'a P) -> Self {
        Self {
            space,
            problem,
            observer: None,
            budget: Budget::default(),
            keep: Keep::ALL,
        }
    }

    /// Sets which evaluated placements the report keeps (all by default).
    pub fn keep(mut self, keep: Keep) -> Self {
        self.keep = keep;
        self
    }

    /// Sets the budget (none by default).
    pub fn budget(mut self, budget: Budget) -> Self {
        self.budget = budget;
        self
    }

    /// Adds an observer.
    pub fn observer(mut self, observer: &'a mut dyn Observer) -> Self {
        self.observer = Some(observer);
        self
    }

    /// Costs of `batch`, in order. The first placement is evaluated on this
    /// thread and timed: when the whole batch would take less than
    /// [`SERIAL_BUDGET`], waking rayon's workers would cost more than it saves
    /// (the paper's placements are that cheap), so the rest run here too.
    /// Either way each cost is the same pure function of its placement.
    fn evaluate(&self, batch: &[&Placement]) -> Vec<Cost> {
        let one = |p: &&Placement| match self.problem.cost(p) {
            Ok(c) if !c.is_finite() => Err(Infeasible(format!("the cost is not finite ({c})"))),
            other => other,
        };
        let Some((first, rest)) = batch.split_first() else {
            return Vec::new();
        };
        let start = Instant::now();
        let mut costs = vec![one(first)];
        let estimate = start
            .elapsed()
            .saturating_mul(u32::try_from(rest.len()).unwrap_or(u32::MAX));
        if estimate < SERIAL_BUDGET || rayon::current_num_threads() == 1 {
            costs.extend(rest.iter().map(one));
        } else {
            costs.par_extend(rest.par_iter().map(one));
        }
        costs
    }

    /// Runs the loop until the strategy stops.
    ///
    /// Each distinct placement is evaluated once: a memo answers repeats,
    /// except for a strategy that [asks for each placement at most
    /// once](Strategy::asks_distinct), which needs none (so exhaustive search
    /// over any space runs in bounded memory).
    ///
    /// Fails only if the strategy asks for a placement outside the space.
    pub fn run<S: Strategy>(mut self, mut strategy: S) -> Result<SearchReport> {
        let started = Instant::now();
        let memoise = !strategy.asks_distinct();
        let mut memo: HashMap<Placement, Cost> = HashMap::new();
        let mut kept = Kept::new(self.keep);
        let mut costs = CostSummary::default();
        let mut partial = 0usize;
        let mut best: Option<Best> = None;
        let mut evaluations = 0usize;
        let mut history = Vec::new();
        let budget = self.budget;
        let space = self.space;
        // A strategy may also ask for partial placements: 1 … k−1 distinct candidates.
        let admits = |p: &Placement| {
            let i = p.indices();
            !i.is_empty() && i.len() <= space.count() && i.iter().all(|&c| c < space.candidates())
        };
        let termination = loop {
            let spent = costs.feasible + costs.infeasible + partial;
            if budget.max_evaluations.is_some_and(|max| spent >= max) {
                break Termination::MaxEvaluations;
            }
            let batch = match strategy.ask(self.space) {
                Ask::Stop(t) => break t,
                Ask::Evaluate(batch) => batch,
            };
            if let Some(bad) = batch.iter().find(|p| !admits(p)) {
                return Err(SearchError::StrategyBug {
                    strategy: strategy.name().to_string(),
                    placement: bad.indices().to_vec(),
                });
            }
            // Positions in `batch` of the placements to evaluate: the first
            // ask of each one not in the memo.
            let mut fresh: Vec<usize> = if memoise {
                let mut seen = std::collections::HashSet::new();
                (0..batch.len())
                    .filter(|&i| !memo.contains_key(&batch[i]) && seen.insert(&batch[i]))
                    .collect()
            } else {
                (0..batch.len()).collect()
            };
            let left = budget.max_evaluations.map_or(usize::MAX, |max| max - spent);
            let cut = fresh.len() > left;
            fresh.truncate(left);
            let asked: Vec<&Placement> = fresh.iter().map(|&i| &batch[i]).collect();
            let fresh_costs = self.evaluate(&asked);
            for (placement, cost) in asked.iter().zip(&fresh_costs) {
                if !space.contains(placement) {
                    partial += 1;
                    continue;
                }
                match cost {
                    Ok(c) => {
                        costs.feasible += 1;
                        costs.histogram.add(*c);
                        // Ties keep the earlier placement.
                        if best.as_ref().is_none_or(|b| *c < b.cost) {
                            best = Some(Best {
                                placement: (*placement).clone(),
                                cost: *c,
                            });
                        }
                    }
                    Err(_) => costs.infeasible += 1,
                }
                kept.offer(placement, cost);
            }
            if memoise {
                for (placement, cost) in asked.iter().zip(&fresh_costs) {
                    memo.insert((*placement).clone(), cost.clone());
                }
            }
            if cut {
                // The strategy asked for more than the budget allows: it is
                // not told a partial batch.
                evaluations += if memoise {
                    batch.iter().filter(|p| memo.contains_key(*p)).count()
                } else {
                    fresh.len()
                };
                break Termination::MaxEvaluations;
            }
            evaluations += batch.len();
            let answers: Vec<Cost> = if memoise {
                batch.iter().map(|p| memo[p].clone()).collect()
            } else {
                fresh_costs
            };
            let told: Vec<Told<'_>> = batch
                .iter()
                .zip(&answers)
                .map(|(placement, cost)| Told { placement, cost })
                .collect();
            strategy.tell(&told);
            let iteration = strategy.iteration();
            if let Some(obs) = self.observer.as_deref_mut() {
                if let Some(it) = &iteration {
                    obs.iteration(it);
                }
                obs.observe(&Progress {
                    evaluations,
                    unique_evaluations: costs.feasible + costs.infeasible,
                    space_size: self.space.size(),
                    best: best.as_ref(),
                });
            }
            history.extend(iteration);
            if let Some(t) = self.observer.as_deref_mut().and_then(|o| o.stop()) {
                break t;
            }
            if let (Some(target), Some(b)) = (budget.target_cost, &best) {
                if b.cost <= target {
                    break Termination::TargetCost;
                }
            }
            if budget.time_limit.is_some_and(|t| started.elapsed() >= t) {
                break Termination::TimeLimit;
            }
        };
        let kept_all = kept.kept_all();
        Ok(SearchReport {
            strategy: strategy.name().to_string(),
            unique_evaluations: costs.feasible + costs.infeasible,
            partial_evaluations: partial,
            evaluated: kept.into_vec(),
            kept_all,
            costs,
            best,
            evaluations,
            termination,
            history,
        })
    }
}
