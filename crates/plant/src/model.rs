//! The structural model a controller sees, whatever the plant kind.
//!
//! Every kind becomes a [`SecondOrderSystem`] in the coordinates the
//! controller sees — physical q for chains, general second-order plants and
//! unreduced FE models, modal η for beams and reduced FE models — plus the
//! map D from those coordinates to the displacements the criteria sum and
//! the figures plot (w = D q; D = I for a chain, Φ_w for a modal model).
//!
//! Builders: [`Model::physical`] (chains, second-order plants),
//! [`Beam::model`](crate::Beam::model) and [`fe::FeModelSpec`](crate::fe::FeModelSpec).

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use serde::{Deserialize, Serialize};

use crate::rigid::RigidBodySummary;
use crate::{ModalModel, Plant, PlantError, Result, SecondOrderSystem, StateSpace};

/// Most degrees of freedom a model may have in the controller's coordinates
/// (2000 states: a ZOH and a Riccati solve of that size take minutes per
/// placement already). A reduced FE model may have many more physical DOFs.
pub const MAX_DOF: usize = 1000;

/// The plant kinds, as results.json names them.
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
    /// `plant.plate`.
    Plate,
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

/// A plate's layout, for drawings.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateLayout {
    /// a (m), along x.
    pub length_x: f64,
    /// b (m), along y.
    pub length_y: f64,
    /// [nx, ny]: element (i, j) is location j·nx + i + 1.
    pub elements: [usize; 2],
    /// The edges x0, x1, y0, y1 as the config names them (`clamped`, …).
    pub edges: [String; 4],
    /// The node (j·(nx + 1) + i) of each displacement output.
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
    /// The plate's layout, for plates.
    pub plate: Option<PlateLayout>,
    /// The rigid-body modes found, and how many the model excludes.
    pub rigid_body: Option<RigidBodySummary>,
    /// The massless DOFs (1-based, the file's numbering) condensed out
    /// statically; empty when M is positive definite.
    pub condensed_dofs: Vec<usize>,
    /// What the reduction had to decide (a degenerate pair kept whole, …).
    pub warnings: Vec<String>,
}

/// What results.json says of the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSummary {
    /// `chain`, `second_order`, `beam`, `fe_model` or `plate`.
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
    /// Rigid-body modes found (frequency 0) and how many were excluded from
    /// the controlled model; absent for a structure held against rigid motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_body_modes: Option<RigidBodySummary>,
    /// With more than [`MAX_WRITTEN_OUTPUTS`] displacement outputs: the ones
    /// the trajectory CSVs carry (the criteria still use all of them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub written_outputs: Option<WrittenOutputs>,
    /// The DOFs (1-based) without mass that were condensed out statically
    /// (K̃ = K_mm − K_ms K_ss⁻¹ K_sm); absent when M is positive definite.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub condensed_dofs: Vec<usize>,
}

/// Most displacement outputs the trajectory CSVs and response figures carry.
pub const MAX_WRITTEN_OUTPUTS: usize = 64;

/// The displacement outputs written when there are more than
/// [`MAX_WRITTEN_OUTPUTS`]: those with the largest open-loop peak |w|.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WrittenOutputs {
    /// How many are written.
    pub count: usize,
    /// Of how many displacement outputs.
    pub of: usize,
    /// How they were chosen, in words.
    pub rule: String,
    /// Their labels, in output order.
    pub labels: Vec<String>,
}

/// A static point load: the structure at rest under it is an initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    /// Where: a beam's node (0 … E), else a DOF (1-based, a chain's mass).
    pub at: usize,
    /// The force (N).
    pub force: f64,
}

