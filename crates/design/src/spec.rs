//! The design spec: everything a design needs besides the plant and the placement.

use std::sync::Arc;

use faer::{Mat, MatRef};
use quell_criterion::Criterion;
use quell_lqr::{DareOptions, LqrError, Weights};

use crate::{DesignError, Result};

/// How long the transient that the criterion scores lasts.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Horizon {
    /// T (s): N = round(T / dt) samples.
    Seconds(f64),
    /// N samples k = 0 … N−1.
    Samples(usize),
}

/// A validated design spec: sample time dt, LQR weights Q and R, the
/// criteria (the ranked one first), x(0), the number of samples N of the
/// scored transient, the input limit and the Riccati options.
///
/// Built with [`DesignSpec::builder`]; every field is checked once, on its
/// own, by [`DesignSpecBuilder::build`]. Whether Q, R and x(0) fit a plant
/// (Q and x(0) one entry per state, R one per actuator of a full placement)
/// is checked by [`crate::Designer`], naming the field too.
#[derive(Clone)]
pub struct DesignSpec {
    dt: f64,
    weights: Weights,
    /// Never empty: `criteria[0]` ranks the placements.
    criteria: Vec<Arc<dyn Criterion>>,
    initial_state: Vec<f64>,
    samples: usize,
    max_input: Option<f64>,
    options: DareOptions,
}

impl std::fmt::Debug for DesignSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DesignSpec")
            .field("dt", &self.dt)
            .field("weights", &self.weights)
            .field(
                "criteria",
                &self.criteria.iter().map(|c| c.name()).collect::<Vec<_>>(),
            )
            .field("initial_state", &self.initial_state)
            .field("samples", &self.samples)
            .field("max_input", &self.max_input)
            .field("options", &self.options)
            .finish()
    }
}

impl DesignSpec {
    /// A builder with nothing set but the default [`DareOptions`].
    pub fn builder() -> DesignSpecBuilder {
        DesignSpecBuilder::default()
    }

    /// Sample time dt (s) of the zero-order hold.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Q (states × states) and R (actuators × actuators), validated.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }

    /// The ranked criterion: the one that gives a design's cost J.
    pub fn criterion(&self) -> &dyn Criterion {
        // `build` refuses an empty list.
        self.criteria[0].as_ref()
    }

    /// Every criterion, the ranked one first: each design is scored by all
    /// of them with one simulation of its transient.
    pub fn criteria(&self) -> impl ExactSizeIterator<Item = &dyn Criterion> {
        self.criteria.iter().map(|c| c.as_ref())
    }

    /// The spec with `criterion` ranking instead of the first one (the
    /// others stay).
    pub fn with_criterion(mut self, criterion: Box<dyn Criterion>) -> Self {
        self.criteria[0] = Arc::from(criterion);
        self
    }

    /// The spec with `criterion` evaluated after the others (an extra
    /// criterion, reported in [`crate::PlacementDesign::criteria`]).
    pub fn with_extra_criterion(mut self, criterion: Box<dyn Criterion>) -> Self {
        self.criteria.push(Arc::from(criterion));
        self
    }

    /// The limit on maxₖ maxⱼ |uⱼ(k)| over the transient: a design whose
    /// peak input exceeds it fails with [`DesignError::InputLimit`].
    pub fn max_input(&self) -> Option<f64> {
        self.max_input
    }

    /// x(0) of the scored transient.
    pub fn initial_state(&self) -> &[f64] {
        &self.initial_state
    }

    /// N: the transient is k = 0 … N−1 (x(0) included).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The Riccati solver's tuning.
    pub fn options(&self) -> &DareOptions {
        &self.options
    }

    /// Checks that Q and x(0) have one entry per state.
    pub(crate) fn check_states(&self, states: usize) -> Result<()> {
        let q = self.weights.q();
        if q.nrows() != states {
            return Err(DesignError::Invalid {
                field: "q",
                rule: format!(
                    "must be {states}×{states} (one row per state), got {}×{}",
                    q.nrows(),
                    q.ncols()
                ),
            });
        }
        if self.initial_state.len() != states {
            return Err(DesignError::Invalid {
                field: "initial_state",
                rule: format!(
                    "must have {states} entries (one per state), got {}",
                    self.initial_state.len()
                ),
            });
        }
        Ok(())
    }
}

/// Sets the fields of a [`DesignSpec`] one by one; [`DesignSpecBuilder::build`]
/// checks them. A later call replaces an earlier one ([`horizon`] and
/// [`samples`] replace each other).
///
/// [`horizon`]: DesignSpecBuilder::horizon
/// [`samples`]: DesignSpecBuilder::samples
#[derive(Clone, Default)]
pub struct DesignSpecBuilder {
    dt: Option<f64>,
    weights: Option<(Mat<f64>, Mat<f64>)>,
    criteria: Vec<Arc<dyn Criterion>>,
    initial_state: Option<Vec<f64>>,
    horizon: Option<Horizon>,
    max_input: Option<f64>,
    options: DareOptions,
}

