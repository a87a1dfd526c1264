//! χ′/χ of a [`crate::CoupledLoop`] by the determinant lemma on an
//! eigendecomposition of its core, for [`crate::coupled_spectrum`]'s root
//! tracking: O((n + q)·s·r) per evaluation instead of an (n + 2)-state LU.
//!
//! With Φ = V Λ V⁻¹, D = λ − Φ, G = Σ_j S_j (λ − M_j)⁻¹ F_j (s × r) and
//! H = E D⁻¹ T = Σ_k e_k t_kᵀ / (λ − λ_k) (e_k = (E V)[:, k], t_kᵀ =
//! (V⁻¹ T)[k, :]), Schur's complement and Sylvester's identity give
//!
//! ```text
//!     χ(λ) = det(λ − A) = det D · Π_j p_j · det(I_s − G H).
//! ```
//!
//! The tracked root's own pole is divided out analytically, so that the
//! evaluation is smooth at its start: for a root from the core's λ_k,
//! with X = I − G H₍ₖ₎ (H without pole k), g = G e_k and c = t_kᵀ X⁻¹ g,
//! (λ − λ_k) det(I − G H) = det X · (λ − λ_k − c); for a root from mode
//! i, with X = I − G₍ᵢ₎ H (G without mode i) and Y = F_i H X⁻¹ S_i (2 × 2),
//! p_i det(I − G H) = det X · det(λ − M_i − Y). The log-derivatives of these
//! products are what [`CoreModes::core_root`] and [`CoreModes::mode_root`]
//! return. Accuracy needs V well conditioned; the tracking only proposes
//! roots — [`crate::coupled_spectrum`]'s certificate (the LU residual) is
//! the proof, and the LU tracking runs where this one does not certify.

use faer::{c64, MatRef};

use crate::small_lu::Lu;

/// The core's eigendecomposition as the lemma reads it.
pub(crate) struct CoreModes {
    r: usize,
    s: usize,
    /// λ_k, every eigenvalue of Φ.
    lambda: Vec<c64>,
    /// E V, r × n column-major (e_k = column k).
    ev: Vec<c64>,
    /// V⁻¹ T, n × s row-major (t_k = row k).
    vt: Vec<c64>,
}

/// Small complex products, row-major: (a × b) · (b × c).
fn mul(x: &[c64], y: &[c64], (a, b, c): (usize, usize, usize)) -> Vec<c64> {
    let mut out = vec![c64::new(0.0, 0.0); a * c];
    for i in 0..a {
        for k in 0..b {
            let xik = x[i * b + k];
            for j in 0..c {
                out[i * c + j] += xik * y[k * c + j];
            }
        }
    }
    out
}

/// X⁻¹ of a small row-major matrix (m × m) by the pivoted LU.
fn inverse(x: &[c64], m: usize) -> Vec<c64> {
    // Lu works column-major: factor Xᵀ's layout (= X row-major) as X.
    let col_major: Vec<c64> = (0..m * m).map(|p| x[(p % m) * m + p / m]).collect();
    let lu = Lu::factor(&col_major, m);
    let mut inv = vec![c64::new(0.0, 0.0); m * m];
    let mut e = vec![c64::new(0.0, 0.0); m];
    for j in 0..m {
        e.fill(c64::new(0.0, 0.0));
        e[j] = c64::new(1.0, 0.0);
        lu.solve(&mut e);
        for i in 0..m {
            inv[i * m + j] = e[i];
        }
    }
    inv
}

fn trace(x: &[c64], m: usize) -> c64 {
    (0..m).map(|i| x[i * m + i]).sum()
}

impl CoreModes {
    /// From Φ (n × n), E (r × n) and T (n × s) column-major; `None` when
    /// the eigendecomposition fails or is not finite.
    pub(crate) fn of(
        phi: MatRef<'_, f64>,
        e: &[f64],
        t: &[f64],
        r: usize,
        s: usize,
    ) -> Option<Self> {
        use faer::linalg::solvers::Solve;
        let n = phi.nrows();
        let evd = phi.eigen().ok()?;
        let v = evd.U();
        let lambda: Vec<c64> = (0..n).map(|k| evd.S()[k]).collect();
        let ev: Vec<c64> = (0..n)
            .flat_map(|k| (0..r).map(move |b| (0..n).map(|j| v[(j, k)] * e[b + j * r]).sum()))
            .collect();
        let t_c = faer::Mat::<c64>::from_fn(n, s, |i, a| c64::new(t[i + a * n], 0.0));
        let solved = v.partial_piv_lu().solve(t_c.as_ref());
        let vt: Vec<c64> = (0..n)
            .flat_map(|k| (0..s).map(move |a| (k, a)))
            .map(|(k, a)| solved[(k, a)])
            .collect();
        let finite = |z: &c64| z.re.is_finite() && z.im.is_finite();
        (lambda.iter().all(finite) && ev.iter().all(finite) && vt.iter().all(finite)).then_some(
            Self {
                r,
                s,
                lambda,
                ev,
                vt,
            },
        )
    }

