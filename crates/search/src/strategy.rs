//! The strategy side: which placements to try next, and when to stop.

use crate::{Cost, Placement, SearchSpace};

/// Why a search stopped.
///
/// Non-exhaustive: strategies written outside quell say their own reason
/// with [`Termination::Custom`]; the executor's shared budgets have their
/// own variants.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Termination {
    /// Every placement the strategy meant to try was tried (exhaustive, or
    /// random search with its samples drawn).
    Exhausted,
    /// The generation limit was reached.
    Generations,
    /// The best cost changed by less than the function tolerance over the
    /// stall generations.
    StallGenerations,
    /// The best cost reached the fitness limit.
    FitnessLimit,
    /// The executor's `max_evaluations` budget was spent.
    MaxEvaluations,
    /// The executor's `time_limit` passed.
    TimeLimit,
    /// The best cost reached the executor's `target_cost`.
    TargetCost,
    /// No neighbour improves on the current placement (greedy's swap phase).
    LocalOptimum,
    /// A strategy's own reason (snake_case by convention, e.g. `cooled`).
    Custom(String),
}

impl Termination {
    /// The snake_case name used in results.json.
    pub fn as_str(&self) -> &str {
        match self {
            Self::Exhausted => "exhausted",
            Self::Generations => "generations",
            Self::StallGenerations => "stall_generations",
            Self::FitnessLimit => "fitness_limit",
            Self::MaxEvaluations => "max_evaluations",
            Self::TimeLimit => "time_limit",
            Self::TargetCost => "target_cost",
            Self::LocalOptimum => "local_optimum",
            Self::Custom(reason) => reason,
        }
    }
}

/// What a strategy may report after each batch it was told, e.g. a GA's
/// generation: the executor forwards it to the observer and keeps it in
/// [`SearchReport::history`](crate::SearchReport::history).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Iteration {
    /// Iteration number (0 = the first batch).
    pub iteration: usize,
    /// Best cost found so far (never increases).
    pub best: f64,
    /// Mean cost of this iteration's feasible placements (NaN if none).
    pub mean: f64,
    /// Placements of this iteration that were infeasible.
    pub infeasible: usize,
}

/// What a strategy wants next.
#[derive(Debug, Clone, PartialEq)]
pub enum Ask {
    /// Evaluate these placements (duplicates and already-known ones are
    /// allowed: the executor answers them from its memo) and tell me.
    Evaluate(Vec<Placement>),
    /// Stop, for this reason.
    Stop(Termination),
}

/// Placements per batch of the streaming strategies: enough to keep every
/// core busy, few enough that the placements are never all held in memory
/// at once.
pub(crate) const BATCH: usize = 256;

impl Ask {
    /// The next [`BATCH`] placements of a stream, or [`Termination::Exhausted`]
    /// once it is empty: how the exhaustive and random searches ask.
    pub(crate) fn next_batch(placements: impl Iterator<Item = Placement>) -> Self {
        let batch: Vec<_> = placements.take(BATCH).collect();
        if batch.is_empty() {
            Ask::Stop(Termination::Exhausted)
        } else {
            Ask::Evaluate(batch)
        }
    }
}

/// One answer to an [`Ask::Evaluate`]: the placement and its cost, in the order asked.
#[derive(Debug, Clone, Copy)]
pub struct Told<'a> {
    /// The placement asked for.
    pub placement: &'a Placement,
    /// Its cost.
    pub cost: &'a Cost,
}

impl Told<'_> {
    /// The cost as a number to minimise: infeasible is +∞.
    pub fn value(&self) -> f64 {
        match self.cost {
            Ok(c) => *c,
            Err(_) => f64::INFINITY,
        }
    }
}

/// A search strategy, driven by the [`Executor`](crate::Executor) in an ask–tell loop.
///
/// Randomised strategies own their seeded RNG (injected at construction), so
/// a run is reproducible whatever the number of threads. Costs are always
/// minimised: a study whose criterion is maximised hands the search −J.
pub trait Strategy {
    /// The name used in results.json (`search.strategy`).
    fn name(&self) -> &str;
    /// The next batch, or the reason to stop.
    fn ask(&mut self, space: &SearchSpace) -> Ask;
    /// The costs of the last batch, in the order asked.
    fn tell(&mut self, results: &[Told<'_>]);
    /// Statistics of the batch just told, for strategies that iterate (a GA's
    /// generation); called by the executor after every `tell`.
    fn iteration(&self) -> Option<Iteration> {
        None
    }
    /// A promise that this strategy never asks for a placement twice (in one
    /// batch or across batches), so the executor keeps no memo: memory then
    /// stays bounded however many placements are evaluated. Exhaustive and
    /// random search make it; the default is `false` (repeats are answered
    /// from the memo).
    fn asks_distinct(&self) -> bool {
        false
    }
}

impl<S: Strategy + ?Sized> Strategy for &mut S {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn ask(&mut self, space: &SearchSpace) -> Ask {
        (**self).ask(space)
    }
    fn tell(&mut self, results: &[Told<'_>]) {
        (**self).tell(results)
    }
    fn iteration(&self) -> Option<Iteration> {
        (**self).iteration()
    }
    fn asks_distinct(&self) -> bool {
        (**self).asks_distinct()
    }
}
