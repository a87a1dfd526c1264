//! Properties of `dare` / `dlqr` on random systems.
//!
//! A stabilising solution of the DARE is characterised by three facts, and
//! each is recomputed here from the returned P and K (the `residual` and
//! `spectral_radius` fields are not trusted):
//!
//! 1. the residual AᵀPA − P − AᵀPB(R + BᵀPB)⁻¹BᵀPA + Q vanishes relative
//!    to the terms it cancels: ‖·‖_F ≤ 1e-9 · (‖Q‖ + ‖P‖ + ‖AᵀPA‖ +
//!    ‖AᵀPB K‖) (Frobenius norms). Relative to ‖P‖ alone the bound cannot
//!    hold for a strongly non-normal A: forming AᵀPA rounds by ε‖A‖²‖P‖, and
//!    one seeded 19-state case (‖A‖ = 139, ‖P‖ = 4.7e11) ends at 1.5e-9·‖P‖
//!    on AMD EPYC (AVX2 kernels) while it passed 1e-9·‖P‖ with AVX-512;
//! 2. P is symmetric positive semidefinite (to rounding);
//! 3. ρ(A − BK) < 1 with K = (R + BᵀPB)⁻¹BᵀPA.
//!
//! The stabilising solution is the only solution with ρ(A − BK) < 1, so the
//! three together certify that the answer is *the* answer.
//!
//! Two kinds of property:
//!
//! * **soundness** (always on): whatever `dlqr` returns passes (2), (3) and
//!   (1) at its own `residual_tolerance`; on a system that is not
//!   stabilisable (an unstable mode B cannot reach) it returns a typed
//!   error, never a gain.
//! * **completeness and accuracy** (the full spec): on every stabilisable
//!   system `dlqr` succeeds with residual ≤ 1e-9 (relative to the terms,
//!   as in 1). One Newton step on the
//!   SDA's P reaches ≤ 1e-11 on every case we found (see
//!   `newton_refinement_reaches_the_bound`), so the bound is attainable in
//!   double precision; `dare` now takes such Newton steps itself whenever
//!   the SDA residual exceeds 1e-12.
//!
//! The systems are built from a seed inside the test (ChaCha8), so proptest
//! shrinks the size, the kind and the scaling, and the seed reproduces the
//! rest. `PROPTEST_CASES` overrides the case counts.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use proptest::prelude::*;
use proptest::strategy::Strategy;
use quell_lqr::{dare, dlqr, DareOptions, LqrError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Relative residual bound of property 1.
const RESIDUAL_TOL: f64 = 1e-9;

fn uniform(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |_, _| rng.random_range(-1.0..1.0))
}

fn inverse(a: MatRef<'_, f64>) -> Mat<f64> {
    a.partial_piv_lu()
        .solve(Mat::<f64>::identity(a.nrows(), a.nrows()))
}

fn fro(a: MatRef<'_, f64>) -> f64 {
    a.norm_l2()
}

/// Block-diagonal real matrix with eigenvalues r·e^{±iθ} (2×2 rotation blocks)
/// and real ones, moduli drawn from `moduli`; `n` states.
fn spectrum_blocks(rng: &mut ChaCha8Rng, n: usize, moduli: (f64, f64)) -> Mat<f64> {
    let mut d = Mat::<f64>::zeros(n, n);
    let mut i = 0;
    while i < n {
        let r = rng.random_range(moduli.0..=moduli.1);
        if i + 1 < n && rng.random_bool(0.7) {
            let theta = rng.random_range(0.01..std::f64::consts::PI - 0.01);
            let (s, c) = theta.sin_cos();
            d[(i, i)] = r * c;
            d[(i, i + 1)] = -r * s;
            d[(i + 1, i)] = r * s;
            d[(i + 1, i + 1)] = r * c;
            i += 2;
        } else {
            d[(i, i)] = if rng.random_bool(0.5) { r } else { -r };
            i += 1;
        }
    }
    d
}

/// A random similarity: near-orthogonal-ish (I + small) or a dense random matrix.
fn similarity(rng: &mut ChaCha8Rng, n: usize, dense: bool) -> Mat<f64> {
    let u = uniform(rng, n, n);
    if dense {
        // Shift by I to keep it comfortably invertible.
        &u + Mat::<f64>::identity(n, n) * faer::Scale(1.0)
    } else {
        Mat::<f64>::identity(n, n) + &u * faer::Scale(0.4 / (n as f64).sqrt())
    }
}

