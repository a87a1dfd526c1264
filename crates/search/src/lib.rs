//! Search for the best placement of `count` actuators among `candidates` locations.
//!
//! The problem and the strategy are kept apart, as in argmin:
//!
//! * a [`Problem`] scores one [`Placement`] (it may say a placement is
//!   [`Infeasible`]); it knows nothing about how the search proceeds;
//! * a [`Strategy`] decides which placements to ask for next and when to
//!   stop; it knows nothing about plants, control or criteria;
//! * the [`Executor`] owns the loop: it evaluates each batch in parallel with
//!   rayon, evaluates each distinct placement once per run (memoised), keeps
//!   the best and a bounded list of the evaluated ([`Keep`]), tells the strategy the costs, reports to an [`Observer`] and
//!   records why the search stopped.
//!
//! A new strategy is one type implementing [`Strategy`]:
//!
//! ```
//! use quell_search::{Ask, Executor, Placement, SearchSpace, Strategy, Termination, Told};
//!
//! /// Asks for the placement {0, 1, …, k−1} and nothing else.
//! struct FirstOnly { asked: bool }
//!
//! impl Strategy for FirstOnly {
//!     fn name(&self) -> &str { "first_only" }
//!     fn ask(&mut self, space: &SearchSpace) -> Ask {
//!         if self.asked { return Ask::Stop(Termination::Exhausted); }
//!         self.asked = true;
//!         Ask::Evaluate(vec![Placement::new((0..space.count()).collect()).unwrap()])
//!     }
//!     fn tell(&mut self, _results: &[Told<'_>]) {}
//! }
//!
//! let space = SearchSpace::new(5, 2).unwrap();
//! // A problem is any `Fn(&Placement) -> Cost` that is `Sync`.
//! let problem = |p: &Placement| Ok(p.indices().iter().sum::<usize>() as f64);
//! let report = Executor::new(&space, &problem).run(FirstOnly { asked: false }).unwrap();
//! assert_eq!(report.best.unwrap().placement.indices(), &[0, 1]);
//! ```
//!
//! Placements are 0-based indices into the candidate list, sorted: that is
//! their one canonical form. Mapping them to the plant's location numbers is
//! the caller's job.

pub mod branch_and_bound;
mod error;
mod executor;
pub mod exhaustive;
pub mod ga;
pub mod greedy;
mod histogram;
mod keep;
mod problem;
pub mod random;
pub mod shard;
mod space;
mod strategy;

pub use branch_and_bound::{BranchAndBound, Certificate, NodeBound};
pub use error::{Result, SearchError};
pub use executor::{
    Best, Budget, CostSummary, Evaluated, Executor, Observer, Progress, SearchReport,
};
pub use exhaustive::Exhaustive;
pub use ga::{Ga, GaParams, Generation};
pub use greedy::Greedy;
pub use histogram::{Bin, Histogram, BINS_PER_DECADE};
pub use keep::{rank_order, Keep};
pub use problem::{Cost, Infeasible, Problem};
pub use random::{RandomParams, RandomSearch};
pub use shard::{Shard, Slice};
pub use space::{Combinations, Placement, SearchSpace};
pub use strategy::{Ask, Iteration, Strategy, Termination, Told};
