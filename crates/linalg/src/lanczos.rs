//! The lowest eigenpairs of large sparse K φ = λ M φ by shift-invert Lanczos.
//!
//! * [`SparseSymmetricSolver`]: one sparse factorisation of a symmetric
//!   matrix A (faer's supernodal or simplicial Cholesky after an AMD
//!   fill-reducing ordering): LLᵀ when A is positive definite, else LDLᵀ
//!   (pivots only in the fill-reducing order). It refuses numerically singular
//!   matrices, and solves A X = B for many right-hand sides. The study uses it
//!   for static deflections K⁻¹f; [`eigsh_shift_invert`] for K − σM.
//! * [`eigsh_shift_invert`]: the `count` eigenpairs nearest σ. The operator
//!   S = (K − σM)⁻¹M is self-adjoint in the M-inner product ⟨x, y⟩ = xᵀMy, and
//!   its eigenvalues θ = 1/(λ − σ) are largest in modulus for the λ nearest
//!   σ. A block Krylov basis of S (block size [`BLOCK`], so eigenvalues of
//!   multiplicity up to [`BLOCK`] are seen from the first cycle, larger ones
//!   through restarts), M-orthonormal by block classical Gram–Schmidt applied
//!   twice (a third pass when the second still took more than half of a
//!   column: Kahan's "twice is enough"), with Z = MV stored so that inner
//!   products need no product by M, gives by Rayleigh–Ritz the Ritz pairs
//!   (θ, u). Their residuals follow from the residual block V_r:
//!   S u − θ u = V_r s gives K u − λ M u = −(1/θ)(K − σM) V_r s, a handful of
//!   products by K and M per cycle. The basis is thick-restarted (Wu & Simon
//!   2000) from the Ritz vectors nearest σ until every wanted pair satisfies,
//!   recomputed at the end *with the real K and M*,
//!
//!   ‖Kφ − λMφ‖₂ ≤ tol · (‖K‖₁ + |λ| ‖M‖₁) · ‖φ‖₂
//!
//!   (‖·‖₁ the largest absolute column sum, an upper bound of the 2-norm of a
//!   symmetric matrix). Pairs are returned only when all pass; otherwise
//!   [`LinalgError::LanczosNoConvergence`] reports the worst residual.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, supernodal, LdltRef, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};

use crate::{Eigenpairs, LinalgError, Result};

/// Block size of the Lanczos basis: repeated eigenvalues of multiplicity up
/// to this are resolved within one Krylov cycle (a square plate or membrane
/// has double modes; cyclic structures can have more, found via restarts).
pub const BLOCK: usize = 4;

/// A pivot dᵢ with |dᵢ| ≤ `PIVOT_RTOL · |aᵢᵢ|` marks the matrix singular.
/// A free-free structure's rigid-body pivots come out at ~1e-16–1e-13 of
/// their diagonal; the smallest pivot of a nonsingular stiffness is about
/// λ_min / a_max ≥ 1 / cond, so cond up to ~1e11 passes.
const PIVOT_RTOL: f64 = 1e-11;

/// Columns whose M-norm falls below this fraction of their norm before
/// orthogonalisation are taken as exhausted (the Krylov space is invariant).
const DEFLATION_RTOL: f64 = 1e-12;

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
        Self::with_hint(a, "matrix", "")
    }

    fn with_hint(
        a: SparseColMatRef<'_, usize, f64>,
        what: &'static str,
        hint: &'static str,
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
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|_| LinalgError::OutOfMemory { what })?;
        let len = symbolic.len_val();
        let mut values = vec![0.0; len];
        let par = Par::Seq;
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

