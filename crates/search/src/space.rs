//! Placements and the k-of-n search space.

use crate::{Result, SearchError};

/// A set of distinct candidate indices (0-based) in canonical, ascending order.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Placement(Vec<usize>);

impl Placement {
    /// Builds a placement from any order of distinct indices; sorts them.
    /// Fails on a repeated index.
    pub fn new(mut indices: Vec<usize>) -> Result<Self> {
        indices.sort_unstable();
        if indices.windows(2).any(|w| w[0] == w[1]) {
            return Err(SearchError::Placement {
                indices,
                rule: "an index appears twice",
            });
        }
        Ok(Self(indices))
    }

    /// Wraps indices the caller has already made sorted and distinct.
    pub(crate) fn from_canonical(indices: Vec<usize>) -> Self {
        debug_assert!(indices.windows(2).all(|w| w[0] < w[1]));
        Self(indices)
    }

    /// The sorted indices.
    pub fn indices(&self) -> &[usize] {
        &self.0
    }
}

/// Choose `count` distinct candidates out of `candidates` (indices 0 … n−1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SearchSpace {
    candidates: usize,
    count: usize,
}

impl SearchSpace {
    /// Requires 1 ≤ count ≤ candidates.
    pub fn new(candidates: usize, count: usize) -> Result<Self> {
        let err = |rule| SearchError::Space {
            count,
            candidates,
            rule,
        };
        if count == 0 {
            return Err(err("count must be ≥ 1"));
        }
        if count > candidates {
            return Err(err("count must not exceed the number of candidates"));
        }
        Ok(Self { candidates, count })
    }

    /// n, the number of candidates.
    pub fn candidates(&self) -> usize {
        self.candidates
    }

    /// k, the number of locations in a placement.
    pub fn count(&self) -> usize {
        self.count
    }

    /// C(n, k), or `None` if it exceeds u128.
    pub fn size(&self) -> Option<u128> {
        binomial(self.candidates, self.count)
    }

    /// Whether `p` is a placement of this space.
    pub fn contains(&self, p: &Placement) -> bool {
        p.0.len() == self.count && p.0.iter().all(|&i| i < self.candidates)
    }

    /// Every placement in lexicographic order, generated lazily.
    pub fn combinations(&self) -> Combinations {
        Combinations {
            n: self.candidates,
            next: Some((0..self.count).collect()),
        }
    }

    /// The placements of rank `rank` onwards in lexicographic order, lazily
    /// (empty when `rank` ≥ C(n, k)); `combinations_from(0)` is
    /// [`SearchSpace::combinations`].
    pub fn combinations_from(&self, rank: u128) -> Combinations {
        Combinations {
            n: self.candidates,
            next: self.unrank(rank).map(|p| p.0),
        }
    }

    /// The first placement in lexicographic order, {0, 1, …, k−1}.
    pub fn first(&self) -> Placement {
        Placement((0..self.count).collect())
    }

    /// The placement of the given indices, which must be `count` distinct
    /// candidates; `None` otherwise. Any order is accepted.
    pub fn placement(&self, indices: impl IntoIterator<Item = usize>) -> Option<Placement> {
        let p = Placement::new(indices.into_iter().collect()).ok()?;
        self.contains(&p).then_some(p)
    }

    /// A uniformly random placement, from any RNG (partial Fisher–Yates over
    /// the candidates: k draws).
    pub fn random<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> Placement {
        use rand::seq::SliceRandom;
        let mut idx: Vec<usize> = (0..self.candidates).collect();
        let (chosen, _) = idx.partial_shuffle(rng, self.count);
        let mut v = chosen.to_vec();
        v.sort_unstable();
        Placement(v)
    }

    /// The 1-swap neighbours of `p`: one location of `p` exchanged for one
    /// candidate outside it, k·(n − k) placements in lexicographic order of
    /// (slot, replacement). Empty when `p` is not of this space.
    pub fn neighbours(&self, p: &Placement) -> Vec<Placement> {
        if !self.contains(p) {
            return Vec::new();
        }
        let mut out = Vec::with_capacity(self.count * (self.candidates - self.count));
        for slot in 0..self.count {
            for c in (0..self.candidates).filter(|c| p.0.binary_search(c).is_err()) {
                let mut v = p.0.clone();
                v[slot] = c;
                v.sort_unstable();
                out.push(Placement(v));
            }
        }
        out
    }

    /// The lexicographic rank of `p` (the inverse of [`SearchSpace::unrank`]);
    /// `None` when `p` is not of this space or the rank exceeds u128.
    pub fn rank(&self, p: &Placement) -> Option<u128> {
        if !self.contains(p) {
            return None;
        }
        let (n, k) = (self.candidates, self.count);
        let mut rank = 0u128;
        let mut start = 0;
        for (slot, &c) in p.0.iter().enumerate() {
            let remaining = k - slot - 1;
            for skipped in start..c {
                rank += binomial(n - skipped - 1, remaining)?;
            }
            start = c + 1;
        }
        Some(rank)
    }

