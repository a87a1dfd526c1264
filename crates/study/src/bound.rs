//! The bounds of branch and bound over a study's placements: the search's
//! [`NodeBound`] from the study's `Designer` — the modal-decoupling bound
//! where the discrete problem allows it and the criterion supplies one
//! ([`quell_criterion::Criterion::modal_bound`]), else the monotone bound
//! ([`quell_design::Designer::relaxed_cost`]). Proofs in docs/search.md.

use std::sync::atomic::{AtomicUsize, Ordering};

use quell_criterion::Sense;
use quell_design::ModalBound;
use quell_search::{NodeBound, Observer};

use quell_search::BranchAndBound;

use crate::pipeline::{refusal, Proof, Study};
use crate::results::StudyResults;
use crate::Result;

/// Relative margin taken off every bound: far above the Riccati solutions'
/// certified relative residual (≤ 1e-12), so that rounding in P can never
/// make a bound exceed the J it bounds.
pub const MARGIN: f64 = 1e-9;

/// A study's bound, in the search's (minimised) costs.
pub(crate) struct StudyBound<'a> {
    study: &'a Study,
    modal: Option<ModalBound>,
    /// Single-mode Riccati solves of the modal tables.
    tabulated: AtomicUsize,
}

/// `v` lowered by the margin.
fn lowered(v: f64) -> f64 {
    v - MARGIN * v.abs()
}

impl<'a> StudyBound<'a> {
    /// The bound of `study`'s ranking criterion, or `None` when it is not
    /// monotone in the placement.
    pub(crate) fn of(study: &'a Study) -> Option<Self> {
        let criterion = study.criterion();
        if !criterion.monotone() {
            return None;
        }
        let tabulated = AtomicUsize::new(0);
        let all: Vec<usize> = study.validated().candidates.clone();
        let modal = (criterion.sense() == Sense::Minimise)
            .then(|| ModalBound::of(study.designer()))
            .flatten()
            .filter(|m| {
                let k = study.space().count();
                m.node(criterion, &[], &all, k, &tabulated).is_some()
            });
        Some(Self {
            study,
            modal,
            tabulated,
        })
    }

    /// Single-mode Riccati solves the modal tables have made so far.
    pub(crate) fn tabulated(&self) -> usize {
        self.tabulated.load(Ordering::Relaxed)
    }

    fn locations(&self, indices: &[usize]) -> Vec<usize> {
        let cand = &self.study.validated().candidates;
        indices
            .iter()
            .filter_map(|&i| cand.get(i).copied())
            .collect()
    }
}

impl NodeBound for StudyBound<'_> {
    fn kind(&self) -> &str {
        if self.modal.is_some() {
            "modal"
        } else {
            "monotone"
        }
    }

    fn costly(&self) -> bool {
        self.modal.is_none()
    }

    fn bound(&self, fixed: &[usize], pool: &[usize], remaining: usize) -> f64 {
        let criterion = self.study.criterion();
        let j = match &self.modal {
            Some(m) => m.node(
                criterion,
                &self.locations(fixed),
                &self.locations(pool),
                remaining,
                &self.tabulated,
            ),
            None => {
                let mut union = self.locations(fixed);
                union.extend(self.locations(pool));
                union.sort_unstable();
                self.study.designer().relaxed_cost(&union).ok()
            }
        };
        j.map_or(f64::NEG_INFINITY, |j| {
            lowered(self.study.sense().minimised(j))
        })
    }
}

impl Study {
    /// Branch and bound over the whole space, or over the placements of
    /// ranks `range` (a shard's); its certificate is the search's own.
    /// Refused (naming `search.strategy`) unless the ranking criterion is
    /// monotone in the placement.
    pub(crate) fn run_branch_and_bound(
        &self,
        range: Option<std::ops::Range<u128>>,
        observer: Option<&mut dyn Observer>,
    ) -> Result<StudyResults> {
        let bound = StudyBound::of(self).ok_or_else(|| refusal(self.criterion().name()))?;
        let mut bb = BranchAndBound::new(&bound);
        if let Some(r) = range {
            bb = bb.in_range(r);
        }
        let mut results = self.search(&mut bb, None, observer)?;
        let proof = Proof::Search(bb.certificate(), bound.tabulated());
        self.certify(&mut results, proof);
        Ok(results)
    }
}
