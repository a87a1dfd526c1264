//! Norms, spectral radius and small checks shared by the numerical crates.

use faer::{MatMut, MatRef};

use crate::eigen::{eigenvalues_small_in_place, SMALL_MAX};
use crate::{LinalgError, Result};

/// The induced 1-norm, ‖A‖₁ = maxⱼ Σᵢ |aᵢⱼ| (largest absolute column sum).
///
/// faer's `norm_l1` is the entrywise sum; the matrix exponential's error
/// bounds need this induced norm.
pub fn norm_1(a: MatRef<'_, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The induced ∞-norm, ‖A‖∞ = maxᵢ Σⱼ |aᵢⱼ| (largest absolute row sum).
pub fn norm_inf(a: MatRef<'_, f64>) -> f64 {
    norm_1(a.transpose())
}

/// The Frobenius norm, ‖A‖_F = (Σᵢⱼ aᵢⱼ²)^½, computed without overflow by faer.
pub fn norm_fro(a: MatRef<'_, f64>) -> f64 {
    a.norm_l2()
}

/// ‖A − Aᵀ‖_F / max(‖A‖_F, tiny): the relative asymmetry of a square matrix.
pub fn asymmetry(a: MatRef<'_, f64>) -> f64 {
    let n = a.nrows().min(a.ncols());
    let mut acc = 0.0f64;
    for j in 0..n {
        for i in 0..j {
            let d = a[(i, j)] - a[(j, i)];
            acc += 2.0 * d * d;
        }
    }
    acc.sqrt() / norm_fro(a).max(f64::MIN_POSITIVE)
}

/// Replaces a square matrix by its symmetric part, (A + Aᵀ)/2.
///
/// Riccati iterations drift out of symmetry by rounding; restoring it keeps
/// the iterate on the manifold the theory lives on.
pub fn symmetrise_in_place(mut a: MatMut<'_, f64>) {
    let n = a.nrows().min(a.ncols());
    for j in 0..n {
        for i in 0..j {
            let m = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = m;
            a[(j, i)] = m;
        }
    }
}

/// `true` when every entry is finite.
pub fn is_finite(a: MatRef<'_, f64>) -> bool {
    first_non_finite(a).is_none()
}

/// Fails with [`LinalgError::NonFinite`] naming `what` and the first bad entry.
pub fn ensure_finite(what: &'static str, a: MatRef<'_, f64>) -> Result<()> {
    match first_non_finite(a) {
        None => Ok(()),
        Some((row, col)) => Err(LinalgError::NonFinite { what, row, col }),
    }
}

/// Fails with [`LinalgError::NotSquare`] unless `a` is square.
pub fn ensure_square(what: &'static str, a: MatRef<'_, f64>) -> Result<()> {
    if a.nrows() == a.ncols() {
        Ok(())
    } else {
        Err(LinalgError::NotSquare {
            what,
            rows: a.nrows(),
            cols: a.ncols(),
        })
    }
}

/// Fails with [`LinalgError::DimensionMismatch`] unless `a` is `rows × cols`.
pub fn ensure_shape(
    what: &'static str,
    a: MatRef<'_, f64>,
    rows: usize,
    cols: usize,
) -> Result<()> {
    if a.nrows() == rows && a.ncols() == cols {
        Ok(())
    } else {
        Err(LinalgError::DimensionMismatch {
            what,
            expected_rows: rows,
            expected_cols: cols,
            rows: a.nrows(),
            cols: a.ncols(),
        })
    }
}

fn first_non_finite(a: MatRef<'_, f64>) -> Option<(usize, usize)> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Some((i, j));
            }
        }
    }
    None
}

/// The spectral radius ρ(A) = maxᵢ |λᵢ(A)|, with |λ| = hypot(re λ, im λ).
///
/// Up to [`SMALL_MAX`]×[`SMALL_MAX`] the eigenvalues come from
/// [`eigenvalues_small_in_place`] on a stack copy: no allocation, and
/// faster than faer's solver at these sizes (the `spectral_radius/*`
/// benches; docs/performance.md has the numbers). Above, and in the (unobserved) case that
/// its QR iteration does not converge, they come from faer's general solver.
///
/// Returns [`LinalgError::NotSquare`] or [`LinalgError::NonFinite`] for bad
/// input and [`LinalgError::EigenNoConvergence`] if no eigenvalue solver
/// converges; ρ of the 0×0 matrix is 0.
pub fn spectral_radius(what: &'static str, a: MatRef<'_, f64>) -> Result<f64> {
    ensure_square(what, a)?;
    ensure_finite(what, a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(0.0);
    }
    // Stack buffers sized to the matrix's class: zeroing 8 KB for a 4×4 costs
    // a tenth of its eigenvalue solve.
    let small = match n {
        1..=8 => small_spectral_radius::<8>(a),
        9..=SMALL_MAX => small_spectral_radius::<SMALL_MAX>(a),
        _ => None,
    };
    if let Some(rho) = small {
        return Ok(rho);
    }
    let eig = a
        .eigenvalues()
        .map_err(|_| LinalgError::EigenNoConvergence { what })?;
    Ok(eig.iter().map(|z| z.re.hypot(z.im)).fold(0.0, f64::max))
}

