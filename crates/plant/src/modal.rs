//! Modal reduction of a structural FE model.
//!
//! From the eigenpairs of K φ = ω² M φ on the free DOFs (mass-normalised,
//! φᵀMφ = 1), the `modes` lowest are kept, Φ = [φ₁ … φᵣ], and with q = Φ η
//! the model becomes the second-order system
//!
//! ```text
//!     I η̈ + C η̇ + Ω² η = Φᵀ F u,   C = 2 Z Ω (Z = diag ζ) or a given ΦᵀCΦ,
//! ```
//!
//! with state x = [η; η̇] (2r entries). Displacements for criteria and plots
//! are w = Φ_w η, Φ_w the rows of Φ at the translational DOFs.
//!
//! **Sign convention.** Each mode is signed so that its translational entry
//! of largest magnitude is positive. Ties (a symmetric structure has entries
//! of equal magnitude and opposite sign): among the entries within 1e-9
//! relative of the largest magnitude, the first in the order of
//! `displacement_dofs` (node order, so the lowest node) is made positive. A
//! mode with no translational motion at all is signed the same way over all
//! its entries.
//!
//! **Degenerate clusters.** A cluster of equal frequencies is never split by
//! the truncation: when more pairs than `modes` were computed and λᵣ₊₁ is
//! within 1e-6 relative of λᵣ, mode r+1 is kept too (and so on), with a
//! warning. Damping sized for `modes` modes is then an error.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use quell_linalg::Eigenpairs;

use crate::{rigid, PlantError, Result, SecondOrderSystem};

/// Relative gap below which two eigenvalues count as one (degenerate) cluster.
pub const CLUSTER_TOL: f64 = 1e-6;

/// Relative closeness to the largest magnitude within which translational
/// entries tie for the sign convention.
pub const SIGN_TIE_TOL: f64 = 1e-9;

/// How the modes are damped.
#[derive(Debug, Clone, PartialEq)]
pub enum ModalDamping {
    /// Modal damping ratios ζ: one entry for every kept mode, or one per kept
    /// mode (C = 2ζᵢωᵢ on the diagonal). Each finite, 0 ≤ ζ < 1: structural
    /// modes are underdamped (a few per cent), and a ζ ≥ 1 is almost always a
    /// per-cent value given as a fraction; an overdamped mode no longer
    /// vibrates, so it is refused rather than silently modelled.
    Ratios(Vec<f64>),
    /// A damping matrix already projected onto the modes, ΦᵀCΦ (r×r or
    /// larger: over every computed pair, of which the kept ones lead;
    /// symmetric, finite), e.g. from an FE file's C.
    Projected(Mat<f64>),
}

/// A modally reduced structure.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalModel {
    /// M = I, C (2ZΩ or ΦᵀCΦ), K = Ω², F = ΦᵀF; state x = [η; η̇].
    pub system: SecondOrderSystem,
    /// Natural frequencies ωᵢ = √λᵢ (rad/s), ascending, of the kept modes.
    pub omega: Vec<f64>,
    /// Φ, n_free × r: the kept mode shapes, mass-normalised and signed.
    pub shapes: Mat<f64>,
    /// Φ_w, m × r: the rows of Φ at the displacement DOFs (w = Φ_w η).
    pub displacement: Mat<f64>,
    /// What the reduction decided on its own (a cluster kept whole).
    pub warnings: Vec<String>,
}

/// Checks `modes` against the n free DOFs: 1 ≤ modes ≤ n.
pub(crate) fn check_modes(modes: usize, n: usize) -> Result<()> {
    if modes == 0 {
        return Err(PlantError::Value {
            field: "modes",
            rule: "must be at least 1",
            value: 0.0,
        });
    }
    if modes > n {
        return Err(PlantError::TooMany {
            field: "modes",
            requested: modes,
            available: n,
            of: "free DOFs",
        });
    }
    Ok(())
}

