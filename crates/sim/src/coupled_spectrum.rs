//! The spectrum of a [`CoupledLoop`] without its dense matrix:
//! [`coupled_spectrum`], every eigenvalue with a residual certificate, in
//! O((n + q)·(q·s·r + n³)) per iteration instead of the dense O((n + 2q)³).
//!
//! # The method
//!
//! A = [[Φ, T S], [F E, M]], M = blkdiag(M_0 … M_{q−1}) (2×2 each), the
//! couplings of rank ≤ s (T S, n × 2q) and ≤ r (F E, 2q × n). Eliminating
//! every mode j but one, i, from (A − λ) [x; z] = 0 by z_j = (λ − M_j)⁻¹
//! F_j E x leaves the (n + 2) × (n + 2) nonlinear eigenproblem
//!
//! ```text
//!     N_i(λ) = λ I − [[Φ + T G_i(λ) E, T S_i], [F_i E, M_i]],
//!     G_i(λ) = Σ_{j≠i} S_j (λ − M_j)⁻¹ F_j   (s × r),
//! ```
//!
//! and det(λ − A) = det N_i(λ) · Π_{j≠i} det(λ − M_j): away from the other
//! modes' eigenvalues the roots of det N_i are exactly the eigenvalues of A.
//! (λ − M_j)⁻¹ = (λ + M_j − τ_j) / p_j(λ) (τ_j = tr M_j, p_j its
//! characteristic polynomial), so G_i = Σ (λ P_j + R_j) / p_j with P_j =
//! S_j F_j and R_j = S_j (M_j − τ_j) F_j fixed: O(q·s·r) per evaluation, as
//! is G_i′. Mode i stays in N_i, so the tracked root's own pole is never
//! divided by (mode i may be coupled by almost nothing). With no mode kept
//! (N = λ − Φ − T G E, G over every mode) the same tracks Φ's eigenvalues.
//!
//! From the uncoupled eigenvalues — each of Φ's and each M_i's, one of
//! each conjugate pair (A is real) — the Aberth–Ehrlich iteration follows
//! the roots the coupling moved them to, all at once:
//!
//! ```text
//!     λ_k ← λ_k − 1 / (χ′/χ(λ_k) − Σ_{j≠k} 1/(λ_k − λ_j)),
//!     χ′/χ(λ) = tr(N_i⁻¹ N_i′) + Σ_{j≠i} p_j′/p_j,   N_i′ = I − [[T G_i′ E, 0], [0, 0]],
//! ```
//!
//! the sum over every other root and conjugate. It is Newton's step on χ =
//! det(λ − A) with the other roots divided out, so two starts cannot settle
//! on one eigenvalue (plain Newton from each start, tried first, let two
//! starts meet in the strong-coupling tests and refused them all); it
//! converges cubically near simple roots. Per root and step: one
//! O(q·s·r) sum for G_i, G_i′, one LU of N_i, O(n + q) for the pull.
//!
//! The tracking evaluates χ′/χ cheaper first: by the determinant lemma on
//! an eigendecomposition of Φ (`lemma.rs`, O((n + q)·s·r) a step, the
//! tracked root's own pole divided out analytically), whose accuracy
//! rests on Φ's eigenbasis. Only the certificate below proves anything, and
//! it is the same for both: where the lemma's roots do not certify, the
//! tracking is run again on the local LUs above.
//!
//! # The certificate
//!
//! Each root λ comes with the lifted right eigenvector z = [x; z_i; z_j =
//! (λ − M_j)⁻¹ F_j E x] (v = [x; z_i] from two inverse iterations on
//! N_i(λ)) and the lifted left one y (y_jᴴ = y_xᴴ T S_j (λ − M_j)⁻¹). The
//! rows of A z − λ z for every mode j ≠ i vanish by the construction of z_j
//! (to rounding, O(ε ‖A‖ ‖z‖)); the others are N_i(λ) v. So λ is an exact
//! eigenvalue of A + δA with ‖δA‖₂ = β = ‖N_i(λ) v‖ / ‖z‖ (the backward
//! error), and to first order in β it lies within κ β of an eigenvalue of
//! A, κ = ‖y‖ ‖z‖ / |yᴴ z| its condition number (yᴴ z = [y_x; y_i]ᴴ N_i′ v,
//! every norm summed over the modes without forming y or z).
//!
//! Every one of the n + 2q roots (a real root once, a complex one with its
//! conjugate) must have β ≤ [`BACKWARD_TOLERANCE`]·‖A‖_F and a disk of
//! radius 10 κ β + 8 ε |λ| no wider than [`ROOT_LIMIT`]·max(1, |λ|), and
//! the disks must be pairwise disjoint (a complex root's also clear of the
//! real axis, its conjugate's mirror). Then n + 2q disjoint disks each hold
//! an eigenvalue of A, which has n + 2q: each holds exactly one, and no
//! eigenvalue was missed. The factor 10 over the first-order κ β covers
//! the second-order term, ~ (κ β)² / sep with sep the distance to the
//! nearest other eigenvalue: disjointness makes sep > 2 r, so that term is
//! below κ β / 20 (the cap keeps κ β in the regime where the expansion is
//! meant; β is ~ε‖A‖ here).
//!
//! ρ = max |λ| then lies in [maxᵢ(|λᵢ| − rᵢ), maxᵢ(|λᵢ| + rᵢ)]: the
//! eigenvalue of largest modulus is in some disk. That enclosure, not every
//! root's disk, is what the caller's verdict reads, and its half-width
//! (`spectral_radius_bound`) must be at most [`ACCURACY`]·max(1, ρ): a
//! badly conditioned root well inside the unit circle (a disk of 4e-6 at
//! |λ| = 0.995 in a 4 012-state loop whose ρ ≈ 1) does not make ρ
//! uncertain. A root that stalls, two that meet (roots moved far,
//! near-repeated eigenvalues), a pair that should split into two real roots
//! (each pair is tracked as one), a root too ill-conditioned for its disk,
//! or a ρ enclosure wider than [`ACCURACY`] fail the test, and the result is
//! [`SimError::Uncertified`], never an uncertain ρ: the caller falls back
//! to the dense eigensolve or refuses.

use faer::c64;

use crate::coupled::{check_loop, CoupledLoop};
use crate::disks::{certify, uncertified, Root};
pub use crate::disks::{CoupledSpectrum, ACCURACY, BACKWARD_TOLERANCE, ROOT_LIMIT};
use crate::lemma::CoreModes;
use crate::small_lu::Lu;
use crate::{Result, SimError};

