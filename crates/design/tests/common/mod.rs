//! The paper's spec, shared by the design crate's tests.

use faer::Mat;
use quell_criterion::SumAbsDisplacement;
use quell_design::{DesignSpec, DesignSpecBuilder};

/// The paper's spec (Q = I, R = 0.01, Σ|x|, x(0) = (1 mm, 0, 0, 0), 10 s at 1 ms), every field set.
pub fn paper() -> DesignSpecBuilder {
    DesignSpec::builder()
        .dt(1e-3)
        .weights(
            Mat::<f64>::identity(4, 4).as_ref(),
            Mat::from_fn(1, 1, |_, _| 0.01).as_ref(),
        )
        .criterion(Box::new(SumAbsDisplacement))
        .initial_state(&[1e-3, 0.0, 0.0, 0.0])
        .horizon(10.0)
}
