//! The certificate's last test for [`crate::coupled_spectrum`]: every
//! root's backward error and disk, the count by pairwise disjoint disks,
//! and ρ's enclosure (the module docs of `coupled_spectrum.rs` derive it).

use faer::c64;

use crate::{Result, SimError};

/// Largest backward error β / ‖A‖_F accepted (a converged root has ~1e-16).
pub const BACKWARD_TOLERANCE: f64 = 1e-12;

/// Widest enclosure of ρ (its half-width), relative to max(1, ρ). A root
/// at the rounding floor of a loop with large gains (‖A‖_F ~ 1e5: β ~
/// 1e-10 absolute) and κ ~ 1e3 has a first-order error ~1e-7, the dense
/// solver's too; the stability verdict is separately checked against the
/// bound by the caller.
pub const ACCURACY: f64 = 1e-6;

/// Widest disk of any one root, relative to max(1, |λ|): past it the
/// first-order disk is not trusted (module docs).
pub const ROOT_LIMIT: f64 = 1e-4;

/// The certified spectrum of a [`crate::CoupledLoop`].
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledSpectrum {
    /// All n + 2q eigenvalues, a complex one with its conjugate, no order.
    pub eigenvalues: Vec<c64>,
    /// max |λ|.
    pub spectral_radius: f64,
    /// The widest disk radius: a (first-order) bound on every eigenvalue's
    /// error.
    pub error_bound: f64,
    /// The half-width of ρ's enclosure [maxᵢ(|λᵢ| − rᵢ), maxᵢ(|λᵢ| + rᵢ)]
    /// about `spectral_radius`: a (first-order) bound on ρ's error, at most
    /// [`ACCURACY`]·max(1, ρ) and at most `error_bound` (to rounding).
    pub spectral_radius_bound: f64,
    /// The largest backward error β / ‖A‖_F of a root.
    pub backward_error: f64,
}

pub(crate) fn uncertified(reason: String) -> SimError {
    SimError::Uncertified { reason }
}

/// One tracked root: λ, whether it is real (from a real start: the
/// iteration stays real), β / ‖A‖_F and its disk's radius.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Root {
    pub(crate) lambda: c64,
    pub(crate) real: bool,
    pub(crate) backward: f64,
    pub(crate) radius: f64,
}

/// The count and disjointness test of the module docs.
pub(crate) fn certify(roots: &[Root], norm: f64) -> Result<CoupledSpectrum> {
    let mut disks: Vec<(c64, f64)> = Vec::with_capacity(roots.len());
    let (mut bound, mut backward) = (0.0f64, 0.0f64);
    for (k, root) in roots.iter().enumerate() {
        let lambda = if root.lambda.im < 0.0 {
            root.lambda.conj()
        } else {
            root.lambda
        };
        let scale = lambda.norm().max(1.0);
        // NaN fails every comparison: written so that it is refused.
        let good = lambda.re.is_finite()
            && lambda.im.is_finite()
            && root.backward <= BACKWARD_TOLERANCE
            && root.radius <= ROOT_LIMIT * scale;
        if !good {
            return Err(uncertified(format!(
                "root {k} (from an uncoupled eigenvalue, {} of {}): λ = {lambda}, backward \
                 error {:.1e} of ‖A‖ = {norm:.3e}, error bound {:.1e}",
                k + 1,
                roots.len(),
                root.backward,
                root.radius
            )));
        }
        if !root.real && lambda.im <= root.radius {
            return Err(uncertified(format!(
                "root {k}: λ = {lambda} met its conjugate (within {:.1e})",
                root.radius
            )));
        }
        bound = bound.max(root.radius);
        backward = backward.max(root.backward);
        disks.push((lambda, root.radius));
    }
    // Pairwise disjoint: sorted by left edge, each disk against those that
    // start before it ends.
    disks.sort_by(|a, b| (a.0.re - a.1).total_cmp(&(b.0.re - b.1)));
    for (k, &(c, rad)) in disks.iter().enumerate() {
        for &(d, rad_d) in &disks[k + 1..] {
            if d.re - rad_d > c.re + rad {
                break;
            }
            if (c - d).norm() <= rad + rad_d {
                return Err(uncertified(format!(
                    "two roots met: {c} and {d} (within {:.1e}): roots moved far or \
                     eigenvalues (nearly) repeat",
                    rad + rad_d
                )));
            }
        }
    }
    let mut eigenvalues = Vec::with_capacity(2 * roots.len());
    for root in roots {
        eigenvalues.push(root.lambda);
        if !root.real {
            eigenvalues.push(root.lambda.conj());
        }
    }
    let spectral_radius = eigenvalues.iter().map(|z| z.norm()).fold(0.0, f64::max);
    // ρ's enclosure: the largest eigenvalue modulus is in some disk.
    let (low, high) = roots.iter().fold((0.0f64, 0.0f64), |(lo, hi), root| {
        let m = root.lambda.norm();
        (lo.max(m - root.radius), hi.max(m + root.radius))
    });
    let spectral_radius_bound = (high - spectral_radius).max(spectral_radius - low);
    // NaN fails the comparison: refused.
    let tight = spectral_radius_bound <= ACCURACY * spectral_radius.max(1.0);
    if !tight {
        return Err(uncertified(format!(
            "ρ = {spectral_radius} is enclosed only within {spectral_radius_bound:.1e} \
             ([{low}, {high}]): its root is too ill-conditioned"
        )));
    }
    Ok(CoupledSpectrum {
        eigenvalues,
        spectral_radius,
        error_bound: bound,
        spectral_radius_bound,
        backward_error: backward,
    })
}
