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
//! | [`search`] | placement search strategies behind one trait |
//! | [`study`] | config, the placement study pipeline, results |
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use quell::criterion::{leading_displacements, Criterion, Design, SumAbsDisplacement};
//! use quell::linalg::{zoh, Mat};
//! use quell::lqr::{dlqr, DareOptions};
//! use quell::plant::Chain;
//!
//! let system = Chain::paper().build()?;
//! let ss = system.state_space(&[3])?;
//! let d = zoh(ss.a.as_ref(), ss.b.as_ref(), 1e-3)?;
//! let q = Mat::<f64>::identity(4, 4);
//! let r = Mat::from_fn(1, 1, |_, _| 0.01);
//! let lqr = dlqr(d.a.as_ref(), d.b.as_ref(), q.as_ref(), r.as_ref(), &DareOptions::default())?;
//! assert!((lqr.k[(0, 0)] - 12.3341).abs() < 5e-5);
//! let j = SumAbsDisplacement.evaluate(&Design {
//!     closed_loop: lqr.closed_loop.as_ref(),
//!     gain: lqr.k.as_ref(),
//!     riccati: lqr.p.as_ref(),
//!     continuous_a: ss.a.as_ref(),
//!     continuous_b: ss.b.as_ref(),
//!     initial_state: &[1e-3, 0.0, 0.0, 0.0],
//!     samples: 10_000,
//!     displacements: leading_displacements(2, 4).as_ref(),
//! })?;
//! assert_eq!(format!("{j:.2}"), "1.71");
//! # Ok(())
//! # }
//! ```

pub use quell_criterion as criterion;
pub use quell_linalg as linalg;
pub use quell_lqr as lqr;
pub use quell_plant as plant;
pub use quell_search as search;
pub use quell_sim as sim;
pub use quell_study as study;
