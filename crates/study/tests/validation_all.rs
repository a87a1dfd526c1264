//! `validation.modes: "all"`: every mode of an FE model (up to
//! `MAX_ALL_MODES` = 2 000 DOFs) as the validation model.
//!
//! * on a 24-DOF chain read as an `fe_model`, the validated ρ, J and
//!   residual share of every placement against an independent dense
//!   reference in physical coordinates (the controller's loop on [q; q̇],
//!   the ZOH of the whole 48-state model, the controller reading
//!   η = Φ_rᵀ M q), full state and with a Kalman filter, and `"all"`
//!   against the explicit count;
//! * on a 1 500-DOF chain, `"all"` against `{"modes": 1500}` and ρ against
//!   max(ρ of the kept loop, e^{−ζ ω₅ dt}) with ω₅ the chain's analytic
//!   frequency;
//!   with a filter (a 3 008-state loop, ρ from the certified structured
//!   spectrum) the same against the explicit count;
//! * a filter on all modes of a 500-DOF chain (1 008 states) against the
//!   dense physical reference;
//! * the bench's 2 000-DOF chain with a filter (4 012 states): certified
//!   although one root far inside the unit circle is ill-conditioned;
//! * the limits: 2 001 DOFs (`validation.modes`) and a controlled model of
//!   1 001 modes (`plant.fe_model.modes`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use faer::Mat;
use quell_study::Study;
use serde_json::{json, Value};

const SPRING: f64 = 1000.0;
const MASS: f64 = 2.0;
const ZETA: f64 = 0.01;
const DT: f64 = 1e-3;

/// M, K of a chain of n equal masses between walls and F of point forces
/// at `at` (1-based DOFs), written as Matrix Market files in `dir`.
fn write_chain(dir: &Path, n: usize, at: &[usize]) {
    let m = Mat::from_fn(n, n, |i, j| if i == j { MASS } else { 0.0 });
    let k = Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2.0 * SPRING,
        1 => -SPRING,
        _ => 0.0,
    });
    let f = Mat::from_fn(n, at.len(), |i, j| f64::from(u8::from(i + 1 == at[j])));
    quell_mtx::write_coordinate(&dir.join("M.mtx"), m.as_ref(), true).unwrap();
    quell_mtx::write_coordinate(&dir.join("K.mtx"), k.as_ref(), true).unwrap();
    quell_mtx::write_array(&dir.join("F.mtx"), f.as_ref()).unwrap();
}

