//! Shards: one search split over N independent processes.
//!
//! Exhaustive and random search ask for a fixed sequence of placements that
//! never depends on the costs (they ignore `tell`). Shard I of N evaluates
//! positions ⌊I·S/N⌋ … ⌊(I+1)·S/N⌋ − 1 of that sequence (S its length), so the
//! N shards together evaluate exactly the placements of one run, and their
//! results concatenated in shard order are in the one run's order:
//!
//! * exhaustive: the sequence is the lexicographic order, position = rank, and
//!   shard I starts at its first rank directly ([`Exhaustive::from_rank`]);
//! * random: the sequence is the sample one run draws from its seed (S =
//!   min(samples, C(n, k))); every shard draws the same sample and keeps its slice.

use std::ops::Range;

use crate::{
    Ask, Exhaustive, RandomParams, RandomSearch, Result, SearchError, SearchSpace, Strategy,
    Termination, Told,
};

/// Shard `index` of `count` (0 ≤ index < count).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// Requires count ≥ 1 and index < count.
    pub fn new(index: usize, count: usize) -> Result<Self> {
        if count == 0 || index >= count {
            return Err(SearchError::Parameter {
                field: "shard",
                rule: "needs 0 ≤ index < count",
                value: format!("{index}/{count}"),
            });
        }
        Ok(Self { index, count })
    }

    /// I, 0-based.
    pub fn index(&self) -> usize {
        self.index
    }

    /// N, the number of shards.
    pub fn count(&self) -> usize {
        self.count
    }

    /// This shard's positions of a sequence of `total`: ⌊I·S/N⌋ … ⌊(I+1)·S/N⌋,
    /// so shard sizes differ by at most one and the ranges tile 0 … S.
    pub fn range(&self, total: u128) -> Range<u128> {
        let n = self.count as u128;
        // ⌊i·S/N⌋ without forming i·S, which may overflow u128.
        let at = |i: u128| (total / n) * i + (total % n) * i / n;
        at(self.index as u128)..at(self.index as u128 + 1)
    }
}

/// Positions `range` of a non-adaptive strategy's sequence of asks.
///
/// The inner strategy must not depend on `tell` (it is never told: the
/// placements it asked for outside the range are never evaluated).
/// `position` counts the placements the inner strategy asked for so far.
#[derive(Debug, Clone)]
pub struct Slice<S> {
    inner: S,
    range: Range<u128>,
    position: u128,
}

impl<S: Strategy> Slice<S> {
    /// Keeps positions `range` of `inner`'s asks, whose first ask is position `start`.
    pub fn new(inner: S, range: Range<u128>, start: u128) -> Self {
        Self {
            inner,
            range,
            position: start,
        }
    }

    /// The positions kept.
    pub fn range(&self) -> Range<u128> {
        self.range.clone()
    }
}

/// Shard `shard` of exhaustive search: the ranks [`Shard::range`] of C(n, k).
/// A space beyond u128 cannot be enumerated at all, so it is an error.
pub fn exhaustive(space: &SearchSpace, shard: Shard) -> Result<Slice<Exhaustive>> {
    let total = space.size().ok_or(SearchError::Parameter {
        field: "shard",
        rule: "exhaustive search needs C(n, k) < 2¹²⁸",
        value: format!("C({}, {})", space.candidates(), space.count()),
    })?;
    let range = shard.range(total);
    let start = range.start;
    Ok(Slice::new(
        Exhaustive::from_rank(space, start),
        range,
        start,
    ))
}

/// Shard `shard` of random search: the same sample as one run with `params`
/// (min(samples, C(n, k)) placements, in the order drawn), this shard's slice of it.
pub fn random(
    space: &SearchSpace,
    params: RandomParams,
    shard: Shard,
) -> Result<Slice<RandomSearch>> {
    let samples = params.samples as u128;
    let total = space.size().map_or(samples, |s| s.min(samples));
    Ok(Slice::new(
        RandomSearch::new(params)?,
        shard.range(total),
        0,
    ))
}

