//! Greedy forward selection, then best-improvement 1-swap local search.
//!
//! **Forward.** Actuators are placed one at a time: with j placed, every
//! placement of those j plus one more candidate is evaluated, and the one
//! with the least cost is kept (ties: the lower candidate index). Until the
//! k-th, these are *partial* placements of fewer than k actuators, which the
//! executor evaluates like any other but never reports as a result (they are
//! not placements of the space). If every extension is infeasible, the lowest
//! candidate is placed and the search goes on.
//!
//! **Swap.** From the k-placement the forward pass ends with, all its 1-swap
//! neighbours ([`SearchSpace::neighbours`]) are evaluated and the search
//! moves to the best one while it improves; it stops at a local optimum
//! ([`Termination::LocalOptimum`]). Deterministic; the executor's memo makes
//! revisited placements free.

use crate::{Ask, Placement, SearchSpace, Strategy, Termination, Told};

/// The greedy strategy (no settings).
#[derive(Debug, Clone, Default)]
pub struct Greedy {
    /// k, learnt from the space at the first ask.
    count: usize,
    /// Candidates placed so far (forward phase), ascending.
    chosen: Vec<usize>,
    /// The current k-placement and its cost (swap phase).
    current: Option<(Placement, f64)>,
    /// Set once the swap phase found no better neighbour.
    done: bool,
}

impl Greedy {
    /// A new greedy search.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Strategy for Greedy {
    fn name(&self) -> &str {
        "greedy"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        self.count = space.count();
        if self.done {
            return Ask::Stop(Termination::LocalOptimum);
        }
        if let Some((p, _)) = &self.current {
            let moves = space.neighbours(p);
            if moves.is_empty() {
                return Ask::Stop(Termination::LocalOptimum);
            }
            return Ask::Evaluate(moves);
        }
        let batch = (0..space.candidates())
            .filter(|c| !self.chosen.contains(c))
            .filter_map(|c| {
                let mut v = self.chosen.clone();
                v.push(c);
                Placement::new(v).ok()
            })
            .collect();
        Ask::Evaluate(batch)
    }

    fn tell(&mut self, results: &[Told<'_>]) {
        // The least cost; the first asked on ties (the lower candidate, or
        // the earlier neighbour), and the first asked when all are infeasible.
        let Some(best) = results
            .iter()
            .reduce(|b, t| if t.value() < b.value() { t } else { b })
        else {
            self.done = true;
            return;
        };
        match &self.current {
            Some((_, cost)) => {
                if best.value() < *cost {
                    self.current = Some((best.placement.clone(), best.value()));
                } else {
                    self.done = true;
                }
            }
            None => {
                self.chosen = best.placement.indices().to_vec();
                if self.chosen.len() >= self.count {
                    self.current = Some((best.placement.clone(), best.value()));
                }
            }
        }
    }
}
