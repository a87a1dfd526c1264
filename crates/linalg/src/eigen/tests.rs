//! Unit tests of the eigenvalue solver (the random ones are in
//! tests/eigen_properties.rs).

use super::householder::{pow2, SAFMIN, ULP};
use super::*;
use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const EPS: f64 = f64::EPSILON;

/// Our eigenvalues of `a` as (re, im) pairs; panics on non-convergence.
fn eig(a: &Mat<f64>) -> Vec<(f64, f64)> {
    eigenvalues_small(a.as_ref()).expect("converges")
}

fn sorted(mut z: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    z.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    z
}

/// max |λ − μ| between the two multisets, both sorted by (re, im): the
/// expected eigenvalues here are distinct, or all equal (Jordan), so the
/// orders match. (The random tests, in tests/eigen_properties.rs, match
/// closest pairs instead.)
fn match_err(ours: &[(f64, f64)], theirs: &[(f64, f64)]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    sorted(ours.to_vec())
        .into_iter()
        .zip(sorted(theirs.to_vec()))
        .map(|(a, b)| (a.0 - b.0).hypot(a.1 - b.1))
        .fold(0.0, f64::max)
}

fn faer_eig(a: &Mat<f64>) -> Vec<(f64, f64)> {
    a.eigenvalues()
        .unwrap()
        .iter()
        .map(|z| (z.re, z.im))
        .collect()
}

fn fro(a: &Mat<f64>) -> f64 {
    a.norm_l2()
}

/// A random orthogonal matrix: a product of n Householder reflectors.
fn orthogonal(n: usize, rng: &mut ChaCha8Rng) -> Mat<f64> {
    let mut q = Mat::<f64>::identity(n, n);
    for _ in 0..n {
        let u: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let uu: f64 = u.iter().map(|x| x * x).sum();
        let p = Mat::from_fn(n, n, |i, j| {
            f64::from(u8::from(i == j)) - 2.0 * u[i] * u[j] / uu
        });
        q = &q * &p;
    }
    q
}

fn similar(a: &Mat<f64>, q: &Mat<f64>) -> Mat<f64> {
    q * a * q.transpose()
}

#[test]
fn powers_of_two() {
    assert_eq!(pow2(-500), 2f64.powi(-500));
    assert_eq!(pow2(485), 2f64.powi(485));
    assert_eq!(pow2(-1022), f64::MIN_POSITIVE);
    assert_eq!(pow2(0), 1.0);
    // dlanv2's SAFMN2 = 2^⌊log₂(SAFMIN/ε)/2⌋.
    assert_eq!(((SAFMIN / ULP).log2() / 2.0).trunc(), -485.0);
}

#[test]
fn bad_input_is_refused() {
    let (mut re, mut im) = ([0.0; 2], [0.0; 2]);
    assert!(!eigenvalues_small_in_place(
        &mut [1.0, 0.0, f64::NAN, 1.0],
        2,
        &mut re,
        &mut im
    ));
    assert!(!eigenvalues_small_in_place(
        &mut [1.0, f64::INFINITY, 0.0, 1.0],
        2,
        &mut re,
        &mut im
    ));
    // Lengths that do not say n×n, n, n.
    assert!(!eigenvalues_small_in_place(
        &mut [1.0; 3],
        2,
        &mut re,
        &mut im
    ));
    assert!(!eigenvalues_small_in_place(
        &mut [1.0; 4],
        2,
        &mut re[..1],
        &mut im
    ));
    assert!(!eigenvalues_small_in_place(
        &mut [1.0; 4],
        usize::MAX,
        &mut re,
        &mut im
    ));
    // 0×0 and 1×1.
    assert!(eigenvalues_small_in_place(&mut [], 0, &mut [], &mut []));
    let (mut r1, mut i1) = ([9.0], [9.0]);
    assert!(eigenvalues_small_in_place(&mut [-3.5], 1, &mut r1, &mut i1));
    assert_eq!((r1[0], i1[0]), (-3.5, 0.0));
}

