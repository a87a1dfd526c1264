//! `eigen::eigenvalues_small_in_place` and `spectral_radius` against faer's
//! general eigenvalue solver on seeded random matrices.
//!
//! * **Random dense**, sizes 1–32 (and 33 and 48, past [`SMALL_MAX`]): entries
//!   uniform in [−1, 1]. Both solvers are backward stable, so each returns
//!   the eigenvalues of A + E with ‖E‖ ≲ c·n·ε‖A‖_F, and a simple
//!   eigenvalue λ moves by at most κ(λ)‖E‖ (κ = 1/|yᴴx|, unit left and
//!   right eigenvectors). The multisets must agree to
//!   `C · n · ε · ‖A‖_F · max(1, κ(λ)/10)`: random eigenvalues are well
//!   separated (κ ≲ 10) except now and then a close pair, which the
//!   condition number accounts for.
//! * **Badly scaled**: D A D⁻¹ with D = diag(2^kᵢ), kᵢ ∈ [−20, 20], has the
//!   eigenvalues of A; balancing undoes D exactly, so our result on D A D⁻¹
//!   must agree with faer's on A, whose norm is 10¹² times smaller.
//!
//! The worst errors, in units of n·ε‖A‖_F, are printed (`--nocapture`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use quell_linalg::eigen::{eigenvalues_small, SMALL_MAX};
use quell_linalg::{spectral_radius, LinalgError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const EPS: f64 = f64::EPSILON;
/// Constant of the comparison, in units of n·ε‖A‖_F.
const C: f64 = 1e3;
/// Random matrices per size.
const PER_SIZE: u64 = 40;

fn random(n: usize, rng: &mut ChaCha8Rng) -> Mat<f64> {
    Mat::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0))
}

fn ours(a: &Mat<f64>) -> Vec<(f64, f64)> {
    eigenvalues_small(a.as_ref()).expect("converges")
}

/// faer's eigenvalues with their condition numbers κ = ‖x‖‖y‖/|yᴴx|.
fn faer_eig(a: &Mat<f64>) -> Vec<((f64, f64), f64)> {
    let evd = a.eigen().unwrap();
    let lam = evd.S().column_vector();
    let x = evd.U();
    // Left eigenvectors: the rows of X⁻¹, yᴴ = e_kᵀX⁻¹, so yᴴx_k = 1 and
    // κ = ‖x_k‖‖X⁻¹(k, :)‖.
    let xinv = x.partial_piv_lu().inverse();
    (0..a.nrows())
        .map(|k| {
            let kappa = x.col(k).norm_l2() * xinv.row(k).norm_l2();
            ((lam[k].re, lam[k].im), kappa)
        })
        .collect()
}

/// max over a matching (closest pairs first) of |λ − μ| / scale(μ).
fn match_err(ours: &[(f64, f64)], theirs: &[((f64, f64), f64)], scale: impl Fn(f64) -> f64) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    let (mut used_a, mut used_b) = (vec![false; ours.len()], vec![false; theirs.len()]);
    let mut worst = 0.0f64;
    for _ in 0..ours.len() {
        let mut best = (f64::INFINITY, 0, 0);
        for (i, a) in ours.iter().enumerate().filter(|(i, _)| !used_a[*i]) {
            for (j, (b, _)) in theirs.iter().enumerate().filter(|(j, _)| !used_b[*j]) {
                let d = (a.0 - b.0).hypot(a.1 - b.1);
                if d < best.0 {
                    best = (d, i, j);
                }
            }
        }
        used_a[best.1] = true;
        used_b[best.2] = true;
        worst = worst.max(best.0 / scale(theirs[best.2].1));
    }
    worst
}

fn rho_of(z: impl Iterator<Item = (f64, f64)>) -> f64 {
    z.map(|(r, i)| r.hypot(i)).fold(0.0, f64::max)
}

/// The worst errors of [`compare`].
struct Worst {
    /// max |λ − λ_faer| / (n·ε‖A‖_F).
    eig: f64,
    /// The same, divided by max(1, κ/10) as the assertion is.
    weighted: f64,
    /// max |ρ − ρ_faer| / (n·ε‖A‖_F).
    rho: f64,
    /// max |λ − λ_faer|, absolute.
    abs: f64,
}

impl std::fmt::Display for Worst {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "max |λ − λ_faer| = {:.2} n·ε‖A‖_F ({:.2e} absolute; κ-weighted {:.2}), max |ρ − ρ_faer| = {:.2} n·ε‖A‖_F",
            self.eig, self.abs, self.weighted, self.rho
        )
    }
}