/// A random SPD m×m matrix scaled by 10^e, e uniform in `exponent`.
fn spd(rng: &mut ChaCha8Rng, m: usize, exponent: (f64, f64)) -> Mat<f64> {
    let scale = if exponent.0 < exponent.1 {
        10f64.powf(rng.random_range(exponent.0..exponent.1))
    } else {
        10f64.powf(exponent.0)
    };
    let l = uniform(rng, m, m);
    let mut r = &l * l.transpose() + Mat::<f64>::identity(m, m) * faer::Scale(0.1);
    quell_linalg::symmetrise_in_place(r.as_mut());
    r * faer::Scale(scale)
}

/// A test problem: (A, B, Q, R).
#[derive(Debug, Clone)]
struct Problem {
    a: Mat<f64>,
    b: Mat<f64>,
    q: Mat<f64>,
    r: Mat<f64>,
}

/// How the random stabilisable system is made.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// A = V diag(λ) V⁻¹, |λ| ∈ [0.9, 1.05], V close to I.
    Spectrum,
    /// The same with a dense random V (more non-normal).
    SpectrumDense,
    /// ZOH of a lightly damped spring–mass chain between walls.
    Chain,
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        Just(Kind::Spectrum),
        Just(Kind::SpectrumDense),
        Just(Kind::Chain)
    ]
}

/// The chain's ZOH pair: `masses` masses, actuators on `m` distinct random elements.
fn chain_pair(rng: &mut ChaCha8Rng, masses: usize, m: usize) -> (Mat<f64>, Mat<f64>) {
    let k0 = 10f64.powf(rng.random_range(0.0..4.0));
    let chain = quell_plant::Chain {
        masses: (0..masses).map(|_| rng.random_range(0.5..2.0)).collect(),
        stiffness: (0..=masses)
            .map(|_| k0 * rng.random_range(0.5..2.0))
            .collect(),
        // ζ ≈ c / (2√(km)) between 1e-5 and 1e-2: lightly damped.
        damping: (0..=masses)
            .map(|_| 2.0 * k0.sqrt() * 10f64.powf(rng.random_range(-5.0..-2.0)))
            .collect(),
    };
    let system = chain.build().unwrap();
    let mut locations: Vec<usize> = (1..=masses + 1).collect();
    // Partial Fisher–Yates for m distinct locations.
    for i in 0..m {
        let j = rng.random_range(i..locations.len());
        locations.swap(i, j);
    }
    let ss = system.state_space(&locations[..m]).unwrap();
    // dt so that the fastest mode is sampled ≥ 10 times per period, at least.
    let dt = 10f64.powf(rng.random_range(-3.5..-2.0)) / k0.sqrt().max(1.0) * 10.0;
    quell_linalg::zoh(ss.a.as_ref(), ss.b.as_ref(), dt).unwrap()
}

/// A random stabilisable problem with n states (n even for chains) and m inputs.
///
/// `state_scale` = log₁₀ of the spread of D in D A D⁻¹, D B (0 = unscaled);
/// `input_scale` = log₁₀ of the factor applied to B.
fn stabilisable(
    seed: u64,
    kind: Kind,
    n: usize,
    m: usize,
    state_scale: f64,
    input_scale: f64,
) -> Problem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (a, b) = match kind {
        Kind::Spectrum | Kind::SpectrumDense => {
            let lam = spectrum_blocks(&mut rng, n, (0.9, 1.05));
            let v = similarity(&mut rng, n, matches!(kind, Kind::SpectrumDense));
            let a = &v * &lam * inverse(v.as_ref());
            let b = uniform(&mut rng, n, m);
            (a, b)
        }
        Kind::Chain => {
            let masses = (n / 2).max(1);
            chain_pair(&mut rng, masses, m.min(masses + 1))
        }
    };
    let n = a.nrows();
    let m = b.ncols();
    // Diagonal state scaling x̃ = D x: Ã = D A D⁻¹, B̃ = D B.
    let d: Vec<f64> = (0..n)
        .map(|_| 10f64.powf(state_scale * rng.random_range(-0.5..0.5)))
        .collect();
    let a = Mat::from_fn(n, n, |i, j| d[i] * a[(i, j)] / d[j]);
    let bs = 10f64.powf(input_scale);
    let b = Mat::from_fn(n, m, |i, j| d[i] * b[(i, j)] * bs);
    let q = match rng.random_range(0..3) {
        0 => Mat::<f64>::identity(n, n),
        1 => spd(&mut rng, n, (-2.0, 2.0)),
        _ => Mat::from_fn(n, n, |i, j| {
            if i == j {
                10f64.powf((i % 3) as f64 - 1.0)
            } else {
                0.0
            }
        }),
    };
    let r = spd(&mut rng, m, (-3.0, 2.0));
    Problem { a, b, q, r }
}

