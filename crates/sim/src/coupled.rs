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

/// One output block of [`coupled_output_stats`].
#[derive(Debug, Clone, Copy)]
pub enum CoupledOutput<'a> {
    /// y = C_x x + C_z z (m × n and m × 2q; `None`: zero).
    Rows {
        /// Over the core states.
        core: Option<MatRef<'a, f64>>,
        /// Over the modes' states.
        modes: Option<MatRef<'a, f64>>,
    },
    /// y = y_a + y_b of two `Rows` blocks (their indices in the list, equal
    /// rows): its statistics without a product of its own (the whole
    /// displacement of a spillover validation from its kept and added
    /// parts).
    Sum(usize, usize),
}

/// Per output block, over k = 0 … N−1 (N = `steps`) of the
/// [`CoupledLoop`] from x(0), z(0): Σₖ Σᵢ |yᵢ(k)|, Σₖ Σᵢ yᵢ(k)² and
/// maxₖ maxᵢ |yᵢ(k)| — what [`crate::output_stats`] gives of the dense loop
/// on [x; z], to rounding (tested to 1e-12 relative), at
/// n² + 2q·(r + s + 2) + n·s multiply–adds per step instead of (n + 2q)²,
/// plus the outputs by one matrix product per `Rows` block and chunk of
/// samples over the block's nonzero columns only (a displacement reads a
/// mode's η, not its η̇), and one addition per row of a `Sum` block.
///
/// Fails with [`SimError::Dimension`] when the sizes do not fit together
/// (Φ square, one M per pair of z, E r × n, F 2q × r, S s × 2q, T n × s, the
/// blocks' parts n and 2q columns with equal rows, a `Sum` of two `Rows`
/// blocks of equal rows) and with [`SimError::NonFinite`] for NaN or
/// ±∞ anywhere.
pub fn coupled_output_stats(
    system: &CoupledLoop<'_>,
    blocks: &[CoupledOutput<'_>],
    x0: &[f64],
    z0: &[f64],
    steps: usize,
) -> Result<Vec<OutputStats>> {
    check(system, blocks, x0, z0)?;
    let simulation = Simulation::new(system, blocks, x0, z0);
    Ok(pulp::Arch::new().dispatch(Run { simulation, steps }))
}

/// The loop laid out for its steps: the modes' 2×2s and drive as one
/// array per entry (the update then runs across the modes in SIMD lanes),
/// the outputs' buffers one contiguous column-major chunk each.
struct Simulation<'a> {
    n: usize,
    q: usize,
    r: usize,
    s: usize,
    /// Φ (n × n), E (r × n), T (n × s) column-major.
    phi: Vec<f64>,
    e: Vec<f64>,
    t: Vec<f64>,
    /// S's columns of the modes' first and second entries (s × q each).
    s_first: Vec<f64>,
    s_second: Vec<f64>,
    /// M_i's entries, one array each (q).
    m: [Vec<f64>; 4],
    /// F's rows of the modes' first and second entries, input j at j·q.
    f_first: Vec<f64>,
    f_second: Vec<f64>,
    x: Vec<f64>,
    /// The modes' first and second entries.
    za: Vec<f64>,
    zb: Vec<f64>,
    blocks: Vec<Block<'a>>,
}

/// An output block as the simulation forms it.
enum Block<'a> {
    Rows {
        rows: usize,
        /// The core and modes parts (boxed: a `Sum` is two indices).
        parts: Box<[Option<Part<'a>>; 2]>,
        /// y over a chunk, rows × CHUNK column-major.
        y: Vec<f64>,
    },
    Sum(usize, usize),
}

