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
//!   states (the chains' criteria: the displacements are the first n of 2n
//!   states), in a row layout that is faster still.
//! * [`fold_outputs`]: separable sums Σᵢ h(yᵢ) over linear outputs
//!   y = C x (a beam reduced to r modes: x = [η; η̇], the displacements
//!   w = Φ_w η at m nodes, C = [Φ_w 0]). The same row kernel forms the m
//!   output rows from the state rows C reads (n² + m·u multiply–adds per
//!   sample for u nonzero columns of C); C = [I_m 0] is [`fold_entries`]
//!   exactly.
//! * [`output_stats`]: Σ|y|, Σy² and max|y| of several output blocks
//!   (the displacements C x and the inputs K x of a closed loop) from one
//!   simulation, by the same row kernel; block 0's sums are
//!   [`fold_outputs`]' to the bit.
//! * [`coupled_output_stats`]: the same statistics of a small loop coupled
//!   to many decoupled 2×2 modes (a controller on a model with more modes),
//!   without forming the mostly-zero dense loop; [`coupled_spectrum`] its
//!   eigenvalues, each root tracked from an uncoupled one and certified.
//! * [`trajectory`]: the states and the actuator forces at every sample, for
//!   plots and CSV output.
//!
//! Inside: `fold.rs` holds the entry points and checks, `columns.rs` the
//! column-block kernels of [`fold`], `rows.rs` the SIMD row kernel (one, generic over a reducer), `stats.rs`
//! [`output_stats`],
//! `double_double.rs` the powers Φᴮ, `compiled.rs` the compiled state
//! sizes every fixed-size kernel is padded to, and `matrix.rs` the
//! column-major Φ and y = A x that the reference loop and the kernels share;
//! `coupled.rs` the coupled loop and its simulation, `coupled_spectrum.rs`
//! its certified eigenvalues (`lemma.rs` the tracking's determinant lemma,
//! `disks.rs` the certificate's count and ρ enclosure, `small_lu.rs` the
//! local LU).

mod columns;
mod compiled;
mod coupled;
mod coupled_spectrum;
mod disks;
mod double_double;
mod error;
mod fold;
mod lemma;
mod matrix;
mod rows;
mod small_lu;
mod stats;
mod trajectory;

pub use coupled::{coupled_output_stats, CoupledLoop, CoupledOutput};
pub use coupled_spectrum::{
    coupled_spectrum, CoupledSpectrum, ACCURACY, BACKWARD_TOLERANCE, ROOT_LIMIT,
};
pub use error::{Result, SimError};
pub use fold::{fold, fold_entries, fold_naive, fold_outputs, samples};
pub use stats::{output_stats, OutputStats, MAX_OUTPUT_BLOCKS};
pub use trajectory::{trajectory, Trajectory};
