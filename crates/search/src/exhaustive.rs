//! Exhaustive search: every one of the C(n, k) placements, streamed.

use crate::{Ask, Combinations, SearchSpace, Strategy, Told};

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
        Ask::next_batch(iter.by_ref())
    }

    fn tell(&mut self, _results: &[Told<'_>]) {}

    fn asks_distinct(&self) -> bool {
        true
    }
}
