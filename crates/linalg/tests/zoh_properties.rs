//! Properties of `zoh` and `expm` on random matrices.
//!
//! * **ZOH against a Taylor series.** For ‖G·dt‖₁ ≤ 0.1 the series
//!   A = Σₖ (G dt)ᵏ/k!, B = Σₖ Gᵏ dtᵏ⁺¹/(k+1)! · H converge so fast that 30
//!   terms are exact to rounding (the 31st term is below 0.1³¹/31! ≈ 1e-65),
//!   and summing them costs ≈ n·u per term of size ≤ 1. So both computations
//!   carry only rounding errors of order n·u·‖·‖, and they must agree to
//!   `TAYLOR_C · n · u · ‖A‖₁` (resp. `· ‖B‖₁ + dt‖H‖₁`).
//! * **Semigroup.** e^{A(s+t)} = e^{As} e^{At} for any real s, t. The product
//!   has rounding error ≤ n·u·‖e^{As}‖₁‖e^{At}‖₁ and each exponential a
//!   relative error of a small multiple of n·u·max(1, ‖A·τ‖₁) (one per
//!   squaring, and the number of squarings grows like log₂‖Aτ‖₁), so the
//!   tolerance is `SEMI_C · n · u · ‖e^{As}‖₁‖e^{At}‖₁ · max(1, ‖A‖₁(|s|+|t|))`.
//! * **ZOH semigroup.** Holding u over s then t is holding it over s + t:
//!   A(s+t) = A(t)A(s), B(s+t) = A(t)B(s) + B(t), at any dt (no Taylor
//!   bound needed).
//!
//! Matrices are built from a seed inside the test (ChaCha8): proptest shrinks
//! the size and the scales, the seed reproduces the entries. `PROPTEST_CASES`
//! overrides the case counts.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell_test_support::run;

use faer::Mat;
use proptest::prelude::*;
use quell_linalg::{expm, norm_1, zoh, DiscreteStateSpace, MatRef};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const U: f64 = f64::EPSILON / 2.0;
/// Constant of the Taylor comparison, in units of n·u·‖·‖₁.
const TAYLOR_C: f64 = 16.0;
/// Constant of the semigroup comparison.
const SEMI_C: f64 = 64.0;

/// How the state matrix G is made.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// Entries uniform in [−1, 1].
    Dense,
    /// Upper triangular with a spread diagonal: strongly non-normal.
    Triangular,
    /// The first-order form of a random spring–mass–damper chain.
    Mechanical,
    /// D G D⁻¹ of a dense G with D spread over 10⁻²…10²: badly scaled.
    Scaled,
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        Just(Kind::Dense),
        Just(Kind::Triangular),
        Just(Kind::Mechanical),
        Just(Kind::Scaled)
    ]
}

/// The ZOH of (G, H) at dt as a model (no outputs): the tests read its A and B.
fn sampled(g: MatRef<'_, f64>, h: MatRef<'_, f64>, dt: f64) -> DiscreteStateSpace {
    let (a, b) = zoh(g, h, dt).unwrap();
    let c = Mat::zeros(0, a.nrows());
    DiscreteStateSpace { a, b, c, dt }
}

