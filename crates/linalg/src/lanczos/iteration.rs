//! The block Lanczos iteration: the Krylov state ([`Lanczos`]) and its
//! growth by blocks S V, M-orthonormalised by block Gram–Schmidt.

use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatMut, Par};

use super::rng::SplitMix64;
use super::solver::SparseSymmetricSolver;
use super::sparse::{dot, norm2, spmm};
use crate::Result;

/// Block size of the Lanczos basis: repeated eigenvalues of multiplicity up
/// to this are resolved within one Krylov cycle (a square plate or membrane
/// has double modes; cyclic structures can have more, found via restarts).
pub const BLOCK: usize = 4;

/// Columns whose M-norm falls below this fraction of their norm before
/// orthogonalisation are taken as exhausted (the Krylov space is invariant).
const DEFLATION_RTOL: f64 = 1e-12;

/// The Krylov state: basis V (n × p_max, M-orthonormal columns 0..p) and the
/// projection H = Vᵀ M S V, known in the columns 0..applied whose image
/// S vⱼ has been orthogonalised into the basis.
pub(super) struct Lanczos<'a> {
    pub(super) k: SparseColMatRef<'a, usize, f64>,
    pub(super) m: SparseColMatRef<'a, usize, f64>,
    solver: &'a SparseSymmetricSolver,
    pub(super) sigma: f64,
    pub(super) n: usize,
    pub(super) p_max: usize,
    pub(super) v: Mat<f64>,
    /// Z = M V, so that M-inner products with the basis need no product by M.
    pub(super) z: Mat<f64>,
    pub(super) h: Mat<f64>,
    pub(super) p: usize,
    pub(super) applied: usize,
    rng: SplitMix64,
    pub(super) norms: (f64, f64),
}

impl<'a> Lanczos<'a> {
    pub(super) fn new(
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

    /// Grows the basis by blocks S V_blk until it is full (or the whole space).
    pub(super) fn expand(&mut self, b: usize) -> Result<()> {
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
            // M W for the whole block in one pass over M; the columns'
            // in-block projections below update it alongside.
            let mut mw = Mat::<f64>::zeros(self.n, bl);
            spmm(self.m, w.as_ref(), mw.as_mut());
            for c in 0..bl {
                let j = j0 + c;
                let mut col = w.col(c).to_owned();
                let mut mcol = mw.col(c).to_owned();
                let beta = self.orthonormalise_column(&mut col, &mut mcol, j, p0);
                self.applied = j + 1;
                match beta {
                    Some(beta) if self.p < self.n => {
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
    fn project_out(&self, w: MatMut<'_, f64>, start: usize, coef: MatMut<'_, f64>) {
        self.project_out_with(w, None, start, coef);
    }

    /// [`Self::project_out`], also applying the update to `mw` = M W
    /// (MW ← MW − Z_r C), so that M W needs no new product by M.
    fn project_out_with(
        &self,
        mut w: MatMut<'_, f64>,
        mw: Option<MatMut<'_, f64>>,
        start: usize,
        mut coef: MatMut<'_, f64>,
    ) {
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
        if let Some(mw) = mw {
            matmul(mw, Accum::Add, zb, c.as_ref(), -1.0, Par::Seq);
        }
        for jj in 0..c.ncols() {
            for ii in 0..len {
                coef[(ii, jj)] += c[(ii, jj)];
            }
        }
    }

    /// Orthogonalises `col` (the image of basis column j, already
    /// orthogonal to the columns 0..p0 present when its block started)
    /// against the columns p0..p added since (twice, a third time over the
    /// whole basis if the second pass took more than half of it), updating
    /// `mcol` = M col alongside, then M-normalises both and returns
    /// β = ‖col‖_M, adding the coefficients to H[·, j]. `None` if the
    /// direction is exhausted.
    ///
    /// `mcol` is recomputed as M col when the projections cancelled more
    /// than half of col: the updated M col carries the rounding of the
    /// larger vector it came from, and Z = MV must stay M V to working
    /// accuracy for the inner products to be M's.
    fn orthonormalise_column(
        &mut self,
        col: &mut faer::Col<f64>,
        mcol: &mut faer::Col<f64>,
        j: usize,
        p0: usize,
    ) -> Option<f64> {
        let pass =
            |this: &mut Self, col: &mut faer::Col<f64>, mcol: &mut faer::Col<f64>, start: usize| {
                let len = this.p - start;
                let mut coef = Mat::<f64>::zeros(len, 1);
                this.project_out_with(
                    col.as_mat_mut(),
                    Some(mcol.as_mat_mut()),
                    start,
                    coef.as_mut(),
                );
                for i in 0..len {
                    this.h[(start + i, j)] += coef[(i, 0)];
                }
                norm2(col.as_ref())
            };
        let before = norm2(col.as_ref());
        let mut after = before;
        if self.p > p0 {
            let first = pass(self, col, mcol, p0);
            after = pass(self, col, mcol, p0);
            if after < 0.5 * first {
                after = pass(self, col, mcol, 0);
            }
        }
        if after < 0.5 * before {
            spmm(self.m, col.as_mat(), mcol.as_mat_mut());
        }
        let beta = dot(col.as_ref(), mcol.as_ref()).max(0.0).sqrt();
        let s: f64 = (0..self.p).map(|i| self.h[(i, j)].powi(2)).sum();
        let norm0 = (s + beta * beta).sqrt();
        if !beta.is_finite() || beta <= DEFLATION_RTOL * norm0 || norm0.is_nan() {
            return None;
        }
        *col *= faer::Scale(1.0 / beta);
        *mcol *= faer::Scale(1.0 / beta);
        Some(beta)
    }

    /// Appends `count` deterministic pseudo-random columns, M-orthonormalised
    /// against the basis (none once the basis spans the space).
    pub(super) fn add_random(&mut self, count: usize) {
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
}
