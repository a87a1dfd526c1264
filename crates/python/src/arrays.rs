//! NumPy and SciPy arrays in, NumPy arrays out.
//!
//! Every array argument goes through [`matrix`] (or [`sparse`]): converted
//! by `numpy.asarray(…, dtype=float64)` (lists and integer arrays are
//! accepted), then checked for its dimensions and finite entries; a
//! `ValueError` names the argument. `scipy.sparse` matrices and arrays of
//! any format are read through `.tocoo()` — their stored entries only,
//! never densified.

use faer::Mat;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

use crate::error::value_error;

/// `numpy.asarray(obj, dtype=float64)`, with the argument named if that fails.
fn as_float_array<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let f64_type = np.getattr("float64")?;
    np.call_method1("asarray", (obj, f64_type))
        .map_err(|e| value_error(name, format!("not an array of numbers ({e})")))
}

/// A 2-D array argument (a scalar is taken as 1×1), checked finite.
pub fn matrix(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Mat<f64>> {
    let arr = as_float_array(py, name, obj)?;
    let arr = match arr.getattr("ndim")?.extract::<usize>()? {
        0 => py.import("numpy")?.call_method1("atleast_2d", (arr,))?,
        2 => arr,
        d => {
            let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
            return Err(value_error(
                name,
                format!("must be a 2-D array, got {d} dimensions (shape {shape:?})"),
            ));
        }
    };
    let arr = arr.cast_into::<PyArray2<f64>>()?;
    let view = arr.readonly();
    let view = view.as_array();
    let (rows, cols) = view.dim();
    let m = Mat::from_fn(rows, cols, |i, j| view[[i, j]]);
    check_finite(name, &m)?;
    Ok(m)
}

/// A 1-D array argument of finite numbers.
pub fn vector(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let arr = as_float_array(py, name, obj)?;
    let d: usize = arr.getattr("ndim")?.extract()?;
    if d != 1 {
        return Err(value_error(
            name,
            format!("must be a 1-D array, got {d} dimensions"),
        ));
    }
    let arr = arr.cast_into::<PyArray1<f64>>()?;
    let v = arr.readonly().as_array().to_vec();
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(value_error(
            name,
            format!("entry {k} is not finite ({})", v[k]),
        ));
    }
    Ok(v)
}

fn check_finite(name: &str, m: &Mat<f64>) -> PyResult<()> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            let x = m[(i, j)];
            if !x.is_finite() {
                return Err(value_error(
                    name,
                    format!("entry ({i}, {j}) is not finite ({x})"),
                ));
            }
        }
    }
    Ok(())
}

/// Checks that `m` is `rows × cols` (`None`: any).
pub fn check_shape(
    name: &str,
    m: &Mat<f64>,
    rows: Option<usize>,
    cols: Option<usize>,
) -> PyResult<()> {
    let ok = rows.is_none_or(|r| r == m.nrows()) && cols.is_none_or(|c| c == m.ncols());
    if ok {
        return Ok(());
    }
    let want = |d: Option<usize>| d.map_or_else(|| "any".to_string(), |d| d.to_string());
    Err(value_error(
        name,
        format!(
            "must be {}×{}, got {}×{}",
            want(rows),
            want(cols),
            m.nrows(),
            m.ncols()
        ),
    ))
}

/// A matrix given dense or sparse, as its stored entries: what an
/// `fe_model`'s M, K, F, C are read into.
pub struct Entries {
    /// Rows.
    pub nrows: usize,
    /// Columns.
    pub ncols: usize,
    /// (row, column, value), 0-based, as stored (duplicates are summed downstream).
    pub entries: Vec<(usize, usize, f64)>,
}

/// A dense array or any `scipy.sparse` matrix or array (anything with
/// `.tocoo()`), as its entries; a sparse one is never densified.
pub fn sparse(py: Python<'_>, name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Entries> {
    if !obj.hasattr("tocoo")? {
        let m = matrix(py, name, obj)?;
        let mut entries = Vec::new();
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                if m[(i, j)] != 0.0 {
                    entries.push((i, j, m[(i, j)]));
                }
            }
        }
        return Ok(Entries {
            nrows: m.nrows(),
            ncols: m.ncols(),
            entries,
        });
    }
    let coo = obj
        .call_method0("tocoo")
        .map_err(|e| value_error(name, format!(".tocoo() failed: {e}")))?;
    let (nrows, ncols): (usize, usize) = coo.getattr("shape")?.extract()?;
    let index = |attr: &str| -> PyResult<Vec<usize>> {
        let np = py.import("numpy")?;
        let a = np.call_method1("asarray", (coo.getattr(attr)?, np.getattr("int64")?))?;
        let a = a.cast_into::<PyArray1<i64>>()?;
        let v = a.readonly().as_array().to_vec();
        v.into_iter()
            .map(|x| {
                usize::try_from(x)
                    .map_err(|_| value_error(name, format!("negative {attr} index {x}")))
            })
            .collect()
    };
    let (rows, cols) = (index("row")?, index("col")?);
    let data = vector(py, name, &coo.getattr("data")?)?;
    if rows.len() != data.len() || cols.len() != data.len() {
        return Err(value_error(name, "row, col and data lengths differ"));
    }
    let mut entries = Vec::with_capacity(data.len());
    for ((i, j), x) in rows.into_iter().zip(cols).zip(data) {
        if i >= nrows || j >= ncols {
            return Err(value_error(
                name,
                format!("entry ({i}, {j}) lies outside its {nrows}×{ncols} shape"),
            ));
        }
        entries.push((i, j, x));
    }
    Ok(Entries {
        nrows,
        ncols,
        entries,
    })
}

/// A faer matrix as a new NumPy array.
pub fn to_numpy<'py>(py: Python<'py>, m: faer::MatRef<'_, f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A slice as a new 1-D NumPy array.
pub fn to_numpy_1d<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}
