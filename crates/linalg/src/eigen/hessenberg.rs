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
            for j in k + 1..n {
                let cj = j * n;
                let mut s = h[cj + k + 1];
                for t in k + 2..n {
                    s += h[col + t] * h[cj + t];
                }
                s *= tau;
                h[cj + k + 1] -= s;
                for t in k + 2..n {
                    h[cj + t] -= s * h[col + t];
                }
            }
        }
        h[col + k + 1] = beta;
        h[col + k + 2..col + n].fill(0.0);
    }
}
