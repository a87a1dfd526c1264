//! From `plant` to the [`Model`]: every kind's builder, with the JSON path
//! (or the file and line) in every error.

use std::path::Path;

use faer::sparse::SparseColMat;
use faer::{Mat, MatRef, Side};
use quell_linalg::{eigh_generalized, Eigenpairs};
use quell_plant::{Beam, Chain, ModalDamping, Patch, PlantError, SecondOrderSystem, Supports};

use super::schema::{
    BeamConfig, ChainConfig, DampingRatio, FeModelConfig, InitialState, PlantConfig,
    SecondOrderConfig, StaticLoad,
};
use crate::model::{BeamLayout, Model, ModelKind};
use crate::ConfigError;

/// Most degrees of freedom a model may have in the controller's coordinates
/// (2000 states: a ZOH and a Riccati solve of that size take minutes per
/// placement already). A reduced FE model may have many more physical DOFs.
pub const MAX_DOF: usize = 1000;

/// Most physical DOFs of an FE model read from files (sparse; reduced to `modes`).
pub const MAX_FE_DOF: usize = 2_000_000;

/// FE models up to this size are reduced with the dense eigensolver, larger
/// ones with shift-invert Lanczos on the sparse matrices.
pub const DENSE_EIGEN_LIMIT: usize = 400;

/// Extra eigenpairs computed beyond `modes`, so that a degenerate pair at
/// the truncation is seen (and kept whole) rather than split.
const LOOKAHEAD: usize = 2;

/// A model and, when the initial state asked for one, the static deflection
/// under that load in the model's coordinates.
pub(crate) struct Built {
    pub model: Model,
    pub static_state: Option<Vec<f64>>,
}

impl PlantConfig {
    /// Builds the model; relative file names are taken from `base` (the
    /// config file's folder). Errors carry the JSON path.
    pub fn build(&self, base: &Path) -> Result<Model, ConfigError> {
        Ok(self.build_with(base, None)?.model)
    }

    pub(crate) fn build_with(
        &self,
        base: &Path,
        load: Option<&StaticLoad>,
    ) -> Result<Built, ConfigError> {
        match self {
            PlantConfig::Chain(c) => chain(c, load),
            PlantConfig::SecondOrder(s) => second_order(s, load),
            PlantConfig::Beam(b) => beam(b, load),
            PlantConfig::FeModel(f) => fe_model(f, base, load),
        }
    }
}

fn too_many(path: &str, dof: usize) -> Result<(), ConfigError> {
    if dof > MAX_DOF {
        return Err(ConfigError::new(
            path,
            format!("{dof} degrees of freedom; at most {MAX_DOF} are supported"),
        ));
    }
    Ok(())
}

fn chain(c: &ChainConfig, load: Option<&StaticLoad>) -> Result<Built, ConfigError> {
    // Checked before anything n×n is allocated.
    too_many("plant.chain.masses", c.masses.len())?;
    let chain = Chain {
        masses: c.masses.clone(),
        stiffness: c.stiffness.clone(),
        damping: c.damping.clone(),
    };
    let system = chain.build().map_err(|e| plant_error("plant.chain", e))?;
    physical(ModelKind::Chain, system, "mass", load)
}

fn second_order(s: &SecondOrderConfig, load: Option<&StaticLoad>) -> Result<Built, ConfigError> {
    let base = "plant.second_order";
    let n = s.mass.len();
    too_many(&format!("{base}.mass"), n)?;
    let mass = matrix(&format!("{base}.mass"), &s.mass, n, n)?;
    let damping = matrix(&format!("{base}.damping"), &s.damping, n, n)?;
    let stiffness = matrix(&format!("{base}.stiffness"), &s.stiffness, n, n)?;
    let cols = s.influence.first().map_or(0, Vec::len);
    let influence = matrix(&format!("{base}.influence"), &s.influence, n, cols)?;
    let system = SecondOrderSystem::new(mass, damping, stiffness, influence)
        .map_err(|e| plant_error(base, e))?;
    physical(ModelKind::SecondOrder, system, "DOF", load)
}

/// A model in physical coordinates whose displacements are all its DOFs.
fn physical(
    kind: ModelKind,
    system: SecondOrderSystem,
    what: &str,
    load: Option<&StaticLoad>,
) -> Result<Built, ConfigError> {
    let n = system.dof();
    let labels = (1..=n).map(|i| format!("x{i}")).collect();
    let static_state = match load {
        None => None,
        Some(l) => {
            let i = one_based("simulation.initial_state.static_load.node", l.node, n, what)?;
            let mut f = Mat::zeros(n, 1);
            f[(i, 0)] = l.force;
            Some(static_solve(system.stiffness(), f)?)
        }
    };
    let displacement = Mat::identity(n, n);
    Ok(Built {
        model: unreduced(kind, system, displacement, labels, n)?,
        static_state,
    })
}

