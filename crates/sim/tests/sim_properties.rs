//! Properties of the simulation: `fold`, `fold_naive`, `trajectory`.
//!
//! * **Linearity in x(0).** With a linear functional f(x) = Σ cᵢxᵢ,
//!   J(x) = Σₖ f(Φᵏx) is linear: J(αx + βy) = αJ(x) + βJ(y).
//! * **Blocked = naive.** `fold` (blocks of 8 samples advanced by Φ⁸) and
//!   `fold_entries` (the same in row layout, the criteria's path) agree with
//!   `fold_naive` (one step at a time) to 1e-12 relative, for random stable Φ
//!   of sizes 1 … 40 and up to 20 000 steps, for f = Σ cᵢxᵢ, the nonlinear
//!   f = Σ|xᵢ|, and Σ over the first m states of |xᵢ| and xᵢ².
//! * **Outputs = naive.** `fold_outputs` (y = C x, the row kernel forming
//!   the output rows from the state rows C reads) agrees with the naive loop
//!   (x(k), then C x(k), then h) to 1e-12 relative, for random stable Φ of
//!   sizes 1 … 40, random C of 0 … 60 rows whose nonzero columns are a
//!   random subset (and random C = [Φ_w 0] as for beams), h = |·| and ·²; a
//!   leading selection [I_m 0] (one of the kinds of C drawn) gives
//!   `fold_entries`' sum to the bit.
//! * **Trajectory = fold.** The states `trajectory` records (x(k+1) = A x(k) +
//!   B u(k), u = −Kx) summed by f agree with the fold of Φ = A − BK; the
//!   recorded forces are −K x(k).
//!
//! "Relative" is relative to the sum of |terms|, S = Σₖ Σᵢ |cᵢ xᵢ(k)| (for
//! Σ|xᵢ| that is the result itself): a linear functional of an oscillating
//! transient can cancel to almost nothing, and no algorithm that rounds can
//! promise relative accuracy on the cancelled sum.
//!
//! Φ is built from a seed inside the test (ChaCha8): proptest shrinks the
//! size, the horizon and the kind, the seed reproduces the entries.
//! `PROPTEST_CASES` overrides the case counts.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell_test_support::run;
use std::cell::Cell;

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};
use proptest::prelude::*;
use quell_sim::{fold, fold_entries, fold_naive, fold_outputs, trajectory, SimError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The documented agreement of `fold` with `fold_naive` (docs/architecture.md).
const FOLD_TOL: f64 = 1e-12;

/// How the stable Φ is made.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// V diag(λ) V⁻¹ with V = I + small, |λ| ∈ [0, 0.999].
    NearNormal,
    /// The same with a dense V = I + U: non-normal, transient growth.
    NonNormal,
    /// Lightly damped rotations r·R(θ), r ∈ [0.999, 0.99999], θ small: what a
    /// ZOH closed loop at 1 ms looks like.
    LightlyDamped,
}

fn near_or_light() -> impl Strategy<Value = Kind> {
    prop_oneof![Just(Kind::NearNormal), Just(Kind::LightlyDamped)]
}