#[test]
fn diagonal_and_triangular_are_exact() {
    // Nothing to reduce and every subdiagonal is zero: λ = diagonal,
    // bit for bit, balancing or not (D⁻¹AD keeps the diagonal).
    let d = [3.0, -1.25, 0.0, 7.5e-3, -40.0, 1.0];
    let n = d.len();
    let diag = Mat::from_fn(n, n, |i, j| if i == j { d[i] } else { 0.0 });
    let want = sorted(d.iter().map(|&x| (x, 0.0)).collect());
    assert_eq!(sorted(eig(&diag)), want);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let upper = Mat::from_fn(n, n, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Equal => d[i],
        std::cmp::Ordering::Less => rng.random_range(-10.0..10.0),
        std::cmp::Ordering::Greater => 0.0,
    });
    assert_eq!(sorted(eig(&upper)), want);
}

#[test]
fn zero_matrix() {
    let z = Mat::<f64>::zeros(5, 5);
    assert_eq!(eig(&z), vec![(0.0, 0.0); 5]);
}

#[test]
fn two_by_two_blocks_are_standardised_stably() {
    // Complex pair 1 ± i√6.
    let a = Mat::from_fn(2, 2, |i, j| [[1.0, -2.0], [3.0, 1.0]][i][j]);
    let z = eig(&a);
    assert_eq!(z[0].0, z[1].0);
    assert_eq!(z[0].1, -z[1].1);
    assert!(match_err(&z, &[(1.0, 6f64.sqrt()), (1.0, -(6f64.sqrt()))]) <= 4.0 * EPS);
    // a = d with opposite-signed b, c: already standard, 2 ± i√15.
    let a = Mat::from_fn(2, 2, |i, j| [[2.0, 3.0], [-5.0, 2.0]][i][j]);
    let z = eig(&a);
    assert!(match_err(&z, &[(2.0, 15f64.sqrt()), (2.0, -(15f64.sqrt()))]) <= 8.0 * EPS);
    // Lower triangular (b = 0): swapped to upper, exact.
    let a = Mat::from_fn(2, 2, |i, j| [[2.0, 0.0], [5.0, -3.0]][i][j]);
    assert_eq!(sorted(eig(&a)), vec![(-3.0, 0.0), (2.0, 0.0)]);
    // Widely separated real pair: the small root 1/λ_big ≈ 1e-8 must not
    // come from tr/2 − √(tr²/4 − det), which would lose all its digits.
    let (p, q) = (1e8f64, 2e-8f64);
    let a = Mat::from_fn(2, 2, |i, j| [[p, 1.0], [1.0, q]][i][j]);
    let det = p.mul_add(q, -1.0); // exact ad − bc rounded once
    let half = 0.5 * (p - q);
    let big = 0.5 * (p + q) + (half * half + 1.0).sqrt();
    let small = det / big;
    let z = sorted(eig(&a));
    assert!(
        (z[0].0 - small).abs() <= 8.0 * EPS * small,
        "{z:?} vs {small}"
    );
    assert!((z[1].0 - big).abs() <= 4.0 * EPS * big);
    // Nearly equal real pair 1 ± 1e-10 (p² + bc = 1e-20 < 4ε): made
    // equal-diagonal first, then split exactly.
    let a = Mat::from_fn(2, 2, |i, j| [[1.0, 1.0], [1e-20, 1.0]][i][j]);
    let z = sorted(eig(&a));
    assert!((z[0].0 - (1.0 - 1e-10)).abs() <= 2.0 * EPS, "{z:?}");
    assert!((z[1].0 - (1.0 + 1e-10)).abs() <= 2.0 * EPS, "{z:?}");
    assert_eq!((z[0].1, z[1].1), (0.0, 0.0));
}

#[test]
fn scaled_rotation() {
    // r·R(θ): eigenvalues r·e^{±iθ}, also after an orthogonal similarity
    // inside a larger block-diagonal matrix.
    let (r, th) = (0.7f64, 1.1f64);
    let (s, c) = th.sin_cos();
    let a = Mat::from_fn(2, 2, |i, j| r * [[c, -s], [s, c]][i][j]);
    let want = [(r * c, r * s), (r * c, -r * s)];
    assert!(match_err(&eig(&a), &want) <= 4.0 * EPS);

    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let blocks = Mat::from_fn(6, 6, |i, j| match (i / 2 == j / 2, i / 2) {
        (true, 0) => r * [[c, -s], [s, c]][i % 2][j % 2],
        (true, 1) => 1.5 * [[c, s], [-s, c]][i % 2][j % 2],
        (true, _) => [[0.2, 0.0], [0.0, -0.3]][i % 2][j % 2],
        (false, _) => 0.0,
    });
    let a = similar(&blocks, &orthogonal(6, &mut rng));
    let want = [
        (r * c, r * s),
        (r * c, -r * s),
        (1.5 * c, 1.5 * s),
        (1.5 * c, -1.5 * s),
        (0.2, 0.0),
        (-0.3, 0.0),
    ];
    let err = match_err(&eig(&a), &want);
    assert!(err <= 100.0 * EPS, "{err:e}");
}