/// Compares on `PER_SIZE` matrices of each size (D A D⁻¹ for ours if
/// `scaled`), asserting the bounds of the module documentation.
fn compare(sizes: impl Iterator<Item = usize>, seed: u64, scaled: bool) -> Worst {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut worst = Worst {
        eig: 0.0,
        weighted: 0.0,
        rho: 0.0,
        abs: 0.0,
    };
    for n in sizes {
        for _ in 0..PER_SIZE {
            let a = random(n, &mut rng);
            let theirs = faer_eig(&a);
            let unit = n as f64 * EPS * a.norm_l2();
            let input = if scaled {
                let d: Vec<f64> = (0..n)
                    .map(|_| 2f64.powi(rng.random_range(-20..=20)))
                    .collect();
                Mat::from_fn(n, n, |i, j| d[i] * a[(i, j)] / d[j])
            } else {
                a.clone()
            };
            let z = ours(&input);
            let err = match_err(&z, &theirs, |kappa| unit * (kappa / 10.0).max(1.0));
            assert!(
                err <= C,
                "n = {n}: error {err} × n·ε‖A‖ (κ-weighted) on {a:?}"
            );
            worst.weighted = worst.weighted.max(err);
            worst.eig = worst.eig.max(match_err(&z, &theirs, |_| unit));
            worst.abs = worst.abs.max(match_err(&z, &theirs, |_| 1.0));
            let kmax = theirs.iter().map(|t| t.1).fold(1.0, f64::max);
            let (r_ours, r_faer) = (rho_of(z.into_iter()), rho_of(theirs.iter().map(|t| t.0)));
            let r_err = (r_ours - r_faer).abs() / unit;
            assert!(
                r_err <= C * (kmax / 10.0).max(1.0),
                "n = {n}: ρ {r_ours} vs {r_faer}"
            );
            worst.rho = worst.rho.max(r_err);
            if !scaled && n <= SMALL_MAX {
                // Up to SMALL_MAX, spectral_radius is this very computation.
                assert_eq!(spectral_radius("a", a.as_ref()).unwrap(), r_ours);
            }
        }
    }
    worst
}

#[test]
fn random_matrices_match_faer() {
    eprintln!("random 1..=32: {}", compare(1..=SMALL_MAX, 1, false));
}

#[test]
fn badly_scaled_matrices_match_faer_on_the_unscaled() {
    // ‖A‖_F of the unscaled A in the units.
    eprintln!("scaled 2..=32: {}", compare(2..=SMALL_MAX, 2, true));
}

#[test]
fn past_small_max_spectral_radius_is_faer_and_ours_still_agrees() {
    let w = compare([SMALL_MAX + 1, 48].into_iter(), 3, false);
    eprintln!("random 33, 48: {w}");
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let a = random(SMALL_MAX + 1, &mut rng);
    let faer_rho = rho_of(a.eigenvalues().unwrap().iter().map(|z| (z.re, z.im)));
    // Above SMALL_MAX spectral_radius *is* faer's.
    assert_eq!(spectral_radius("a", a.as_ref()).unwrap(), faer_rho);
}

#[test]
fn spectral_radius_errors_and_edge_cases() {
    let mut a = Mat::<f64>::identity(3, 3);
    a[(1, 2)] = f64::NAN;
    assert_eq!(
        spectral_radius("g", a.as_ref()),
        Err(LinalgError::NonFinite {
            what: "g",
            row: 1,
            col: 2
        })
    );
    let mut big = Mat::<f64>::identity(20, 20);
    big[(19, 0)] = f64::NEG_INFINITY;
    assert!(matches!(
        spectral_radius("g", big.as_ref()),
        Err(LinalgError::NonFinite {
            row: 19,
            col: 0,
            ..
        })
    ));
    assert!(matches!(
        spectral_radius("g", Mat::<f64>::zeros(2, 3).as_ref()),
        Err(LinalgError::NotSquare {
            rows: 2,
            cols: 3,
            ..
        })
    ));
    assert_eq!(
        spectral_radius("g", Mat::<f64>::zeros(0, 0).as_ref()),
        Ok(0.0)
    );
    assert_eq!(
        spectral_radius("g", Mat::<f64>::zeros(16, 16).as_ref()),
        Ok(0.0)
    );
    let one = Mat::from_fn(1, 1, |_, _| -0.75);
    assert_eq!(spectral_radius("g", one.as_ref()), Ok(0.75));
}