/// A model in physical coordinates: its frequencies and modes from (K, M).
fn unreduced(
    kind: ModelKind,
    system: SecondOrderSystem,
    displacement: Mat<f64>,
    displacement_labels: Vec<String>,
    dofs: usize,
) -> Result<Model, ConfigError> {
    let n = system.dof();
    let pairs = eigh_generalized(system.stiffness(), system.mass(), n)
        .map_err(|e| ConfigError::new("plant", format!("the modes of (K, M): {e}")))?;
    let modes = pairs.vectors;
    let mode_displacements = &displacement * &modes;
    Ok(Model {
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
        warnings: Vec::new(),
    })
}

/// f = √max(λ, 0) / 2π: a rigid-body mode's λ may come out a rounding below 0.
fn hz(lambda: f64) -> f64 {
    lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}

/// A 1-based index in 1 … n, as 0-based.
fn one_based(path: &str, i: usize, n: usize, what: &str) -> Result<usize, ConfigError> {
    if i == 0 || i > n {
        return Err(ConfigError::new(
            path,
            format!("must be a {what} in 1 … {n}, got {i}"),
        ));
    }
    Ok(i - 1)
}

/// A static load on a K that is not positive definite: the dense and the
/// sparse solve refuse it alike.
fn not_held() -> ConfigError {
    ConfigError::new(
        "simulation.initial_state.static_load",
        "the stiffness matrix is not positive definite (the structure can move as a rigid body), so a static deflection does not exist",
    )
}

/// K⁻¹ f for dense symmetric K (positive definite: a structure held against rigid motion).
fn static_solve(k: MatRef<'_, f64>, f: Mat<f64>) -> Result<Vec<f64>, ConfigError> {
    use faer::linalg::solvers::Solve;
    let llt = k.llt(Side::Lower).map_err(|_| not_held())?;
    let w = llt.solve(&f);
    Ok((0..w.nrows()).map(|i| w[(i, 0)]).collect())
}

/// ζ per kept mode from the config, errors under `path`.
fn damping_ratios(path: &str, d: &DampingRatio) -> Result<ModalDamping, ConfigError> {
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
    Ok(ModalDamping::Ratios(list))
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
    let damping = damping_ratios(&format!("{base}.damping_ratio"), &b.damping_ratio)?;
    if b.modes == 0 || b.modes > MAX_DOF {
        return Err(ConfigError::new(
            format!("{base}.modes"),
            format!("must be in 1 … {MAX_DOF}, got {}", b.modes),
        ));
    }
    beam.validate().map_err(|e| plant_error(base, e))?;
    Ok((beam, damping))
}

fn beam(b: &BeamConfig, load: Option<&StaticLoad>) -> Result<Built, ConfigError> {
    let base = "plant.beam";
    let (beam, damping) = beam_of(b)?;
    let supports = beam.supports;
    let (fe, modal) = beam
        .modal(b.modes, &damping)
        .map_err(|e| plant_error(base, e))?;
    let static_state = match load {
        None => None,
        Some(l) => {
            let path = "simulation.initial_state.static_load.node";
            let e = fe.node_positions.len() - 1;
            if l.node > e {
                return Err(ConfigError::new(
                    path,
                    format!("must be a node in 0 … {e}, got {}", l.node),
                ));
            }
            let Some(at) = fe.displacement_nodes.iter().position(|&n| n == l.node) else {
                return Err(ConfigError::new(
                    path,
                    format!(
                        "node {} is held by a support: a force there does nothing",
                        l.node
                    ),
                ));
            };
            let mut f = Mat::zeros(fe.mass.nrows(), 1);
            f[(fe.displacement_dofs[at], 0)] = l.force;
            let w = static_solve(fe.stiffness.as_ref(), f)?;
            Some(project(&modal.shapes, fe.mass.as_ref(), &w))
        }
    };
    let labels = fe
        .displacement_nodes
        .iter()
        .map(|n| format!("w(node {n})"))
        .collect();
    let layout = BeamLayout {
        length: b.length,
        node_positions: fe.node_positions.clone(),
        supports: supports.to_string(),
        displacement_nodes: fe.displacement_nodes.clone(),
    };
    let mut model = modal_model(ModelKind::Beam, modal, labels, fe.mass.nrows());
    model.beam = Some(layout);
    Ok(Built {
        model,
        static_state,
    })
}