#[test]
fn cyclic_permutation_needs_exceptional_shifts() {
    // The cyclic shift is Hessenberg and orthogonal; its trailing 2×2
    // gives the shifts 0, 0, and an unshifted QR step leaves it unchanged:
    // only the exceptional shifts make progress. λₖ = e^{2πik/n}.
    for n in 2..=12 {
        let a = Mat::from_fn(n, n, |i, j| {
            f64::from(u8::from(i == j + 1 || (i == 0 && j == n - 1)))
        });
        let want: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let (s, c) = (2.0 * std::f64::consts::PI * k as f64 / n as f64).sin_cos();
                (c, s)
            })
            .collect();
        let z = eig(&a);
        let err = match_err(&z, &want);
        assert!(err <= 100.0 * n as f64 * EPS, "n = {n}: {err:e}");
        let rho = z.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);
        assert!(
            (rho - 1.0).abs() <= 100.0 * n as f64 * EPS,
            "n = {n}: ρ = {rho}"
        );
    }
}

#[test]
fn companion_of_known_roots() {
    // (x − 1)(x − 2)⋯(x − 6) = x⁶ − 21x⁵ + 175x⁴ − 735x³ + 1624x² − 1764x + 720.
    // Its roots are ill-conditioned: a relative perturbation ε of the
    // coefficients moves root r by ≈ ε Σ|cⱼ|rʲ/|p'(r)| ≈ 3e-12 at r = 4,
    // so the tolerance is 1e-10 (measured: ~1e-12).
    let c = [720.0, -1764.0, 1624.0, -735.0, 175.0, -21.0];
    let n = c.len();
    let a = Mat::from_fn(n, n, |i, j| {
        if j == n - 1 {
            -c[i]
        } else {
            f64::from(u8::from(i == j + 1))
        }
    });
    let want: Vec<(f64, f64)> = (1..=n).map(|k| (k as f64, 0.0)).collect();
    let z = eig(&a);
    let err = match_err(&z, &want);
    eprintln!("companion of (x − 1)⋯(x − 6): max root error {err:.2e}");
    assert!(err <= 1e-10, "{err:e} {z:?}");
    assert!(z.iter().all(|z| z.1 == 0.0), "{z:?}");
}

#[test]
fn jordan_block() {
    // J = λ₀I + N (N the shift) is defective: a perturbation of size δ
    // moves its eigenvalues by ≈ δ^{1/n}. As given it is triangular and
    // exact; after an orthogonal similarity the rounding errors
    // δ ~ n·ε‖J‖ of forming QJQᵀ (and of our reduction) leave
    // |λ − λ₀| ≲ (1e3·n·ε‖J‖_F)^{1/n}, while their mean — trace/n,
    // which similarity preserves — is still accurate to rounding.
    let (n, l0) = (5, 0.5);
    let j = Mat::from_fn(n, n, |r, c| {
        if r == c {
            l0
        } else {
            f64::from(u8::from(c == r + 1))
        }
    });
    assert_eq!(eig(&j), vec![(l0, 0.0); n]);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..5 {
        let a = similar(&j, &orthogonal(n, &mut rng));
        let z = eig(&a);
        let bound = (1e3 * n as f64 * EPS * fro(&a)).powf(1.0 / n as f64);
        let worst = z.iter().map(|z| (z.0 - l0).hypot(z.1)).fold(0.0, f64::max);
        eprintln!("Jordan 5×5: max |λ − λ₀| = {worst:.2e} (bound {bound:.2e})");
        assert!(worst <= bound, "{worst:e} > {bound:e}: {z:?}");
        let mean_re = z.iter().map(|z| z.0).sum::<f64>() / n as f64;
        let mean_im = z.iter().map(|z| z.1).sum::<f64>() / n as f64;
        assert!((mean_re - l0).abs() <= 1e3 * EPS, "{mean_re}");
        assert!(mean_im.abs() <= 1e3 * EPS, "{mean_im}");
    }
}

