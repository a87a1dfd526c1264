//! From `plant` to the [`Model`]: each kind's config mapped to its builder in
//! quell-plant, with the JSON path (or the file and line) in every error.

use std::path::Path;

use faer::sparse::SparseColMat;
use faer::Mat;
use quell_plant::fe::{FeDamping, FeModelSpec, MassMatrix};
use quell_plant::{
    check_dofs, check_mode_count, Beam, Chain, ModalDamping, Patch, PlantError, Plate, PlatePatch,
    PointLoad, SecondOrderSystem, Supports,
};

use super::path::plant_field;
use super::schema::{
    BeamConfig, ChainConfig, DampingRatio, FeModelConfig, InitialState, PlantConfig, PlateConfig,
    SecondOrderConfig, StaticLoad,
};
use super::Matrices;
use crate::model::{Model, ModelKind};
use crate::ConfigError;

pub use quell_plant::fe::{DENSE_EIGEN_LIMIT, MAX_FE_DOF};
pub use quell_plant::MAX_DOF;

/// A model and, when the initial state asked for one, the static deflection
/// under that load in the model's coordinates.
pub(crate) use quell_plant::BuiltModel as Built;

impl PlantConfig {
    /// Builds the model; relative file names are taken from `base` (the
    /// config file's folder). Errors carry the JSON path.
    pub fn build(&self, base: &Path) -> Result<Model, ConfigError> {
        Ok(self.build_with(base, &Matrices::new(), None)?.model)
    }

    /// The model with an `fe_model`'s matrices taken from `matrices` where
    /// given, from the files the config names otherwise.
    pub(crate) fn build_with(
        &self,
        base: &Path,
        matrices: &Matrices,
        load: Option<&StaticLoad>,
    ) -> Result<Built, ConfigError> {
        self.build_as(base, matrices, load, Role::Controlled)
    }

    /// [`Self::build_with`] for the model `role` says: the controlled
    /// model keeps at most [`MAX_DOF`] coordinates, a spillover
    /// validation's may be every mode of an FE model up to
    /// [`MAX_ALL_MODES`](quell_plant::fe::MAX_ALL_MODES) DOFs.
    pub(crate) fn build_as(
        &self,
        base: &Path,
        matrices: &Matrices,
        load: Option<&StaticLoad>,
        role: Role,
    ) -> Result<Built, ConfigError> {
        let load = load.map(|l| PointLoad {
            at: l.node,
            force: l.force,
        });
        match self {
            PlantConfig::Chain(c) => chain(c, load),
            PlantConfig::SecondOrder(s) => second_order(s, load),
            PlantConfig::Beam(b) => beam(b, load),
            PlantConfig::FeModel(f) => fe_model(f, base, matrices, load, role),
            PlantConfig::Plate(p) => plate(p, load),
        }
    }
}

/// Which model of a study a plant config builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    /// The model the controller is designed on.
    Controlled,
    /// A spillover validation's model with more modes.
    Validation,
}

fn chain(c: &ChainConfig, load: Option<PointLoad>) -> Result<Built, ConfigError> {
    let base = "plant.chain";
    // Checked before anything n×n is allocated.
    check_dofs("masses", c.masses.len()).map_err(|e| plant_error(base, e))?;
    let chain = Chain {
        masses: c.masses.clone(),
        stiffness: c.stiffness.clone(),
        damping: c.damping.clone(),
    };
    let system = chain.build().map_err(|e| plant_error(base, e))?;
    physical(ModelKind::Chain, system, load)
}

fn second_order(s: &SecondOrderConfig, load: Option<PointLoad>) -> Result<Built, ConfigError> {
    let base = "plant.second_order";
    let n = s.mass.len();
    check_dofs("mass", n).map_err(|e| plant_error(base, e))?;
    let mass = matrix(&format!("{base}.mass"), &s.mass, n, n)?;
    let damping = matrix(&format!("{base}.damping"), &s.damping, n, n)?;
    let stiffness = matrix(&format!("{base}.stiffness"), &s.stiffness, n, n)?;
    let cols = s.influence.first().map_or(0, Vec::len);
    let influence = matrix(&format!("{base}.influence"), &s.influence, n, cols)?;
    let system = SecondOrderSystem::new(mass, damping, stiffness, influence)
        .map_err(|e| plant_error(base, e))?;
    physical(ModelKind::SecondOrder, system, load)
}