fn uniform(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

/// Block diagonal: 2×2 blocks r·R(θ) and 1×1 blocks ±r.
fn blocks(rng: &mut ChaCha8Rng, n: usize, r: (f64, f64), theta: (f64, f64)) -> Mat<f64> {
    let mut d = Mat::<f64>::zeros(n, n);
    let mut i = 0;
    while i < n {
        let rr = rng.random_range(r.0..=r.1);
        if i + 1 < n && rng.random_bool(0.8) {
            let (s, c) = rng.random_range(theta.0..theta.1).sin_cos();
            d[(i, i)] = rr * c;
            d[(i, i + 1)] = -rr * s;
            d[(i + 1, i)] = rr * s;
            d[(i + 1, i + 1)] = rr * c;
            i += 2;
        } else {
            d[(i, i)] = if rng.random_bool(0.5) { rr } else { -rr };
            i += 1;
        }
    }
    d
}

fn stable(rng: &mut ChaCha8Rng, kind: Kind, n: usize) -> Mat<f64> {
    let (lam, v) = match kind {
        Kind::NearNormal => (
            blocks(rng, n, (0.0, 0.999), (0.0, std::f64::consts::PI)),
            Mat::<f64>::identity(n, n) + uniform(rng, n, n) * faer::Scale(0.3 / (n as f64).sqrt()),
        ),
        Kind::NonNormal => (
            blocks(rng, n, (0.0, 0.999), (0.0, std::f64::consts::PI)),
            Mat::<f64>::identity(n, n) + uniform(rng, n, n),
        ),
        Kind::LightlyDamped => (
            blocks(rng, n, (0.999, 0.99999), (1e-3, 0.1)),
            Mat::<f64>::identity(n, n) + uniform(rng, n, n) * faer::Scale(0.3 / (n as f64).sqrt()),
        ),
    };
    let v_inv = v.partial_piv_lu().solve(Mat::<f64>::identity(n, n));
    &v * &lam * &v_inv
}

fn vector(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn dot(c: &[f64], x: &[f64]) -> f64 {
    c.iter().zip(x).map(|(c, x)| c * x).sum()
}

fn abs_dot(c: &[f64], x: &[f64]) -> f64 {
    c.iter().zip(x).map(|(c, x)| (c * x).abs()).sum()
}

fn sum_abs(x: &[f64]) -> f64 {
    x.iter().map(|v| v.abs()).sum()
}

/// J(αx + βy) = αJ(x) + βJ(y) for J = fold of a linear functional.
#[test]
fn fold_is_linear_in_the_initial_state() {
    run(
        "linearity",
        128,
        (
            near_or_light(),
            1usize..=40,
            0usize..=20_000,
            any::<u64>(),
            -3.0f64..3.0,
            -3.0f64..3.0,
        ),
        |(kind, n, steps, seed, alpha, beta)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let phi = stable(&mut rng, kind, n);
            let (x, y, c) = (
                vector(&mut rng, n),
                vector(&mut rng, n),
                vector(&mut rng, n),
            );
            let z: Vec<f64> = x
                .iter()
                .zip(&y)
                .map(|(a, b)| alpha * a + beta * b)
                .collect();
            let f = |v: &[f64]| dot(&c, v);
            let jx = fold(phi.as_ref(), &x, steps, f).unwrap();
            let jy = fold(phi.as_ref(), &y, steps, f).unwrap();
            let jz = fold(phi.as_ref(), &z, steps, f).unwrap();
            let g = |v: &[f64]| abs_dot(&c, v);
            let scale = alpha.abs() * fold(phi.as_ref(), &x, steps, g).unwrap()
                + beta.abs() * fold(phi.as_ref(), &y, steps, g).unwrap();
            (jz - (alpha * jx + beta * jy)).abs() / (FOLD_TOL * scale).max(f64::MIN_POSITIVE)
        },
    );
}

/// |fold − naive| / (tol · S) for f = Σ cᵢxᵢ and f = Σ|xᵢ|, and the same
/// for `fold_entries` (the criteria's path: Σ over the first `entries`
/// states of |xᵢ| or xᵢ²).
fn fold_vs_naive(kind: Kind, n: usize, steps: usize, seed: u64, tol: f64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let phi = stable(&mut rng, kind, n);
    let (x, c) = (vector(&mut rng, n), vector(&mut rng, n));
    let entries = rng.random_range(0..=n);
    let lin = |v: &[f64]| dot(&c, v);
    let a = fold(phi.as_ref(), &x, steps, lin).unwrap();
    let b = fold_naive(phi.as_ref(), &x, steps, lin).unwrap();
    let scale = fold_naive(phi.as_ref(), &x, steps, |v: &[f64]| abs_dot(&c, v)).unwrap();
    let mut worst = (a - b).abs() / (tol * scale).max(f64::MIN_POSITIVE);
    let a = fold(phi.as_ref(), &x, steps, sum_abs).unwrap();
    let b = fold_naive(phi.as_ref(), &x, steps, sum_abs).unwrap();
    worst = worst.max((a - b).abs() / (tol * b).max(f64::MIN_POSITIVE));
    for h in [f64::abs as fn(f64) -> f64, |v: f64| v * v] {
        let a = fold_entries(phi.as_ref(), &x, steps, entries, h).unwrap();
        let b = fold_naive(phi.as_ref(), &x, steps, |v: &[f64]| {
            v[..entries].iter().map(|&e| h(e)).sum()
        })
        .unwrap();
        worst = worst.max((a - b).abs() / (tol * b).max(f64::MIN_POSITIVE));
    }
    worst
}

/// `fold` agrees with `fold_naive` to 1e-12 for near-normal and lightly damped
/// Φ (what ZOH closed loops look like).
#[test]
fn fold_agrees_with_naive() {
    run(
        "fold vs naive",
        128,
        (near_or_light(), 1usize..=40, 0usize..=20_000, any::<u64>()),
        |(kind, n, steps, seed)| fold_vs_naive(kind, n, steps, seed, FOLD_TOL),
    );
}

#[test]
fn fold_is_as_accurate_as_naive_on_non_normal() {
    run(
        "fold vs reference (non-normal)",
        48,
        (
            Just(Kind::NonNormal),
            1usize..=24,
            0usize..=2_000,
            any::<u64>(),
        ),
        |(kind, n, steps, seed)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let phi = stable(&mut rng, kind, n);
            let x = vector(&mut rng, n);
            let r = fold_reference(phi.as_ref(), &x, steps, sum_abs);
            let naive = (fold_naive(phi.as_ref(), &x, steps, sum_abs).unwrap() - r).abs();
            let blocked = (fold(phi.as_ref(), &x, steps, sum_abs).unwrap() - r).abs();
            let rows = (fold_entries(phi.as_ref(), &x, steps, n, f64::abs).unwrap() - r).abs();
            let allowed = 2.0 * naive + FOLD_TOL * r;
            blocked.max(rows) / allowed.max(f64::MIN_POSITIVE)
        },
    );
}