/// What this test computes itself from P.
#[derive(Debug)]
struct Check {
    residual: f64,
    min_eig_rel: f64,
    asymmetry: f64,
    rho: f64,
    /// ‖K − K_ours‖_F over its rounding-error scale (see `check`), in units of 1.
    gain_mismatch: f64,
    /// See [`rho_sensitivity`].
    rho_sensitivity: f64,
}

fn check(p: &Problem, sol_p: MatRef<'_, f64>, k: MatRef<'_, f64>) -> Check {
    let (a, b, q, r) = (p.a.as_ref(), p.b.as_ref(), p.q.as_ref(), p.r.as_ref());
    let pa = sol_p * a;
    let pb = sol_p * b;
    let s = r + b.transpose() * &pb;
    let bt_pa = b.transpose() * &pa;
    let s_lu = s.partial_piv_lu();
    let k_ours = s_lu.solve(&bt_pa);
    let at_pa = a.transpose() * &pa;
    let at_pb_k = (a.transpose() * &pb) * &k_ours;
    let res = &at_pa - sol_p - &at_pb_k + q;
    let p_norm = fro(sol_p).max(f64::MIN_POSITIVE);
    // The residual is measured against the size of the terms it cancels:
    // with a non-normal A, ‖AᵀPA‖ can exceed ‖P‖ by ‖A‖², and rounding in
    // forming AᵀPA alone is ε‖A‖²‖P‖.
    let terms =
        (fro(q) + p_norm + fro(at_pa.as_ref()) + fro(at_pb_k.as_ref())).max(f64::MIN_POSITIVE);
    let eig = sol_p
        .self_adjoint_eigenvalues(Side::Lower)
        .unwrap()
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    let asym = fro((sol_p - sol_p.transpose()).as_ref()) / p_norm;
    let cl = a - b * k;
    let rho = faer_rho(cl.as_ref());
    let s_eig = s.self_adjoint_eigenvalues(Side::Lower).unwrap();
    let s_min = s_eig.iter().copied().fold(f64::INFINITY, f64::min);
    let s_cond = s_eig.iter().copied().fold(0.0, f64::max) / s_min;
    // First-order bound on the rounding error of K = S⁻¹BᵀPA: forming BᵀPA
    // costs ~eps‖B‖‖P‖‖A‖, amplified by ‖S⁻¹‖; solving with S costs eps·cond(S)‖K‖.
    let gain_scale = fro(b) * fro(sol_p) * fro(a) / s_min + s_cond * fro(k_ours.as_ref());
    let gain_mismatch = fro((k - &k_ours).as_ref()) / gain_scale.max(f64::MIN_POSITIVE);
    Check {
        residual: fro(res.as_ref()) / terms,
        min_eig_rel: eig / p_norm,
        asymmetry: asym,
        rho,
        gain_mismatch,
        rho_sensitivity: rho_sensitivity(cl.as_ref(), rho),
    }
}

fn faer_rho(m: MatRef<'_, f64>) -> f64 {
    m.eigenvalues()
        .unwrap()
        .iter()
        .map(|z| z.re.hypot(z.im))
        .fold(0.0, f64::max)
}

/// How far ρ moves under perturbations of rounding size, ‖E‖_F = ε‖M‖_F
/// (the backward error of any stable eigen solver): the scale on which two
/// correct solvers may disagree. Near-defective closed loops move by
/// ~√(ε‖M‖), well-conditioned ones by ~ε‖M‖.
fn rho_sensitivity(m: MatRef<'_, f64>, rho: f64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = m.nrows();
    (0..4)
        .map(|_| {
            let e = uniform(&mut rng, n, n);
            let scale = f64::EPSILON * fro(m) / fro(e.as_ref());
            (faer_rho((m + e * scale).as_ref()) - rho).abs()
        })
        .fold(0.0, f64::max)
}

