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

/// Largest order for which [`crate::spectral_radius`] uses
/// [`eigenvalues_small_in_place`] on a stack copy; faer's solver takes over
/// above, where its blocked algorithms pay for their setup.
pub const SMALL_MAX: usize = 32;

/// LAPACK's ε = `dlamch('P')` = 2⁻⁵² (relative spacing of the doubles).
const ULP: f64 = f64::EPSILON;
/// LAPACK's safe minimum `dlamch('S')`: 1/SAFMIN does not overflow.
const SAFMIN: f64 = f64::MIN_POSITIVE;
/// Below 2⁻⁵⁰⁰ or above 2⁵⁰⁰ a square may under- or overflow: norms of
/// such vectors are rescaled first.
const SQ_TINY: f64 = pow2(-500);
const SQ_HUGE: f64 = pow2(500);

/// 2ᵏ exactly, for a normal result (−1022 ≤ k ≤ 1023): the biased exponent
/// with a zero mantissa.
const fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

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
            balance(a, n);
            // `im` doubles as the workspace of the reduction: hqr overwrites it.
            hessenberg(a, n, im);
            hqr(a, n, re, im)
        }
    }
}

/// ‖x‖₂ without spurious over- or underflow: the plain sum of squares when
/// max|xᵢ| is in [2⁻⁵⁰⁰, 2⁵⁰⁰] (every case in practice), rescaled otherwise.
fn nrm2<I: Iterator<Item = f64> + Clone>(x: I) -> f64 {
    let (mut ss, mut amax) = (0.0f64, 0.0f64);
    for v in x.clone() {
        ss += v * v;
        amax = amax.max(v.abs());
    }
    if (SQ_TINY..=SQ_HUGE).contains(&amax) {
        ss.sqrt()
    } else if amax == 0.0 {
        0.0
    } else {
        let inv = 1.0 / amax;
        amax * x.map(|v| (v * inv) * (v * inv)).sum::<f64>().sqrt()
    }
}

/// √(a² + b²), the plain formula where it cannot over- or underflow.
fn pythag(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if (SQ_TINY..=SQ_HUGE).contains(&m) {
        (a * a + b * b).sqrt()
    } else {
        a.hypot(b)
    }
}

/// LAPACK `dlarfg`: the reflector P = I − τvvᵀ, v = (1, x̃), with
/// P·(α, x) = (β, 0, …, 0). Overwrites x by x̃ and returns (β, τ); τ = 0
/// (P = I) when x = 0.
fn larfg(alpha: f64, x: &mut [f64]) -> (f64, f64) {
    /// `dlamch('S')/dlamch('E')` = 2⁻⁹⁶⁹: below it β loses accuracy.
    const SMALL: f64 = SAFMIN / (f64::EPSILON / 2.0);
    let (mut ss, mut amax) = (0.0f64, 0.0f64);
    for v in x.iter() {
        ss += v * v;
        amax = amax.max(v.abs());
    }
    if amax == 0.0 {
        return (alpha, 0.0);
    }
    // |β| = ‖(α, x)‖₂: one square root where the squares are safe (the
    // hot path: this runs for every bulge-chasing step), nrm2 otherwise.
    let mut beta = if (SQ_TINY..=SQ_HUGE).contains(&amax.max(alpha.abs())) {
        -(alpha * alpha + ss).sqrt().copysign(alpha)
    } else {
        -pythag(alpha, nrm2(x.iter().copied())).copysign(alpha)
    };
    let mut alpha = alpha;
    let mut knt = 0;
    if beta.abs() < SMALL {
        // β may be inaccurate (subnormal parts): scale up, recompute.
        loop {
            knt += 1;
            x.iter_mut().for_each(|v| *v /= SMALL);
            beta /= SMALL;
            alpha /= SMALL;
            if beta.abs() >= SMALL || knt >= 20 {
                break;
            }
        }
        beta = -pythag(alpha, nrm2(x.iter().copied())).copysign(alpha);
    }
    let tau = (beta - alpha) / beta;
    let scal = 1.0 / (alpha - beta);
    x.iter_mut().for_each(|v| *v *= scal);
    for _ in 0..knt {
        beta *= SMALL;
    }
    (beta, tau)
}

