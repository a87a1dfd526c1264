//! The modal-decoupling bound of a [`Designer`]'s discrete problem (proof
//! in docs/search.md).
//!
//! It applies when the Designer's own A and Q (the one ZOH, the weights the
//! DARE is solved with) are block-diagonal — the states split into blocks
//! (the modes of a modal model, {ηᵢ, η̇ᵢ}) that neither A nor Q couples — and
//! each block's rows of B have rank one, Bᵢ = γᵢ gᵢᵀ (the modal inputs gᵢ
//! of the locations). With R ⪰ ρ·I (ρ = λ_min(R)) the block's own
//! one-input problem has the Riccati solution Pᵢ(s) = DARE(Aᵢ, γᵢ, Qᵢ, 1/s),
//! s = Σ_{t∈S} g²ᵢₜ/ρ, non-increasing in s. It is tabulated on a geometric
//! grid of s, point by point when first needed, and looked up at the grid
//! point at or above s: a lower bound, since Pᵢ does not increase.

use std::sync::OnceLock;

use faer::Mat;
use quell_criterion::{Criterion, ModalRiccati};
use quell_lqr::{dare, DareOptions};

use crate::Designer;

/// Grid ratio: consecutive points of s differ by 0.5 %.
const RATIO: f64 = 1.005;
/// Decades of s below the largest any placement reaches.
const DECADES_BELOW: f64 = 12.0;
/// Decades above it, for a mode given a share of R (s / share).
const DECADES_ABOVE: f64 = 3.0;

/// One block of states and its single-input problem.
struct Mode {
    states: Vec<usize>,
    a: Mat<f64>,
    gamma: Mat<f64>,
    q: Mat<f64>,
    /// g²ₜ/ρ per location (0-based).
    weight: Vec<f64>,
    /// The grid's lowest point; point j is lo·RATIOʲ.
    lo: f64,
    table: Vec<OnceLock<Option<Mat<f64>>>>,
}

/// The modal-decoupling bound of one designer (see the module docs).
pub struct ModalBound {
    modes: Vec<Mode>,
    initial_state: Vec<f64>,
    options: DareOptions,
    /// k, the most actuators a placement has.
    count: usize,
}

/// Union–find root of `i`.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl Mode {
    fn point(&self, j: usize) -> f64 {
        self.lo * RATIO.powi(j as i32)
    }

    /// The first grid point at or above `s`; `None` above the grid.
    fn index(&self, s: f64) -> Option<usize> {
        if s <= self.lo {
            return Some(0);
        }
        let mut j = ((s / self.lo).ln() / RATIO.ln()).ceil().max(0.0) as usize;
        while j < self.table.len() && self.point(j) < s {
            j += 1;
        }
        (j < self.table.len()).then_some(j)
    }

    /// Pᵢ at the grid point at or above `s` (the next point up where a
    /// solve fails: Pᵢ does not increase, so it is still a lower bound).
    fn lower(&self, s: f64, options: &DareOptions, solves: impl Fn()) -> Option<Mat<f64>> {
        let first = self.index(s)?;
        (first..self.table.len()).find_map(|j| {
            self.table[j]
                .get_or_init(|| {
                    solves();
                    let r = Mat::from_fn(1, 1, |_, _| 1.0 / self.point(j));
                    dare(
                        self.a.as_ref(),
                        self.gamma.as_ref(),
                        self.q.as_ref(),
                        r.as_ref(),
                        options,
                    )
                    .ok()
                    .map(|d| d.p)
                })
                .clone()
        })
    }
}

/// One node's view for the criterion: sᵢ per mode.
struct Node<'a> {
    bound: &'a ModalBound,
    s: Vec<f64>,
    solves: &'a std::sync::atomic::AtomicUsize,
}

impl ModalRiccati for Node<'_> {
    fn initial_state(&self) -> &[f64] {
        &self.bound.initial_state
    }
    fn modes(&self) -> usize {
        self.bound.modes.len()
    }
    fn states(&self, mode: usize) -> &[usize] {
        &self.bound.modes[mode].states
    }
    fn riccati(&self, mode: usize, share: f64) -> Option<Mat<f64>> {
        if share.is_nan() || share <= 0.0 || share > 1.0 {
            return None;
        }
        let m = &self.bound.modes[mode];
        let count = || {
            self.solves
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        };
        m.lower(self.s[mode] / share, &self.bound.options, count)
    }
}

