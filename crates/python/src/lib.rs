//! quell from Python: the `quell` extension module (built by maturin as
//! `quell._quell`, re-exported by `python/quell/__init__.py`).
//!
//! It wraps the Rust crates and re-implements nothing:
//!
//! * [`control`]: `zoh`, `dlqr`, `dare` in python-control's conventions;
//! * [`study`]: `Study` (a config → `design`, `run`, `model`) and `run_study`;
//! * [`design`]: the `Design` and `Model` objects, NumPy arrays;
//! * [`strategy`] and [`criterion`]: plug-ins written in Python;
//! * [`watch`]: Ctrl-C and failed callbacks stop a search between batches;
//! * [`detach`]: Rust work runs with the GIL released, panics caught;
//! * [`arrays`] and [`matrices`]: NumPy / SciPy arrays in, NumPy arrays out;
//! * [`pyserde`]: results as Python objects, serde_json's data model, no JSON text;
//! * `error`: `QuellError`, `ConfigError` (`.path`), `RiccatiError`.

use pyo3::prelude::*;

pub mod arrays;
pub mod control;
pub mod criterion;
pub mod design;
pub mod detach;
mod error;
pub mod matrices;
pub mod pyserde;
pub mod strategy;
pub mod study;
pub mod watch;

pub use error::{ConfigError, QuellError, RiccatiError};

/// The native module. `gil_used`: Python plug-ins are called from rayon's
/// threads and rely on the GIL to run one at a time.
#[pymodule(gil_used = true)]
#[pyo3(name = "_quell")]
fn quell_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("QuellError", py.get_type::<QuellError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("RiccatiError", py.get_type::<RiccatiError>())?;
    m.add_function(wrap_pyfunction!(control::zoh, m)?)?;
    m.add_function(wrap_pyfunction!(control::dlqr, m)?)?;
    m.add_function(wrap_pyfunction!(control::dare, m)?)?;
    m.add_function(wrap_pyfunction!(study::run_study, m)?)?;
    m.add_class::<study::PyStudy>()?;
    m.add_class::<design::Design>()?;
    m.add_class::<design::Model>()?;
    m.add_class::<strategy::Space>()?;
    m.add_class::<criterion::CriterionInput>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
