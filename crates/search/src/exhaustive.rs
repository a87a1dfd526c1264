//! Exhaustive search: every one of the C(n, k) placements, streamed.

use crate::{Ask, Combinations, SearchSpace, Strategy, Termination, Told};

/// Placements per batch: enough to keep every core busy, few enough that the
/// combinations are never all held in memory at once.
const BATCH: usize = 256;

/// Asks for every placement once, in lexicographic order.
#[derive(Debug, Clone, Default)]
pub struct Exhaustive {
    iter: Option<Combinations>,
}

impl Exhaustive {
    /// A new exhaustive search.
    pub fn new() -> Self {
        Self::default()
    }

    /// An exhaustive search that starts at the placement of lexicographic
    /// rank `rank` (the first `rank` placements are skipped without being
    /// enumerated); a shard's start.
    pub fn from_rank(space: &SearchSpace, rank: u128) -> Self {
        Self {
            iter: Some(space.combinations_from(rank)),
        }
    }
}

impl Strategy for Exhaustive {
    fn name(&self) -> &str {
        "exhaustive"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        let iter = self.iter.get_or_insert_with(|| space.combinations());
        let batch: Vec<_> = iter.by_ref().take(BATCH).collect();
        if batch.is_empty() {
            Ask::Stop(Termination::Exhausted)
        } else {
            Ask::Evaluate(batch)
        }
    }

    fn tell(&mut self, _results: &[Told<'_>]) {}

    fn asks_distinct(&self) -> bool {
        true
    }
}