impl<'a> Simulation<'a> {
    fn new(system: &CoupledLoop<'_>, blocks: &[CoupledOutput<'a>], x0: &[f64], z0: &[f64]) -> Self {
        let (n, q) = (system.phi.nrows(), system.modes.len());
        let (e, f) = system.drive;
        let r = e.nrows();
        let columns = |m: MatRef<'_, f64>| -> Vec<f64> {
            (0..m.ncols())
                .flat_map(|j| (0..m.nrows()).map(move |i| m[(i, j)]))
                .collect()
        };
        let (s_first, s_second, t, s) = match system.feedback {
            Some((s_m, t_m)) => {
                let half = |c: usize| {
                    (0..q)
                        .flat_map(|i| (0..s_m.nrows()).map(move |a| s_m[(a, 2 * i + c)]))
                        .collect::<Vec<f64>>()
                };
                (half(0), half(1), columns(t_m), s_m.nrows())
            }
            None => (Vec::new(), Vec::new(), Vec::new(), 0),
        };
        let f_rows = |c: usize| -> Vec<f64> {
            (0..r)
                .flat_map(|j| (0..q).map(move |i| f[(2 * i + c, j)]))
                .collect()
        };
        let entry = |k: usize| system.modes.iter().map(|m| m[k]).collect::<Vec<f64>>();
        Self {
            n,
            q,
            r,
            s,
            phi: dense(system.phi),
            e: columns(e),
            t,
            s_first,
            s_second,
            m: [entry(0), entry(1), entry(2), entry(3)],
            f_first: f_rows(0),
            f_second: f_rows(1),
            x: x0.to_vec(),
            za: (0..q).map(|i| z0[2 * i]).collect(),
            zb: (0..q).map(|i| z0[2 * i + 1]).collect(),
            blocks: blocks
                .iter()
                .map(|b| match *b {
                    CoupledOutput::Rows { core, modes } => {
                        let rows = rows(blocks, b);
                        Block::Rows {
                            rows,
                            // Each part over its nonzero columns only: a
                            // displacement reads a mode's η and not its η̇,
                            // half the product (with 2 000 modes, most of
                            // the step's work); the kept modes' the same.
                            parts: Box::new([core.map(Part::of), modes.map(Part::of)]),
                            y: vec![0.0; rows * CHUNK],
                        }
                    }
                    CoupledOutput::Sum(a, c) => Block::Sum(a, c),
                })
                .collect(),
        }
    }
}

/// The simulation as a pulp operation: compiled for the instruction set
/// found at run time, so that the steps' loops over states and modes and
/// the statistics' lanes are AVX2 or AVX-512 vectors (SSE2 otherwise).
struct Run<'a> {
    simulation: Simulation<'a>,
    steps: usize,
}

impl pulp::WithSimd for Run<'_> {
    type Output = Vec<OutputStats>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Vec<OutputStats> {
        let Run {
            mut simulation,
            steps,
        } = self;
        simulation.run(steps)
    }
}

