//! The per-placement pipeline, written once: a plant's continuous model
//! ẋ = A_c x + B_c u, y = C x with an actuator at every candidate location,
//! its zero-order hold at dt (once per plant)
//!
//! ```text
//!     x(k+1) = A x(k) + B u(k),   A = e^{A_c dt},   B = ∫₀^dt e^{A_c s} ds · B_c,
//! ```
//!
//! and for each placement (columns of B) the discrete LQR gain K
//! (u = −K x) with weights Q and R and every criterion's J of the
//! closed-loop transient from x(0): [`Designer`].
//!
//! * [`DesignSpec`]: dt, (Q, R), the criteria (the ranked one first), x(0),
//!   horizon or samples, the input limit and the Riccati options; built and
//!   checked by [`DesignSpec::builder`], errors naming the field
//!   ([`DesignError`], the one error of a placement's failure).
//! * [`Designer::new`] takes any [`quell_plant::Plant`] (a
//!   `SecondOrderSystem`, a study's model); [`Designer::from_state_space`]
//!   and [`Designer::from_discrete`] a user's own (A, B, C), the columns
//!   of B being the locations. [`Designer::design`] → [`PlacementDesign`]
//!   (the discrete model, K, P, A − BK, J, the other criteria);
//!   [`Designer::evaluate`] the same without the model.
//! * [`design`]: one placement in one call (`Designer::new` + `design`).
//! * The bounds branch and bound prunes with: [`Designer::relaxed_cost`]
//!   (the monotone bound's relaxation of a set of locations) and
//!   [`ModalBound`] (the modal-decoupling bound).
//!
//! Below this crate: `quell_linalg::zoh`, `quell_lqr::dlqr_with`,
//! `quell_criterion`; above it: the study (configs, search over placements).

mod designer;
mod error;
pub mod estimator;
mod modal_bound;
mod replay;
pub mod robust;
mod spec;
pub mod validation;

pub use designer::{design, Designer, Evaluation, PlacementDesign};
pub use error::{DesignError, Result};
pub use estimator::{Estimator, LqgLoop, Sensors};
pub use modal_bound::ModalBound;
pub use robust::{RobustStatistic, RobustStats, Uncertainty};
pub use spec::{DesignSpec, DesignSpecBuilder};
pub use validation::{Validated, Validation};
