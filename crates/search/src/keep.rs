//! Which evaluated placements a search report keeps, so that memory stays
//! bounded however large the space.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::{Cost, Evaluated, Placement};

/// Keep every evaluated placement while there are at most `all_up_to`, and
/// only the `best` best beyond that.
///
/// "Best" is a total order: feasible before infeasible, lower cost first,
/// ties by placement (lexicographic indices). It does not depend on the order
/// of evaluation, so the best N of shards' best N are the one run's best N.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Keep {
    /// Keep everything up to this many placements.
    pub all_up_to: usize,
    /// Beyond `all_up_to`, keep this many.
    pub best: usize,
}

impl Keep {
    /// Every evaluated placement.
    pub const ALL: Keep = Keep {
        all_up_to: usize::MAX,
        best: usize::MAX,
    };

    /// The best `n` (all of them while there are at most `n`).
    pub const fn best(n: usize) -> Keep {
        Keep {
            all_up_to: n,
            best: n,
        }
    }
}

impl Default for Keep {
    fn default() -> Self {
        Self::ALL
    }
}

/// The rank order of evaluated placements: feasible by cost, then
/// infeasible; ties by placement.
pub fn rank_order(a: (&Placement, &Cost), b: (&Placement, &Cost)) -> Ordering {
    let key = |c: &Cost| c.as_ref().map_or(f64::INFINITY, |&c| c);
    key(a.1).total_cmp(&key(b.1)).then_with(|| a.0.cmp(b.0))
}

/// An evaluated placement ordered by [`rank_order`] (the heap's top is the worst).
struct Ranked(Evaluated);

impl PartialEq for Ranked {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Ranked {}
impl PartialOrd for Ranked {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ranked {
    fn cmp(&self, other: &Self) -> Ordering {
        rank_order(
            (&self.0.placement, &self.0.cost),
            (&other.0.placement, &other.0.cost),
        )
    }
}

/// The kept placements: every one in the order evaluated, until there are
/// more than `all_up_to`; then a heap of the `best` best.
pub(crate) struct Kept {
    keep: Keep,
    all: Vec<Evaluated>,
    heap: Option<BinaryHeap<Ranked>>,
}

impl Kept {
    pub(crate) fn new(keep: Keep) -> Self {
        Self {
            keep,
            all: Vec::new(),
            heap: None,
        }
    }

    /// Offers one evaluated placement; clones it only when it is kept.
    pub(crate) fn offer(&mut self, placement: &Placement, cost: &Cost) {
        if self.heap.is_none() {
            self.all.push(Evaluated {
                placement: placement.clone(),
                cost: cost.clone(),
            });
            if self.all.len() > self.keep.all_up_to {
                let mut heap = BinaryHeap::with_capacity(self.keep.best.saturating_add(1));
                for e in self.all.drain(..) {
                    push_bounded(&mut heap, self.keep.best, Ranked(e));
                }
                self.all = Vec::new();
                self.heap = Some(heap);
            }
            return;
        }
        let Some(heap) = self.heap.as_mut() else {
            return;
        };
        if heap.len() >= self.keep.best {
            // Only a placement better than the worst kept gets in.
            match heap.peek() {
                Some(worst)
                    if rank_order((placement, cost), (&worst.0.placement, &worst.0.cost))
                        == Ordering::Less => {}
                _ => return,
            }
        }
        push_bounded(
            heap,
            self.keep.best,
            Ranked(Evaluated {
                placement: placement.clone(),
                cost: cost.clone(),
            }),
        );
    }

    /// Whether every evaluated placement was kept.
    pub(crate) fn kept_all(&self) -> bool {
        self.heap.is_none()
    }

    /// Every placement in the order evaluated, or the best, best first.
    pub(crate) fn into_vec(self) -> Vec<Evaluated> {
        match self.heap {
            None => self.all,
            Some(heap) => heap.into_sorted_vec().into_iter().map(|r| r.0).collect(),
        }
    }
}

fn push_bounded(heap: &mut BinaryHeap<Ranked>, bound: usize, item: Ranked) {
    heap.push(item);
    if heap.len() > bound {
        heap.pop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Infeasible;

    fn placement(i: usize) -> Placement {
        Placement::new(vec![i, i + 1000]).unwrap()
    }

    fn cost(i: usize) -> Cost {
        if i % 11 == 0 {
            Err(Infeasible("no".into()))
        } else {
            // Repeats, so that ties are broken by placement.
            Ok(((i * 7919) % 97) as f64)
        }
    }

    fn best_of(range: std::ops::Range<usize>, keep: Keep) -> (Vec<Evaluated>, bool) {
        let mut kept = Kept::new(keep);
        for i in range {
            kept.offer(&placement(i), &cost(i));
        }
        let all = kept.kept_all();
        (kept.into_vec(), all)
    }

    #[test]
    fn keeps_all_in_order_up_to_the_bound() {
        let (v, all) = best_of(0..50, Keep::best(50));
        assert!(all);
        assert_eq!(v.len(), 50);
        assert!(v
            .iter()
            .enumerate()
            .all(|(i, e)| e.placement == placement(i)));
    }

    #[test]
    fn beyond_the_bound_keeps_the_best_in_rank_order() {
        let (v, all) = best_of(0..500, Keep::best(40));
        assert!(!all);
        let mut every: Vec<Evaluated> = (0..500)
            .map(|i| Evaluated {
                placement: placement(i),
                cost: cost(i),
            })
            .collect();
        every.sort_by(|a, b| rank_order((&a.placement, &a.cost), (&b.placement, &b.cost)));
        every.truncate(40);
        assert_eq!(v, every);
    }

    #[test]
    fn shards_best_merge_to_the_one_run_best() {
        let keep = Keep {
            all_up_to: 100,
            best: 30,
        };
        let (one, _) = best_of(0..1000, keep);
        let mut merged = Kept::new(keep);
        for s in 0..4 {
            let (part, _) = best_of(s * 250..(s + 1) * 250, keep);
            for e in &part {
                merged.offer(&e.placement, &e.cost);
            }
        }
        assert_eq!(merged.into_vec(), one);
    }
}
