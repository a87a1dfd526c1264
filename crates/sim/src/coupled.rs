//! A small loop coupled to many decoupled second-order modes:
//! [`coupled_output_stats`], for a controller run on a model with more
//! modes than it was designed on (the added modes of a spillover
//! validation), where the dense loop matrix would be mostly zeros.

use faer::{Mat, MatRef};

use crate::fold::finite;
use crate::matrix::{dense, mat_vec};
use crate::rows::OutputStats;
use crate::{Result, SimError};

/// Samples per chunk of stored trajectory: the outputs of a chunk are one
/// matrix product per block (x and z of 128 samples: some 10 KB per 10 states).
const CHUNK: usize = 128;

/// The loop x(k+1) = Φ x(k) + T S z(k) (n core states) coupled to q
/// decoupled 2×2 modes z_i(k+1) = M_i z_i(k) + F_i E x(k), z = [z_0; …; z_{q−1}],
/// z_i two entries: the drive F E (2q × n) and the feedback T S (n × 2q)
/// as low-rank factors.
#[derive(Debug, Clone, Copy)]
pub struct CoupledLoop<'a> {
    /// Φ, n × n.
    pub phi: MatRef<'a, f64>,
    /// M_i row-major, [m₀₀, m₀₁, m₁₀, m₁₁], one per mode.
    pub modes: &'a [[f64; 4]],
    /// E (r × n) and F (2q × r): the modes' drive F (E x).
    pub drive: (MatRef<'a, f64>, MatRef<'a, f64>),
    /// S (s × 2q) and T (n × s): the core's feedback T (S z); `None` for
    /// none (a cascade: the core does not see the modes).
    pub feedback: Option<(MatRef<'a, f64>, MatRef<'a, f64>)>,
}

impl CoupledLoop<'_> {
    /// The loop as one dense matrix on [x; z]: [[Φ, T S], [F E, blkdiag(M_i)]]
    /// (for its eigenvalues, or as the reference of the split simulation).
    pub fn dense(&self) -> Mat<f64> {
        let (n, q2) = (self.phi.nrows(), 2 * self.modes.len());
        let fe = self.drive.1 * self.drive.0;
        let ts = self.feedback.map(|(sm, tm)| tm * sm);
        Mat::from_fn(n + q2, n + q2, |i, j| match (i < n, j < n) {
            (true, true) => self.phi[(i, j)],
            (true, false) => ts.as_ref().map_or(0.0, |m| m[(i, j - n)]),
            (false, true) => fe[(i - n, j)],
            (false, false) => {
                let (a, b) = (i - n, j - n);
                if a / 2 == b / 2 {
                    self.modes[a / 2][2 * (a % 2) + b % 2]
                } else {
                    0.0
                }
            }
        })
    }
}

/// One output block y = C_x x + C_z z (m × n and m × 2q; `None`: zero).
#[derive(Debug, Clone, Copy)]
pub struct CoupledOutput<'a> {
    /// Over the core states.
    pub core: Option<MatRef<'a, f64>>,
    /// Over the modes' states.
    pub modes: Option<MatRef<'a, f64>>,
}