impl Simulation<'_> {
    #[inline(always)]
    fn run(&mut self, steps: usize) -> Vec<OutputStats> {
        let (n, q) = (self.n, self.q);
        let q2 = 2 * q;
        let (mut u, mut v) = (vec![0.0; self.r], vec![0.0; self.s]);
        let mut next = vec![0.0; n];
        let (mut na, mut nb) = (vec![0.0; q], vec![0.0; q]);
        let mut xs = vec![0.0; n * CHUNK];
        let mut zs = vec![0.0; q2 * CHUNK];
        let widest = |side: usize| {
            self.blocks
                .iter()
                .filter_map(|b| match b {
                    Block::Rows { parts, .. } => parts[side].as_ref(),
                    Block::Sum(..) => None,
                })
                .map(|p| p.columns.as_ref().map_or(0, Vec::len))
                .max()
                .unwrap_or(0)
        };
        let mut gathered = [vec![0.0; widest(0) * CHUNK], vec![0.0; widest(1) * CHUNK]];
        let mut sum = vec![0.0; self.blocks.iter().map(block_rows).max().unwrap_or(0) * CHUNK];
        let mut stats = vec![OutputStats::default(); self.blocks.len()];
        let mut done = 0;
        while done < steps {
            let count = (steps - done).min(CHUNK);
            for t_k in 0..count {
                xs[t_k * n..(t_k + 1) * n].copy_from_slice(&self.x);
                let zt = &mut zs[t_k * q2..(t_k + 1) * q2];
                for i in 0..q {
                    zt[2 * i] = self.za[i];
                    zt[2 * i + 1] = self.zb[i];
                }
                self.step(&mut u, &mut v, &mut next, (&mut na, &mut nb));
            }
            let states = [
                MatRef::from_column_major_slice(&xs[..n * count], n, count),
                MatRef::from_column_major_slice(&zs[..q2 * count], q2, count),
            ];
            for block in &mut self.blocks {
                if let Block::Rows { rows, parts, y } = block {
                    form(*rows, parts, states, &mut gathered, &mut y[..*rows * count]);
                }
            }
            for (block, stat) in self.blocks.iter().zip(&mut stats) {
                match *block {
                    Block::Rows { rows, ref y, .. } => add_values(stat, &y[..rows * count]),
                    Block::Sum(a, c) => {
                        // Both are row blocks of equal rows (checked).
                        let (Block::Rows { rows, y: ya, .. }, Block::Rows { y: yc, .. }) =
                            (&self.blocks[a], &self.blocks[c])
                        else {
                            continue;
                        };
                        let len = rows * count;
                        let out = &mut sum[..len];
                        for ((o, &p), &w) in out.iter_mut().zip(&ya[..len]).zip(&yc[..len]) {
                            *o = p + w;
                        }
                        add_values(stat, out);
                    }
                }
            }
            done += count;
        }
        stats
    }

    /// One step: u = E x, v = S z from the present sample, then both
    /// advance, x ← Φ x + T v and z_i ← M_i z_i + F_i u.
    #[inline(always)]
    fn step(
        &mut self,
        u: &mut [f64],
        v: &mut [f64],
        next: &mut [f64],
        (na, nb): (&mut Vec<f64>, &mut Vec<f64>),
    ) {
        let (n, q, r, s) = (self.n, self.q, self.r, self.s);
        u.fill(0.0);
        for (col, &xj) in self.e.chunks_exact(r.max(1)).zip(&self.x) {
            for (ub, &ebj) in u.iter_mut().zip(col) {
                *ub += ebj * xj;
            }
        }
        v.fill(0.0);
        for i in 0..q * usize::from(s > 0) {
            let (first, second) = (
                &self.s_first[i * s..(i + 1) * s],
                &self.s_second[i * s..(i + 1) * s],
            );
            let (a, b) = (self.za[i], self.zb[i]);
            for ((va, &sa), &sb) in v.iter_mut().zip(first).zip(second) {
                *va += sa * a + sb * b;
            }
        }
        mat_vec(&self.phi, n, &self.x, next);
        for (col, &va) in self.t.chunks_exact(n.max(1)).zip(v.iter()) {
            for (o, &tia) in next.iter_mut().zip(col) {
                *o += tia * va;
            }
        }
        self.x.copy_from_slice(next);
        let [m0, m1, m2, m3] = &self.m;
        for i in 0..q {
            let (a, b) = (self.za[i], self.zb[i]);
            na[i] = m0[i] * a + m1[i] * b;
            nb[i] = m2[i] * a + m3[i] * b;
        }
        for (j, &uj) in u.iter().enumerate() {
            let (fa, fb) = (
                &self.f_first[j * q..(j + 1) * q],
                &self.f_second[j * q..(j + 1) * q],
            );
            for (o, &fij) in na.iter_mut().zip(fa) {
                *o += fij * uj;
            }
            for (o, &fij) in nb.iter_mut().zip(fb) {
                *o += fij * uj;
            }
        }
        std::mem::swap(&mut self.za, na);
        std::mem::swap(&mut self.zb, nb);
    }
}

/// The rows a block's outputs have (a sum: its first part's).
fn block_rows(block: &Block<'_>) -> usize {
    match block {
        Block::Rows { rows, .. } => *rows,
        Block::Sum(..) => 0,
    }
}

