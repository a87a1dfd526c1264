//! [`SparseSymmetricSolver`]: one sparse LLᵀ or LDLᵀ factorisation of a
//! symmetric matrix, its pivot check, and solves in faer workspaces.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal, LdltRef, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::SparseColMatRef;
use faer::{Conj, MatMut, Par, Side};

use super::ordering::nested_dissection;
use super::sparse::{check_finite, diagonal};
use crate::{LinalgError, Result};

/// [`FillOrdering::Auto`] takes nested dissection from this order on, AMD
/// below: measured on BFS plates (docs/performance.md), nested dissection's
/// factor is 5 % larger than AMD's at 14 400 DOFs and 3.5 % smaller at
/// 250 000.
pub const NESTED_DISSECTION_MIN_DIM: usize = 100_000;

/// The fill-reducing ordering of a sparse factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FillOrdering {
    /// Nested dissection from [`NESTED_DISSECTION_MIN_DIM`] rows on, AMD below.
    #[default]
    Auto,
    /// Approximate minimum degree (faer's AMD).
    Amd,
    /// Nested dissection of the matrix graph (multilevel vertex separators,
    /// `ordering.rs`).
    NestedDissection,
}

/// A pivot dᵢ with |dᵢ| ≤ `PIVOT_RTOL · |aᵢᵢ|` marks the matrix singular.
/// A free-free structure's rigid-body pivots come out at ~1e-16–1e-13 of
/// their diagonal; the smallest pivot of a nonsingular stiffness is about
/// λ_min / a_max ≥ 1 / cond, so cond up to ~1e11 passes.
const PIVOT_RTOL: f64 = 1e-11;

#[derive(Debug, Clone)]
enum Numeric {
    Llt(Vec<f64>),
    Ldlt(Vec<f64>),
}

/// Sparse factorisation of a symmetric nonsingular matrix A, for solving
/// A X = B with many right-hand sides.
///
/// LLᵀ (Cholesky) when A is positive definite, else LDLᵀ without pivoting
/// beyond the AMD fill-reducing order (as for shifted pencils K − σM in FE
/// eigensolvers); the pivots are checked against the diagonal of A, so a
/// numerically singular A is refused rather than solved with garbage.
#[derive(Debug)]
pub struct SparseSymmetricSolver {
    symbolic: SymbolicCholesky<usize>,
    numeric: Numeric,
    negative_pivots: usize,
}

/// Runs `f` on a fresh faer workspace of `req`; `what` names it when the
/// allocation fails. Each factorisation and solve takes its own.
fn in_workspace<T>(
    req: StackReq,
    what: &'static str,
    f: impl FnOnce(&mut MemStack) -> T,
) -> Result<T> {
    let mut buf = MemBuffer::try_new(req).map_err(|_| LinalgError::OutOfMemory { what })?;
    Ok(f(MemStack::new(&mut buf)))
}

impl SparseSymmetricSolver {
    /// Factors A (n × n, full or lower storage: only the lower triangle,
    /// i ≥ j, is read).
    ///
    /// Errors: not square, non-finite entries, out of memory,
    /// [`LinalgError::Singular`] when a pivot is negligible
    /// (|dᵢ| ≤ 1e-11 |aᵢᵢ|).
    pub fn new(a: SparseColMatRef<'_, usize, f64>) -> Result<Self> {
        Self::with_ordering(a, FillOrdering::Auto)
    }

    /// [`Self::new`] with the fill-reducing ordering `ordering`.
    pub fn with_ordering(
        a: SparseColMatRef<'_, usize, f64>,
        ordering: FillOrdering,
    ) -> Result<Self> {
        Self::with_hint(a, "matrix", "", ordering, Par::Seq)
    }

    /// [`Self::new`] factoring on every core (faer's supernodal updates on
    /// rayon's pool): for the one-off factorisations of a big model's
    /// build, which run before (not inside) any parallel work of their own.
    pub fn parallel(a: SparseColMatRef<'_, usize, f64>) -> Result<Self> {
        Self::with_hint(a, "matrix", "", FillOrdering::Auto, Par::rayon(0))
    }

