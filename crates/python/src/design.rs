//! What `Study.design` and `Study.model` return: one placement's design and
//! the study's model, their matrices as NumPy arrays (copies).

use std::collections::BTreeMap;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use quell_design::PlacementDesign;
use quell_study::Model as StudyModel;

use crate::arrays::{to_numpy, to_numpy_1d};

/// One placement's design: its discrete model, the LQR solution and its costs.
#[pyclass(module = "quell", name = "Design", frozen)]
pub struct Design {
    /// The actuator locations (1-based, ascending): input j is `locations[j]`.
    #[pyo3(get)]
    locations: Vec<usize>,
    /// A of the zero-order hold x(k+1) = A x(k) + B u(k).
    #[pyo3(get)]
    a: Py<PyArray2<f64>>,
    /// B: the placement's columns.
    #[pyo3(get)]
    b: Py<PyArray2<f64>>,
    /// C: the displacement outputs y = C x.
    #[pyo3(get)]
    c: Py<PyArray2<f64>>,
    /// The sample time (s).
    #[pyo3(get)]
    dt: f64,
    /// The gain K, u = −K x.
    #[pyo3(get)]
    k: Py<PyArray2<f64>>,
    /// The Riccati solution P.
    #[pyo3(get)]
    p: Py<PyArray2<f64>>,
    /// The closed loop A − BK.
    #[pyo3(get)]
    closed_loop: Py<PyArray2<f64>>,
    /// The ranking criterion's J.
    #[pyo3(get)]
    cost: f64,
    /// ρ(A − BK).
    #[pyo3(get)]
    spectral_radius: f64,
    /// The relative residual of the Riccati solution.
    #[pyo3(get)]
    riccati_residual: f64,
    /// The other criteria by name (`None` where one has no value).
    #[pyo3(get)]
    criteria: BTreeMap<String, Option<f64>>,
}

impl Design {
    /// The arrays of `d`, copied.
    pub fn new(py: Python<'_>, d: &PlacementDesign) -> Self {
        let arr = |m: &faer::Mat<f64>| to_numpy(py, m.as_ref()).unbind();
        Self {
            locations: d.locations.clone(),
            a: arr(&d.discrete.a),
            b: arr(&d.discrete.b),
            c: arr(&d.discrete.c),
            dt: d.discrete.dt,
            k: arr(&d.lqr.k),
            p: arr(&d.lqr.p),
            closed_loop: arr(&d.lqr.closed_loop),
            cost: d.cost,
            spectral_radius: d.lqr.spectral_radius,
            riccati_residual: d.lqr.residual,
            criteria: d.criteria.iter().cloned().collect(),
        }
    }
}

#[pymethods]
impl Design {
    fn __repr__(&self) -> String {
        format!(
            "Design(locations={:?}, cost={}, spectral_radius={})",
            self.locations, self.cost, self.spectral_radius
        )
    }
}

/// A study's model M q̈ + C q̇ + K q = F u in the controller's coordinates
/// (modal for reduced beams and FE models), with its modes.
#[pyclass(module = "quell", name = "Model", frozen)]
pub struct Model {
    /// `chain`, `second_order`, `beam` or `fe_model`.
    #[pyo3(get)]
    kind: String,
    /// Degrees of freedom of the structure before any reduction.
    #[pyo3(get)]
    dofs: usize,
    /// Whether the coordinates are modal.
    #[pyo3(get)]
    modal: bool,
    /// Undamped natural frequencies (Hz), ascending.
    #[pyo3(get)]
    natural_frequencies_hz: Py<PyArray1<f64>>,
    /// Mass-normalised mode shapes in the model's coordinates (coordinates × modes).
    #[pyo3(get)]
    modes: Py<PyArray2<f64>>,
    /// The mode shapes on the displacement outputs (outputs × modes).
    #[pyo3(get)]
    mode_displacements: Py<PyArray2<f64>>,
    /// F (coordinates × locations): the modal input ΦᵀF of a modal model.
    #[pyo3(get)]
    modal_input: Py<PyArray2<f64>>,
    /// M.
    #[pyo3(get)]
    mass: Py<PyArray2<f64>>,
    /// C.
    #[pyo3(get)]
    damping: Py<PyArray2<f64>>,
    /// K.
    #[pyo3(get)]
    stiffness: Py<PyArray2<f64>>,
    /// D (outputs × coordinates): the displacements are w = D q.
    #[pyo3(get)]
    displacement: Py<PyArray2<f64>>,
    /// One label per displacement output.
    #[pyo3(get)]
    displacement_labels: Vec<String>,
    /// What the model reduction had to decide.
    #[pyo3(get)]
    warnings: Vec<String>,
}

impl Model {
    /// The arrays of `m`, copied.
    pub fn new(py: Python<'_>, m: &StudyModel) -> Self {
        let arr = |x: faer::MatRef<'_, f64>| to_numpy(py, x).unbind();
        let kind = serde_json::to_value(m.kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        Self {
            kind,
            dofs: m.dofs,
            modal: m.modal,
            natural_frequencies_hz: to_numpy_1d(py, &m.natural_frequencies_hz).unbind(),
            modes: arr(m.modes.as_ref()),
            mode_displacements: arr(m.mode_displacements.as_ref()),
            modal_input: arr(m.system.influence()),
            mass: arr(m.system.mass()),
            damping: arr(m.system.damping()),
            stiffness: arr(m.system.stiffness()),
            displacement: arr(m.displacement.as_ref()),
            displacement_labels: m.displacement_labels.clone(),
            warnings: m.warnings.clone(),
        }
    }
}

#[pymethods]
impl Model {
    fn __repr__(&self) -> String {
        format!(
            "Model(kind={:?}, dofs={}, modal={})",
            self.kind, self.dofs, self.modal
        )
    }
}
