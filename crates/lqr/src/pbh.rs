//! Why a Riccati solve failed: the Hautus (PBH) test of (A, B).
//!
//! (A, B) is stabilisable iff no eigenvalue λ of A with |λ| ≥ 1 has a left
//! eigenvector w (wᴴA = λwᴴ) with wᴴB = 0 (Hautus, 1969). A mode that no
//! actuator reaches and that does not decay — a rigid-body mode that no
//! patch moves, an undamped mode with a node at every actuator — makes the
//! doubling diverge or stall, and its own message ("did not converge in 64
//! steps") does not say why. On such a failure, [`unreachable()`] tests each
//! eigenvalue of A on or outside the unit circle and names the one no input
//! reaches, with the states that carry it.
//!
//! Numerically, for each cluster of eigenvalues with |λ| ≥ 1 − [`CANDIDATE`]
//! (within [`CLUSTER`] of each other: a rigid-body mode's zero-order hold is
//! a 2×2 Jordan block, whose computed eigenvalues split by ~√ε), at their
//! mean λ̄:
//!
//! 1. W: the left singular vectors of A − λ̄I with σ ≤ [`NULL_TOL`]·‖A‖₂, a
//!    basis of the left eigenvectors of the cluster (dimension d, the
//!    geometric multiplicity);
//! 2. the singular values of WᴴB (d × m), relative to ‖B‖₂: a direction y
//!    with ‖yᴴWᴴB‖ ≤ [`REACH_TOL`]·‖B‖₂ is a left eigenvector w = W y that no
//!    input reaches, and when d > m at least d − m directions are unreached
//!    whatever B is (m inputs cannot move d independent non-decaying modes).
//!
//! Measuring the reach relative to ‖B‖ (not ‖[A B]‖) keeps the test
//! independent of the sample time: B = Γ B_c is O(dt). Only a failed solve
//! is diagnosed, so the test never rejects a placement on its own: it only
//! replaces the failure's message when it finds the cause.

use faer::{c64, Mat, MatRef};

/// Eigenvalues with |λ| ≥ 1 − CANDIDATE are tested: on or outside the unit
/// circle, to the split of a Jordan block and the DARE's stability margin.
pub const CANDIDATE: f64 = 1e-7;

/// Eigenvalues closer than this are one cluster, tested once.
pub const CLUSTER: f64 = 1e-6;

/// σ(A − λ̄I) ≤ NULL_TOL·‖A‖₂: a left eigenvector direction of the cluster.
pub const NULL_TOL: f64 = 1e-6;

/// ‖wᴴB‖ ≤ REACH_TOL·‖B‖₂: no input reaches w.
pub const REACH_TOL: f64 = 1e-9;

/// Largest A diagnosed (a dense eigensolve and SVDs, on a failure only).
pub const MAX_STATES: usize = 800;

/// A non-decaying eigenvalue of A that no input reaches.
#[derive(Debug, Clone, PartialEq)]
pub struct Unreachable {
    /// λ (re, im), the cluster's mean.
    pub eigenvalue: (f64, f64),
    /// How many independent left eigenvectors of λ no input reaches.
    pub directions: usize,
    /// The largest ‖wᴴB‖ / ‖B‖₂ over those unit w (0 when d > m leaves
    /// directions no choice of B could reach).
    pub reach: f64,
    /// The states (0-based) that carry them: |wᵢ| ≥ 0.1·maxⱼ|wⱼ| in some
    /// unreached direction, ascending.
    pub states: Vec<usize>,
}

impl std::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (re, im) = self.eigenvalue;
        let modulus = re.hypot(im);
        // A real eigenvalue's cluster mean keeps a rounding-size imaginary part.
        if im.abs() <= 1e-12 * modulus.max(1.0) {
            write!(f, "the eigenvalue λ = {re:.9} of A (|λ| = {modulus:.9}) is")?;
        } else {
            write!(
                f,
                "the eigenvalues λ = {re:.9} ± {:.9}i of A (|λ| = {modulus:.9}) are",
                im.abs()
            )?;
        }
        let states: Vec<String> = self.states.iter().map(|s| (s + 1).to_string()).collect();
        let plural = |k: usize| if k == 1 { "" } else { "s" };
        write!(
            f,
            " reached by no input along {} direction{} (Hautus test: ‖wᴴB‖ ≤ {:.1e}·‖B‖ for \
             its left eigenvectors w), carried by state{} {} (1-based)",
            self.directions,
            plural(self.directions),
            self.reach,
            plural(states.len()),
            states.join(", ")
        )
    }
}

