//! Step 1: balancing (LAPACK `dgebal`, scaling only).

use super::householder::{nrm2_max, SAFMIN, ULP};

/// LAPACK `dgebal` with job = 'S': A ← D⁻¹AD, dᵢ powers of two (exact).
pub(super) fn balance(a: &mut [f64], n: usize) {
    const FACTOR: f64 = 0.95;
    // dgebal's bounds: no scaled norm, entry or factor leaves [SFMIN2, SFMAX2].
    const SFMIN2: f64 = SAFMIN / ULP * 2.0;
    const SFMAX2: f64 = 1.0 / SFMIN2;
    // Each accepted step shrinks ‖col‖ + ‖row‖ by 5 %: this is reached only
    // if something is very wrong; the similarity is exact at any point.
    const MAX_SWEEPS: usize = 100;
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            // The norms and the largest entries in one pass each.
            let (mut c, mut ca) = nrm2_max(a[i * n..(i + 1) * n].iter().copied());
            let (mut r, mut ra) = nrm2_max(a[i..].iter().step_by(n).copied());
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0f64;
            let mut g = r / 2.0;
            while c < g && f.max(c).max(ca) < SFMAX2 && r.min(g).min(ra) > SFMIN2 {
                f *= 2.0;
                c *= 2.0;
                ca *= 2.0;
                r /= 2.0;
                g /= 2.0;
                ra /= 2.0;
            }
            g = c / 2.0;
            while g >= r && r.max(ra) < SFMAX2 && f.min(c).min(g).min(ca) > SFMIN2 {
                f /= 2.0;
                c /= 2.0;
                g /= 2.0;
                ca /= 2.0;
                r *= 2.0;
                ra *= 2.0;
            }
            // (dgebal also bounds the accumulated dᵢ to [SFMIN1, SFMAX1], for
            // the back-transformation of eigenvectors: not needed here.)
            if c + r >= FACTOR * s {
                continue;
            }
            changed = true;
            let g = 1.0 / f;
            for j in 0..n {
                a[i + j * n] *= g;
            }
            a[i * n..(i + 1) * n].iter_mut().for_each(|v| *v *= f);
        }
        if !changed {
            break;
        }
    }
}
