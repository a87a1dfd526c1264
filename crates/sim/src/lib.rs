//! Discrete-time simulation of x(k+1) = Φ x(k).
//!
//! Conventions: samples k = 0 … N−1, starting with x(0) itself, at times
//! t = k·dt. For a closed loop Φ = A − BK (u = −Kx); for the open loop Φ = A.
//!
//! * [`fold`]: the hot path. It sums a per-sample function f(x(k)) over the
//!   horizon without storing the trajectory. It advances blocks of
//!   independent samples with precomputed powers of Φ, so the loop is bound by
//!   throughput rather than by the latency of one matrix–vector product;
//!   [`fold_naive`] is the reference it is tested against.
//! * [`fold_entries`]: the same for separable sums Σᵢ h(xᵢ) over the leading
//!   states (the criteria's case), in a row layout that is faster still.
//! * [`trajectory`]: the states and the actuator forces at every sample, for
//!   plots and CSV output.

mod error;
mod fold;
mod trajectory;

pub use error::{Result, SimError};
pub use fold::{fold, fold_entries, fold_naive, samples};
pub use trajectory::{trajectory, Trajectory};