fn config(modes: usize, validation: Value, load_at: usize, horizon: f64) -> Value {
    json!({
        "plant": {"fe_model": {
            "mass": "M.mtx", "stiffness": "K.mtx", "influence": "F.mtx",
            "damping_ratio": ZETA, "modes": modes
        }},
        "actuators": {"candidates": "all", "count": 1},
        "control": {"dt": DT, "q": 1, "r": 1e-4},
        "simulation": {"horizon": horizon, "initial_state": {"static_load": {"node": load_at, "force": 1.0}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
        "validation": {"modes": validation},
        "rank_by": "nominal"
    })
}

fn with_filter(mut v: Value) -> Value {
    v["sensors"] = json!({"collocated": "displacement"});
    v["estimator"] =
        json!({"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": 1e-3});
    v
}

fn study(v: &Value, dir: &Path) -> Study {
    Study::from_json_in(&v.to_string(), dir).unwrap()
}

/// The error (path, message) of a config that must be refused.
fn refused(v: &Value, dir: &Path) -> (String, String) {
    match Study::from_json_in(&v.to_string(), dir) {
        Ok(_) => panic!("accepted: {v}"),
        Err(e) => (e.path, e.message),
    }
}

/// ρ, J and the residual share of the controller replayed in physical
/// coordinates: z = [q; q̇] (and x̂), dense.
struct Reference {
    rho: f64,
    cost: f64,
    share: f64,
}

fn reference(s: &Study, n: usize, at: &[usize], location: usize, load_at: usize) -> Reference {
    let d = s.design(&[location]).unwrap();
    let model = s.model();
    // Φ_r on every DOF (the outputs are every DOF), as the study signed them.
    let phi_r = model.mode_displacements.clone();
    let r = phi_r.ncols();
    let m = Mat::from_fn(n, n, |i, j| if i == j { MASS } else { 0.0 });
    let k = Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2.0 * SPRING,
        1 => -SPRING,
        _ => 0.0,
    });
    // Modal damping in physical coordinates: C = M Φ (2ζΩ) Φᵀ M.
    let all = quell_linalg::eigh_generalized(k.as_ref(), m.as_ref(), n).unwrap();
    let mphi = &m * &all.vectors;
    let two_zeta_omega = Mat::from_fn(n, n, |i, j| {
        if i == j {
            2.0 * ZETA * all.values[i].sqrt()
        } else {
            0.0
        }
    });
    let c = &mphi * &two_zeta_omega * mphi.transpose();
    let a_c = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -k[(i - n, j)] / MASS,
        (false, false) => -c[(i - n, j - n)] / MASS,
    });
    let f = at[location - 1] - 1;
    let b_c = Mat::from_fn(2 * n, 1, |i, _| f64::from(u8::from(i == n + f)) / MASS);
    let (a_d, b_d) = quell_linalg::zoh(a_c.as_ref(), b_c.as_ref(), DT).unwrap();
    // The controller reads [η; η̇] = blkdiag(Φ_rᵀM, Φ_rᵀM) [q; q̇].
    let proj = phi_r.transpose() * &m;
    let read = Mat::from_fn(2 * r, 2 * n, |i, j| match (i < r, j < n) {
        (true, true) => proj[(i, j)],
        (false, false) => proj[(i - r, j - n)],
        _ => 0.0,
    });
    let gain = &d.lqr.k * &read;
    let (phi, states) = match &d.lqg {
        None => (&a_d - &b_d * &gain, 2 * n),
        Some(l) => {
            // Sensor y = f_ℓᵀ q; the filter keeps its nominal loop.
            let sensor = Mat::from_fn(1, 2 * n, |_, j| f64::from(u8::from(j == f)));
            let lc = &l.kalman.l * &sensor;
            let bk = &b_d * &d.lqr.k;
            let total = 2 * n + 2 * r;
            let phi = Mat::from_fn(total, total, |i, j| match (i < 2 * n, j < 2 * n) {
                (true, true) => a_d[(i, j)],
                (true, false) => -bk[(i, j - 2 * n)],
                (false, true) => lc[(i - 2 * n, j)],
                (false, false) => l.closed_loop[(i - 2 * n + 2 * r, j - 2 * n + 2 * r)],
            });
            (phi, total)
        }
    };
    let rho = quell_linalg::spectral_radius("reference", phi.as_ref()).unwrap();
    // x(0): the static deflection K⁻¹ e_load, at rest.
    let mut rhs = Mat::<f64>::zeros(n, 1);
    rhs[(load_at - 1, 0)] = 1.0;
    let q0 = faer::linalg::solvers::Solve::solve(&k.as_ref().llt(faer::Side::Lower).unwrap(), &rhs);
    let mut z: Vec<f64> = (0..states)
        .map(|i| if i < n { q0[(i, 0)] } else { 0.0 })
        .collect();
    let (mut cost, mut kept_sum, mut added_sum) = (0.0, 0.0, 0.0);
    let kept_map = &phi_r * &proj; // Φ_r Φ_rᵀ M: the kept modes' part of q
    for _ in 0..s.samples() {
        let q = Mat::from_fn(n, 1, |i, _| z[i]);
        let kept = &kept_map * &q;
        for i in 0..n {
            cost += z[i].abs();
            kept_sum += kept[(i, 0)].abs();
            added_sum += (z[i] - kept[(i, 0)]).abs();
        }
        z = (0..states)
            .map(|i| (0..states).map(|j| phi[(i, j)] * z[j]).sum())
            .collect();
    }
    Reference {
        rho,
        cost,
        share: added_sum / (kept_sum + added_sum),
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn all_modes_of_a_small_fe_model_match_the_dense_physical_loop() {
    let (n, at, load_at) = (24, [3, 8, 14, 20], 7);
    let dir = tempfile::tempdir().unwrap();
    write_chain(dir.path(), n, &at);
    // Full state, and filters of two noise levels: observation spillover
    // destabilises some of the faster filters' loops.
    let (mut stable, mut unstable) = (0, 0);
    for noise in [None, Some(1e-3), Some(1e-1)] {
        let mut all = config(3, json!("all"), load_at, 0.5);
        if let Some(sigma) = noise {
            all = with_filter(all);
            all["estimator"]["measurement_noise_std"] = json!(sigma);
        }
        let mut explicit = all.clone();
        explicit["validation"]["modes"] = json!(n);
        let (s_all, s_count) = (study(&all, dir.path()), study(&explicit, dir.path()));
        for location in 1..=at.len() {
            let got = s_all.design(&[location]).unwrap().validation.unwrap();
            let same = s_count.design(&[location]).unwrap().validation.unwrap();
            assert_eq!(got, same, "\"all\" is the explicit count");
            let want = reference(&s_all, n, &at, location, load_at);
            let case = format!("σ_v {noise:?}, location {location}: {got:?}");
            assert!(
                (got.spectral_radius - want.rho).abs() < 1e-12,
                "{case} vs ρ {}",
                want.rho
            );
            assert_eq!(got.stable, want.rho < 1.0, "{case}");
            if noise.is_some() {
                *(if got.stable {
                    &mut stable
                } else {
                    &mut unstable
                }) += 1;
            }
            if !got.stable {
                assert!(got.cost.is_none() && got.residual_share.is_none(), "{case}");
                continue;
            }
            assert!(
                rel(got.cost.unwrap(), want.cost) < 1e-9,
                "{case} vs J {}",
                want.cost
            );
            let share = got.residual_share.unwrap();
            assert!(
                (share - want.share).abs() < 1e-9,
                "{case} vs share {}",
                want.share
            );
            assert!(share > 1e-6, "{case}: the added modes respond");
        }
    }
    assert!(
        stable > 0 && unstable > 0,
        "{stable} stable, {unstable} unstable LQG loops"
    );
}

#[test]
fn all_modes_of_a_1500_dof_fe_model_are_the_explicit_count() {
    let (n, at, load_at) = (1500, [200, 700, 1100], 400);
    let dir = tempfile::tempdir().unwrap();
    write_chain(dir.path(), n, &at);
    let mut all = config(4, json!("all"), load_at, 0.2);
    all["plant"]["fe_model"]["displacement_dofs"] = json!([100, 400, 750, 1200, 1400]);
    let mut explicit = all.clone();
    explicit["validation"]["modes"] = json!(n);
    let (s_all, s_count) = (study(&all, dir.path()), study(&explicit, dir.path()));
    // ω₅ of the chain: 2√(k/m) sin(5π / (2(n + 1))), the slowest added mode.
    let omega5 =
        2.0 * (SPRING / MASS).sqrt() * (5.0 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin();
    let added = (-ZETA * omega5 * DT).exp();
    for location in 1..=at.len() {
        let d = s_all.design(&[location]).unwrap();
        let got = d.validation.unwrap();
        assert_eq!(
            got,
            s_count.design(&[location]).unwrap().validation.unwrap()
        );
        // Full state: block triangular, ρ = max(kept loop, added modes).
        let want = d.lqr.spectral_radius.max(added);
        assert!(
            (got.spectral_radius - want).abs() < 1e-12,
            "{got:?} vs {want}"
        );
        assert!(got.stable && got.residual_share.unwrap() > 0.0, "{got:?}");
        assert!(
            rel(got.cost.unwrap(), d.nominal_cost) < 0.5,
            "{got:?} vs {}",
            d.nominal_cost
        );
    }
    // With a filter: a 3 008-state loop, past the dense eigensolve's
    // MAX_DENSE_STATES, its ρ certified by the structured spectrum.
    let lqg = study(&with_filter(all.clone()), dir.path());
    let mut explicit = with_filter(all);
    explicit["validation"]["modes"] = json!(n);
    let lqg_count = study(&explicit, dir.path());
    for location in [1, 3] {
        let d = lqg.design(&[location]).unwrap();
        let got = d.validation.unwrap();
        assert_eq!(
            got,
            lqg_count.design(&[location]).unwrap().validation.unwrap()
        );
        // Observation spillover through 1 496 added modes: this filter's
        // loop at location 1 is (just) unstable, ρ ≈ 1 + 2.6e-5, certified
        // (its error bound is below 1e-9, or the study would have refused).
        assert!(got.spectral_radius.is_finite(), "{got:?}");
        assert_eq!(got.stable, got.spectral_radius < 1.0, "{got:?}");
        assert_eq!(got.cost.is_some(), got.stable, "{got:?}");
    }
}

/// A filter validated on every mode of a 500-DOF chain (a 1 008-state
/// loop, small enough for the dense eigensolve): the certified structured
/// ρ and the coupled simulation against the dense physical-coordinate
/// reference (faer's eigenvalues of the whole loop, the loop simulated on
/// [q; q̇; x̂]).
#[test]
fn a_filter_on_all_modes_of_a_500_dof_fe_model_matches_the_dense_loop() {
    let (n, at, load_at) = (500, [60, 240, 410], 170);
    let dir = tempfile::tempdir().unwrap();
    write_chain(dir.path(), n, &at);
    let all = with_filter(config(4, json!("all"), load_at, 0.2));
    let s = study(&all, dir.path());
    for location in 1..=at.len() {
        let got = s.design(&[location]).unwrap().validation.unwrap();
        let want = reference(&s, n, &at, location, load_at);
        let case = format!("location {location}: {got:?}");
        assert!(
            rel(got.spectral_radius, want.rho) < 1e-10,
            "{case} vs ρ {}",
            want.rho
        );
        assert_eq!(got.stable, want.rho < 1.0, "{case}");
        if got.stable {
            assert!(
                rel(got.cost.unwrap(), want.cost) < 1e-9,
                "{case} vs J {}",
                want.cost
            );
            assert!(
                (got.residual_share.unwrap() - want.share).abs() < 1e-9,
                "{case} vs share {}",
                want.share
            );
        }
    }
}

/// The bench's 2 000-DOF chain (unit masses, springs 1e7 N/m, 40 point
/// forces) with a filter on every mode: a 4 012-state loop one of whose
/// roots (|λ| ≈ 0.995, κ ~ 1e3 on ‖A‖_F = 1.7e5) has a disk of ~4e-6,
/// wider than `quell_sim::ACCURACY`. Far from ρ it leaves ρ's enclosure
/// tight, so the loop is certified (it was refused while every root's disk
/// had to be within ACCURACY), the same as with the explicit count.
#[test]
fn a_filter_on_all_modes_of_the_2000_dof_bench_chain_is_certified() {
    let n = 2000;
    let dir = tempfile::tempdir().unwrap();
    let at: Vec<usize> = (0..40).map(|j| (2 * j + 1) * n / 80 + 1).collect();
    let m = Mat::from_fn(n, n, |i, j| f64::from(u8::from(i == j)));
    let k = Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2e7,
        1 => -1e7,
        _ => 0.0,
    });
    let f = Mat::from_fn(n, at.len(), |i, j| f64::from(u8::from(i + 1 == at[j])));
    quell_mtx::write_coordinate(&dir.path().join("M.mtx"), m.as_ref(), true).unwrap();
    quell_mtx::write_coordinate(&dir.path().join("K.mtx"), k.as_ref(), true).unwrap();
    quell_mtx::write_array(&dir.path().join("F.mtx"), f.as_ref()).unwrap();
    let outputs: Vec<usize> = (1..=10).map(|i| i * n / 11).collect();
    let bench = |validation: Value| {
        with_filter(json!({
            "plant": {"fe_model": {
                "mass": "M.mtx", "stiffness": "K.mtx", "influence": "F.mtx",
                "damping_ratio": 0.01, "modes": 6, "displacement_dofs": outputs
            }},
            "actuators": {"candidates": "all", "count": 2},
            "control": {"dt": 2e-4, "q": "energy", "r": 1e-6},
            "simulation": {"horizon": 0.2,
                           "initial_state": {"static_load": {"node": n / 3, "force": 1.0}}},
            "criterion": "sum_abs_displacement",
            "search": {"strategy": "exhaustive"},
            "validation": {"modes": validation},
            "rank_by": "nominal"
        }))
    };
    let got = study(&bench(json!("all")), dir.path())
        .design(&[1, 3])
        .unwrap_or_else(|e| panic!("{e}"))
        .validation
        .unwrap();
    assert!(got.spectral_radius.is_finite(), "{got:?}");
    assert_eq!(got.stable, got.spectral_radius < 1.0, "{got:?}");
    assert_eq!(got.cost.is_some(), got.stable, "{got:?}");
    let explicit = study(&bench(json!(n)), dir.path()).design(&[1, 3]).unwrap();
    assert_eq!(got, explicit.validation.unwrap());
}

#[test]
fn the_limits_name_their_json_path() {
    let dir = tempfile::tempdir().unwrap();
    write_chain(dir.path(), 2001, &[10, 1000]);
    let (path, message) = refused(&config(4, json!("all"), 500, 0.05), dir.path());
    assert_eq!(path, "validation.modes", "{message}");
    assert!(
        message.contains("2000") && message.contains("2001"),
        "{message}"
    );
    // The controlled model keeps MAX_DOF = 1 000 modes, even all of them.
    let dir = tempfile::tempdir().unwrap();
    write_chain(dir.path(), 1001, &[10, 500]);
    let mut v = config(1001, json!(4), 500, 0.05);
    v.as_object_mut().unwrap().remove("validation");
    v.as_object_mut().unwrap().remove("rank_by");
    let (path, message) = refused(&v, dir.path());
    assert_eq!(path, "plant.fe_model.modes", "{message}");
    assert!(message.contains("1 … 1000"), "{message}");
}
