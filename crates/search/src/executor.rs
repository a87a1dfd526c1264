//! The executor: owns the ask–tell loop, parallel memoised evaluation, the best so far.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::{
    Ask, Cost, Infeasible, Placement, Problem, Result, SearchError, SearchSpace, Strategy,
    Termination, Told,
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
    pub strategy: &'static str,
    /// Every distinct placement evaluated, in the order first asked.
    pub evaluated: Vec<Evaluated>,
    /// The best feasible placement (ties go to the first evaluated), if any.
    pub best: Option<Best>,
    /// Placements asked for, repeats included.
    pub evaluations: usize,
    /// Distinct placements evaluated (= `evaluated.len()`).
    pub unique_evaluations: usize,
    /// Why the search stopped.
    pub termination: Termination,
    /// Per-generation statistics (GA only).
    pub history: Vec<crate::Generation>,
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
}

impl Observer for () {
    fn observe(&mut self, _: &Progress<'_>) {}
}

/// Runs a strategy against a problem over a space.
pub struct Executor<'a, P: Problem + ?Sized> {
    space: &'a SearchSpace,
    problem: &'a P,
    observer: Option<&'a mut dyn Observer>,
}

impl<'a, P: Problem + ?Sized> Executor<'a, P> {
    /// An executor with no observer.
    pub fn new(space: &'a SearchSpace, problem: &'a P) -> Self {
        Self {
            space,
            problem,
            observer: None,
        }
    }

    /// Adds an observer.
    pub fn observer(mut self, observer: &'a mut dyn Observer) -> Self {
        self.observer = Some(observer);
        self
    }

    /// Costs of `batch`, in order. The first placement is evaluated on this
    /// thread and timed: when the whole batch would take less than
    /// [`SERIAL_BUDGET`], waking rayon's workers would cost more than it saves
    /// (the paper's 3 placements take ~20 µs each), so the rest run here too.
    /// Either way each cost is the same pure function of its placement.
    fn evaluate(&self, batch: &[Placement]) -> Vec<Cost> {
        let one = |p: &Placement| match self.problem.cost(p) {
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
    /// Fails only if the strategy asks for a placement outside the space.
    pub fn run<S: Strategy>(mut self, mut strategy: S) -> Result<SearchReport> {
        let mut index: HashMap<Placement, usize> = HashMap::new();
        let mut evaluated: Vec<Evaluated> = Vec::new();
        let mut best: Option<Best> = None;
        let mut evaluations = 0usize;
        let termination = loop {
            let batch = match strategy.ask(self.space) {
                Ask::Stop(t) => break t,
                Ask::Evaluate(batch) => batch,
            };
            if let Some(bad) = batch.iter().find(|p| !self.space.contains(p)) {
                return Err(SearchError::StrategyBug {
                    strategy: strategy.name(),
                    placement: bad.indices().to_vec(),
                });
            }
            evaluations += batch.len();
            // New distinct placements, in the order asked.
            let mut fresh: Vec<Placement> = Vec::new();
            for p in &batch {
                if !index.contains_key(p) {
                    index.insert(p.clone(), usize::MAX);
                    fresh.push(p.clone());
                }
            }
            let costs = self.evaluate(&fresh);
            for (placement, cost) in fresh.into_iter().zip(costs) {
                if let Ok(c) = cost {
                    // Ties keep the earlier placement.
                    if best.as_ref().is_none_or(|b| c < b.cost) {
                        best = Some(Best {
                            placement: placement.clone(),
                            cost: c,
                        });
                    }
                }
                index.insert(placement.clone(), evaluated.len());
                evaluated.push(Evaluated { placement, cost });
            }
            let told: Vec<Told<'_>> = batch
                .iter()
                .map(|p| Told {
                    placement: p,
                    cost: &evaluated[index[p]].cost,
                })
                .collect();
            strategy.tell(&told);
            if let Some(obs) = self.observer.as_deref_mut() {
                obs.observe(&Progress {
                    evaluations,
                    unique_evaluations: evaluated.len(),
                    space_size: self.space.size(),
                    best: best.as_ref(),
                });
            }
        };
        Ok(SearchReport {
            strategy: strategy.name(),
            unique_evaluations: evaluated.len(),
            evaluated,
            best,
            evaluations,
            termination,
            history: strategy.history(),
        })
    }
}