/// A model in physical coordinates whose displacements are all its DOFs;
/// the modes' failure is the plant's as a whole.
fn physical(
    kind: ModelKind,
    system: SecondOrderSystem,
    load: Option<PointLoad>,
) -> Result<Built, ConfigError> {
    Model::physical(kind, system, load).map_err(|e| plant_error("plant", e))
}

/// ζ per kept mode from the config, errors under `path`.
fn damping_ratios(path: &str, d: &DampingRatio) -> Result<Vec<f64>, ConfigError> {
    let list = match d {
        DampingRatio::Uniform(z) => vec![*z],
        DampingRatio::PerMode(v) => v.clone(),
    };
    for (i, z) in list.iter().enumerate() {
        if !(z.is_finite() && *z >= 0.0 && *z < 1.0) {
            let at = match d {
                DampingRatio::Uniform(_) => path.to_string(),
                DampingRatio::PerMode(_) => format!("{path}[{i}]"),
            };
            return Err(ConfigError::new(
                at,
                format!("a damping ratio must be finite and in [0, 1), got {z}"),
            ));
        }
    }
    if list.is_empty() {
        return Err(ConfigError::new(path, "needs at least one damping ratio"));
    }
    Ok(list)
}

/// The beam of a config and its modal damping, errors under `plant.beam`.
fn beam_of(b: &BeamConfig) -> Result<(Beam, ModalDamping), ConfigError> {
    let base = "plant.beam";
    let supports: Supports = b
        .supports
        .parse()
        .map_err(|e: PlantError| plant_error(base, e))?;
    let beam = Beam {
        length: b.length,
        width: b.width,
        thickness: b.thickness,
        youngs_modulus: b.youngs_modulus,
        density: b.density,
        supports,
        elements: b.elements,
        patch: Patch {
            youngs_modulus: b.patch.youngs_modulus,
            d31: b.patch.d31,
            thickness: b.patch.thickness,
            width: b.patch.width.unwrap_or(b.width),
        },
    };
    let damping = ModalDamping::Ratios(damping_ratios(
        &format!("{base}.damping_ratio"),
        &b.damping_ratio,
    )?);
    check_mode_count(b.modes, None).map_err(|e| plant_error(base, e))?;
    beam.validate().map_err(|e| plant_error(base, e))?;
    Ok((beam, damping))
}

fn beam(b: &BeamConfig, load: Option<PointLoad>) -> Result<Built, ConfigError> {
    let (beam, damping) = beam_of(b)?;
    beam.model_with(
        b.modes,
        &damping,
        load,
        b.rigid_body_modes.unwrap_or_default(),
    )
    .map_err(|e| plant_error("plant.beam", e))
}

/// The plate of a config and its damping ratios, errors under `plant.plate`.
fn plate_of(p: &PlateConfig) -> Result<(Plate, Vec<f64>), ConfigError> {
    let base = "plant.plate";
    let plate = Plate {
        length_x: p.length_x,
        length_y: p.length_y,
        thickness: p.thickness,
        youngs_modulus: p.youngs_modulus,
        poisson_ratio: p.poisson_ratio,
        density: p.density,
        edges: p.edges,
        elements: p.elements,
        patch: PlatePatch {
            youngs_modulus: p.patch.youngs_modulus,
            poisson_ratio: p.patch.poisson_ratio,
            d31: p.patch.d31,
            thickness: p.patch.thickness,
        },
    };
    let ratios = damping_ratios(&format!("{base}.damping_ratio"), &p.damping_ratio)?;
    check_mode_count(p.modes, None).map_err(|e| plant_error(base, e))?;
    plate.validate().map_err(|e| plant_error(base, e))?;
    Ok((plate, ratios))
}

fn plate(p: &PlateConfig, load: Option<PointLoad>) -> Result<Built, ConfigError> {
    let (plate, ratios) = plate_of(p)?;
    plate
        .model(
            p.modes,
            ratios,
            load,
            p.rigid_body_modes.unwrap_or_default(),
        )
        .map_err(|e| plant_error("plant.plate", e))
}

/// A matrix read from a Matrix Market file named in `plant.fe_model.<field>`.
struct Loaded {
    path: String,
    file: quell_mtx::MatrixMarket,
}