/// Aberth sweeps at most (a simple root converges in a handful).
const MAX_STEPS: usize = 60;

/// The eigenvalues of `system` by root tracking with a certificate (see the
/// module docs). Fails with [`SimError::Dimension`] and
/// [`SimError::NonFinite`] as [`crate::coupled_output_stats`] does, and with
/// [`SimError::Uncertified`] when some root cannot be certified.
pub fn coupled_spectrum(system: &CoupledLoop<'_>) -> Result<CoupledSpectrum> {
    spectrum_by(system, Tracking::Either)
}

/// Which χ′/χ the root tracking evaluates (the tests run each alone).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(not(test), allow(dead_code))]
enum Tracking {
    /// The determinant lemma on the core's eigendecomposition (`lemma.rs`).
    Lemma,
    /// The (n + 2)-state local matrix's LU.
    Local,
    /// The lemma, and the local LU where its roots do not certify.
    Either,
}

fn spectrum_by(system: &CoupledLoop<'_>, tracking: Tracking) -> Result<CoupledSpectrum> {
    check_loop(system)?;
    let loop_ = Structured::of(system);
    let phi =
        quell_linalg::eigenvalues("the core's transition matrix", system.phi).map_err(|e| {
            SimError::Uncertified {
                reason: format!("the core's eigenvalues: {e}"),
            }
        })?;
    // The dense solver leaves a real eigenvalue's imaginary part at rounding
    // level (1e-39 seen), not always 0.
    let real = |&(re, im): &(f64, f64)| im.abs() <= 1e-13 * re.hypot(im);
    let (upper, lower) = (
        phi.iter().filter(|z| !real(z) && z.1 > 0.0).count(),
        phi.iter().filter(|z| !real(z) && z.1 < 0.0).count(),
    );
    if upper != lower {
        return Err(uncertified(
            "the core's eigenvalues are not in conjugate pairs".into(),
        ));
    }
    // One start per real eigenvalue and per conjugate pair (its upper one).
    let mut starts: Vec<(c64, Option<usize>)> = phi
        .iter()
        .filter(|z| real(z) || z.1 > 0.0)
        .map(|z| (c64::new(z.0, if real(z) { 0.0 } else { z.1 }), None))
        .collect();
    for (i, m) in loop_.modes.iter().enumerate() {
        for mu in m.starts() {
            starts.push((mu, Some(i)));
        }
    }
    let mut work = Work::new(&loop_);
    let fast = match tracking {
        Tracking::Local => None,
        _ => Fast::of(system, &loop_, &starts),
    };
    let mut attempt = |fast: Option<&Fast>| {
        let lambdas = loop_.aberth(&starts, fast, &mut work);
        let roots: Vec<Root> = lambdas
            .iter()
            .zip(&starts)
            .map(|(&lambda, &(mu, own))| loop_.certificate(lambda, own, mu.im == 0.0, &mut work))
            .collect();
        certify(&roots, loop_.norm)
    };
    // The lemma's tracking first; where its roots do not certify (an
    // ill-conditioned eigenbasis of the core), the local LU's.
    match (tracking, fast) {
        (Tracking::Either, Some(f)) => attempt(Some(&f)).or_else(|_| attempt(None)),
        (Tracking::Lemma, Some(f)) => attempt(Some(&f)),
        (Tracking::Lemma, None) => Err(uncertified(
            "the core's eigendecomposition failed or does not match its eigenvalues".into(),
        )),
        _ => attempt(None),
    }
}

/// The lemma's tracking (`lemma.rs`): the core's eigendecomposition and,
/// per start, the core eigenvalue it starts from.
struct Fast {
    core: CoreModes,
    pole: Vec<Option<usize>>,
}

impl Fast {
    /// `None` when the decomposition fails or its eigenvalues do not match
    /// the starts one to one.
    fn of(
        system: &CoupledLoop<'_>,
        loop_: &Structured,
        starts: &[(c64, Option<usize>)],
    ) -> Option<Self> {
        let core = CoreModes::of(system.phi, &loop_.e, &loop_.t, loop_.r, loop_.s)?;
        let mut taken = vec![false; system.phi.nrows()];
        let mut pole = Vec::with_capacity(starts.len());
        for &(mu, own) in starts {
            if own.is_some() {
                pole.push(None);
                continue;
            }
            let (k, d) = core.nearest(mu);
            if d > 1e-6 * mu.norm().max(1.0) || taken[k] {
                return None;
            }
            taken[k] = true;
            pole.push(Some(k));
        }
        Some(Self { core, pole })
    }
}

/// A mode's fixed terms (s × r and 2-row blocks row-major).
#[derive(Debug, Clone)]
struct Mode {
    /// M_j row-major, τ_j = tr M_j, δ_j = det M_j.
    m: [f64; 4],
    tau: f64,
    det: f64,
}

impl Mode {
    /// One start per real eigenvalue, the upper one of a complex pair.
    fn starts(&self) -> Vec<c64> {
        let half = 0.5 * self.tau;
        let disc = half * half - self.det;
        if disc < 0.0 {
            vec![c64::new(half, (-disc).sqrt())]
        } else {
            // The larger root directly, the other by δ / it (no cancellation).
            let big = half + half.signum() * disc.sqrt();
            let small = if big != 0.0 { self.det / big } else { 0.0 };
            vec![c64::new(big, 0.0), c64::new(small, 0.0)]
        }
    }
}

/// The loop's data laid out for the sums: every matrix column-major.
struct Structured {
    n: usize,
    s: usize,
    r: usize,
    phi: Vec<f64>,
    /// T (n × s), E (r × n).
    t: Vec<f64>,
    e: Vec<f64>,
    modes: Vec<Mode>,
    /// Per mode, row-major: P_j, R_j (s × r each), F_j, K_j = (M_j − τ_j) F_j
    /// (2 × r each), S_j, L_j = S_j (M_j − τ_j) (s × 2 each).
    terms: Vec<f64>,
    /// ‖A‖_F.
    norm: f64,
}

impl Structured {
    fn stride(&self) -> usize {
        2 * self.s * self.r + 4 * self.r + 4 * self.s
    }

