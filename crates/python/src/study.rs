//! `quell.Study` and `quell.run_study`: a study config (a dict or a JSON
//! file) → `quell_study::Study`, run detached from the interpreter, its
//! results.json as a dict, and the CLI's outputs with `out=`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use quell_cli::study::{load_file, write_outputs, InvalidConfig};
use quell_study::config::Matrices;
use quell_study::{Study, StudyResults};

use crate::criterion::PyCriterion;
use crate::design::{Design, Model};
use crate::detach::{detached, Failure};
use crate::error::{config_error, from_config, from_design, from_study, QuellError};
use crate::matrices;
use crate::strategy::PyStrategy;
use crate::watch::Watch;

/// A validated study: its plant, designer and search space, built once.
#[pyclass(module = "quell", name = "Study")]
pub struct PyStudy {
    /// Always `Some` between calls; taken only while a criterion is added.
    study: Option<Study>,
    /// The first exception of this study's Python criteria in a run.
    failure: Arc<Failure>,
}

/// The study of `config` (a dict, or a path to a JSON file) with the
/// `fe_model` matrices given as arrays, validated with the GIL released.
fn load(py: Python<'_>, config: &Bound<'_, PyAny>, matrices: Matrices) -> PyResult<Study> {
    if config.is_instance_of::<PyDict>() {
        let json = py.import("json")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("allow_nan", false)?;
        let text: String = json
            .call_method("dumps", (config,), Some(&kwargs))
            .map_err(|e| crate::error::value_error("config", e))?
            .extract()?;
        let text = matrices::name_arrays(text, &matrices);
        let built = detached(py, || {
            Ok(quell_study::config::parse(&text)
                .and_then(|c| Study::with_matrices(c, Path::new("."), &matrices)))
        })?;
        return built.map_err(|e| from_config(py, &e));
    }
    let path: PathBuf = py
        .import("os")?
        .call_method1("fspath", (config,))
        .and_then(|p| p.extract())
        .map_err(|_| {
            PyTypeError::new_err(
                "config: must be a dict or a path to a JSON file (str or os.PathLike)",
            )
        })?;
    let built = detached(py, || {
        Ok(if matrices.is_empty() {
            load_file(&path)
        } else {
            from_file_with(&path, matrices)
        })
    })?;
    built.map_err(|e| config_error(py, &e.path, e.message))
}

/// [`load_file`] with in-memory `fe_model` matrices.
fn from_file_with(path: &Path, matrices: Matrices) -> Result<Study, InvalidConfig> {
    let text = std::fs::read_to_string(path).map_err(|e| InvalidConfig {
        path: ".".into(),
        message: format!("cannot read config {}: {e}", path.display()),
    })?;
    let text = matrices::name_arrays(text, &matrices);
    quell_study::config::parse(&text)
        .and_then(|c| Study::with_matrices(c, &Study::folder_of(path), &matrices))
        .map_err(|e| InvalidConfig::of(path, e))
}

/// results.json of a finished run as a dict: the CLI's file, parsed, built
/// straight from the results' serialization (no JSON text in between).
fn to_dict<'py>(py: Python<'py>, results: &StudyResults) -> PyResult<Bound<'py, PyAny>> {
    crate::pyserde::to_python(py, results)
}

/// Runs `study` (with `strategy`, else the config's search), writes the
/// CLI's outputs to `out` if given, and returns results.json as a dict.
/// A Python exception raised by a callback or a signal handler (Ctrl-C)
/// is raised here, and then nothing is written.
fn run<'py>(
    py: Python<'py>,
    study: &Study,
    failure: &Failure,
    strategy: Option<&Bound<'py, PyAny>>,
    progress: bool,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let strategy = strategy.map(|s| PyStrategy::new(s, failure)).transpose()?;
    let ran = detached(py, || {
        let mut watch = Watch::new(study, progress, failure);
        let results = match strategy {
            Some(mut s) => study.run_with(&mut s, Some(&mut watch)),
            None => study.run(Some(&mut watch)),
        };
        watch.finish();
        Ok(results)
    })?;
    let mut results = failure.check(Ok(ran))?.map_err(|e| from_study(py, &e))?;
    if let Some(out) = out {
        detached(py, || {
            write_outputs(study, &mut results, &out, true)
                .map(|_| ())
                .map_err(|e| QuellError::new_err(e.to_string()))
        })?;
    }
    to_dict(py, &results)
}