/// LAPACK `dgebal` with job = 'S': A ← D⁻¹AD, dᵢ powers of two (exact).
fn balance(a: &mut [f64], n: usize) {
    const FACTOR: f64 = 0.95;
    // dgebal's bounds: no scaled norm, entry or factor leaves [SFMIN2, SFMAX2].
    const SFMIN2: f64 = SAFMIN / ULP * 2.0;
    const SFMAX2: f64 = 1.0 / SFMIN2;
    // Each accepted step shrinks ‖col‖ + ‖row‖ by 5 %: this is reached only
    // if something is very wrong; the similarity is exact at any point.
    const MAX_SWEEPS: usize = 100;
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let col = &a[i * n..(i + 1) * n];
            let mut c = nrm2(col.iter().copied());
            let mut ca = col.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let row = (0..n).map(|j| a[i + j * n]);
            let mut r = nrm2(row.clone());
            let mut ra = row.fold(0.0f64, |m, v| m.max(v.abs()));
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0f64;
            let mut g = r / 2.0;
            while c < g && f.max(c).max(ca) < SFMAX2 && r.min(g).min(ra) > SFMIN2 {
                f *= 2.0;
                c *= 2.0;
                ca *= 2.0;
                r /= 2.0;
                g /= 2.0;
                ra /= 2.0;
            }
            g = c / 2.0;
            while g >= r && r.max(ra) < SFMAX2 && f.min(c).min(g).min(ca) > SFMIN2 {
                f /= 2.0;
                c /= 2.0;
                g /= 2.0;
                ca /= 2.0;
                r *= 2.0;
                ra *= 2.0;
            }
            // (dgebal also bounds the accumulated dᵢ to [SFMIN1, SFMAX1], for
            // the back-transformation of eigenvectors: not needed here.)
            if c + r >= FACTOR * s {
                continue;
            }
            changed = true;
            let g = 1.0 / f;
            for j in 0..n {
                a[i + j * n] *= g;
            }
            a[i * n..(i + 1) * n].iter_mut().for_each(|v| *v *= f);
        }
        if !changed {
            break;
        }
    }
}

