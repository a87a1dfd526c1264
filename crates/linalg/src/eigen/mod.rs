//! Eigenvalues of small dense real matrices, in place and without allocation.
//!
//! At 4×4 faer's general `eigenvalues()` spends its time on allocation and
//! the machinery of its multishift QR, not arithmetic (docs/performance.md,
//! `spectral_radius/*`), and the spectral radius
//! of A − BK is taken once per LQR design. [`eigenvalues_small_in_place`] is
//! the textbook dense path, working in the caller's column-major buffer
//! (entry (i, j) of the n×n matrix is `a[i + j·n]`, as in [`crate::dense`]):
//!
//! 1. **Balancing** (LAPACK `dgebal`, scaling only): D⁻¹AD with D diagonal,
//!    each dᵢ a power of two so that the similarity is exact. Row and column
//!    i are scaled by 1/f and f while that brings ‖A(:, i)‖₂ + ‖A(i, :)‖₂
//!    below 0.95 of its value: this reduces ‖A‖_F, and with it the backward
//!    error ε‖A‖ of everything that follows. No permutations: they only
//!    isolate eigenvalues that the QR iteration deflates anyway.
//! 2. **Hessenberg reduction** (LAPACK `dgehd2`): H = QᵀAQ with
//!    Q = P₀P₁⋯P_{n−3}, Pₖ = I − τₖvₖvₖᵀ the Householder reflector (`dlarfg`)
//!    that maps A(k+1:n, k) to (β, 0, …, 0) with |β| = ‖A(k+1:n, k)‖₂.
//!    Orthogonal, so backward stable: the eigenvalues of H are those of
//!    A + E with ‖E‖_F ≲ c·n²·ε‖A‖_F.
//! 3. **Francis double-shift QR** (LAPACK `dlahqr`, eigenvalues only). On the
//!    active block H(l:i, l:i) the shifts σ₁, σ₂ are the eigenvalues of its
//!    trailing 2×2; the first column of (H − σ₁)(H − σ₂) =
//!    H² − (σ₁+σ₂)H + σ₁σ₂ has three non-zeros, a 3×3 reflector with that
//!    column creates a bulge, and n − 2 more reflectors chase it off the
//!    bottom (implicit Q theorem: this is one double QR step, in real
//!    arithmetic even for complex σ). The step starts at row m ≥ l where
//!    two consecutive subdiagonals are small enough that starting there
//!    perturbs H by less than ε‖H‖.
//!    * Deflation: h_{k,k−1} is set to zero when
//!      |h_{k,k−1}| ≤ ε(|h_{k−1,k−1}| + |h_{kk}|) *and* the refinement of
//!      Ahues & Tisseur (LAPACK Working Note 122, 1997; `dlahqr`'s test) holds:
//!      with ab = max, ba = min of |h_{k,k−1}|, |h_{k−1,k}| and aa = max,
//!      bb = min of |h_{kk}|, |h_{k−1,k−1} − h_{kk}|,
//!      ba·(ab/s) ≤ max(smlnum, ε·bb·(aa/s)), s = aa + ab. The product
//!      h_{k,k−1}·h_{k−1,k} is what the eigenvalues actually feel, so this
//!      keeps small-but-relevant couplings (graded matrices) that the
//!      plain test would drop.
//!    * Exceptional shifts after 10 and 20 iterations without a deflation
//!      (the `dlahqr` constants 0.75 and −0.4375, from the top, resp. the
//!      bottom, of the active block): they break the cycles of the standard
//!      shift, e.g. on a cyclic permutation matrix.
//!    * At most 30·max(10, n) iterations per deflation (`dlahqr`'s ITMAX);
//!      past that the routine gives up and returns `false`.
//! 4. **2×2 blocks** (LAPACK `dlanv2`): a rotation makes the diagonal equal,
//!    [[a, b], [c, a]], and then the eigenvalues are a ± √(bc) (real, when
//!    bc ≥ 0, after one more rotation to triangular form) or a ± i√|bc|,
//!    with no cancellation; real pairs are first split by
//!    z = p + sign(p)·√(p² + bc), p = (a − d)/2: λ₁ = d + z,
//!    λ₂ = d − bc/z, the cancellation-free form of the quadratic formula.
//!
//! Eigenvalues are returned at the position where they deflate; a complex
//! pair occupies consecutive positions, positive imaginary part first, with
//! bit-identical real parts. The cost is ≈ (10/3)n³ flops for the reduction
//! and O(n²) per QR step, two to four steps per eigenvalue on typical input.
//!
//! Inside: `balance.rs` (step 1), `hessenberg.rs` (step 2), `qr.rs` (steps
//! 3 and 4) and `householder.rs`, the machine constants, safe norms and the
//! reflector they share.

