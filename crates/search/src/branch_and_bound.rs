//! Branch and bound: the optimum of a k-of-n space, proved with a lower
//! bound on the cost of every placement of a subtree ([`NodeBound`]).
//!
//! **The tree.** A node fixes the candidates F and leaves the pool
//! P = {start, …, n−1} to choose the other m = k − |F| from. It branches on
//! the pool's first candidate c: the *include* child F ∪ {c}, the *exclude*
//! child F; both with the pool {c + 1, …}. The include child's placements
//! all precede the exclude child's in lexicographic order, so every node
//! holds one interval of placement ranks: a shard ([`BranchAndBound::in_range`])
//! keeps the nodes that meet its range, and the leaves are the space's
//! placements, each once.
//!
//! **The order.** Best first: the open node with the least bound (ties: the
//! deeper, then the first made), so the first leaves evaluated are the ones
//! the bound finds most promising. Leaves are evaluated exactly, [`LEAVES`]
//! at a time, by the executor (in parallel, deterministic: the batch never
//! depends on the number of threads). A node whose bound is at least the
//! incumbent (the best cost evaluated) is pruned; the search ends, proved,
//! when no open node is left below the incumbent.
//!
//! **Rationed bounds.** A bound that costs a Riccati solve
//! ([`NodeBound::costly`]: the monotone bound) is computed lazily, when a
//! node is taken from the queue, and only while the solves so far plus the
//! leaves still open do not exceed the space's size by more than one: a
//! bound that prunes L ≥ 2 leaves pays for itself and for the next, one that
//! never prunes stops being asked for after the first. So the search costs
//! at most C(n, k) + 1 solves, the exhaustive search's C(n, k) plus that
//! first bound (docs/search.md). Children inherit their parent's bound
//! (their placements are some of the parent's), and the include child keeps
//! the parent's own bound of F ∪ P, the same set.

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::ops::Range;

use rayon::prelude::*;

use crate::space::binomial;
use crate::{Ask, Placement, SearchSpace, Strategy, Termination, Told};

/// Leaves per batch of exact evaluations: enough for both cores, few enough
/// that a batch rarely evaluates a leaf the one before it would have pruned.
pub const LEAVES: usize = 4;

/// Nodes whose costly bounds are computed together (in parallel).
const BOUNDS: usize = 4;

/// A lower bound on the cost of every placement of a node: the plug-in
/// point of [`BranchAndBound`]. Costs are the search's (minimised).
pub trait NodeBound: Sync {
    /// What results.json's `search.certificate.kind` calls it: `"modal"` or
    /// `"monotone"` for quell's.
    fn kind(&self) -> &str;
    /// Whether one bound costs a Riccati solve (counted in
    /// [`Certificate::bound_evaluations`] and rationed, see the module
    /// docs); a costly bound must depend on F ∪ P alone.
    fn costly(&self) -> bool;
    /// A lower bound on the cost of every placement F ∪ S, S ⊆ `pool`,
    /// |S| = `remaining`, F = `fixed` (indices into the candidate list);
    /// −∞ when none is known. Must be deterministic.
    fn bound(&self, fixed: &[usize], pool: &[usize], remaining: usize) -> f64;
}

/// What a branch-and-bound search proved, in the search's (minimised) costs.
#[derive(Debug, Clone, PartialEq)]
pub struct Certificate {
    /// Whether the search finished: its best is the optimum of its space
    /// (or of its shard's range).
    pub proved: bool,
    /// A proven lower bound on the least cost of the space (or range): the
    /// best cost when proved; +∞ when every placement is infeasible.
    pub bound: f64,
    /// The bound's kind ([`NodeBound::kind`]).
    pub kind: String,
    /// Riccati solves spent on bounds (costly bounds only).
    pub bound_evaluations: usize,
}

/// An open node: F, the pool's first index, its bound and its ranks.
#[derive(Debug, Clone)]
struct Node {
    fixed: Vec<usize>,
    start: usize,
    bound: f64,
    /// Whether `bound` is the costly bound of this node's own F ∪ P.
    own: bool,
    /// Lexicographic rank of the node's first placement.
    first: u128,
    seq: u64,
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    /// The heap's greatest is the next to expand: the least bound, then
    /// the deeper, then the first made.
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .bound
            .total_cmp(&self.bound)
            .then_with(|| self.fixed.len().cmp(&other.fixed.len()))
            .then_with(|| other.seq.cmp(&self.seq))
    }
}