    fn of(system: &CoupledLoop<'_>) -> Self {
        let (n, q) = (system.phi.nrows(), system.modes.len());
        let (e_m, f_m) = system.drive;
        let r = e_m.nrows();
        let s = system.feedback.map_or(0, |(sm, _)| sm.nrows());
        let col = |m: faer::MatRef<'_, f64>| -> Vec<f64> {
            (0..m.ncols())
                .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
                .collect()
        };
        let phi = col(system.phi);
        let e = col(e_m);
        let t = system.feedback.map_or_else(Vec::new, |(_, tm)| col(tm));
        let s_at = |a: usize, c: usize| system.feedback.map_or(0.0, |(sm, _)| sm[(a, c)]);
        let mut modes = Vec::with_capacity(q);
        let stride = 2 * s * r + 4 * r + 4 * s;
        let mut terms = Vec::with_capacity(q * stride);
        let (mut ss, mut ff) = (vec![0.0; s * s], vec![0.0; r * r]);
        let mut norm2: f64 = phi.iter().map(|v| v * v).sum();
        for (j, m) in system.modes.iter().enumerate() {
            let tau = m[0] + m[3];
            let det = m[0] * m[3] - m[1] * m[2];
            norm2 += m.iter().map(|v| v * v).sum::<f64>();
            // M_j − τ_j I.
            let shifted = [m[0] - tau, m[1], m[2], m[3] - tau];
            let fj = |c: usize, b: usize| f_m[(2 * j + c, b)];
            let sj = |a: usize, c: usize| s_at(a, 2 * j + c);
            for pass in 0..2 {
                for a in 0..s {
                    for b in 0..r {
                        // P = S F; R = S (M − τ) F.
                        let v: f64 = (0..2)
                            .map(|c| {
                                let right = if pass == 0 {
                                    fj(c, b)
                                } else {
                                    shifted[2 * c] * fj(0, b) + shifted[2 * c + 1] * fj(1, b)
                                };
                                sj(a, c) * right
                            })
                            .sum();
                        terms.push(v);
                    }
                }
            }
            for c in 0..2 {
                for b in 0..r {
                    terms.push(fj(c, b));
                }
            }
            for c in 0..2 {
                for b in 0..r {
                    terms.push(shifted[2 * c] * fj(0, b) + shifted[2 * c + 1] * fj(1, b));
                }
            }
            for a in 0..s {
                for c in 0..2 {
                    terms.push(sj(a, c));
                }
            }
            for a in 0..s {
                for c in 0..2 {
                    terms.push(sj(a, 0) * shifted[c] + sj(a, 1) * shifted[2 + c]);
                }
            }
            for a in 0..s {
                for b in 0..s {
                    ss[a * s + b] += sj(a, 0) * sj(b, 0) + sj(a, 1) * sj(b, 1);
                }
            }
            for a in 0..r {
                for b in 0..r {
                    ff[a * r + b] += fj(0, a) * fj(0, b) + fj(1, a) * fj(1, b);
                }
            }
            modes.push(Mode { m: *m, tau, det });
        }
        // ‖T S‖_F² = tr(TᵀT · S Sᵀ), ‖F E‖_F² = tr(FᵀF · E Eᵀ).
        for a in 0..s {
            for b in 0..s {
                let tt: f64 = (0..n).map(|i| t[i + a * n] * t[i + b * n]).sum();
                norm2 += tt * ss[b * s + a];
            }
        }
        for a in 0..r {
            for b in 0..r {
                let ee: f64 = (0..n).map(|i| e[a + i * r] * e[b + i * r]).sum();
                norm2 += ee * ff[b * r + a];
            }
        }
        Self {
            n,
            s,
            r,
            phi,
            t,
            e,
            modes,
            terms,
            norm: norm2.sqrt(),
        }
    }

    /// Every mode but `own`: 1 / p_j(λ), the mode and its terms.
    fn others(
        &self,
        lambda: c64,
        own: Option<usize>,
    ) -> impl Iterator<Item = (c64, &Mode, &[f64])> + '_ {
        let lambda2 = lambda * lambda;
        self.modes
            .iter()
            .zip(self.terms.chunks_exact(self.stride().max(1)))
            .enumerate()
            .filter(move |(j, _)| Some(*j) != own)
            .map(move |(_, (mode, t))| ((lambda2 - lambda * mode.tau + mode.det).inv(), mode, t))
    }

    /// G(λ) and G′(λ) over every mode but `own` (s × r, row-major).
    fn sums(&self, lambda: c64, own: Option<usize>, work: &mut Work) {
        let sr = self.s * self.r;
        for acc in [&mut work.pw, &mut work.rw, &mut work.pv, &mut work.rv] {
            acc.fill(c64::new(0.0, 0.0));
        }
        let mut poles = c64::new(0.0, 0.0);
        for (w, mode, t) in self.others(lambda, own) {
            let dp = lambda * 2.0 - mode.tau;
            poles += dp * w;
            let v = dp * w * w;
            let (pj, rj) = (&t[..sr], &t[sr..2 * sr]);
            for k in 0..sr {
                work.pw[k] += w * pj[k];
                work.rw[k] += w * rj[k];
                work.pv[k] += v * pj[k];
                work.rv[k] += v * rj[k];
            }
        }
        work.poles = poles;
        for k in 0..sr {
            work.g[k] = lambda * work.pw[k] + work.rw[k];
            work.gp[k] = work.pw[k] - lambda * work.pv[k] - work.rv[k];
        }
    }

    /// N(λ) (column-major, m = n or n + 2) from `work.g`.
    fn local(&self, lambda: c64, own: Option<usize>, work: &mut Work) -> usize {
        let (n, s, r) = (self.n, self.s, self.r);
        let m = n + if own.is_some() { 2 } else { 0 };
        // G E (s × n), then N's core block λ − Φ − T (G E).
        work.ge.clear();
        for j in 0..n {
            for a in 0..s {
                let v: c64 = (0..r).map(|b| work.g[a * r + b] * self.e[b + j * r]).sum();
                work.ge.push(v);
            }
        }
        work.n.clear();
        work.n.resize(m * m, c64::new(0.0, 0.0));
        for j in 0..n {
            for i in 0..n {
                let tge: c64 = (0..s).map(|a| work.ge[a + j * s] * self.t[i + a * n]).sum();
                let d = if i == j { lambda } else { c64::new(0.0, 0.0) };
                work.n[i + j * m] = d - self.phi[i + j * n] - tge;
            }
        }
        if let Some(i) = own {
            let t = &self.terms[i * self.stride()..(i + 1) * self.stride()];
            let sr = s * r;
            let f = &t[2 * sr..2 * sr + 2 * r];
            let sm = &t[2 * sr + 4 * r..2 * sr + 4 * r + 2 * s];
            let mm = self.modes[i].m;
            for c in 0..2 {
                for row in 0..n {
                    // −(T S_i)[row, c].
                    let ts: f64 = (0..s).map(|a| self.t[row + a * n] * sm[a * 2 + c]).sum();
                    work.n[row + (n + c) * m] = c64::new(-ts, 0.0);
                }
                for col in 0..n {
                    // −(F_i E)[c, col].
                    let fe: f64 = (0..r).map(|b| f[c * r + b] * self.e[b + col * r]).sum();
                    work.n[n + c + col * m] = c64::new(-fe, 0.0);
                }
                for d in 0..2 {
                    let id = if c == d { lambda } else { c64::new(0.0, 0.0) };
                    work.n[n + c + (n + d) * m] = id - mm[2 * c + d];
                }
            }
        }
        m
    }

    /// χ′/χ (λ) by the determinant lemma (`lemma.rs`): the root from core
    /// eigenvalue `pole`, or from mode `own`.
    fn by_lemma(
        &self,
        fast: &Fast,
        lambda: c64,
        own: Option<usize>,
        pole: Option<usize>,
        work: &mut Work,
    ) -> c64 {
        self.sums(lambda, own, work);
        let (g, gp, poles) = (&work.g, &work.gp, work.poles);
        match (own, pole) {
            (None, Some(k)) => fast.core.core_root(lambda, k, g, gp, poles),
            (Some(i), _) => {
                let t = &self.terms[i * self.stride()..(i + 1) * self.stride()];
                let (s, r) = (self.s, self.r);
                let sr = s * r;
                let f = &t[2 * sr..2 * sr + 2 * r];
                let sm = &t[2 * sr + 4 * r..2 * sr + 4 * r + 2 * s];
                fast.core
                    .mode_root(lambda, g, gp, poles, self.modes[i].m, f, sm)
            }
            (None, None) => c64::new(f64::NAN, 0.0),
        }
    }

    /// χ′/χ (λ) = tr((λ − A)⁻¹) = tr(N⁻¹ N′) + Σ_{j≠own} p_j′ / p_j, N the
    /// local matrix that keeps mode `own`.
    fn log_derivative(&self, lambda: c64, own: Option<usize>, work: &mut Work) -> c64 {
        let (n, s, r) = (self.n, self.s, self.r);
        self.sums(lambda, own, work);
        let m = self.local(lambda, own, work);
        let lu = Lu::factor(&work.n, m);
        // tr(N⁻¹ N′) = tr(N⁻¹) − tr(G′ · E N⁻¹_xx T).
        let mut t = lu.trace_inverse() + work.poles;
        let mut col = vec![c64::new(0.0, 0.0); m];
        for a in 0..s {
            // N⁻¹ [T; 0][:, a], then (E N⁻¹_xx T)[b, a].
            col.fill(c64::new(0.0, 0.0));
            for (c, &ti) in col.iter_mut().zip(&self.t[a * n..(a + 1) * n]) {
                *c = c64::new(ti, 0.0);
            }
            lu.solve(&mut col);
            for b in 0..r {
                let ent: c64 = (0..n).map(|j| col[j] * self.e[b + j * r]).sum();
                t -= work.gp[a * r + b] * ent;
            }
        }
        t
    }

    /// The Aberth–Ehrlich iteration on χ(λ) = det(λ − A) from the uncoupled
    /// eigenvalues `starts` (one per real root, one per conjugate pair):
    /// Newton's step on χ with every other root's (and conjugate's) pull
    /// divided out, λ_k ← λ_k − 1 / (χ′/χ(λ_k) − Σ_{j≠k} 1 / (λ_k − λ_j)), so
    /// that two roots cannot settle on one eigenvalue (cubic near the roots).
    fn aberth(
        &self,
        starts: &[(c64, Option<usize>)],
        fast: Option<&Fast>,
        work: &mut Work,
    ) -> Vec<c64> {
        let mut lambda: Vec<c64> = starts.iter().map(|s| s.0).collect();
        let real: Vec<bool> = starts.iter().map(|s| s.0.im == 0.0).collect();
        let mut last = vec![f64::INFINITY; starts.len()];
        let mut done = vec![false; starts.len()];
        for _ in 0..MAX_STEPS {
            let mut moved = false;
            for k in 0..starts.len() {
                if done[k] {
                    continue;
                }
                let here = lambda[k];
                let by_lemma = fast
                    .map(|f| self.by_lemma(f, here, starts[k].1, f.pole[k], work))
                    .filter(|z| z.re.is_finite() && z.im.is_finite());
                let mut pull =
                    by_lemma.unwrap_or_else(|| self.log_derivative(here, starts[k].1, work));
                for (j, (&other, &other_real)) in lambda.iter().zip(&real).enumerate() {
                    if j != k {
                        pull -= (here - other).inv();
                    }
                    if !other_real {
                        pull -= (here - other.conj()).inv();
                    }
                }
                let step = pull.inv();
                if !(step.re.is_finite() && step.im.is_finite()) {
                    // At a root to the last bit (χ′/χ infinite), or lost:
                    // the certificate tells.
                    done[k] = true;
                    continue;
                }
                lambda[k] = here - step;
                if real[k] {
                    lambda[k].im = 0.0;
                }
                let size = step.norm();
                let scale = lambda[k].norm();
                // Converged, or stalled at rounding level.
                if size <= 4.0 * f64::EPSILON * scale
                    || (size <= 1e-10 * scale && size >= 0.5 * last[k])
                {
                    done[k] = true;
                }
                last[k] = size;
                moved = true;
            }
            if !moved {
                break;
            }
        }
        lambda
    }

    /// β / ‖A‖_F and the disk radius of the root `lambda` (module docs).
    fn certificate(&self, lambda: c64, own: Option<usize>, real: bool, work: &mut Work) -> Root {
        let (n, s, r) = (self.n, self.s, self.r);
        let failed = Root {
            lambda,
            real,
            backward: f64::INFINITY,
            radius: f64::INFINITY,
        };
        if !(lambda.re.is_finite() && lambda.im.is_finite()) {
            return failed;
        }
        self.sums(lambda, own, work);
        let m = self.local(lambda, own, work);
        let lu = Lu::factor(&work.n, m);
        // Two inverse iterations each, keeping the iterate of least
        // residual: with a non-normal N (an ill-conditioned root) the
        // second can be far worse than the first (Ipsen 1997; a κ ~ 5e5
        // root's residual went from 8e-13 to 2e-7), the start having almost
        // nothing along the left null vector.
        let start = vec![c64::new(1.0, 0.0); m];
        let n_mat = &work.n;
        let residual = |x: &[c64], adjoint: bool| -> f64 {
            (0..m)
                .map(|i| {
                    let row: c64 = if adjoint {
                        (0..m).map(|j| n_mat[j + i * m].conj() * x[j]).sum()
                    } else {
                        (0..m).map(|j| n_mat[i + j * m] * x[j]).sum()
                    };
                    row.norm_sqr()
                })
                .sum()
        };
        let best = |adjoint: bool| -> (Vec<c64>, f64) {
            let mut x = start.clone();
            let mut kept = (Vec::new(), f64::INFINITY);
            for _ in 0..2 {
                if adjoint {
                    lu.solve_adjoint(&mut x);
                } else {
                    lu.solve(&mut x);
                }
                normalise(&mut x);
                let r2 = residual(&x, adjoint);
                // NaN never kept: a NaN residual leaves INFINITY (refused).
                if r2 < kept.1 {
                    kept = (x.clone(), r2);
                }
            }
            kept
        };
        // N v, the rows that do not vanish by construction.
        let (v, res2) = best(false);
        let (y, _) = best(true);
        if v.is_empty() || y.is_empty() {
            return failed;
        }
        let u: Vec<c64> = (0..r)
            .map(|b| (0..n).map(|j| v[j] * self.e[b + j * r]).sum())
            .collect();
        // g = y_xᴴ T (1 × s).
        let g: Vec<c64> = (0..s)
            .map(|a| (0..n).map(|i| y[i].conj() * self.t[i + a * n]).sum())
            .collect();
        let (mut z2, mut y2) = (1.0, 1.0);
        let sr = s * r;
        for (w, _, t) in self.others(lambda, own) {
            let w2 = w.norm_sqr();
            let (f, k) = (
                &t[2 * sr..2 * sr + 2 * r],
                &t[2 * sr + 2 * r..2 * sr + 4 * r],
            );
            let (sm, l) = (
                &t[2 * sr + 4 * r..2 * sr + 4 * r + 2 * s],
                &t[2 * sr + 4 * r + 2 * s..2 * sr + 4 * r + 4 * s],
            );
            for c in 0..2 {
                // z_j = (λ F_j + K_j) u / p_j; y_jᴴ = (λ g S_j + g L_j) / p_j.
                let mut zc = c64::new(0.0, 0.0);
                for b in 0..r {
                    zc += u[b] * (lambda * f[c * r + b] + k[c * r + b]);
                }
                let mut yc = c64::new(0.0, 0.0);
                for a in 0..s {
                    yc += g[a] * (lambda * sm[a * 2 + c] + l[a * 2 + c]);
                }
                z2 += zc.norm_sqr() * w2;
                y2 += yc.norm_sqr() * w2;
            }
        }
        // yᴴ z = yᴴ v − g G′ u (work.gp is G′ at λ).
        let mut yz: c64 = y.iter().zip(&v).map(|(a, b)| a.conj() * b).sum();
        for a in 0..s {
            for b in 0..r {
                yz -= g[a] * work.gp[a * r + b] * u[b];
            }
        }
        let beta = res2.sqrt() / z2.sqrt();
        let kappa = (y2 * z2).sqrt() / yz.norm();
        let radius = 10.0 * kappa * beta + 8.0 * f64::EPSILON * lambda.norm();
        let backward = beta / self.norm.max(f64::MIN_POSITIVE);
        if !(radius.is_finite() && backward.is_finite()) {
            return failed;
        }
        Root {
            lambda,
            real,
            backward,
            radius,
        }
    }
}