/// Sharpens eigenpairs of K φ = λ M φ by subspace (inverse) iteration with
/// Rayleigh–Ritz, started from `pairs`: each step solves K V = M Φ Λ, then
/// the small problem (VᵀKV) ψ = λ (VᵀMV) ψ and sets Φ ← V Ψ
/// (mass-normalised), until the first `modes` vectors (and any vector whose
/// value is within [`CLUSTER_TOL`] of the `modes`-th) leave the previous
/// subspace by less than [`SUBSPACE_TOL`] relative, at most
/// [`SUBSPACE_STEPS`] steps (then the last iterate is returned: it is never
/// worse than the start).
///
/// Why: a dense eigensolver's errors are about u·λ_max, so the lowest modes
/// of a fine mesh carry components of the others of relative size
/// u·λ_max/gap (1e-11 for a 20-element beam, 1e-8 for 80: mirror-symmetric
/// modes come out visibly asymmetric, and the modal inputs of mirrored
/// locations differ). Each step damps the component along an outside mode j
/// by λᵢ/λⱼ, and the Ritz step separates the vectors inside the subspace to
/// u·λ_k/gap. Two details keep the steps at that accuracy: the solve is
/// iteratively refined with a double-double residual (a plain solve is
/// itself off by u·λ_max/λⱼ along mode j), and VᵀKV is formed as Vᵀ(MΦΛ),
/// never by a product with K (which cancels catastrophically). The pairs
/// beyond `modes` (the guards) converge more slowly and only their values
/// matter (they show a cluster at the truncation).
///
/// A singular K (a structure no support holds) is shifted, K − σM with
/// σ < 0 as the `rigid` module chooses it, and the values shifted back.
///
/// Errors: shapes, K − σM still not positive definite (K indefinite), or
/// the small eigenproblem failing.
pub fn refine(
    stiffness: MatRef<'_, f64>,
    mass: MatRef<'_, f64>,
    pairs: &Eigenpairs,
    modes: usize,
) -> Result<Eigenpairs> {
    let n = stiffness.nrows();
    let count = pairs.len();
    for (field, a) in [("stiffness", stiffness), ("mass", mass)] {
        if a.nrows() != n || a.ncols() != n {
            return Err(PlantError::Shape {
                field,
                expected_rows: n,
                expected_cols: n,
                rows: a.nrows(),
                cols: a.ncols(),
            });
        }
    }
    if pairs.vectors.nrows() != n || pairs.vectors.ncols() != count {
        return Err(PlantError::Shape {
            field: "eigenvectors",
            expected_rows: n,
            expected_cols: count,
            rows: pairs.vectors.nrows(),
            cols: pairs.vectors.ncols(),
        });
    }
    if count == 0 {
        return Ok(pairs.clone());
    }
    // A free structure's K is singular (its Cholesky factor may still come
    // out, with rounding-sized pivots, and solve garbage): when the pairs
    // show a rigid-body mode, the steps work on K − σM (σ < 0, see
    // `rigid`), whose eigenvalues are λ − σ.
    let trace = |a: MatRef<'_, f64>| (0..n).map(|i| a[(i, i)]).sum::<f64>();
    let scale = rigid::lambda_scale(trace(stiffness), trace(mass));
    let shifted: Mat<f64>;
    let (k, sigma) = if rigid::count(&pairs.values, scale) > 0 {
        let sigma = rigid::shift(scale);
        shifted = stiffness - mass * sigma;
        (shifted.as_ref(), sigma)
    } else {
        (stiffness, 0.0)
    };
    let llt = k
        .llt(Side::Lower)
        .map_err(|_| quell_linalg::LinalgError::NotPositiveDefinite { what: "stiffness" })?;
    let k_columns = sparse_columns(k);
    let mut current = pairs.clone();
    for v in &mut current.values {
        *v -= sigma;
    }
    for _ in 0..SUBSPACE_STEPS {
        let next = subspace_step(&llt, &k_columns, mass, &current)?;
        let last = next.values[modes.clamp(1, count) - 1];
        let watched = next
            .values
            .iter()
            .take_while(|&&l| l <= last + CLUSTER_TOL * last.abs())
            .count();
        let change = departure(mass, &current.vectors, &next.vectors, watched);
        current = next;
        if change <= SUBSPACE_TOL {
            break;
        }
    }
    for v in &mut current.values {
        *v += sigma;
    }
    Ok(current)
}

/// Most subspace-iteration steps in [`refine`].
pub const SUBSPACE_STEPS: usize = 50;