/// Best-first branch and bound over the placements (see the module docs).
pub struct BranchAndBound<'a> {
    bound: &'a dyn NodeBound,
    range: Option<Range<u128>>,
    incumbent: f64,
    heap: BinaryHeap<Node>,
    /// Leaves asked for and not yet told, with their bounds.
    in_flight: Vec<f64>,
    started: bool,
    finished: bool,
    seq: u64,
    /// Riccati solves so far: leaves asked for and costly bounds.
    leaf_solves: u128,
    bound_solves: usize,
    /// Placements in the open nodes (within the range).
    open: u128,
    /// The size of the space or range.
    total: u128,
    pool: Vec<usize>,
    count: usize,
}

impl<'a> BranchAndBound<'a> {
    /// A search of the whole space with `bound`.
    pub fn new(bound: &'a dyn NodeBound) -> Self {
        Self {
            bound,
            range: None,
            incumbent: f64::INFINITY,
            heap: BinaryHeap::new(),
            in_flight: Vec::new(),
            started: false,
            finished: false,
            seq: 0,
            leaf_solves: 0,
            bound_solves: 0,
            open: 0,
            total: 0,
            pool: Vec::new(),
            count: 0,
        }
    }

    /// The search of the placements of lexicographic ranks `range` only (a
    /// shard's, [`crate::Shard::range`]).
    pub fn in_range(mut self, range: Range<u128>) -> Self {
        self.range = Some(range);
        self
    }

    /// Starts with a known cost to beat (e.g. another search's best): only
    /// placements that cost less are evaluated, and a finished search proves
    /// that none exists when it finds none.
    pub fn with_incumbent(mut self, cost: f64) -> Self {
        self.incumbent = cost;
        self
    }

    /// The best cost told so far (or the seeded incumbent).
    pub fn incumbent(&self) -> f64 {
        self.incumbent
    }

    /// What the search has proved so far: when it finished, that its best is
    /// optimal; otherwise the least bound over the open nodes and the leaves
    /// asked for but not told (a budget may have cut them), and the incumbent.
    pub fn certificate(&self) -> Certificate {
        let open = self
            .heap
            .iter()
            .map(|n| n.bound)
            .chain(self.in_flight.iter().copied())
            .fold(f64::INFINITY, f64::min);
        // Before the first ask nothing is known: −∞.
        let open = if self.started {
            open
        } else {
            f64::NEG_INFINITY
        };
        Certificate {
            proved: self.finished,
            bound: open.min(self.incumbent),
            kind: self.bound.kind().to_string(),
            bound_evaluations: self.bound_solves,
        }
    }

    fn range(&self) -> Range<u128> {
        self.range.clone().unwrap_or(0..u128::MAX)
    }

    /// Placements of a node with `leaves` placements from rank `first` that lie in the range.
    fn within(&self, first: u128, leaves: u128) -> u128 {
        let r = self.range();
        let end = first.saturating_add(leaves).min(r.end);
        end.saturating_sub(first.max(r.start))
    }

    /// C(|pool|, m) of a node.
    fn leaves(&self, n: &Node) -> u128 {
        let pool = self.pool.len() - n.start;
        binomial(pool, self.count - n.fixed.len()).unwrap_or(u128::MAX)
    }

    /// The placement of a leaf node (F full, or F plus the whole pool).
    fn leaf(&self, n: &Node) -> Option<Placement> {
        let m = self.count - n.fixed.len();
        let pool = self.pool.len() - n.start;
        if m == 0 || pool == m {
            let mut v = n.fixed.clone();
            if m > 0 {
                v.extend(n.start..self.pool.len());
            }
            Some(Placement::from_canonical(v))
        } else {
            None
        }
    }

    /// Pushes `node` unless it is pruned or outside the range.
    fn push(&mut self, node: Node) {
        let leaves = self.within(node.first, self.leaves(&node));
        if leaves == 0 || node.bound >= self.incumbent {
            return;
        }
        self.open += leaves;
        self.heap.push(node);
    }

    fn pop(&mut self) -> Option<Node> {
        let n = self.heap.pop()?;
        self.open -= self.within(n.first, self.leaves(&n));
        Some(n)
    }

    /// A node's child, its bound computed when cheap, else inherited.
    fn child(&mut self, parent: &Node, fixed: Vec<usize>, first: u128, include: bool) -> Node {
        self.seq += 1;
        let start = parent.start + 1;
        let mut node = Node {
            fixed,
            start,
            bound: parent.bound,
            // The include child's F ∪ P is its parent's.
            own: include && parent.own,
            first,
            seq: self.seq,
        };
        if !self.bound.costly() {
            let b = self.bound.bound(
                &node.fixed,
                &self.pool[start..],
                self.count - node.fixed.len(),
            );
            node.bound = node.bound.max(b);
            node.own = true;
        }
        node
    }