fn assert_certified(p: &Problem) -> Check {
    let sol = dlqr(
        p.a.as_ref(),
        p.b.as_ref(),
        p.q.as_ref(),
        p.r.as_ref(),
        &DareOptions::default(),
    );
    let sol = match sol {
        Ok(s) => s,
        Err(e) => panic!("stabilisable system rejected: {e}\n{p:?}"),
    };
    let c = check(p, sol.p.as_ref(), sol.k.as_ref());
    assert!(
        c.residual <= RESIDUAL_TOL,
        "residual {:e} > {RESIDUAL_TOL:e}: {c:?}",
        c.residual
    );
    assert_solution(&c, p.a.nrows());
    // The returned ρ agrees with faer's to rounding, measured on the scale
    // on which ρ of this closed loop moves under rounding-size perturbations
    // (both solvers are backward stable; some of these closed loops are
    // near-defective, where ρ moves by ~1e-8 and a fixed 1e-12 would only
    // hold by luck).
    assert!(
        (sol.spectral_radius - c.rho).abs() <= 1e-13 + 100.0 * c.rho_sensitivity,
        "ρ {} vs {}: {c:?}",
        sol.spectral_radius,
        c.rho
    );
    c
}

/// What every returned solution must be beyond its residual: P symmetric
/// and PSD, A − BK stable, K the gain of P.
fn assert_solution(c: &Check, states: usize) {
    let n = states as f64;
    assert!(c.asymmetry <= 1e-14, "P asymmetric: {c:?}");
    assert!(c.min_eig_rel >= -1e3 * n * f64::EPSILON, "P not PSD: {c:?}");
    assert!(c.rho < 1.0, "closed loop unstable: {c:?}");
    assert!(
        c.gain_mismatch <= 64.0 * n * f64::EPSILON,
        "K ≠ (R + BᵀPB)⁻¹BᵀPA: {c:?}"
    );
}