    /// [`Self::new`], naming the matrix `what` and adding `hint` to a
    /// [`LinalgError::Singular`], factoring with `par`.
    pub(super) fn with_hint(
        a: SparseColMatRef<'_, usize, f64>,
        what: &'static str,
        hint: &'static str,
        ordering: FillOrdering,
        par: Par,
    ) -> Result<Self> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(LinalgError::NotSquare {
                what,
                rows: n,
                cols: a.ncols(),
            });
        }
        check_finite(a, what)?;
        let nd = match ordering {
            FillOrdering::Amd => false,
            FillOrdering::NestedDissection => true,
            FillOrdering::Auto => n >= NESTED_DISSECTION_MIN_DIM,
        };
        let symbolic = if nd {
            let fwd = nested_dissection(a.symbolic())?;
            let mut inv = vec![0; n];
            for (k, &i) in fwd.iter().enumerate() {
                inv[i] = k;
            }
            let perm = PermRef::new_checked(&fwd, &inv, n);
            factorize_symbolic_cholesky(
                a.symbolic(),
                Side::Lower,
                SymmetricOrdering::Custom(perm),
                Default::default(),
            )
        } else {
            factorize_symbolic_cholesky(
                a.symbolic(),
                Side::Lower,
                SymmetricOrdering::Amd,
                Default::default(),
            )
        }
        .map_err(|_| LinalgError::OutOfMemory { what })?;
        let len = symbolic.len_val();
        let mut values = vec![0.0; len];
        let req = symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default());
        let llt_ok = in_workspace(req, what, |stack| {
            symbolic
                .factorize_numeric_llt(
                    &mut values,
                    a,
                    Side::Lower,
                    Default::default(),
                    par,
                    stack,
                    Default::default(),
                )
                .is_ok()
        })?;
        let numeric = if llt_ok {
            Numeric::Llt(values)
        } else {
            values.fill(0.0);
            let req = symbolic.factorize_numeric_ldlt_scratch::<f64>(par, Default::default());
            let ok = in_workspace(req, what, |stack| {
                symbolic
                    .factorize_numeric_ldlt(
                        &mut values,
                        a,
                        Side::Lower,
                        Default::default(),
                        par,
                        stack,
                        Default::default(),
                    )
                    .is_ok()
            })?;
            if !ok {
                return Err(LinalgError::Singular {
                    what,
                    ratio: 0.0,
                    hint,
                });
            }
            Numeric::Ldlt(values)
        };
        let mut this = Self {
            symbolic,
            numeric,
            negative_pivots: 0,
        };
        let (ratio, negative) = this.pivot_check(a);
        if ratio.is_nan() || ratio <= PIVOT_RTOL {
            return Err(LinalgError::Singular { what, ratio, hint });
        }
        this.negative_pivots = negative;
        Ok(this)
    }

    /// Order n of A.
    pub fn dim(&self) -> usize {
        self.symbolic.nrows()
    }

    /// Number of stored entries of the factor L (its fill, with the
    /// supernodes' dense blocks).
    pub fn factor_entries(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Whether A was positive definite (factored as LLᵀ).
    pub fn is_positive_definite(&self) -> bool {
        matches!(self.numeric, Numeric::Llt(_))
    }

    /// Number of negative pivots of the factorisation: by Sylvester's law of
    /// inertia, the number of negative eigenvalues of A (for A = K − σM, the
    /// number of λ < σ).
    pub fn negative_pivots(&self) -> usize {
        self.negative_pivots
    }

    /// Overwrites B (n × k) with A⁻¹B.
    ///
    /// Errors: B does not have n rows.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) -> Result<()> {
        let n = self.dim();
        if rhs.nrows() != n {
            return Err(LinalgError::DimensionMismatch {
                what: "right-hand side",
                expected_rows: n,
                expected_cols: rhs.ncols(),
                rows: rhs.nrows(),
                cols: rhs.ncols(),
            });
        }
        // Sequential: a block solve is many small dense updates (4 columns
        // a supernode); splitting them across threads cost more than it
        // saved on the loaded 2-core machine (docs/performance.md).
        let par = Par::Seq;
        let req = self
            .symbolic
            .solve_in_place_scratch::<f64>(rhs.ncols(), par);
        in_workspace(req, "the solve workspace", |stack| match &self.numeric {
            Numeric::Llt(v) => {
                LltRef::new(&self.symbolic, v).solve_in_place_with_conj(Conj::No, rhs, par, stack)
            }
            Numeric::Ldlt(v) => {
                LdltRef::new(&self.symbolic, v).solve_in_place_with_conj(Conj::No, rhs, par, stack)
            }
        })
    }

    /// (min |dᵢ| / |a_pᵢpᵢ|, number of dᵢ < 0) over the pivots dᵢ (L_ii² for
    /// LLᵀ, D_ii for LDLᵀ), in the factorisation's permuted order p.
    fn pivot_check(&self, a: SparseColMatRef<'_, usize, f64>) -> (f64, usize) {
        let n = self.dim();
        let diag = diagonal(a);
        let amax = diag.iter().fold(0.0f64, |s, d| s.max(d.abs()));
        let fwd: Vec<usize> = match self.symbolic.perm() {
            Some(p) => p.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        let (values, llt) = match &self.numeric {
            Numeric::Llt(v) => (v.as_slice(), true),
            Numeric::Ldlt(v) => (v.as_slice(), false),
        };
        let mut piv = vec![0.0; n];
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let cp = s.col_ptr();
                let ri = s.row_idx();
                for j in 0..n {
                    for idx in cp[j]..cp[j + 1] {
                        if ri[idx] == j {
                            piv[j] = values[idx];
                        }
                    }
                }
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let l = supernodal::SupernodalLltRef::new(s, values);
                for sn in 0..s.n_supernodes() {
                    let node = l.supernode(sn);
                    let val = node.val();
                    for c in 0..val.ncols() {
                        piv[node.start() + c] = val[(c, c)];
                    }
                }
            }
        }
        let mut ratio = f64::INFINITY;
        let mut negative = 0;
        for (i, &p) in piv.iter().enumerate() {
            let d = if llt { p * p } else { p };
            if d < 0.0 {
                negative += 1;
            }
            let a_ii = diag[fwd[i]].abs();
            let scale = if a_ii > 0.0 { a_ii } else { amax };
            ratio = ratio.min(d.abs() / scale);
        }
        (ratio, negative)
    }
}
