//! Running Rust work detached from the interpreter, and the first Python
//! exception of the callbacks it makes.
//!
//! [`detached`] releases the GIL (`Python::detach`) so that rayon's threads
//! run while Python threads go on, and catches a panic as a `QuellError`.
//! Python callbacks (plug-in strategies and criteria) attach again for the
//! call; an exception they raise cannot travel through the Rust traits they
//! implement, so it waits in a [`Failure`] and is raised when the run
//! returns.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Mutex;

use pyo3::prelude::*;

use crate::error::from_panic;

/// Runs `f` with the GIL released; a panic inside it is a `QuellError`.
pub fn detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce() -> PyResult<T> + Send,
    T: Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .unwrap_or_else(|payload| Err(from_panic(payload.as_ref())))
}

/// The first exception a Python callback raised during a run.
#[derive(Default)]
pub struct Failure(Mutex<Option<PyErr>>);

impl Failure {
    /// Keeps `e` unless an earlier exception is kept already.
    pub fn set(&self, e: PyErr) {
        let mut slot = self.0.lock().unwrap_or_else(|p| p.into_inner());
        if slot.is_none() {
            *slot = Some(e);
        }
    }

    /// Whether a callback has failed.
    pub fn is_set(&self) -> bool {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).is_some()
    }

    /// The kept exception, leaving none.
    pub fn take(&self) -> Option<PyErr> {
        self.0.lock().unwrap_or_else(|p| p.into_inner()).take()
    }

    /// `result`, unless a callback failed meanwhile: then its exception.
    pub fn check<T>(&self, result: PyResult<T>) -> PyResult<T> {
        match self.take() {
            Some(e) => Err(e),
            None => result,
        }
    }
}