/// `plant.fe_model.<field>`: the matrix given in memory, else the file `name`.
fn load(base: &Path, matrices: &Matrices, field: &str, name: &str) -> Result<Loaded, ConfigError> {
    let path = format!("plant.fe_model.{field}");
    let file = match matrices.get(field) {
        Some(m) => m.clone(),
        None => {
            quell_mtx::read(&base.join(name)).map_err(|e| ConfigError::new(&path, e.to_string()))?
        }
    };
    Ok(Loaded { path, file })
}

impl Loaded {
    fn square(&self, n: Option<usize>) -> Result<usize, ConfigError> {
        let f = &self.file;
        let want = n.unwrap_or(f.nrows);
        if f.nrows != f.ncols || f.nrows != want || want == 0 {
            return Err(self.error(format!(
                "must be {want}×{want}, got {}×{}",
                f.nrows, f.ncols
            )));
        }
        if want > MAX_FE_DOF {
            return Err(self.error(format!("{want} DOFs; at most {MAX_FE_DOF} are supported")));
        }
        Ok(want)
    }

    fn symmetric(&self) -> Result<(), ConfigError> {
        if let Some(a) = self.file.asymmetry(1e-10) {
            // `file:line:`, as quell-mtx names a line at fault.
            return Err(ConfigError::new(
                &self.path,
                format!(
                    "{}:{}: must be symmetric: {a}",
                    self.file.path.display(),
                    a.line
                ),
            ));
        }
        Ok(())
    }

    /// A plant error about this matrix, naming the file.
    fn plant_error(&self, e: PlantError) -> ConfigError {
        let text = e.to_string();
        let message = match plant_field(&e) {
            Some(field) => text.strip_prefix(&format!("{field}: ")).unwrap_or(&text),
            None => &text,
        };
        self.error(message.to_string())
    }

    fn error(&self, message: String) -> ConfigError {
        ConfigError::new(
            &self.path,
            format!("{}: {message}", self.file.path.display()),
        )
    }

    fn sparse(&self) -> Result<SparseColMat<usize, f64>, ConfigError> {
        self.file
            .to_sparse()
            .map_err(|e| ConfigError::new(&self.path, e.to_string()))
    }
}

fn fe_model(
    f: &FeModelConfig,
    base: &Path,
    matrices: &Matrices,
    static_load: Option<PointLoad>,
    role: Role,
) -> Result<Built, ConfigError> {
    let root = "plant.fe_model";
    let mass = load(base, matrices, "mass", &f.mass)?;
    mass.square(None)?;
    mass.symmetric()?;
    let m = mass.sparse()?;
    let m = MassMatrix::new(m.as_ref()).map_err(|e| mass.plant_error(e))?;
    let n = m.dof();
    // The plant takes every mode up to MAX_ALL_MODES DOFs; a controller
    // designed on them would not (a 4 000-state ZOH and Riccati solve).
    if let (Role::Controlled, Some(modes)) = (role, f.modes) {
        check_mode_count(modes, Some(n - m.massless().len())).map_err(|e| plant_error(root, e))?;
    }
    let stiffness = load(base, matrices, "stiffness", &f.stiffness)?;
    stiffness.square(Some(n))?;
    stiffness.symmetric()?;
    let influence = load(base, matrices, "influence", &f.influence)?;
    if influence.file.nrows != n || influence.file.ncols == 0 {
        return Err(influence.error(format!(
            "must be {n}×L with L ≥ 1 locations, got {}×{}",
            influence.file.nrows, influence.file.ncols
        )));
    }
    let c = match &f.damping {
        None => None,
        Some(name) => {
            let c = load(base, matrices, "damping", name)?;
            c.square(Some(n))?;
            c.symmetric()?;
            Some(c.sparse()?)
        }
    };
    let damping = match (&f.damping_ratio, &c) {
        (Some(_), Some(_)) => {
            return Err(ConfigError::new(
                root,
                "give either `damping_ratio` or `damping`, not both",
            ))
        }
        (None, None) => {
            return Err(ConfigError::new(
                root,
                "needs `damping_ratio` (modal damping) or `damping` (a C.mtx file)",
            ))
        }
        (Some(d), None) => FeDamping::Ratios(damping_ratios(&format!("{root}.damping_ratio"), d)?),
        (None, Some(c)) => FeDamping::Matrix(c.as_ref()),
    };
    let k = stiffness.sparse()?;
    let fmat = influence.file.to_dense();
    FeModelSpec {
        mass: m,
        stiffness: k.as_ref(),
        influence: fmat.as_ref(),
        damping,
        modes: f.modes,
        displacement_dofs: f.displacement_dofs.as_deref(),
        static_load,
        rigid_body_modes: f.rigid_body_modes.unwrap_or_default(),
    }
    .build()
    .map_err(|e| plant_error(root, e))
}

