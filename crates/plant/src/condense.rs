//! Static condensation of massless DOFs: a lumped mass matrix that gives
//! some DOFs (typically rotations) no mass at all.
//!
//! M is then singular, but only through DOFs s whose rows and columns of M
//! are zero. Their equations of motion have no inertia, K_sm q_m + K_ss q_s
//! = F_s u at every instant, so q_s = K_ss⁻¹ (F_s u − K_sm q_m) and the DOFs
//! with mass m obey, exactly,
//!
//! ```text
//!     M_mm q̈_m + C_mm q̇_m + K̃ q_m = F̃ u,   K̃ = K_mm − K_ms K_ss⁻¹ K_sm,   F̃ = F_m − K_ms K_ss⁻¹ F_s.
//! ```
//!
//! K_ss is factored once, sparse ([`SparseSymmetricSolver`]); K̃ is built
//! column block by column block from solves with it (it fills in wherever
//! two DOFs with mass are linked through massless ones, and is refused above
//! [`MAX_CONDENSED_ENTRIES`]). The map L = [I; −K_ss⁻¹K_sm] (the file's
//! DOFs from q_m, [`Condensation::lift`]) gives a massless DOF's displacement,
//! a mode shape on every DOF of the file, and F̃ = LᵀF.

use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Mat, MatRef};
use quell_linalg::lanczos::SparseSymmetricSolver;

use crate::{PlantError, Result};

/// A sparse matrix in compressed columns, full storage (both triangles).
type Sparse<'a> = SparseColMatRef<'a, usize, f64>;

/// Most stored entries of the condensed stiffness K̃ (as many as a dense
/// K̃ of about 4 500 DOFs with mass: some 300 MB while it is assembled).
pub const MAX_CONDENSED_ENTRIES: usize = 20_000_000;

/// Columns of K_sm solved at once while K̃ is assembled.
const BLOCK: usize = 64;

/// The DOFs (0-based, ascending) whose row and column of `m` hold no
/// nonzero entry: no mass at all.
pub(crate) fn massless_dofs(m: Sparse<'_>) -> Vec<usize> {
    let n = m.ncols();
    let mut massive = vec![false; n];
    for j in 0..n {
        for (i, v) in m.row_idx_of_col(j).zip(m.val_of_col(j)) {
            if *v != 0.0 {
                massive[i] = true;
                massive[j] = true;
            }
        }
    }
    (0..n).filter(|&j| !massive[j]).collect()
}

/// `a` on the DOFs `rows` × `cols` (0-based, ascending), entries kept as
/// stored; a failure (out of memory) names `field`.
pub(crate) fn submatrix(
    a: Sparse<'_>,
    rows: &[Option<usize>],
    cols: &[usize],
    field: &'static str,
) -> Result<SparseColMat<usize, f64>> {
    let nrows = rows.iter().flatten().count();
    let mut t = Vec::new();
    for (c, &j) in cols.iter().enumerate() {
        for (i, v) in a.row_idx_of_col(j).zip(a.val_of_col(j)) {
            if let Some(r) = rows[i] {
                t.push(Triplet::new(r, c, *v));
            }
        }
    }
    SparseColMat::try_new_from_triplets(nrows, cols.len(), &t).map_err(|e| PlantError::Matrix {
        field,
        rule: format!("its part on the DOFs with(out) mass: {e:?}"),
    })
}

/// Where each DOF of the file goes: its index among the DOFs with mass
/// (`Some` in `kept`) and among the massless ones (`Some` in `massless`).
fn positions(n: usize, dofs: &[usize]) -> Vec<Option<usize>> {
    let mut at = vec![None; n];
    for (p, &d) in dofs.iter().enumerate() {
        at[d] = Some(p);
    }
    at
}