impl DesignSpecBuilder {
    /// Sample time dt (s) of the zero-order hold, finite and > 0.
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = Some(dt);
        self
    }

    /// The LQR weights of Σₖ x(k)ᵀQx(k) + u(k)ᵀRu(k): Q symmetric positive
    /// semidefinite (states × states), R symmetric positive definite
    /// (actuators × actuators).
    pub fn weights(mut self, q: MatRef<'_, f64>, r: MatRef<'_, f64>) -> Self {
        self.weights = Some((q.to_owned(), r.to_owned()));
        self
    }

    /// The one criterion that gives the cost J: any implementation, e.g.
    /// `Box::new(SumAbsDisplacement)` or one of `quell_criterion::by_name`
    /// (the same as [`criteria`](Self::criteria) with one entry).
    pub fn criterion(self, criterion: Box<dyn Criterion>) -> Self {
        self.criteria(vec![criterion])
    }

    /// The criteria, the ranked one (the cost J) first; the others are
    /// evaluated beside it ([`crate::PlacementDesign::criteria`]).
    pub fn criteria(mut self, criteria: Vec<Box<dyn Criterion>>) -> Self {
        self.criteria = criteria.into_iter().map(Arc::from).collect();
        self
    }

    /// The largest peak input maxₖ maxⱼ |uⱼ(k)| a design may need over the
    /// transient (N or V), finite and > 0; none by default.
    pub fn max_input(mut self, limit: f64) -> Self {
        self.max_input = Some(limit);
        self
    }

    /// x(0) of the scored transient, one finite entry per state.
    pub fn initial_state(mut self, x0: &[f64]) -> Self {
        self.initial_state = Some(x0.to_vec());
        self
    }

    /// The transient lasts T seconds: N = round(T / dt) samples, T ≥ dt.
    pub fn horizon(mut self, seconds: f64) -> Self {
        self.horizon = Some(Horizon::Seconds(seconds));
        self
    }

    /// The transient is N ≥ 1 samples k = 0 … N−1.
    pub fn samples(mut self, samples: usize) -> Self {
        self.horizon = Some(Horizon::Samples(samples));
        self
    }

    /// The Riccati solver's tuning (default: [`DareOptions::default`]).
    pub fn options(mut self, options: DareOptions) -> Self {
        self.options = options;
        self
    }

    /// Checks every field; the error names the first missing or invalid one.
    pub fn build(self) -> Result<DesignSpec> {
        let dt = self.dt.ok_or(DesignError::Missing { field: "dt" })?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DesignError::Invalid {
                field: "dt",
                rule: format!("must be finite and > 0 (s), got {dt}"),
            });
        }
        let (q, r) = self
            .weights
            .ok_or(DesignError::Missing { field: "weights" })?;
        let weights = Weights::new(q.as_ref(), r.as_ref()).map_err(|e| DesignError::Invalid {
            field: weight_field(&e),
            rule: e.to_string(),
        })?;
        if self.criteria.is_empty() {
            return Err(DesignError::Missing { field: "criterion" });
        }
        let initial_state = self.initial_state.ok_or(DesignError::Missing {
            field: "initial_state",
        })?;
        if let Some(i) = initial_state.iter().position(|x| !x.is_finite()) {
            return Err(DesignError::Invalid {
                field: "initial_state",
                rule: format!("must be finite, got {} at index {i}", initial_state[i]),
            });
        }
        let samples = match self
            .horizon
            .ok_or(DesignError::Missing { field: "horizon" })?
        {
            Horizon::Seconds(t) => quell_sim::samples(t, dt).map_err(|e| DesignError::Invalid {
                field: "horizon",
                rule: e.to_string(),
            })?,
            Horizon::Samples(0) => {
                return Err(DesignError::Invalid {
                    field: "samples",
                    rule: "must be ≥ 1 (x(0) is sample 0), got 0".into(),
                })
            }
            Horizon::Samples(n) => n,
        };
        if let Some(limit) = self.max_input {
            if !(limit.is_finite() && limit > 0.0) {
                return Err(DesignError::Invalid {
                    field: "max_input",
                    rule: format!("must be finite and > 0, got {limit}"),
                });
            }
        }
        self.options.validate().map_err(|e| DesignError::Invalid {
            field: "options",
            rule: e.to_string(),
        })?;
        Ok(DesignSpec {
            dt,
            weights,
            criteria: self.criteria,
            initial_state,
            samples,
            max_input: self.max_input,
            options: self.options,
        })
    }
}

/// `q` or `r`: the weight an error of [`Weights::new`] names.
fn weight_field(e: &LqrError) -> &'static str {
    match e {
        LqrError::Shape { what: "R", .. }
        | LqrError::NonFinite { what: "R" }
        | LqrError::NotSymmetric { what: "R", .. }
        | LqrError::NotDefinite { what: "R", .. } => "r",
        _ => "q",
    }
}
