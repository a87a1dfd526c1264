//! Criteria written in Python: `fn(design) -> float`, evaluated for every
//! placement beside the built-in criteria (`quell::criterion::Criterion`'s
//! contract).
//!
//! `design` is a [`CriterionInput`]: the placement's closed loop A − BK,
//! K, P, the continuous (A_c, B_c), the displacement outputs C, x(0) and N,
//! as NumPy arrays. The call attaches to the interpreter (rayon's threads
//! take turns holding the GIL); an exception stops the search and is raised
//! by the run, and the placement is reported infeasible meanwhile.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use quell_criterion::{Criterion, CriterionError, Design, Sense};

use crate::arrays::{to_numpy, to_numpy_1d};
use crate::detach::Failure;
use crate::error::value_error;

/// What a Python criterion is given for one placement.
#[pyclass(module = "quell", name = "CriterionInput", frozen)]
pub struct CriterionInput {
    /// The closed loop Φ = A − BK (2n × 2n).
    #[pyo3(get)]
    closed_loop: Py<PyArray2<f64>>,
    /// The gain K (m × 2n), u = −K x.
    #[pyo3(get)]
    k: Py<PyArray2<f64>>,
    /// The Riccati solution P (2n × 2n).
    #[pyo3(get)]
    p: Py<PyArray2<f64>>,
    /// A_c of the continuous open loop (2n × 2n; 0 × 0 without one).
    #[pyo3(get)]
    a_continuous: Py<PyArray2<f64>>,
    /// The placement's columns of B_c (2n × m).
    #[pyo3(get)]
    b_continuous: Py<PyArray2<f64>>,
    /// C: the displacement outputs y = C x the built-in criteria sum.
    #[pyo3(get)]
    c: Py<PyArray2<f64>>,
    /// x(0).
    #[pyo3(get)]
    initial_state: Py<PyArray1<f64>>,
    /// N: samples k = 0 … N−1 of the transient.
    #[pyo3(get)]
    samples: usize,
}

impl CriterionInput {
    fn new(py: Python<'_>, d: &Design<'_>) -> Self {
        Self {
            closed_loop: to_numpy(py, d.closed_loop).unbind(),
            k: to_numpy(py, d.gain).unbind(),
            p: to_numpy(py, d.riccati).unbind(),
            a_continuous: to_numpy(py, d.continuous_a).unbind(),
            b_continuous: to_numpy(py, d.continuous_b).unbind(),
            c: to_numpy(py, d.displacements).unbind(),
            initial_state: to_numpy_1d(py, d.initial_state).unbind(),
            samples: d.samples,
        }
    }
}

/// A Python callable as a [`Criterion`].
pub struct PyCriterion {
    name: String,
    sense: Sense,
    func: Py<PyAny>,
    failure: Arc<Failure>,
}

impl PyCriterion {
    /// The criterion `name` computed by `func`; exceptions go to `failure`.
    pub fn new(
        name: String,
        func: &Bound<'_, PyAny>,
        sense: &str,
        failure: Arc<Failure>,
    ) -> PyResult<Self> {
        if !func.is_callable() {
            return Err(value_error("fn", "must be callable"));
        }
        let sense = match sense {
            "minimise" | "minimize" => Sense::Minimise,
            "maximise" | "maximize" => Sense::Maximise,
            other => {
                return Err(value_error(
                    "sense",
                    format!("must be \"minimise\" or \"maximise\", got {other:?}"),
                ))
            }
        };
        if name.is_empty() {
            return Err(value_error("name", "must not be empty"));
        }
        Ok(Self {
            name,
            sense,
            func: func.clone().unbind(),
            failure,
        })
    }
}

impl Criterion for PyCriterion {
    fn name(&self) -> &str {
        &self.name
    }

    fn sense(&self) -> Sense {
        self.sense
    }

    fn evaluate(&self, design: &Design<'_>) -> quell_criterion::Result<f64> {
        let value = Python::attach(|py| -> PyResult<f64> {
            let input = CriterionInput::new(py, design);
            self.func.bind(py).call1((input,))?.extract::<f64>()
        });
        match value {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(v) => Err(CriterionError::NonFinite {
                name: self.name.clone(),
                value: v,
            }),
            Err(e) => {
                self.failure.set(e);
                // The exception is raised when the run returns; the placement
                // has no value meanwhile.
                Err(CriterionError::NonFinite {
                    name: self.name.clone(),
                    value: f64::NAN,
                })
            }
        }
    }
}
