//! Output feedback, spillover and robustness against their full-state,
//! nominal counterparts, on the 0.5 m cantilever of docs/examples:
//!
//! * `lqg/loop_24` vs `lqg/full_state_12`: one 10 000-step transient of the
//!   6-mode beam's LQG loop on [x; x̂] (24 states) and of its full-state
//!   loop (12 states), both by `quell_sim::output_stats` (displacements and
//!   inputs; target: within 4×);
//! * `lqg/estimator_design` vs `lqg/control_dare`: the certified dual DARE
//!   and L against the certified control DARE and K (target: no slower);
//! * `placement/*` on the 2-of-40 beam (6 modes, 1 000 steps, as the robust
//!   example): one placement's `Designer::evaluate` nominal, with 32
//!   sampled plants (a robust study is 780 of these plus the 32 ZOHs once;
//!   target: within 40×), and validated on 30 modes (target: within 10×);
//!   with a Kalman filter, nominal and validated on 30 modes;
//! * `placement/validated_all_2000` vs `placement/nominal_2000`: a 2 000-DOF
//!   chain of springs and masses read as an `fe_model` (written with quell's
//!   Matrix Market writer), 6 modes, 2 of 40 point forces, 1 000 steps,
//!   validated on every mode (`"all"`: 2·2 000 states, full state);
//!   `placement/validated_all_500_lqg` the same on a 500-DOF chain with
//!   collocated displacement sensors and a filter, validated on every mode
//!   (a 1 012-state loop), and `placement/validated_all_2000_lqg` on the
//!   2 000-DOF chain (4 012 states): ρ from `quell_sim::coupled_spectrum`,
//!   the certified structured spectrum.

#![allow(missing_docs, clippy::expect_used)]

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use quell::study::Study;
use serde_json::{json, Value};

fn beam(elements: usize, candidates: Value, count: usize, horizon: f64) -> Value {
    json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002, "youngs_modulus": 70e9,
            "density": 2700, "supports": "clamped-free", "elements": elements, "modes": 6,
            "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}
        }},
        "actuators": {"candidates": candidates, "count": count},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": horizon, "initial_state": {"static_load": {"node": elements, "force": 0.05}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
}

fn study(config: &Value) -> Study {
    Study::from_json(&config.to_string()).expect("valid bench config")
}

fn lqg(c: &mut Criterion) {
    let full = study(&beam(20, json!([7]), 1, 2.0));
    let mut with = beam(20, json!([7]), 1, 2.0);
    with["sensors"] = json!({"collocated": "displacement"});
    with["estimator"] =
        json!({"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": 1e-8});
    let lqg = study(&with);
    let d_full = full.design(&[7]).expect("design");
    let d_lqg = lqg.design(&[7]).expect("design");
    let l = d_lqg.lqg.as_ref().expect("an LQG design");
    let x0 = full.initial_state().to_vec();
    let samples = full.samples();
    assert_eq!(samples, 10_000);
    let c_full = d_full.discrete.c.clone();
    let n = c_full.ncols();
    let c_lqg = quell::linalg::Mat::from_fn(c_full.nrows(), 2 * n, |i, j| {
        if j < n {
            c_full[(i, j)]
        } else {
            0.0
        }
    });
    let mut z0 = x0.clone();
    z0.resize(2 * n, 0.0);
    let mut g = c.benchmark_group("lqg");
    g.bench_function("full_state_12", |b| {
        b.iter(|| {
            quell::sim::output_stats(
                black_box(d_full.lqr.closed_loop.as_ref()),
                &[c_full.as_ref(), d_full.lqr.k.as_ref()],
                &x0,
                samples,
            )
            .expect("sim")
        })
    });
    g.bench_function("loop_24", |b| {
        b.iter(|| {
            quell::sim::output_stats(
                black_box(l.closed_loop.as_ref()),
                &[c_lqg.as_ref(), l.gain.as_ref()],
                &z0,
                samples,
            )
            .expect("sim")
        })
    });
    // The same loop in error coordinates [x; e], e = x − x̂: block
    // triangular, e(0) = x(0), u = −K x̂ = −[K −K] [x; e].
    let bk = &d_full.discrete.b * &d_full.lqr.k;
    let fk = d_full.lqr.closed_loop.clone();
    let est = l.kalman.estimator.clone();
    let phi_e = quell::linalg::Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => fk[(i, j)],
        (true, false) => bk[(i, j - n)],
        (false, true) => 0.0,
        (false, false) => est[(i - n, j - n)],
    });
    let k = &d_full.lqr.k;
    let gain_e = quell::linalg::Mat::from_fn(k.nrows(), 2 * n, |i, j| {
        if j < n {
            k[(i, j)]
        } else {
            -k[(i, j - n)]
        }
    });
    let mut e0 = x0.clone();
    e0.extend_from_slice(&x0);
    g.bench_function("error_24", |b| {
        b.iter(|| {
            quell::sim::output_stats(
                black_box(phi_e.as_ref()),
                &[c_lqg.as_ref(), gain_e.as_ref()],
                &e0,
                samples,
            )
            .expect("sim")
        })
    });
    let a = d_full.discrete.a.clone();
    let bm = d_full.discrete.b.clone();
    let (q, r) = (full.validated().q.clone(), full.validated().r.clone());
    let control = quell::lqr::Weights::new(q.as_ref(), r.as_ref()).expect("weights");
    let sensors = l.sensors.clone();
    let w = l.noise_covariance.as_ref().submatrix(0, 0, n, n).to_owned();
    let v = quell::linalg::Mat::from_fn(1, 1, |_, _| 1e-16);
    let noise = quell::lqr::Weights::new(w.as_ref(), v.as_ref()).expect("noise");
    let options = quell::lqr::DareOptions::default();
    g.bench_function("control_dare", |b| {
        b.iter(|| {
            quell::lqr::dlqr_with(black_box(a.as_ref()), bm.as_ref(), &control, &options)
                .expect("dlqr")
        })
    });
    g.bench_function("estimator_design", |b| {
        b.iter(|| {
            quell::lqr::kalman_with(black_box(a.as_ref()), sensors.as_ref(), &noise, &options)
                .expect("kalman")
        })
    });
    g.finish();
}