/// A plant error under the JSON path of its field: `base.field` for the
/// plant's own fields, `simulation.initial_state.…` for a static load's.
pub(super) fn plant_error(base: &str, e: PlantError) -> ConfigError {
    let at = |field: &str| {
        if field.starts_with("static_load") {
            format!("simulation.initial_state.{field}")
        } else {
            format!("{base}.{field}")
        }
    };
    match &e {
        PlantError::Length {
            field,
            expected,
            got,
        } => {
            let what = if *field == "damping_ratio" {
                "one per kept mode"
            } else {
                "one per element, n+1"
            };
            ConfigError::new(
                at(field),
                format!("needs {expected} entries ({what}), got {got}"),
            )
        }
        PlantError::LocationOutOfRange { .. } | PlantError::RepeatedLocation { .. } => {
            ConfigError::new("actuators.candidates", e.to_string())
        }
        // An index out of range is the plant's own fault (its lists), not a field's.
        PlantError::IndexOutOfRange { .. } => ConfigError::new(base, e.to_string()),
        _ => {
            let text = e.to_string();
            match plant_field(&e) {
                // The message without the field's name, which the path now holds.
                Some(field) => {
                    let message = text.strip_prefix(&format!("{field}: ")).unwrap_or(&text);
                    ConfigError::new(at(&field), message)
                }
                None => ConfigError::new(base, text),
            }
        }
    }
}

/// A rows×cols matrix from a list of rows, each entry finite.
pub(super) fn matrix(
    path: &str,
    rows_in: &[Vec<f64>],
    rows: usize,
    cols: usize,
) -> Result<Mat<f64>, ConfigError> {
    if rows_in.len() != rows {
        return Err(ConfigError::new(
            path,
            format!("needs {rows} rows, got {}", rows_in.len()),
        ));
    }
    for (i, row) in rows_in.iter().enumerate() {
        if row.len() != cols {
            return Err(ConfigError::new(
                format!("{path}[{i}]"),
                format!("needs {cols} entries, got {}", row.len()),
            ));
        }
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(ConfigError::new(
                format!("{path}[{i}][{j}]"),
                format!("a matrix entry must be finite, got {}", row[j]),
            ));
        }
    }
    Ok(Mat::from_fn(rows, cols, |i, j| rows_in[i][j]))
}

/// The physical matrices of a plant, as `export-model` writes them.
#[derive(Debug, Clone)]
pub struct Exported {
    /// M (n×n).
    pub mass: Mat<f64>,
    /// K (n×n).
    pub stiffness: Mat<f64>,
    /// C (n×n) for models with a damping matrix; `None` for modally damped ones.
    pub damping: Option<Mat<f64>>,
    /// F (n×L).
    pub influence: Mat<f64>,
    /// The `plant.fe_model` that reads them back (files `M.mtx`, `K.mtx`,
    /// `F.mtx`, `C.mtx`) and gives the same model.
    pub fe_model: FeModelConfig,
    /// A beam's (node, 1-based DOF of its w) for every node no support
    /// holds; `None` for plants whose static-load numbers are DOFs already.
    pub node_dofs: Option<Vec<(usize, usize)>>,
}

impl Exported {
    /// `simulation.initial_state` of the exported study: a beam's static
    /// load names a node (0 … E), an `fe_model`'s a DOF (1 … n), so the node
    /// becomes the DOF of its w. Every other form, and every other plant's,
    /// means the same in both studies and is returned as given (as is a node
    /// no support leaves free, which both studies refuse).
    pub fn initial_state(&self, given: &InitialState) -> InitialState {
        match (given, &self.node_dofs) {
            (InitialState::StaticLoad { static_load }, Some(map)) => {
                match map.iter().find(|(node, _)| *node == static_load.node) {
                    Some(&(_, dof)) => InitialState::StaticLoad {
                        static_load: StaticLoad {
                            node: dof,
                            force: static_load.force,
                        },
                    },
                    None => given.clone(),
                }
            }
            _ => given.clone(),
        }
    }
}