/// Relative departure from the previous subspace below which [`refine`]
/// stops (a few hundred u: the rounding of one step is about n·u).
pub const SUBSPACE_TOL: f64 = 1e-13;

/// One step of [`refine`]: V = K⁻¹ M Φ Λ (refined), then Rayleigh–Ritz.
fn subspace_step(
    llt: &faer::linalg::solvers::Llt<f64>,
    stiffness: &[Vec<(usize, f64)>],
    mass: MatRef<'_, f64>,
    pairs: &Eigenpairs,
) -> Result<Eigenpairs> {
    // M Φ Λ = K V: the right-hand side, and K V without a product by K.
    let mut kv = mass * &pairs.vectors;
    for (j, &l) in pairs.values.iter().enumerate() {
        for i in 0..kv.nrows() {
            kv[(i, j)] *= l;
        }
    }
    // Two steps of refinement bring V to u relative even for cond K ~ 1e13.
    let mut v = llt.solve(&kv);
    for _ in 0..REFINEMENT_STEPS {
        v += llt.solve(&residual(stiffness, &v, &kv));
    }
    let mut kr = v.transpose() * &kv;
    let mut mr = v.transpose() * (mass * &v);
    quell_linalg::symmetrise_in_place(kr.as_mut());
    quell_linalg::symmetrise_in_place(mr.as_mut());
    let small = quell_linalg::eigh_generalized(kr.as_ref(), mr.as_ref(), pairs.len())?;
    Ok(Eigenpairs {
        values: small.values,
        vectors: &v * &small.vectors,
    })
}

/// max over the first `cols` columns y of `next` of ‖y − Φ Φᵀ M y‖_max / ‖y‖_max
/// (Φ = `old`, M-orthonormal): how far each left the old subspace. Rotations
/// inside it (sign flips, a degenerate cluster's arbitrary basis) do not count.
fn departure(mass: MatRef<'_, f64>, old: &Mat<f64>, next: &Mat<f64>, cols: usize) -> f64 {
    let y = next.subcols(0, cols);
    let outside = y - old * (old.transpose() * (mass * y));
    (0..cols)
        .map(|j| outside.col(j).norm_max() / y.col(j).norm_max())
        .fold(0.0, f64::max)
}

/// Steps of iterative refinement of V = K⁻¹ M Φ Λ in [`refine`].
const REFINEMENT_STEPS: usize = 2;

/// The nonzeros (row, value) of each column of A: FE matrices are banded, so
/// the residuals of [`refine`] cost nnz instead of n² per vector.
fn sparse_columns(a: MatRef<'_, f64>) -> Vec<Vec<(usize, f64)>> {
    (0..a.ncols())
        .map(|l| {
            (0..a.nrows())
                .filter(|&i| a[(i, l)] != 0.0)
                .map(|i| (i, a[(i, l)]))
                .collect()
        })
        .collect()
}

/// b − A x, column by column, accumulated in double-double (error-free
/// products and TwoSum, the Dot2 of Ogita, Rump & Oishi 2005) and rounded
/// once; A as [`sparse_columns`].
fn residual(a: &[Vec<(usize, f64)>], x: &Mat<f64>, b: &Mat<f64>) -> Mat<f64> {
    let n = b.nrows();
    let mut out = Mat::zeros(n, x.ncols());
    let mut sum = vec![0.0; n];
    let mut tail = vec![0.0; n];
    for j in 0..x.ncols() {
        for i in 0..n {
            sum[i] = b[(i, j)];
        }
        tail.fill(0.0);
        for (l, column) in a.iter().enumerate() {
            let xl = -x[(l, j)];
            for &(i, a_il) in column {
                let p = a_il * xl;
                let e = a_il.mul_add(xl, -p);
                let s = sum[i] + p;
                let bb = s - sum[i];
                tail[i] += (sum[i] - (s - bb)) + (p - bb) + e;
                sum[i] = s;
            }
        }
        for i in 0..n {
            out[(i, j)] = sum[i] + tail[i];
        }
    }
    out
}

