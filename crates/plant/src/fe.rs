//! A structural FE model given as matrices (e.g. read from Matrix Market
//! files) to the [`Model`] the controller sees.
//!
//! * Unreduced (`modes: None`, at most [`MAX_DOF`](crate::MAX_DOF) DOFs): physical
//!   coordinates, every mode of (K, M) by the dense eigensolver; modal
//!   damping ratios become the physical C = MΦ(2ZΩ)ΦᵀM.
//! * Reduced to `modes`: the lowest `modes` + 2 eigenpairs (the two extra
//!   show a degenerate cluster at the truncation) by the dense eigensolver
//!   and [`refine`] up to [`DENSE_EIGEN_LIMIT`] DOFs, by
//!   shift-invert Lanczos on the sparse matrices above; damping by ratios or
//!   ΦᵀCΦ; [`reduce`] signs and truncates the modes.
//! * Every mode (`modes` = the DOFs, at most [`MAX_ALL_MODES`]: a spillover
//!   validation's `"all"`): nothing is truncated, so every pair of the dense
//!   eigensolver is kept (Lanczos cannot give all n), refined only up to
//!   [`DENSE_EIGEN_LIMIT`] DOFs as a truncated model is (a subspace step of
//!   2 000 vectors costs some 100 GFlop and brings nothing when the
//!   subspace is the whole space).
//!
//! A static load's deflection K⁻¹f is solved on the physical K (dense or
//! sparse alike) and, for a reduced model, projected on the kept modes, ΦᵀMw.
//! A sparse K is factored once: that LLᵀ is the test that K is positive
//! definite (σ = 0, else a free structure's σ < 0), the eigensolver's
//! K − 0·M and the static solve's.

use faer::sparse::SparseColMatRef;
use faer::{Mat, MatRef};
use quell_linalg::lanczos::{
    eigsh_factored, eigsh_shift_invert, factor_shifted, LanczosOptions, SparseSymmetricSolver,
};
use quell_linalg::{eigh_generalized, Eigenpairs};

use crate::condense::Condensation;
use crate::modal::check_ratios;
use crate::model::{
    check_dofs, check_mode_count, not_held, one_based, project, static_solve, BuiltModel, Model,
    ModelKind, PointLoad,
};
use crate::rigid::{self, RigidBodyModes, RigidBodySummary, MAX_RIGID_BODY_MODES};
use crate::{reduce, refine, ModalDamping, PlantError, Result, SecondOrderSystem};

/// Most physical DOFs of an FE model read from files (sparse; reduced to `modes`).
pub const MAX_FE_DOF: usize = 2_000_000;

/// FE models up to this size are reduced with the dense eigensolver, larger
/// ones with shift-invert Lanczos on the sparse matrices.
pub const DENSE_EIGEN_LIMIT: usize = 400;

/// Most DOFs of a model of every mode (`modes` = the DOFs): the spillover
/// validation's `"all"`, whose dense eigensolve of (K, M) takes a second or
/// two at this size. The controlled model keeps [`MAX_DOF`](crate::MAX_DOF).
pub const MAX_ALL_MODES: usize = 2000;

/// Extra eigenpairs computed beyond `modes`, so that a degenerate pair at
/// the truncation is seen (and kept whole) rather than split.
const LOOKAHEAD: usize = 2;

/// A sparse matrix in compressed columns, full storage (both triangles).
pub type Sparse<'a> = SparseColMatRef<'a, usize, f64>;

/// A mass matrix checked square and positive definite, once — or positive
/// definite on its DOFs with mass, the others having none at all (zero rows
/// and columns: massless rotations of a lumped mass matrix), which the model
/// condenses out statically ([`crate::condense`]). The check is a sparse
/// factorisation, and a reader wants it (naming its file) before the other
/// matrices are read.
#[derive(Debug, Clone)]
pub struct MassMatrix<'a> {
    mass: Sparse<'a>,
    massless: Vec<usize>,
}