#[test]
fn zero_subdiagonal_deflates() {
    // Upper Hessenberg with h(3, 2) = 0: the spectrum is that of the
    // two diagonal blocks, whatever couples them above.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let n = 7;
    let a = Mat::from_fn(n, n, |i, j| {
        if i > j + 1 || (i, j) == (3, 2) {
            0.0
        } else {
            rng.random_range(-1.0..1.0)
        }
    });
    let top = a.as_ref().submatrix(0, 0, 3, 3).to_owned();
    let bottom = a.as_ref().submatrix(3, 3, 4, 4).to_owned();
    let mut want = faer_eig(&top);
    want.extend(faer_eig(&bottom));
    let err = match_err(&eig(&a), &want);
    assert!(err <= 1e3 * n as f64 * EPS * fro(&a), "{err:e}");
}

/// A lightly damped closed loop in the paper's regime, |λ| ≈ 0.9996:
/// 2×2 blocks [[a, b], [c, a]] with bc < 0 (eigenvalues a ± i√(−bc),
/// non-normal for |b| ≠ |c|), coupled block-upper-triangularly, with the
/// modes ≥ 0.03 rad apart as a structure's are. ρ is computed from the
/// stored entries, |λ|² = a² − bc, so it is exact to rounding.
///
/// * As built (already Hessenberg; every block splits off at once):
///   ρ to 2ε.
/// * Rows and columns permuted (exact, and now a full reduction and QR
///   iteration): ρ to 4e-15 absolute (measured ≤ 1.6e-15, faer ≤ 1.8e-15).
/// * Hidden by an orthogonal similarity: forming QBQᵀ in floating point
///   already moves ρ by ~n·ε‖B‖_F (faer is off by as much as ours), so
///   the bound is 4·n·ε‖A‖_F, against the exact ρ and against faer.
#[test]
fn lightly_damped_closed_loop() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut worst = [0.0f64; 3];
    for _ in 0..50 {
        let m = rng.random_range(1..=8usize);
        let n = 2 * m;
        let mut blk = Mat::<f64>::zeros(n, n);
        let mut rho = 0.0f64;
        for k in 0..m {
            let r = 0.9996 - rng.random_range(0.0..0.002);
            let th: f64 = 0.02 + 0.06 * k as f64 + rng.random_range(0.0..0.03);
            let g = rng.random_range(0.5..2.0);
            let (s, c) = th.sin_cos();
            let (a, b, cc) = (r * c, -r * s * g, r * s / g);
            blk[(2 * k, 2 * k)] = a;
            blk[(2 * k + 1, 2 * k + 1)] = a;
            blk[(2 * k, 2 * k + 1)] = b;
            blk[(2 * k + 1, 2 * k)] = cc;
            rho = rho.max(a.mul_add(a, -(b * cc)).sqrt());
            for j in 2 * k + 2..n {
                blk[(2 * k, j)] = rng.random_range(-0.05..0.05);
                blk[(2 * k + 1, j)] = rng.random_range(-0.05..0.05);
            }
        }
        let rho_of = |z: &[(f64, f64)]| z.iter().map(|z| z.0.hypot(z.1)).fold(0.0, f64::max);

        let ours = rho_of(&eig(&blk));
        worst[0] = worst[0].max((ours - rho).abs());
        assert!((ours - rho).abs() <= 2.0 * EPS, "n = {n}: {ours} vs {rho}");

        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            perm.swap(i, rng.random_range(0..=i));
        }
        let a = Mat::from_fn(n, n, |i, j| blk[(perm[i], perm[j])]);
        let ours = rho_of(&eig(&a));
        worst[1] = worst[1].max((ours - rho).abs());
        assert!((ours - rho).abs() <= 4e-15, "n = {n}: {ours} vs {rho}");

        let a = similar(&blk, &orthogonal(n, &mut rng));
        let (ours, theirs) = (rho_of(&eig(&a)), rho_of(&faer_eig(&a)));
        let tol = 4.0 * n as f64 * EPS * fro(&a);
        worst[2] = worst[2].max((ours - rho).abs());
        assert!((ours - rho).abs() <= tol, "n = {n}: {ours} vs {rho}");
        assert!(
            (ours - theirs).abs() <= tol,
            "n = {n}: {ours} vs faer {theirs}"
        );
    }
    eprintln!(
        "lightly damped: max |ρ − ρ_exact| = {:.2e} (block form), {:.2e} (permuted), {:.2e} (orthogonally hidden)",
        worst[0], worst[1], worst[2]
    );
}
