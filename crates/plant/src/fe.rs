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
//!
//! A static load's deflection K⁻¹f is solved on the physical K (dense or
//! sparse alike) and, for a reduced model, projected on the kept modes, ΦᵀMw.

use faer::sparse::SparseColMatRef;
use faer::{Mat, MatRef};
use quell_linalg::lanczos::{eigsh_shift_invert, LanczosOptions, SparseSymmetricSolver};
use quell_linalg::{eigh_generalized, Eigenpairs};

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

/// Extra eigenpairs computed beyond `modes`, so that a degenerate pair at
/// the truncation is seen (and kept whole) rather than split.
const LOOKAHEAD: usize = 2;

/// A sparse matrix in compressed columns, full storage (both triangles).
pub type Sparse<'a> = SparseColMatRef<'a, usize, f64>;

/// A mass matrix checked square and positive definite, once: the check is
/// a sparse factorisation, and a reader wants it (naming its file) before
/// the other matrices are read.
#[derive(Debug, Clone, Copy)]
pub struct MassMatrix<'a> {
    mass: Sparse<'a>,
}

impl<'a> MassMatrix<'a> {
    /// Checks M (field `mass`): square, not empty, positive definite. The
    /// eigensolvers would fail without naming M, and Lanczos does not see an
    /// indefinite or singular M among the modes it does not compute.
    pub fn new(mass: Sparse<'a>) -> Result<Self> {
        let (rows, cols) = (mass.nrows(), mass.ncols());
        if rows == 0 || rows != cols {
            return Err(PlantError::Matrix {
                field: "mass",
                rule: format!("must be square and not empty, got {rows}×{cols}"),
            });
        }
        let definite = SparseSymmetricSolver::new(mass).is_ok_and(|f| f.is_positive_definite());
        if !definite {
            return Err(PlantError::Matrix {
                field: "mass",
                rule: "must be positive definite (every motion has kinetic energy); a singular M \
                       (e.g. massless rotations of a lumped mass matrix) must be condensed out first"
                    .into(),
            });
        }
        Ok(Self { mass })
    }