/// η = Φᵀ M w: a physical displacement in modal coordinates (exact when w
/// lies in the span of the kept modes, the least-squares fit in the M-norm otherwise).
fn project(shapes: &Mat<f64>, m: MatRef<'_, f64>, w: &[f64]) -> Vec<f64> {
    let w = Mat::from_fn(w.len(), 1, |i, _| w[i]);
    let eta = shapes.transpose() * (m * &w);
    (0..eta.nrows()).map(|i| eta[(i, 0)]).collect()
}

/// A reduced model: modal coordinates, modes the identity.
fn modal_model(
    kind: ModelKind,
    modal: quell_plant::ModalModel,
    labels: Vec<String>,
    dofs: usize,
) -> Model {
    let r = modal.omega.len();
    Model {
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
        warnings: modal.warnings,
    }
}

/// A matrix read from a Matrix Market file named in `plant.fe_model.<field>`.
struct Loaded {
    path: String,
    file: quell_mtx::MatrixMarket,
}

fn load(base: &Path, field: &str, name: &str) -> Result<Loaded, ConfigError> {
    let path = format!("plant.fe_model.{field}");
    let file =
        quell_mtx::read(&base.join(name)).map_err(|e| ConfigError::new(&path, e.to_string()))?;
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

    /// Refuses a matrix that is not positive definite, naming the file: the
    /// eigensolvers would fail without saying which file is at fault, and
    /// Lanczos does not see an indefinite or singular M among the modes it
    /// does not compute.
    fn positive_definite(&self) -> Result<(), ConfigError> {
        let a = self.sparse()?;
        let definite = quell_linalg::lanczos::SparseSymmetricSolver::new(a.as_ref())
            .is_ok_and(|f| f.is_positive_definite());
        if !definite {
            return Err(self.error(
                "must be positive definite (every motion has kinetic energy); a singular M \
                 (e.g. massless rotations of a lumped mass matrix) must be condensed out first"
                    .into(),
            ));
        }
        Ok(())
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
    load_request: Option<&StaticLoad>,
) -> Result<Built, ConfigError> {
    let root = "plant.fe_model";
    let mass = load(base, "mass", &f.mass)?;
    let n = mass.square(None)?;
    mass.symmetric()?;
    mass.positive_definite()?;
    let stiffness = load(base, "stiffness", &f.stiffness)?;
    stiffness.square(Some(n))?;
    stiffness.symmetric()?;
    let influence = load(base, "influence", &f.influence)?;
    if influence.file.nrows != n || influence.file.ncols == 0 {
        return Err(influence.error(format!(
            "must be {n}×L with L ≥ 1 locations, got {}×{}",
            influence.file.nrows, influence.file.ncols
        )));
    }
    let damping_file = match &f.damping {
        None => None,
        Some(name) => {
            let c = load(base, "damping", name)?;
            c.square(Some(n))?;
            c.symmetric()?;
            Some(c)
        }
    };
    let ratios = match (&f.damping_ratio, &damping_file) {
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
        (Some(d), None) => Some(damping_ratios(&format!("{root}.damping_ratio"), d)?),
        (None, Some(_)) => None,
    };
    let outputs: Vec<usize> = match &f.displacement_dofs {
        None => (0..n).collect(),
        Some(list) => {
            if list.is_empty() {
                return Err(ConfigError::new(
                    format!("{root}.displacement_dofs"),
                    "needs at least one DOF",
                ));
            }
            let mut out = Vec::with_capacity(list.len());
            for (i, &d) in list.iter().enumerate() {
                let at = format!("{root}.displacement_dofs[{i}]");
                let d = one_based(&at, d, n, "DOF")?;
                if out.contains(&d) {
                    return Err(ConfigError::new(
                        at,
                        format!("DOF {} is listed twice", d + 1),
                    ));
                }
                out.push(d);
            }
            out
        }
    };
    let labels: Vec<String> = outputs.iter().map(|d| format!("x{}", d + 1)).collect();
    let force = |dof: usize| -> Result<Mat<f64>, ConfigError> {
        let mut v = Mat::zeros(n, 1);
        v[(dof, 0)] = 1.0;
        Ok(v)
    };
    let load_dof = match load_request {
        None => None,
        Some(l) => Some((
            one_based(
                "simulation.initial_state.static_load.node",
                l.node,
                n,
                "DOF",
            )?,
            l.force,
        )),
    };
    match f.modes {
        None => {
            too_many(&format!("{root}.mass"), n)?;
            // The files passed the entry-wise check (an entry and its
            // mirror within 1e-10 of the largest entry: an exporter's
            // rounding); their symmetric parts go on, so that the plant's
            // own (tighter, norm-wise) symmetry rule holds exactly.
            let symmetric = |mut a: Mat<f64>| {
                quell_linalg::symmetrise_in_place(a.as_mut());
                a
            };
            let m = symmetric(mass.file.to_dense());
            let k = symmetric(stiffness.file.to_dense());
            let fmat = influence.file.to_dense();
            let c = match (&damping_file, &ratios) {
                (Some(c), _) => symmetric(c.file.to_dense()),
                (None, Some(ModalDamping::Ratios(z))) => {
                    modal_damping_matrix(root, m.as_ref(), k.as_ref(), z)?
                }
                (None, _) => Mat::zeros(n, n),
            };
            let system = SecondOrderSystem::new(m, c, k, fmat).map_err(|e| plant_error(root, e))?;
            let static_state = match load_dof {
                None => None,
                Some((d, value)) => Some(static_solve(system.stiffness(), force(d)? * value)?),
            };
            let displacement = Mat::from_fn(outputs.len(), n, |i, j| {
                f64::from(u8::from(outputs[i] == j))
            });
            Ok(Built {
                model: unreduced(ModelKind::FeModel, system, displacement, labels, n)?,
                static_state,
            })
        }
        Some(r) => {
            let path = format!("{root}.modes");
            if r == 0 || r > MAX_DOF.min(n) {
                return Err(ConfigError::new(
                    path,
                    format!(
                        "must be in 1 … {} (the model has {n} DOFs), got {r}",
                        MAX_DOF.min(n)
                    ),
                ));
            }
            let want = (r + LOOKAHEAD).min(n);
            let fmat = influence.file.to_dense();
            let modes_error = |e: quell_linalg::LinalgError| {
                ConfigError::new(root, format!("the modes of (K, M): {e}"))
            };
            // The dense and the sparse eigenpairs are reduced alike.
            let reduce = |pairs: &Eigenpairs| {
                let damping = projected_damping(pairs, ratios, damping_file.as_ref())?;
                quell_plant::reduce(pairs, fmat.as_ref(), &outputs, r, &damping)
                    .map_err(|e| plant_error(root, e))
            };
            let (modal, static_state) = if n <= DENSE_EIGEN_LIMIT {
                let m = mass.file.to_dense();
                let k = stiffness.file.to_dense();
                let pairs = eigh_generalized(k.as_ref(), m.as_ref(), want).map_err(modes_error)?;
                // The dense solver's vectors are good to u·λ_max/gap only; a
                // few subspace steps bring them to working accuracy (see `refine`).
                let pairs = quell_plant::refine(k.as_ref(), m.as_ref(), &pairs, r)
                    .map_err(|e| plant_error(root, e))?;
                let modal = reduce(&pairs)?;
                let static_state = match load_dof {
                    None => None,
                    Some((d, value)) => {
                        let w = static_solve(k.as_ref(), force(d)? * value)?;
                        Some(project(&modal.shapes, m.as_ref(), &w))
                    }
                };
                (modal, static_state)
            } else {
                let m = mass.sparse()?;
                let k = stiffness.sparse()?;
                // Lanczos needs fewer pairs than the size; n > DENSE_EIGEN_LIMIT ≥ r + 2.
                let pairs = quell_linalg::lanczos::eigsh_shift_invert(
                    k.as_ref(),
                    m.as_ref(),
                    want.min(n - 1),
                    &quell_linalg::lanczos::LanczosOptions::default(),
                )
                .map_err(modes_error)?;
                let modal = reduce(&pairs)?;
                let static_state = match load_dof {
                    None => None,
                    Some((d, value)) => {
                        let static_error = |e: quell_linalg::LinalgError| {
                            ConfigError::new(
                                "simulation.initial_state.static_load",
                                format!("the static deflection K⁻¹f: {e}"),
                            )
                        };
                        let solver = quell_linalg::lanczos::SparseSymmetricSolver::new(k.as_ref())
                            .map_err(static_error)?;
                        if !solver.is_positive_definite() {
                            return Err(not_held());
                        }
                        let mut w = force(d)? * value;
                        solver.solve_in_place(w.as_mut()).map_err(static_error)?;
                        let mw = sparse_times(&m, &w);
                        let eta = modal.shapes.transpose() * &mw;
                        Some((0..eta.nrows()).map(|i| eta[(i, 0)]).collect())
                    }
                };
                (modal, static_state)
            };
            Ok(Built {
                model: modal_model(ModelKind::FeModel, modal, labels, n),
                static_state,
            })
        }
    }
}

/// A·X for sparse A and dense X.
fn sparse_times(a: &SparseColMat<usize, f64>, x: &Mat<f64>) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), x.ncols());
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        out.as_mut(),
        faer::Accum::Replace,
        a.as_ref(),
        x.as_ref(),
        1.0,
        faer::Par::Seq,
    );
    out
}