impl<S: Strategy> Strategy for Slice<S> {
    fn name(&self) -> &str {
        // The inner name: a shard's results say which search they are part of.
        self.inner.name()
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        loop {
            if self.position >= self.range.end {
                return Ask::Stop(Termination::Exhausted);
            }
            let batch = match self.inner.ask(space) {
                Ask::Evaluate(batch) => batch,
                stop @ Ask::Stop(_) => return stop,
            };
            let first = self.position;
            self.position += batch.len() as u128;
            let kept: Vec<_> = batch
                .into_iter()
                .zip(first..)
                .filter(|(_, pos)| self.range.contains(pos))
                .map(|(p, _)| p)
                .collect();
            if !kept.is_empty() {
                return Ask::Evaluate(kept);
            }
        }
    }

    fn tell(&mut self, _results: &[Told<'_>]) {}

    fn asks_distinct(&self) -> bool {
        self.inner.asks_distinct()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Executor, Placement};

    fn run<S: Strategy>(space: &SearchSpace, s: S) -> Vec<Placement> {
        let problem = |p: &Placement| Ok(p.indices().iter().sum::<usize>() as f64);
        let report = Executor::new(space, &problem).run(s).unwrap();
        assert_eq!(report.termination, Termination::Exhausted);
        report.evaluated.into_iter().map(|e| e.placement).collect()
    }

    #[test]
    fn ranges_tile_the_sequence_in_near_equal_parts() {
        for (total, n) in [(28u128, 3usize), (5, 7), (0, 2), (560, 1), (u128::MAX, 3)] {
            let mut next = 0;
            for i in 0..n {
                let r = Shard::new(i, n).unwrap().range(total);
                assert_eq!(r.start, next, "S = {total}, N = {n}, shard {i}");
                let len = r.end - r.start;
                assert!(len == total / n as u128 || len == total / n as u128 + 1);
                next = r.end;
            }
            assert_eq!(next, total);
        }
        assert!(Shard::new(3, 3).is_err());
        assert!(Shard::new(0, 0).is_err());
    }

    #[test]
    fn exhaustive_shards_concatenate_to_one_run() {
        // 2 of 8 (28) over 3 shards; 3 of 16 (560) over 4, more than one batch of 256 per shard.
        for (n, k, shards) in [(8, 2, 3), (16, 3, 4), (16, 3, 1), (5, 2, 12)] {
            let space = SearchSpace::new(n, k).unwrap();
            let one = run(&space, Exhaustive::new());
            let mut joined = Vec::new();
            for i in 0..shards {
                let s = exhaustive(&space, Shard::new(i, shards).unwrap()).unwrap();
                let part = run(&space, s);
                let r = Shard::new(i, shards).unwrap().range(one.len() as u128);
                assert_eq!(part.len() as u128, r.end - r.start);
                if let Some(p) = part.first() {
                    assert_eq!(space.rank(p), Some(r.start));
                }
                joined.extend(part);
            }
            assert_eq!(joined, one, "C({n}, {k}) in {shards} shards");
        }
    }

    #[test]
    fn random_shards_concatenate_to_one_run() {
        // 300 of C(16, 3) = 560 (two batches of 256), and more samples than the space (all 28).
        for (n, k, samples, shards) in [(16, 3, 300, 3), (8, 2, 50, 3), (8, 2, 10, 4)] {
            let space = SearchSpace::new(n, k).unwrap();
            let params = RandomParams { seed: 7, samples };
            let one = run(&space, RandomSearch::new(params).unwrap());
            let mut joined = Vec::new();
            for i in 0..shards {
                joined.extend(run(
                    &space,
                    random(&space, params, Shard::new(i, shards).unwrap()).unwrap(),
                ));
            }
            assert_eq!(joined, one, "{samples} of C({n}, {k}) in {shards} shards");
        }
    }
}