fn uniform(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

/// A random n×n state matrix (n is rounded up to even for `Mechanical`).
fn state_matrix(rng: &mut ChaCha8Rng, kind: Kind, n: usize) -> Mat<f64> {
    match kind {
        Kind::Dense => uniform(rng, n, n),
        Kind::Triangular => Mat::from_fn(n, n, |i, j| {
            if i == j {
                -(i as f64) / (n as f64)
            } else if i < j {
                rng.random_range(-2.0..2.0)
            } else {
                0.0
            }
        }),
        Kind::Mechanical => {
            let masses = n.div_ceil(2);
            chain_state_matrix(rng, masses)
        }
        Kind::Scaled => {
            let d: Vec<f64> = (0..n)
                .map(|_| 10f64.powf(rng.random_range(-2.0..2.0)))
                .collect();
            let g = uniform(rng, n, n);
            Mat::from_fn(n, n, |i, j| d[i] * g[(i, j)] / d[j])
        }
    }
}

/// G = [[0, I], [−M⁻¹K, −M⁻¹C]] of a chain of `masses` masses between walls
/// (built by hand: quell-linalg does not depend on quell-plant).
fn chain_state_matrix(rng: &mut ChaCha8Rng, masses: usize) -> Mat<f64> {
    let n = masses;
    let m: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..2.0)).collect();
    let k: Vec<f64> = (0..=n).map(|_| rng.random_range(0.0..1000.0)).collect();
    let c: Vec<f64> = (0..=n).map(|_| rng.random_range(0.0..1.0)).collect();
    let tri = |e: &[f64], i: usize, j: usize| -> f64 {
        if i == j {
            e[i] + e[i + 1]
        } else if i + 1 == j || j + 1 == i {
            -e[i.max(j)]
        } else {
            0.0
        }
    };
    Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -tri(&k, i - n, j) / m[i - n],
        (false, false) => -tri(&c, i - n, j - n) / m[i - n],
    })
}

/// Σₖ₌₀^{terms} (G dt)ᵏ/k! and Σₖ₌₀^{terms} Gᵏ dtᵏ⁺¹/(k+1)! · H.
fn taylor(g: MatRef<'_, f64>, h: MatRef<'_, f64>, dt: f64, terms: usize) -> (Mat<f64>, Mat<f64>) {
    let n = g.nrows();
    let gdt = g * faer::Scale(dt);
    let mut a = Mat::<f64>::identity(n, n);
    // term = (G dt)ᵏ / k!, and the integral's term (G dt)ᵏ dt / (k+1)!.
    let mut term = Mat::<f64>::identity(n, n);
    let mut integral = Mat::<f64>::identity(n, n) * faer::Scale(dt);
    for k in 1..=terms {
        term = &gdt * &term * faer::Scale(1.0 / k as f64);
        a += &term;
        integral += &term * faer::Scale(dt / (k + 1) as f64);
    }
    (a, &integral * h)
}

/// ZOH against the Taylor series at ‖G dt‖₁ ≤ 0.1.
#[test]
fn zoh_matches_taylor_series() {
    run(
        "zoh vs Taylor",
        256,
        (
            kind(),
            1usize..=16,
            1usize..=4,
            any::<u64>(),
            0.01f64..=1.0,
            -3.0f64..3.0,
            -4.0f64..2.0,
        ),
        |(kind, n, m, seed, frac, h_exp, g_exp)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let g0 = state_matrix(&mut rng, kind, n);
            // Scale G itself (its norm does not matter, ‖G dt‖ does).
            let g = &g0 * faer::Scale(10f64.powf(g_exp));
            let n = g.nrows();
            let h = uniform(&mut rng, n, m) * faer::Scale(10f64.powf(h_exp));
            let g_norm = norm_1(g.as_ref());
            let dt = if g_norm > 0.0 {
                0.1 * frac / g_norm
            } else {
                frac
            };
            let d = sampled(g.as_ref(), h.as_ref(), dt);
            let (a_t, b_t) = taylor(g.as_ref(), h.as_ref(), dt, 30);
            let nf = n as f64;
            let err_a = norm_1((&d.a - &a_t).as_ref());
            let tol_a = TAYLOR_C * nf * U * norm_1(a_t.as_ref()).max(1.0);
            let err_b = norm_1((&d.b - &b_t).as_ref());
            let tol_b = TAYLOR_C * nf * U * (norm_1(b_t.as_ref()) + dt * norm_1(h.as_ref()));
            (err_a / tol_a).max(err_b / tol_b)
        },
    );
}