/// Runs `property` on `cases` values of `strategy` with shrinking (a plain
/// proptest runner, so that the worst values can be printed at the end).
fn run<S: Strategy>(
    name: &str,
    default_cases: u32,
    strategy: S,
    property: impl Fn(S::Value) -> Option<Check>,
) where
    S::Value: std::fmt::Debug,
{
    // A fixed seed: CI runs the same cases every time.
    let mut runner = quell_test_support::runner(default_cases);
    let worst = std::cell::Cell::new((0.0f64, 0.0f64, 0usize));
    let result = runner.run(&strategy, |value| {
        if let Some(c) = property(value) {
            let (r, rho, k) = worst.get();
            worst.set((r.max(c.residual), rho.max(c.rho), k + 1));
        }
        Ok(())
    });
    let (r, rho, k) = worst.get();
    if k > 0 {
        eprintln!(
            "{name}: {k} certified, worst relative residual {r:.3e}, largest ρ(A − BK) {rho:.12}"
        );
    }
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

fn dims() -> impl Strategy<Value = (usize, usize)> {
    (1usize..=24, 1usize..=3)
}

/// Soundness: whatever `dlqr` returns for any stabilisable system, well or
/// badly scaled, is certified (residual at the solver's own tolerance).
fn assert_sound(p: &Problem) -> Option<Check> {
    let opts = DareOptions::default();
    let sol = dlqr(
        p.a.as_ref(),
        p.b.as_ref(),
        p.q.as_ref(),
        p.r.as_ref(),
        &opts,
    )
    .ok()?;
    let c = check(p, sol.p.as_ref(), sol.k.as_ref());
    // The solver computes the same residual in another order: allow rounding.
    assert!(
        c.residual <= opts.residual_tolerance * (1.0 + 1e-6) + 1e3 * f64::EPSILON,
        "returned residual {:e} > tolerance: {c:?}",
        c.residual
    );
    assert_solution(&c, p.a.nrows());
    Some(c)
}

#[test]
fn returned_gains_are_certified() {
    run(
        "soundness (all kinds, all scalings)",
        256,
        (dims(), kind(), any::<u64>(), 0.0f64..4.0, -3.0f64..3.0),
        |((n, m), kind, seed, ds, bs)| assert_sound(&stabilisable(seed, kind, n, m, ds, bs)),
    );
}

/// Lightly damped chains (ζ ∈ [1e-5, 1e-2], up to 12 masses, 3 actuators),
/// unscaled: the full spec, which holds today.
#[test]
fn chains_meet_the_full_spec() {
    run(
        "chains, well scaled",
        128,
        (dims(), any::<u64>()),
        |((n, m), seed)| {
            Some(assert_certified(&stabilisable(
                seed,
                Kind::Chain,
                n,
                m,
                0.0,
                0.0,
            )))
        },
    );
}

/// Well-scaled stabilisable systems of every kind: the full spec.
#[test]
fn stabilisable_well_scaled() {
    run(
        "well scaled",
        256,
        (dims(), kind(), any::<u64>()),
        |((n, m), kind, seed)| Some(assert_certified(&stabilisable(seed, kind, n, m, 0.0, 0.0))),
    );
}

/// Badly scaled: states spread over up to 10⁴ (D A D⁻¹, D B) and B scaled
/// by 10⁻³ … 10³: the full spec.
#[test]
fn stabilisable_badly_scaled() {
    run(
        "badly scaled",
        256,
        (dims(), kind(), any::<u64>(), 0.0f64..4.0, -3.0f64..3.0),
        |((n, m), kind, seed, ds, bs)| {
            Some(assert_certified(&stabilisable(seed, kind, n, m, ds, bs)))
        },
    );
}

/// A system with a mode B cannot reach: block-diagonal A = diag(A_u, A_s)
/// with B = [0; B_s], hidden by a random similarity T (A ← T A T⁻¹, B ← T B).
/// `moduli` is the range of |λ| of the unreachable block.
fn unreachable(
    seed: u64,
    nu: usize,
    ns: usize,
    m: usize,
    moduli: (f64, f64),
    q_definite: bool,
) -> Problem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let au = spectrum_blocks(&mut rng, nu, moduli);
    let as_ = spectrum_blocks(&mut rng, ns, (0.5, 1.2));
    let n = nu + ns;
    let a0 = Mat::from_fn(n, n, |i, j| match (i < nu, j < nu) {
        (true, true) => au[(i, j)],
        (false, false) => as_[(i - nu, j - nu)],
        _ => 0.0,
    });
    let bs = uniform(&mut rng, ns, m);
    let b0 = Mat::from_fn(n, m, |i, j| if i < nu { 0.0 } else { bs[(i - nu, j)] });
    let t = similarity(&mut rng, n, false);
    let a = &t * &a0 * inverse(t.as_ref());
    let b = &t * &b0;
    let q = if q_definite {
        spd(&mut rng, n, (0.0, 0.0))
    } else {
        // PSD, rank n − 1.
        let l = uniform(&mut rng, n, n.saturating_sub(1).max(1));
        let mut q = &l * l.transpose();
        quell_linalg::symmetrise_in_place(q.as_mut());
        q
    };
    let r = spd(&mut rng, m, (-2.0, 1.0));
    Problem { a, b, q, r }
}

fn assert_rejected(p: &Problem) {
    let opts = DareOptions::default();
    let (a, b, q, r) = (p.a.as_ref(), p.b.as_ref(), p.q.as_ref(), p.r.as_ref());
    match dlqr(a, b, q, r, &opts) {
        Ok(d) => {
            let c = check(p, d.p.as_ref(), d.k.as_ref());
            panic!(
                "a gain for a non-stabilisable system: ρ(A − BK) = {:.17}, ‖P‖_F = {:e}, \
                 residual (ours) {:e}, iterations {}\n{c:?}\n{p:?}",
                d.spectral_radius,
                fro(d.p.as_ref()),
                c.residual,
                d.iterations
            );
        }
        // Every failure on these systems is diagnosed by the Hautus test:
        // the unreached non-decaying eigenvalue is named.
        Err(e) => assert!(
            matches!(e, LqrError::NotStabilisable(ref u) if u.directions >= 1),
            "not diagnosed as unstabilisable: {e:?}"
        ),
    }
}