/// Per output block, over k = 0 … N−1 (N = `steps`) of the
/// [`CoupledLoop`] from x(0), z(0): Σₖ Σᵢ |yᵢ(k)|, Σₖ Σᵢ yᵢ(k)² and
/// maxₖ maxᵢ |yᵢ(k)| — what [`crate::output_stats`] gives of the dense loop
/// on [x; z], to rounding (tested to 1e-12 relative), at
/// n² + 2q·(r + s + 2) + n·s multiply–adds per step instead of (n + 2q)², the outputs by one
/// matrix product per block and chunk of samples.
///
/// Fails with [`SimError::Dimension`] when the sizes do not fit together
/// (Φ square, one M per pair of z, E r × n, F 2q × r, S s × 2q, T n × s, the
/// blocks' parts n and 2q columns with equal rows) and with
/// [`SimError::NonFinite`] for NaN or ±∞ anywhere.
pub fn coupled_output_stats(
    system: &CoupledLoop<'_>,
    blocks: &[CoupledOutput<'_>],
    x0: &[f64],
    z0: &[f64],
    steps: usize,
) -> Result<Vec<OutputStats>> {
    let (n, q2) = (system.phi.nrows(), 2 * system.modes.len());
    check(system, blocks, x0, z0)?;
    let (e, f) = system.drive;
    let r = e.nrows();
    let phi = dense(system.phi);
    let columns = |m: MatRef<'_, f64>| -> Vec<f64> {
        (0..m.ncols())
            .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
            .collect()
    };
    let (e, f) = (columns(e), columns(f));
    let (s_t, t, s) = match system.feedback {
        Some((s_m, t_m)) => (columns(s_m), columns(t_m), s_m.nrows()),
        None => (Vec::new(), Vec::new(), 0),
    };
    let mut x = x0.to_vec();
    let mut z = z0.to_vec();
    let (mut u, mut v) = (vec![0.0; r], vec![0.0; s]);
    let mut next = vec![0.0; n];
    let mut xs = Mat::<f64>::zeros(n, CHUNK);
    let mut zs = Mat::<f64>::zeros(q2, CHUNK);
    let mut ys: Vec<Mat<f64>> = blocks.iter().map(|b| Mat::zeros(rows(b), CHUNK)).collect();
    // Each block's modes part over its nonzero columns only: a displacement
    // reads a mode's η and not its η̇, half the product (with 2 000 modes,
    // most of the step's work).
    let compact: Vec<Option<Compact>> = blocks
        .iter()
        .map(|b| b.modes.and_then(Compact::of))
        .collect();
    let widest = compact.iter().flatten().map(|c| c.columns.len()).max();
    let mut gathered = Mat::<f64>::zeros(widest.unwrap_or(0), CHUNK);
    let mut stats = vec![OutputStats::default(); blocks.len()];
    let mut done = 0;
    while done < steps {
        let count = (steps - done).min(CHUNK);
        for t_k in 0..count {
            for (i, &xi) in x.iter().enumerate() {
                xs[(i, t_k)] = xi;
            }
            for (i, &zi) in z.iter().enumerate() {
                zs[(i, t_k)] = zi;
            }
            // u = E x, v = S z from the present sample, then both advance.
            product(&e, r, &x, &mut u);
            product(&s_t, s, &z, &mut v);
            mat_vec(&phi, n, &x, &mut next);
            for (col, &vj) in t.chunks_exact(n.max(1)).zip(&v) {
                for (o, &tij) in next.iter_mut().zip(col) {
                    *o += tij * vj;
                }
            }
            std::mem::swap(&mut x, &mut next);
            for (i, m) in system.modes.iter().enumerate() {
                let (a, b) = (z[2 * i], z[2 * i + 1]);
                let mut za = m[0] * a + m[1] * b;
                let mut zb = m[2] * a + m[3] * b;
                for (j, &uj) in u.iter().enumerate() {
                    za += f[2 * i + j * q2] * uj;
                    zb += f[2 * i + 1 + j * q2] * uj;
                }
                z[2 * i] = za;
                z[2 * i + 1] = zb;
            }
        }
        let (xs_c, zs_c) = (xs.as_ref().subcols(0, count), zs.as_ref().subcols(0, count));
        for (((block, y), stat), compact) in
            blocks.iter().zip(&mut ys).zip(&mut stats).zip(&compact)
        {
            let mut y = y.as_mut().subcols_mut(0, count);
            let mut first = true;
            let modes = match compact {
                // Every column zero: no modes part.
                Some(c) if c.columns.is_empty() => None,
                Some(c) => {
                    for (row, &j) in c.columns.iter().enumerate() {
                        for k in 0..count {
                            gathered[(row, k)] = zs[(j, k)];
                        }
                    }
                    let rows = c.columns.len();
                    let states = gathered.as_ref().subrows(0, rows).subcols(0, count);
                    Some((c.matrix.as_ref(), states))
                }
                None => block.modes.map(|c| (c, zs_c)),
            };
            let core = block.core.map(|c| (c, xs_c));
            for (c, states) in [core, modes].into_iter().flatten() {
                let accum = if first {
                    faer::Accum::Replace
                } else {
                    faer::Accum::Add
                };
                faer::linalg::matmul::matmul(y.as_mut(), accum, c, states, 1.0, faer::Par::Seq);
                first = false;
            }
            if first {
                // No part at all: zero outputs.
                y.fill(0.0);
            }
            for k in 0..count {
                let col = y.as_ref().col(k);
                let (mut abs, mut sq, mut max) = (0.0, 0.0, stat.max_abs);
                for &yi in col.iter() {
                    abs += yi.abs();
                    sq += yi * yi;
                    max = f64::max(max, yi.abs());
                }
                stat.sum_abs += abs;
                stat.sum_squares += sq;
                stat.max_abs = max;
            }
        }
        done += count;
    }
    Ok(stats)
}

/// An output block's modes part without its zero columns.
struct Compact {
    /// The nonzero columns, ascending.
    columns: Vec<usize>,
    /// C_z over them.
    matrix: Mat<f64>,
}

