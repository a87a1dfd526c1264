//! Dense linear-algebra helpers that faer 0.24 does not provide.
//!
//! * [`expm()`]: the matrix exponential by Padé approximation with scaling and
//!   squaring (Higham 2005, with the sharper norm bounds and the overscaling
//!   guard of Al-Mohy & Higham 2009).
//! * [`zoh()`]: zero-order-hold discretisation through the exponential of the
//!   augmented matrix `[[A_c, B_c], [0, 0]]·dt`, the pair (A, B);
//!   [`StateSpace`] (A, B, C) and [`DiscreteStateSpace`] (A, B, C, dt), the
//!   models in python-control's words, [`StateSpace::zoh`] from one to the other.
//! * [`norm`]: induced 1- and ∞-norms, the Frobenius norm, spectral radius,
//!   symmetry helpers.
//! * [`eigen`]: eigenvalues of small dense real matrices in place, without
//!   allocation (balancing, Householder–Hessenberg, Francis double-shift QR
//!   as in LAPACK `dlahqr`); the spectral radius uses it up to 32×32.
//!
//! * [`generalized_eigen`]: K φ = λ M φ for dense symmetric K and SPD M
//!   (Cholesky reduction, mass-normalised vectors); [`lanczos`]: the lowest
//!   pairs of large sparse K, M by shift-invert Lanczos.
//! * [`lyapunov`]: A X + X Aᵀ + Q = 0 for stable A (controllability
//!   gramians), by the scaled matrix sign function with refinement.
//! * [`dense`]: allocation-free column-major kernels (gemm, LU) that pick
//!   their path by size, for the hot iterations of the other crates.
//!
//! Every function takes faer views ([`MatRef`]) and returns owned [`Mat`]s or
//! a typed [`LinalgError`]; none panics on input.

pub mod dense;
pub mod eigen;
mod error;
pub mod expm;
pub mod generalized_eigen;
pub mod lanczos;
pub mod lyapunov;
pub mod norm;
mod state_space;
mod stein;
pub mod zoh;

pub use error::{LinalgError, Result};
pub use expm::expm;
pub use faer::{Mat, MatMut, MatRef};
pub use generalized_eigen::{eigh_generalized, Eigenpairs};
pub use lanczos::{
    eigsh_factored, eigsh_shift_invert, factor_shifted, FillOrdering, LanczosOptions,
    SparseSymmetricSolver,
};
pub use lyapunov::{lyapunov_continuous, lyapunov_residual};
pub use norm::{
    asymmetry, eigenvalues, is_finite, norm_1, norm_fro, norm_inf, radius_of, spectral_radius,
    symmetrise_in_place,
};
pub use state_space::{DiscreteStateSpace, StateSpace};
pub use stein::{lyapunov_discrete, stein_residual, stein_transposed_slice};
pub use zoh::zoh;
