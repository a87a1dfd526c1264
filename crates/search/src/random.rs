//! Random search: `samples` distinct placements, uniformly without replacement.
//!
//! Ranks are drawn by Robert Floyd's algorithm (each s-subset of 0 … C(n,k)−1
//! equally likely, s draws, no rejection loop) and mapped to placements by the
//! combinatorial number system, so the space is never enumerated.

use std::collections::HashSet;

use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Ask, Placement, Result, SearchError, SearchSpace, Strategy, Told};

/// Parameters of [`RandomSearch`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomParams {
    /// Seed of the random number generator (ChaCha8).
    #[serde(default)]
    pub seed: u64,
    /// Distinct placements to draw (all of them if the space is smaller).
    pub samples: usize,
}

impl RandomParams {
    /// `samples` ≥ 1.
    pub fn validate(&self) -> Result<()> {
        // The upper bound keeps a typo from exhausting memory: every sample is kept in results.
        if !(1..=10_000_000).contains(&self.samples) {
            return Err(SearchError::Parameter {
                field: "samples",
                rule: "must be in 1 … 10000000",
                value: self.samples.to_string(),
            });
        }
        Ok(())
    }
}

/// Uniform sampling of distinct placements.
#[derive(Debug, Clone)]
pub struct RandomSearch {
    params: RandomParams,
    rng: ChaCha8Rng,
    queue: Option<std::vec::IntoIter<Placement>>,
}

impl RandomSearch {
    /// Validates the parameters; the RNG is seeded from `params.seed`.
    pub fn new(params: RandomParams) -> Result<Self> {
        Self::with_rng(params, ChaCha8Rng::seed_from_u64(params.seed))
    }

    /// Validates the parameters and uses the given RNG (ignoring `params.seed`).
    pub fn with_rng(params: RandomParams, rng: ChaCha8Rng) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            rng,
            queue: None,
        })
    }

    fn draw(&mut self, space: &SearchSpace) -> Vec<Placement> {
        let Some(total) = space.size() else {
            return self.draw_huge(space);
        };
        let s = (self.params.samples as u128).min(total);
        let mut chosen: HashSet<u128> = HashSet::with_capacity(s as usize);
        let mut order: Vec<u128> = Vec::with_capacity(s as usize);
        for j in total - s..total {
            let t = self.rng.random_range(0..=j);
            let pick = if chosen.contains(&t) { j } else { t };
            chosen.insert(pick);
            order.push(pick);
        }
        order.into_iter().filter_map(|r| space.unrank(r)).collect()
    }

    /// C(n, k) beyond u128: distinct random k-subsets by rejection, which
    /// almost never rejects in a space that large.
    fn draw_huge(&mut self, space: &SearchSpace) -> Vec<Placement> {
        let mut seen = HashSet::new();
        let mut out = Vec::with_capacity(self.params.samples);
        while out.len() < self.params.samples {
            let p = space.random(&mut self.rng);
            if seen.insert(p.clone()) {
                out.push(p);
            }
        }
        out
    }
}

impl Strategy for RandomSearch {
    fn name(&self) -> &str {
        "random"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        if self.queue.is_none() {
            let all = self.draw(space);
            self.queue = Some(all.into_iter());
        }
        Ask::next_batch(self.queue.iter_mut().flatten())
    }

    fn tell(&mut self, _results: &[Told<'_>]) {}

    fn asks_distinct(&self) -> bool {
        true
    }
}
