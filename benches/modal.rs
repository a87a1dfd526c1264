//! Modal reduction: the lowest modes of a 20 164-DOF membrane by sparse
//! shift-invert Lanczos, and the dense generalized solver on an 80-DOF beam.
//!
//! `scripts/bench/eigsh.py` times SciPy's `eigsh(K, 20, M=M, sigma=0)` on
//! the same membrane for comparison.

#![allow(missing_docs, clippy::expect_used)]

use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use quell::linalg::{eigh_generalized, eigsh_shift_invert, LanczosOptions};

/// Interior nodes per side: 142² = 20 164 DOFs.
const SIDE: usize = 142;
const MODES: usize = 20;

type Sp = SparseColMat<usize, f64>;
type Entries = Vec<(usize, usize, f64)>;

/// Fixed-fixed linear-element bar on (0, 1), `n` interior nodes (h = 1/(n+1)):
/// K = tridiag(−1, 2, −1)/h, M = h/6 · tridiag(1, 4, 1), as triplets.
fn bar(n: usize) -> (Entries, Entries) {
    let h = 1.0 / (n + 1) as f64;
    let (mut k, mut m) = (Vec::new(), Vec::new());
    for i in 0..n {
        k.push((i, i, 2.0 / h));
        m.push((i, i, 4.0 * h / 6.0));
        if i + 1 < n {
            for (a, b) in [(i, i + 1), (i + 1, i)] {
                k.push((a, b, -1.0 / h));
                m.push((a, b, h / 6.0));
            }
        }
    }
    (k, m)
}

fn kron(
    a: &[(usize, usize, f64)],
    b: &[(usize, usize, f64)],
    nb: usize,
) -> Vec<Triplet<usize, usize, f64>> {
    a.iter()
        .flat_map(|&(ia, ja, va)| {
            b.iter()
                .map(move |&(ib, jb, vb)| Triplet::new(ia * nb + ib, ja * nb + jb, va * vb))
        })
        .collect()
}

/// Bilinear membrane on the unit square: K = K1⊗M1 + M1⊗K1, M = M1⊗M1.
fn membrane(side: usize) -> (Sp, Sp) {
    let (k1, m1) = bar(side);
    let n = side * side;
    let mut kt = kron(&k1, &m1, side);
    kt.extend(kron(&m1, &k1, side));
    let k = SparseColMat::try_new_from_triplets(n, n, &kt).expect("valid K");
    let m = SparseColMat::try_new_from_triplets(n, n, &kron(&m1, &m1, side)).expect("valid M");
    (k, m)
}

/// λ_i + λ_j with λ_j = (6/h²)(1 − cos jπh)/(2 + cos jπh), the lowest `count`.
fn membrane_eigenvalues(side: usize, count: usize) -> Vec<f64> {
    let h = 1.0 / (side + 1) as f64;
    let l = |j: usize| {
        let c = (j as f64 * PI * h).cos();
        6.0 / (h * h) * (1.0 - c) / (2.0 + c)
    };
    let mut all: Vec<f64> = (1..=count)
        .flat_map(|i| (1..=count).map(move |j| (i, j)))
        .map(|(i, j)| l(i) + l(j))
        .collect();
    all.sort_by(f64::total_cmp);
    all.truncate(count);
    all
}

/// Cantilevered Euler–Bernoulli beam (EI = ρA = 1, length 1), 40 Hermite
/// elements: 80 DOFs (w, θ per free node).
fn beam_80() -> (Mat<f64>, Mat<f64>) {
    let ne = 40;
    let l = 1.0 / ne as f64;
    let ke = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    let me = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
    ];
    let n = 2 * ne;
    let (mut k, mut m) = (Mat::zeros(n, n), Mat::zeros(n, n));
    for e in 0..ne {
        for a in 0..4 {
            for b in 0..4 {
                // Global DOF 2e + a − 2 (node 0 is clamped).
                let (ga, gb) = (2 * e + a, 2 * e + b);
                if ga < 2 || gb < 2 {
                    continue;
                }
                k[(ga - 2, gb - 2)] += ke[a][b] / (l * l * l);
                m[(ga - 2, gb - 2)] += me[a][b] * l / 420.0;
            }
        }
    }
    (k, m)
}

fn modal(c: &mut Criterion) {
    let (k, m) = membrane(SIDE);
    let opts = LanczosOptions::default();
    // Checked once, outside the timing: the analytical λ_i + λ_j.
    let e = eigsh_shift_invert(k.as_ref(), m.as_ref(), MODES, &opts).expect("converges");
    for (g, w) in e.values.iter().zip(membrane_eigenvalues(SIDE, MODES)) {
        assert!((g - w).abs() <= 1e-9 * w, "{g} vs {w}");
    }
    let mut g = c.benchmark_group("modal");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.bench_function("membrane_20k", |b| {
        b.iter(|| {
            eigsh_shift_invert(black_box(k.as_ref()), m.as_ref(), MODES, &opts)
                .expect("converges")
                .values[0]
        })
    });
    let (kb, mb) = beam_80();
    g.sample_size(50).measurement_time(Duration::from_secs(3));
    g.bench_function("dense_beam_80", |b| {
        b.iter(|| {
            eigh_generalized(black_box(kb.as_ref()), mb.as_ref(), kb.nrows())
                .expect("SPD pencil")
                .values[0]
        })
    });
    g.finish();
}

criterion_group!(benches, modal);
criterion_main!(benches);
