//! The whole paper study in-process, an exhaustive search at 1 and 2 threads,
//! the beam studies (one patch of 20 elements; two patches of 40 elements),
//! the saving of one ZOH per study, and the million-placement study.

#![allow(missing_docs, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use quell::study::{Study, PAPER_CONFIG};

fn paper_study(c: &mut Criterion) {
    let study = Study::from_json(PAPER_CONFIG).expect("the paper's config is valid");
    // DLQR, ρ(A − BK) and the 10 000-step loop for each of the 3 placements on
    // the columns of the study's one ZOH (done in `from_json`, not timed); no file output.
    c.bench_function("paper_study", |b| {
        b.iter(|| study.run(None).map(|r| r.best.map(|b| b.cost)))
    });
}

/// The paper study with every time-domain criterion (Σ|q| ranking; Σq²,
/// Σuᵀu, max|u| as `criteria`), all from one simulation per placement
/// (`evaluate_all`): the whole study, as `paper_study` runs it with one.
fn criteria_paper_all(c: &mut Criterion) {
    let mut config: serde_json::Value =
        serde_json::from_str(PAPER_CONFIG).expect("the paper's config is JSON");
    config["criteria"] =
        serde_json::json!(["sum_squared_displacement", "control_effort", "peak_input"]);
    let study = Study::from_json(&config.to_string()).expect("valid config");
    let mut g = c.benchmark_group("criteria");
    g.bench_function("paper_all", |b| {
        b.iter(|| study.run(None).map(|r| r.best.map(|b| b.cost)))
    });
    g.finish();
}

/// 2 of 13 elements on a 12-mass chain: 78 placements, 24 states, 5 000 samples.
fn exhaustive_config() -> String {
    let n = 12;
    let masses: Vec<f64> = (0..n).map(|i| 1.0 + (i % 3) as f64).collect();
    let stiffness: Vec<f64> = (0..=n).map(|i| 500.0 + 100.0 * (i % 4) as f64).collect();
    let mut x0 = vec![0.0; 2 * n];
    x0[0] = 1e-3;
    serde_json::json!({
        "plant": {"chain": {"masses": masses, "stiffness": stiffness, "damping": vec![0.2; n + 1]}},
        "actuators": {"candidates": (1..=n + 1).collect::<Vec<_>>(), "count": 2},
        "control": {"dt": 0.001, "q": 1.0, "r": 0.01},
        "simulation": {"horizon": 5.0, "initial_state": x0},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
    .to_string()
}

fn exhaustive(c: &mut Criterion) {
    let study = Study::from_json(&exhaustive_config()).expect("valid config");
    let mut g = c.benchmark_group("exhaustive_chain_12_2of13");
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| pool.install(|| study.run(None).map(|r| r.evaluated.len())))
        });
    }
    g.finish();
}

/// docs/examples/cantilever-one-patch.json: a 20-element cantilever, 6 modes
/// (12 states), 20 displacement outputs, one patch on any element, 10 000 samples.
const CANTILEVER: &str = include_str!("../docs/examples/cantilever-one-patch.json");

/// The cantilever with `elements` elements and `count` patches on any of them;
/// the static tip load starts it (node `elements` is the tip).
fn beam_config(elements: usize, count: usize) -> String {
    let mut v: serde_json::Value = serde_json::from_str(CANTILEVER).expect("the example is JSON");
    v["plant"]["beam"]["elements"] = elements.into();
    v["actuators"]["candidates"] = (1..=elements).collect::<Vec<_>>().into();
    v["actuators"]["count"] = count.into();
    v["simulation"]["initial_state"]["static_load"]["node"] = elements.into();
    v.to_string()
}

fn beam_study(c: &mut Criterion) {
    let study = Study::from_json(CANTILEVER).expect("the example config is valid");
    // 20 placements, each: columns of the study's ZOH, DLQR (12 states), ρ(A − BK),
    // 10 000 steps of Σ|C x| over 20 outputs; on one thread (the default pool
    // would split 20 placements over both cores).
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool");
    c.bench_function("beam_study", |b| {
        b.iter(|| pool.install(|| study.run(None).map(|r| r.best.map(|b| b.cost))))
    });
}

fn beam_study_2of40(c: &mut Criterion) {
    let study = Study::from_json(&beam_config(40, 2)).expect("valid config");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("thread pool");
    // 780 placements (~0.1 s a study): a small sample keeps CI's quick run short.
    let mut g = c.benchmark_group("beam_study_2of40");
    g.sample_size(10);
    g.bench_function("threads_2", |b| {
        b.iter(|| pool.install(|| study.run(None).map(|r| r.evaluated.len())))
    });
    g.finish();
}

/// The million-placement target (docs/performance.md): 2 of 1 500 force
/// patterns on a 2-DOF plant, 1 124 250 placements, `quadratic_cost`,
/// exhaustive, on the default (all-core) pool; results.json keeps the best
/// 1 000. Peak memory is `cargo xtask bench-placements`' to measure.
fn force_patterns(c: &mut Criterion) {
    let study =
        Study::from_json(&quell_test_support::force_patterns_config(1500)).expect("valid config");
    let mut g = c.benchmark_group("force_patterns");
    g.sample_size(10);
    g.sampling_mode(criterion::SamplingMode::Flat);
    g.bench_function("exhaustive_2of1500", |b| {
        b.iter(|| study.run(None).map(|r| r.best.map(|b| b.cost)))
    });
    g.finish();
}

/// What computing the ZOH once per study saves: the beam study's 20
/// placements designed by `Study::design` (its `Designer`: columns of one
/// all-locations ZOH, B = Γ B_c) against `quell::design::design` (a new
/// `Designer`, so a ZOH, per placement), the same K and J.
fn zoh_once(c: &mut Criterion) {
    let study = Study::from_json(CANTILEVER).expect("the example config is valid");
    let v = study.validated();
    let spec = quell::design::DesignSpec::builder()
        .dt(study.config().control.dt)
        .weights(v.q.as_ref(), v.r.as_ref())
        .criterion(quell::criterion::by_name(&study.config().criterion).expect("built in"))
        .initial_state(study.initial_state())
        .samples(study.samples())
        .build()
        .expect("valid spec");
    let sites: Vec<usize> = study.validated().candidates.clone();
    let mut g = c.benchmark_group("zoh_once");
    g.bench_function("study_design_20_sites", |b| {
        b.iter(|| {
            sites
                .iter()
                .filter_map(|&l| study.design(&[l]).ok().map(|d| d.cost))
                .sum::<f64>()
        })
    });
    g.bench_function("zoh_per_placement_20_sites", |b| {
        b.iter(|| {
            sites
                .iter()
                .filter_map(|&l| {
                    quell::design::design(study.model(), &[l], &spec)
                        .ok()
                        .map(|d| d.cost)
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    paper_study,
    criteria_paper_all,
    exhaustive,
    beam_study,
    beam_study_2of40,
    zoh_once,
    force_patterns
);
criterion_main!(benches);
