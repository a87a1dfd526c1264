//! Steps 3 and 4: the Francis double-shift QR iteration (LAPACK `dlahqr`,
//! eigenvalues only) and the standardised 2×2 blocks (`dlanv2`).

use super::householder::{larfg, pow2, pythag, SAFMIN, ULP};

/// LAPACK `dlahqr` with wantt = wantz = false, ilo = 1, ihi = n (here 0 and
/// n − 1): the eigenvalues of the upper Hessenberg n×n `h`, n ≥ 2.
pub(super) fn hqr(h: &mut [f64], n: usize, wr: &mut [f64], wi: &mut [f64]) -> bool {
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
                // On slices of the columns (rows k.. of columns k..=i from
                // the left, columns k.. of rows l.. from the right): one
                // bounds check a column instead of one an entry, and the
                // right-hand update runs down contiguous columns.
                if nr == 3 {
                    let v3 = v[2];
                    let t3 = t1 * v3;
                    for c in h[k * n..(i + 1) * n].chunks_exact_mut(n) {
                        if let [x0, x1, x2] = &mut c[k..k + 3] {
                            let sum = *x0 + v2 * *x1 + v3 * *x2;
                            *x0 -= sum * t1;
                            *x1 -= sum * t2;
                            *x2 -= sum * t3;
                        }
                    }
                    let last = (k + 3).min(i);
                    let (c0, rest) = h[k * n..(k + 3) * n].split_at_mut(n);
                    let (c1, c2) = rest.split_at_mut(n);
                    for ((x0, x1), x2) in c0[l..=last]
                        .iter_mut()
                        .zip(&mut c1[l..=last])
                        .zip(&mut c2[l..=last])
                    {
                        let sum = *x0 + v2 * *x1 + v3 * *x2;
                        *x0 -= sum * t1;
                        *x1 -= sum * t2;
                        *x2 -= sum * t3;
                    }
                } else {
                    for c in h[k * n..(i + 1) * n].chunks_exact_mut(n) {
                        if let [x0, x1] = &mut c[k..k + 2] {
                            let sum = *x0 + v2 * *x1;
                            *x0 -= sum * t1;
                            *x1 -= sum * t2;
                        }
                    }
                    let (c0, c1) = h[k * n..(k + 2) * n].split_at_mut(n);
                    for (x0, x1) in c0[l..=i].iter_mut().zip(&mut c1[l..=i]) {
                        let sum = *x0 + v2 * *x1;
                        *x0 -= sum * t1;
                        *x1 -= sum * t2;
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
