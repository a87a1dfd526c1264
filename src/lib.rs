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

pub use quell_criterion as criterion;
pub use quell_linalg as linalg;
pub use quell_lqr as lqr;
pub use quell_plant as plant;
pub use quell_search as search;
pub use quell_sim as sim;
pub use quell_study as study;