/// Scratch reused by every root.
struct Work {
    pw: Vec<c64>,
    rw: Vec<c64>,
    pv: Vec<c64>,
    rv: Vec<c64>,
    g: Vec<c64>,
    gp: Vec<c64>,
    /// Σ_{j≠own} p_j′ / p_j.
    poles: c64,
    ge: Vec<c64>,
    n: Vec<c64>,
}

impl Work {
    fn new(l: &Structured) -> Self {
        let zero = vec![c64::new(0.0, 0.0); l.s * l.r];
        Self {
            pw: zero.clone(),
            rw: zero.clone(),
            pv: zero.clone(),
            rv: zero.clone(),
            g: zero.clone(),
            gp: zero,
            poles: c64::new(0.0, 0.0),
            ge: Vec::new(),
            n: Vec::new(),
        }
    }
}

fn normalise(v: &mut [c64]) {
    let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    if norm > 0.0 && norm.is_finite() {
        for z in v {
            *z /= norm;
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use faer::Mat;
    use proptest::prelude::*;
    use quell_test_support::run;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::cell::Cell;

    fn random(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| scale * rng.random_range(-1.0..1.0))
    }

    /// ρ R(θ), row-major.
    fn rotation(rho: f64, th: f64) -> [f64; 4] {
        [
            rho * th.cos(),
            -rho * th.sin(),
            rho * th.sin(),
            rho * th.cos(),
        ]
    }

    /// [[a − 0.01, b], [0, a + 0.01]] rotated by 0.6 rad (row-major): κ ≈
    /// b / 0.02, its entries all ~b so that the roots' rounding is ~ε b
    /// (unrotated they come out nearly exact).
    fn ill_block(a: f64, b: f64) -> [f64; 4] {
        let (c, sn) = (f64::cos(0.6), f64::sin(0.6));
        let m = [[a - 0.01, b], [0.0, a + 0.01]];
        let rot = [[c, -sn], [sn, c]];
        let at = |i: usize, j: usize| -> f64 {
            (0..2)
                .map(|k| (0..2).map(|l| rot[i][k] * m[k][l] * rot[j][l]).sum::<f64>())
                .sum()
        };
        [at(0, 0), at(0, 1), at(1, 0), at(1, 1)]
    }

    /// blkdiag of 2×2 row-major blocks.
    fn block_diagonal(blocks: &[[f64; 4]]) -> Mat<f64> {
        let n = 2 * blocks.len();
        Mat::from_fn(n, n, |i, j| {
            if i / 2 == j / 2 {
                blocks[i / 2][2 * (i % 2) + j % 2]
            } else {
                0.0
            }
        })
    }

    /// q damped rotations of distinct angles (a ZOH'd mode's shape: ρ < 1),
    /// a contracting random core, couplings of the given scales.
    struct Case {
        phi: Mat<f64>,
        modes: Vec<[f64; 4]>,
        e: Mat<f64>,
        f: Mat<f64>,
        s: Mat<f64>,
        t: Mat<f64>,
    }

    impl Case {
        fn new(seed: u64, (n, q, r, s): (usize, usize, usize, usize), coupling: f64) -> Self {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let modes: Vec<[f64; 4]> = (0..q)
                .map(|i| {
                    let th = 0.01 + 3.0 * (i as f64 + 0.5) / q as f64;
                    let rho = 0.999 - 0.2 * rng.random_range(0.0..1.0);
                    let (c, sn) = (rho * th.cos(), rho * th.sin());
                    // A ZOH'd mode is no rotation: skew it a little.
                    let k = 1.0 + 0.3 * rng.random_range(-1.0..1.0);
                    [c, -sn * k, sn / k, c]
                })
                .collect();
            // A closed loop's shape: damped rotations of distinct angles (and
            // two real eigenvalues), mixed a little.
            let blocks: Vec<[f64; 4]> = (0..n / 2)
                .map(|k| {
                    if k == 0 {
                        return [0.5, 0.0, 0.0, -0.3];
                    }
                    let th = 0.2 + 2.5 * k as f64 / (n / 2) as f64;
                    rotation(0.7 + 0.2 * rng.random_range(0.0..1.0), th)
                })
                .collect();
            let phi = Mat::from_fn(n, n, |i, j| {
                let mix = 0.02 / n as f64 * rng.random_range(-1.0..1.0);
                if i / 2 == j / 2 {
                    blocks[i / 2][2 * (i % 2) + j % 2] + mix
                } else {
                    mix
                }
            });
            Self {
                phi,
                modes,
                e: random(&mut rng, r, n, 1.0),
                f: random(&mut rng, 2 * q, r, coupling),
                s: random(&mut rng, s, 2 * q, 1.0),
                t: random(&mut rng, n, s, coupling),
            }
        }

        fn system(&self) -> CoupledLoop<'_> {
            CoupledLoop {
                phi: self.phi.as_ref(),
                modes: &self.modes,
                drive: (self.e.as_ref(), self.f.as_ref()),
                feedback: (self.s.nrows() > 0).then(|| (self.s.as_ref(), self.t.as_ref())),
            }
        }
    }

    /// The distance from `want` to the nearest computed eigenvalue.
    fn nearest(got: &CoupledSpectrum, want: c64) -> f64 {
        got.eigenvalues
            .iter()
            .map(|z| (z - want).norm())
            .fold(f64::INFINITY, f64::min)
    }

    /// Every dense eigenvalue has a structured one within `tol`·max(1, |λ|)
    /// and the counts agree (with the certificate's disjoint disks this
    /// matches them one to one); ρ to 1e-10 relative.
    fn assert_matches_dense(system: &CoupledLoop<'_>, got: &CoupledSpectrum, case: &str) {
        let dense = quell_linalg::eigenvalues("loop", system.dense().as_ref()).unwrap();
        assert_eq!(got.eigenvalues.len(), dense.len(), "{case}");
        for &(re, im) in &dense {
            let want = c64::new(re, im);
            let near = nearest(got, want);
            assert!(
                near <= 1e-9 * want.norm().max(1.0),
                "{case}: {want} off by {near:.1e}"
            );
        }
        let rho = quell_linalg::radius_of(&dense);
        assert!(
            (got.spectral_radius - rho).abs() <= 1e-10 * rho,
            "{case}: ρ {} vs dense {rho}",
            got.spectral_radius
        );
        assert!(
            got.error_bound <= ROOT_LIMIT
                && got.spectral_radius_bound <= ACCURACY
                && got.spectral_radius_bound
                    <= got.error_bound + 4.0 * f64::EPSILON * got.spectral_radius
                && got.backward_error <= BACKWARD_TOLERANCE,
            "{case}: {got:?}"
        );
    }

    /// Seeded random loops up to ~1 000 states, both couplings, cascades
    /// (no feedback) and one-sensor loops: certified, and the whole spectrum
    /// is faer's dense one.
    #[test]
    fn agrees_with_the_dense_eigenvalues() {
        for (seed, size, coupling) in [
            (1, (4, 3, 1, 1), 0.05),
            (2, (6, 20, 2, 0), 0.1),
            (3, (12, 40, 2, 2), 0.05),
            (4, (24, 150, 2, 2), 0.02),
            (5, (10, 300, 1, 1), 0.01),
            (6, (24, 490, 2, 2), 0.01),
        ] {
            let case = Case::new(seed, size, coupling);
            let system = case.system();
            // Each tracking alone certifies, and finds the dense spectrum.
            for tracking in [Tracking::Lemma, Tracking::Local] {
                let got = spectrum_by(&system, tracking)
                    .unwrap_or_else(|e| panic!("seed {seed}, {size:?}, {tracking:?}: {e}"));
                assert_matches_dense(
                    &system,
                    &got,
                    &format!("seed {seed}, {size:?}, {tracking:?}"),
                );
            }
        }
    }

    /// A mode neither driven nor seen keeps its eigenvalues exactly
    /// (its 2×2's, to rounding), the others move.
    #[test]
    fn an_uncoupled_mode_keeps_its_eigenvalues() {
        let mut case = Case::new(7, (8, 30, 2, 2), 0.05);
        let free = 11;
        for c in 0..2 {
            for b in 0..2 {
                case.f[(2 * free + c, b)] = 0.0;
                case.s[(b, 2 * free + c)] = 0.0;
            }
        }
        let system = case.system();
        let got = coupled_spectrum(&system).unwrap();
        assert_matches_dense(&system, &got, "one mode free");
        // The distance from mode i's own (uncoupled, complex) eigenvalue to
        // the nearest computed one.
        let own_nearest = |i: usize| {
            let m = case.modes[i];
            let (half, det) = (0.5 * (m[0] + m[3]), m[0] * m[3] - m[1] * m[2]);
            nearest(&got, c64::new(half, (det - half * half).sqrt()))
        };
        let near = own_nearest(free);
        assert!(near <= 4.0 * f64::EPSILON, "{near:.1e}");
        // A coupled mode's eigenvalue moved by far more than rounding.
        let moved = own_nearest(free + 1);
        assert!(moved > 1e-8, "{moved:.1e}");
    }

    /// A badly conditioned pair of real roots (a core block [[a − 0.01,
    /// 1e4], [0, a + 0.01]] rotated: κ ~ 5e5 on ‖A‖_F ~ 1e4, a disk of
    /// ~1e-5): wider than
    /// ACCURACY, but inside the unit circle it leaves ρ — a well conditioned
    /// rotation's — tight, and the loop is certified. Made the dominant
    /// pair, ρ is that uncertain and the loop is refused.
    #[test]
    fn an_ill_conditioned_root_away_from_rho_is_certified() {
        let loop_with = |a: f64| {
            let mut case = Case::new(9, (4, 6, 2, 2), 0.01);
            case.phi = block_diagonal(&[ill_block(a, 1e4), rotation(0.95, 0.7)]);
            // The modes neither drive nor see the block (through its 1e4
            // they would move its roots far): its κ is its own.
            for i in 0..2 {
                for b in 0..2 {
                    case.e[(b, i)] = 0.0;
                    case.t[(i, b)] = 0.0;
                }
            }
            case
        };
        let case = loop_with(0.5);
        let system = case.system();
        let got = coupled_spectrum(&system).unwrap();
        assert!(
            got.error_bound > ACCURACY && got.error_bound <= ROOT_LIMIT,
            "{:.1e}",
            got.error_bound
        );
        assert!(
            got.spectral_radius_bound <= 1e-9,
            "{:.1e}",
            got.spectral_radius_bound
        );
        let dense = quell_linalg::eigenvalues("loop", system.dense().as_ref()).unwrap();
        let rho = quell_linalg::radius_of(&dense);
        assert!(
            (got.spectral_radius - rho).abs() <= 1e-10,
            "{got:?} vs {rho}"
        );
        // Every dense eigenvalue (itself off by up to ~κ ε ‖A‖) in a disk.
        for &(re, im) in &dense {
            let want = c64::new(re, im);
            let near = nearest(&got, want);
            assert!(near <= got.error_bound, "{want} off by {near:.1e}");
        }
        let err = coupled_spectrum(&loop_with(0.97).system()).unwrap_err();
        assert!(
            matches!(&err, SimError::Uncertified { reason } if reason.contains("enclosed only")),
            "{err}"
        );
    }

    /// Two modes with the same M (a repeated eigenvalue pair, both
    /// coupled): refused, never a guess. Split by 1e-6 they are two
    /// distinct roots again, certified and right.
    #[test]
    fn repeated_eigenvalues_are_refused_and_split_ones_certified() {
        let mut case = Case::new(8, (6, 12, 2, 2), 0.05);
        case.modes[5] = case.modes[4];
        let err = coupled_spectrum(&case.system()).unwrap_err();
        assert!(matches!(err, SimError::Uncertified { .. }), "{err}");
        let m = case.modes[4];
        case.modes[5] = [m[0] * (1.0 + 1e-6), m[1], m[2], m[3] * (1.0 + 1e-6)];
        let system = case.system();
        let got = coupled_spectrum(&system).unwrap();
        assert_matches_dense(&system, &got, "split by 1e-6");
    }

    /// Coupling strong enough that the roots move far from where they
    /// started: certified where the tracking holds (checked against the
    /// dense spectrum), refused where it does not — both happen.
    #[test]
    fn strong_coupling_is_certified_or_refused() {
        let (mut certified, mut refused) = (0, 0);
        for coupling in [0.1, 0.3, 1.0, 3.0] {
            for seed in 10..14 {
                let case = Case::new(seed, (6, 25, 2, 2), coupling);
                let system = case.system();
                match coupled_spectrum(&system) {
                    Ok(got) => {
                        assert_matches_dense(&system, &got, &format!("coupling {coupling}"));
                        certified += 1;
                    }
                    Err(SimError::Uncertified { reason }) => {
                        eprintln!("coupling {coupling}, seed {seed}: {reason}");
                        refused += 1;
                    }
                    Err(e) => panic!("{e}"),
                }
            }
        }
        assert!(
            certified > 0 && refused > 0,
            "{certified} certified, {refused} refused"
        );
    }

    /// tr(N⁻¹) from the triangles against the inverse by solves, and the
    /// adjoint solve against the transpose, on random complex matrices.
    #[test]
    fn the_small_lu_inverts() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for m in [1, 2, 5, 26] {
            let a: Vec<c64> = (0..m * m)
                .map(|_| c64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
                .collect();
            let lu = Lu::factor(&a, m);
            let mut trace = c64::new(0.0, 0.0);
            for j in 0..m {
                let mut col = vec![c64::new(0.0, 0.0); m];
                col[j] = c64::new(1.0, 0.0);
                lu.solve(&mut col);
                trace += col[j];
                // A col = e_j.
                for i in 0..m {
                    let back: c64 = (0..m).map(|k| a[i + k * m] * col[k]).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((back - want).norm() < 1e-12, "m {m}");
                }
            }
            assert!((lu.trace_inverse() - trace).norm() < 1e-12 * trace.norm().max(1.0));
            let b: Vec<c64> = (0..m).map(|i| c64::new(i as f64, 1.0)).collect();
            let mut y = b.clone();
            lu.solve_adjoint(&mut y);
            for i in 0..m {
                let back: c64 = (0..m).map(|k| a[k + i * m].conj() * y[k]).sum();
                assert!((back - b[i]).norm() < 1e-11 * (m as f64), "m {m}");
            }
        }
    }

    /// Sizes and non-finite entries as `coupled_output_stats` checks them.
    #[test]
    fn rejects_what_does_not_fit() {
        let case = Case::new(9, (4, 2, 1, 1), 0.1);
        let bad_f = Mat::<f64>::zeros(3, 1);
        let system = CoupledLoop {
            drive: (case.e.as_ref(), bad_f.as_ref()),
            ..case.system()
        };
        assert!(matches!(
            coupled_spectrum(&system),
            Err(SimError::Dimension {
                what: "drive F",
                ..
            })
        ));
        let nan = [[f64::NAN, 0.0, 0.0, 0.5], [0.5, 0.0, 0.0, 0.5]];
        let system = CoupledLoop {
            modes: &nan,
            ..case.system()
        };
        assert!(matches!(
            coupled_spectrum(&system),
            Err(SimError::NonFinite { what: "modes" })
        ));
    }

    /// What the dense reference is good to on the well-conditioned loops.
    const REFERENCE_FLOOR: f64 = 1e-10;

    /// A seeded loop of the property test below: `pairs` damped rotation
    /// pairs in the core (the first a badly conditioned pair when `ill`), q
    /// modes, couplings of rank 1 … 2 and scale 1e-3 … 0.3.
    fn seeded(seed: u64, pairs: usize, q: usize, ill: bool) -> Case {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = 2 * pairs;
        let r = rng.random_range(1..=2usize);
        let s = rng.random_range(0..=2usize);
        let coupling = 10f64.powf(rng.random_range(-3.0..-0.5));
        let mut blocks: Vec<[f64; 4]> = (0..pairs)
            .map(|k| {
                let th = 0.2 + 2.5 * (k as f64 + rng.random_range(0.0..0.5)) / pairs as f64;
                rotation(0.6 + 0.3 * rng.random_range(0.0..1.0), th)
            })
            .collect();
        if ill {
            let a = rng.random_range(0.1..0.5);
            blocks[0] = ill_block(a, 10f64.powf(rng.random_range(2.0..4.0)));
        }
        let phi = block_diagonal(&blocks);
        let modes: Vec<[f64; 4]> = (0..q)
            .map(|i| {
                let th = 0.01 + 3.0 * (i as f64 + rng.random_range(0.1..0.9)) / q as f64;
                let rho = 0.999 - 0.2 * rng.random_range(0.0..1.0);
                let k = 1.0 + 0.3 * rng.random_range(-1.0..1.0);
                let (c, sn) = (rho * th.cos(), rho * th.sin());
                [c, -sn * k, sn / k, c]
            })
            .collect();
        let mut e = random(&mut rng, r, n, 1.0);
        let f = random(&mut rng, 2 * q, r, coupling);
        let sm = random(&mut rng, s, 2 * q, 1.0);
        let mut t = random(&mut rng, n, s, coupling);
        if ill {
            // The modes neither drive nor see the ill block (through its large
            // entries they would move its roots far): its κ is its own.
            for i in 0..2 {
                for b in 0..r {
                    e[(b, i)] = 0.0;
                }
                for a in 0..s {
                    t[(i, a)] = 0.0;
                }
            }
        }
        Case {
            phi,
            modes,
            e,
            f,
            s: sm,
            t,
        }
    }

    /// The certificate is never violated (a property test; docs/robustness.md).
    ///
    /// On seeded random coupled loops — a core of damped rotations (and, in a
    /// third of the cases, a badly conditioned pair: a rotated block
    /// [[a − d, b], [0, a + d]] with κ ≈ b / 2d up to ~1e6, whose disks are
    /// wide), 1 … 60 decoupled 2×2 modes, drive and feedback couplings of rank
    /// 1 … 2 and scale 1e-3 … 0.3 — every certified spectrum must have
    ///
    /// * n + 2q eigenvalues, every one of faer's dense eigenvalues of the loop
    ///   within a certified disk (`error_bound`) of one of them;
    /// * ρ within `spectral_radius_bound` of the dense ρ, and that bound within
    ///   `ACCURACY`·max(1, ρ) and at most `error_bound`.
    ///
    /// The dense reference is itself off by ~κ ε ‖A‖; where that is not far
    /// below the disk (the well-conditioned cases, disks ~1e-14) a floor of
    /// 1e-10 stands for it, far below any missed or misplaced root (which is
    /// off by the coupling, ≥ 1e-6 here). A refused loop (`Uncertified`) is
    /// no violation; the test requires that most are certified.
    #[test]
    fn the_certificate_holds_the_dense_spectrum() {
        let (certified, refused, wide) = (Cell::new(0u32), Cell::new(0u32), Cell::new(0u32));
        let by_lemma = Cell::new(0u32);
        run(
            "coupled spectrum certificate",
            96,
            (1usize..=8, 1usize..=60, 0u32..3, any::<u64>()),
            |(pairs, q, kind, seed)| {
                let c = seeded(seed, pairs, q, kind == 0);
                let system = c.system();
                let got = match coupled_spectrum(&system) {
                    Ok(got) => got,
                    Err(SimError::Uncertified { .. }) => {
                        refused.set(refused.get() + 1);
                        return 0.0;
                    }
                    Err(e) => panic!("{e}"),
                };
                certified.set(certified.get() + 1);
                if spectrum_by(&system, Tracking::Lemma).is_ok() {
                    by_lemma.set(by_lemma.get() + 1);
                }
                if got.error_bound > ACCURACY {
                    wide.set(wide.get() + 1);
                }
                let dense = quell_linalg::eigenvalues("loop", system.dense().as_ref()).unwrap();
                assert_eq!(got.eigenvalues.len(), dense.len());
                let allowed = got.error_bound.max(REFERENCE_FLOOR);
                let mut worst = 0.0f64;
                for &(re, im) in &dense {
                    let want = c64::new(re, im);
                    worst = worst.max(nearest(&got, want) / allowed);
                }
                let rho = quell_linalg::radius_of(&dense);
                let rho_allowed = got.spectral_radius_bound.max(REFERENCE_FLOOR);
                worst = worst.max((got.spectral_radius - rho).abs() / rho_allowed);
                // The bound's own promises.
                assert!(got.spectral_radius_bound <= ACCURACY * got.spectral_radius.max(1.0));
                assert!(
                    got.spectral_radius_bound
                        <= got.error_bound + 4.0 * f64::EPSILON * got.spectral_radius
                );
                worst
            },
        );
        eprintln!(
            "{} certified ({} by the lemma's tracking alone, {} with a disk wider than \
                 ACCURACY), {} refused",
            certified.get(),
            by_lemma.get(),
            wide.get(),
            refused.get()
        );
        // The lemma's tracking is the one that runs: the local LU's is its
        // fallback.
        assert!(
            10 * by_lemma.get() >= 9 * certified.get(),
            "{} of {} by the lemma",
            by_lemma.get(),
            certified.get()
        );
        assert!(
            certified.get() >= 3 * refused.get() && wide.get() > 0,
            "{} certified, {} wide, {} refused",
            certified.get(),
            wide.get(),
            refused.get()
        );
    }
}
