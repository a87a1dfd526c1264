//! Shared bench inputs: the paper's plant and uniform chains.

#![allow(clippy::expect_used)] // bench set-up: a broken input must stop the run loudly

use quell::linalg::{DiscreteStateSpace, Mat, StateSpace};
use quell::lqr::{dlqr, DareOptions, Dlqr};
use quell::plant::Chain;

/// A chain of n masses with mildly varied parameters, actuator on element 1.
pub fn chain(n: usize) -> Chain {
    Chain {
        masses: (0..n).map(|i| 1.0 + (i % 3) as f64).collect(),
        stiffness: (0..=n).map(|i| 500.0 + 100.0 * (i % 4) as f64).collect(),
        damping: vec![0.2; n + 1],
    }
}

/// (A, B) with one actuator at `location`.
pub fn state_space(chain: &Chain, location: usize) -> StateSpace {
    chain
        .build()
        .expect("valid chain")
        .state_space(&[location])
        .expect("valid location")
}

/// ZOH at 1 ms.
pub fn discrete(chain: &Chain, location: usize) -> DiscreteStateSpace {
    state_space(chain, location).zoh(1e-3).expect("zoh")
}

/// Q = I, R = 0.01.
pub fn weights(states: usize) -> (Mat<f64>, Mat<f64>) {
    (
        Mat::identity(states, states),
        Mat::from_fn(1, 1, |_, _| 0.01),
    )
}

/// The LQR design with Q = I, R = 0.01.
pub fn design(d: &DiscreteStateSpace) -> Dlqr {
    let (q, r) = weights(d.a.nrows());
    dlqr(
        d.a.as_ref(),
        d.b.as_ref(),
        q.as_ref(),
        r.as_ref(),
        &DareOptions::default(),
    )
    .expect("dlqr")
}
