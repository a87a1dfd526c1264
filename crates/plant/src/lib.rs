//! Mechanical plant models with candidate actuator locations.
//!
//! Every model is a second-order system
//!
//! ```text
//!     M q̈ + C q̇ + K q = F u,
//! ```
//!
//! with n degrees of freedom q, mass, damping and stiffness matrices M, C, K
//! (n×n) and one column of the force-influence matrix F per candidate actuator
//! location. Choosing a placement picks columns of F. The first-order form is
//!
//! ```text
//!     x = [q; q̇],   ẋ = A x + B u,   A = [[0, I], [−M⁻¹K, −M⁻¹C]],   B = [[0], [M⁻¹F]]
//! ```
//!
//! Units are the user's, consistently SI in the examples: kg, N/m, N·s/m, N.
//! **Locations are numbered from 1**, as in the paper.
//!
//! * [`SecondOrderSystem`]: any M, C, K, F (beams with piezo patches plug in here).
//! * [`Chain`]: n masses joined by n+1 spring–damper elements between two
//!   walls; an actuator may sit on any element.
//! * [`Beam`]: an Euler–Bernoulli beam by Hermite finite elements ([`FeModel`])
//!   with a piezoelectric patch on any element; [`reduce`] turns any FE model
//!   into a modal [`SecondOrderSystem`] ([`ModalModel`]).
//! * [`Plate`]: a rectangular Kirchhoff plate by Bogner–Fox–Schmit elements
//!   with a piezoelectric patch on any element, reduced through
//!   [`fe::FeModelSpec`].
//! * [`Model`]: the structure a controller sees, whatever the kind — a
//!   [`SecondOrderSystem`] in physical or modal coordinates, the displacement
//!   outputs D, modes, labels — built by [`Model::physical`] (chains,
//!   second-order plants), [`Beam::model`] and [`fe::FeModelSpec`] (FE
//!   matrices, e.g. from files: dense or Lanczos reduction, damping ratios or
//!   ΦᵀCΦ, static deflection).
//! * [`Plant`]: what one design needs of any of them — the candidate
//!   locations and the [`StateSpace`] (A, B, C) of a placement, C the
//!   displacement outputs.

mod beam;
mod chain;
pub mod condense;
mod error;
pub mod fe;
mod modal;
mod model;
mod perturb;
mod plant;
mod plate;
mod rigid;
mod second_order;
mod sensing;

pub use beam::{Beam, FeModel, Patch, Support, Supports, MAX_ELEMENTS};
pub use chain::Chain;
pub use error::{PlantError, Result};
pub use modal::{
    reduce, refine, ModalDamping, ModalModel, CLUSTER_TOL, SIGN_TIE_TOL, SUBSPACE_STEPS,
    SUBSPACE_TOL,
};
pub use model::{
    check_dofs, check_mode_count, BeamLayout, BuiltModel, Model, ModelKind, ModelSummary,
    PlateLayout, PointLoad, WrittenOutputs, MAX_DOF, MAX_WRITTEN_OUTPUTS,
};
pub use plant::{check_placement, Plant};
pub use plate::{
    Edge, Edges, Plate, PlateMatrices, PlatePatch, MAX_PLATE_ELEMENTS, MAX_PLATE_SITES,
};
pub use quell_linalg::StateSpace;
pub use rigid::{
    RigidBodyModes, RigidBodySummary, MAX_RIGID_BODY_MODES, RIGID_BODY_RTOL, SHIFT as RIGID_SHIFT,
};
pub use second_order::SecondOrderSystem;
pub use sensing::SensorKind;