impl PyStudy {
    fn study(&self) -> PyResult<&Study> {
        self.study
            .as_ref()
            .ok_or_else(|| QuellError::new_err("the study is being changed"))
    }
}

#[pymethods]
impl PyStudy {
    /// The study of `config` (a dict, or a path to a JSON file whose file
    /// names are relative to its folder); `mass`, `stiffness`, `influence`
    /// and `damping` give an `fe_model` plant's matrices as NumPy arrays or
    /// `scipy.sparse` matrices instead of Matrix Market files.
    #[new]
    #[pyo3(signature = (config, *, mass=None, stiffness=None, influence=None, damping=None))]
    fn new(
        py: Python<'_>,
        config: &Bound<'_, PyAny>,
        mass: Option<&Bound<'_, PyAny>>,
        stiffness: Option<&Bound<'_, PyAny>>,
        influence: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let given = [
            ("mass", mass),
            ("stiffness", stiffness),
            ("influence", influence),
            ("damping", damping),
        ];
        let matrices = matrices::from_arrays(py, &given)?;
        Ok(Self {
            study: Some(load(py, config, matrices)?),
            failure: Arc::new(Failure::default()),
        })
    }

    /// Designs and scores one placement (1-based locations, any order).
    fn design(&self, py: Python<'_>, locations: Vec<usize>) -> PyResult<Design> {
        let study = self.study()?;
        let d = detached(py, || Ok(study.design(&locations)))?;
        let d = self.failure.check(Ok(d))?.map_err(|e| from_design(&e))?;
        Ok(Design::new(py, &d))
    }

    /// Runs the search — the config's, or `strategy` (an object with
    /// `ask(space)` and `tell(results)`) — and returns results.json as a
    /// dict; with `out`, writes what `quell study --out` writes.
    #[pyo3(signature = (strategy=None, *, out=None, progress=false))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        strategy: Option<&Bound<'py, PyAny>>,
        out: Option<PathBuf>,
        progress: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        run(py, self.study()?, &self.failure, strategy, progress, out)
    }

    /// Adds a criterion `fn(design) -> float` (`design`: a
    /// `CriterionInput`), reported under each placement's `criteria` by
    /// `name`; with `rank=True` it ranks the placements instead of the
    /// config's `criterion`.
    #[pyo3(signature = (name, r#fn, sense="minimise", *, rank=false))]
    fn add_criterion(
        &mut self,
        name: String,
        r#fn: &Bound<'_, PyAny>,
        sense: &str,
        rank: bool,
    ) -> PyResult<()> {
        let criterion = Box::new(PyCriterion::new(
            name,
            r#fn,
            sense,
            Arc::clone(&self.failure),
        )?);
        let study = self
            .study
            .take()
            .ok_or_else(|| QuellError::new_err("the study is being changed"))?;
        self.study = Some(if rank {
            study.with_criterion(criterion)
        } else {
            study.with_extra_criterion(criterion)
        });
        Ok(())
    }

    /// The model: natural frequencies, mode shapes, modal input, M, C, K.
    #[getter]
    fn model(&self, py: Python<'_>) -> PyResult<Model> {
        Ok(Model::new(py, self.study()?.model()))
    }

    /// The candidate locations (1-based), in the config's order: index i of
    /// a strategy's placement is location `candidates[i]`.
    #[getter]
    fn candidates(&self) -> PyResult<Vec<usize>> {
        Ok(self.study()?.validated().candidates.clone())
    }

    /// The name of the criterion that ranks the placements.
    #[getter]
    fn criterion(&self) -> PyResult<String> {
        Ok(self.study()?.criterion().name().to_string())
    }

    fn __repr__(&self) -> PyResult<String> {
        let s = self.study()?;
        Ok(format!(
            "Study(criterion={:?}, candidates={}, count={})",
            s.criterion().name(),
            s.space().candidates(),
            s.space().count()
        ))
    }
}

/// Runs the study of `config` (a dict or a path) and returns results.json
/// as a dict; with `out`, writes what `quell study --out` writes.
#[pyfunction]
#[pyo3(signature = (config, out=None, progress=false))]
pub fn run_study<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let study = load(py, config, Matrices::new())?;
    run(py, &study, &Failure::default(), None, progress, out)
}