    /// Whether `extra` more costly solves keep the total within C(n, k) + 1.
    /// `popped` placements of a node taken from the queue are still open.
    fn affordable(&self, extra: usize, popped: u128) -> bool {
        let used = self
            .leaf_solves
            .saturating_add(self.bound_solves as u128)
            .saturating_add(self.open)
            .saturating_add(popped)
            .saturating_add(extra as u128);
        used <= self.total.saturating_add(1)
    }

    fn start(&mut self, space: &SearchSpace) {
        self.started = true;
        self.count = space.count();
        self.pool = (0..space.candidates()).collect();
        let size = space.size().unwrap_or(u128::MAX);
        self.total = self.within(0, size);
        let mut root = Node {
            fixed: Vec::new(),
            start: 0,
            bound: f64::NEG_INFINITY,
            own: false,
            first: 0,
            seq: 0,
        };
        if !self.bound.costly() {
            root.bound = self.bound.bound(&[], &self.pool, self.count);
            root.own = true;
        }
        self.push(root);
    }
}

impl Strategy for BranchAndBound<'_> {
    fn name(&self) -> &str {
        "branch_and_bound"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        if !self.started {
            self.start(space);
        }
        loop {
            let mut leaves: Vec<(Placement, f64)> = Vec::new();
            let mut to_bound: Vec<Node> = Vec::new();
            while leaves.len() < LEAVES && to_bound.len() < BOUNDS {
                let Some(node) = self.pop() else { break };
                if node.bound >= self.incumbent {
                    // The least bound open: every other node is pruned too.
                    self.heap.clear();
                    self.open = 0;
                    break;
                }
                if let Some(p) = self.leaf(&node) {
                    leaves.push((p, node.bound));
                    self.leaf_solves += 1;
                    continue;
                }
                let worth = self.bound.costly()
                    && !node.own
                    && self.incumbent.is_finite()
                    && self.within(node.first, self.leaves(&node)) >= 2;
                // The popped node's placements are still open while it waits for its bound.
                let leaves_of = self.within(node.first, self.leaves(&node));
                if worth && self.affordable(to_bound.len() + 1, leaves_of) {
                    self.open += leaves_of;
                    to_bound.push(node);
                    continue;
                }
                // Branch on the pool's first candidate.
                let c = node.start;
                let mut with = node.fixed.clone();
                with.push(c);
                let pool = self.pool.len() - c - 1;
                let m = self.count - node.fixed.len();
                let included = binomial(pool, m - 1).unwrap_or(u128::MAX);
                let include = self.child(&node, with, node.first, true);
                let exclude = self.child(
                    &node,
                    node.fixed.clone(),
                    node.first.saturating_add(included),
                    false,
                );
                self.push(include);
                self.push(exclude);
            }
            if !to_bound.is_empty() {
                let bound = self.bound;
                let pool = &self.pool;
                let count = self.count;
                let bounds: Vec<f64> = to_bound
                    .par_iter()
                    .map(|n| bound.bound(&n.fixed, &pool[n.start..], count - n.fixed.len()))
                    .collect();
                self.bound_solves += to_bound.len();
                for (mut node, b) in to_bound.into_iter().zip(bounds) {
                    self.open -= self.within(node.first, self.leaves(&node));
                    node.bound = node.bound.max(b);
                    node.own = true;
                    self.push(node);
                }
            }
            if !leaves.is_empty() {
                self.in_flight = leaves.iter().map(|l| l.1).collect();
                return Ask::Evaluate(leaves.into_iter().map(|l| l.0).collect());
            }
            if self.heap.is_empty() {
                self.finished = true;
                return Ask::Stop(Termination::Exhausted);
            }
        }
    }

    fn tell(&mut self, results: &[Told<'_>]) {
        self.in_flight.clear();
        let best = results
            .iter()
            .map(Told::value)
            .fold(f64::INFINITY, f64::min);
        if best < self.incumbent {
            self.incumbent = best;
            // Nodes that can no longer beat it are pruned now, so that the
            // ration of costly bounds counts only the placements still open.
            let heap = std::mem::take(&mut self.heap);
            self.open = 0;
            for n in heap.into_vec() {
                self.push(n);
            }
        }
    }

    fn asks_distinct(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Executor, Shard};

    /// cost = Σ w[i] over the placement, w positive: the bound Σ_F w + the
    /// m least of the pool is exact at the leaves.
    struct Additive<'a>(&'a [f64], bool);

    impl NodeBound for Additive<'_> {
        fn kind(&self) -> &str {
            "test"
        }
        fn costly(&self) -> bool {
            self.1
        }
        fn bound(&self, fixed: &[usize], pool: &[usize], remaining: usize) -> f64 {
            let mut p: Vec<f64> = pool.iter().map(|&i| self.0[i]).collect();
            p.sort_by(f64::total_cmp);
            if self.1 {
                // A set bound: F ∪ P's k least (any k-subset of F ∪ P costs at least that).
                let mut all: Vec<f64> = fixed.iter().map(|&i| self.0[i]).chain(p).collect();
                all.sort_by(f64::total_cmp);
                return all.iter().take(fixed.len() + remaining).sum();
            }
            fixed.iter().map(|&i| self.0[i]).sum::<f64>() + p.iter().take(remaining).sum::<f64>()
        }
    }

    fn weights(n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| 1.0 + ((i * 7919) % 23) as f64 / 7.0)
            .collect()
    }

    #[test]
    fn finds_and_proves_the_optimum_with_few_evaluations() {
        for costly in [false, true] {
            for (n, k) in [(10, 3), (16, 4), (5, 5), (6, 1)] {
                let w = weights(n);
                let space = SearchSpace::new(n, k).unwrap();
                let problem = |p: &Placement| Ok(p.indices().iter().map(|&i| w[i]).sum::<f64>());
                let exhaustive = Executor::new(&space, &problem)
                    .run(crate::Exhaustive::new())
                    .unwrap();
                let bound = Additive(&w, costly);
                let mut bb = BranchAndBound::new(&bound);
                let report = Executor::new(&space, &problem).run(&mut bb).unwrap();
                let (b, e) = (report.best.unwrap(), exhaustive.best.unwrap());
                assert_eq!(b.cost, e.cost, "n={n} k={k} costly={costly}");
                let cert = bb.certificate();
                assert!(cert.proved);
                assert_eq!(cert.bound, b.cost);
                let solves = report.unique_evaluations + cert.bound_evaluations;
                assert!(
                    solves as u128 <= space.size().unwrap() + 1,
                    "{solves} solves, n={n} k={k} costly={costly}"
                );
                if !costly && n >= 10 {
                    assert!(
                        report.unique_evaluations <= LEAVES,
                        "exact bound: one batch"
                    );
                }
            }
        }
    }

    #[test]
    fn budget_cut_bound_is_true_and_shards_cover_the_space() {
        let w = weights(14);
        let space = SearchSpace::new(14, 4).unwrap();
        let problem = |p: &Placement| Ok(p.indices().iter().map(|&i| w[i]).sum::<f64>());
        let opt = Executor::new(&space, &problem)
            .run(crate::Exhaustive::new())
            .unwrap()
            .best
            .unwrap()
            .cost;
        // A weak bound (−∞ below depth 2) and a budget of 3: not proved, the bound is still true.
        struct Weak;
        impl NodeBound for Weak {
            fn kind(&self) -> &str {
                "weak"
            }
            fn costly(&self) -> bool {
                false
            }
            fn bound(&self, _: &[usize], _: &[usize], _: usize) -> f64 {
                f64::NEG_INFINITY
            }
        }
        let mut bb = BranchAndBound::new(&Weak);
        let budget = crate::Budget {
            max_evaluations: Some(3),
            ..Default::default()
        };
        Executor::new(&space, &problem)
            .budget(budget)
            .run(&mut bb)
            .unwrap();
        let c = bb.certificate();
        assert!(!c.proved && c.bound <= opt);
        // Shards: each proves its range's optimum; the least of them is the space's.
        let bound = Additive(&w, false);
        let total = space.size().unwrap();
        let mut best = f64::INFINITY;
        for i in 0..3 {
            let range = Shard::new(i, 3).unwrap().range(total);
            let mut bb = BranchAndBound::new(&bound).in_range(range.clone());
            let r = Executor::new(&space, &problem).run(&mut bb).unwrap();
            let b = r.best.unwrap();
            assert!(range.contains(&space.rank(&b.placement).unwrap()));
            let in_range = space
                .combinations_from(range.start)
                .take((range.end - range.start) as usize)
                .map(|p| problem(&p).unwrap())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(b.cost, in_range, "shard {i}");
            assert!(bb.certificate().proved);
            best = best.min(b.cost);
        }
        assert_eq!(best, opt);
        // Seeded with the optimum: nothing better exists, proved, no leaf evaluated below it.
        let mut bb = BranchAndBound::new(&bound).with_incumbent(opt);
        let r = Executor::new(&space, &problem).run(&mut bb).unwrap();
        assert!(r.best.is_none_or(|b| b.cost >= opt));
        assert!(bb.certificate().proved && bb.certificate().bound == opt);
    }
}