/// Reduces an FE model to its lowest `modes` modes (more if a degenerate
/// cluster sits at the truncation, see the module docs).
///
/// `pairs`: from [`quell_linalg::eigh_generalized`] (dense) or
/// [`quell_linalg::lanczos`] (sparse), eigenvalues ascending and ≥ 0 (0: a kept rigid-body mode),
/// vectors mass-normalised (trusted: M is not passed), possibly more pairs
/// than `modes` — at least one more is needed to see a cluster.
/// `influence`: n_free × L load patterns. `displacement_dofs`: indices into
/// the free DOFs of the translational DOFs, in node order.
pub fn reduce(
    pairs: &Eigenpairs,
    influence: MatRef<'_, f64>,
    displacement_dofs: &[usize],
    modes: usize,
    damping: &ModalDamping,
) -> Result<ModalModel> {
    let n = pairs.vectors.nrows();
    let count = pairs.len();
    if pairs.vectors.ncols() != count {
        return Err(PlantError::Shape {
            field: "eigenvectors",
            expected_rows: n,
            expected_cols: count,
            rows: n,
            cols: pairs.vectors.ncols(),
        });
    }
    if influence.nrows() != n {
        return Err(PlantError::Shape {
            field: "influence",
            expected_rows: n,
            expected_cols: influence.ncols(),
            rows: influence.nrows(),
            cols: influence.ncols(),
        });
    }
    check_modes(modes, n)?;
    if modes > count {
        return Err(PlantError::TooMany {
            field: "modes",
            requested: modes,
            available: count,
            of: "eigenpairs computed",
        });
    }
    if let Some(&index) = displacement_dofs.iter().find(|&&d| d >= n) {
        return Err(PlantError::IndexOutOfRange {
            field: "displacement_dofs",
            index,
            count: n,
        });
    }
    let lambda = &pairs.values;
    for (index, &value) in lambda.iter().enumerate() {
        // 0 is a rigid-body mode kept by `rigid_body_modes: include`.
        if !(value.is_finite() && value >= 0.0) {
            return Err(PlantError::Parameter {
                field: "eigenvalues",
                index,
                rule: "must be finite and ≥ 0 (else an unstable mode)",
                value,
            });
        }
        if index > 0 && value < lambda[index - 1] {
            return Err(PlantError::Parameter {
                field: "eigenvalues",
                index,
                rule: "must be ascending",
                value,
            });
        }
    }

    let mut warnings = Vec::new();
    let same = |a: f64, b: f64| (b - a).abs() <= CLUSTER_TOL * a.abs();
    let mut kept = modes;
    while kept < count && same(lambda[kept - 1], lambda[kept]) {
        kept += 1;
    }
    if kept > modes {
        let mut first = modes - 1;
        while first > 0 && same(lambda[first - 1], lambda[first]) {
            first -= 1;
        }
        warnings.push(cluster_warning(first + 1, kept, lambda[modes - 1]));
        if kept == count && count < n {
            warnings.push(format!(
                "the cluster reaches the last of the {count} eigenpairs computed and may \
                 continue beyond them"
            ));
        }
    }

    let mut shapes = pairs.vectors.subcols(0, kept).to_owned();
    if !quell_linalg::is_finite(shapes.as_ref()) {
        return Err(PlantError::Matrix {
            field: "eigenvectors",
            rule: "every entry must be finite".into(),
        });
    }
    for j in 0..kept {
        if sign_anchor_negative(shapes.col(j), displacement_dofs) {
            for i in 0..n {
                shapes[(i, j)] = -shapes[(i, j)];
            }
        }
    }
    let omega: Vec<f64> = lambda[..kept].iter().map(|l| l.sqrt()).collect();
    let damping = damping_matrix(damping, &omega, modes)?;
    let stiffness = Mat::from_fn(kept, kept, |i, j| if i == j { lambda[i] } else { 0.0 });
    let modal_influence = shapes.transpose() * influence;
    let system = SecondOrderSystem::new(
        Mat::identity(kept, kept),
        damping,
        stiffness,
        modal_influence,
    )?;
    let displacement = Mat::from_fn(displacement_dofs.len(), kept, |i, j| {
        shapes[(displacement_dofs[i], j)]
    });
    Ok(ModalModel {
        system,
        omega,
        shapes,
        displacement,
        warnings,
    })
}

