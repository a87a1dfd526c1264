//! The LU factorisation with partial pivoting of the small complex
//! matrices of [`crate::coupled_spectrum`]'s local problems ((n + 2)
//! states): solves with N and Nᴴ and tr(N⁻¹), on column-major buffers.

use faer::c64;

/// P N = L U of a small complex matrix (column-major), partial pivoting; an
/// exactly zero pivot is floored at ε·max|N| so that a matrix singular at an
/// exact eigenvalue still yields its null vector by inverse iteration.
pub(crate) struct Lu {
    m: usize,
    a: Vec<c64>,
    piv: Vec<usize>,
}

impl Lu {
    pub(crate) fn factor(a: &[c64], m: usize) -> Self {
        let mut a = a.to_vec();
        let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let floor = if scale > 0.0 {
            f64::EPSILON * scale
        } else {
            f64::MIN_POSITIVE
        };
        let mut piv = vec![0; m];
        for k in 0..m {
            let p = (k..m)
                .max_by(|&i, &j| a[i + k * m].norm_sqr().total_cmp(&a[j + k * m].norm_sqr()))
                .unwrap_or(k);
            piv[k] = p;
            if p != k {
                for j in 0..m {
                    a.swap(k + j * m, p + j * m);
                }
            }
            if a[k + k * m].norm_sqr() == 0.0 {
                a[k + k * m] = c64::new(floor, 0.0);
            }
            let inv = a[k + k * m].inv();
            for i in k + 1..m {
                a[i + k * m] *= inv;
            }
            for j in k + 1..m {
                let akj = a[k + j * m];
                if akj.norm_sqr() == 0.0 {
                    continue;
                }
                for i in k + 1..m {
                    let lik = a[i + k * m];
                    a[i + j * m] -= lik * akj;
                }
            }
        }
        Self { m, a, piv }
    }

    /// b ← N⁻¹ b.
    pub(crate) fn solve(&self, b: &mut [c64]) {
        let (m, a) = (self.m, &self.a);
        for k in 0..m {
            b.swap(k, self.piv[k]);
        }
        for j in 0..m {
            let bj = b[j];
            for i in j + 1..m {
                b[i] -= a[i + j * m] * bj;
            }
        }
        for j in (0..m).rev() {
            b[j] /= a[j + j * m];
            let bj = b[j];
            for i in 0..j {
                b[i] -= a[i + j * m] * bj;
            }
        }
    }

    /// b ← N⁻ᴴ b: Nᴴ = Uᴴ Lᴴ P.
    pub(crate) fn solve_adjoint(&self, b: &mut [c64]) {
        let (m, a) = (self.m, &self.a);
        for i in 0..m {
            let mut acc = b[i];
            for k in 0..i {
                acc -= a[k + i * m].conj() * b[k];
            }
            b[i] = acc / a[i + i * m].conj();
        }
        for i in (0..m).rev() {
            let mut acc = b[i];
            for k in i + 1..m {
                acc -= a[k + i * m].conj() * b[k];
            }
            b[i] = acc;
        }
        for k in (0..m).rev() {
            b.swap(k, self.piv[k]);
        }
    }

    /// tr(N⁻¹) = tr(U⁻¹ L⁻¹ P) from the triangles' inverses (m³/3, a third
    /// of the whole inverse).
    pub(crate) fn trace_inverse(&self) -> c64 {
        let (m, a) = (self.m, &self.a);
        let zero = c64::new(0.0, 0.0);
        let (mut ui, mut li) = (vec![zero; m * m], vec![zero; m * m]);
        for j in 0..m {
            ui[j + j * m] = a[j + j * m].inv();
            for i in (0..j).rev() {
                let acc: c64 = (i + 1..=j).map(|k| a[i + k * m] * ui[k + j * m]).sum();
                ui[i + j * m] = -acc / a[i + i * m];
            }
            li[j + j * m] = c64::new(1.0, 0.0);
            for i in j + 1..m {
                let acc: c64 = (j..i).map(|k| a[i + k * m] * li[k + j * m]).sum();
                li[i + j * m] = -acc;
            }
        }
        // P e_i = e_π(i): follow e_i through the row swaps.
        let mut trace = zero;
        for i in 0..m {
            let mut pos = i;
            for (k, &p) in self.piv.iter().enumerate() {
                if pos == k {
                    pos = p;
                } else if pos == p {
                    pos = k;
                }
            }
            // (U⁻¹ L⁻¹ P)[i, i] = Σ_k U⁻¹[i, k] L⁻¹[k, π(i)], k ≥ max(i, π(i)).
            trace += (i.max(pos)..m)
                .map(|k| ui[i + k * m] * li[k + pos * m])
                .sum::<c64>();
        }
        trace
    }
}