mod balance;
mod hessenberg;
mod householder;
mod qr;
#[cfg(test)]
mod tests;

/// Largest order for which [`crate::spectral_radius`] uses
/// [`eigenvalues_small_in_place`] on a stack copy; faer's solver takes over
/// above, where its blocked algorithms pay for their setup.
pub const SMALL_MAX: usize = 32;

/// The eigenvalues of a small square matrix as (re, im) pairs, in the order
/// of [`eigenvalues_small_in_place`] (which this allocates for); `None` if
/// `a` is not square, has a non-finite entry or the QR iteration does not
/// converge. Meant for n ≤ [`SMALL_MAX`]; correct, but slower than faer, far
/// above.
pub fn eigenvalues_small(a: faer::MatRef<'_, f64>) -> Option<Vec<(f64, f64)>> {
    let n = a.nrows();
    if a.ncols() != n {
        return None;
    }
    let mut buf: Vec<f64> = (0..n * n).map(|k| a[(k % n, k / n)]).collect();
    let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
    eigenvalues_small_in_place(&mut buf, n, &mut re, &mut im)
        .then(|| re.into_iter().zip(im).collect())
}

/// The eigenvalues λ = re + i·im of the real n×n matrix held column-major in
/// `a` (destroyed: it holds the intermediate Hessenberg iterates on return).
///
/// Allocation-free and valid for any n; it is meant for small ones (see
/// [`SMALL_MAX`]), where it beats faer by avoiding setup, not by arithmetic.
/// The algorithm and the order of the output are described in the
/// [module documentation](self).
///
/// Returns `false` — leaving `re`, `im` partially written — when the slice
/// lengths are not `n·n`, `n` and `n`, when `a` holds NaN or ±∞, or when the
/// QR iteration does not converge (30·max(10, n) iterations without a
/// deflation; not observed on finite input in practice). Never panics.
///
/// ```
/// use quell_linalg::eigen::eigenvalues_small_in_place;
/// // [[0, −2], [2, 0]] has eigenvalues ±2i.
/// let mut a = [0.0, 2.0, -2.0, 0.0];
/// let (mut re, mut im) = ([0.0; 2], [0.0; 2]);
/// assert!(eigenvalues_small_in_place(&mut a, 2, &mut re, &mut im));
/// assert_eq!(re, [0.0, 0.0]);
/// assert!((im[0] - 2.0).abs() < 1e-15 && im[1] == -im[0]);
/// ```
pub fn eigenvalues_small_in_place(a: &mut [f64], n: usize, re: &mut [f64], im: &mut [f64]) -> bool {
    // Every index below is < n·n (into a) or < n (into re, im): checking the
    // lengths once here is what makes the indexing panic-free.
    if n.checked_mul(n) != Some(a.len()) || re.len() != n || im.len() != n {
        return false;
    }
    // NaN would make every comparison false: no deflation, ever.
    if !a.iter().all(|x| x.is_finite()) {
        return false;
    }
    match n {
        0 => true,
        1 => {
            re[0] = a[0];
            im[0] = 0.0;
            true
        }
        _ => {
            balance::balance(a, n);
            // `im` doubles as the workspace of the reduction: hqr overwrites it.
            hessenberg::hessenberg(a, n, im);
            qr::hqr(a, n, re, im)
        }
    }
}
