//! Discrete-time linear–quadratic regulator synthesis.
//!
//! For x(k+1) = A x(k) + B u(k) and the cost Σₖ x(k)ᵀQx(k) + u(k)ᵀRu(k), the
//! optimal state feedback is **u = −K x** (MATLAB's `dlqr` sign convention) with
//!
//! ```text
//!     K = (R + BᵀPB)⁻¹ BᵀPA,
//! ```
//!
//! where P is the stabilising solution of the discrete algebraic Riccati equation
//!
//! ```text
//!     P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q.
//! ```
//!
//! [`riccati::dare`] solves it by the structure-preserving doubling algorithm
//! (SDA; Chu, Fan & Lin 2005), which needs only LU solves — faer 0.24 has no
//! ordered Schur/QZ — and converges quadratically. Every solution is checked
//! before it is returned: the relative residual, the symmetry and positive
//! semidefiniteness of P, and the spectral radius of A − BK.
//!
//! Entry points: [`dlqr`]`(A, B, Q, R, options)` (MATLAB's `dlqr` on faer
//! views), [`dlqr_eigenvalues`] (the same with λ(A − BK), python-control's
//! `E`), [`dlqr_with`] (weights validated once for many solves) and
//! [`dlqr_discrete`] (the [`quell_linalg::DiscreteStateSpace`] of a
//! zero-order hold); [`dare`] / [`dare_with`] for P alone. The steady-state
//! Kalman filter L, P_e of (A, C, W, V) is the dual problem, solved and
//! certified by the same code: [`kalman()`] / [`kalman_with`].

mod doubling;
mod error;
pub mod kalman;
pub mod pbh;
pub mod riccati;

pub use error::{LqrError, Result};
pub use kalman::{kalman, kalman_with, Kalman};
pub use riccati::{
    check_weight, dare, dare_with, dlqr, dlqr_discrete, dlqr_eigenvalues, dlqr_with,
    riccati_residual, DareOptions, DareSolution, Dlqr, Weights,
};
