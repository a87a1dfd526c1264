//! An `fe_model`'s M, K, F, C from NumPy arrays or `scipy.sparse` matrices:
//! their stored entries as the in-memory Matrix Market values the study
//! reads instead of files ([`quell_study::config::Matrices`]), so they get
//! every check a file gets, with the entry number as the "line".

use std::path::PathBuf;

use pyo3::prelude::*;

use quell_mtx::{Entry, Field, Format, MatrixMarket, Symmetry};
use quell_study::config::Matrices;

use crate::arrays::sparse;

/// The arrays given, by field; `None`s are left to the config's files.
pub fn from_arrays(
    py: Python<'_>,
    given: &[(&str, Option<&Bound<'_, PyAny>>)],
) -> PyResult<Matrices> {
    let mut out = Matrices::new();
    for (field, obj) in given {
        let Some(obj) = obj else { continue };
        let e = sparse(py, field, obj)?;
        let entries = e
            .entries
            .into_iter()
            .enumerate()
            .map(|(k, (row, col, value))| Entry {
                row,
                col,
                value,
                line: k + 1,
            })
            .collect();
        out.insert(
            field.to_string(),
            MatrixMarket {
                nrows: e.nrows,
                ncols: e.ncols,
                format: Format::Coordinate,
                field: Field::Real,
                symmetry: Symmetry::General,
                entries,
                path: PathBuf::from(format!("<{field} array>")),
            },
        );
    }
    Ok(out)
}

/// The config's JSON text with a placeholder file name for each array
/// given whose field the config's `plant.fe_model` leaves out (the schema
/// requires a name); anything else, and any text that is not a JSON object
/// with an `fe_model`, is returned unchanged for the config's own errors.
pub fn name_arrays(text: String, matrices: &Matrices) -> String {
    if matrices.is_empty() {
        return text;
    }
    let Ok(mut value) = serde_json::from_str::<serde_json::Value>(&text) else {
        return text;
    };
    let Some(fe) = value
        .get_mut("plant")
        .and_then(|p| p.get_mut("fe_model"))
        .and_then(|f| f.as_object_mut())
    else {
        return text;
    };
    for field in matrices.keys() {
        fe.entry(field.clone())
            .or_insert_with(|| serde_json::Value::String(format!("<{field} array>")));
    }
    value.to_string()
}