/// LAPACK `dgehd2`: A ← QᵀAQ upper Hessenberg, with the entries below the
/// subdiagonal set to exact zeros. `w` (length n) is workspace.
fn hessenberg(h: &mut [f64], n: usize, w: &mut [f64]) {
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

/// LAPACK `dlahqr` with wantt = wantz = false, ilo = 1, ihi = n (here 0 and
/// n − 1): the eigenvalues of the upper Hessenberg n×n `h`, n ≥ 2.
fn hqr(h: &mut [f64], n: usize, wr: &mut [f64], wi: &mut [f64]) -> bool {
    // dlahqr's exceptional-shift constants and period.
    const DAT1: f64 = 0.75;
    const DAT2: f64 = -0.4375;
    const KEXSH: usize = 10;
    let at = |i: usize, j: usize| i + j * n;
    // Subdiagonals below smlnum are negligible whatever their neighbours.
    let smlnum = SAFMIN * (n as f64 / ULP);
    let itmax = 30 * n.max(10);
    // Iterations since the last deflation: drives the exceptional shifts.
    let mut kdefl = 0usize;

    // Eigenvalues deflate from the bottom: i is the last row of the active
    // block, l its first.
    let mut i = n - 1;
    loop {
        let mut l = 0;
        let mut deflated = false;
        for _ in 0..=itmax {
            // Look for a single small subdiagonal element h(k, k−1).
            let mut k = i;
            while k > l {
                let hkk1 = h[at(k, k - 1)].abs();
                if hkk1 <= smlnum {
                    break;
                }
                let mut tst = h[at(k - 1, k - 1)].abs() + h[at(k, k)].abs();
                if tst == 0.0 {
                    if k >= 2 {
                        tst += h[at(k - 1, k - 2)].abs();
                    }
                    if k + 1 < n {
                        tst += h[at(k + 1, k)].abs();
                    }
                }
                if hkk1 <= ULP * tst {
                    // Ahues–Tisseur: what the eigenvalues feel is the product
                    // h(k, k−1)·h(k−1, k), against the diagonal gap.
                    let hk1k = h[at(k - 1, k)].abs();
                    let (ab, ba) = (hkk1.max(hk1k), hkk1.min(hk1k));
                    let hkk = h[at(k, k)].abs();
                    let gap = (h[at(k - 1, k - 1)] - h[at(k, k)]).abs();
                    let (aa, bb) = (hkk.max(gap), hkk.min(gap));
                    let s = aa + ab;
                    if ba * (ab / s) <= smlnum.max(ULP * (bb * (aa / s))) {
                        break;
                    }
                }
                k -= 1;
            }
            l = k;
            if l > 0 {
                h[at(l, l - 1)] = 0.0;
            }
            // A 1×1 or 2×2 block has split off at the bottom.
            if l + 1 >= i {
                deflated = true;
                break;
            }
            kdefl += 1;

            // Shifts: the trailing 2×2, or an exceptional one.
            let (h11, h12, h21, h22) = if kdefl % (2 * KEXSH) == 0 {
                let s = h[at(i, i - 1)].abs() + h[at(i - 1, i - 2)].abs();
                let h11 = DAT1 * s + h[at(i, i)];
                (h11, DAT2 * s, s, h11)
            } else if kdefl % KEXSH == 0 {
                let s = h[at(l + 1, l)].abs() + h[at(l + 2, l + 1)].abs();
                let h11 = DAT1 * s + h[at(l, l)];
                (h11, DAT2 * s, s, h11)
            } else {
                (
                    h[at(i - 1, i - 1)],
                    h[at(i - 1, i)],
                    h[at(i, i - 1)],
                    h[at(i, i)],
                )
            };
            let (rt1r, rt1i, rt2r, rt2i) = shifts(h11, h12, h21, h22);

            // Look for two consecutive small subdiagonals: start the step at
            // row m if the bulge it creates leaves h(m, m−1) negligible.
            // v = first column of (H − σ₁)(H − σ₂) at row m, scaled.
            let mut m = i - 2;
            let mut v = [0.0f64; 3];
            loop {
                let hmm = h[at(m, m)];
                // s ≥ |h(m+1, m)| > smlnum (no deflation in l..i): 1/s is finite.
                let s = (hmm - rt2r).abs() + rt2i.abs() + h[at(m + 1, m)].abs();
                let inv = 1.0 / s;
                let h21s = h[at(m + 1, m)] * inv;
                v[0] = h21s * h[at(m, m + 1)] + (hmm - rt1r) * ((hmm - rt2r) * inv)
                    - rt1i * (rt2i * inv);
                v[1] = h21s * (hmm + h[at(m + 1, m + 1)] - rt1r - rt2r);
                v[2] = h21s * h[at(m + 2, m + 1)];
                let s = v[0].abs() + v[1].abs() + v[2].abs();
                v.iter_mut().for_each(|x| *x /= s);
                if m == l {
                    break;
                }
                let h00 = h[at(m, m - 1)].abs() * (v[1].abs() + v[2].abs());
                let h01 = ULP
                    * v[0].abs()
                    * (h[at(m - 1, m - 1)].abs() + hmm.abs() + h[at(m + 1, m + 1)].abs());
                if h00 <= h01 {
                    break;
                }
                m -= 1;
            }

            // The double-shift step: a reflector from v makes the bulge, the
            // following ones chase it down to row i. Only the active block
            // (rows and columns l..=i) is transformed: no Schur form wanted.
            for k in m..i {
                let nr = 3.min(i - k + 1);
                if k > m {
                    for (t, vt) in v.iter_mut().enumerate().take(nr) {
                        *vt = h[at(k + t, k - 1)];
                    }
                }
                let (beta, t1) = larfg(v[0], &mut v[1..nr]);
                if k > m {
                    h[at(k, k - 1)] = beta;
                    h[at(k + 1, k - 1)] = 0.0;
                    if k + 1 < i {
                        h[at(k + 2, k - 1)] = 0.0;
                    }
                } else if m > l {
                    // dlahqr: this, not −h(k, k−1), survives v₂, v₃ underflowing.
                    h[at(k, k - 1)] *= 1.0 - t1;
                }
                let v2 = v[1];
                let t2 = t1 * v2;
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    for j in k..=i {
                        let sum = h[at(k, j)] + v2 * h[at(k + 1, j)] + v3 * h[at(k + 2, j)];
                        h[at(k, j)] -= sum * t1;
                        h[at(k + 1, j)] -= sum * t2;
                        h[at(k + 2, j)] -= sum * t3;
                    }
                    for j in l..=(k + 3).min(i) {
                        let sum = h[at(j, k)] + v2 * h[at(j, k + 1)] + v3 * h[at(j, k + 2)];
                        h[at(j, k)] -= sum * t1;
                        h[at(j, k + 1)] -= sum * t2;
                        h[at(j, k + 2)] -= sum * t3;
                    }
                } else {
                    for j in k..=i {
                        let sum = h[at(k, j)] + v2 * h[at(k + 1, j)];
                        h[at(k, j)] -= sum * t1;
                        h[at(k + 1, j)] -= sum * t2;
                    }
                    for j in l..=i {
                        let sum = h[at(j, k)] + v2 * h[at(j, k + 1)];
                        h[at(j, k)] -= sum * t1;
                        h[at(j, k + 1)] -= sum * t2;
                    }
                }
            }
        }
        if !deflated {
            return false;
        }
        if l == i {
            wr[i] = h[at(i, i)];
            wi[i] = 0.0;
        } else {
            let (r1, i1, r2, i2) = lanv2(
                h[at(i - 1, i - 1)],
                h[at(i - 1, i)],
                h[at(i, i - 1)],
                h[at(i, i)],
            );
            (wr[i - 1], wi[i - 1], wr[i], wi[i]) = (r1, i1, r2, i2);
        }
        kdefl = 0;
        if l == 0 {
            return true;
        }
        i = l - 1;
        if i == 0 {
            // One row left: nothing to iterate (the loop above would find it
            // deflated at once; this saves the detour).
            wr[0] = h[0];
            wi[0] = 0.0;
            return true;
        }
    }
}