    /// The placement of lexicographic rank `rank` (0 ≤ rank < C(n, k)), by the
    /// combinatorial number system; `None` when out of range.
    pub fn unrank(&self, mut rank: u128) -> Option<Placement> {
        let (n, k) = (self.candidates, self.count);
        if rank >= self.size()? {
            return None;
        }
        let mut out = Vec::with_capacity(k);
        let mut start = 0;
        for slot in 0..k {
            let remaining = k - slot - 1;
            // Skip first elements c while the block of combinations starting with c lies before rank.
            let mut c = start;
            loop {
                let block = binomial(n - c - 1, remaining)?;
                if rank < block {
                    break;
                }
                rank -= block;
                c += 1;
            }
            out.push(c);
            start = c + 1;
        }
        Some(Placement(out))
    }
}

/// Lexicographic k-subsets of 0 … n−1; holds one placement at a time.
#[derive(Debug, Clone)]
pub struct Combinations {
    n: usize,
    next: Option<Vec<usize>>,
}

impl Iterator for Combinations {
    type Item = Placement;

    fn next(&mut self) -> Option<Placement> {
        let current = self.next.take()?;
        let k = current.len();
        let mut succ = current.clone();
        // Rightmost slot that can still move right.
        let mut i = k;
        while i > 0 {
            i -= 1;
            if succ[i] < self.n - k + i {
                succ[i] += 1;
                for j in i + 1..k {
                    succ[j] = succ[j - 1] + 1;
                }
                self.next = Some(succ);
                break;
            }
        }
        Some(Placement(current))
    }
}

/// C(n, k) exactly, or `None` on u128 overflow.
pub(crate) fn binomial(n: usize, k: usize) -> Option<u128> {
    if k > n {
        return Some(0);
    }
    let k = k.min(n - k);
    let mut acc: u128 = 1;
    for i in 0..k {
        // acc · (n − i) / (i + 1) stays an integer at every step.
        acc = acc.checked_mul((n - i) as u128)? / (i as u128 + 1);
    }
    Some(acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_count_order_and_unrank_agree() {
        for (n, k) in [(3, 1), (5, 2), (6, 3), (16, 3), (7, 7)] {
            let s = SearchSpace::new(n, k).unwrap();
            let all: Vec<_> = s.combinations().collect();
            assert_eq!(all.len() as u128, s.size().unwrap(), "C({n},{k})");
            assert!(all.windows(2).all(|w| w[0] < w[1]), "lexicographic");
            for (r, p) in all.iter().enumerate() {
                assert_eq!(s.unrank(r as u128).as_ref(), Some(p));
                assert_eq!(s.rank(p), Some(r as u128));
                assert!(s.contains(p));
            }
            assert_eq!(all.first(), Some(&s.first()));
            assert_eq!(s.unrank(all.len() as u128), None);
        }
        assert_eq!(SearchSpace::new(16, 3).unwrap().size(), Some(560));
    }

    #[test]
    fn neighbours_random_and_checked_placements() {
        use rand::SeedableRng;
        let s = SearchSpace::new(6, 2).unwrap();
        let p = s.placement([4, 1]).unwrap();
        assert_eq!(p.indices(), &[1, 4]);
        let nb = s.neighbours(&p);
        assert_eq!(nb.len(), 2 * 4);
        for q in &nb {
            assert!(s.contains(q));
            let common = q
                .indices()
                .iter()
                .filter(|i| p.indices().contains(i))
                .count();
            assert_eq!(common, 1, "{q:?} differs from {p:?} in one location");
        }
        let distinct: std::collections::HashSet<_> = nb.iter().collect();
        assert_eq!(distinct.len(), nb.len());
        assert!(s.placement([1, 1]).is_none());
        assert!(s.placement([1, 6]).is_none());
        assert!(s.placement([1]).is_none());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut seen = std::collections::HashSet::new();
        for _ in 0..400 {
            let r = s.random(&mut rng);
            assert!(s.contains(&r));
            seen.insert(r);
        }
        assert_eq!(seen.len(), 15, "every one of C(6, 2) placements is drawn");
    }

    #[test]
    fn placement_is_canonical() {
        assert_eq!(Placement::new(vec![3, 1, 2]).unwrap().indices(), &[1, 2, 3]);
        assert!(Placement::new(vec![1, 1]).is_err());
        assert!(SearchSpace::new(3, 0).is_err());
        assert!(SearchSpace::new(3, 4).is_err());
        assert_eq!(binomial(200, 100).map(|_| ()), None);
    }
}