/// The smallest case found: n = 3, ‖Φ‖₂ ≈ 126, ρ(Φ) ≈ 0.86. Against a
/// double-double reference the naive loop is off by 1.8e-13 and the blocked
/// fold by 5.8e-12: the fold, not the reference loop, loses the accuracy.
#[test]
fn non_normal_three_state_case() {
    let rows = [
        [-1.0040435076142507, -7.19972884517588, -13.280944224015332],
        [-1.6610421269771616, -50.86632575976929, -98.84763270921201],
        [0.8665746815452657, 26.187632732600775, 50.87253141306063],
    ];
    let phi = Mat::from_fn(3, 3, |i, j| rows[i][j]);
    let x0 = [-0.5906390855635193, 0.560615927771333, -0.5606532493895435];
    let steps = 20_000;
    let a = fold(phi.as_ref(), &x0, steps, sum_abs).unwrap();
    let b = fold_naive(phi.as_ref(), &x0, steps, sum_abs).unwrap();
    let r = fold_reference(phi.as_ref(), &x0, steps, sum_abs);
    eprintln!(
        "fold {a:.17e}, naive {b:.17e}, reference {r:.17e}: |fold − ref| {:.2e}, |naive − ref| {:.2e}",
        (a - r).abs() / r,
        (b - r).abs() / r
    );
    assert!(
        (a - b).abs() <= FOLD_TOL * b,
        "|fold − naive| / naive = {:.2e}",
        (a - b).abs() / b
    );
}

/// The naive loop itself is accurate against the double-double reference on
/// near-normal and lightly damped Φ (short horizons: the reference is slow);
/// on non-normal Φ it is only as accurate as its conditioning allows, see
/// `fold_is_as_accurate_as_naive_on_non_normal`.
#[test]
fn naive_loop_matches_double_double_reference() {
    run(
        "naive vs reference",
        48,
        (near_or_light(), 1usize..=12, 0usize..=2_000, any::<u64>()),
        |(kind, n, steps, seed)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let phi = stable(&mut rng, kind, n);
            let x = vector(&mut rng, n);
            let b = fold_naive(phi.as_ref(), &x, steps, sum_abs).unwrap();
            let r = fold_reference(phi.as_ref(), &x, steps, sum_abs);
            (b - r).abs() / (FOLD_TOL * r).max(f64::MIN_POSITIVE)
        },
    );
}