/// The Francis shifts (σ₁, σ₂) as (re₁, im₁, re₂, im₂) from the 2×2
/// [[h11, h12], [h21, h22]], computed as `dlahqr` does: scaled by the sum
/// of moduli; a complex pair as is, real ones replaced both by the one
/// closer to h22 (a double real shift converges faster than two different
/// ones).
fn shifts(h11: f64, h12: f64, h21: f64, h22: f64) -> (f64, f64, f64, f64) {
    let s = h11.abs() + h12.abs() + h21.abs() + h22.abs();
    if s == 0.0 {
        return (0.0, 0.0, 0.0, 0.0);
    }
    // s ≥ |h21| > smlnum (else it would have deflated): 1/s is finite.
    let inv = 1.0 / s;
    let (h11, h12, h21, h22) = (h11 * inv, h12 * inv, h21 * inv, h22 * inv);
    let tr = (h11 + h22) / 2.0;
    // −(discriminant/4) of the characteristic polynomial.
    let det = (h11 - tr) * (h22 - tr) - h12 * h21;
    let rtdisc = det.abs().sqrt();
    if det >= 0.0 {
        (tr * s, rtdisc * s, tr * s, -rtdisc * s)
    } else {
        let (r1, r2) = (tr + rtdisc, tr - rtdisc);
        let r = if (r1 - h22).abs() <= (r2 - h22).abs() {
            r1 * s
        } else {
            r2 * s
        };
        (r, 0.0, r, 0.0)
    }
}