impl ModalBound {
    /// The bound of `designer`'s problem, or `None` when its A and Q do not
    /// split into blocks with rank-one inputs (a physical chain, a full
    /// damping matrix), R is not positive definite, or no block is driven.
    pub fn of(designer: &Designer) -> Option<Self> {
        let d = designer.discrete();
        let q = designer.spec().weights().q();
        let (n, locations) = (d.states(), d.inputs());
        let rho = designer.relaxed_weight();
        if rho.is_nan() || rho <= 0.0 || n == 0 {
            return None;
        }
        let mut parent: Vec<usize> = (0..n).collect();
        for i in 0..n {
            for j in 0..n {
                if d.a[(i, j)] != 0.0 || q[(i, j)] != 0.0 {
                    let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                    parent[a] = b;
                }
            }
        }
        let mut blocks: Vec<Vec<usize>> = Vec::new();
        let mut of_root = vec![usize::MAX; n];
        for i in 0..n {
            let r = root(&mut parent, i);
            if of_root[r] == usize::MAX {
                of_root[r] = blocks.len();
                blocks.push(Vec::new());
            }
            blocks[of_root[r]].push(i);
        }
        let count = designer.spec().weights().r().nrows();
        let mut modes = Vec::with_capacity(blocks.len());
        for states in blocks {
            let dim = states.len();
            let col = |t: usize| -> Vec<f64> { states.iter().map(|&i| d.b[(i, t)]).collect() };
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let widest = (0..locations)
                .map(|t| (t, norm(&col(t))))
                .fold((0, 0.0), |b, c| if c.1 > b.1 { c } else { b });
            let gamma: Vec<f64> = if widest.1 > 0.0 {
                col(widest.0).iter().map(|x| x / widest.1).collect()
            } else {
                vec![0.0; dim]
            };
            let mut weight = Vec::with_capacity(locations);
            for t in 0..locations {
                let c = col(t);
                let g: f64 = c.iter().zip(&gamma).map(|(x, y)| x * y).sum();
                let residual = norm(
                    &c.iter()
                        .zip(&gamma)
                        .map(|(x, y)| x - g * y)
                        .collect::<Vec<_>>(),
                );
                // Rank one to rounding, else the block is not one-input.
                if residual > 1e-12 * widest.1 {
                    return None;
                }
                weight.push(g * g / rho);
            }
            let mut top = weight.clone();
            top.sort_by(|a, b| b.total_cmp(a));
            let hi: f64 = top.iter().take(count).sum();
            let (lo, points) = if hi > 0.0 {
                let lo = hi * 10f64.powf(-DECADES_BELOW);
                let span = (DECADES_BELOW + DECADES_ABOVE) * std::f64::consts::LN_10;
                (lo, (span / RATIO.ln()).ceil() as usize + 1)
            } else {
                (0.0, 0)
            };
            modes.push(Mode {
                a: Mat::from_fn(dim, dim, |i, j| d.a[(states[i], states[j])]),
                gamma: Mat::from_fn(dim, 1, |i, _| gamma[i]),
                q: Mat::from_fn(dim, dim, |i, j| q[(states[i], states[j])]),
                states,
                weight,
                lo,
                table: (0..points).map(|_| OnceLock::new()).collect(),
            });
        }
        if modes.iter().all(|m| m.table.is_empty()) {
            return None;
        }
        Some(Self {
            modes,
            initial_state: designer.spec().initial_state().to_vec(),
            options: *designer.spec().options(),
            count,
        })
    }

    /// The modes (blocks of states).
    pub fn modes(&self) -> usize {
        self.modes.len()
    }

    /// A lower bound on `criterion`'s J of every placement F ∪ S with
    /// S ⊆ `pool`, |S| = `remaining` (locations 1-based, F = `fixed`): each
    /// mode takes its own best `remaining` of the pool (a relaxation), its
    /// sᵢ is rounded up onto the grid, and the criterion combines the
    /// modes' Riccati matrices ([`Criterion::modal_bound`]). `solves`
    /// counts the single-mode Riccati solves the lookups made. `None` when
    /// the criterion has no modal bound.
    pub fn node(
        &self,
        criterion: &dyn Criterion,
        fixed: &[usize],
        pool: &[usize],
        remaining: usize,
        solves: &std::sync::atomic::AtomicUsize,
    ) -> Option<f64> {
        let remaining = remaining.min(self.count);
        let s = self
            .modes
            .iter()
            .map(|m| {
                let w = |l: usize| m.weight.get(l.wrapping_sub(1)).copied().unwrap_or(0.0);
                let mut best = vec![0.0f64; remaining];
                for &l in pool {
                    let v = w(l);
                    // Insert into the descending list of the `remaining` largest.
                    if let Some(pos) = best.iter().position(|&b| v > b) {
                        best.insert(pos, v);
                        best.pop();
                    }
                }
                fixed.iter().map(|&l| w(l)).sum::<f64>() + best.iter().sum::<f64>()
            })
            .collect();
        criterion.modal_bound(&Node {
            bound: self,
            s,
            solves,
        })
    }
}