/// The DOFs with mass (those not in `massless`, ascending) and each DOF's
/// index among them.
pub(crate) fn with_mass(n: usize, massless: &[usize]) -> (Vec<usize>, Vec<Option<usize>>) {
    let out = positions(n, massless);
    let kept: Vec<usize> = (0..n).filter(|&d| out[d].is_none()).collect();
    let at = positions(n, &kept);
    (kept, at)
}

/// The static condensation of a model's massless DOFs (see the module docs).
pub struct Condensation {
    n: usize,
    kept: Vec<usize>,
    massless: Vec<usize>,
    at_kept: Vec<Option<usize>>,
    at_massless: Vec<Option<usize>>,
    /// K_ss, factored.
    k_ss: SparseSymmetricSolver,
    /// K_sm (massless × kept) and K_ms = K_smᵀ (kept × massless).
    k_sm: SparseColMat<usize, f64>,
    k_ms: SparseColMat<usize, f64>,
}

impl std::fmt::Debug for Condensation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Condensation")
            .field("n", &self.n)
            .field("massless", &self.massless.len())
            .finish_non_exhaustive()
    }
}

impl Condensation {
    /// Factors K_ss of the `massless` DOFs (0-based, ascending, not all of
    /// them). Errors name `stiffness`: K_ss must be positive definite (each
    /// massless DOF held elastically), else q_s does not follow from q_m.
    pub fn new(k: Sparse<'_>, massless: &[usize]) -> Result<Self> {
        let n = k.nrows();
        let (kept, at_kept) = with_mass(n, massless);
        let at_massless = positions(n, massless);
        let k_ss = submatrix(k, &at_massless, massless, "stiffness")?;
        let refuse = |why: String| PlantError::Matrix {
            field: "stiffness",
            rule: format!(
                "the {} massless DOFs (zero rows and columns of M) are condensed out statically, \
                 which needs their stiffness K_ss positive definite (each held elastically by \
                 the structure): {why}",
                massless.len()
            ),
        };
        let k_ss = match SparseSymmetricSolver::new(k_ss.as_ref()) {
            Ok(f) if f.is_positive_definite() => f,
            Ok(f) => return Err(refuse(format!("{} negative pivots", f.negative_pivots()))),
            Err(e) => return Err(refuse(e.to_string())),
        };
        Ok(Self {
            n,
            k_sm: submatrix(k, &at_massless, &kept, "stiffness")?,
            k_ms: submatrix(k, &at_kept, massless, "stiffness")?,
            kept,
            massless: massless.to_vec(),
            at_kept,
            at_massless,
            k_ss,
        })
    }

    /// The DOFs with mass (0-based, ascending): the condensed model's coordinates.
    pub fn kept(&self) -> &[usize] {
        &self.kept
    }

    /// The massless DOFs (0-based, ascending).
    pub fn massless(&self) -> &[usize] {
        &self.massless
    }

    /// The coordinate of DOF `dof` (0-based) in the condensed model, if it has mass.
    pub fn coordinate(&self, dof: usize) -> Option<usize> {
        self.at_kept[dof]
    }

    /// `a` (n × n, the matrix of `field`) on the DOFs with mass.
    pub fn restrict(&self, a: Sparse<'_>, field: &'static str) -> Result<SparseColMat<usize, f64>> {
        submatrix(a, &self.at_kept, &self.kept, field)
    }

    /// Whether a matrix of n rows has a nonzero entry in a massless DOF's row
    /// (or, square, in its column).
    pub fn touches_massless(&self, a: Sparse<'_>) -> bool {
        (0..a.ncols()).any(|j| {
            a.row_idx_of_col(j).zip(a.val_of_col(j)).any(|(i, v)| {
                *v != 0.0 && (self.at_massless[i].is_some() || self.at_massless[j].is_some())
            })
        })
    }

    /// Whether the load patterns `f` (n × L) load a massless DOF.
    pub fn loads_massless(&self, f: MatRef<'_, f64>) -> bool {
        self.massless
            .iter()
            .any(|&d| (0..f.ncols()).any(|j| f[(d, j)] != 0.0))
    }

