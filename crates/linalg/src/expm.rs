//! The matrix exponential e^A by scaling and squaring with Padé approximants.
//!
//! Algorithm 2.3 of Al-Mohy & Higham, "A new scaling and squaring algorithm
//! for the matrix exponential", SIAM J. Matrix Anal. Appl. 31 (2009), which
//! refines Higham (2005): the Padé degree m ∈ {3, 5, 7, 9, 13} and the
//! scaling 2^s are chosen from dₖ = ‖Aᵏ‖₁^{1/k} instead of ‖A‖₁, which avoids
//! overscaling non-normal matrices, and the correction ℓ(A, m) adds squarings
//! only where the backward-error bound asks for them. This is the algorithm of
//! SciPy's `expm`, against which the tests check.
//!
//! Where SciPy *estimates* ‖A⁸‖₁ and ‖A¹⁰‖₁, we compute them exactly (two
//! more products, cheap at the sizes of structural models): an upper bound
//! such as ‖A⁴‖² would overscale non-normal matrices, and every needless
//! squaring costs accuracy. ℓ is computed exactly too: ‖|A|ᵖ‖₁ = max(1ᵀ|A|ᵖ)
//! for the non-negative |A|, in O(p n²).

use faer::{Mat, MatRef};

use crate::dense::{from_col_major, gemm, norm_1_slice, solve_in_place, to_col_major, Op};
use crate::norm::{ensure_finite, ensure_square, norm_1};
use crate::{LinalgError, Result};

/// θₘ: the largest ‖A‖ for which the degree-m Padé approximant meets the
/// unit-roundoff backward-error bound (Al-Mohy & Higham 2009, Table 3.1).
const THETA_3: f64 = 1.495_585_217_958_292e-2;
const THETA_5: f64 = 2.539_398_330_063_23e-1;
const THETA_7: f64 = 9.504_178_996_162_932e-1;
const THETA_9: f64 = 2.097_847_961_257_068;
const THETA_13: f64 = 4.25;