impl Compact {
    /// `None` when every column has a nonzero entry.
    fn of(c: MatRef<'_, f64>) -> Option<Self> {
        let columns: Vec<usize> = (0..c.ncols())
            .filter(|&j| (0..c.nrows()).any(|i| c[(i, j)] != 0.0))
            .collect();
        (columns.len() < c.ncols()).then(|| Self {
            matrix: Mat::from_fn(c.nrows(), columns.len(), |i, j| c[(i, columns[j])]),
            columns,
        })
    }
}

/// y = A x for column-major m × (x.len()) A.
fn product(a: &[f64], m: usize, x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (col, &xj) in a.chunks_exact(m.max(1)).zip(x) {
        for (yi, &aij) in y.iter_mut().zip(col) {
            *yi += aij * xj;
        }
    }
}

/// The rows of an output block (0 for one with no part).
fn rows(b: &CoupledOutput<'_>) -> usize {
    b.core.or(b.modes).map_or(0, |c| c.nrows())
}

/// A matrix of the wrong size.
fn dim(what: &'static str, expected: String, got: MatRef<'_, f64>) -> Result<()> {
    Err(SimError::Dimension {
        what,
        expected,
        got: format!("{}×{}", got.nrows(), got.ncols()),
    })
}

/// The loop's sizes fit together and every entry is finite.
pub(crate) fn check_loop(system: &CoupledLoop<'_>) -> Result<()> {
    let (n, q2) = (system.phi.nrows(), 2 * system.modes.len());
    if system.phi.ncols() != n {
        return dim("transition matrix", "square".into(), system.phi);
    }
    let (e, f) = system.drive;
    if e.ncols() != n {
        return dim("drive E", format!("{n} columns"), e);
    }
    if f.nrows() != q2 || f.ncols() != e.nrows() {
        return dim("drive F", format!("{q2}×{}", e.nrows()), f);
    }
    if let Some((s, t)) = system.feedback {
        if s.ncols() != q2 {
            return dim("feedback S", format!("{q2} columns"), s);
        }
        if t.nrows() != n || t.ncols() != s.nrows() {
            return dim("feedback T", format!("{n}×{}", s.nrows()), t);
        }
    }
    let mut matrices = vec![
        ("transition matrix", system.phi),
        ("drive", e),
        ("drive", f),
    ];
    if let Some((s, t)) = system.feedback {
        matrices.extend([("feedback", s), ("feedback", t)]);
    }
    if let Some((what, _)) = matrices.iter().find(|(_, m)| !finite(*m)) {
        return Err(SimError::NonFinite { what });
    }
    if !system.modes.iter().flatten().all(|v| v.is_finite()) {
        return Err(SimError::NonFinite { what: "modes" });
    }
    Ok(())
}

