//! Modal reduction: the lowest 20 modes by sparse shift-invert Lanczos of a
//! 20 164-DOF membrane (`modal/membrane_20k`), of a 60 × 60 Bogner–Fox–Schmit
//! plate (`modal/plate_60x60`, 14 400 DOFs, 36 couplings a row) and — with
//! `QUELL_BENCH_BIG=1`, one iteration being ~10–30 s — of a 250 × 250 plate
//! (`modal/plate_250x250`, 250 000 DOFs); and the dense generalized solver
//! on an 80-DOF beam.
//!
//! `scripts/bench/eigsh.py` times SciPy's `eigsh(K, 20, M=M, sigma=0)` on
//! the same membrane, or on the plates: `QUELL_BENCH_EXPORT=DIR` makes this
//! bench write each plate's K and M with quell's Matrix Market writer and
//! quell's eigenvalues and residuals (`DIR/plate_NxN/`), which
//! `eigsh.py --mtx DIR/plate_NxN` reads, times and compares.

#![allow(missing_docs, clippy::expect_used)]

use std::f64::consts::PI;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Accum, Mat, Par};
use quell::linalg::{
    eigh_generalized, eigsh_shift_invert, Eigenpairs, FillOrdering, LanczosOptions,
    SparseSymmetricSolver,
};
use quell::plant::{Edge, Edges, Plate, PlatePatch};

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

/// The aluminium plate (0.4 × 0.3 × 0.002 m), simply supported on
/// all edges, `ne` × `ne` elements: K and M on the free DOFs.
fn plate(ne: usize) -> (Sp, Sp) {
    let p = Plate {
        length_x: 0.4,
        length_y: 0.3,
        thickness: 0.002,
        youngs_modulus: 70e9,
        poisson_ratio: 0.33,
        density: 2700.0,
        edges: Edges::all(Edge::SimplySupported),
        elements: [ne, ne],
        patch: PlatePatch {
            youngs_modulus: 63e9,
            poisson_ratio: 0.3,
            d31: -1.71e-10,
            thickness: 0.0005,
        },
    };
    let fe = p.assemble().expect("valid plate");
    (fe.stiffness, fe.mass)
}

/// The exact ω²_mn = π⁴((m/a)² + (n/b)²)² D/ρh of the plate above, lowest `count`.
fn navier(count: usize) -> Vec<f64> {
    let d = 70e9 * 0.002f64.powi(3) / (12.0 * (1.0 - 0.33f64.powi(2)));
    let scale = d / (2700.0 * 0.002);
    let mut all: Vec<f64> = (1..=count)
        .flat_map(|m| (1..=count).map(move |n| (m as f64, n as f64)))
        .map(|(m, n)| (PI.powi(4) * ((m / 0.4).powi(2) + (n / 0.3).powi(2)).powi(2)) * scale)
        .collect();
    all.sort_by(f64::total_cmp);
    all.truncate(count);
    all
}

/// ‖Kφ − λMφ‖₂ / (‖K‖₁ + λ‖M‖₁) of every pair (φ mass-normalised).
fn residuals(k: &Sp, m: &Sp, e: &Eigenpairs) -> Vec<f64> {
    let norm1 = |a: &Sp| {
        (0..a.ncols())
            .map(|j| a.val_of_col(j).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    let (nk, nm) = (norm1(k), norm1(m));
    let product = |a: &Sp| {
        let mut y = Mat::zeros(a.nrows(), e.vectors.ncols());
        sparse_dense_matmul(
            y.as_mut(),
            Accum::Replace,
            a.as_ref(),
            e.vectors.as_ref(),
            1.0,
            Par::Seq,
        );
        y
    };
    let (kphi, mphi) = (product(k), product(m));
    e.values
        .iter()
        .enumerate()
        .map(|(c, &l)| {
            let r: f64 = (0..k.nrows())
                .map(|i| (kphi[(i, c)] - l * mphi[(i, c)]).powi(2))
                .sum();
            r.sqrt() / ((nk + l * nm) * e.vectors.col(c).norm_l2())
        })
        .collect()
}

/// Solves the plate once, untimed: checks the eigenvalues against Navier's
/// (the discretisation error of BFS elements, O(h⁴), from above), prints the
/// time and residuals, and with `QUELL_BENCH_EXPORT=DIR` writes K, M and
/// quell's results for `scripts/bench/eigsh.py --mtx`.
fn check_plate(name: &str, k: &Sp, m: &Sp, opts: &LanczosOptions, h4_tol: f64) {
    let t = Instant::now();
    let e = eigsh_shift_invert(k.as_ref(), m.as_ref(), MODES, opts).expect("converges");
    let seconds = t.elapsed().as_secs_f64();
    let res = residuals(k, m, &e);
    let worst = res.iter().copied().fold(0.0, f64::max);
    for (g, w) in e.values.iter().zip(navier(MODES)) {
        assert!(
            *g >= w * (1.0 - 1e-12) && *g <= w * (1.0 + h4_tol),
            "{name}: {g} vs {w}"
        );
    }
    assert!(worst <= 1e-10, "{name}: residual {worst:e}");
    // The default ordering's factor is never larger than AMD's.
    let fill = |o| {
        SparseSymmetricSolver::with_ordering(k.as_ref(), o)
            .expect("K factors")
            .factor_entries()
    };
    let (auto, amd) = (fill(FillOrdering::Auto), fill(FillOrdering::Amd));
    assert!(auto <= amd, "{name}: factor {auto} entries, AMD's {amd}");
    eprintln!(
        "{name}: n = {}, untimed run {seconds:.2} s, worst relative residual {worst:.1e}, \
         factor {auto} entries (AMD {amd})",
        k.nrows()
    );
    if let Some(dir) = std::env::var_os("QUELL_BENCH_EXPORT") {
        let dir = Path::new(&dir).join(name);
        std::fs::create_dir_all(&dir).expect("export dir");
        quell::mtx::write_sparse(&dir.join("K.mtx"), k.as_ref(), true).expect("K.mtx");
        quell::mtx::write_sparse(&dir.join("M.mtx"), m.as_ref(), true).expect("M.mtx");
        let json = format!(
            "{{\"dofs\": {}, \"seconds\": {seconds}, \"eigenvalues\": {:?}, \"residuals\": {:?}}}\n",
            k.nrows(),
            e.values,
            res
        );
        std::fs::write(dir.join("quell.json"), json).expect("quell.json");
        eprintln!("{name}: K, M and quell.json written to {}", dir.display());
    }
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
    // 60 × 60 elements: h⁴ error of the 20th mode ~2e-6.
    let (kp, mp) = plate(60);
    check_plate("plate_60x60", &kp, &mp, &opts, 1e-4);
    g.bench_function("plate_60x60", |b| {
        b.iter(|| {
            eigsh_shift_invert(black_box(kp.as_ref()), mp.as_ref(), MODES, &opts)
                .expect("converges")
                .values[0]
        })
    });
    if std::env::var_os("QUELL_BENCH_BIG").is_some_and(|v| v == "1") {
        let (kp, mp) = plate(250);
        check_plate("plate_250x250", &kp, &mp, &opts, 1e-6);
        g.sample_size(10).measurement_time(Duration::from_secs(60));
        g.bench_function("plate_250x250", |b| {
            b.iter(|| {
                eigsh_shift_invert(black_box(kp.as_ref()), mp.as_ref(), MODES, &opts)
                    .expect("converges")
                    .values[0]
            })
        });
    }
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