/// Options of [`eigsh_shift_invert`].
#[derive(Debug, Clone, PartialEq)]
pub struct LanczosOptions {
    /// Shift σ (same units as λ = ω², rad²/s²): the pairs nearest σ are
    /// returned. 0 gives the lowest modes of a supported structure; a
    /// free-free one (singular K) needs σ < 0.
    pub sigma: f64,
    /// Relative residual tolerance: every pair returned has
    /// ‖Kφ − λMφ‖₂ ≤ tol (‖K‖₁ + |λ|‖M‖₁) ‖φ‖₂. Default 1e-10.
    pub tol: f64,
    /// Thick restarts allowed before [`LinalgError::LanczosNoConvergence`].
    /// Default 300.
    pub max_restarts: usize,
    /// Size of the Krylov basis (including the residual block); default
    /// min(n, max(2·count + 20, count + 2·BLOCK + 4)). Must be at least
    /// count + 2·[`BLOCK`] (or ≥ n, then the whole space is used).
    pub krylov_dim: Option<usize>,
}

impl Default for LanczosOptions {
    fn default() -> Self {
        Self {
            sigma: 0.0,
            tol: 1e-10,
            max_restarts: 300,
            krylov_dim: None,
        }
    }
}

/// The `count` eigenpairs of K φ = λ M φ nearest σ = `options.sigma` (the
/// lowest for σ = 0 and K positive definite), eigenvalues ascending, vectors
/// mass-normalised (φᵀMφ = I).
///
/// K and M are sparse symmetric in full storage (both triangles), M positive
/// definite. K − σM is factored once ([`SparseSymmetricSolver`]); see the
/// module docs for the method and the convergence test.
///
/// Errors: shapes, non-finite entries or options, `count` not in 1..n,
/// [`LinalgError::Singular`] when K − σM is singular (σ is an eigenvalue; a
/// free-free structure with σ = 0), [`LinalgError::LanczosNoConvergence`].
pub fn eigsh_shift_invert(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    count: usize,
    options: &LanczosOptions,
) -> Result<Eigenpairs> {
    let n = crate::generalized_eigen::check_pencil_shape(
        (k.nrows(), k.ncols()),
        (m.nrows(), m.ncols()),
    )?;
    if count == 0 || count >= n {
        return Err(LinalgError::InvalidScalar {
            what: "the number of eigenpairs",
            rule: "at least 1 and less than the matrix size",
            value: count as f64,
        });
    }
    check_finite(k, "stiffness")?;
    check_finite(m, "mass")?;
    let LanczosOptions {
        sigma,
        tol,
        max_restarts,
        krylov_dim,
    } = *options;
    if !sigma.is_finite() {
        return Err(LinalgError::InvalidScalar {
            what: "sigma",
            rule: "finite",
            value: sigma,
        });
    }
    if !(tol.is_finite() && tol > 0.0) {
        return Err(LinalgError::InvalidScalar {
            what: "tol",
            rule: "finite and positive",
            value: tol,
        });
    }
    let p_max = match krylov_dim {
        None => (2 * count + 20).max(count + 2 * BLOCK + 4).min(n),
        Some(d) if d >= n => n,
        Some(d) if d >= count + 2 * BLOCK => d,
        Some(d) => {
            return Err(LinalgError::InvalidScalar {
                what: "krylov_dim",
                rule: "at least count + 2·BLOCK, or at least n",
                value: d as f64,
            })
        }
    };
    let shifted;
    let a = if sigma == 0.0 {
        k
    } else {
        shifted = shifted_lower(k, m, sigma)?;
        shifted.as_ref()
    };
    let solver = SparseSymmetricSolver::with_hint(
        a,
        "K − σM",
        ": σ is (nearly) an eigenvalue; a free-free structure (rigid-body modes, λ = 0) \
         needs a negative shift, e.g. σ = −1e-3 × the lowest elastic ω²",
    )?;
    let norms = (norm_1(k), norm_1(m));
    let mut lz = Lanczos::new(k, m, &solver, sigma, p_max, norms);
    lz.run(count, tol, max_restarts)
}