/// y = C_x x + C_z z over a chunk of samples (`states`: x's and z's),
/// each part over its nonzero columns (gathered).
#[inline(always)]
fn form(
    rows: usize,
    parts: &[Option<Part<'_>>; 2],
    states: [MatRef<'_, f64>; 2],
    gathered: &mut [Vec<f64>; 2],
    y: &mut [f64],
) {
    let count = states[0].ncols();
    let mut out = faer::MatMut::from_column_major_slice_mut(y, rows, count);
    let mut first = true;
    for side in 0..2 {
        let Some(part) = &parts[side] else {
            continue;
        };
        let from = states[side];
        let at = match &part.columns {
            // Every column zero: no product.
            Some(columns) if columns.is_empty() => continue,
            Some(columns) => {
                let width = columns.len();
                let buffer = &mut gathered[side][..width * count];
                for k in 0..count {
                    for (row, &j) in columns.iter().enumerate() {
                        buffer[row + k * width] = from[(j, k)];
                    }
                }
                MatRef::from_column_major_slice(&*buffer, width, count)
            }
            None => from,
        };
        let accum = if first {
            faer::Accum::Replace
        } else {
            faer::Accum::Add
        };
        faer::linalg::matmul::matmul(out.as_mut(), accum, part.matrix(), at, 1.0, faer::Par::Seq);
        first = false;
    }
    if first {
        // No part at all: zero outputs.
        out.fill(0.0);
    }
}

/// One part (core or modes) of an output block, without its zero columns.
struct Part<'a> {
    /// The nonzero columns, ascending; `None` when every column has a
    /// nonzero entry (the part is then used as given).
    columns: Option<Vec<usize>>,
    /// The part over them (`None`: `given`).
    compact: Option<Mat<f64>>,
    given: MatRef<'a, f64>,
}

impl<'a> Part<'a> {
    fn of(c: MatRef<'a, f64>) -> Self {
        let columns: Vec<usize> = (0..c.ncols())
            .filter(|&j| (0..c.nrows()).any(|i| c[(i, j)] != 0.0))
            .collect();
        if columns.len() == c.ncols() {
            return Self {
                columns: None,
                compact: None,
                given: c,
            };
        }
        Self {
            compact: Some(Mat::from_fn(c.nrows(), columns.len(), |i, j| {
                c[(i, columns[j])]
            })),
            columns: Some(columns),
            given: c,
        }
    }

    fn matrix(&self) -> MatRef<'_, f64> {
        self.compact.as_ref().map_or(self.given, |m| m.as_ref())
    }
}

/// Adds the values (a chunk's outputs, every sample) to `stat`, in eight
/// independent lanes: no chain of dependent additions or maxima.
#[inline(always)]
fn add_values(stat: &mut OutputStats, values: &[f64]) {
    let (mut abs, mut sq, mut max) = ([0.0f64; 8], [0.0f64; 8], [stat.max_abs; 8]);
    let mut chunks = values.chunks_exact(8);
    for c in &mut chunks {
        for l in 0..8 {
            let a = c[l].abs();
            abs[l] += a;
            sq[l] += c[l] * c[l];
            max[l] = f64::max(max[l], a);
        }
    }
    for (l, &v) in chunks.remainder().iter().enumerate() {
        abs[l] += v.abs();
        sq[l] += v * v;
        max[l] = f64::max(max[l], v.abs());
    }
    stat.sum_abs += abs.iter().sum::<f64>();
    stat.sum_squares += sq.iter().sum::<f64>();
    stat.max_abs = max.iter().fold(stat.max_abs, |m, &x| f64::max(m, x));
}

