//! The strategy side: which placements to try next, and when to stop.

use crate::{Cost, Placement, SearchSpace};

/// Why a search stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
}

impl Termination {
    /// The snake_case name used in results.json.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exhausted => "exhausted",
            Self::Generations => "generations",
            Self::StallGenerations => "stall_generations",
            Self::FitnessLimit => "fitness_limit",
        }
    }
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
/// a run is reproducible whatever the number of threads.
pub trait Strategy {
    /// The name used in results.json.
    fn name(&self) -> &'static str;
    /// The next batch, or the reason to stop.
    fn ask(&mut self, space: &SearchSpace) -> Ask;
    /// The costs of the last batch, in the order asked.
    fn tell(&mut self, results: &[Told<'_>]);
    /// Per-generation statistics, for strategies that have generations.
    fn history(&self) -> Vec<crate::Generation> {
        Vec::new()
    }
}