/// The first non-decaying eigenvalue of A that B does not reach, if any
/// (`None` also when A is larger than [`MAX_STATES`] or an eigensolve fails:
/// the caller keeps its own error then).
pub fn unreachable(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Option<Unreachable> {
    let n = a.nrows();
    if n == 0 || n > MAX_STATES || a.ncols() != n || b.nrows() != n {
        return None;
    }
    let eig = a.eigenvalues().ok()?;
    let a_norm = a.singular_values().ok()?.first().copied().unwrap_or(0.0);
    let b_norm = b.singular_values().ok()?.first().copied().unwrap_or(0.0);
    for lambda in clusters(&eig) {
        let shifted = Mat::<c64>::from_fn(n, n, |i, j| {
            let d = if i == j { lambda } else { c64::new(0.0, 0.0) };
            c64::new(a[(i, j)], 0.0) - d
        });
        let svd = shifted.svd().ok()?;
        let sigma = svd.S().column_vector();
        let null: Vec<usize> = (0..n)
            .filter(|&i| sigma[i].re <= NULL_TOL * a_norm)
            .collect();
        if null.is_empty() {
            continue;
        }
        let w = Mat::<c64>::from_fn(n, null.len(), |i, j| svd.U()[(i, null[j])]);
        if let Some(found) = unreached(w.as_ref(), b, b_norm, lambda) {
            return Some(found);
        }
    }
    None
}

/// The non-decaying eigenvalues' clusters, each by its mean.
fn clusters(eig: &[c64]) -> Vec<c64> {
    let mut out: Vec<(c64, usize)> = Vec::new();
    for &z in eig.iter().filter(|z| z.re.hypot(z.im) >= 1.0 - CANDIDATE) {
        match out
            .iter_mut()
            .find(|(c, k)| (*c / *k as f64 - z).norm() <= CLUSTER)
        {
            Some((sum, k)) => {
                *sum += z;
                *k += 1;
            }
            None => out.push((z, 1)),
        }
    }
    out.into_iter().map(|(sum, k)| sum / k as f64).collect()
}

/// Step 2 for one cluster with left eigenvector basis W (n × d).
fn unreached(
    w: MatRef<'_, c64>,
    b: MatRef<'_, f64>,
    b_norm: f64,
    lambda: c64,
) -> Option<Unreachable> {
    let (n, d, m) = (w.nrows(), w.ncols(), b.ncols());
    // WᴴB, d × m.
    let wb = Mat::<c64>::from_fn(d, m, |i, j| {
        (0..n).fold(c64::new(0.0, 0.0), |s, k| {
            s + w[(k, i)].conj() * c64::new(b[(k, j)], 0.0)
        })
    });
    let svd = wb.svd().ok()?;
    let sigma = svd.S().column_vector();
    let scale = if b_norm > 0.0 { b_norm } else { 1.0 };
    // Directions i ≥ min(d, m) have no singular value: unreached for any B.
    let low: Vec<usize> = (0..d)
        .filter(|&i| i >= m.min(d) || sigma[i].re <= REACH_TOL * scale)
        .collect();
    if low.is_empty() {
        return None;
    }
    let reach = low
        .iter()
        .filter(|&&i| i < m.min(d))
        .map(|&i| sigma[i].re / scale)
        .fold(0.0, f64::max);
    let mut states = Vec::new();
    for &i in &low {
        // The unreached left eigenvector W y, y = U_i of WᴴB's SVD.
        let z: Vec<f64> = (0..n)
            .map(|k| {
                (0..d)
                    .fold(c64::new(0.0, 0.0), |s, j| s + w[(k, j)] * svd.U()[(j, i)])
                    .norm()
            })
            .collect();
        let top = z.iter().copied().fold(0.0, f64::max);
        states.extend((0..n).filter(|&k| z[k] >= 0.1 * top));
    }
    states.sort_unstable();
    states.dedup();
    Some(Unreachable {
        eigenvalue: (lambda.re, lambda.im),
        directions: low.len(),
        reach,
        states,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two modes x = [η₁, η₂, η̇₁, η̇₂] with the ZOH of the mode at ω (0: a
    /// double integrator), inputs rows `b_rows` (modal forces, one per mode).
    fn modal(omegas: [f64; 2], zeta: f64, b_rows: [[f64; 2]; 2], dt: f64) -> (Mat<f64>, Mat<f64>) {
        let r = 2;
        let ac = Mat::from_fn(2 * r, 2 * r, |i, j| match (i < r, j < r) {
            (true, false) if j - r == i => 1.0,
            (false, true) if i - r == j => -omegas[j] * omegas[j],
            (false, false) if i == j => -2.0 * zeta * omegas[i - r],
            _ => 0.0,
        });
        let bc = Mat::from_fn(2 * r, 2, |i, j| if i < r { 0.0 } else { b_rows[i - r][j] });
        let (ad, gamma) =
            quell_linalg::zoh(ac.as_ref(), Mat::<f64>::identity(2 * r, 2 * r).as_ref(), dt)
                .unwrap();
        let bd = &gamma * &bc;
        (ad, bd)
    }

    #[test]
    fn a_rigid_mode_no_input_moves_is_named_with_its_states() {
        // Mode 1 rigid, unreached (row 0); mode 2 elastic, reached.
        let (a, b) = modal([0.0, 30.0], 0.01, [[0.0, 0.0], [1.0, 0.5]], 1e-3);
        let u = unreachable(a.as_ref(), b.as_ref()).expect("unreachable rigid mode");
        assert!((u.eigenvalue.0 - 1.0).abs() < 1e-12 && u.eigenvalue.1.abs() < 1e-12);
        assert_eq!(u.directions, 1);
        assert!(u.reach <= REACH_TOL);
        // The left eigenvector of a Jordan block [[1, dt], [0, 1]] is its η̇ row.
        assert_eq!(u.states, vec![2]);
    }

    #[test]
    fn two_rigid_modes_one_input_leave_one_direction_unreached() {
        // Translation and rotation of a free body, one force: rank 1 < 2.
        let (a, b0) = modal([0.0, 0.0], 0.0, [[1.0, 0.0], [0.3, 0.0]], 1e-3);
        let b = Mat::from_fn(4, 1, |i, _| b0[(i, 0)]);
        let u = unreachable(a.as_ref(), b.as_ref()).expect("two rigid modes, one input");
        assert_eq!(u.directions, 1);
        assert_eq!(u.reach, 0.0);
        // The unreached combination is −0.3 η̇₁ + η̇₂ (normalised): states 2, 3.
        assert_eq!(u.states, vec![2, 3]);
        // With two inputs both are reached: stabilisable, nothing to report.
        let (a, b) = modal([0.0, 0.0], 0.0, [[1.0, 0.0], [0.3, 1.0]], 1e-3);
        assert!(unreachable(a.as_ref(), b.as_ref()).is_none());
    }

    #[test]
    fn an_undamped_mode_at_a_node_is_unreachable_a_damped_one_is_not_tested() {
        // Mode 2 undamped (|λ| = 1) with no input: unreachable, at e^{±iω dt}.
        let (a, b) = modal([10.0, 30.0], 0.0, [[1.0, 0.0], [0.0, 0.0]], 1e-3);
        let u = unreachable(a.as_ref(), b.as_ref()).expect("undamped, unreached");
        let (re, im) = u.eigenvalue;
        assert!((re - (30e-3f64).cos()).abs() < 1e-9 && (im.abs() - (30e-3f64).sin()).abs() < 1e-9);
        // Its left eigenvector weighs η₂ ω = 30 times η̇₂: state 1, mode 2.
        assert_eq!(u.states, vec![1]);
        // Damped, it decays without control: stabilisable, not a candidate.
        let (a, b) = modal([10.0, 30.0], 0.01, [[1.0, 0.0], [0.0, 0.0]], 1e-3);
        assert!(unreachable(a.as_ref(), b.as_ref()).is_none());
    }

    #[test]
    fn a_weakly_but_truly_reached_mode_is_not_called_unreachable() {
        // A rigid mode reached by a modal force 1e-6 of the other's: B's
        // entries are O(dt²) = 5e-13 there, yet the reach is 1e-6 relative.
        let (a, b) = modal([0.0, 30.0], 0.01, [[1e-6, 0.0], [1.0, 0.0]], 1e-3);
        assert!(unreachable(a.as_ref(), b.as_ref()).is_none());
    }
}