fn check(
    system: &CoupledLoop<'_>,
    blocks: &[CoupledOutput<'_>],
    x0: &[f64],
    z0: &[f64],
) -> Result<()> {
    check_loop(system)?;
    let (n, q2) = (system.phi.nrows(), 2 * system.modes.len());
    for b in blocks {
        let m = rows(b);
        for (part, cols) in [(b.core, n), (b.modes, q2)] {
            if let Some(c) = part {
                if c.nrows() != m || c.ncols() != cols {
                    return dim("output matrix", format!("{m}×{cols}"), c);
                }
                if !finite(c) {
                    return Err(SimError::NonFinite {
                        what: "output matrix",
                    });
                }
            }
        }
    }
    for (what, v, len) in [("initial state", x0, n), ("initial modes", z0, q2)] {
        if v.len() != len {
            return Err(SimError::Dimension {
                what,
                expected: format!("{len} entries"),
                got: format!("{} entries", v.len()),
            });
        }
        if !v.iter().all(|x| x.is_finite()) {
            return Err(SimError::NonFinite { what });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output_stats;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| scale * rng.random_range(-1.0..1.0))
    }

    /// Cascades and two-way couplings, every kind of block, horizons around
    /// the chunk: the dense loop's statistics by `output_stats` to 1e-12.
    #[test]
    fn agrees_with_the_dense_loop() {
        let mut rng = ChaCha8Rng::seed_from_u64(18);
        for (n, q, r, s) in [(4, 3, 1, 0), (12, 24, 2, 0), (6, 5, 2, 1), (24, 10, 1, 2)] {
            // A damped rotation per mode, a contracting core.
            let modes: Vec<[f64; 4]> = (0..q)
                .map(|i| {
                    let (th, rho) = (0.05 + 0.1 * i as f64, 0.99 - 0.002 * i as f64);
                    let (c, sn) = (rho * f64::cos(th), rho * f64::sin(th));
                    [c, -sn, sn, c]
                })
                .collect();
            let phi = Mat::from_fn(n, n, |i, j| {
                if i == j {
                    0.9
                } else {
                    0.2 / n as f64 * rng.random_range(-1.0..1.0)
                }
            });
            let (e, f) = (
                random(&mut rng, r, n, 1.0),
                random(&mut rng, 2 * q, r, 0.05),
            );
            let (sm, tm) = (
                random(&mut rng, s, 2 * q, 1.0),
                random(&mut rng, n, s, 1e-3),
            );
            let system = CoupledLoop {
                phi: phi.as_ref(),
                modes: &modes,
                drive: (e.as_ref(), f.as_ref()),
                feedback: (s > 0).then(|| (sm.as_ref(), tm.as_ref())),
            };
            let big = system.dense();
            let rho = quell_linalg::spectral_radius("loop", big.as_ref()).unwrap();
            assert!(rho < 1.0, "n {n}, q {q}: {rho}");
            let (cx, cz) = (random(&mut rng, 5, n, 1.0), random(&mut rng, 5, 2 * q, 1.0));
            let x0: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let z0: Vec<f64> = (0..2 * q).map(|_| rng.random_range(-1.0..1.0)).collect();
            let both = CoupledOutput {
                core: Some(cx.as_ref()),
                modes: Some(cz.as_ref()),
            };
            let core = CoupledOutput {
                core: Some(e.as_ref()),
                modes: None,
            };
            let modes_only = CoupledOutput {
                core: None,
                modes: Some(cz.as_ref()),
            };
            let wide = |c: Option<MatRef<'_, f64>>, m: usize, at: usize, cols: usize| {
                Mat::from_fn(m, n + 2 * q, |i, j| match c {
                    Some(c) if j >= at && j < at + cols => c[(i, j - at)],
                    _ => 0.0,
                })
            };
            let mut z = x0.clone();
            z.extend(&z0);
            for steps in [0, 1, 127, 128, 129, 1000] {
                let got = coupled_output_stats(&system, &[both, core, modes_only], &x0, &z0, steps)
                    .unwrap();
                let full = Mat::from_fn(5, n + 2 * q, |i, j| {
                    if j < n {
                        cx[(i, j)]
                    } else {
                        cz[(i, j - n)]
                    }
                });
                let want = output_stats(
                    big.as_ref(),
                    &[
                        full.as_ref(),
                        wide(Some(e.as_ref()), r, 0, n).as_ref(),
                        wide(Some(cz.as_ref()), 5, n, 2 * q).as_ref(),
                    ],
                    &z,
                    steps,
                )
                .unwrap();
                for (b, (g, w)) in got.iter().zip(&want).enumerate() {
                    let case = format!("n {n}, q {q}, s {s}, {steps} steps, block {b}");
                    crate::stats::tests::close(*g, *w, &case);
                }
            }
        }
    }

    #[test]
    fn rejects_what_does_not_fit() {
        let phi = Mat::<f64>::identity(2, 2);
        let e = Mat::<f64>::zeros(1, 2);
        let f = Mat::<f64>::zeros(2, 1);
        let modes = [[0.5, 0.0, 0.0, 0.5]];
        let ok = CoupledLoop {
            phi: phi.as_ref(),
            modes: &modes,
            drive: (e.as_ref(), f.as_ref()),
            feedback: None,
        };
        assert!(coupled_output_stats(&ok, &[], &[1.0, 0.0], &[0.0, 0.0], 5).is_ok());
        let bad_f = Mat::<f64>::zeros(3, 1);
        let bad = CoupledLoop {
            drive: (e.as_ref(), bad_f.as_ref()),
            ..ok
        };
        assert!(matches!(
            coupled_output_stats(&bad, &[], &[1.0, 0.0], &[0.0, 0.0], 5),
            Err(SimError::Dimension {
                what: "drive F",
                ..
            })
        ));
        assert!(matches!(
            coupled_output_stats(&ok, &[], &[1.0, 0.0], &[0.0], 5),
            Err(SimError::Dimension {
                what: "initial modes",
                ..
            })
        ));
        let nan = [[f64::NAN, 0.0, 0.0, 0.5]];
        let bad = CoupledLoop { modes: &nan, ..ok };
        assert!(matches!(
            coupled_output_stats(&bad, &[], &[1.0, 0.0], &[0.0, 0.0], 5),
            Err(SimError::NonFinite { what: "modes" })
        ));
    }
}