impl<'a> MassMatrix<'a> {
    /// Checks M (field `mass`): square, not empty, positive definite on the
    /// DOFs that have mass, every other DOF without any. The eigensolvers
    /// would fail without naming M, and Lanczos does not see an indefinite
    /// or singular M among the modes it does not compute.
    pub fn new(mass: Sparse<'a>) -> Result<Self> {
        let (rows, cols) = (mass.nrows(), mass.ncols());
        if rows == 0 || rows != cols {
            return Err(PlantError::Matrix {
                field: "mass",
                rule: format!("must be square and not empty, got {rows}×{cols}"),
            });
        }
        let massless = crate::condense::massless_dofs(mass);
        if massless.len() == rows {
            return Err(PlantError::Matrix {
                field: "mass",
                rule: "is zero: no DOF has mass".into(),
            });
        }
        let definite = |m: Sparse<'_>| {
            SparseSymmetricSolver::parallel(m).is_ok_and(|f| f.is_positive_definite())
        };
        let ok = if massless.is_empty() {
            definite(mass)
        } else {
            let (kept, at) = crate::condense::with_mass(rows, &massless);
            definite(crate::condense::submatrix(mass, &at, &kept, "mass")?.as_ref())
        };
        if !ok {
            return Err(PlantError::Matrix {
                field: "mass",
                rule: "must be positive definite (every motion has kinetic energy), or singular \
                       only through DOFs with no mass at all (zero rows and columns, e.g. the \
                       massless rotations of a lumped mass matrix, which are condensed out \
                       statically); this M is singular or indefinite otherwise"
                    .into(),
            });
        }
        Ok(Self { mass, massless })
    }

    /// M.
    pub fn matrix(&self) -> Sparse<'a> {
        self.mass
    }

    /// Its order n, the model's DOFs.
    pub fn dof(&self) -> usize {
        self.mass.nrows()
    }

    /// The DOFs (0-based, ascending) without any mass, condensed out statically.
    pub fn massless(&self) -> &[usize] {
        &self.massless
    }
}

/// How an FE model is damped.
#[derive(Debug, Clone)]
pub enum FeDamping<'a> {
    /// Modal damping ratios ζ (each finite, 0 ≤ ζ < 1): one for every mode,
    /// or one per mode (per kept mode when reduced, per DOF when not).
    Ratios(Vec<f64>),
    /// The physical damping matrix C (n×n, symmetric), projected on the kept
    /// modes (ΦᵀCΦ) when reduced.
    Matrix(Sparse<'a>),
}

/// An FE model as matrices, and what to build of it. Field names in errors
/// are those of the study config's `plant.fe_model` (and `static_load`).
#[derive(Debug, Clone)]
pub struct FeModelSpec<'a> {
    /// M, n×n.
    pub mass: MassMatrix<'a>,
    /// K, n×n, symmetric (the caller checks it: an unreduced model uses its
    /// symmetric part), positive definite for a static load or a reduction.
    pub stiffness: Sparse<'a>,
    /// F, n×L: column ℓ−1 the load pattern of location ℓ per unit input.
    pub influence: MatRef<'a, f64>,
    /// Ratios or C.
    pub damping: FeDamping<'a>,
    /// Modes to keep (1 … min([`MAX_DOF`](crate::MAX_DOF), n), or n itself — every
    /// mode — up to [`MAX_ALL_MODES`] DOFs), or `None` for the unreduced
    /// model (at most [`MAX_DOF`](crate::MAX_DOF) DOFs).
    pub modes: Option<usize>,
    /// The DOFs (1-based, distinct) whose displacements are the outputs, in
    /// that order; `None` for every DOF.
    pub displacement_dofs: Option<&'a [usize]>,
    /// A static load at a DOF (1-based) whose deflection is wanted.
    pub static_load: Option<PointLoad>,
    /// What the reduced model keeps of rigid-body modes (a K no support holds).
    pub rigid_body_modes: RigidBodyModes,
}

/// The pencil the eigensolvers see: the file's matrices, or their static
/// condensation onto the DOFs with mass (`lift` then maps its coordinates
/// back to every DOF of the file).
struct Pencil<'p> {
    mass: Sparse<'p>,
    stiffness: Sparse<'p>,
    /// F in the pencil's coordinates (F̃ = LᵀF when condensed).
    influence: MatRef<'p, f64>,
    damping: FeDamping<'p>,
    lift: Option<&'p Condensation>,
}

