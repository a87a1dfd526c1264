//! One placement in one call: a plant's continuous model ẋ = A_c x + B_c u
//! for a set of actuator locations, its zero-order hold at dt
//!
//! ```text
//!     x(k+1) = A x(k) + B u(k),   A = e^{A_c dt},   B = ∫₀^dt e^{A_c s} ds · B_c,
//! ```
//!
//! the discrete LQR gain K (u = −K x) with weights Q and R, and a
//! criterion's J of the closed-loop transient from x(0):
//! [`design`]`(plant, locations, &spec)`.
//!
//! * [`DesignSpec`]: dt, (Q, R), criterion, x(0), horizon or samples, and
//!   the Riccati options; built and checked by [`DesignSpec::builder`],
//!   errors naming the field ([`DesignError`]).
//! * [`design`]: any [`quell_plant::Plant`] (a `SecondOrderSystem`, a
//!   study's model) → [`LqrDesign`] (continuous and discrete models, K, P,
//!   A − BK, J).
//! * [`design_discrete`]: the DLQR → criteria step on a discrete model that
//!   [`design`] and a study's per-placement design share.
//!
//! Below this crate: `quell_linalg::zoh`, `quell_lqr::dlqr_discrete`,
//! `quell_criterion`; above it: the study (configs, search over placements).

mod design;
mod error;
mod spec;

pub use design::{design, design_discrete, LqrDesign, Scoring};
pub use error::{DesignError, Result};
pub use spec::{DesignSpec, DesignSpecBuilder};
