//! Search strategies written in Python: any object with `ask(space)` and
//! `tell(results)`, driven by quell's executor like a built-in
//! (`quell::search::Strategy`'s contract).
//!
//! * `ask(space)` returns a list of placements — each a list of distinct
//!   0-based indices into the candidate list — or `None` to stop;
//! * `tell(results)` receives `[(placement, cost), …]` in the order asked,
//!   the cost `math.inf` for an infeasible placement; costs are minimised
//!   (a maximised criterion's J arrives as −J).
//!
//! The calls attach to the interpreter (the GIL is held while they run);
//! an exception stops the search and is raised by `Study.run`.

use pyo3::prelude::*;
use pyo3::types::PyList;

use quell_search::{Ask, Placement, SearchSpace, Strategy, Termination, Told};

use crate::detach::Failure;
use crate::error::value_error;

/// The termination results.json records when a Python callback raised.
pub const PYTHON_ERROR: &str = "python_error";

/// The placements of a study as a strategy sees them.
#[pyclass(module = "quell", name = "Space", frozen)]
pub struct Space(SearchSpace);

fn placement(space: &SearchSpace, indices: Vec<usize>) -> PyResult<Placement> {
    let p = Placement::new(indices.clone())
        .map_err(|e| value_error("placement", format!("{indices:?}: {e}")))?;
    if !space.contains(&p) {
        return Err(value_error(
            "placement",
            format!(
                "{indices:?} is not {} distinct indices below {}",
                space.count(),
                space.candidates()
            ),
        ));
    }
    Ok(p)
}

#[pymethods]
impl Space {
    /// The number of candidate locations; a placement's indices are below it.
    #[getter]
    fn candidates(&self) -> usize {
        self.0.candidates()
    }

    /// Actuators per placement.
    #[getter]
    fn count(&self) -> usize {
        self.0.count()
    }

    /// The number of placements C(candidates, count).
    #[getter]
    fn size(&self) -> Option<u128> {
        self.0.size()
    }

    /// The placement of rank `rank` (0 ≤ rank < size) in lexicographic order.
    fn unrank(&self, rank: u128) -> Option<Vec<usize>> {
        self.0.unrank(rank).map(|p| p.indices().to_vec())
    }

    /// The rank of a placement (`unrank`'s inverse).
    fn rank(&self, placement: Vec<usize>) -> PyResult<Option<u128>> {
        let p = self::placement(&self.0, placement)?;
        Ok(self.0.rank(&p))
    }

    /// The placements that differ from `placement` in one index.
    fn neighbours(&self, placement: Vec<usize>) -> PyResult<Vec<Vec<usize>>> {
        let p = self::placement(&self.0, placement)?;
        Ok(self
            .0
            .neighbours(&p)
            .iter()
            .map(|n| n.indices().to_vec())
            .collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "Space(candidates={}, count={})",
            self.0.candidates(),
            self.0.count()
        )
    }
}

/// A Python object as a [`Strategy`].
pub struct PyStrategy<'a> {
    obj: Py<PyAny>,
    name: String,
    failure: &'a Failure,
}

impl<'a> PyStrategy<'a> {
    /// The strategy `obj`, named by its `name` attribute if it is a string,
    /// else by its class; exceptions go to `failure`.
    pub fn new(obj: &Bound<'_, PyAny>, failure: &'a Failure) -> PyResult<Self> {
        for method in ["ask", "tell"] {
            if !obj.getattr(method).is_ok_and(|m| m.is_callable()) {
                return Err(value_error("strategy", format!("has no method {method}()")));
            }
        }
        let name = match obj.getattr("name").and_then(|n| n.extract::<String>()) {
            Ok(name) => name,
            Err(_) => obj.get_type().qualname()?.to_string(),
        };
        Ok(Self {
            obj: obj.clone().unbind(),
            name,
            failure,
        })
    }

    fn failed(&self, e: PyErr) -> Ask {
        self.failure.set(e);
        Ask::Stop(Termination::Custom(PYTHON_ERROR.into()))
    }
}

impl Strategy for PyStrategy<'_> {
    fn name(&self) -> &str {
        &self.name
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        if self.failure.is_set() {
            return Ask::Stop(Termination::Custom(PYTHON_ERROR.into()));
        }
        let asked = Python::attach(|py| -> PyResult<Option<Vec<Placement>>> {
            let answer = self.obj.bind(py).call_method1("ask", (Space(*space),))?;
            if answer.is_none() {
                return Ok(None);
            }
            let mut batch = Vec::new();
            for item in answer.try_iter()? {
                batch.push(placement(space, item?.extract()?)?);
            }
            Ok(Some(batch))
        });
        match asked {
            Ok(Some(batch)) => Ask::Evaluate(batch),
            Ok(None) => Ask::Stop(Termination::Exhausted),
            Err(e) => self.failed(e),
        }
    }

    fn tell(&mut self, results: &[Told<'_>]) {
        let told = Python::attach(|py| -> PyResult<()> {
            let list = PyList::empty(py);
            for t in results {
                list.append((t.placement.indices().to_vec(), t.value()))?;
            }
            self.obj.bind(py).call_method1("tell", (list,))?;
            Ok(())
        });
        if let Err(e) = told {
            self.failure.set(e);
        }
    }
}
