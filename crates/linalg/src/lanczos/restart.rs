//! Rayleigh–Ritz, residual checks and thick restarts: the outer loop of
//! [`Lanczos::run`] around the iteration's growth of the basis.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par, Side};

use super::iteration::{Lanczos, BLOCK};
use super::sparse::{dot, norm2, spmm};
use crate::{Eigenpairs, LinalgError, Result};

/// One Ritz pair candidate.
struct Ritz {
    theta: f64,
    y: Vec<f64>,
    /// H[m..p, 0..m] y: S u − θ u = V[m..p] s.
    s: Vec<f64>,
}

impl Lanczos<'_> {
    /// Expands, checks and restarts until the `count` pairs nearest σ pass
    /// `tol` with the real K and M, or `max_restarts` is spent.
    pub(super) fn run(
        &mut self,
        count: usize,
        tol: f64,
        eigenvalue_tol: f64,
        max_restarts: usize,
    ) -> Result<Eigenpairs> {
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
            if wanted.len() == count
                && eigenvalue_error(&ritz, count) <= eigenvalue_tol
                && self.residual_estimates(wanted) <= gate
            {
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
    /// (λ = σ + 1/θ, as ARPACK's: the Rayleigh quotients φᵀKφ / φᵀMφ were
    /// measured further from SciPy's for the highest wanted modes of a
    /// 250 000-DOF plate, 1e-8 against 3e-10; docs/performance.md.)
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
            let mass = dot(phi.col(c), mphi.col(c));
            if mass.is_nan() || mass <= 0.0 {
                return Err(LinalgError::NotPositiveDefinite { what: "mass" });
            }
            let l = lam(&wanted[order[c]]);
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
}

/// The largest bound on the relative eigenvalue error |δθ| / |θ| of the
/// first `count` Ritz pairs (those nearest σ). S is self-adjoint in the
/// M-inner product and ‖S u − θ u‖_M = ‖s‖ (the residual block is
/// M-orthonormal), so |δθ| ≤ min(‖s‖, ‖s‖² / gap) with gap the distance
/// from θ to the nearest other Ritz value (Kato–Temple); |δθ| / |θ| is also
/// the relative error of λ − σ = 1/θ to first order.
fn eigenvalue_error(ritz: &[Ritz], count: usize) -> f64 {
    (0..count)
        .map(|i| {
            let r = ritz[i].s.iter().map(|x| x * x).sum::<f64>().sqrt();
            let gap = ritz
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, o)| (o.theta - ritz[i].theta).abs())
                .fold(f64::INFINITY, f64::min);
            let e = r.min(r * r / gap) / ritz[i].theta.abs();
            if e.is_nan() {
                f64::INFINITY
            } else {
                e
            }
        })
        .fold(0.0, f64::max)
}

impl Lanczos<'_> {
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