/// The Krylov state: basis V (n × p_max, M-orthonormal columns 0..p) and the
/// projection H = Vᵀ M S V, known in the columns 0..applied whose image
/// S vⱼ has been orthogonalised into the basis.
struct Lanczos<'a> {
    k: SparseColMatRef<'a, usize, f64>,
    m: SparseColMatRef<'a, usize, f64>,
    solver: &'a SparseSymmetricSolver,
    sigma: f64,
    n: usize,
    p_max: usize,
    v: Mat<f64>,
    /// Z = M V, so that M-inner products with the basis need no product by M.
    z: Mat<f64>,
    h: Mat<f64>,
    p: usize,
    applied: usize,
    rng: SplitMix64,
    norms: (f64, f64),
}

/// One Ritz pair candidate.
struct Ritz {
    theta: f64,
    y: Vec<f64>,
    /// H[m..p, 0..m] y: S u − θ u = V[m..p] s.
    s: Vec<f64>,
}

impl<'a> Lanczos<'a> {
    fn new(
        k: SparseColMatRef<'a, usize, f64>,
        m: SparseColMatRef<'a, usize, f64>,
        solver: &'a SparseSymmetricSolver,
        sigma: f64,
        p_max: usize,
        norms: (f64, f64),
    ) -> Self {
        let n = k.nrows();
        Self {
            k,
            m,
            solver,
            sigma,
            n,
            p_max,
            v: Mat::zeros(n, p_max),
            z: Mat::zeros(n, p_max),
            h: Mat::zeros(p_max, p_max),
            p: 0,
            applied: 0,
            // Fixed seed: the same matrices give the same pairs, bit for bit.
            rng: SplitMix64(0x5eed_1a2c_2024),
            norms,
        }
    }

    fn run(&mut self, count: usize, tol: f64, max_restarts: usize) -> Result<Eigenpairs> {
        let b = BLOCK.min(self.p_max);
        self.add_random(b);
        // The residual estimates are exact in exact arithmetic; the pairs are
        // still checked with K and M, tightening the gate if they lag.
        let mut gate = tol;
        let mut restarts = 0;
        loop {
            self.expand(b)?;
            let ritz = self.rayleigh_ritz()?;
            let wanted = &ritz[..count.min(ritz.len())];
            if wanted.len() == count && self.residual_estimates(wanted) <= gate {
                let (pairs, worst) = self.ritz_vectors(wanted)?;
                if worst <= tol {
                    return Ok(pairs);
                }
                gate = (gate * 0.1).max(f64::EPSILON);
            }
            if restarts >= max_restarts {
                let (_, worst) = self.ritz_vectors(wanted)?;
                return Err(LinalgError::LanczosNoConvergence {
                    restarts,
                    worst_residual: worst,
                    tol,
                });
            }
            restarts += 1;
            self.restart(&ritz, count, b)?;
        }
    }

    /// Grows the basis by blocks S V_blk until it is full (or the whole space).
    fn expand(&mut self, b: usize) -> Result<()> {
        while self.applied < self.p {
            let bl = b.min(self.p - self.applied);
            if self.p_max < self.n && self.p + bl > self.p_max {
                break;
            }
            let j0 = self.applied;
            // W = (K − σM)⁻¹ M V_blk, with M V_blk = Z_blk stored.
            let mut w = self.z.subcols(j0, bl).to_owned();
            self.solver.solve_in_place(w.as_mut())?;
            let p0 = self.p;
            let mut coef = Mat::<f64>::zeros(p0, bl);
            // Block Gram–Schmidt against the basis, twice; a third time if
            // the second pass still took more than half of some column
            // (Kahan's "twice is enough" test).
            let norms = |w: &Mat<f64>| (0..bl).map(|c| norm2(w.col(c))).collect::<Vec<_>>();
            self.project_out(w.as_mut(), 0, coef.as_mut());
            let first = norms(&w);
            self.project_out(w.as_mut(), 0, coef.as_mut());
            let second = norms(&w);
            if first.iter().zip(&second).any(|(a, b)| *b < 0.5 * a) {
                self.project_out(w.as_mut(), 0, coef.as_mut());
            }
            self.h
                .as_mut()
                .submatrix_mut(0, j0, p0, bl)
                .copy_from(coef.as_ref());
            for c in 0..bl {
                let j = j0 + c;
                let mut col = w.col(c).to_owned();
                let beta = self.orthonormalise_column(&mut col, j, p0);
                self.applied = j + 1;
                match beta {
                    Some((beta, mcol)) if self.p < self.n => {
                        self.h[(self.p, j)] = beta;
                        self.push(&col, &mcol);
                    }
                    // Exhausted direction: keep the block size with a fresh one.
                    _ => self.add_random(1),
                }
            }
        }
        Ok(())
    }