/// Around the block boundaries (steps = 0 … 200): every partial block of
/// `fold` (8 samples) and of `fold_entries` (up to 32 samples, from 128 on).
#[test]
fn fold_agrees_with_naive_at_every_short_horizon() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for n in [1, 2, 3, 4, 5, 8, 12, 16, 17] {
        let phi = stable(&mut rng, Kind::LightlyDamped, n);
        let x = vector(&mut rng, n);
        for steps in 0..=200 {
            let a = fold(phi.as_ref(), &x, steps, sum_abs).unwrap();
            let b = fold_naive(phi.as_ref(), &x, steps, sum_abs).unwrap();
            assert!(
                (a - b).abs() <= FOLD_TOL * b,
                "n = {n}, steps = {steps}: {a} vs {b}"
            );
            let e = fold_entries(phi.as_ref(), &x, steps, n, f64::abs).unwrap();
            assert!(
                (e - b).abs() <= FOLD_TOL * b,
                "fold_entries, n = {n}, steps = {steps}: {e} vs {b}"
            );
            // f is called exactly `steps` times.
            let calls = Cell::new(0usize);
            fold(phi.as_ref(), &x, steps, |_| {
                calls.set(calls.get() + 1);
                0.0
            })
            .unwrap();
            assert_eq!(calls.get(), steps, "n = {n}");
        }
    }
}

/// How the columns C reads are chosen: each nonzero with probability 1/2;
/// the leading half (C = [Φ_w 0], a beam's displacements); all of them;
/// C = [I_m 0] (m ≤ n), which must be `fold_entries`' sum to the bit.
#[derive(Debug, Clone, Copy)]
enum Columns {
    Random,
    Displacements,
    Dense,
    Selection,
}

const COLUMNS: [Columns; 4] = [
    Columns::Random,
    Columns::Displacements,
    Columns::Dense,
    Columns::Selection,
];

/// Σₖ Σᵢ h((C x(k))ᵢ) by the naive loop, with S = Σₖ Σᵢ |h|-scale for a
/// relative error: Σ |h(|C| |x|)| bounds the rounding of every term.
fn outputs_naive(
    phi: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    h: fn(f64) -> f64,
) -> (f64, f64) {
    let y = |x: &[f64], i: usize, abs: bool| -> f64 {
        (0..x.len())
            .map(|j| {
                if abs {
                    (c[(i, j)] * x[j]).abs()
                } else {
                    c[(i, j)] * x[j]
                }
            })
            .sum()
    };
    let value = fold_naive(phi, x0, steps, |x: &[f64]| {
        (0..c.nrows()).map(|i| h(y(x, i, false))).sum()
    })
    .unwrap();
    let scale = fold_naive(phi, x0, steps, |x: &[f64]| {
        (0..c.nrows()).map(|i| h(y(x, i, true)).abs()).sum()
    })
    .unwrap();
    (value, scale)
}

/// `fold_outputs` agrees with the naive loop to 1e-12 (relative to the sum
/// of |terms|) for random C on near-normal and lightly damped Φ.
#[test]
fn fold_outputs_agrees_with_naive() {
    run(
        "outputs vs naive",
        128,
        // (Φ: kind and size, C: rows and columns, horizon, seed).
        (
            (near_or_light(), 1usize..=40),
            (0usize..=60, proptest::sample::select(&COLUMNS[..])),
            (0usize..=20_000, any::<u64>()),
        ),
        |((kind, n), (m, columns), (steps, seed))| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let phi = stable(&mut rng, kind, n);
            let x = vector(&mut rng, n);
            let reads: Vec<bool> = (0..n)
                .map(|j| match columns {
                    Columns::Random => rng.random_bool(0.5),
                    Columns::Displacements => j < n.div_ceil(2),
                    Columns::Dense | Columns::Selection => true,
                })
                .collect();
            let values = uniform(&mut rng, m, n);
            let c = match columns {
                Columns::Selection => Mat::from_fn(m.min(n), n, |i, j| f64::from(u8::from(i == j))),
                _ => Mat::from_fn(m, n, |i, j| if reads[j] { values[(i, j)] } else { 0.0 }),
            };
            if let Columns::Selection = columns {
                let a = fold_outputs(phi.as_ref(), c.as_ref(), &x, steps, f64::abs).unwrap();
                let b = fold_entries(phi.as_ref(), &x, steps, c.nrows(), f64::abs).unwrap();
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "[I 0] is not fold_entries' sum: {a} vs {b}"
                );
            }
            let mut worst = 0.0f64;
            for h in [f64::abs as fn(f64) -> f64, |v: f64| v * v] {
                let got = fold_outputs(phi.as_ref(), c.as_ref(), &x, steps, h).unwrap();
                let (want, scale) = outputs_naive(phi.as_ref(), c.as_ref(), &x, steps, h);
                worst = worst.max((got - want).abs() / (FOLD_TOL * scale).max(f64::MIN_POSITIVE));
            }
            worst
        },
    );
}