/// Whether the entry that anchors the sign convention is negative (the mode
/// must then be flipped).
fn sign_anchor_negative(phi: faer::ColRef<'_, f64>, displacement_dofs: &[usize]) -> bool {
    let all: Vec<usize>;
    let max_of = |rows: &[usize]| rows.iter().fold(0.0f64, |m, &i| m.max(phi[i].abs()));
    let mut rows = displacement_dofs;
    let mut largest = max_of(rows);
    if largest == 0.0 {
        all = (0..phi.nrows()).collect();
        rows = &all;
        largest = max_of(rows);
    }
    rows.iter()
        .map(|&i| phi[i])
        .find(|v| v.abs() >= largest * (1.0 - SIGN_TIE_TOL))
        .is_some_and(|v| v < 0.0)
}

/// The warning for the cluster of modes first … kept (1-based) kept whole.
fn cluster_warning(first: usize, kept: usize, lambda: f64) -> String {
    let hz = lambda.sqrt() / (2.0 * std::f64::consts::PI);
    let list = if kept - first == 1 {
        format!("modes {first} and {kept}")
    } else {
        let head: Vec<String> = (first..kept).map(|m| m.to_string()).collect();
        format!("modes {} and {kept}", head.join(", "))
    };
    let both = if kept - first == 1 {
        "both".to_owned()
    } else {
        format!("all {}", kept - first + 1)
    };
    format!(
        "{list} have equal frequencies ({} Hz): keeping {both}, {kept} modes",
        significant(hz, 4)
    )
}

/// `x` with `digits` significant digits, in fixed notation.
fn significant(x: f64, digits: i32) -> String {
    let magnitude = if x > 0.0 { x.log10().floor() as i32 } else { 0 };
    let decimals = (digits - 1 - magnitude).clamp(0, 12) as usize;
    format!("{x:.decimals$}")
}

/// Checks damping ratios (field `damping_ratio`): each finite, ≥ 0 and < 1;
/// a single one is named without an index.
pub(crate) fn check_ratios(zeta: &[f64]) -> Result<()> {
    const RULE: &str = "must be finite, ≥ 0 and < 1 (an overdamped mode is refused)";
    let ok = |z: f64| z.is_finite() && (0.0..1.0).contains(&z);
    match zeta {
        [z] if !ok(*z) => Err(PlantError::Value {
            field: "damping_ratio",
            rule: RULE,
            value: *z,
        }),
        _ => match zeta.iter().enumerate().find(|(_, &z)| !ok(z)) {
            Some((index, &value)) => Err(PlantError::Parameter {
                field: "damping_ratio",
                index,
                rule: RULE,
                value,
            }),
            None => Ok(()),
        },
    }
}

/// The kept×kept modal damping matrix; `modes` is the count asked for (the
/// size a per-mode list or matrix must have when no cluster widened it).
fn damping_matrix(damping: &ModalDamping, omega: &[f64], modes: usize) -> Result<Mat<f64>> {
    let kept = omega.len();
    let split = |field| PlantError::SplitCluster {
        field,
        modes,
        next: modes + 1,
        kept,
    };
    match damping {
        ModalDamping::Ratios(zeta) => {
            match zeta.len() {
                1 => check_ratios(zeta)?,
                len if len == kept => check_ratios(zeta)?,
                len if len == modes => return Err(split("damping_ratio")),
                got => {
                    return Err(PlantError::Length {
                        field: "damping_ratio",
                        expected: kept,
                        got,
                    })
                }
            }
            let z = |i: usize| if zeta.len() == 1 { zeta[0] } else { zeta[i] };
            Ok(Mat::from_fn(kept, kept, |i, j| {
                if i == j {
                    2.0 * z(i) * omega[i]
                } else {
                    0.0
                }
            }))
        }
        ModalDamping::Projected(c) => {
            let (rows, cols) = (c.nrows(), c.ncols());
            // ΦᵀCΦ over every computed pair may be given: the kept block leads.
            if rows >= kept && cols == rows {
                Ok(c.submatrix(0, 0, kept, kept).to_owned())
            } else if rows == modes && cols == modes {
                Err(split("damping"))
            } else {
                Err(PlantError::Shape {
                    field: "damping",
                    expected_rows: kept,
                    expected_cols: kept,
                    rows,
                    cols,
                })
            }
        }
    }
}