    /// The index of the eigenvalue nearest `mu`, and its distance.
    pub(crate) fn nearest(&self, mu: c64) -> (usize, f64) {
        self.lambda
            .iter()
            .enumerate()
            .map(|(k, &l)| (k, (l - mu).norm()))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a })
    }

    /// H, H′ (r × s row-major) over every pole but `skip`, and Σ 1/(λ − λ_k)
    /// over them.
    fn h(&self, lambda: c64, skip: Option<usize>) -> (Vec<c64>, Vec<c64>, c64) {
        let (r, s) = (self.r, self.s);
        let zero = c64::new(0.0, 0.0);
        let (mut h, mut hp, mut sum) = (vec![zero; r * s], vec![zero; r * s], zero);
        for (k, &l) in self.lambda.iter().enumerate() {
            if Some(k) == skip {
                continue;
            }
            let w = (lambda - l).inv();
            sum += w;
            let w2 = w * w;
            for b in 0..r {
                let eb = self.ev[b + k * r];
                for a in 0..s {
                    let x = eb * self.vt[k * s + a];
                    h[b * s + a] += w * x;
                    hp[b * s + a] -= w2 * x;
                }
            }
        }
        (h, hp, sum)
    }

    /// X⁻¹ and X′ for X = I − G H, X′ = −G′ H − G H′ (s × s).
    fn x(&self, (g, gp): (&[c64], &[c64]), (h, hp): (&[c64], &[c64])) -> [Vec<c64>; 2] {
        let (r, s) = (self.r, self.s);
        let gh = mul(g, h, (s, r, s));
        let x: Vec<c64> = (0..s * s)
            .map(|p| c64::new(f64::from(u8::from(p / s == p % s)), 0.0) - gh[p])
            .collect();
        let (a, b) = (mul(gp, h, (s, r, s)), mul(g, hp, (s, r, s)));
        let xp: Vec<c64> = a.iter().zip(&b).map(|(p, q)| -(p + q)).collect();
        [inverse(&x, s), xp]
    }

    /// χ′/χ at `lambda` for the root tracked from the core's eigenvalue k,
    /// from G, G′ (s × r row-major) over every mode and Σ_j p_j′/p_j.
    pub(crate) fn core_root(
        &self,
        lambda: c64,
        k: usize,
        g: &[c64],
        gp: &[c64],
        poles: c64,
    ) -> c64 {
        let (r, s) = (self.r, self.s);
        let (h, hp, sum) = self.h(lambda, Some(k));
        let [xi, xp] = self.x((g, gp), (&h, &hp));
        let ek = &self.ev[k * r..(k + 1) * r];
        let tk = &self.vt[k * s..(k + 1) * s];
        let gk = mul(g, ek, (s, r, 1));
        let gpk = mul(gp, ek, (s, r, 1));
        let xg = mul(&xi, &gk, (s, s, 1));
        let c: c64 = tk.iter().zip(&xg).map(|(a, b)| a * b).sum();
        // c′ = t X⁻¹ (g′ − X′ X⁻¹ g).
        let inner: Vec<c64> = gpk
            .iter()
            .zip(mul(&xp, &xg, (s, s, 1)))
            .map(|(a, b)| a - b)
            .collect();
        let cp: c64 = tk
            .iter()
            .zip(mul(&xi, &inner, (s, s, 1)))
            .map(|(a, b)| a * b)
            .sum();
        let trace_x = trace(&mul(&xi, &xp, (s, s, s)), s);
        sum + poles + trace_x + (c64::new(1.0, 0.0) - cp) / (lambda - self.lambda[k] - c)
    }

    /// χ′/χ at `lambda` for the root tracked from mode i (M_i row-major,
    /// F_i 2 × r and S_i s × 2 row-major), from G, G′ and Σ p_j′/p_j over
    /// every other mode.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn mode_root(
        &self,
        lambda: c64,
        g: &[c64],
        gp: &[c64],
        poles: c64,
        m: [f64; 4],
        f: &[f64],
        sm: &[f64],
    ) -> c64 {
        let (r, s) = (self.r, self.s);
        let (h, hp, sum) = self.h(lambda, None);
        let [xi, xp] = self.x((g, gp), (&h, &hp));
        let f: Vec<c64> = f.iter().map(|&v| c64::new(v, 0.0)).collect();
        let sm: Vec<c64> = sm.iter().map(|&v| c64::new(v, 0.0)).collect();
        // Y = F H X⁻¹ S; Y′ = F (H′ X⁻¹ − H X⁻¹ X′ X⁻¹) S.
        let hx = mul(&h, &xi, (r, s, s));
        let y = mul(&mul(&f, &hx, (2, r, s)), &sm, (2, s, 2));
        let hpx = mul(&hp, &xi, (r, s, s));
        let hxx = mul(&mul(&hx, &xp, (r, s, s)), &xi, (r, s, s));
        let d: Vec<c64> = hpx.iter().zip(&hxx).map(|(a, b)| a - b).collect();
        let yp = mul(&mul(&f, &d, (2, r, s)), &sm, (2, s, 2));
        let z = [
            lambda - m[0] - y[0],
            -m[1] - y[1],
            -m[2] - y[2],
            lambda - m[3] - y[3],
        ];
        let one = c64::new(1.0, 0.0);
        let zp = [one - yp[0], -yp[1], -yp[2], one - yp[3]];
        // tr(Z⁻¹ Z′), Z⁻¹ = adj Z / det Z.
        let det = z[0] * z[3] - z[1] * z[2];
        let tr = (z[3] * zp[0] - z[1] * zp[2] - z[2] * zp[1] + z[0] * zp[3]) / det;
        sum + poles + trace(&mul(&xi, &xp, (s, s, s)), s) + tr
    }
}
