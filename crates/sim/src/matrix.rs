//! Φ as a plain column-major slice and y = A x on it: what the reference
//! loop ([`crate::fold_naive`]) and the kernels' set-up share.

use faer::MatRef;

/// Column-major copy of Φ.
pub(crate) fn dense(phi: MatRef<'_, f64>) -> Vec<f64> {
    let n = phi.nrows();
    let mut a = Vec::with_capacity(n * n);
    for j in 0..phi.ncols() {
        for i in 0..n {
            a.push(phi[(i, j)]);
        }
    }
    a
}

/// y = A x for column-major n×n A. Always inlined: inside a pulp operation
/// (`coupled.rs`) it is then compiled for the CPU found at run time.
#[inline(always)]
pub(crate) fn mat_vec(a: &[f64], n: usize, x: &[f64], y: &mut [f64]) {
    y[..n].fill(0.0);
    // n = 0: nothing to do (and chunks_exact needs a non-zero size).
    for (col, &xj) in a.chunks_exact(n.max(1)).zip(x) {
        for (yi, &aij) in y[..n].iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}