/// Numerator coefficients b₀…b_m of the diagonal Padé approximants of e^x.
const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [
    17_297_280.0,
    8_648_640.0,
    1_995_840.0,
    277_200.0,
    25_200.0,
    1_512.0,
    56.0,
    1.0,
];
const B9: [f64; 10] = [
    17_643_225_600.0,
    8_821_612_800.0,
    2_075_673_600.0,
    302_702_400.0,
    30_270_240.0,
    2_162_160.0,
    110_880.0,
    3_960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// The matrix exponential e^A of a square real matrix.
///
/// Returns [`LinalgError::NotSquare`] or [`LinalgError::NonFinite`] for bad
/// input, [`LinalgError::PadeSingular`] if the Padé denominator cannot be
/// solved, and [`LinalgError::Overflow`] if e^A is not representable.
///
/// ```
/// use quell_linalg::{expm, Mat};
/// // e^{[[0, 1], [-1, 0]]·t} is the rotation by t.
/// let t = 0.3;
/// let a = Mat::from_fn(2, 2, |i, j| match (i, j) { (0, 1) => t, (1, 0) => -t, _ => 0.0 });
/// let e = expm(a.as_ref()).unwrap();
/// assert!((e[(0, 0)] - t.cos()).abs() < 1e-15);
/// assert!((e[(0, 1)] - t.sin()).abs() < 1e-15);
/// ```
pub fn expm(a: MatRef<'_, f64>) -> Result<Mat<f64>> {
    ensure_square("expm argument", a)?;
    ensure_finite("expm argument", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let a_norm = norm_1(a);
    if a_norm == 0.0 {
        return Ok(Mat::identity(n, n));
    }
    // Column-major buffers and the size-dispatched kernels of `dense`: at the
    // 5×5 of a ZOH this avoids faer's per-operation allocation.
    let x = expm_columns(&to_col_major(a), n, a_norm)?;
    Ok(from_col_major(&x, n, n))
}

/// Square matrices as column-major buffers of one size n.
struct Sq(usize);

impl Sq {
    fn mul(&self, x: &[f64], y: &[f64]) -> Vec<f64> {
        let n = self.0;
        let mut c = vec![0.0; n * n];
        gemm(&mut c, false, x, Op::N, y, Op::N, (n, n, n));
        c
    }

    /// c₀·I + Σ cᵢ·Xᵢ.
    fn combine(&self, identity: f64, terms: &[(f64, &[f64])]) -> Vec<f64> {
        let n = self.0;
        let mut out = vec![0.0; n * n];
        for (c, x) in terms {
            for (o, v) in out.iter_mut().zip(x.iter()) {
                *o += c * v;
            }
        }
        for i in 0..n {
            out[i + i * n] += identity;
        }
        out
    }

    fn scale(&self, x: &[f64], c: f64) -> Vec<f64> {
        x.iter().map(|v| v * c).collect()
    }
}

fn expm_columns(a: &[f64], n: usize, a_norm: f64) -> Result<Vec<f64>> {
    let sq = Sq(n);
    let a2 = sq.mul(a, a);
    let a4 = sq.mul(&a2, &a2);
    let a6 = sq.mul(&a2, &a4);
    let d4 = norm_1_slice(&a4, n).powf(0.25);
    let d6 = norm_1_slice(&a6, n).powf(1.0 / 6.0);

    let eta1 = d4.max(d6);
    if eta1 <= THETA_3 && ell(a, n, a_norm, 3) == 0 {
        let (u, v) = pade_low(&sq, a, &[&a2], &B3);
        return solve_pq(&u, &v, n, a_norm);
    }
    if eta1 <= THETA_5 && ell(a, n, a_norm, 5) == 0 {
        let (u, v) = pade_low(&sq, a, &[&a2, &a4], &B5);
        return solve_pq(&u, &v, n, a_norm);
    }
    let a8 = sq.mul(&a4, &a4);
    let d8 = norm_1_slice(&a8, n).powf(0.125);
    let eta3 = d6.max(d8);
    if eta3 <= THETA_7 && ell(a, n, a_norm, 7) == 0 {
        let (u, v) = pade_low(&sq, a, &[&a2, &a4, &a6], &B7);
        return solve_pq(&u, &v, n, a_norm);
    }
    if eta3 <= THETA_9 && ell(a, n, a_norm, 9) == 0 {
        let (u, v) = pade_low(&sq, a, &[&a2, &a4, &a6, &a8], &B9);
        return solve_pq(&u, &v, n, a_norm);
    }

    // Degree 13 with scaling.
    let d10 = norm_1_slice(&sq.mul(&a4, &a6), n).powf(0.1);
    let eta5 = eta3.min(d8.max(d10));
    let mut s: i32 = if eta5 == 0.0 {
        0
    } else {
        ((eta5 / THETA_13).log2().ceil() as i32).max(0)
    };
    let scaled = sq.scale(a, 2f64.powi(-s));
    s += ell(&scaled, n, norm_1_slice(&scaled, n), 13) as i32;
    // Guard against absurd scalings: e^A would overflow long before this.
    if s > 1100 {
        return Err(LinalgError::Overflow {
            what: "expm",
            norm: a_norm,
        });
    }
    let c1 = 2f64.powi(-s);
    let a1 = sq.scale(a, c1);
    let a2 = sq.scale(&a2, c1 * c1);
    let a4 = sq.scale(&a4, c1.powi(4));
    let a6 = sq.scale(&a6, c1.powi(6));
    let b = &B13;
    let u_high = sq.combine(0.0, &[(b[13], &a6), (b[11], &a4), (b[9], &a2)]);
    let u_inner = sq.combine(
        b[1],
        &[
            (1.0, &sq.mul(&a6, &u_high)),
            (b[7], &a6),
            (b[5], &a4),
            (b[3], &a2),
        ],
    );
    let u = sq.mul(&a1, &u_inner);
    let v_high = sq.combine(0.0, &[(b[12], &a6), (b[10], &a4), (b[8], &a2)]);
    let v = sq.combine(
        b[0],
        &[
            (1.0, &sq.mul(&a6, &v_high)),
            (b[6], &a6),
            (b[4], &a4),
            (b[2], &a2),
        ],
    );
    let mut x = solve_pq(&u, &v, n, a_norm)?;
    for _ in 0..s {
        x = sq.mul(&x, &x);
    }
    if !x.iter().all(|v| v.is_finite()) {
        return Err(LinalgError::Overflow {
            what: "expm",
            norm: a_norm,
        });
    }
    Ok(x)
}

/// U = A·Σ b₂ₖ₊₁ A²ᵏ and V = Σ b₂ₖ A²ᵏ for the Padé degrees 3 … 9, from the
/// even powers `evens` = [A², A⁴, …].
fn pade_low(sq: &Sq, a: &[f64], evens: &[&Vec<f64>], b: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let odd: Vec<(f64, &[f64])> = evens
        .iter()
        .enumerate()
        .map(|(k, p)| (b[2 * k + 3], p.as_slice()))
        .collect();
    let even: Vec<(f64, &[f64])> = evens
        .iter()
        .enumerate()
        .map(|(k, p)| (b[2 * k + 2], p.as_slice()))
        .collect();
    let u_inner = sq.combine(b[1], &odd);
    (sq.mul(a, &u_inner), sq.combine(b[0], &even))
}

/// r(A) = (V − U)⁻¹ (V + U), the Padé approximant from its odd and even parts.
fn solve_pq(u: &[f64], v: &[f64], n: usize, a_norm: f64) -> Result<Vec<f64>> {
    let mut p: Vec<f64> = v.iter().zip(u).map(|(v, u)| v + u).collect();
    let mut q: Vec<f64> = v.iter().zip(u).map(|(v, u)| v - u).collect();
    let solved = solve_in_place(&mut q, n, &mut [&mut p]);
    if !solved {
        // q(A) is well conditioned for every ‖A‖ the degree selection admits;
        // a failed solve means the input was beyond double range.
        return Err(if a_norm > 700.0 {
            LinalgError::Overflow {
                what: "expm",
                norm: a_norm,
            }
        } else {
            LinalgError::PadeSingular { norm: a_norm }
        });
    }
    Ok(p)
}

/// ℓ(A, m) of Al-Mohy & Higham (2009), eq. (3.11)-(3.13): the extra squarings
/// that keep |c₂ₘ₊₁| ‖|A|²ᵐ⁺¹‖₁ / ‖A‖₁ below the unit roundoff.
fn ell(a: &[f64], n: usize, a_norm: f64, m: u32) -> u32 {
    let p = 2 * m + 1;
    // 1ᵀ|A|ᵖ by p vector–matrix products; its largest entry is ‖|A|ᵖ‖₁.
    let mut row = vec![1.0f64; n];
    let mut next = vec![0.0f64; n];
    for _ in 0..p {
        for (j, out) in next.iter_mut().enumerate() {
            *out = a[j * n..(j + 1) * n]
                .iter()
                .zip(&row)
                .map(|(x, r)| r * x.abs())
                .sum();
        }
        std::mem::swap(&mut row, &mut next);
    }
    let abs_pow_norm = row.iter().copied().fold(0.0, f64::max);
    if abs_pow_norm == 0.0 || !abs_pow_norm.is_finite() || a_norm == 0.0 {
        return 0;
    }
    // |c_{2m+1}| = 1 / (C(2m, m) · (2m+1)!)
    let recip = binomial(2 * m, m) * factorial(2 * m + 1);
    let alpha = abs_pow_norm / (a_norm * recip);
    let u = f64::EPSILON / 2.0;
    let value = ((alpha / u).log2() / f64::from(2 * m)).ceil();
    if value > 0.0 {
        value as u32
    } else {
        0
    }
}

fn factorial(k: u32) -> f64 {
    (1..=k).map(f64::from).product()
}

fn binomial(n: u32, k: u32) -> f64 {
    (0..k)
        .map(|i| f64::from(n - i) / f64::from(i + 1))
        .product()
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    fn max_rel_err(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> f64 {
        let d = x - y;
        crate::norm_1(d.as_ref()) / crate::norm_1(y).max(f64::MIN_POSITIVE)
    }

    #[test]
    fn diagonal_matrix_gives_exponentials() {
        for scale in [1e-6, 1e-2, 0.5, 3.0, 40.0, 300.0] {
            let a = mat![[scale, 0.0], [0.0, -2.0 * scale]];
            let e = expm(a.as_ref()).unwrap();
            assert!(
                (e[(0, 0)] / scale.exp() - 1.0).abs() < 1e-13,
                "scale {scale}"
            );
            assert!(
                (e[(1, 1)] / (-2.0 * scale).exp() - 1.0).abs() < 1e-12,
                "scale {scale}"
            );
            assert_eq!(e[(0, 1)], 0.0);
        }
    }

    #[test]
    fn jordan_block_is_exact() {
        // e^{[[λ, 1], [0, λ]]} = e^λ [[1, 1], [0, 1]]
        for lam in [0.0, 0.1, 1.0, 7.5, -20.0] {
            let a = mat![[lam, 1.0], [0.0, lam]];
            let e = expm(a.as_ref()).unwrap();
            let want = mat![[lam.exp(), lam.exp()], [0.0, lam.exp()]];
            assert!(max_rel_err(e.as_ref(), want.as_ref()) < 1e-13, "λ = {lam}");
        }
    }

    #[test]
    fn nilpotent_gives_finite_series() {
        // Strictly upper triangular N: e^N = I + N + N²/2.
        let a = mat![[0.0, 2.0, 3.0], [0.0, 0.0, 5.0], [0.0, 0.0, 0.0]];
        let e = expm(a.as_ref()).unwrap();
        let want = mat![[1.0, 2.0, 3.0 + 5.0], [0.0, 1.0, 5.0], [0.0, 0.0, 1.0]];
        assert!(max_rel_err(e.as_ref(), want.as_ref()) < 1e-15);
    }

    #[test]
    fn inverse_property_on_every_pade_degree() {
        // e^A e^{-A} = I across the norms that select m = 3, 5, 7, 9, 13.
        for scale in [1e-3, 0.1, 0.6, 1.5, 4.0, 30.0] {
            let a = Mat::from_fn(4, 4, |i, j| {
                scale * (((i * 7 + j * 3) % 5) as f64 - 2.0) / 3.0
            });
            let e = expm(a.as_ref()).unwrap();
            let ei = expm((-&a).as_ref()).unwrap();
            let prod = &e * &ei;
            let eye = Mat::<f64>::identity(4, 4);
            let cond = crate::norm_1(e.as_ref()) * crate::norm_1(ei.as_ref());
            assert!(
                max_rel_err(prod.as_ref(), eye.as_ref()) < 50.0 * f64::EPSILON * cond,
                "scale {scale}"
            );
        }
    }

    #[test]
    fn rejects_bad_input() {
        let a = Mat::<f64>::zeros(2, 3);
        assert!(matches!(
            expm(a.as_ref()),
            Err(LinalgError::NotSquare { .. })
        ));
        let b = mat![[f64::INFINITY]];
        assert!(matches!(
            expm(b.as_ref()),
            Err(LinalgError::NonFinite { .. })
        ));
        let c = mat![[1e6]];
        assert!(matches!(
            expm(c.as_ref()),
            Err(LinalgError::Overflow { .. })
        ));
    }
}