/// LAPACK `dlanv2`, eigenvalues only: the eigenvalues (re₁, im₁, re₂, im₂)
/// of [[a, b], [c, d]] from its standardised Schur form (see the module
/// documentation); a complex pair has im₁ > 0 and re₁ = re₂ exactly.
fn lanv2(a: f64, b: f64, c: f64, d: f64) -> (f64, f64, f64, f64) {
    /// Eigenvalues closer than ~√(4ε) of the block scale are made equal
    /// (then split by the rotation below) rather than computed as distinct.
    const MULTPL: f64 = 4.0;
    /// 2^⌊log₂(SAFMIN/ε)/2⌋ = 2⁻⁴⁸⁵ and its inverse: rescaling bounds.
    const SAFMN2: f64 = pow2(-485);
    const SAFMX2: f64 = pow2(485);
    let (mut a, mut b, mut c, mut d) = (a, b, c, d);
    let sign = |x: f64, y: f64| x.abs().copysign(y);
    if c == 0.0 {
        // Already triangular.
    } else if b == 0.0 {
        // Swap rows and columns: triangular.
        (a, d) = (d, a);
        b = -c;
        c = 0.0;
    } else if a - d == 0.0 && sign(1.0, b) != sign(1.0, c) {
        // Already standard: a ± i√|bc|.
    } else {
        let temp = a - d;
        let p = 0.5 * temp;
        let bcmax = b.abs().max(c.abs());
        let bcmis = b.abs().min(c.abs()) * sign(1.0, b) * sign(1.0, c);
        let scale = p.abs().max(bcmax);
        // z = (p² + bc)/scale: the sign decides real or complex.
        let z = (p / scale) * p + (bcmax / scale) * bcmis;
        if z >= MULTPL * ULP {
            // Real, well separated: the cancellation-free roots.
            let z = p + sign(scale.sqrt() * z.sqrt(), p);
            a = d + z;
            d -= (bcmax / z) * bcmis;
            c = 0.0;
        } else {
            // Complex, or real and (nearly) equal: rotate to equal diagonal.
            let mut sigma = b + c;
            let mut temp = temp;
            for count in 1.. {
                let scale = temp.abs().max(sigma.abs());
                if scale >= SAFMX2 {
                    sigma *= SAFMN2;
                    temp *= SAFMN2;
                    if count <= 20 {
                        continue;
                    }
                }
                if scale <= SAFMN2 {
                    sigma *= SAFMX2;
                    temp *= SAFMX2;
                    if count <= 20 {
                        continue;
                    }
                }
                break;
            }
            let p = 0.5 * temp;
            let tau = pythag(sigma, temp);
            let cs = (0.5 * (1.0 + sigma.abs() / tau)).sqrt();
            let sn = -(p / (tau * cs)) * sign(1.0, sigma);
            // [aa bb; cc dd] = [a b; c d]·[cs −sn; sn cs], then
            // [a b; c d] = [cs sn; −sn cs]·[aa bb; cc dd].
            let (aa, bb) = (a * cs + b * sn, -a * sn + b * cs);
            let (cc, dd) = (c * cs + d * sn, -c * sn + d * cs);
            b = bb * cs + dd * sn;
            c = -aa * sn + cc * cs;
            let mid = 0.5 * ((aa * cs + cc * sn) + (-bb * sn + dd * cs));
            a = mid;
            d = mid;
            if c != 0.0 {
                if b != 0.0 {
                    if sign(1.0, b) == sign(1.0, c) {
                        // Real after all: a ± √(bc).
                        let p = sign(b.abs().sqrt() * c.abs().sqrt(), c);
                        a = mid + p;
                        d = mid - p;
                        c = 0.0;
                    }
                } else {
                    b = -c;
                    c = 0.0;
                }
            }
        }
    }
    if c == 0.0 {
        (a, 0.0, d, 0.0)
    } else {
        let w = b.abs().sqrt() * c.abs().sqrt();
        (a, w, d, -w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const EPS: f64 = f64::EPSILON;

    /// Our eigenvalues of `a` as (re, im) pairs; panics on non-convergence.
    fn eig(a: &Mat<f64>) -> Vec<(f64, f64)> {
        eigenvalues_small(a.as_ref()).expect("converges")
    }

    fn sorted(mut z: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
        z.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        z
    }

    /// max |λ − μ| between the two multisets, both sorted by (re, im): the
    /// expected eigenvalues here are distinct, or all equal (Jordan), so the
    /// orders match. (The random tests, in tests/eigen_properties.rs, match
    /// closest pairs instead.)
    fn match_err(ours: &[(f64, f64)], theirs: &[(f64, f64)]) -> f64 {
        assert_eq!(ours.len(), theirs.len());
        sorted(ours.to_vec())
            .into_iter()
            .zip(sorted(theirs.to_vec()))
            .map(|(a, b)| (a.0 - b.0).hypot(a.1 - b.1))
            .fold(0.0, f64::max)
    }

    fn faer_eig(a: &Mat<f64>) -> Vec<(f64, f64)> {
        a.eigenvalues()
            .unwrap()
            .iter()
            .map(|z| (z.re, z.im))
            .collect()
    }

    fn fro(a: &Mat<f64>) -> f64 {
        a.norm_l2()
    }

    /// A random orthogonal matrix: a product of n Householder reflectors.
    fn orthogonal(n: usize, rng: &mut ChaCha8Rng) -> Mat<f64> {
        let mut q = Mat::<f64>::identity(n, n);
        for _ in 0..n {
            let u: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let uu: f64 = u.iter().map(|x| x * x).sum();
            let p = Mat::from_fn(n, n, |i, j| {
                f64::from(u8::from(i == j)) - 2.0 * u[i] * u[j] / uu
            });
            q = &q * &p;
        }
        q
    }

    fn similar(a: &Mat<f64>, q: &Mat<f64>) -> Mat<f64> {
        q * a * q.transpose()
    }

    #[test]
    fn powers_of_two() {
        assert_eq!(pow2(-500), 2f64.powi(-500));
        assert_eq!(pow2(485), 2f64.powi(485));
        assert_eq!(pow2(-1022), f64::MIN_POSITIVE);
        assert_eq!(pow2(0), 1.0);
        // dlanv2's SAFMN2 = 2^⌊log₂(SAFMIN/ε)/2⌋.
        assert_eq!(((SAFMIN / ULP).log2() / 2.0).trunc(), -485.0);
    }

    #[test]
    fn bad_input_is_refused() {
        let (mut re, mut im) = ([0.0; 2], [0.0; 2]);
        assert!(!eigenvalues_small_in_place(
            &mut [1.0, 0.0, f64::NAN, 1.0],
            2,
            &mut re,
            &mut im
        ));
        assert!(!eigenvalues_small_in_place(
            &mut [1.0, f64::INFINITY, 0.0, 1.0],
            2,
            &mut re,
            &mut im
        ));
        // Lengths that do not say n×n, n, n.
        assert!(!eigenvalues_small_in_place(
            &mut [1.0; 3],
            2,
            &mut re,
            &mut im
        ));
        assert!(!eigenvalues_small_in_place(
            &mut [1.0; 4],
            2,
            &mut re[..1],
            &mut im
        ));
        assert!(!eigenvalues_small_in_place(
            &mut [1.0; 4],
            usize::MAX,
            &mut re,
            &mut im
        ));
        // 0×0 and 1×1.
        assert!(eigenvalues_small_in_place(&mut [], 0, &mut [], &mut []));
        let (mut r1, mut i1) = ([9.0], [9.0]);
        assert!(eigenvalues_small_in_place(&mut [-3.5], 1, &mut r1, &mut i1));
        assert_eq!((r1[0], i1[0]), (-3.5, 0.0));
    }

    #[test]
    fn diagonal_and_triangular_are_exact() {
        // Nothing to reduce and every subdiagonal is zero: λ = diagonal,
        // bit for bit, balancing or not (D⁻¹AD keeps the diagonal).
        let d = [3.0, -1.25, 0.0, 7.5e-3, -40.0, 1.0];
        let n = d.len();
        let diag = Mat::from_fn(n, n, |i, j| if i == j { d[i] } else { 0.0 });
        let want = sorted(d.iter().map(|&x| (x, 0.0)).collect());
        assert_eq!(sorted(eig(&diag)), want);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let upper = Mat::from_fn(n, n, |i, j| match i.cmp(&j) {
            std::cmp::Ordering::Equal => d[i],
            std::cmp::Ordering::Less => rng.random_range(-10.0..10.0),
            std::cmp::Ordering::Greater => 0.0,
        });
        assert_eq!(sorted(eig(&upper)), want);
    }

    #[test]
    fn zero_matrix() {
        let z = Mat::<f64>::zeros(5, 5);
        assert_eq!(eig(&z), vec![(0.0, 0.0); 5]);
    }

    #[test]
    fn two_by_two_blocks_are_standardised_stably() {
        // Complex pair 1 ± i√6.
        let a = Mat::from_fn(2, 2, |i, j| [[1.0, -2.0], [3.0, 1.0]][i][j]);
        let z = eig(&a);
        assert_eq!(z[0].0, z[1].0);
        assert_eq!(z[0].1, -z[1].1);
        assert!(match_err(&z, &[(1.0, 6f64.sqrt()), (1.0, -(6f64.sqrt()))]) <= 4.0 * EPS);
        // a = d with opposite-signed b, c: already standard, 2 ± i√15.
        let a = Mat::from_fn(2, 2, |i, j| [[2.0, 3.0], [-5.0, 2.0]][i][j]);
        let z = eig(&a);
        assert!(match_err(&z, &[(2.0, 15f64.sqrt()), (2.0, -(15f64.sqrt()))]) <= 8.0 * EPS);
        // Lower triangular (b = 0): swapped to upper, exact.
        let a = Mat::from_fn(2, 2, |i, j| [[2.0, 0.0], [5.0, -3.0]][i][j]);
        assert_eq!(sorted(eig(&a)), vec![(-3.0, 0.0), (2.0, 0.0)]);
        // Widely separated real pair: the small root 1/λ_big ≈ 1e-8 must not
        // come from tr/2 − √(tr²/4 − det), which would lose all its digits.
        let (p, q) = (1e8f64, 2e-8f64);
        let a = Mat::from_fn(2, 2, |i, j| [[p, 1.0], [1.0, q]][i][j]);
        let det = p.mul_add(q, -1.0); // exact ad − bc rounded once
        let half = 0.5 * (p - q);
        let big = 0.5 * (p + q) + (half * half + 1.0).sqrt();
        let small = det / big;
        let z = sorted(eig(&a));
        assert!(
            (z[0].0 - small).abs() <= 8.0 * EPS * small,
            "{z:?} vs {small}"
        );
        assert!((z[1].0 - big).abs() <= 4.0 * EPS * big);
        // Nearly equal real pair 1 ± 1e-10 (p² + bc = 1e-20 < 4ε): made
        // equal-diagonal first, then split exactly.
        let a = Mat::from_fn(2, 2, |i, j| [[1.0, 1.0], [1e-20, 1.0]][i][j]);
        let z = sorted(eig(&a));
        assert!((z[0].0 - (1.0 - 1e-10)).abs() <= 2.0 * EPS, "{z:?}");
        assert!((z[1].0 - (1.0 + 1e-10)).abs() <= 2.0 * EPS, "{z:?}");
        assert_eq!((z[0].1, z[1].1), (0.0, 0.0));
    }

    #[test]
    fn scaled_rotation() {
        // r·R(θ): eigenvalues r·e^{±iθ}, also after an orthogonal similarity
        // inside a larger block-diagonal matrix.
        let (r, th) = (0.7f64, 1.1f64);
        let (s, c) = th.sin_cos();
        let a = Mat::from_fn(2, 2, |i, j| r * [[c, -s], [s, c]][i][j]);
        let want = [(r * c, r * s), (r * c, -r * s)];
        assert!(match_err(&eig(&a), &want) <= 4.0 * EPS);

        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let blocks = Mat::from_fn(6, 6, |i, j| match (i / 2 == j / 2, i / 2) {
            (true, 0) => r * [[c, -s], [s, c]][i % 2][j % 2],
            (true, 1) => 1.5 * [[c, s], [-s, c]][i % 2][j % 2],
            (true, _) => [[0.2, 0.0], [0.0, -0.3]][i % 2][j % 2],
            (false, _) => 0.0,
        });
        let a = similar(&blocks, &orthogonal(6, &mut rng));
        let want = [
            (r * c, r * s),
            (r * c, -r * s),
            (1.5 * c, 1.5 * s),
            (1.5 * c, -1.5 * s),
            (0.2, 0.0),
            (-0.3, 0.0),
        ];
        let err = match_err(&eig(&a), &want);
        assert!(err <= 100.0 * EPS, "{err:e}");
    }

    #[test]
    fn cyclic_permutation_needs_exceptional_shifts() {
        // The cyclic shift is Hessenberg and orthogonal; its trailing 2×2
        // gives the shifts 0, 0, and an unshifted QR step leaves it unchanged:
        // only the exceptional shifts make progress. λₖ = e^{2πik/n}.
        for n in 2..=12 {
            let a = Mat::from_fn(n, n, |i, j| {
                f64::from(u8::from(i == j + 1 || (i == 0 && j == n - 1)))
            });
            let want: Vec<(f64, f64)> = (0..n)
                .map(|k| {
                    let (s, c) = (2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos();
                    (c, s)
                })
                .collect();
            let z = eig(&a);
            let err = match_err(&z, &want);
            assert!(err <= 100.0 * n as f64 * EPS, "n = {n}: {err:e}");
            let rho = z.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);
            assert!(
                (rho - 1.0).abs() <= 100.0 * n as f64 * EPS,
                "n = {n}: ρ = {rho}"
            );
        }
    }

    #[test]
    fn companion_of_known_roots() {
        // (x − 1)(x − 2)⋯(x − 6) = x⁶ − 21x⁵ + 175x⁴ − 735x³ + 1624x² − 1764x + 720.
        // Its roots are ill-conditioned: a relative perturbation ε of the
        // coefficients moves root r by ≈ ε Σ|cⱼ|rʲ/|p'(r)| ≈ 3e-12 at r = 4,
        // so the tolerance is 1e-10 (measured: ~1e-12).
        let c = [720.0, -1764.0, 1624.0, -735.0, 175.0, -21.0];
        let n = c.len();
        let a = Mat::from_fn(n, n, |i, j| {
            if j == n - 1 {
                -c[i]
            } else {
                f64::from(u8::from(i == j + 1))
            }
        });
        let want: Vec<(f64, f64)> = (1..=n).map(|k| (k as f64, 0.0)).collect();
        let z = eig(&a);
        let err = match_err(&z, &want);
        eprintln!("companion of (x − 1)⋯(x − 6): max root error {err:.2e}");
        assert!(err <= 1e-10, "{err:e} {z:?}");
        assert!(z.iter().all(|z| z.1 == 0.0), "{z:?}");
    }

    #[test]
    fn jordan_block() {
        // J = λ₀I + N (N the shift) is defective: a perturbation of size δ
        // moves its eigenvalues by ≈ δ^{1/n}. As given it is triangular and
        // exact; after an orthogonal similarity the rounding errors
        // δ ~ n·ε‖J‖ of forming QJQᵀ (and of our reduction) leave
        // |λ − λ₀| ≲ (1e3·n·ε‖J‖_F)^{1/n}, while their mean — trace/n,
        // which similarity preserves — is still accurate to rounding.
        let (n, l0) = (5, 0.5);
        let j = Mat::from_fn(n, n, |r, c| {
            if r == c {
                l0
            } else {
                f64::from(u8::from(c == r + 1))
            }
        });
        assert_eq!(eig(&j), vec![(l0, 0.0); n]);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..5 {
            let a = similar(&j, &orthogonal(n, &mut rng));
            let z = eig(&a);
            let bound = (1e3 * n as f64 * EPS * fro(&a)).powf(1.0 / n as f64);
            let worst = z.iter().map(|z| (z.0 - l0).hypot(z.1)).fold(0.0, f64::max);
            eprintln!("Jordan 5×5: max |λ − λ₀| = {worst:.2e} (bound {bound:.2e})");
            assert!(worst <= bound, "{worst:e} > {bound:e}: {z:?}");
            let mean_re = z.iter().map(|z| z.0).sum::<f64>() / n as f64;
            let mean_im = z.iter().map(|z| z.1).sum::<f64>() / n as f64;
            assert!((mean_re - l0).abs() <= 1e3 * EPS, "{mean_re}");
            assert!(mean_im.abs() <= 1e3 * EPS, "{mean_im}");
        }
    }

    #[test]
    fn zero_subdiagonal_deflates() {
        // Upper Hessenberg with h(3, 2) = 0: the spectrum is that of the
        // two diagonal blocks, whatever couples them above.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let n = 7;
        let a = Mat::from_fn(n, n, |i, j| {
            if i > j + 1 || (i, j) == (3, 2) {
                0.0
            } else {
                rng.random_range(-1.0..1.0)
            }
        });
        let top = a.as_ref().submatrix(0, 0, 3, 3).to_owned();
        let bottom = a.as_ref().submatrix(3, 3, 4, 4).to_owned();
        let mut want = faer_eig(&top);
        want.extend(faer_eig(&bottom));
        let err = match_err(&eig(&a), &want);
        assert!(err <= 1e3 * n as f64 * EPS * fro(&a), "{err:e}");
    }

    /// A lightly damped closed loop in the paper's regime, |λ| ≈ 0.9996:
    /// 2×2 blocks [[a, b], [c, a]] with bc < 0 (eigenvalues a ± i√(−bc),
    /// non-normal for |b| ≠ |c|), coupled block-upper-triangularly, with the
    /// modes ≥ 0.03 rad apart as a structure's are. ρ is computed from the
    /// stored entries, |λ|² = a² − bc, so it is exact to rounding.
    ///
    /// * As built (already Hessenberg; every block splits off at once):
    ///   ρ to 2ε.
    /// * Rows and columns permuted (exact, and now a full reduction and QR
    ///   iteration): ρ to 4e-15 absolute (measured ≤ 1.6e-15, faer ≤ 1.8e-15).
    /// * Hidden by an orthogonal similarity: forming QBQᵀ in floating point
    ///   already moves ρ by ~n·ε‖B‖_F (faer is off by as much as ours), so
    ///   the bound is 4·n·ε‖A‖_F, against the exact ρ and against faer.
    #[test]
    fn lightly_damped_closed_loop() {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut worst = [0.0f64; 3];
        for _ in 0..50 {
            let m = rng.random_range(1..=8usize);
            let n = 2 * m;
            let mut blk = Mat::<f64>::zeros(n, n);
            let mut rho = 0.0f64;
            for k in 0..m {
                let r = 0.9996 - rng.random_range(0.0..0.002);
                let th: f64 = 0.02 + 0.06 * k as f64 + rng.random_range(0.0..0.03);
                let g = rng.random_range(0.5..2.0);
                let (s, c) = th.sin_cos();
                let (a, b, cc) = (r * c, -r * s * g, r * s / g);
                blk[(2 * k, 2 * k)] = a;
                blk[(2 * k + 1, 2 * k + 1)] = a;
                blk[(2 * k, 2 * k + 1)] = b;
                blk[(2 * k + 1, 2 * k)] = cc;
                rho = rho.max(a.mul_add(a, -(b * cc)).sqrt());
                for j in 2 * k + 2..n {
                    blk[(2 * k, j)] = rng.random_range(-0.05..0.05);
                    blk[(2 * k + 1, j)] = rng.random_range(-0.05..0.05);
                }
            }
            let rho_of = |z: &[(f64, f64)]| z.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);

            let ours = rho_of(&eig(&blk));
            worst[0] = worst[0].max((ours - rho).abs());
            assert!((ours - rho).abs() <= 2.0 * EPS, "n = {n}: {ours} vs {rho}");

            let mut perm: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                perm.swap(i, rng.random_range(0..=i));
            }
            let a = Mat::from_fn(n, n, |i, j| blk[(perm[i], perm[j])]);
            let ours = rho_of(&eig(&a));
            worst[1] = worst[1].max((ours - rho).abs());
            assert!((ours - rho).abs() <= 4e-15, "n = {n}: {ours} vs {rho}");

            let a = similar(&blk, &orthogonal(n, &mut rng));
            let (ours, theirs) = (rho_of(&eig(&a)), rho_of(&faer_eig(&a)));
            let tol = 4.0 * n as f64 * EPS * fro(&a);
            worst[2] = worst[2].max((ours - rho).abs());
            assert!((ours - rho).abs() <= tol, "n = {n}: {ours} vs {rho}");
            assert!(
                (ours - theirs).abs() <= tol,
                "n = {n}: {ours} vs faer {theirs}"
            );
        }
        eprintln!(
            "lightly damped: max |ρ − ρ_exact| = {:.2e} (block form), {:.2e} (permuted), {:.2e} (orthogonally hidden)",
            worst[0], worst[1], worst[2]
        );
    }
}