    /// M.
    pub fn matrix(&self) -> Sparse<'a> {
        self.mass
    }

    /// Its order n, the model's DOFs.
    pub fn dof(&self) -> usize {
        self.mass.nrows()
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
    /// Modes to keep (1 … min([`MAX_DOF`](crate::MAX_DOF), n)), or `None` for the unreduced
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

impl FeModelSpec<'_> {
    /// Builds the model (kind `fe_model`, output labels `x<DOF>`) and the
    /// static deflection.
    ///
    /// Errors name the field: shapes (`stiffness`, `influence`, `damping`),
    /// `displacement_dofs`, `static_load.node`, `modes`, `mass` (too many
    /// DOFs unreduced), `damping_ratio`; [`PlantError::Modes`] when the
    /// eigensolver fails; `static_load` when K is not positive definite.
    pub fn build(&self) -> Result<BuiltModel> {
        let n = self.mass.dof();
        self.check_shapes(n)?;
        let outputs = self.outputs(n)?;
        let labels: Vec<String> = outputs.iter().map(|d| format!("x{}", d + 1)).collect();
        let load = match self.static_load {
            None => None,
            Some(l) => Some((
                one_based("static_load.node", None, l.at, n, "DOF")?,
                l.force,
            )),
        };
        match self.modes {
            None => self.unreduced(n, &outputs, labels, load),
            Some(r) => self.reduced(n, r, &outputs, labels, load),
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

    /// The 0-based output DOFs.
    fn outputs(&self, n: usize) -> Result<Vec<usize>> {
        const FIELD: &str = "displacement_dofs";
        let Some(list) = self.displacement_dofs else {
            return Ok((0..n).collect());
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
        n: usize,
        outputs: &[usize],
        labels: Vec<String>,
        load: Option<(usize, f64)>,
    ) -> Result<BuiltModel> {
        check_dofs("mass", n)?;
        // A reader's symmetry check allows an exporter's rounding (entry-wise,
        // relative to the largest entry); the symmetric parts go on, so that
        // the plant's own (tighter, norm-wise) symmetry rule holds exactly.
        let symmetric = |mut a: Mat<f64>| {
            quell_linalg::symmetrise_in_place(a.as_mut());
            a
        };
        let m = symmetric(dense(self.mass.matrix()));
        let k = symmetric(dense(self.stiffness));
        let c = match &self.damping {
            FeDamping::Matrix(c) => symmetric(dense(*c)),
            FeDamping::Ratios(z) => modal_damping_matrix(m.as_ref(), k.as_ref(), z)?,
        };
        let scale = rigid::lambda_scale(trace(self.stiffness), trace(self.mass.matrix()));
        let system = SecondOrderSystem::new(m, c, k, self.influence.to_owned())?;
        let static_state = match load {
            None => None,
            Some((d, value)) => Some(static_solve(system.stiffness(), unit(n, d) * value)?),
        };
        let displacement = Mat::from_fn(outputs.len(), n, |i, j| {
            f64::from(u8::from(outputs[i] == j))
        });
        let mut model = Model::unreduced(ModelKind::FeModel, system, displacement, labels, n)?;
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
        n: usize,
        r: usize,
        outputs: &[usize],
        labels: Vec<String>,
        load: Option<(usize, f64)>,
    ) -> Result<BuiltModel> {
        check_mode_count(r, Some(n))?;
        let scale = rigid::lambda_scale(trace(self.stiffness), trace(self.mass.matrix()));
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
        // modes counted and treated, then signed and truncated.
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
            let damping = self.modal_damping(&pairs);
            reduce(&pairs, self.influence, outputs, r, &damping)
        };
        let (modal, static_state) = if n <= DENSE_EIGEN_LIMIT {
            let m = dense(self.mass.matrix());
            let k = dense(self.stiffness);
            let pairs =
                eigh_generalized(k.as_ref(), m.as_ref(), want(true)).map_err(PlantError::Modes)?;
            // The dense solver's vectors are good to u·λ_max/gap only; a
            // few subspace steps bring them to working accuracy (see `refine`).
            let pairs = refine(k.as_ref(), m.as_ref(), &pairs, r)?;
            let modal = to_modal(pairs)?;
            let static_state = match load {
                None => None,
                Some((d, value)) => {
                    let w = static_solve(k.as_ref(), unit(n, d) * value)?;
                    Some(project(&modal.shapes, m.as_ref(), &w))
                }
            };
            (modal, static_state)
        } else {
            let (m, k) = (self.mass.matrix(), self.stiffness);
            // Lanczos needs fewer pairs than the size; n > DENSE_EIGEN_LIMIT ≥ r + 2.
            // σ = 0 unless K is singular (a free structure), then σ < 0.
            let held = SparseSymmetricSolver::new(k).is_ok_and(|f| f.is_positive_definite());
            let options = LanczosOptions {
                sigma: if held { 0.0 } else { rigid::shift(scale) },
                ..LanczosOptions::default()
            };
            let pairs = eigsh_shift_invert(k, m, want(!held).min(n - 1), &options)
                .map_err(PlantError::Modes)?;
            let modal = to_modal(pairs)?;
            let static_state = match load {
                None => None,
                Some((d, value)) => {
                    let static_error = |error| PlantError::StaticDeflection {
                        field: "static_load",
                        error,
                    };
                    let solver = SparseSymmetricSolver::new(k).map_err(static_error)?;
                    if !solver.is_positive_definite() {
                        return Err(not_held());
                    }
                    let mut w = unit(n, d) * value;
                    solver.solve_in_place(w.as_mut()).map_err(static_error)?;
                    let mw = sparse_times(m, &w);
                    let eta = modal.shapes.transpose() * &mw;
                    Some((0..eta.nrows()).map(|i| eta[(i, 0)]).collect())
                }
            };
            (modal, static_state)
        };
        let mut model = Model::reduced(ModelKind::FeModel, modal, labels, n);
        model.rigid_body = RigidBodySummary::of(found, policy);
        Ok(BuiltModel {
            model,
            static_state,
        })
    }

    /// The modal damping of a reduced model: the ratios, or ΦᵀCΦ over the
    /// modes the reduction will keep (a degenerate pair may add one, so the
    /// projection covers every computed pair and the reduction trims it).
    fn modal_damping(&self, pairs: &Eigenpairs) -> ModalDamping {
        match &self.damping {
            FeDamping::Ratios(z) => ModalDamping::Ratios(z.clone()),
            FeDamping::Matrix(c) => {
                let cphi = sparse_times(*c, &pairs.vectors);
                ModalDamping::Projected(pairs.vectors.transpose() * &cphi)
            }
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
