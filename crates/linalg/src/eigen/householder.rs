//! What the three steps share: LAPACK's machine constants, norms that do
//! not over- or underflow, and the Householder reflector (`dlarfg`).

/// LAPACK's ε = `dlamch('P')` = 2⁻⁵² (relative spacing of the doubles).
pub(super) const ULP: f64 = f64::EPSILON;
/// LAPACK's safe minimum `dlamch('S')`: 1/SAFMIN does not overflow.
pub(super) const SAFMIN: f64 = f64::MIN_POSITIVE;

/// Below 2⁻⁵⁰⁰ or above 2⁵⁰⁰ a square may under- or overflow: norms of
/// such vectors are rescaled first.
const SQ_TINY: f64 = pow2(-500);
const SQ_HUGE: f64 = pow2(500);

/// 2ᵏ exactly, for a normal result (−1022 ≤ k ≤ 1023): the biased exponent
/// with a zero mantissa.
pub(super) const fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// ‖x‖₂ without spurious over- or underflow: the plain sum of squares when
/// max|xᵢ| is in [2⁻⁵⁰⁰, 2⁵⁰⁰] (every case in practice), rescaled otherwise.
pub(super) fn nrm2<I: Iterator<Item = f64> + Clone>(x: I) -> f64 {
    nrm2_max(x).0
}

/// (‖x‖₂ as [`nrm2`], max|xᵢ|) from one pass over x (balancing needs both).
pub(super) fn nrm2_max<I: Iterator<Item = f64> + Clone>(x: I) -> (f64, f64) {
    let (mut ss, mut amax) = (0.0f64, 0.0f64);
    for v in x.clone() {
        ss += v * v;
        amax = amax.max(v.abs());
    }
    let norm = if (SQ_TINY..=SQ_HUGE).contains(&amax) {
        ss.sqrt()
    } else if amax == 0.0 {
        0.0
    } else {
        let inv = 1.0 / amax;
        amax * x.map(|v| (v * inv) * (v * inv)).sum::<f64>().sqrt()
    };
    (norm, amax)
}

/// √(a² + b²), the plain formula where it cannot over- or underflow.
pub(super) fn pythag(a: f64, b: f64) -> f64 {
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
pub(super) fn larfg(alpha: f64, x: &mut [f64]) -> (f64, f64) {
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