/// The rows of an output block (0 for one with no part).
fn rows(blocks: &[CoupledOutput<'_>], b: &CoupledOutput<'_>) -> usize {
    match *b {
        CoupledOutput::Rows { core, modes } => core.or(modes).map_or(0, |c| c.nrows()),
        CoupledOutput::Sum(a, _) => blocks.get(a).map_or(0, |a| rows(&[], a)),
    }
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
    for (k, b) in blocks.iter().enumerate() {
        let (core, modes) = match *b {
            CoupledOutput::Rows { core, modes } => (core, modes),
            CoupledOutput::Sum(a, c) => {
                let of_rows = |i: usize| match blocks.get(i) {
                    Some(block @ CoupledOutput::Rows { .. }) => Some(rows(blocks, block)),
                    _ => None,
                };
                match (of_rows(a), of_rows(c)) {
                    (Some(ra), Some(rc)) if ra == rc => continue,
                    _ => {
                        return Err(SimError::Dimension {
                            what: "output sum",
                            expected: format!("two row blocks of equal rows (block {k})"),
                            got: format!("blocks {a} and {c}"),
                        })
                    }
                }
            }
        };
        let m = rows(blocks, b);
        for (part, cols) in [(core, n), (modes, q2)] {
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
            let both = CoupledOutput::Rows {
                core: Some(cx.as_ref()),
                modes: Some(cz.as_ref()),
            };
            let core = CoupledOutput::Rows {
                core: Some(e.as_ref()),
                modes: None,
            };
            let modes_only = CoupledOutput::Rows {
                core: None,
                modes: Some(cz.as_ref()),
            };
            // Over the core alone (its first column zero, compacted), and
            // `both` again as the sum of that and `modes_only`.
            let mut cx0 = cx.clone();
            cx0.col_mut(0).fill(0.0);
            let core_only = CoupledOutput::Rows {
                core: Some(cx0.as_ref()),
                modes: None,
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
                let got = coupled_output_stats(
                    &system,
                    &[both, core, modes_only, core_only, CoupledOutput::Sum(3, 2)],
                    &x0,
                    &z0,
                    steps,
                )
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
                // At most 4 blocks a pass: the other two by a second one.
                let more = output_stats(
                    big.as_ref(),
                    &[
                        wide(Some(cx0.as_ref()), 5, 0, n).as_ref(),
                        Mat::from_fn(5, n + 2 * q, |i, j| if j == 0 { 0.0 } else { full[(i, j)] })
                            .as_ref(),
                    ],
                    &z,
                    steps,
                )
                .unwrap();
                let want: Vec<OutputStats> = want.into_iter().chain(more).collect();
                assert_eq!((got.len(), want.len()), (5, 5));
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
        // A sum of a sum, of a block past the end, or of blocks of
        // different rows.
        let one = Mat::<f64>::zeros(1, 2);
        let two = Mat::<f64>::zeros(2, 2);
        fn block(c: &Mat<f64>) -> CoupledOutput<'_> {
            CoupledOutput::Rows {
                core: Some(c.as_ref()),
                modes: None,
            }
        }
        for blocks in [
            vec![block(&one), CoupledOutput::Sum(0, 1)],
            vec![block(&one), CoupledOutput::Sum(0, 2)],
            vec![block(&one), block(&two), CoupledOutput::Sum(0, 1)],
        ] {
            assert!(matches!(
                coupled_output_stats(&ok, &blocks, &[1.0, 0.0], &[0.0, 0.0], 5),
                Err(SimError::Dimension {
                    what: "output sum",
                    ..
                })
            ));
        }
        let fine = [block(&one), block(&one), CoupledOutput::Sum(0, 1)];
        assert!(coupled_output_stats(&ok, &fine, &[1.0, 0.0], &[0.0, 0.0], 5).is_ok());
        let nan = [[f64::NAN, 0.0, 0.0, 0.5]];
        let bad = CoupledLoop { modes: &nan, ..ok };
        assert!(matches!(
            coupled_output_stats(&bad, &[], &[1.0, 0.0], &[0.0, 0.0], 5),
            Err(SimError::NonFinite { what: "modes" })
        ));
    }
}