/// The modal damping of a reduced FE model: the ratios, or ΦᵀCΦ of the C file
/// over the modes the reduction will keep (a degenerate pair may add one, so
/// the projection covers every computed pair and the reduction trims it).
fn projected_damping(
    pairs: &Eigenpairs,
    ratios: Option<ModalDamping>,
    c: Option<&Loaded>,
) -> Result<ModalDamping, ConfigError> {
    match (ratios, c) {
        (Some(z), _) => Ok(z),
        (None, Some(c)) => {
            let cs = c.sparse()?;
            let cphi = sparse_times(&cs, &pairs.vectors);
            Ok(ModalDamping::Projected(pairs.vectors.transpose() * &cphi))
        }
        (None, None) => Ok(ModalDamping::Ratios(vec![0.0])),
    }
}

/// C = M Φ (2ZΩ) Φᵀ M over every mode: modal damping in physical coordinates
/// (Φ mass-normalised, so Φᵀ C Φ = 2ZΩ).
fn modal_damping_matrix(
    root: &str,
    m: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
    z: &[f64],
) -> Result<Mat<f64>, ConfigError> {
    let n = m.nrows();
    let path = format!("{root}.damping_ratio");
    if z.len() != 1 && z.len() != n {
        return Err(ConfigError::new(
            path,
            format!(
                "the unreduced model has {n} modes: give one ratio, or {n}, got {}",
                z.len()
            ),
        ));
    }
    let pairs = eigh_generalized(k, m, n)
        .map_err(|e| ConfigError::new(root, format!("the modes of (K, M): {e}")))?;
    let mphi = m * &pairs.vectors;
    let diag = Mat::from_fn(n, n, |i, j| {
        if i == j {
            2.0 * z[if z.len() == 1 { 0 } else { i }] * pairs.values[i].max(0.0).sqrt()
        } else {
            0.0
        }
    });
    let mut c = &mphi * &diag * mphi.transpose();
    quell_linalg::symmetrise_in_place(c.as_mut());
    Ok(c)
}

