//! The problem side: scoring placements.

use std::fmt;

use crate::Placement;

/// Why a placement has no cost (e.g. its plant is not stabilisable).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Infeasible(pub String);

impl fmt::Display for Infeasible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// The cost of a placement (lower is better), or why it has none.
/// Infeasible placements rank after every feasible one.
pub type Cost = std::result::Result<f64, Infeasible>;

/// Scores one placement. Must be deterministic: the executor evaluates each
/// distinct placement once and may do so on any thread.
pub trait Problem: Sync {
    /// The cost of `placement`.
    fn cost(&self, placement: &Placement) -> Cost;
}

impl<F> Problem for F
where
    F: Fn(&Placement) -> Cost + Sync,
{
    fn cost(&self, placement: &Placement) -> Cost {
        self(placement)
    }
}