/// An unstable mode (|λ| ∈ [1.05, 2]) that B cannot reach: a typed error.
/// With Q ≻ 0 no PSD solution exists at all (a PSD solution would be a
/// Lyapunov function of A − BK), so `dare` itself must fail too.
#[test]
fn unstable_unreachable_mode_is_an_error() {
    run(
        "unstable unreachable",
        256,
        (
            1usize..=4,
            1usize..=20,
            1usize..=3,
            any::<u64>(),
            any::<bool>(),
        ),
        |(nu, ns, m, seed, q_definite)| {
            let p = unreachable(seed, nu, ns, m, (1.05, 2.0), q_definite);
            assert_rejected(&p);
            if q_definite {
                let e = dare(
                    p.a.as_ref(),
                    p.b.as_ref(),
                    p.q.as_ref(),
                    p.r.as_ref(),
                    &DareOptions::default(),
                );
                assert!(e.is_err(), "dare accepted: {:?}", e.map(|s| s.iterations));
            }
            None
        },
    );
}

/// Slightly unstable unreachable modes, |λ| ∈ [1.001, 1.05].
#[test]
fn weakly_unstable_unreachable_mode_is_an_error() {
    run(
        "weakly unstable unreachable",
        256,
        (1usize..=4, 1usize..=20, 1usize..=3, any::<u64>()),
        |(nu, ns, m, seed)| {
            assert_rejected(&unreachable(seed, nu, ns, m, (1.001, 1.05), true));
            None
        },
    );
}

/// An undamped mode (|λ| = 1 exactly, a rotation block) that B cannot
/// reach: not stabilisable, so a typed error, never a gain.
#[test]
fn unit_circle_unreachable_mode_is_an_error() {
    run(
        "unit-circle unreachable",
        256,
        (1usize..=20, 1usize..=3, any::<u64>()),
        |(ns, m, seed)| {
            assert_rejected(&unreachable(seed, 2, ns, m, (1.0, 1.0), true));
            None
        },
    );
}

/// The deterministic reproduction of the unit-circle bug: the undamped
/// symmetric two-mass chain with the actuator between the masses, whose
/// in-phase mode it cannot reach (see tests/infeasible_placements.rs).
#[test]
fn undamped_symmetric_chain_middle_actuator_is_an_error() {
    for (k, dt) in [(200.0, 1e-2), (400.0, 1e-3)] {
        let chain = quell_plant::Chain {
            masses: vec![1.0, 1.0],
            stiffness: vec![k, k, k],
            damping: vec![0.0; 3],
        };
        let ss = chain.build().unwrap().state_space(&[2]).unwrap();
        let (a, b) = quell_linalg::zoh(ss.a.as_ref(), ss.b.as_ref(), dt).unwrap();
        let p = Problem {
            a,
            b,
            q: Mat::<f64>::identity(4, 4),
            r: Mat::from_fn(1, 1, |_, _| 0.01),
        };
        assert_rejected(&p);
    }
}

/// The unreachable-mode test with its definite control, and the certificates
/// when the unstable block is instead reachable (same generator, B full).
#[test]
fn reachable_counterpart_is_certified() {
    for seed in 0..20u64 {
        let mut p = unreachable(seed, 2, 6, 2, (1.05, 2.0), true);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        p.b = uniform(&mut rng, 8, 2);
        assert_certified(&p);
    }
}

fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// The smallest cases the proptests found (shrunk by hand over n, m, seed).
fn known_inaccurate() -> Vec<(&'static str, Problem)> {
    vec![
        (
            // Two close unstable modes (1.040, 1.047), one input ×100: ‖P‖ ≈ 1e8,
            // SDA residual 2.7e-8 → rejected with LqrError::Residual.
            "n=2 (Spectrum, B×100, seed 65)",
            Problem {
                a: mat(&[
                    &[1.0402894520392356, -0.00031335884319582573],
                    &[0.0014331732231160513, 1.0473381353024622],
                ]),
                b: mat(&[&[-1.6546815923764946], &[40.66284269700291]]),
                q: mat(&[&[0.1, 0.0], &[0.0, 1.0]]),
                r: mat(&[&[4.872947381045058]]),
            },
        ),
        (
            // Well scaled, ‖P‖ ≈ 1e6: SDA residual 7e-9 (accepted, > 1e-9).
            "n=4 (Spectrum, seed 10)",
            Problem {
                a: mat(&[
                    &[
                        0.01783419630241868,
                        -1.0824348387327503,
                        -0.10074543934433293,
                        0.2174854807947541,
                    ],
                    &[
                        0.919862743087827,
                        -0.20433138752377233,
                        0.07275353614237673,
                        -0.11230258828187599,
                    ],
                    &[
                        0.027361457965296116,
                        0.36247510387566245,
                        1.0346450757892527,
                        -0.019895169265127376,
                    ],
                    &[
                        0.31913265185463807,
                        0.052638551637057523,
                        0.028160797694129516,
                        0.9662792957442772,
                    ],
                ]),
                b: mat(&[
                    &[0.47685952170043633],
                    &[-0.7197950944032097],
                    &[0.33499835672277634],
                    &[0.5696887749542721],
                ]),
                q: mat(&[
                    &[
                        13.00173475994276,
                        8.404987228949645,
                        -5.89896024294938,
                        -10.296496522874074,
                    ],
                    &[
                        8.404987228949645,
                        16.067131102968894,
                        -7.115914101980659,
                        -13.477057252734273,
                    ],
                    &[
                        -5.89896024294938,
                        -7.115914101980659,
                        11.453210275068107,
                        3.0452202725117563,
                    ],
                    &[
                        -10.296496522874074,
                        -13.477057252734273,
                        3.0452202725117563,
                        16.889360172131834,
                    ],
                ]),
                r: mat(&[&[0.0011152957665059812]]),
            },
        ),
    ]
}

/// The known inaccurate cases meet the full spec.
#[test]
fn known_inaccurate_cases_meet_the_spec() {
    for (name, p) in known_inaccurate() {
        eprintln!("{name}");
        assert_certified(&p);
    }
}

/// One Newton (Hewer) step P ← P + X, X − A_cᵀ X A_c = F(P), with the Stein
/// equation solved by Kronecker products (fine for the small n used here).
fn newton_step(p: &Problem, pk: MatRef<'_, f64>) -> Mat<f64> {
    let (a, b, q, r) = (p.a.as_ref(), p.b.as_ref(), p.q.as_ref(), p.r.as_ref());
    let n = a.nrows();
    let pa = pk * a;
    let pb = pk * b;
    let s = r + b.transpose() * &pb;
    let k = s.partial_piv_lu().solve(b.transpose() * &pa);
    let f = a.transpose() * &pa - pk - (a.transpose() * &pb) * &k + q;
    let ac = a - b * &k;
    let nn = n * n;
    // vec(AcᵀXAc) = (Acᵀ ⊗ Acᵀ) vec(X), column-major vec.
    let big = Mat::from_fn(nn, nn, |row, col| {
        let (i, j) = (row % n, row / n);
        let (k2, l) = (col % n, col / n);
        f64::from(u8::from(row == col)) - ac[(k2, i)] * ac[(l, j)]
    });
    let rhs = Mat::from_fn(nn, 1, |row, _| f[(row % n, row / n)]);
    let x = big.partial_piv_lu().solve(&rhs);
    let mut next = Mat::from_fn(n, n, |i, j| pk[(i, j)] + x[(i + j * n, 0)]);
    quell_linalg::symmetrise_in_place(next.as_mut());
    next
}

/// The 1e-9 bound is attainable: one Newton step on the SDA's P (obtained with
/// the residual check relaxed) brings every known case below 1e-11.
#[test]
fn newton_refinement_reaches_the_bound() {
    let loose = DareOptions {
        residual_tolerance: 1.0,
        ..DareOptions::default()
    };
    for (name, p) in known_inaccurate() {
        let sol = dare(
            p.a.as_ref(),
            p.b.as_ref(),
            p.q.as_ref(),
            p.r.as_ref(),
            &loose,
        )
        .unwrap();
        let refined = newton_step(&p, sol.p.as_ref());
        let s = p.r.as_ref() + p.b.transpose() * &refined * &p.b;
        let k = s.partial_piv_lu().solve(p.b.transpose() * &refined * &p.a);
        let before = check(&p, sol.p.as_ref(), sol.k.as_ref());
        let after = check(&p, refined.as_ref(), k.as_ref());
        eprintln!(
            "{name}: SDA residual {:.2e}, after one Newton step {:.2e}",
            before.residual, after.residual
        );
        assert!(after.residual <= 1e-11, "{name}: {after:?}");
        assert!(
            after.rho < 1.0 && after.min_eig_rel > 0.0,
            "{name}: {after:?}"
        );
    }
}