impl PlantConfig {
    /// The physical M, K, F (and C) of the plant and the `fe_model` config
    /// that reads them back: a beam's FE matrices on its free DOFs, a
    /// chain's or second-order plant's own, an FE model's (dense, so at most
    /// [`MAX_DOF`] DOFs).
    pub fn export(&self, base: &Path) -> Result<Exported, ConfigError> {
        let rigid_body_modes = match self {
            PlantConfig::Beam(b) => b.rigid_body_modes,
            PlantConfig::Plate(p) => p.rigid_body_modes,
            PlantConfig::FeModel(f) => f.rigid_body_modes,
            PlantConfig::Chain(_) | PlantConfig::SecondOrder(_) => None,
        };
        let files = |damping: Option<String>, damping_ratio, modes, dofs| FeModelConfig {
            mass: "M.mtx".into(),
            stiffness: "K.mtx".into(),
            influence: "F.mtx".into(),
            damping,
            damping_ratio,
            modes,
            displacement_dofs: dofs,
            rigid_body_modes,
        };
        match self {
            PlantConfig::Beam(b) => {
                let (beam, _) = beam_of(b)?;
                let fe = beam.assemble().map_err(|e| plant_error("plant.beam", e))?;
                let dofs: Vec<usize> = fe.displacement_dofs.iter().map(|d| d + 1).collect();
                let node_dofs = fe.displacement_nodes.iter().copied().zip(dofs.clone());
                Ok(Exported {
                    node_dofs: Some(node_dofs.collect()),
                    fe_model: files(
                        None,
                        Some(b.damping_ratio.clone()),
                        Some(b.modes),
                        Some(dofs),
                    ),
                    mass: fe.mass,
                    stiffness: fe.stiffness,
                    damping: None,
                    influence: fe.influence,
                })
            }
            PlantConfig::Plate(p) => {
                let (plate, _) = plate_of(p)?;
                let fe = plate
                    .assemble()
                    .map_err(|e| plant_error("plant.plate", e))?;
                check_dofs("elements", fe.free_dofs.len())
                    .map_err(|e| plant_error("plant.plate", e))?;
                let influence = plate
                    .influence(&fe.free_dofs)
                    .map_err(|e| plant_error("plant.plate", e))?;
                let node_dofs: Vec<(usize, usize)> = fe
                    .free_dofs
                    .iter()
                    .enumerate()
                    .filter(|(_, &g)| g % 4 == 0)
                    .map(|(i, &g)| (g / 4, i + 1))
                    .collect();
                Ok(Exported {
                    fe_model: files(
                        None,
                        Some(p.damping_ratio.clone()),
                        Some(p.modes),
                        Some(node_dofs.iter().map(|&(_, d)| d).collect()),
                    ),
                    node_dofs: Some(node_dofs),
                    mass: fe.mass.to_dense(),
                    stiffness: fe.stiffness.to_dense(),
                    damping: None,
                    influence,
                })
            }
            PlantConfig::FeModel(f) => {
                // Every file and rule is checked first, as for a study.
                self.build(base)?;
                let none = Matrices::new();
                let m = load(base, &none, "mass", &f.mass)?;
                check_dofs("mass", m.file.nrows).map_err(|e| plant_error("plant.fe_model", e))?;
                let c = f
                    .damping
                    .as_deref()
                    .map(|c| load(base, &none, "damping", c))
                    .transpose()?;
                let damping_file = c.as_ref().map(|_| "C.mtx".to_string());
                Ok(Exported {
                    mass: m.file.to_dense(),
                    stiffness: load(base, &none, "stiffness", &f.stiffness)?
                        .file
                        .to_dense(),
                    damping: c.map(|c| c.file.to_dense()),
                    influence: load(base, &none, "influence", &f.influence)?
                        .file
                        .to_dense(),
                    node_dofs: None,
                    fe_model: files(
                        damping_file,
                        f.damping_ratio.clone(),
                        f.modes,
                        f.displacement_dofs.clone(),
                    ),
                })
            }
            PlantConfig::Chain(_) | PlantConfig::SecondOrder(_) => {
                let model = self.build(base)?;
                let s = &model.system;
                Ok(Exported {
                    mass: s.mass().to_owned(),
                    stiffness: s.stiffness().to_owned(),
                    damping: Some(s.damping().to_owned()),
                    influence: s.influence().to_owned(),
                    fe_model: files(Some("C.mtx".into()), None, None, None),
                    node_dofs: None,
                })
            }
        }
    }
}