    /// Appends v (M-normalised) and z = M v to the basis.
    fn push(&mut self, v: &faer::Col<f64>, z: &faer::Col<f64>) {
        self.v.col_mut(self.p).copy_from(v);
        self.z.col_mut(self.p).copy_from(z);
        self.p += 1;
    }

    /// W ← W − V_r (Z_rᵀ W) (Z = MV, so Z_rᵀ W = V_rᵀ M W) for the basis
    /// columns r = start..start + coef.nrows(), adding the coefficients to
    /// `coef`.
    fn project_out(&self, mut w: MatMut<'_, f64>, start: usize, mut coef: MatMut<'_, f64>) {
        let len = coef.nrows();
        if len == 0 {
            return;
        }
        let vb = self.v.subcols(start, len);
        let zb = self.z.subcols(start, len);
        let mut c = Mat::zeros(len, w.ncols());
        matmul(
            c.as_mut(),
            Accum::Replace,
            zb.transpose(),
            w.rb(),
            1.0,
            Par::Seq,
        );
        matmul(w.rb_mut(), Accum::Add, vb, c.as_ref(), -1.0, Par::Seq);
        for jj in 0..c.ncols() {
            for ii in 0..len {
                coef[(ii, jj)] += c[(ii, jj)];
            }
        }
    }

    /// Orthogonalises `col` (the image of basis column j, already
    /// orthogonal to the columns 0..p0 present when its block started)
    /// against the columns p0..p added since (twice, a third time over the
    /// whole basis if the second pass took more than half of it), then
    /// M-normalises it and returns (β = ‖col‖_M, M col), adding the
    /// coefficients to H[·, j]. `None` if the direction is exhausted.
    fn orthonormalise_column(
        &mut self,
        col: &mut faer::Col<f64>,
        j: usize,
        p0: usize,
    ) -> Option<(f64, faer::Col<f64>)> {
        let pass = |this: &mut Self, col: &mut faer::Col<f64>, start: usize| {
            let len = this.p - start;
            let mut coef = Mat::<f64>::zeros(len, 1);
            this.project_out(col.as_mat_mut(), start, coef.as_mut());
            for i in 0..len {
                this.h[(start + i, j)] += coef[(i, 0)];
            }
            norm2(col.as_ref())
        };
        if self.p > p0 {
            let first = pass(self, col, p0);
            let second = pass(self, col, p0);
            if second < 0.5 * first {
                pass(self, col, 0);
            }
        }
        let mut mcol = faer::Col::<f64>::zeros(self.n);
        spmm(self.m, col.as_mat(), mcol.as_mat_mut());
        let beta = dot(col.as_ref(), mcol.as_ref()).max(0.0).sqrt();
        let s: f64 = (0..self.p).map(|i| self.h[(i, j)].powi(2)).sum();
        let norm0 = (s + beta * beta).sqrt();
        if !beta.is_finite() || beta <= DEFLATION_RTOL * norm0 || norm0.is_nan() {
            return None;
        }
        *col *= faer::Scale(1.0 / beta);
        mcol *= faer::Scale(1.0 / beta);
        Some((beta, mcol))
    }