/// The eigenvalues of a square matrix as (re, im) pairs, in no particular
/// order: [`eigenvalues_small_in_place`] up to [`SMALL_MAX`], faer's general
/// solver above (and if the small QR iteration does not converge), as in
/// [`spectral_radius`]. Errors as for [`spectral_radius`].
pub fn eigenvalues(what: &'static str, a: MatRef<'_, f64>) -> Result<Vec<(f64, f64)>> {
    ensure_square(what, a)?;
    ensure_finite(what, a)?;
    let n = a.nrows();
    if n <= SMALL_MAX {
        let mut buf: Vec<f64> = Vec::with_capacity(n * n);
        for j in 0..n {
            buf.extend((0..n).map(|i| a[(i, j)]));
        }
        let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
        if eigenvalues_small_in_place(&mut buf, n, &mut re, &mut im) {
            return Ok(re.into_iter().zip(im).collect());
        }
    }
    let eig = a
        .eigenvalues()
        .map_err(|_| LinalgError::EigenNoConvergence { what })?;
    Ok(eig.iter().map(|z| (z.re, z.im)).collect())
}

/// ρ from eigenvalues (re, im): maxᵢ hypot(reᵢ, imᵢ), 0 for none.
pub fn radius_of(eigenvalues: &[(f64, f64)]) -> f64 {
    eigenvalues
        .iter()
        .map(|(r, i)| r.hypot(*i))
        .fold(0.0, f64::max)
}

/// ρ(a) by [`eigenvalues_small_in_place`] on an M×M stack buffer (n ≤ M);
/// `None` if the QR iteration does not converge.
fn small_spectral_radius<const M: usize>(a: MatRef<'_, f64>) -> Option<f64> {
    let n = a.nrows();
    let mut buf = [[0.0f64; M]; M];
    let buf = &mut buf.as_flattened_mut()[..n * n];
    for j in 0..n {
        for i in 0..n {
            buf[i + j * n] = a[(i, j)];
        }
    }
    let (mut re, mut im) = ([0.0f64; M], [0.0f64; M]);
    let (re, im) = (&mut re[..n], &mut im[..n]);
    eigenvalues_small_in_place(buf, n, re, im).then(|| {
        re.iter()
            .zip(im)
            .map(|(r, i)| r.hypot(*i))
            .fold(0.0, f64::max)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn induced_norms_match_hand_values() {
        let a = mat![[1.0, -7.0], [-2.0, 3.0]];
        assert_eq!(norm_1(a.as_ref()), 10.0);
        assert_eq!(norm_inf(a.as_ref()), 8.0);
        assert!((norm_fro(a.as_ref()) - 63.0f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn spectral_radius_of_rotation_scaled() {
        // 0.9 × rotation by 30°: eigenvalues 0.9·e^{±iπ/6}.
        let (s, c) = (std::f64::consts::FRAC_PI_6).sin_cos();
        let a = mat![[0.9 * c, -0.9 * s], [0.9 * s, 0.9 * c]];
        let rho = spectral_radius("a", a.as_ref()).unwrap_or(f64::NAN);
        assert!((rho - 0.9).abs() < 1e-14, "{rho}");
    }

    /// Block-diagonal rotations r·R(θ) have eigenvalues r·e^{±iθ}: both
    /// paths (the small QR at n = 8, faer's at n = 40) find all of them.
    #[test]
    fn eigenvalues_of_scaled_rotations() {
        for blocks in [4usize, 20] {
            let n = 2 * blocks;
            let mut a = faer::Mat::<f64>::zeros(n, n);
            let mut want = Vec::new();
            for b in 0..blocks {
                let (r, t) = (0.5 + 0.02 * b as f64, 0.1 * (1 + b) as f64);
                let (s, c) = t.sin_cos();
                let i = 2 * b;
                a[(i, i)] = r * c;
                a[(i, i + 1)] = -r * s;
                a[(i + 1, i)] = r * s;
                a[(i + 1, i + 1)] = r * c;
                want.push((r * c, r * s));
                want.push((r * c, -r * s));
            }
            let mut got = eigenvalues("a", a.as_ref()).unwrap_or_default();
            assert_eq!(got.len(), n);
            let key = |z: &(f64, f64)| {
                (z.0 * 1e9).round() as i64 * 1_000_000_000 + (z.1 * 1e9).round() as i64
            };
            got.sort_by_key(key);
            want.sort_by_key(key);
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g.0 - w.0).abs() < 1e-13 && (g.1 - w.1).abs() < 1e-13,
                    "{g:?} vs {w:?}"
                );
            }
            let rho = radius_of(&got);
            assert!(
                (rho - (0.5 + 0.02 * (blocks - 1) as f64)).abs() < 1e-13,
                "{rho}"
            );
            let sr = spectral_radius("a", a.as_ref()).unwrap_or(f64::NAN);
            assert!((rho - sr).abs() <= 1e-15, "{rho} vs {sr}");
        }
        assert!(eigenvalues("a", faer::Mat::<f64>::zeros(2, 3).as_ref()).is_err());
    }

    #[test]
    fn symmetrise_and_asymmetry() {
        let mut a = mat![[1.0, 2.0], [4.0, 3.0]];
        assert!(asymmetry(a.as_ref()) > 0.1);
        symmetrise_in_place(a.as_mut());
        assert_eq!(a[(0, 1)], 3.0);
        assert_eq!(a[(1, 0)], 3.0);
        assert_eq!(asymmetry(a.as_ref()), 0.0);
    }

    #[test]
    fn checks_name_the_entry() {
        let a = mat![[1.0, f64::NAN], [0.0, 1.0]];
        assert_eq!(
            ensure_finite("g", a.as_ref()),
            Err(LinalgError::NonFinite {
                what: "g",
                row: 0,
                col: 1
            })
        );
        let b = faer::Mat::<f64>::zeros(2, 3);
        assert!(matches!(
            ensure_square("g", b.as_ref()),
            Err(LinalgError::NotSquare {
                rows: 2,
                cols: 3,
                ..
            })
        ));
    }
}