    /// K_ss⁻¹ K_sm X (massless × c) for X on the DOFs with mass.
    fn solve_massless(&self, x: MatRef<'_, f64>) -> Result<Mat<f64>> {
        let mut y = Mat::zeros(self.massless.len(), x.ncols());
        sparse_times(self.k_sm.as_ref(), x, y.as_mut());
        self.k_ss.solve_in_place(y.as_mut()).map_err(condensation)?;
        Ok(y)
    }

    /// L X (n × c) for X on the DOFs with mass (n_m × c): X on those DOFs,
    /// −K_ss⁻¹ K_sm X on the massless ones — the file's DOFs at rest under
    /// no load on the massless ones.
    pub fn lift(&self, x: MatRef<'_, f64>) -> Result<Mat<f64>> {
        let y = self.solve_massless(x)?;
        Ok(Mat::from_fn(self.n, x.ncols(), |i, j| {
            match (self.at_kept[i], self.at_massless[i]) {
                (Some(p), _) => x[(p, j)],
                (None, Some(p)) => -y[(p, j)],
                (None, None) => unreachable!("every DOF has mass or not"),
            }
        }))
    }

    /// F̃ = F_m − K_ms K_ss⁻¹ F_s = LᵀF (n_m × L) for F (n × L).
    pub fn influence(&self, f: MatRef<'_, f64>) -> Result<Mat<f64>> {
        let mut f_s = Mat::from_fn(self.massless.len(), f.ncols(), |i, j| {
            f[(self.massless[i], j)]
        });
        self.k_ss
            .solve_in_place(f_s.as_mut())
            .map_err(condensation)?;
        let mut out = Mat::from_fn(self.kept.len(), f.ncols(), |i, j| f[(self.kept[i], j)]);
        let mut coupling = Mat::zeros(self.kept.len(), f.ncols());
        sparse_times(self.k_ms.as_ref(), f_s.as_ref(), coupling.as_mut());
        out -= &coupling;
        Ok(out)
    }

    /// K̃ = K_mm − K_ms K_ss⁻¹ K_sm, sparse, symmetric (the mean of the
    /// computed entry and its mirror). Refused (naming `mass`) above
    /// [`MAX_CONDENSED_ENTRIES`] stored entries.
    pub fn stiffness(&self, k: Sparse<'_>) -> Result<SparseColMat<usize, f64>> {
        let n_m = self.kept.len();
        let k_mm = self.restrict(k, "stiffness")?;
        let mut t: Vec<Triplet<usize, usize, f64>> = Vec::new();
        let mut start = 0;
        while start < n_m {
            let width = BLOCK.min(n_m - start);
            let e = Mat::from_fn(n_m, width, |i, j| f64::from(u8::from(i == start + j)));
            let y = self.solve_massless(e.as_ref())?;
            let mut coupling = Mat::zeros(n_m, width);
            sparse_times(self.k_ms.as_ref(), y.as_ref(), coupling.as_mut());
            for c in 0..width {
                let j = start + c;
                let mut col = coupling.col(c).to_owned();
                col *= faer::Scale(-1.0);
                for (i, v) in k_mm
                    .as_ref()
                    .row_idx_of_col(j)
                    .zip(k_mm.as_ref().val_of_col(j))
                {
                    col[i] += *v;
                }
                for (i, &v) in col.iter().enumerate() {
                    if v != 0.0 {
                        t.push(Triplet::new(i, j, 0.5 * v));
                        t.push(Triplet::new(j, i, 0.5 * v));
                    }
                }
            }
            if t.len() > 2 * MAX_CONDENSED_ENTRIES {
                return Err(PlantError::Matrix {
                    field: "mass",
                    rule: format!(
                        "condensing its {} massless DOFs statically couples the {n_m} DOFs with \
                         mass into more than {MAX_CONDENSED_ENTRIES} stiffness entries; give \
                         those DOFs a (lumped rotary) mass, or condense in the FE software",
                        self.massless.len()
                    ),
                });
            }
            start += width;
        }
        SparseColMat::try_new_from_triplets(n_m, n_m, &t).map_err(|e| PlantError::Matrix {
            field: "stiffness",
            rule: format!("the condensed stiffness: {e:?}"),
        })
    }
}

