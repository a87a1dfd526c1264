//! What sensors measure and where process noise enters, in the controller's
//! coordinates of a [`Model`]: the matrices a Kalman filter is designed with.
//!
//! Numbering is `static_load`'s: a beam's nodes 0 … E, a chain's masses
//! 1 … n, a second-order plant's or an FE model's DOFs 1 … n. A modal model
//! measures and is pushed through its mode shapes, y = e_jᵀ Φ η, available
//! at its displacement outputs (a reduced FE model's `displacement_dofs`).

use faer::linalg::solvers::Solve;
use faer::Mat;

use crate::model::one_based;
use crate::{Model, PlantError, Result};

/// What a sensor reads of the coordinate it looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorKind {
    /// y = cᵀ q.
    Displacement,
    /// y = cᵀ q̇.
    Velocity,
}

impl Model {
    /// Row j (one per location, L × 2n): the collocated sensor of location
    /// j + 1, y = f_ℓᵀ q (or f_ℓᵀ q̇) with its own force pattern f_ℓ, in the
    /// model's coordinates (the modal input Φᵀf_ℓ for a modal model): a
    /// chain element's elongation, a patch's slope difference times Ka.
    pub fn collocated_outputs(&self, kind: SensorKind) -> Mat<f64> {
        let f = self.system.influence();
        let n = self.coordinates();
        self.rows_as(kind, &Mat::from_fn(f.ncols(), n, |i, j| f[(j, i)]))
    }

    /// The sensors at `dofs` (p × 2n; the field `field` names the list).
    ///
    /// Errors: an entry outside the numbering, a beam node held by a
    /// support, a reduced model's DOF that is not a displacement output, an
    /// empty list, a repeated entry.
    pub fn dof_outputs(
        &self,
        field: &'static str,
        dofs: &[usize],
        kind: SensorKind,
    ) -> Result<Mat<f64>> {
        let rows = self.coordinate_rows(field, dofs)?;
        Ok(self.rows_as(kind, &rows))
    }

    /// The continuous input matrix (2n × d, x = [q; q̇]) of unit forces at
    /// `dofs` (`None`: every displacement output), [0; M⁻¹ F_d] with F_d
    /// their pattern in the model's coordinates.
    pub fn force_inputs(&self, field: &'static str, dofs: Option<&[usize]>) -> Result<Mat<f64>> {
        let f = match dofs {
            Some(d) => self.coordinate_rows(field, d)?,
            None => self.displacement.clone(),
        };
        // F_d (coordinates × d) = rowsᵀ; M⁻¹F_d by a Cholesky solve (M ≻ 0).
        let f_d = f.transpose().to_owned();
        let chol = self
            .system
            .mass()
            .llt(faer::Side::Lower)
            .map_err(|_| PlantError::Matrix {
                field: "mass",
                rule: "must be positive definite".into(),
            })?;
        let minv_f = chol.solve(&f_d);
        let n = self.coordinates();
        Ok(Mat::from_fn(2 * n, f_d.ncols(), |i, j| {
            if i < n {
                0.0
            } else {
                minv_f[(i - n, j)]
            }
        }))
    }

    /// [rows 0] (displacement) or [0 rows] (velocity), p × 2n.
    fn rows_as(&self, kind: SensorKind, rows: &Mat<f64>) -> Mat<f64> {
        let n = self.coordinates();
        Mat::from_fn(rows.nrows(), 2 * n, |i, j| match (kind, j < n) {
            (SensorKind::Displacement, true) => rows[(i, j)],
            (SensorKind::Velocity, false) => rows[(i, j - n)],
            _ => 0.0,
        })
    }

    /// Row i: e_{dofs[i]}ᵀ in the model's coordinates (p × n).
    fn coordinate_rows(&self, field: &'static str, dofs: &[usize]) -> Result<Mat<f64>> {
        if dofs.is_empty() {
            return Err(PlantError::NoEntries { field, what: "DOF" });
        }
        let n = self.coordinates();
        let mut rows = Mat::zeros(dofs.len(), n);
        for (i, &d) in dofs.iter().enumerate() {
            if dofs[..i].contains(&d) {
                return Err(PlantError::Repeated {
                    field,
                    index: i,
                    what: "DOF",
                    value: d,
                });
            }
            match self.output_row(field, i, d)? {
                Some(r) => {
                    for j in 0..n {
                        rows[(i, j)] = self.displacement[(r, j)];
                    }
                }
                None => rows[(i, d - 1)] = 1.0,
            }
        }
        Ok(rows)
    }

    /// The displacement output that is `dof` (`None`: a physical model's
    /// coordinate dof − 1, checked in range).
    fn output_row(&self, field: &'static str, index: usize, dof: usize) -> Result<Option<usize>> {
        if let Some(beam) = &self.beam {
            let last = beam.node_positions.len().saturating_sub(1);
            if dof > last {
                return Err(PlantError::NotIn {
                    field,
                    index: Some(index),
                    what: "node",
                    first: 0,
                    last,
                    got: dof,
                });
            }
            return beam
                .displacement_nodes
                .iter()
                .position(|&n| n == dof)
                .map(Some)
                .ok_or(PlantError::HeldNode { field, node: dof });
        }
        // A condensed model's coordinates are not the file's DOFs: look its outputs up.
        if !self.modal && self.condensed_dofs.is_empty() {
            one_based(field, Some(index), dof, self.coordinates(), "DOF")?;
            return Ok(None);
        }
        one_based(field, Some(index), dof, self.dofs, "DOF")?;
        // A reduced FE model's outputs are labelled x<DOF> (fe.rs).
        let label = format!("x{dof}");
        self.displacement_labels
            .iter()
            .position(|l| *l == label)
            .map(Some)
            .ok_or_else(|| PlantError::Matrix {
                field,
                rule: format!(
                    "DOF {dof} (entry {index}) is not a displacement output of the {} model \
                     (add it to displacement_dofs)",
                    if self.modal { "reduced" } else { "condensed" }
                ),
            })
    }
}
