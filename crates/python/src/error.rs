//! The module's exceptions and the one mapping of every Rust error to them.
//!
//! `QuellError` is the base of everything quell raises itself;
//! `ConfigError` (a config that cannot be used) carries `.path`, the JSON
//! path, and the CLI's message; `RiccatiError` is a design the Riccati
//! solver refused (not stabilisable, no convergence, an uncertified
//! solution). Bad arguments (shape, non-finite entries, weights that are not
//! symmetric or definite) are `ValueError`s naming the argument.

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;

use quell_design::DesignError;
use quell_lqr::LqrError;
use quell_study::{ConfigError as StudyConfigError, StudyError};

pyo3::create_exception!(
    quell,
    QuellError,
    PyException,
    "Base of the errors quell raises."
);
pyo3::create_exception!(
    quell,
    ConfigError,
    QuellError,
    "A study config that cannot be used; `.path` is the JSON path of the offending value."
);
pyo3::create_exception!(
    quell,
    RiccatiError,
    QuellError,
    "The Riccati equation has no certified solution: (A, B) not stabilisable, no convergence."
);

/// A `ConfigError` with `.path` and `message` (the CLI's text).
pub fn config_error(py: Python<'_>, path: &str, message: String) -> PyErr {
    let err = ConfigError::new_err(message);
    // Setting an attribute on a fresh exception instance cannot fail short of
    // running out of memory; the error would then be that one.
    if let Err(e) = err.value(py).setattr("path", path) {
        return e;
    }
    err
}

/// A config error of a config given as a dict (no file to name).
pub fn from_config(py: Python<'_>, e: &StudyConfigError) -> PyErr {
    config_error(py, &e.path, e.to_string())
}

/// A `ValueError` naming the argument.
pub fn value_error(argument: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{argument}: {message}"))
}

/// An error of `zoh`, `dlqr` or `dare`: weights that are not symmetric or
/// definite are the caller's arguments (`ValueError` naming them); a solver
/// failure is a `RiccatiError`.
pub fn from_lqr(e: &LqrError) -> PyErr {
    match e {
        LqrError::NotSymmetric { what, .. } | LqrError::NotDefinite { what, .. } => {
            value_error(&what.to_lowercase(), e)
        }
        LqrError::Shape { what, .. } | LqrError::NonFinite { what } => {
            value_error(&what.to_lowercase(), e)
        }
        _ => RiccatiError::new_err(e.to_string()),
    }
}

/// A placement that could not be designed.
pub fn from_design(e: &DesignError) -> PyErr {
    match e {
        DesignError::Lqr(lqr) => from_lqr(lqr),
        DesignError::Plant(_) => value_error("locations", e),
        DesignError::Invalid { field, .. } => value_error(field, e),
        _ => QuellError::new_err(e.to_string()),
    }
}

/// A study run that failed.
pub fn from_study(py: Python<'_>, e: &StudyError) -> PyErr {
    match e {
        StudyError::Config(c) => from_config(py, c),
        _ => QuellError::new_err(e.to_string()),
    }
}

/// Rust code that panicked (a bug): an exception, never a crash.
pub fn from_panic(payload: &(dyn std::any::Any + Send)) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown cause".into());
    QuellError::new_err(format!("internal error (a bug in quell): {what}"))
}