/// The recorded states summed by f agree with the fold of Φ = A − BK, the
/// forces are −K x(k), and the open loop (`gain = None`) is the fold of A.
#[test]
fn trajectory_agrees_with_fold() {
    run(
        "trajectory vs fold",
        64,
        (
            near_or_light(),
            1usize..=24,
            1usize..=3,
            1usize..=5_000,
            any::<u64>(),
        ),
        |(kind, n, m, steps, seed)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            // A stable closed loop Φ and some B, K with A = Φ + BK.
            let phi = stable(&mut rng, kind, n);
            let b = uniform(&mut rng, n, m);
            let k = uniform(&mut rng, m, n) * faer::Scale(0.1);
            let a = &phi + &b * &k;
            let x0 = vector(&mut rng, n);
            let t = trajectory(a.as_ref(), b.as_ref(), Some(k.as_ref()), &x0, steps).unwrap();
            assert_eq!((t.states.nrows(), t.states.ncols()), (steps, n));
            assert_eq!((t.forces.nrows(), t.forces.ncols()), (steps, m));
            for i in 0..n {
                assert_eq!(t.states[(0, i)], x0[i], "x(0) is the first sample");
            }
            // u(k) = −K x(k), to rounding.
            let mut force_err = 0.0f64;
            for s in 0..steps {
                for j in 0..m {
                    let u: f64 = -(0..n).map(|i| k[(j, i)] * t.states[(s, i)]).sum::<f64>();
                    let scale: f64 = (0..n).map(|i| (k[(j, i)] * t.states[(s, i)]).abs()).sum();
                    force_err = force_err
                        .max((t.forces[(s, j)] - u).abs() / (1e-14 * scale).max(f64::MIN_POSITIVE));
                }
            }
            let cl = &a - &b * &k;
            let j_fold = fold(cl.as_ref(), &x0, steps, sum_abs).unwrap();
            let j_traj: f64 = (0..steps)
                .map(|s| (0..n).map(|i| t.states[(s, i)].abs()).sum::<f64>())
                .sum();
            // Φ = A − BK formed once vs A x − B (K x) each step: the two
            // recursions round differently, so their agreement is that of
            // two naive loops (again 1e-12 relative to Σ|x|).
            let e_closed = (j_fold - j_traj).abs() / (FOLD_TOL * j_fold).max(f64::MIN_POSITIVE);
            // Open loop of a stable Φ: the states are exactly the naive loop's.
            let open = trajectory(phi.as_ref(), b.as_ref(), None, &x0, steps).unwrap();
            let j_open: f64 = (0..steps)
                .map(|s| (0..n).map(|i| open.states[(s, i)].abs()).sum::<f64>())
                .sum();
            let j_naive = fold_naive(phi.as_ref(), &x0, steps, sum_abs).unwrap();
            let e_open = (j_open - j_naive).abs() / (FOLD_TOL * j_naive).max(f64::MIN_POSITIVE);
            assert!(open.forces.as_ref().norm_max() == 0.0);
            e_closed.max(e_open).max(force_err)
        },
    );
}