impl Pencil<'_> {
    fn dof(&self) -> usize {
        self.mass.nrows()
    }

    /// λₛ = tr K / tr M of the pencil.
    fn scale(&self) -> f64 {
        rigid::lambda_scale(trace(self.stiffness), trace(self.mass))
    }

    /// Eigenvectors on every DOF of the file (n rows): lifted when condensed.
    fn lifted(&self, pairs: Eigenpairs) -> Result<Eigenpairs> {
        match self.lift {
            None => Ok(pairs),
            Some(c) => Ok(Eigenpairs {
                vectors: c.lift(pairs.vectors.as_ref())?,
                values: pairs.values,
            }),
        }
    }

    /// Mode shapes on the pencil's coordinates from shapes on the file's DOFs.
    fn own_rows(&self, shapes: &Mat<f64>) -> Mat<f64> {
        match self.lift {
            None => shapes.clone(),
            Some(c) => Mat::from_fn(c.kept().len(), shapes.ncols(), |i, j| {
                shapes[(c.kept()[i], j)]
            }),
        }
    }
}

impl FeModelSpec<'_> {
    /// Builds the model (kind `fe_model`, output labels `x<DOF>`) and the
    /// static deflection.
    ///
    /// A mass matrix with massless DOFs is condensed statically first
    /// ([`crate::condense`]): the model's coordinates are the DOFs with
    /// mass, its outputs keep the file's numbering (default: the DOFs with
    /// mass; a massless one is recovered statically, q_s = −K_ss⁻¹K_sm q_m),
    /// and `condensed_dofs` lists the others.
    ///
    /// Errors name the field: shapes (`stiffness`, `influence`, `damping`),
    /// `displacement_dofs`, `static_load.node`, `modes`, `mass` (too many
    /// DOFs unreduced), `damping_ratio`; [`PlantError::Modes`] when the
    /// eigensolver fails; `static_load` when K is not positive definite.
    pub fn build(&self) -> Result<BuiltModel> {
        let n = self.mass.dof();
        self.check_shapes(n)?;
        let massless = self.mass.massless();
        let outputs = self.outputs(n, massless)?;
        let labels: Vec<String> = outputs.iter().map(|d| format!("x{}", d + 1)).collect();
        let load = match self.static_load {
            None => None,
            Some(l) => {
                Some(unit(n, one_based("static_load.node", None, l.at, n, "DOF")?) * l.force)
            }
        };
        if massless.is_empty() {
            let pencil = Pencil {
                mass: self.mass.matrix(),
                stiffness: self.stiffness,
                influence: self.influence,
                damping: self.damping.clone(),
                lift: None,
            };
            return self.solve(&pencil, &outputs, labels, load);
        }
        let c = Condensation::new(self.stiffness, massless)?;
        if self.influence.nrows() == n && c.loads_massless(self.influence) {
            if let Some(&d) = outputs.iter().find(|&&d| c.coordinate(d).is_none()) {
                return Err(PlantError::Matrix {
                    field: "displacement_dofs",
                    rule: format!(
                        "DOF {} has no mass and the influence loads massless DOFs, so its \
                         displacement would follow the input directly (q_s = K_ss⁻¹(F_s u − \
                         K_sm q_m)), which an output of quell's models cannot: choose DOFs with mass",
                        d + 1
                    ),
                });
            }
        }
        let condensed_damping;
        let damping = match &self.damping {
            FeDamping::Ratios(z) => FeDamping::Ratios(z.clone()),
            FeDamping::Matrix(cm) => {
                if c.touches_massless(*cm) {
                    return Err(PlantError::Matrix {
                        field: "damping",
                        rule: "damps a massless DOF (a nonzero row or column where M has none): \
                               such a DOF moves by first-order dynamics and cannot be condensed \
                               statically; give it mass, or damping_ratio"
                            .into(),
                    });
                }
                condensed_damping = c.restrict(*cm, "damping")?;
                FeDamping::Matrix(condensed_damping.as_ref())
            }
        };
        let (m, k) = (
            c.restrict(self.mass.matrix(), "mass")?,
            c.stiffness(self.stiffness)?,
        );
        let f = c.influence(self.influence)?;
        let load = load.map(|f| c.influence(f.as_ref())).transpose()?;
        let pencil = Pencil {
            mass: m.as_ref(),
            stiffness: k.as_ref(),
            influence: f.as_ref(),
            damping,
            lift: Some(&c),
        };
        let mut built = self.solve(&pencil, &outputs, labels, load)?;
        built.model.condensed_dofs = massless.iter().map(|d| d + 1).collect();
        Ok(built)
    }

    fn solve(
        &self,
        pencil: &Pencil<'_>,
        outputs: &[usize],
        labels: Vec<String>,
        load: Option<Mat<f64>>,
    ) -> Result<BuiltModel> {
        match self.modes {
            None => self.unreduced(pencil, outputs, labels, load),
            Some(r) => self.reduced(pencil, r, outputs, labels, load),
        }
    }

    fn check_shapes(&self, n: usize) -> Result<()> {
        let shape = |field, expected_cols, (rows, cols)| PlantError::Shape {
            field,
            expected_rows: n,
            expected_cols,
            rows,
            cols,
        };
        let k = &self.stiffness;
        if k.nrows() != n || k.ncols() != n {
            return Err(shape("stiffness", n, (k.nrows(), k.ncols())));
        }
        let f = &self.influence;
        if f.nrows() != n {
            return Err(shape("influence", f.ncols(), (f.nrows(), f.ncols())));
        }
        if f.ncols() == 0 {
            return Err(PlantError::Matrix {
                field: "influence",
                rule: "needs at least one column (location)".into(),
            });
        }
        if let FeDamping::Matrix(c) = &self.damping {
            if c.nrows() != n || c.ncols() != n {
                return Err(shape("damping", n, (c.nrows(), c.ncols())));
            }
        }
        Ok(())
    }

    /// The 0-based output DOFs of the file: `displacement_dofs`, else every
    /// DOF with mass (every DOF of a model without massless ones).
    fn outputs(&self, n: usize, massless: &[usize]) -> Result<Vec<usize>> {
        const FIELD: &str = "displacement_dofs";
        let Some(list) = self.displacement_dofs else {
            return Ok((0..n)
                .filter(|d| massless.binary_search(d).is_err())
                .collect());
        };
        if list.is_empty() {
            return Err(PlantError::NoEntries {
                field: FIELD,
                what: "DOF",
            });
        }
        let mut out = Vec::with_capacity(list.len());
        for (i, &d) in list.iter().enumerate() {
            let d = one_based(FIELD, Some(i), d, n, "DOF")?;
            if out.contains(&d) {
                return Err(PlantError::Repeated {
                    field: FIELD,
                    index: i,
                    what: "DOF",
                    value: d + 1,
                });
            }
            out.push(d);
        }
        Ok(out)
    }

    fn unreduced(
        &self,
        p: &Pencil<'_>,
        outputs: &[usize],
        labels: Vec<String>,
        load: Option<Mat<f64>>,
    ) -> Result<BuiltModel> {
        let n = p.dof();
        check_dofs("mass", n)?;
        // A reader's symmetry check allows an exporter's rounding (entry-wise,
        // relative to the largest entry); the symmetric parts go on, so that
        // the plant's own (tighter, norm-wise) symmetry rule holds exactly.
        let symmetric = |mut a: Mat<f64>| {
            quell_linalg::symmetrise_in_place(a.as_mut());
            a
        };
        let m = symmetric(dense(p.mass));
        let k = symmetric(dense(p.stiffness));
        let c = match &p.damping {
            FeDamping::Matrix(c) => symmetric(dense(*c)),
            FeDamping::Ratios(z) => modal_damping_matrix(m.as_ref(), k.as_ref(), z)?,
        };
        let scale = p.scale();
        let system = SecondOrderSystem::new(m, c, k, p.influence.to_owned())?;
        let static_state = match load {
            None => None,
            Some(f) => Some(static_solve(system.stiffness(), f)?),
        };
        // Outputs are the file's DOFs: rows of the identity, or of L when condensed.
        let displacement = match p.lift {
            None => Mat::from_fn(outputs.len(), n, |i, j| {
                f64::from(u8::from(outputs[i] == j))
            }),
            Some(c) => {
                let all = c.lift(Mat::<f64>::identity(n, n).as_ref())?;
                Mat::from_fn(outputs.len(), n, |i, j| all[(outputs[i], j)])
            }
        };
        let mut model = Model::unreduced(
            ModelKind::FeModel,
            system,
            displacement,
            labels,
            self.mass.dof(),
        )?;
        // Physical coordinates keep every motion: a rigid-body mode can only
        // be included here (excluding needs the modal coordinates of `modes`).
        let omega_limit = rigid::RIGID_BODY_RTOL * scale.sqrt() / (2.0 * std::f64::consts::PI);
        let found = model
            .natural_frequencies_hz
            .iter()
            .take_while(|&&f| f < omega_limit)
            .count();
        if found > 0 && self.rigid_body_modes == RigidBodyModes::Exclude {
            return Err(PlantError::Matrix {
                field: "rigid_body_modes",
                rule: format!(
                    "the model has {found} rigid-body mode(s), which an unreduced model cannot \
                     exclude: give `modes` (a modal model of the elastic modes) or \
                     \"rigid_body_modes\": \"include\""
                ),
            });
        }
        model.natural_frequencies_hz[..found].fill(0.0);
        model.rigid_body = RigidBodySummary::of(found, self.rigid_body_modes);
        Ok(BuiltModel {
            model,
            static_state,
        })
    }

    fn reduced(
        &self,
        p: &Pencil<'_>,
        r: usize,
        outputs: &[usize],
        labels: Vec<String>,
        load: Option<Mat<f64>>,
    ) -> Result<BuiltModel> {
        let n = p.dof();
        // Every mode: no truncation, the dense eigensolver's n pairs.
        let every = r == n;
        if every && n > MAX_ALL_MODES {
            return Err(PlantError::ModeCount {
                field: "modes",
                max: MAX_ALL_MODES,
                dofs: Some(n),
                got: r,
            });
        }
        if !every {
            check_mode_count(r, Some(n))?;
        }
        let scale = p.scale();
        let policy = self.rigid_body_modes;
        // Room for the rigid-body modes an `exclude` drops.
        let want = |free: bool| {
            let extra = if free && policy == RigidBodyModes::Exclude {
                MAX_RIGID_BODY_MODES
            } else {
                0
            };
            (r + LOOKAHEAD + extra).min(n)
        };
        // The dense and the sparse eigenpairs are reduced alike: rigid-body
        // modes counted and treated, then (on the file's DOFs) signed and truncated.
        let mut found = 0;
        let mut to_modal = |pairs: Eigenpairs| {
            found = rigid::count(&pairs.values, scale);
            let pairs = rigid::treat(pairs, found, policy);
            if pairs.len() < r {
                return Err(PlantError::TooMany {
                    field: "modes",
                    requested: r,
                    available: pairs.len(),
                    of: "elastic modes (the rigid-body modes excluded)",
                });
            }
            let damping = modal_damping(&p.damping, &pairs);
            // ΦᵀF on the file's DOFs is Φ_mᵀ F̃ (F̃ = LᵀF).
            let influence = if p.lift.is_some() {
                self.influence
            } else {
                p.influence
            };
            reduce(&p.lifted(pairs)?, influence, outputs, r, &damping)
        };
        let (modal, static_state) = if n <= DENSE_EIGEN_LIMIT || every {
            let m = dense(p.mass);
            let k = dense(p.stiffness);
            let pairs =
                eigh_generalized(k.as_ref(), m.as_ref(), want(true)).map_err(PlantError::Modes)?;
            // The dense solver's vectors are good to u·λ_max/gap only; a
            // few subspace steps bring them to working accuracy (see `refine`).
            let pairs = if n <= DENSE_EIGEN_LIMIT {
                refine(k.as_ref(), m.as_ref(), &pairs, r)?
            } else {
                pairs
            };
            let modal = to_modal(pairs)?;
            let static_state = match load {
                None => None,
                Some(f) => {
                    let w = static_solve(k.as_ref(), f)?;
                    Some(project(&p.own_rows(&modal.shapes), m.as_ref(), &w))
                }
            };
            (modal, static_state)
        } else {
            let (m, k) = (p.mass, p.stiffness);
            // Lanczos needs fewer pairs than the size; n > DENSE_EIGEN_LIMIT ≥ r + 2.
            // σ = 0 unless K is singular (a free structure), then σ < 0.
            // K's factorisation is the test, and when K is positive definite
            // it is the eigensolver's K − 0·M and the static solve's too: a
            // big model is factored once.
            let held = factor_shifted(k, m, &LanczosOptions::default())
                .ok()
                .filter(SparseSymmetricSolver::is_positive_definite);
            let count = want(held.is_none()).min(n - 1);
            let pairs = match &held {
                Some(kf) => eigsh_factored(k, m, count, &LanczosOptions::default(), kf),
                None => {
                    let options = LanczosOptions {
                        sigma: rigid::shift(scale),
                        ..LanczosOptions::default()
                    };
                    eigsh_shift_invert(k, m, count, &options)
                }
            }
            .map_err(PlantError::Modes)?;
            let modal = to_modal(pairs)?;
            let static_state = match load {
                None => None,
                Some(mut w) => {
                    let static_error = |error| PlantError::StaticDeflection {
                        field: "static_load",
                        error,
                    };
                    // Not held: factored again for the error it names.
                    let solver = match held {
                        Some(kf) => kf,
                        None => SparseSymmetricSolver::new(k).map_err(static_error)?,
                    };
                    if !solver.is_positive_definite() {
                        return Err(not_held());
                    }
                    solver.solve_in_place(w.as_mut()).map_err(static_error)?;
                    let mw = sparse_times(m, &w);
                    let eta = p.own_rows(&modal.shapes).transpose() * &mw;
                    Some((0..eta.nrows()).map(|i| eta[(i, 0)]).collect())
                }
            };
            (modal, static_state)
        };
        let mut model = Model::reduced(ModelKind::FeModel, modal, labels, self.mass.dof());
        model.rigid_body = RigidBodySummary::of(found, policy);
        Ok(BuiltModel {
            model,
            static_state,
        })
    }
}

