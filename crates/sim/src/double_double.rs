//! Double-double powers of Φ: the block step Φᴮ is applied N/B times, so
//! its rounding error accumulates; it is computed in double-double
//! arithmetic (squarings with error-free products and sums) and rounded
//! once, which keeps the blocked folds as accurate as the naive loop even
//! for non-normal Φ.

/// Raises the column-major n×n matrix in `hi` to the power 2^squarings in
/// double-double, in place, rounding once at the end.
///
/// `lo`, `scratch_hi` and `scratch_lo` are n² buffers (any content); the
/// caller picks them (stack arrays in the fixed-size kernels, vectors
/// otherwise).
#[inline(always)]
pub(crate) fn power_dd(
    hi: &mut [f64],
    lo: &mut [f64],
    scratch_hi: &mut [f64],
    scratch_lo: &mut [f64],
    n: usize,
    squarings: u32,
) {
    lo.fill(0.0);
    for _ in 0..squarings {
        dd_square(hi, lo, scratch_hi, scratch_lo, n);
        hi.copy_from_slice(scratch_hi);
        lo.copy_from_slice(scratch_lo);
    }
}

/// (out_hi + out_lo) = (hi + lo)² for column-major n×n double-double matrices.
///
/// Column j of the product accumulates over p = 0 … n−1 for all rows i at
/// once (the inner loop runs down contiguous columns), so the n TwoSum
/// chains of a column are independent and vectorise instead of waiting on
/// each other.
#[inline(always)]
fn dd_square(hi: &[f64], lo: &[f64], out_hi: &mut [f64], out_lo: &mut [f64], n: usize) {
    for j in 0..n {
        let s = &mut out_hi[j * n..(j + 1) * n];
        let e = &mut out_lo[j * n..(j + 1) * n];
        s.fill(0.0);
        e.fill(0.0);
        for p in 0..n {
            let (b_hi, b_lo) = (hi[p + j * n], lo[p + j * n]);
            let a_hi = &hi[p * n..(p + 1) * n];
            let a_lo = &lo[p * n..(p + 1) * n];
            for i in 0..n {
                // Error-free a_hi·b_hi = x + y, then the cross terms in the tail.
                let x = a_hi[i] * b_hi;
                let y = a_hi[i].mul_add(b_hi, -x);
                let (t, r) = two_sum(s[i], x);
                s[i] = t;
                e[i] += r + y + a_hi[i] * b_lo + a_lo[i] * b_hi;
            }
        }
        for i in 0..n {
            (s[i], e[i]) = two_sum(s[i], e[i]);
        }
    }
}

/// Knuth's TwoSum: a + b = s + e exactly.
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_sum_is_exact() {
        let (s, e) = two_sum(1.0, 1e-17);
        assert_eq!((s, e), (1.0, 1e-17));
        let (s, e) = two_sum(0.1, 0.2);
        assert_eq!(s, 0.1 + 0.2);
        // 0.1 + 0.2 rounds up by 2⁻⁵⁵·…: the tail is the exact remainder.
        assert_eq!(e, -2.7755575615628914e-17);
    }

    #[test]
    fn power_of_a_rotation_is_the_rotation_by_the_multiple_angle() {
        // R(θ)^(2⁵) = R(32θ); the rounded sin θ, cos θ make R(θ) orthogonal
        // only to 1e-16, which 32 products amplify to a few 1e-15.
        let theta = 0.01f64;
        let (s, c) = theta.sin_cos();
        let mut hi = [c, s, -s, c];
        let (mut lo, mut h2, mut l2) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        power_dd(&mut hi, &mut lo, &mut h2, &mut l2, 2, 5);
        let (s32, c32) = (32.0 * theta).sin_cos();
        for (got, want) in hi.iter().zip([c32, s32, -s32, c32]) {
            assert!((got - want).abs() <= 1e-14, "{got} vs {want}");
        }
    }
}