/// A model and, when a [`PointLoad`] was given, the static deflection under
/// it in the model's coordinates (q, or η = ΦᵀM K⁻¹f for a modal model).
#[derive(Debug, Clone)]
pub struct BuiltModel {
    /// The model.
    pub model: Model,
    /// The static deflection, one entry per coordinate.
    pub static_state: Option<Vec<f64>>,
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
            rigid_body_modes: self.rigid_body,
            written_outputs: None,
            condensed_dofs: self.condensed_dofs.clone(),
        }
    }

    /// A model in physical coordinates whose displacements are all its DOFs
    /// (labels `x1` …), its modes those of (K, M); with a `load` (at a
    /// 1-based DOF, a chain's mass) also the static deflection K⁻¹f.
    ///
    /// Errors: the load outside 1 … n (field `static_load.node`), K not
    /// positive definite under a load, the eigensolver failing.
    pub fn physical(
        kind: ModelKind,
        system: SecondOrderSystem,
        load: Option<PointLoad>,
    ) -> Result<BuiltModel> {
        let n = system.dof();
        let what = if kind == ModelKind::Chain {
            "mass"
        } else {
            "DOF"
        };
        let labels = (1..=n).map(|i| format!("x{i}")).collect();
        let static_state = match load {
            None => None,
            Some(l) => {
                let i = one_based("static_load.node", None, l.at, n, what)?;
                let mut f = Mat::zeros(n, 1);
                f[(i, 0)] = l.force;
                Some(static_solve(system.stiffness(), f)?)
            }
        };
        let displacement = Mat::identity(n, n);
        Ok(BuiltModel {
            model: Self::unreduced(kind, system, displacement, labels, n)?,
            static_state,
        })
    }

    /// A model in physical coordinates: its frequencies and modes from (K, M).
    pub(crate) fn unreduced(
        kind: ModelKind,
        system: SecondOrderSystem,
        displacement: Mat<f64>,
        displacement_labels: Vec<String>,
        dofs: usize,
    ) -> Result<Self> {
        let n = system.dof();
        let pairs = quell_linalg::eigh_generalized(system.stiffness(), system.mass(), n)
            .map_err(PlantError::Modes)?;
        let modes = pairs.vectors;
        let mode_displacements = &displacement * &modes;
        Ok(Self {
            kind,
            natural_frequencies_hz: pairs.values.iter().map(|&l| hz(l)).collect(),
            system,
            displacement,
            displacement_labels,
            dofs,
            modal: false,
            modes,
            mode_displacements,
            beam: None,
            plate: None,
            rigid_body: None,
            condensed_dofs: Vec::new(),
            warnings: Vec::new(),
        })
    }

    /// A reduced model: modal coordinates, modes the identity.
    pub(crate) fn reduced(
        kind: ModelKind,
        modal: ModalModel,
        labels: Vec<String>,
        dofs: usize,
    ) -> Self {
        let r = modal.omega.len();
        Self {
            kind,
            natural_frequencies_hz: modal
                .omega
                .iter()
                .map(|w| w / (2.0 * std::f64::consts::PI))
                .collect(),
            modes: Mat::identity(r, r),
            mode_displacements: modal.displacement.clone(),
            displacement: modal.displacement,
            displacement_labels: labels,
            system: modal.system,
            dofs,
            modal: true,
            beam: None,
            plate: None,
            rigid_body: None,
            condensed_dofs: Vec::new(),
            warnings: modal.warnings,
        }
    }
}

/// A model as a plant of `quell_design::Designer`: the state space of its
/// system (in the controller's coordinates) with C = [D 0].
impl Plant for Model {
    fn locations(&self) -> usize {
        self.system.locations()
    }

    /// C = [D 0]: the displacement outputs.
    fn state_space(&self, locations: &[usize]) -> crate::Result<StateSpace> {
        let mut ss = self.system.state_space(locations)?;
        ss.c = self.output();
        Ok(ss)
    }

    /// A beam's and a plate's inputs are their patches' voltages.
    fn input_unit(&self) -> &'static str {
        match self.kind {
            ModelKind::Beam | ModelKind::Plate => "V",
            _ => "N",
        }
    }
}

/// Refuses more than [`MAX_DOF`] degrees of freedom in the controller's
/// coordinates; `field` names the list or matrix that sets the size.
pub fn check_dofs(field: &'static str, dofs: usize) -> Result<()> {
    if dofs > MAX_DOF {
        return Err(PlantError::TooManyDofs {
            field,
            dofs,
            max: MAX_DOF,
        });
    }
    Ok(())
}

/// Checks the `modes` a reduction keeps: 1 … [`MAX_DOF`], and at most the
/// model's `dofs` when known.
pub fn check_mode_count(modes: usize, dofs: Option<usize>) -> Result<()> {
    let max = dofs.map_or(MAX_DOF, |n| MAX_DOF.min(n));
    if modes == 0 || modes > max {
        return Err(PlantError::ModeCount {
            field: "modes",
            max,
            dofs,
            got: modes,
        });
    }
    Ok(())
}

