//! Riccati, ZOH and the simulation hot loop, for the paper's plant and chains.

#![allow(missing_docs, clippy::expect_used)]

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use quell::linalg::{spectral_radius, zoh, Mat};
use quell::lqr::{dare_with, dlqr_eigenvalues, dlqr_with, DareOptions, Weights};
use quell::plant::Chain;
use quell::sim::{fold, fold_entries, fold_naive, fold_outputs};
use quell::study::Study;
use std::hint::black_box;

fn plants() -> Vec<(String, Chain)> {
    let mut v = vec![("paper".to_string(), Chain::paper())];
    for n in [2, 8, 32] {
        v.push((format!("chain_{n}"), common::chain(n)));
    }
    v
}

fn riccati(c: &mut Criterion) {
    let mut g = c.benchmark_group("riccati");
    for (name, chain) in plants() {
        let d = common::discrete(&chain, 1);
        let (q, r) = common::weights(d.a.nrows());
        let o = DareOptions::default();
        // Weights are validated once per study, not per placement: not timed.
        let w = Weights::new(q.as_ref(), r.as_ref()).expect("valid weights");
        g.bench_function(BenchmarkId::from_parameter(&name), |b| {
            b.iter(|| dare_with(d.a.as_ref(), d.b.as_ref(), &w, &o).map(|s| s.iterations))
        });
    }
    g.finish();
}

fn discretise(c: &mut Criterion) {
    let mut g = c.benchmark_group("zoh");
    for (name, chain) in plants() {
        let ss = common::state_space(&chain, 1);
        g.bench_function(BenchmarkId::from_parameter(&name), |b| {
            b.iter(|| zoh(ss.a.as_ref(), ss.b.as_ref(), black_box(1e-3)).map(|(a, _)| a[(0, 0)]))
        });
    }
    g.finish();
}

fn simulate(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate");
    for (name, chain) in [
        ("paper_10k", Chain::paper()),
        ("chain_32_10k", common::chain(32)),
    ] {
        let location = if name == "paper_10k" { 3 } else { 1 };
        let d = common::discrete(&chain, location);
        let lqr = common::design(&d);
        let n = d.a.nrows();
        let dof = n / 2;
        let mut x0 = vec![0.0; n];
        x0[0] = 1e-3;
        let f = move |x: &[f64]| x[..dof].iter().map(|v| v.abs()).sum::<f64>();
        // The criterion's path: Σ |qᵢ| by the row-layout kernel.
        g.bench_function(name, |b| {
            b.iter(|| {
                fold_entries(
                    lqr.closed_loop.as_ref(),
                    black_box(&x0),
                    10_000,
                    dof,
                    f64::abs,
                )
            })
        });
        g.bench_function(format!("{name}_fold"), |b| {
            b.iter(|| fold(lqr.closed_loop.as_ref(), black_box(&x0), 10_000, f))
        });
        g.bench_function(format!("{name}_naive"), |b| {
            b.iter(|| fold_naive(lqr.closed_loop.as_ref(), black_box(&x0), 10_000, f))
        });
    }
    g.finish();
}

/// Σ |w| over the displacements w = Φ_w η of a pinned–pinned beam reduced
/// to 6 modes (x = [η; η̇], ω_r = 10 r² rad/s, ζ = 0.5 %, ZOH at 1 ms) at
/// 20 and 40 nodes: `fold_outputs`' row kernel with C = [Φ_w 0].
fn simulate_beam(c: &mut Criterion) {
    let modes = 6;
    let (zeta, states) = (0.005, 2 * modes);
    let g = Mat::from_fn(states, states, |i, j| match (i < modes, j) {
        (true, j) => f64::from(u8::from(j == i + modes)),
        (false, j) => {
            let w = 10.0 * ((i - modes + 1) as f64).powi(2);
            if j == i - modes {
                -w * w
            } else if j == i {
                -2.0 * zeta * w
            } else {
                0.0
            }
        }
    });
    let (a, _) = zoh(g.as_ref(), Mat::<f64>::zeros(states, 1).as_ref(), 1e-3).expect("zoh");
    let x0: Vec<f64> = (0..states)
        .map(|i| {
            if i < modes {
                1e-3 / (i + 1) as f64
            } else {
                0.0
            }
        })
        .collect();
    let mut group = c.benchmark_group("simulate");
    for nodes in [20, 40] {
        let shapes = Mat::from_fn(nodes, states, |i, j| {
            let x = (i + 1) as f64 / (nodes + 1) as f64;
            if j < modes {
                ((j + 1) as f64 * std::f64::consts::PI * x).sin()
            } else {
                0.0
            }
        });
        group.bench_function(format!("beam_{states}x{nodes}_10k"), |b| {
            b.iter(|| {
                fold_outputs(
                    a.as_ref(),
                    shapes.as_ref(),
                    black_box(&x0),
                    10_000,
                    f64::abs,
                )
            })
        });
    }
    group.finish();
}

/// ρ(A − BK), the stability certificate of every design: our small-n QR
/// up to `eigen::SMALL_MAX`, faer's solver above.
fn closed_loop_spectral_radius(c: &mut Criterion) {
    let mut g = c.benchmark_group("spectral_radius");
    for (name, chain) in [
        ("paper".to_string(), Chain::paper()),
        ("chain_8".to_string(), common::chain(8)),
        ("chain_12".to_string(), common::chain(12)),
        ("chain_16".to_string(), common::chain(16)),
    ] {
        let lqr = common::design(&common::discrete(&chain, 1));
        g.bench_function(BenchmarkId::from_parameter(&name), |b| {
            b.iter(|| spectral_radius("A − BK", black_box(lqr.closed_loop.as_ref())))
        });
    }
    g.finish();
}

/// The 24-state cantilever of `scripts/bench/python_quell.py` (12 modes of
/// docs/examples/cantilever-one-patch.json, the patch on element 1, Q the
/// energy weight, R = 1e-8): `dlqr` as `quell.dlqr` calls it (weights
/// checked, the closed loop's eigenvalues returned), `dlqr_with` (weights
/// checked once, ρ only, as a study designs) and `dare_with` (P alone).
fn beam_dlqr(c: &mut Criterion) {
    let mut config: serde_json::Value =
        serde_json::from_str(include_str!("../docs/examples/cantilever-one-patch.json"))
            .expect("the example is JSON");
    config["plant"]["beam"]["modes"] = 12.into();
    let study = Study::from_json(&config.to_string()).expect("valid config");
    let d = study.design(&[1]).expect("one patch").discrete;
    let (q, r) = (&study.validated().q, &study.validated().r);
    let (a, b) = (d.a.as_ref(), d.b.as_ref());
    assert_eq!(a.nrows(), 24);
    let o = DareOptions::default();
    let w = Weights::new(q.as_ref(), r.as_ref()).expect("valid weights");
    let mut g = c.benchmark_group("dlqr");
    g.bench_function("beam_24_eigenvalues", |bch| {
        bch.iter(|| dlqr_eigenvalues(a, b, q.as_ref(), r.as_ref(), &o).map(|(_, e)| e.len()))
    });
    g.bench_function("beam_24_with", |bch| {
        bch.iter(|| dlqr_with(a, b, &w, &o).map(|l| l.spectral_radius))
    });
    g.bench_function("beam_24_dare", |bch| {
        bch.iter(|| dare_with(a, b, &w, &o).map(|s| s.iterations))
    });
    g.finish();
}

criterion_group!(
    benches,
    riccati,
    discretise,
    simulate,
    simulate_beam,
    closed_loop_spectral_radius,
    beam_dlqr
);
criterion_main!(benches);
