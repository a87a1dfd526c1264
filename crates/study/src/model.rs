//! The structural model a study controls, whatever the config's plant kind.
//!
//! Every kind becomes a [`SecondOrderSystem`] in the coordinates the
//! controller sees — physical q for chains, general second-order plants and
//! unreduced FE models, modal η for beams and reduced FE models — plus the
//! map D from those coordinates to the displacements the criteria sum and
//! the figures plot (w = D q; D = I for a chain, Φ_w for a modal model).

use faer::Mat;
use quell_plant::{Plant, SecondOrderSystem, StateSpace};
use serde::{Deserialize, Serialize};

/// The config's plant kinds, as results.json names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// `plant.chain`.
    Chain,
    /// `plant.second_order`.
    SecondOrder,
    /// `plant.beam`.
    Beam,
    /// `plant.fe_model`.
    FeModel,
}

/// A beam's layout, for drawings.
#[derive(Debug, Clone, PartialEq)]
pub struct BeamLayout {
    /// L (m).
    pub length: f64,
    /// x of nodes 0 … E (m); element e spans nodes e−1 and e.
    pub node_positions: Vec<f64>,
    /// The supports at x = 0 and x = L, e.g. `clamped-free`.
    pub supports: String,
    /// The node of each displacement output (the nodes no support holds).
    pub displacement_nodes: Vec<usize>,
}

/// The model of a study.
#[derive(Debug, Clone)]
pub struct Model {
    /// Which config kind it came from.
    pub kind: ModelKind,
    /// M q̈ + C q̇ + K q = F u in the controller's coordinates (modal for reduced models).
    pub system: SecondOrderSystem,
    /// D (outputs × coordinates): the displacements are w = D q.
    pub displacement: Mat<f64>,
    /// One label per displacement output, e.g. `x1` or `w(node 3)`.
    pub displacement_labels: Vec<String>,
    /// Degrees of freedom of the structure before any reduction (free DOFs).
    pub dofs: usize,
    /// Whether the coordinates are modal (η of a reduced model) rather than physical.
    pub modal: bool,
    /// The undamped natural frequencies (Hz) of the model's coordinates, ascending.
    pub natural_frequencies_hz: Vec<f64>,
    /// Mode shapes in the model's coordinates (coordinates × modes), mass-normalised;
    /// the identity for modal models.
    pub modes: Mat<f64>,
    /// Mode shapes on the displacement outputs, D·modes (outputs × modes).
    pub mode_displacements: Mat<f64>,
    /// The beam's layout, for beams.
    pub beam: Option<BeamLayout>,
    /// What the reduction had to decide (a degenerate pair kept whole, …).
    pub warnings: Vec<String>,
}

/// What results.json says of the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSummary {
    /// `chain`, `second_order`, `beam` or `fe_model`.
    pub kind: ModelKind,
    /// Degrees of freedom of the structure (before reduction).
    pub dofs: usize,
    /// States of the controlled model, 2 × coordinates.
    pub states: usize,
    /// Undamped natural frequencies (Hz) of the kept modes (all modes of (K, M) when unreduced).
    pub natural_frequencies_hz: Vec<f64>,
    /// Warnings of the model reduction.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

impl Model {
    /// Coordinates (DOFs of the controlled model) n; states are 2n.
    pub fn coordinates(&self) -> usize {
        self.system.dof()
    }

    /// States 2n.
    pub fn states(&self) -> usize {
        self.system.states()
    }

    /// C = [D 0] (outputs × 2n): the displacement outputs of the state x = [q; q̇].
    pub fn output(&self) -> Mat<f64> {
        let n = self.coordinates();
        let d = &self.displacement;
        Mat::from_fn(d.nrows(), 2 * n, |i, j| if j < n { d[(i, j)] } else { 0.0 })
    }

    /// Q = blkdiag(K, M): xᵀQx is twice the mechanical energy
    /// (blkdiag(Ω², I) in modal coordinates).
    pub fn energy_weight(&self) -> Mat<f64> {
        let n = self.coordinates();
        let (k, m) = (self.system.stiffness(), self.system.mass());
        Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => k[(i, j)],
            (false, false) => m[(i - n, j - n)],
            _ => 0.0,
        })
    }

    /// The summary for results.json.
    pub fn summary(&self) -> ModelSummary {
        ModelSummary {
            kind: self.kind,
            dofs: self.dofs,
            states: self.states(),
            natural_frequencies_hz: self.natural_frequencies_hz.clone(),
            warnings: self.warnings.clone(),
        }
    }
}

/// A study's model as a plant of `quell_design::Designer`: the state space
/// of its system (in the controller's coordinates) with C = [D 0]; a beam's
/// inputs are its patches' voltages.
impl Plant for Model {
    fn locations(&self) -> usize {
        self.system.locations()
    }

    fn state_space(&self, locations: &[usize]) -> quell_plant::Result<StateSpace> {
        let mut ss = self.system.state_space(locations)?;
        ss.c = self.output();
        Ok(ss)
    }

    fn input_unit(&self) -> &'static str {
        match self.kind {
            ModelKind::Beam => "V",
            _ => "N",
        }
    }
}
