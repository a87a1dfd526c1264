//! results.json's `search.certificate`: what is proved about the best
//! placement. Branch and bound's comes from the search itself; exhaustive
//! search's is the search (proved, gap 0); the other strategies' from one
//! branch-and-bound pass after the search, seeded with their best and held
//! to the study's budget; a criterion without a bound has none (`null`).

use quell_search::{BranchAndBound, Budget, Executor, Keep, NodeBound};

use crate::bound::StudyBound;
use crate::pipeline::{Proof, Study};
use crate::results::{Certificate, StudyResults};

impl Study {
    /// The certificate in J's terms: `bound` the minimised lower bound, `best` the minimised best.
    fn certificate_of(
        &self,
        kind: &str,
        proved: bool,
        bound: f64,
        best: Option<f64>,
        tabulated: usize,
    ) -> Certificate {
        let j = |c: f64| self.sense().minimised(c);
        let gap = best
            .filter(|b| b.is_finite() && *b != 0.0 && bound.is_finite())
            .map(|b| (j(b) - j(bound)).abs() / j(b).abs());
        Certificate {
            proved_optimal: proved,
            bound: bound.is_finite().then(|| j(bound)),
            gap,
            kind: kind.to_string(),
            single_mode_solves: tabulated,
        }
    }

    /// Fills `search.certificate` and `search.bound_evaluations`.
    pub(crate) fn certify(&self, results: &mut StudyResults, proof: Proof) {
        let best = results
            .best
            .as_ref()
            .map(|b| self.sense().minimised(b.cost));
        let (certificate, solves) = match proof {
            Proof::Search(c, tabulated) => (
                Some(self.certificate_of(&c.kind, c.proved, c.bound, best, tabulated)),
                c.bound_evaluations,
            ),
            Proof::Exhaustive => {
                let proved = results.search.termination == "exhausted";
                match (proved, best) {
                    (true, _) => (
                        Some(self.certificate_of(
                            "exhaustive",
                            true,
                            best.unwrap_or(f64::INFINITY),
                            best,
                            0,
                        )),
                        0,
                    ),
                    (false, Some(b)) => self.after(b),
                    (false, None) => (None, 0),
                }
            }
            Proof::After => match best {
                Some(b) => self.after(b),
                None => (None, 0),
            },
        };
        results.search.certificate = certificate;
        results.search.bound_evaluations += solves;
    }

    /// One branch-and-bound pass seeded with `best` (minimised), within the
    /// study's budget: its certificate and every solve it made.
    fn after(&self, best: f64) -> (Option<Certificate>, usize) {
        let Some(bound) = StudyBound::of(self) else {
            return (None, 0);
        };
        let mut bb = BranchAndBound::new(&bound).with_incumbent(best);
        let problem = |p: &quell_search::Placement| self.cost(p);
        let b = &self.config().search.budget;
        let budget = Budget {
            max_evaluations: b.max_evaluations,
            time_limit: b.time_limit_s.map(std::time::Duration::from_secs_f64),
            target_cost: None,
        };
        let Ok(report) = Executor::new(self.space(), &problem)
            .budget(budget)
            .keep(Keep {
                all_up_to: 0,
                best: 1,
            })
            .run(&mut bb)
        else {
            return (None, 0);
        };
        let c = bb.certificate();
        // Proved optimal only if the pass found nothing better than `best`.
        let beaten = report.best.as_ref().is_some_and(|r| r.cost < best);
        let certificate = self.certificate_of(
            bound.kind(),
            c.proved && !beaten,
            c.bound,
            Some(best),
            bound.tabulated(),
        );
        (
            Some(certificate),
            c.bound_evaluations + report.unique_evaluations,
        )
    }

    /// The certificate of merged parts: `ranges` when the parts searched
    /// disjoint ranges (exhaustive, branch and bound: each bound holds for
    /// its range, the least holds for all), else each part's bound holds for
    /// the whole space and the best of them is kept.
    pub(crate) fn merge_certificates(
        &self,
        parts: &[Option<Certificate>],
        ranges: bool,
        merged: &StudyResults,
    ) -> Option<Certificate> {
        let first = parts.first()?.as_ref()?;
        let all: Option<Vec<&Certificate>> = parts.iter().map(Option::as_ref).collect();
        let all = all?;
        let m = |c: f64| self.sense().minimised(c);
        // Minimised bounds; a null bound (nothing feasible) is +∞.
        let bounds = all.iter().map(|c| c.bound.map_or(f64::INFINITY, m));
        let best = merged.best.as_ref().map(|b| m(b.cost));
        let (proved, bound) = if ranges {
            (
                all.iter().all(|c| c.proved_optimal),
                bounds.fold(f64::INFINITY, f64::min),
            )
        } else {
            let bound = bounds.fold(f64::NEG_INFINITY, f64::max);
            (best.is_some_and(|b| bound >= b), bound)
        };
        let tabulated = all.iter().map(|c| c.single_mode_solves).sum();
        Some(self.certificate_of(&first.kind, proved, bound, best, tabulated))
    }
}
