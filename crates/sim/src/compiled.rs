//! Pick a compiled size, pad with zero states, dispatch: the one place the
//! fixed-size kernels ([`crate::columns`], [`crate::rows`]) get their N.

use faer::MatRef;

/// The state sizes the fixed-size kernels are compiled for. Any other
/// n ≤ 32 is padded to the next one, at most (n+4)²/n² more work.
pub(crate) const SIZES: [usize; 10] = [2, 4, 6, 8, 12, 16, 20, 24, 28, 32];

/// The largest n the row kernels take; larger n take [`crate::fold`].
pub(crate) const ROW_MAX: usize = SIZES[SIZES.len() - 1];

/// Φ ⊕ 0 and x(0) ⊕ 0 at a compiled size, column-major.
///
/// The zero states stay zero under Φ ⊕ 0 and never feed the real ones, so a
/// kernel that reads only the first n states sees the unpadded problem.
pub(crate) struct Padded {
    /// The compiled size, one of [`SIZES`].
    pub size: usize,
    /// size × size, column-major.
    pub phi: Vec<f64>,
    /// size entries.
    pub x0: Vec<f64>,
}

/// Pads Φ (n×n) and x(0) to the smallest compiled size ≥ n that is at most
/// `max`; `None` for n = 0 or when there is none.
pub(crate) fn pad(phi: MatRef<'_, f64>, x0: &[f64], max: usize) -> Option<Padded> {
    let n = x0.len();
    let size = SIZES.iter().copied().find(|&s| s >= n && n > 0)?;
    if size > max {
        return None;
    }
    let mut padded = vec![0.0; size * size];
    for j in 0..n {
        for i in 0..n {
            padded[i + j * size] = phi[(i, j)];
        }
    }
    let mut x = x0.to_vec();
    x.resize(size, 0.0);
    Some(Padded {
        size,
        phi: padded,
        x0: x,
    })
}

/// A kernel compiled for the state size N and C independent row chains.
pub(crate) trait Kernel {
    /// What the kernel returns.
    type Output;
    /// Runs the kernel at N states (C chains for the row kernels: enough
    /// independent rows to cover the N-deep multiply–add latency, few enough
    /// to stay in the 16/32 vector registers).
    fn run<const N: usize, const C: usize>(self) -> Self::Output;
}

/// `kernel.run::<size, C>()` for a compiled size, `None` for any other.
#[inline(always)]
pub(crate) fn at_size<K: Kernel>(size: usize, kernel: K) -> Option<K::Output> {
    Some(match size {
        2 => kernel.run::<2, 4>(),
        4 => kernel.run::<4, 2>(),
        6 => kernel.run::<6, 2>(),
        8 => kernel.run::<8, 1>(),
        12 => kernel.run::<12, 1>(),
        16 => kernel.run::<16, 1>(),
        20 => kernel.run::<20, 1>(),
        24 => kernel.run::<24, 1>(),
        28 => kernel.run::<28, 1>(),
        32 => kernel.run::<32, 1>(),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pads_to_the_next_compiled_size() {
        let phi = faer::Mat::from_fn(3, 3, |i, j| (1 + i + 3 * j) as f64);
        let p = pad(phi.as_ref(), &[1.0, 2.0, 3.0], 32).unwrap();
        assert_eq!(p.size, 4);
        assert_eq!(p.x0, [1.0, 2.0, 3.0, 0.0]);
        for j in 0..4 {
            for i in 0..4 {
                let want = if i < 3 && j < 3 { phi[(i, j)] } else { 0.0 };
                assert_eq!(p.phi[i + 4 * j], want, "({i}, {j})");
            }
        }
        assert!(pad(phi.as_ref(), &[1.0, 2.0, 3.0], 2).is_none());
        let big = faer::Mat::<f64>::zeros(33, 33);
        assert!(pad(big.as_ref(), &[0.0; 33], 64).is_none());
        assert!(pad(faer::Mat::<f64>::zeros(0, 0).as_ref(), &[], 32).is_none());
    }

    #[test]
    fn every_compiled_size_dispatches_to_itself() {
        struct Size;
        impl Kernel for Size {
            type Output = (usize, usize);
            fn run<const N: usize, const C: usize>(self) -> (usize, usize) {
                (N, C)
            }
        }
        for s in SIZES {
            let (n, c) = at_size(s, Size).unwrap();
            assert_eq!(n, s);
            // Several chains only while they fit the 16 AVX2 registers.
            assert!(c == 1 || (c > 1 && c * n <= 16), "{c} chains of {n} rows");
        }
        assert!(at_size(3, Size).is_none());
    }
}