/// A failed solve with K_ss, which was factored positive definite.
fn condensation(e: quell_linalg::LinalgError) -> PlantError {
    PlantError::Matrix {
        field: "stiffness",
        rule: format!("static condensation of the massless DOFs: {e}"),
    }
}

/// out = A·X for sparse A and dense X.
fn sparse_times(a: Sparse<'_>, x: MatRef<'_, f64>, out: faer::MatMut<'_, f64>) {
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        out,
        faer::Accum::Replace,
        a,
        x,
        1.0,
        faer::Par::Seq,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sparse(a: &Mat<f64>) -> SparseColMat<usize, f64> {
        quell_test_support::sparse(a.as_ref())
    }

    /// A 3-DOF chain whose middle DOF is massless: K̃ is the series spring,
    /// F̃ the load carried through, L the static interpolation.
    #[test]
    fn a_massless_middle_node_becomes_series_springs() {
        // Springs k1 = 2 (wall–0), k2 = 3 (0–1), k3 = 6 (1–2), k4 = 1 (2–wall).
        let k = Mat::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) => 5.0,
            (1, 1) => 9.0,
            (2, 2) => 7.0,
            (0, 1) | (1, 0) => -3.0,
            (1, 2) | (2, 1) => -6.0,
            _ => 0.0,
        });
        let m = Mat::from_fn(3, 3, |i, j| if i == j && i != 1 { 1.0 } else { 0.0 });
        let (ks, ms) = (sparse(&k), sparse(&m));
        assert_eq!(massless_dofs(ms.as_ref()), [1]);
        let c = Condensation::new(ks.as_ref(), &[1]).unwrap();
        assert_eq!(c.kept(), [0, 2]);
        assert_eq!(c.coordinate(2), Some(1));
        assert_eq!(c.coordinate(1), None);
        let kt = c.stiffness(ks.as_ref()).unwrap().to_dense();
        // k2, k3 in series: 3·6/9 = 2.
        let expected = [[2.0 + 2.0, -2.0], [-2.0, 2.0 + 1.0]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((kt[(i, j)] - expected[i][j]).abs() < 1e-14, "{i},{j}");
            }
        }
        // A unit load on the massless DOF splits 3:6 between its neighbours.
        let f = Mat::from_fn(3, 1, |i, _| f64::from(u8::from(i == 1)));
        let ft = c.influence(f.as_ref()).unwrap();
        assert!((ft[(0, 0)] - 1.0 / 3.0).abs() < 1e-15 && (ft[(1, 0)] - 2.0 / 3.0).abs() < 1e-15);
        assert!(c.loads_massless(f.as_ref()));
        // q_1 = (3 q_0 + 6 q_2) / 9.
        let x = Mat::from_fn(2, 1, |i, _| [0.9, 0.0][i]);
        let full = c.lift(x.as_ref()).unwrap();
        assert!((full[(1, 0)] - 0.3).abs() < 1e-15);
        assert!(c.touches_massless(ks.as_ref()) && !c.touches_massless(ms.as_ref()));
    }

    #[test]
    fn a_massless_dof_held_by_nothing_is_refused_naming_the_stiffness() {
        let k = Mat::from_fn(2, 2, |i, j| if i == j && i == 0 { 1.0 } else { 0.0 });
        let e = Condensation::new(sparse(&k).as_ref(), &[1]).unwrap_err();
        assert!(
            e.to_string().starts_with("stiffness: the 1 massless DOFs"),
            "{e}"
        );
    }
}
