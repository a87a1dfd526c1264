//! The control toolbox calls in python-control's conventions: `zoh`,
//! `dlqr`, `dare`, on NumPy arrays, the GIL released while they run.

use faer::Mat;
use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::prelude::*;

use quell_lqr::DareOptions;

use crate::arrays::{check_shape, matrix, to_numpy};
use crate::detach::detached;
use crate::error::{from_lqr, value_error, QuellError};

/// A real matrix returned to Python.
type Matrix<'py> = Bound<'py, PyArray2<f64>>;

/// A, B, Q, R of a DARE, each checked against A's n and B's m.
struct Problem {
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
}

impl Problem {
    fn new(
        py: Python<'_>,
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
        r: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let a = matrix(py, "a", a)?;
        let n = a.nrows();
        check_shape("a", &a, Some(n), Some(n))?;
        let b = matrix(py, "b", b)?;
        check_shape("b", &b, Some(n), None)?;
        let m = b.ncols();
        let q = matrix(py, "q", q)?;
        check_shape("q", &q, Some(n), Some(n))?;
        let r = matrix(py, "r", r)?;
        check_shape("r", &r, Some(m), Some(m))?;
        Ok(Self { a, b, q, r })
    }
}

/// Zero-order hold of ẋ = A x + B u at `dt`: `(ad, bd)`, ad = e^{A dt},
/// bd = ∫₀^dt e^{A s} ds B (python-control's `c2d(sys, dt, 'zoh')`).
#[pyfunction]
pub fn zoh<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    dt: f64,
) -> PyResult<(Matrix<'py>, Matrix<'py>)> {
    let a = matrix(py, "a", a)?;
    let n = a.nrows();
    check_shape("a", &a, Some(n), Some(n))?;
    let b = matrix(py, "b", b)?;
    check_shape("b", &b, Some(n), None)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(value_error(
            "dt",
            format!("must be finite and > 0, got {dt}"),
        ));
    }
    let (ad, bd) = detached(py, || {
        quell_linalg::zoh(a.as_ref(), b.as_ref(), dt)
            .map_err(|e| QuellError::new_err(format!("zoh: {e}")))
    })?;
    Ok((to_numpy(py, ad.as_ref()), to_numpy(py, bd.as_ref())))
}

/// Discrete LQR: `(K, S, E)` — the gain (u = −K x), the Riccati solution
/// and the closed-loop eigenvalues, python-control's `dlqr(A, B, Q, R)`.
#[pyfunction]
pub fn dlqr<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<(Matrix<'py>, Matrix<'py>, Bound<'py, PyArray1<Complex64>>)> {
    let p = Problem::new(py, a, b, q, r)?;
    let (lqr, eig) = detached(py, || {
        quell_lqr::dlqr_eigenvalues(
            p.a.as_ref(),
            p.b.as_ref(),
            p.q.as_ref(),
            p.r.as_ref(),
            &DareOptions::default(),
        )
        .map_err(|e| from_lqr(&e))
    })?;
    let eig = eig
        .into_iter()
        .map(|(re, im)| Complex64::new(re, im))
        .collect();
    Ok((
        to_numpy(py, lqr.k.as_ref()),
        to_numpy(py, lqr.p.as_ref()),
        PyArray1::from_vec(py, eig),
    ))
}

/// The stabilising solution X of the discrete algebraic Riccati equation
/// AᵀXA − X − AᵀXB (R + BᵀXB)⁻¹ BᵀXA + Q = 0 (SciPy's `solve_discrete_are`).
#[pyfunction]
pub fn dare<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<Matrix<'py>> {
    let p = Problem::new(py, a, b, q, r)?;
    let sol = detached(py, || {
        quell_lqr::dare(
            p.a.as_ref(),
            p.b.as_ref(),
            p.q.as_ref(),
            p.r.as_ref(),
            &DareOptions::default(),
        )
        .map_err(|e| from_lqr(&e))
    })?;
    Ok(to_numpy(py, sol.p.as_ref()))
}