pub(super) fn plant_error(base: &str, e: PlantError) -> ConfigError {
    match &e {
        PlantError::Parameter {
            field,
            index,
            rule,
            value,
        } => ConfigError::new(
            format!("{base}.{field}[{index}]"),
            format!("{rule}, got {value}"),
        ),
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
                format!("{base}.{field}"),
                format!("needs {expected} entries ({what}), got {got}"),
            )
        }
        PlantError::Value { field, rule, value } => {
            ConfigError::new(format!("{base}.{field}"), format!("{rule}, got {value}"))
        }
        PlantError::Shape { field, .. }
        | PlantError::Matrix { field, .. }
        | PlantError::Choice { field, .. }
        | PlantError::TooMany { field, .. }
        | PlantError::SplitCluster { field, .. } => {
            // The message without the field's name, which the path now holds.
            let text = e.to_string();
            let message = text.strip_prefix(&format!("{field}: ")).unwrap_or(&text);
            ConfigError::new(format!("{base}.{field}"), message)
        }
        PlantError::Empty => ConfigError::new(base, e.to_string()),
        PlantError::LocationOutOfRange { .. } | PlantError::RepeatedLocation { .. } => {
            ConfigError::new("actuators.candidates", e.to_string())
        }
        #[allow(unreachable_patterns)]
        other => ConfigError::new(base, other.to_string()),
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
        let files = |damping: Option<String>, damping_ratio, modes, dofs| FeModelConfig {
            mass: "M.mtx".into(),
            stiffness: "K.mtx".into(),
            influence: "F.mtx".into(),
            damping,
            damping_ratio,
            modes,
            displacement_dofs: dofs,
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
            PlantConfig::FeModel(f) => {
                // Every file and rule is checked first, as for a study.
                self.build(base)?;
                let m = load(base, "mass", &f.mass)?;
                too_many("plant.fe_model.mass", m.file.nrows)?;
                let c = f
                    .damping
                    .as_deref()
                    .map(|c| load(base, "damping", c))
                    .transpose()?;
                let damping_file = c.as_ref().map(|_| "C.mtx".to_string());
                Ok(Exported {
                    mass: m.file.to_dense(),
                    stiffness: load(base, "stiffness", &f.stiffness)?.file.to_dense(),
                    damping: c.map(|c| c.file.to_dense()),
                    influence: load(base, "influence", &f.influence)?.file.to_dense(),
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
