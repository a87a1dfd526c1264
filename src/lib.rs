//! quell: optimal actuator placement for active (LQR) vibration suppression.
//!
//! This facade re-exports the workspace crates so that a user can depend on one
//! crate. Library users who need a single job can depend on that crate alone.
//!
//! | crate | job |
//! |---|---|
//! | [`linalg`] | matrix exponential, zero-order hold, small dense helpers |
//! | [`plant`] | mechanical models: spring–damper chains, second-order systems |
//! | [`lqr`] | discrete algebraic Riccati equation and `dlqr` |
//! | [`sim`] | closed-loop and open-loop simulation |
//! | [`criterion`] | placement criteria (the paper's J and others) |
//! | [`mtx`] | Matrix Market files as FE software writes them |
//! | [`design`] | the per-placement pipeline: `Designer` (ZOH once → DLQR → criteria) |
//! | [`search`] | placement search strategies behind one trait |
//! | [`study`] | config, the placement study, results |
//! | [`report`] | figures, CSVs and report.html of a finished study |
//!
//! Not re-exported: `quell-cli` (the `quell` binary's front end) and
//! `quell-test-support` (the tests' shared harness, unpublished).
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use quell::criterion::SumAbsDisplacement;
//! use quell::design::{design, DesignSpec};
//! use quell::linalg::Mat;
//! use quell::plant::Chain;
//!
//! let plant = Chain::paper().build()?;
//! let spec = DesignSpec::builder()
//!     .dt(1e-3)
//!     .weights(Mat::identity(4, 4).as_ref(), Mat::from_fn(1, 1, |_, _| 0.01).as_ref())
//!     .criterion(Box::new(SumAbsDisplacement))
//!     .initial_state(&[1e-3, 0.0, 0.0, 0.0])
//!     .horizon(10.0)
//!     .build()?;
//! let d = design(&plant, &[3], &spec)?; // actuator on element 3
//! assert!((d.lqr.k[(0, 0)] - 12.3341).abs() < 5e-5);
//! assert_eq!(format!("{:.4}", d.cost), "1.7075");
//! # Ok(())
//! # }
//! ```
//!
//! Many placements of one plant: `quell::design::Designer` (one ZOH for
//! every location, then `design(&locations)` per placement). The same steps
//! one crate at a time: `quell::linalg::StateSpace::zoh` (a
//! `DiscreteStateSpace` carrying C and dt), `quell::lqr::dlqr_discrete` (or
//! MATLAB's `dlqr(A, B, Q, R)` on views, `quell::lqr::dlqr`), a
//! `quell::criterion::Criterion` on the closed loop. A whole study (configs,
//! search over placements): `quell::study::Study`.

pub use quell_criterion as criterion;
pub use quell_design as design;
pub use quell_linalg as linalg;
pub use quell_lqr as lqr;
pub use quell_mtx as mtx;
pub use quell_plant as plant;
pub use quell_report as report;
pub use quell_search as search;
pub use quell_sim as sim;
pub use quell_study as study;