fn placement(c: &mut Criterion) {
    let all = json!({"from": 1, "to": 40});
    let nominal = study(&beam(40, all.clone(), 2, 0.2));
    let mut robust = beam(40, all.clone(), 2, 0.2);
    robust["uncertainty"] = json!({"samples": 32, "seed": 1, "natural_frequency_std": 0.03,
                                   "damping_ratio_range": [0.005, 0.02], "actuator_gain_std": 0.05});
    robust["robust"] = json!("worst");
    let robust = study(&robust);
    let mut validated = beam(40, all.clone(), 2, 0.2);
    validated["validation"] = json!({"modes": 30});
    validated["rank_by"] = json!("nominal");
    let validated = study(&validated);
    // The same with collocated displacement sensors and a Kalman filter:
    // the validation loop then has 2·30 + 12 states, coupled both ways.
    let nominal_lqg = study(&with_filter(beam(40, all.clone(), 2, 0.2)));
    let mut validated_lqg = with_filter(beam(40, all, 2, 0.2));
    validated_lqg["validation"] = json!({"modes": 30});
    validated_lqg["rank_by"] = json!("nominal");
    let validated_lqg = study(&validated_lqg);
    let fe = fe_chain(2000, 40);
    let nominal_2000 = fe_study(&fe, 2000, None);
    let validated_all = fe_study(&fe, 2000, Some(json!("all")));
    let fe_500 = fe_chain(500, 40);
    let lqg_500 = with_filter(fe_study_config(500, Some(json!("all"))));
    let validated_all_500_lqg = Study::from_json_in(&lqg_500.to_string(), &fe_500).expect("valid");
    let lqg_2000 = with_filter(fe_study_config(2000, Some(json!("all"))));
    let validated_all_2000_lqg = Study::from_json_in(&lqg_2000.to_string(), &fe).expect("valid");
    let mut g = c.benchmark_group("placement");
    for (name, s) in [
        ("nominal", &nominal),
        ("robust_32", &robust),
        ("validated_30", &validated),
        ("nominal_lqg", &nominal_lqg),
        ("validated_30_lqg", &validated_lqg),
        ("nominal_2000", &nominal_2000),
        ("validated_all_2000", &validated_all),
        ("validated_all_500_lqg", &validated_all_500_lqg),
        ("validated_all_2000_lqg", &validated_all_2000_lqg),
    ] {
        let d = s.designer();
        g.bench_function(name, |b| {
            b.iter(|| d.evaluate(black_box(&[1, 3])).expect("feasible"))
        });
    }
    g.finish();
}

/// A chain of n unit masses between walls, springs 1e7 N/m (ω from 5 to
/// 6 300 rad/s), with point forces at `locations` evenly spaced DOFs,
/// written as M.mtx, K.mtx, F.mtx under the bench's temporary folder.
fn fe_chain(n: usize, locations: usize) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fe_chain_{n}"));
    std::fs::create_dir_all(&dir).expect("bench folder");
    let m = quell::linalg::Mat::from_fn(n, n, |i, j| f64::from(u8::from(i == j)));
    let k = quell::linalg::Mat::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2e7,
        1 => -1e7,
        _ => 0.0,
    });
    let f = quell::linalg::Mat::from_fn(n, locations, |i, j| {
        f64::from(u8::from(i == (2 * j + 1) * n / (2 * locations)))
    });
    quell::mtx::write_coordinate(&dir.join("M.mtx"), m.as_ref(), true).expect("M");
    quell::mtx::write_coordinate(&dir.join("K.mtx"), k.as_ref(), true).expect("K");
    quell::mtx::write_array(&dir.join("F.mtx"), f.as_ref()).expect("F");
    dir
}

/// The n-mass chain's study: 6 modes, 2 of its 40 locations, 1 000 steps of 0.2 ms
/// from a static deflection, 10 displacement outputs, validated on `modes`.
fn fe_study_config(n: usize, modes: Option<Value>) -> Value {
    let outputs: Vec<usize> = (1..=10).map(|i| i * n / 11).collect();
    let mut v = json!({
        "plant": {"fe_model": {
            "mass": "M.mtx", "stiffness": "K.mtx", "influence": "F.mtx",
            "damping_ratio": 0.01, "modes": 6, "displacement_dofs": outputs
        }},
        "actuators": {"candidates": "all", "count": 2},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-6},
        "simulation": {"horizon": 0.2, "initial_state": {"static_load": {"node": n / 3, "force": 1.0}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    });
    if let Some(m) = modes {
        v["validation"] = json!({"modes": m});
        v["rank_by"] = json!("nominal");
    }
    v
}

fn fe_study(dir: &std::path::Path, n: usize, modes: Option<Value>) -> Study {
    Study::from_json_in(&fe_study_config(n, modes).to_string(), dir).expect("valid bench config")
}

fn with_filter(mut v: Value) -> Value {
    v["sensors"] = json!({"collocated": "displacement"});
    v["estimator"] =
        json!({"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": 1e-3});
    v
}

criterion_group!(benches, lqg, placement);
criterion_main!(benches);