/// The modal damping of a reduced model: the ratios, or ΦᵀCΦ over the
/// modes the reduction will keep (a degenerate pair may add one, so the
/// projection covers every computed pair and the reduction trims it).
fn modal_damping(damping: &FeDamping<'_>, pairs: &Eigenpairs) -> ModalDamping {
    match damping {
        FeDamping::Ratios(z) => ModalDamping::Ratios(z.clone()),
        FeDamping::Matrix(c) => {
            let cphi = sparse_times(*c, &pairs.vectors);
            ModalDamping::Projected(pairs.vectors.transpose() * &cphi)
        }
    }
}

/// tr A of a sparse matrix.
fn trace(a: Sparse<'_>) -> f64 {
    (0..a.ncols())
        .map(|j| {
            a.row_idx_of_col(j)
                .zip(a.val_of_col(j))
                .filter(|(i, _)| *i == j)
                .map(|(_, v)| *v)
                .sum::<f64>()
        })
        .sum()
}

/// e_d (n×1): a unit load at DOF d (0-based), scaled by the force after.
fn unit(n: usize, d: usize) -> Mat<f64> {
    let mut v = Mat::zeros(n, 1);
    v[(d, 0)] = 1.0;
    v
}

/// The dense matrix of a sparse one: each stored entry added to a zero, the
/// same bits as quell-mtx's `to_dense` summing a file's entries.
fn dense(a: Sparse<'_>) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), a.ncols());
    for j in 0..a.ncols() {
        for (i, v) in a.row_idx_of_col(j).zip(a.val_of_col(j)) {
            out[(i, j)] += *v;
        }
    }
    out
}

/// A·X for sparse A and dense X.
fn sparse_times(a: Sparse<'_>, x: &Mat<f64>) -> Mat<f64> {
    let mut out = Mat::zeros(a.nrows(), x.ncols());
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        out.as_mut(),
        faer::Accum::Replace,
        a,
        x.as_ref(),
        1.0,
        faer::Par::Seq,
    );
    out
}

/// C = M Φ (2ZΩ) Φᵀ M over every mode: modal damping in physical coordinates
/// (Φ mass-normalised, so Φᵀ C Φ = 2ZΩ).
fn modal_damping_matrix(m: MatRef<'_, f64>, k: MatRef<'_, f64>, z: &[f64]) -> Result<Mat<f64>> {
    let n = m.nrows();
    if z.len() != 1 && z.len() != n {
        return Err(PlantError::RatioCount {
            field: "damping_ratio",
            modes: n,
            got: z.len(),
        });
    }
    check_ratios(z)?;
    let pairs = eigh_generalized(k, m, n).map_err(PlantError::Modes)?;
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