/// A 1-based `i` in 1 … n (entry `index` of `field` when a list), as 0-based.
pub(crate) fn one_based(
    field: &'static str,
    index: Option<usize>,
    i: usize,
    n: usize,
    what: &'static str,
) -> Result<usize> {
    if i == 0 || i > n {
        return Err(PlantError::NotIn {
            field,
            index,
            what,
            first: 1,
            last: n,
            got: i,
        });
    }
    Ok(i - 1)
}

/// f = √max(λ, 0) / 2π: a rigid-body mode's λ may come out a rounding below 0.
fn hz(lambda: f64) -> f64 {
    lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}

/// A static load on a K that is not positive definite: the dense and the
/// sparse solve refuse it alike.
pub(crate) fn not_held() -> PlantError {
    PlantError::NotHeld {
        field: "static_load",
    }
}

/// K⁻¹ f for dense symmetric K (positive definite: a structure held against rigid motion).
pub(crate) fn static_solve(k: MatRef<'_, f64>, f: Mat<f64>) -> Result<Vec<f64>> {
    let llt = k.llt(Side::Lower).map_err(|_| not_held())?;
    let w = llt.solve(&f);
    Ok((0..w.nrows()).map(|i| w[(i, 0)]).collect())
}

/// η = Φᵀ M w: a physical displacement in modal coordinates (exact when w
/// lies in the span of the kept modes, the least-squares fit in the M-norm otherwise).
pub(crate) fn project(shapes: &Mat<f64>, m: MatRef<'_, f64>, w: &[f64]) -> Vec<f64> {
    let w = Mat::from_fn(w.len(), 1, |i, _| w[i]);
    let eta = shapes.transpose() * (m * &w);
    (0..eta.nrows()).map(|i| eta[(i, 0)]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Chain;

    #[test]
    fn kind_serialises_as_results_json_names_it() {
        let names: Vec<String> = [
            ModelKind::Chain,
            ModelKind::SecondOrder,
            ModelKind::Beam,
            ModelKind::FeModel,
            ModelKind::Plate,
        ]
        .iter()
        .map(|k| serde_json::to_string(k).unwrap())
        .collect();
        assert_eq!(
            names,
            [
                "\"chain\"",
                "\"second_order\"",
                "\"beam\"",
                "\"fe_model\"",
                "\"plate\""
            ]
        );
    }

    #[test]
    fn physical_chain_outputs_every_mass_and_solves_the_static_load() {
        let system = Chain::paper().build().unwrap();
        let k = system.stiffness().to_owned();
        let built = Model::physical(
            ModelKind::Chain,
            system,
            Some(PointLoad { at: 2, force: 3.0 }),
        )
        .unwrap();
        let m = &built.model;
        assert_eq!(m.displacement_labels, ["x1", "x2"]);
        assert_eq!(m.displacement, Mat::<f64>::identity(2, 2));
        assert!(!m.modal);
        // K q = f, f = 3 on mass 2.
        let q = built.static_state.unwrap();
        for i in 0..2 {
            let kq = k[(i, 0)] * q[0] + k[(i, 1)] * q[1];
            let f = if i == 1 { 3.0 } else { 0.0 };
            assert!((kq - f).abs() < 1e-12, "row {i}: {kq}");
        }
        assert_eq!(m.summary().states, 4);
    }

    #[test]
    fn physical_load_outside_the_masses_names_the_field() {
        let system = Chain::paper().build().unwrap();
        let e = Model::physical(
            ModelKind::Chain,
            system,
            Some(PointLoad { at: 3, force: 1.0 }),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "static_load.node: must be a mass in 1 … 2, got 3"
        );
    }

    #[test]
    fn mode_and_dof_limits_name_the_field() {
        assert!(check_mode_count(MAX_DOF, None).is_ok());
        assert_eq!(
            check_mode_count(0, None).unwrap_err().to_string(),
            "modes: must be in 1 … 1000, got 0"
        );
        assert_eq!(
            check_mode_count(9, Some(8)).unwrap_err().to_string(),
            "modes: must be in 1 … 8 (the model has 8 DOFs), got 9"
        );
        assert_eq!(
            check_dofs("mass", MAX_DOF + 1).unwrap_err().to_string(),
            "mass: 1001 degrees of freedom; at most 1000 are supported"
        );
    }
}