/// Bad shapes and non-finite input are typed errors, for every entry point.
#[test]
fn bad_input_is_a_typed_error() {
    let phi = Mat::<f64>::identity(3, 3) * faer::Scale(0.5);
    let b = Mat::<f64>::zeros(3, 1);
    let f = |x: &[f64]| x[0];
    for x0 in [
        vec![1.0, 2.0],
        vec![1.0, f64::NAN, 0.0],
        vec![f64::INFINITY; 3],
    ] {
        assert!(fold(phi.as_ref(), &x0, 100, f).is_err());
        assert!(fold_naive(phi.as_ref(), &x0, 100, f).is_err());
        assert!(trajectory(phi.as_ref(), b.as_ref(), None, &x0, 10).is_err());
    }
    assert!(matches!(
        fold_entries(phi.as_ref(), &[1.0, 2.0, 3.0], 100, 4, f64::abs),
        Err(SimError::Dimension { .. })
    ));
    // C with 2 of 3 columns, C with a NaN, and x(0) that does not fit Φ.
    let mut c_nan = Mat::<f64>::zeros(4, 3);
    c_nan[(3, 0)] = f64::NAN;
    let c_short = Mat::<f64>::zeros(2, 2);
    for (c, x0, want) in [
        (&c_short, &[1.0, 2.0, 3.0][..], "output matrix"),
        (&c_nan, &[1.0, 2.0, 3.0][..], "output matrix"),
        (&c_short, &[1.0, 2.0][..], "initial state"),
    ] {
        let what = match fold_outputs(phi.as_ref(), c.as_ref(), x0, 100, f64::abs) {
            Err(SimError::Dimension { what, .. } | SimError::NonFinite { what }) => what,
            other => panic!("{want}: {other:?}"),
        };
        assert_eq!(what, want);
    }
    let rect = Mat::<f64>::zeros(3, 2);
    assert!(matches!(
        fold(rect.as_ref(), &[1.0, 2.0, 3.0], 100, f),
        Err(SimError::Dimension { .. })
    ));
    let mut nan = phi.clone();
    nan[(1, 2)] = f64::NAN;
    assert!(matches!(
        fold(nan.as_ref(), &[1.0, 2.0, 3.0], 100, f),
        Err(SimError::NonFinite { .. })
    ));
    let k_bad = Mat::<f64>::zeros(2, 3);
    assert!(matches!(
        trajectory(
            phi.as_ref(),
            b.as_ref(),
            Some(k_bad.as_ref()),
            &[1.0, 2.0, 3.0],
            10
        ),
        Err(SimError::Dimension { .. })
    ));
}

/// The empty system (n = 0) is an answer or a typed error, not a panic.
#[test]
fn empty_system_is_not_a_panic() {
    let empty = Mat::<f64>::zeros(0, 0);
    for steps in [0, 1, 50] {
        let a = std::panic::catch_unwind(|| fold_naive(empty.as_ref(), &[], steps, |_| 1.0));
        let b = std::panic::catch_unwind(|| fold(empty.as_ref(), &[], steps, |_| 1.0));
        let c = std::panic::catch_unwind(|| fold_entries(empty.as_ref(), &[], steps, 0, f64::abs));
        // Two outputs of no state: y = 0, so the sum is steps · 2 · h(0).
        let no_states = Mat::<f64>::zeros(2, 0);
        let d = fold_outputs(empty.as_ref(), no_states.as_ref(), &[], steps, |v| v + 1.0);
        assert_eq!(d, Ok(2.0 * steps as f64));
        assert!(
            a.is_ok() && b.is_ok() && c.is_ok(),
            "steps = {steps}: panicked"
        );
    }
}

/// Σₖ f(x(k)) with x(k) carried in double-double (≈ 106-bit) arithmetic and
/// the sum compensated: the reference against which both loops' rounding is
/// measured. f sees x(k) rounded to f64.
fn fold_reference(
    phi: MatRef<'_, f64>,
    x0: &[f64],
    steps: usize,
    f: impl Fn(&[f64]) -> f64,
) -> f64 {
    fn two_sum(a: f64, b: f64) -> (f64, f64) {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    }
    fn two_prod(a: f64, b: f64) -> (f64, f64) {
        let p = a * b;
        (p, a.mul_add(b, -p))
    }
    let n = x0.len();
    let mut hi = x0.to_vec();
    let mut lo = vec![0.0; n];
    let mut rounded = vec![0.0; n];
    let (mut acc, mut comp) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        for i in 0..n {
            rounded[i] = hi[i] + lo[i];
        }
        let (s, e) = two_sum(acc, f(&rounded));
        acc = s;
        comp += e;
        let mut nhi = vec![0.0; n];
        let mut nlo = vec![0.0; n];
        for i in 0..n {
            let (mut s_hi, mut s_lo) = (0.0f64, 0.0f64);
            for j in 0..n {
                let (p, pe) = two_prod(phi[(i, j)], hi[j]);
                let (t, te) = two_sum(s_hi, p);
                s_hi = t;
                s_lo += te + pe + phi[(i, j)] * lo[j];
            }
            let (h, l) = two_sum(s_hi, s_lo);
            nhi[i] = h;
            nlo[i] = l;
        }
        hi = nhi;
        lo = nlo;
    }
    acc + comp
}