/// zoh's A is expm(G dt).
#[test]
fn zoh_state_matrix_is_expm() {
    run(
        "zoh.a vs expm",
        128,
        (kind(), 1usize..=16, 1usize..=3, any::<u64>(), -4.0f64..0.0),
        |(kind, n, m, seed, dt_exp)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let g = state_matrix(&mut rng, kind, n);
            let n = g.nrows();
            let h = uniform(&mut rng, n, m);
            let dt = 10f64.powf(dt_exp);
            let d = sampled(g.as_ref(), h.as_ref(), dt);
            let e = expm((&g * faer::Scale(dt)).as_ref()).unwrap();
            let scale = norm_1(g.as_ref()) * dt;
            let tol = SEMI_C * n as f64 * U * norm_1(e.as_ref()) * scale.max(1.0);
            norm_1((&d.a - &e).as_ref()) / tol
        },
    );
}

/// e^{A(s+t)} = e^{As} e^{At}.
#[test]
fn expm_semigroup() {
    run(
        "expm semigroup",
        256,
        (
            kind(),
            1usize..=16,
            any::<u64>(),
            -1.0f64..1.0,
            -1.0f64..1.0,
            -2.0f64..1.3,
        ),
        |(kind, n, seed, s, t, scale_exp)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let a0 = state_matrix(&mut rng, kind, n);
            let n = a0.nrows();
            // ‖A‖₁(|s| + |t|) up to 2·10^1.3 ≈ 40: several squarings.
            let a = &a0 * faer::Scale(10f64.powf(scale_exp) / norm_1(a0.as_ref()).max(1e-300));
            let es = expm((&a * faer::Scale(s)).as_ref()).unwrap();
            let et = expm((&a * faer::Scale(t)).as_ref()).unwrap();
            let est = expm((&a * faer::Scale(s + t)).as_ref()).unwrap();
            let prod = &es * &et;
            let err = norm_1((&est - &prod).as_ref());
            let growth = (norm_1(a.as_ref()) * (s.abs() + t.abs())).max(1.0);
            let tol = SEMI_C * n as f64 * U * norm_1(es.as_ref()) * norm_1(et.as_ref()) * growth;
            err / tol
        },
    );
}

/// A(s+t) = A(t)A(s), B(s+t) = A(t)B(s) + B(t).
#[test]
fn zoh_semigroup() {
    run(
        "zoh semigroup",
        256,
        (
            kind(),
            1usize..=16,
            1usize..=3,
            any::<u64>(),
            -4.0f64..-1.0,
            0.0f64..1.0,
        ),
        |(kind, n, m, seed, dt_exp, split)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let g = state_matrix(&mut rng, kind, n);
            let n = g.nrows();
            let h = uniform(&mut rng, n, m);
            let total = 10f64.powf(dt_exp) * 10.0;
            let s = total * split.max(1e-3);
            let t = total - s;
            let t = if t > 0.0 { t } else { total };
            let ds = sampled(g.as_ref(), h.as_ref(), s);
            let dt = sampled(g.as_ref(), h.as_ref(), t);
            let dst = sampled(g.as_ref(), h.as_ref(), s + t);
            let a_prod = &dt.a * &ds.a;
            let b_comp = &dt.a * &ds.b + &dt.b;
            let growth = (norm_1(g.as_ref()) * (s + t)).max(1.0);
            let nf = (n + m) as f64;
            let tol_a = SEMI_C * nf * U * norm_1(dt.a.as_ref()) * norm_1(ds.a.as_ref()) * growth;
            let tol_b = SEMI_C
                * nf
                * U
                * (norm_1(dt.a.as_ref()) * norm_1(ds.b.as_ref()) + norm_1(dt.b.as_ref()))
                * growth;
            (norm_1((&dst.a - &a_prod).as_ref()) / tol_a)
                .max(norm_1((&dst.b - &b_comp).as_ref()) / tol_b)
        },
    );
}