    /// Appends `count` deterministic pseudo-random columns, M-orthonormalised
    /// against the basis (none once the basis spans the space).
    fn add_random(&mut self, count: usize) {
        for _ in 0..count {
            if self.p >= self.n || self.p >= self.p_max {
                return;
            }
            for _attempt in 0..3 {
                let mut col = faer::Col::<f64>::from_fn(self.n, |_| self.rng.uniform());
                let norm0 = norm2(col.as_ref());
                for _pass in 0..3 {
                    let mut coef = Mat::<f64>::zeros(self.p, 1);
                    self.project_out(col.as_mat_mut(), 0, coef.as_mut());
                }
                let mut mcol = faer::Col::<f64>::zeros(self.n);
                spmm(self.m, col.as_mat(), mcol.as_mat_mut());
                let beta = dot(col.as_ref(), mcol.as_ref()).max(0.0).sqrt();
                if norm2(col.as_ref()) > 1e-8 * norm0 && beta.is_finite() && beta > 0.0 {
                    col *= faer::Scale(1.0 / beta);
                    mcol *= faer::Scale(1.0 / beta);
                    // Not an image of S: its H row stays zero in the old columns.
                    for jj in 0..self.p_max {
                        self.h[(self.p, jj)] = 0.0;
                    }
                    self.push(&col, &mcol);
                    break;
                }
            }
        }
    }

    /// Ritz pairs of T = sym(H[0..m, 0..m]), m = applied, sorted by |θ|
    /// descending (λ nearest σ first), with ‖H[m..p, 0..m] y‖ as estimate of
    /// ‖S u − θ u‖_M.
    fn rayleigh_ritz(&self) -> Result<Vec<Ritz>> {
        let m = self.applied;
        let mut t = Mat::<f64>::zeros(m, m);
        for j in 0..m {
            for i in 0..m {
                t[(i, j)] = 0.5 * (self.h[(i, j)] + self.h[(j, i)]);
            }
        }
        let evd =
            t.self_adjoint_eigen(Side::Lower)
                .map_err(|_| LinalgError::EigenNoConvergence {
                    what: "the Lanczos projection",
                })?;
        let s = evd.S();
        let u = evd.U();
        let coupling = self.h.submatrix(m, 0, self.p - m, m);
        let mut out: Vec<Ritz> = (0..m)
            .map(|i| {
                let y: Vec<f64> = (0..m).map(|r| u[(r, i)]).collect();
                let s_res = (0..coupling.nrows())
                    .map(|r| (0..m).map(|c| coupling[(r, c)] * y[c]).sum())
                    .collect();
                Ritz {
                    theta: s[i],
                    y,
                    s: s_res,
                }
            })
            .collect();
        out.sort_by(|a, b| b.theta.abs().total_cmp(&a.theta.abs()));
        Ok(out)
    }

