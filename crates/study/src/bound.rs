//! The bounds of branch and bound over a study's placements: the search's
//! [`NodeBound`] from the study's `Designer` — the modal-decoupling bound
//! where the discrete problem allows it and the criterion supplies one
//! ([`quell_criterion::Criterion::modal_bound`]), else the monotone bound
//! ([`quell_design::Designer::relaxed_cost`]). Proofs in docs/search.md.

use std::sync::atomic::{AtomicUsize, Ordering};

use quell_criterion::Sense;
use quell_design::ModalBound;
use quell_search::NodeBound;

use crate::pipeline::Study;
use crate::ConfigError;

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

/// Why `branch_and_bound` cannot rank by the criterion `name`.
pub(crate) fn refusal(name: &str) -> ConfigError {
    ConfigError::new(
        "search.strategy",
        format!(
            "`branch_and_bound` needs a criterion that is monotone in the placement \
             (quadratic_cost, expected_quadratic_cost, hac_liu, open_loop_h2, or a plug-in \
             whose Criterion::monotone is true); the criterion `{name}` is not"
        ),
    )
}
