//! Step 2: Householder reduction to upper Hessenberg form (LAPACK `dgehd2`).

use super::householder::larfg;

/// LAPACK `dgehd2`: A ← QᵀAQ upper Hessenberg, with the entries below the
/// subdiagonal set to exact zeros. `w` (length n) is workspace.
pub(super) fn hessenberg(h: &mut [f64], n: usize, w: &mut [f64]) {
    for k in 0..n.saturating_sub(2) {
        // Pₖ = I − τvvᵀ on rows/columns k+1..n, v = (1, v_{k+2}, …) stored
        // in column k below the subdiagonal while it is applied.
        let col = k * n;
        let (beta, tau) = larfg(h[col + k + 1], &mut h[col + k + 2..col + n]);
        if tau != 0.0 {
            // From the right, H ← H·P on columns k+1..n: w = H(:, k+1:n)·v
            // by column axpys (contiguous), then H(:, t) −= τ·w·v_t.
            w.copy_from_slice(&h[(k + 1) * n..(k + 2) * n]);
            for t in k + 2..n {
                let vt = h[col + t];
                for (wi, &hi) in w.iter_mut().zip(&h[t * n..(t + 1) * n]) {
                    *wi += hi * vt;
                }
            }
            for t in k + 1..n {
                let vt = if t == k + 1 { tau } else { tau * h[col + t] };
                for (hi, &wi) in h[t * n..(t + 1) * n].iter_mut().zip(w.iter()) {
                    *hi -= wi * vt;
                }
            }
            // From the left, H ← P·H on rows k+1..n of columns k+1..n
            // (column k is (β, 0, …) by construction).
            let (head, tail) = h.split_at_mut((k + 1) * n);
            let v = &head[col + k + 2..col + n];
            for group in tail.chunks_mut(4 * n) {
                if group.len() == 4 * n {
                    let (c0, rest) = group.split_at_mut(n);
                    let (c1, rest) = rest.split_at_mut(n);
                    let (c2, c3) = rest.split_at_mut(n);
                    reflect_from_left([c0, c1, c2, c3], v, k + 1, tau);
                } else {
                    for c in group.chunks_exact_mut(n) {
                        reflect_from_left([c], v, k + 1, tau);
                    }
                }
            }
        }
        h[col + k + 1] = beta;
        h[col + k + 2..col + n].fill(0.0);
    }
}

/// Columns c ← c − τ·(uᵀc)·u with u = (1, v) on rows r.., W columns at a
/// time: each column's uᵀc is a chain of dependent adds, so W columns run W
/// chains side by side (each summed in the order of one column alone: the
/// same numbers as column by column).
#[inline(always)]
fn reflect_from_left<const W: usize>(mut cols: [&mut [f64]; W], v: &[f64], r: usize, tau: f64) {
    let mut s: [f64; W] = std::array::from_fn(|c| cols[c][r]);
    {
        let below: [&[f64]; W] = std::array::from_fn(|c| &cols[c][r + 1..r + 1 + v.len()]);
        for (t, &vt) in v.iter().enumerate() {
            for c in 0..W {
                s[c] += vt * below[c][t];
            }
        }
    }
    for (col, s) in cols.iter_mut().zip(s) {
        let s = s * tau;
        col[r] -= s;
        for (x, &vt) in col[r + 1..].iter_mut().zip(v) {
            *x -= s * vt;
        }
    }
}