    /// The largest relative residual of the `wanted` Ritz pairs, from the
    /// residual block: with S u = θ u + V_res s and (K − σM) S = M,
    /// K u − λ M u = −(1/θ) (K − σM) V_res s, so with G = (K − σM) V_res
    /// (a few products by K and M) each residual norm is √(sᵀ GᵀG s) / |θ|.
    fn residual_estimates(&self, wanted: &[Ritz]) -> f64 {
        let (m, r) = (self.applied, self.p - self.applied);
        let res = self.v.subcols(m, r);
        let mut g = Mat::<f64>::zeros(self.n, r);
        let mut gm = Mat::<f64>::zeros(self.n, r);
        spmm(self.k, res, g.as_mut());
        spmm(self.m, res, gm.as_mut());
        g -= gm * faer::Scale(self.sigma);
        let gtg = g.transpose() * &g;
        let y = Mat::<f64>::from_fn(m, wanted.len(), |row, c| wanted[c].y[row]);
        let mut u = Mat::<f64>::zeros(self.n, wanted.len());
        matmul(
            u.as_mut(),
            Accum::Replace,
            self.v.subcols(0, m),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        let (nk, nm) = self.norms;
        wanted
            .iter()
            .enumerate()
            .map(|(c, w)| {
                let mut q = 0.0;
                for i in 0..r {
                    for j in 0..r {
                        q += w.s[i] * gtg[(i, j)] * w.s[j];
                    }
                }
                let lambda = self.sigma + 1.0 / w.theta;
                q.max(0.0).sqrt() / (w.theta.abs() * (nk + lambda.abs() * nm) * norm2(u.col(c)))
            })
            .fold(
                0.0,
                |a: f64, e| if e.is_nan() { f64::INFINITY } else { a.max(e) },
            )
    }

    /// The Ritz vectors of `wanted` as mass-normalised eigenpairs, ascending
    /// in λ = σ + 1/θ, and the worst relative residual with the real K, M.
    fn ritz_vectors(&self, wanted: &[Ritz]) -> Result<(Eigenpairs, f64)> {
        let m = self.applied;
        let q = wanted.len();
        let mut order: Vec<usize> = (0..q).collect();
        let lam = |r: &Ritz| self.sigma + 1.0 / r.theta;
        order.sort_by(|&a, &b| lam(&wanted[a]).total_cmp(&lam(&wanted[b])));
        let y = Mat::<f64>::from_fn(m, q, |r, c| wanted[order[c]].y[r]);
        let mut phi = Mat::<f64>::zeros(self.n, q);
        matmul(
            phi.as_mut(),
            Accum::Replace,
            self.v.subcols(0, m),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        let mut mphi = Mat::zeros(self.n, q);
        spmm(self.m, phi.as_ref(), mphi.as_mut());
        let mut kphi = Mat::zeros(self.n, q);
        spmm(self.k, phi.as_ref(), kphi.as_mut());
        let (nk, nm) = self.norms;
        let mut values = Vec::with_capacity(q);
        let mut worst = 0.0f64;
        for c in 0..q {
            let l = lam(&wanted[order[c]]);
            let mass = dot(phi.col(c), mphi.col(c));
            if mass.is_nan() || mass <= 0.0 {
                return Err(LinalgError::NotPositiveDefinite { what: "mass" });
            }
            let s = 1.0 / mass.sqrt();
            phi.col_mut(c).iter_mut().for_each(|x| *x *= s);
            let mut r2 = 0.0;
            for i in 0..self.n {
                let r = (kphi[(i, c)] - l * mphi[(i, c)]) * s;
                r2 += r * r;
            }
            let rel = r2.sqrt() / ((nk + l.abs() * nm) * norm2(phi.col(c)));
            worst = worst.max(if rel.is_nan() { f64::INFINITY } else { rel });
            values.push(l);
        }
        Ok((
            Eigenpairs {
                values,
                vectors: phi,
            },
            worst,
        ))
    }

    /// Thick restart: keeps the Ritz vectors nearest σ and the residual block.
    fn restart(&mut self, ritz: &[Ritz], count: usize, b: usize) -> Result<()> {
        let m = self.applied;
        let r = self.p - m;
        let keep = (count + (m - count) / 2)
            .min(self.p_max.saturating_sub(r + b))
            .max(count)
            .min(m);
        let y = Mat::<f64>::from_fn(m, keep, |row, c| ritz[c].y[row]);
        let mut u = Mat::<f64>::zeros(self.n, keep);
        matmul(
            u.as_mut(),
            Accum::Replace,
            self.v.subcols(0, m),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        // Coupling of the residual block to the kept vectors: S uᵢ = θᵢ uᵢ +
        // V_res (H_res yᵢ).
        let mut g = Mat::<f64>::zeros(r, keep);
        matmul(
            g.as_mut(),
            Accum::Replace,
            self.h.submatrix(m, 0, r, m),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        let mut zu = Mat::<f64>::zeros(self.n, keep);
        matmul(
            zu.as_mut(),
            Accum::Replace,
            self.z.subcols(0, m),
            y.as_ref(),
            1.0,
            Par::Seq,
        );
        let res = self.v.subcols(m, r).to_owned();
        let zres = self.z.subcols(m, r).to_owned();
        self.v.as_mut().subcols_mut(0, keep).copy_from(&u);
        self.v.as_mut().subcols_mut(keep, r).copy_from(&res);
        self.z.as_mut().subcols_mut(0, keep).copy_from(&zu);
        self.z.as_mut().subcols_mut(keep, r).copy_from(&zres);
        self.h.as_mut().fill(0.0);
        for i in 0..keep {
            self.h[(i, i)] = ritz[i].theta;
            for a in 0..r {
                self.h[(keep + a, i)] = g[(a, i)];
            }
        }
        self.applied = keep;
        self.p = keep + r;
        if r < b {
            self.add_random(b - r);
        }
        Ok(())
    }
}

/// Y = A X for sparse A and dense X.
fn spmm(a: SparseColMatRef<'_, usize, f64>, x: MatRef<'_, f64>, y: MatMut<'_, f64>) {
    sparse_dense_matmul(y, Accum::Replace, a, x, 1.0, Par::Seq);
}

/// ‖a‖₂ as √(aᵀa): the vectors here are far from overflow, and faer's
/// scaled norm costs a tenth of the whole iteration.
fn norm2(a: faer::ColRef<'_, f64>) -> f64 {
    dot(a, a).sqrt()
}

fn dot(a: faer::ColRef<'_, f64>, b: faer::ColRef<'_, f64>) -> f64 {
    a.iter().zip(b.iter()).map(|(x, y)| x * y).sum()
}

/// Entries of column j of A as (row, value).
fn col_entries(
    a: SparseColMatRef<'_, usize, f64>,
    j: usize,
) -> impl Iterator<Item = (usize, f64)> + '_ {
    a.row_idx_of_col(j).zip(a.val_of_col(j).iter().copied())
}

fn check_finite(a: SparseColMatRef<'_, usize, f64>, what: &'static str) -> Result<()> {
    for j in 0..a.ncols() {
        if let Some((row, _)) = col_entries(a, j).find(|(_, v)| !v.is_finite()) {
            return Err(LinalgError::NonFinite { what, row, col: j });
        }
    }
    Ok(())
}

fn diagonal(a: SparseColMatRef<'_, usize, f64>) -> Vec<f64> {
    let mut d = vec![0.0; a.nrows()];
    for j in 0..a.ncols() {
        for (i, v) in col_entries(a, j) {
            if i == j {
                d[j] += v;
            }
        }
    }
    d
}

/// ‖A‖₁ = maxⱼ Σᵢ |aᵢⱼ|.
fn norm_1(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| col_entries(a, j).map(|(_, v)| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The lower triangle of K − σM.
fn shifted_lower(
    k: SparseColMatRef<'_, usize, f64>,
    m: SparseColMatRef<'_, usize, f64>,
    sigma: f64,
) -> Result<SparseColMat<usize, f64>> {
    let mut t = Vec::with_capacity(k.compute_nnz() / 2 + m.compute_nnz() / 2 + k.ncols());
    for j in 0..k.ncols() {
        for (i, v) in col_entries(k, j).filter(|&(i, _)| i >= j) {
            t.push(Triplet::new(i, j, v));
        }
        for (i, v) in col_entries(m, j).filter(|&(i, _)| i >= j) {
            t.push(Triplet::new(i, j, -sigma * v));
        }
    }
    SparseColMat::try_new_from_triplets(k.nrows(), k.ncols(), &t)
        .map_err(|_| LinalgError::OutOfMemory { what: "K − σM" })
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny deterministic generator
/// for the start vectors, so that no RNG crate is needed here.
struct SplitMix64(u64);

impl SplitMix64 {
    /// Uniform in [−1, 1).
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }
}
