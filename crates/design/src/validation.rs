//! Spillover validation: each placement's controller, designed on the kept
//! modes, run on the same structure with more modes.
//!
//! The validation model x_v = [η_v; η̇_v] (2N states, N > r) has the nominal
//! model's r modes as its first r coordinates. The actuators drive every
//! validation mode (control spillover) and the sensors see every one
//! (observation spillover); the controller knows only its own r:
//!
//! ```text
//!     full state:  x_v(k+1) = (A_v − B_v K S) x_v(k),   S x_v = [η_1…r; η̇_1…r],
//!     LQG:         z = [x_v; x̂],  Φ = [[A_v, −B_v K], [L C_s,v, A − BK − L C_s]].
//! ```
//!
//! The ranked criterion (a criterion of the transient) scores the
//! validation loop's physical displacements from the same physical x(0);
//! `residual_share` = Σ|w_added| / (Σ|w_kept| + Σ|w_added|), the part of
//! Σ|w| carried by the added modes' contributions, all from one simulation.
//!
//! With modal damping A_v is block diagonal, one 2×2 block per mode
//! (checked entry by entry on the continuous A_v when the model is
//! prepared). Each mode is then held by its own exact 2×2 ZOH — no dense
//! exponential of 2N states — and the added modes are decoupled 2×2
//! recursions driven by u and, with a filter, seen through the sensors:
//! [`quell_sim::coupled_output_stats`] simulates the small loop (the kept
//! modes, and x̂) with them at a fraction of the dense loop's cost, and no
//! 2N × 2N matrix is formed per placement. With full state the loop is
//! block triangular as well (the controller reads only kept modes, which no
//! added mode drives), so its spectral radius is max(ρ(A_kept − B_kept K),
//! the added modes' own, fixed per study): no 2N × 2N eigensolve. With a
//! filter the added modes feed back through the sensors (rank ≤ sensors
//! one way, ≤ actuators the other), and ρ is that of the whole loop:
//! [`quell_sim::coupled_spectrum`] finds every one of its eigenvalues from
//! the uncoupled ones (the core's and each added mode's) with a residual
//! certificate and a count check, in O(N²) per placement. Where it cannot
//! certify (roots that moved far or met, a ρ within its error bound of 1)
//! the dense eigensolve decides, for a loop of at most
//! [`MAX_DENSE_STATES`] states; a larger one is refused naming
//! `validation.modes`, never given an uncertified ρ. A model whose damping
//! couples its modes is simulated densely and has the same limit.

use faer::{Mat, MatRef};
use quell_criterion::Criterion;
use quell_linalg::{spectral_radius, zoh, StateSpace};

use quell_sim::{
    coupled_output_stats, coupled_spectrum, CoupledLoop, CoupledOutput, OutputStats, SimError,
};

use crate::estimator::{LqgLoop, Sensors};
use crate::replay;
use crate::{DesignError, Result};

/// Most states of a validation loop handled as one dense matrix (faer's
/// eigensolve, some 10 n³ flops): a loop on a validation model whose
/// damping couples its modes (a dense ZOH, simulation and ρ), and the
/// fallback for a filter's loop whose structured spectrum is not certified.
/// Modally damped models have no such limit.
pub const MAX_DENSE_STATES: usize = 1200;

/// The structure with more modes, as the designer's caller builds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// ẋ_v = A_c x_v + B_c u with every location, y = C x_v the displacement
    /// outputs (the same outputs as the nominal model's), x_v = [η_v; η̇_v].
    pub model: StateSpace,
    /// x_v(0): the nominal x(0)'s physical state on the validation model.
    pub initial_state: Vec<f64>,
    /// The sensors on the validation model (the same kind and places as the
    /// estimator's), for an LQG design.
    pub sensors: Option<Sensors>,
    /// Whether the search ranks by the validation cost (`rank_by`).
    pub rank: bool,
}

/// What a placement's validation gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Validated {
    /// ρ of the validation loop < 1.
    pub stable: bool,
    /// ρ of the validation loop.
    pub spectral_radius: f64,
    /// The ranked criterion on the validation loop; `None` when unstable.
    pub cost: Option<f64>,
    /// Σ|w_added| / (Σ|w_kept| + Σ|w_added|); `None` when unstable.
    pub residual_share: Option<f64>,
}

/// A validation model discretised once.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    /// B_v (2N × L, every location).
    b: Mat<f64>,
    sensors: Option<Sensors>,
    x0: Vec<f64>,
    /// N coordinates of the validation model, r of the nominal one.
    big: usize,
    small: usize,
    form: Form,
    pub(crate) rank: bool,
}

/// How the validation model's A_v is held.
#[derive(Debug, Clone)]
enum Form {
    /// A_v dense (a damping that couples the modes): the dense loop.
    Dense {
        a: Mat<f64>,
        /// [D_v 0], [D_kept 0], [D_added 0] (outputs × 2N).
        c: Mat<f64>,
        kept: Mat<f64>,
        added: Mat<f64>,
    },
    /// A_v block diagonal by mode.
    Modal(Modal),
}

/// A validation model whose A_v is block diagonal by mode: mode i is the
/// pair of states (i, N + i).
#[derive(Debug, Clone)]
struct Modal {
    /// The kept modes' blocks as one matrix (2r × 2r, x = [η; η̇]).
    a_kept: Mat<f64>,
    /// Mode r + i's block of A_v, row-major.
    blocks: Vec<[f64; 4]>,
    /// ρ of all of them (of A_v's added block).
    spectral_radius: f64,
    /// The displacements over the kept states (outputs × 2r).
    c_kept: Mat<f64>,
    /// The displacements over the added modes' pairs (outputs × 2q, pair i
    /// = (η_{r+i}, η̇_{r+i})).
    c_added: Mat<f64>,
}

impl Modal {
    /// The per-mode ZOH of a block-diagonal continuous model at `dt`, and
    /// B_v = Γ B_c; `None` when some entry couples two modes.
    fn of(
        m: &StateSpace,
        (big, small): (usize, usize),
        dt: f64,
    ) -> Result<Option<(Self, Mat<f64>)>> {
        let mode = |s: usize| s % big;
        let a = m.a.as_ref();
        let coupled =
            (0..2 * big).any(|j| (0..2 * big).any(|i| mode(i) != mode(j) && a[(i, j)] != 0.0));
        if coupled {
            return Ok(None);
        }
        let locations = m.b.ncols();
        let mut b = Mat::<f64>::zeros(2 * big, locations);
        let mut a_kept = Mat::<f64>::zeros(2 * small, 2 * small);
        let mut blocks = Vec::with_capacity(big - small);
        let mut rho = 0.0f64;
        let identity = Mat::<f64>::identity(2, 2);
        for i in 0..big {
            let s = [i, big + i];
            let block = Mat::from_fn(2, 2, |p, q| a[(s[p], s[q])]);
            // The exact hold of this mode alone: e^{A_i dt} and ∫ e^{A_i t} dt.
            let (phi, gamma) = zoh(block.as_ref(), identity.as_ref(), dt)?;
            for l in 0..locations {
                let (bp, bv) = (m.b[(s[0], l)], m.b[(s[1], l)]);
                b[(s[0], l)] = gamma[(0, 0)] * bp + gamma[(0, 1)] * bv;
                b[(s[1], l)] = gamma[(1, 0)] * bp + gamma[(1, 1)] * bv;
            }
            if i < small {
                let k = [i, small + i];
                for p in 0..2 {
                    for q in 0..2 {
                        a_kept[(k[p], k[q])] = phi[(p, q)];
                    }
                }
            } else {
                rho = rho.max(spectral_radius("an added mode", phi.as_ref())?);
                blocks.push([phi[(0, 0)], phi[(0, 1)], phi[(1, 0)], phi[(1, 1)]]);
            }
        }
        let outputs = m.c.nrows();
        let c_kept = Mat::from_fn(outputs, 2 * small, |o, j| {
            m.c[(o, if j < small { j } else { big + j - small })]
        });
        let c_added = Mat::from_fn(outputs, 2 * (big - small), |o, j| {
            let i = small + j / 2;
            m.c[(o, if j % 2 == 0 { i } else { big + i })]
        });
        Ok(Some((
            Self {
                a_kept,
                blocks,
                spectral_radius: rho,
                c_kept,
                c_added,
            },
            b,
        )))
    }
}

impl Validation {
    /// Checks it against the nominal model (`states` = 2r, `locations`,
    /// its displacement outputs `outputs`) and discretises at `dt`; errors
    /// name `validation` (`validation.modes` for a model too large).
    pub(crate) fn prepare(
        self,
        states: usize,
        locations: usize,
        outputs: usize,
        ranked: &dyn Criterion,
        dt: f64,
    ) -> Result<Prepared> {
        self.prepare_as(states, locations, outputs, ranked, dt, true)
    }

    /// [`Self::prepare`]; `modal`: whether a block-diagonal A_v may take
    /// the modal form (the tests compare it with the dense one).
    fn prepare_as(
        self,
        states: usize,
        locations: usize,
        outputs: usize,
        ranked: &dyn Criterion,
        dt: f64,
        modal: bool,
    ) -> Result<Prepared> {
        let invalid = |rule: String| DesignError::Invalid {
            field: "validation",
            rule,
        };
        let m = &self.model;
        let (big2, small2) = (m.states(), states);
        if big2 <= small2 || big2 % 2 != 0 {
            return Err(invalid(format!(
                "the validation model must have more modes than the design's {} (got {} states)",
                small2 / 2,
                big2
            )));
        }
        if m.inputs() != locations || m.c.nrows() != outputs {
            return Err(invalid(format!(
                "the validation model must have the design's {locations} locations and {outputs} \
                 displacement outputs, got {} and {}",
                m.inputs(),
                m.c.nrows()
            )));
        }
        if self.initial_state.len() != big2 {
            return Err(invalid(format!(
                "x(0) needs {big2} entries on the validation model, got {}",
                self.initial_state.len()
            )));
        }
        if !ranked.uses_transient() {
            return Err(invalid(format!(
                "the ranked criterion `{}` is not a criterion of the transient; validation \
                 scores the validation loop's displacements (sum_abs_displacement, …)",
                ranked.name()
            )));
        }
        let (big, small) = (big2 / 2, small2 / 2);
        let too_large = |what: &str, loop_states: usize| DesignError::Invalid {
            field: "validation.modes",
            rule: format!(
                "{what} is a dense {loop_states}-state loop, at most {MAX_DENSE_STATES} \
                 (here {big} modes); validate on fewer modes"
            ),
        };
        let split = if modal {
            Modal::of(m, (big, small), dt)?
        } else {
            None
        };
        let (form, b) = match split {
            Some((modal, b)) => (Form::Modal(modal), b),
            None => {
                // With a filter the dense loop is [x_v; x̂].
                let loop_states = big2 + if self.sensors.is_some() { small2 } else { 0 };
                if loop_states > MAX_DENSE_STATES {
                    return Err(too_large(
                        "a validation model whose damping couples its modes",
                        loop_states,
                    ));
                }
                let (a, gamma) = zoh(m.a.as_ref(), Mat::<f64>::identity(big2, big2).as_ref(), dt)?;
                let split = |keep: bool| {
                    Mat::from_fn(m.c.nrows(), big2, |i, j| {
                        let mode = j % big;
                        if j < big && (mode < small) == keep {
                            m.c[(i, j)]
                        } else {
                            0.0
                        }
                    })
                };
                let form = Form::Dense {
                    a,
                    c: m.c.clone(),
                    kept: split(true),
                    added: split(false),
                };
                (form, &gamma * &m.b)
            }
        };
        Ok(Prepared {
            b,
            form,
            sensors: self.sensors,
            x0: self.initial_state,
            big,
            small,
            rank: self.rank,
        })
    }
}

impl Prepared {
    /// Whether the sensors on the validation model are given.
    pub(crate) fn has_sensors(&self) -> bool {
        self.sensors.is_some()
    }

    /// The validation of one placement: gain K (m × 2r), and the LQG loop
    /// when the design has an estimator.
    pub(crate) fn validate(
        &self,
        ranked: &dyn Criterion,
        k: MatRef<'_, f64>,
        locations: &[usize],
        lqg: Option<&LqgLoop>,
        samples: usize,
    ) -> Result<Validated> {
        let (big, small) = (self.big, self.small);
        let n_v = 2 * big;
        let m = locations.len();
        let b = Mat::from_fn(n_v, m, |i, j| self.b[(i, locations[j] - 1)]);
        let rows = match (&self.sensors, lqg) {
            (_, None) => None,
            (Some(Sensors::Collocated(r)), Some(_)) => {
                Some(Mat::from_fn(m, n_v, |i, j| r[(locations[i] - 1, j)]))
            }
            (Some(Sensors::Fixed(r)), Some(_)) => Some(r.clone()),
            (None, Some(_)) => {
                return Err(DesignError::Invalid {
                    field: "validation",
                    rule: "an LQG design's validation needs the sensors on the validation model"
                        .into(),
                })
            }
        };
        let filter = lqg.zip(rows.as_ref());
        match &self.form {
            Form::Modal(modal) => {
                let split = Split::of(modal, k, b.as_ref(), filter, (big, small));
                self.validate_split(ranked, modal, &split, samples)
            }
            Form::Dense { a, c, kept, added } => {
                // State i of the nominal model is validation state sel(i).
                let sel = |i: usize| if i < small { i } else { big + i - small };
                let (phi, gain) = replay::closed_loop(
                    a.as_ref(),
                    b.as_ref(),
                    k,
                    sel,
                    filter.map(|(l, r)| (l, r.as_ref())),
                );
                let rho = spectral_radius("the validation loop", phi.as_ref())?;
                if rho.is_nan() || rho >= 1.0 {
                    return Ok(unstable(rho));
                }
                let mut x0 = self.x0.clone();
                x0.resize(phi.nrows(), 0.0);
                let (cost, s) = replay::transient_cost(
                    ranked,
                    phi.as_ref(),
                    gain.as_ref(),
                    c.as_ref(),
                    &[kept.as_ref(), added.as_ref()],
                    &x0,
                    samples,
                )?;
                Ok(stable(rho, cost, s[0], s[1]))
            }
        }
    }

    /// The modal form's validation: ρ, then the coupled simulation.
    fn validate_split(
        &self,
        ranked: &dyn Criterion,
        modal: &Modal,
        split: &Split,
        samples: usize,
    ) -> Result<Validated> {
        let system = CoupledLoop {
            phi: split.phi.as_ref(),
            modes: &modal.blocks,
            drive: (split.drive.0.as_ref(), split.drive.1.as_ref()),
            feedback: split
                .feedback
                .as_ref()
                .map(|(s, t)| (s.as_ref(), t.as_ref())),
        };
        let rho = if split.feedback.is_none() {
            // Block triangular: the kept loop's ρ and the added modes' own.
            spectral_radius("the validation loop", split.phi.as_ref())?.max(modal.spectral_radius)
        } else {
            filter_radius(&system)?
        };
        if rho.is_nan() || rho >= 1.0 {
            return Ok(unstable(rho));
        }
        let core = split.phi.nrows();
        let c_core = replay::widen(modal.c_kept.as_ref(), core);
        // The kept and added displacements, the inputs, and the whole
        // displacement as their sum (no product of its own).
        let blocks = [
            CoupledOutput::Sum(2, 3),
            CoupledOutput::Rows {
                core: Some(split.drive.0.as_ref()),
                modes: None,
            },
            CoupledOutput::Rows {
                core: Some(c_core.as_ref()),
                modes: None,
            },
            CoupledOutput::Rows {
                core: None,
                modes: Some(modal.c_added.as_ref()),
            },
        ];
        let (big, small) = (self.big, self.small);
        let mut x0: Vec<f64> = (0..2 * small)
            .map(|i| self.x0[if i < small { i } else { big + i - small }])
            .collect();
        x0.resize(core, 0.0);
        let m0: Vec<f64> = (small..big)
            .flat_map(|i| [self.x0[i], self.x0[big + i]])
            .collect();
        let s = coupled_output_stats(&system, &blocks, &x0, &m0, samples)
            .map_err(quell_criterion::CriterionError::from)?;
        // A ranked criterion of the transient reads the statistics only; the
        // loop it would otherwise see is never formed (2N states).
        let empty = Mat::<f64>::zeros(0, 0);
        let cost = replay::score(
            ranked,
            s[0],
            s[1],
            empty.as_ref(),
            empty.as_ref(),
            empty.as_ref(),
            &self.x0,
            samples,
        )?;
        Ok(stable(rho, cost, s[2], s[3]))
    }
}

/// ρ of a validation loop with a filter: the certified structured spectrum;
/// where it is not certified (or ρ is within its error bound of 1), the
/// dense loop on [core; modes] (a permutation of [x_v; x̂]'s) up to
/// [`MAX_DENSE_STATES`] states, else an error naming `validation.modes`.
fn filter_radius(system: &CoupledLoop<'_>) -> Result<f64> {
    let states = system.phi.nrows() + 2 * system.modes.len();
    let why = match coupled_spectrum(system) {
        Ok(s) if (s.spectral_radius - 1.0).abs() > s.spectral_radius_bound => {
            return Ok(s.spectral_radius)
        }
        Ok(s) => format!(
            "ρ = {} is within its error bound {:.1e} of 1",
            s.spectral_radius, s.spectral_radius_bound
        ),
        Err(SimError::Uncertified { reason }) => reason,
        Err(e) => return Err(quell_criterion::CriterionError::from(e).into()),
    };
    if states <= MAX_DENSE_STATES {
        return Ok(spectral_radius(
            "the validation loop",
            system.dense().as_ref(),
        )?);
    }
    Err(DesignError::Invalid {
        field: "validation.modes",
        rule: format!(
            "with a filter, the {states}-state validation loop's spectral radius could not be \
             certified ({why}) and is too large for the dense eigensolve (at most \
             {MAX_DENSE_STATES} states); validate on fewer modes"
        ),
    })
}

/// An unstable validation loop's report.
fn unstable(rho: f64) -> Validated {
    Validated {
        stable: false,
        spectral_radius: rho,
        cost: None,
        residual_share: None,
    }
}

/// A stable loop's report from J and the kept and added modes'
/// displacement statistics.
fn stable(rho: f64, cost: f64, kept: OutputStats, added: OutputStats) -> Validated {
    let whole = kept.sum_abs + added.sum_abs;
    Validated {
        stable: true,
        spectral_radius: rho,
        cost: Some(cost),
        residual_share: Some(if whole > 0.0 {
            added.sum_abs / whole
        } else {
            0.0
        }),
    }
}

/// A placement's validation loop in the modal form: its core — the kept
/// modes' states, then x̂ — and the added modes it drives through u and,
/// with a filter, sees through the sensors. Nothing of size 2N × 2N.
struct Split {
    /// The core's loop matrix.
    phi: Mat<f64>,
    /// E (u = −E x_core) and F = −B_v[added pairs]: the modes' drive F E x_core.
    drive: (Mat<f64>, Mat<f64>),
    /// S = C_s,v[:, added pairs] and T = [0; L]: the core's feedback T S z.
    feedback: Option<(Mat<f64>, Mat<f64>)>,
}

impl Split {
    /// The split loop of gain `k`, the placement's B_v `b` (2N × m), the
    /// filter and its sensor rows on the validation model.
    fn of(
        modal: &Modal,
        k: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        lqg: Option<(&LqgLoop, &Mat<f64>)>,
        (big, small): (usize, usize),
    ) -> Self {
        let (kept, m, n) = (2 * small, k.nrows(), k.ncols());
        // Kept state i (of 2r) is validation state sel(i); pair j of the added.
        let sel = |i: usize| if i < small { i } else { big + i - small };
        let pair = |j: usize| {
            let i = small + j / 2;
            if j % 2 == 0 {
                i
            } else {
                big + i
            }
        };
        let q2 = 2 * (big - small);
        let b_kept = Mat::from_fn(kept, m, |i, j| b[(sel(i), j)]);
        let bk = &b_kept * k;
        let f = Mat::from_fn(q2, m, |i, j| -b[(pair(i), j)]);
        match lqg {
            None => Self {
                phi: &modal.a_kept - &bk,
                drive: (k.to_owned(), f),
                feedback: None,
            },
            Some((l, rows)) => {
                let s_count = rows.nrows();
                let c_kept = Mat::from_fn(s_count, kept, |i, j| rows[(i, sel(j))]);
                let lc = &l.kalman.l * &c_kept;
                let core = kept + n;
                let phi = Mat::from_fn(core, core, |i, j| match (i < kept, j < kept) {
                    (true, true) => modal.a_kept[(i, j)],
                    (true, false) => -bk[(i, j - kept)],
                    (false, true) => lc[(i - kept, j)],
                    (false, false) => l.closed_loop[(i - kept + n, j - kept + n)],
                });
                let e = Mat::from_fn(
                    m,
                    core,
                    |i, j| if j < kept { 0.0 } else { k[(i, j - kept)] },
                );
                let s = Mat::from_fn(s_count, q2, |i, j| rows[(i, pair(j))]);
                let t = Mat::from_fn(core, s_count, |i, j| {
                    if i < kept {
                        0.0
                    } else {
                        l.kalman.l[(i - kept, j)]
                    }
                });
                Self {
                    phi,
                    drive: (e, f),
                    feedback: Some((s, t)),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::estimator::Estimator;
    use quell_criterion::SumAbsDisplacement;
    use quell_lqr::{dlqr_with, DareOptions, Weights};

    /// A seeded pseudo-random number in [−1, 1) (a 64-bit LCG).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Modes ω_i = 10·(i + 1)^1.7, ζ_i ∈ [0.002, 0.02], `locations`
    /// random input rows, 5 displacement outputs; the first `modes` of them.
    fn modal(
        rng: &mut Lcg,
        big: usize,
        locations: usize,
    ) -> (Vec<f64>, Vec<f64>, Mat<f64>, Mat<f64>) {
        let omega: Vec<f64> = (0..big)
            .map(|i| 10.0 * ((i + 1) as f64).powf(1.7))
            .collect();
        let zeta: Vec<f64> = (0..big).map(|_| 0.011 + 0.009 * rng.next()).collect();
        let b = Mat::from_fn(big, locations, |_, _| rng.next());
        let d = Mat::from_fn(5, big, |_, _| 1e-2 * rng.next());
        (omega, zeta, b, d)
    }

    fn state_space(o: &[f64], z: &[f64], b: MatRef<'_, f64>, d: MatRef<'_, f64>) -> StateSpace {
        let r = o.len();
        let a = Mat::from_fn(2 * r, 2 * r, |i, j| match (i < r, j < r) {
            (true, false) => f64::from(u8::from(j - r == i)),
            (false, true) if i - r == j => -o[j] * o[j],
            (false, false) if i == j => -2.0 * z[j - r] * o[j - r],
            _ => 0.0,
        });
        let bm = Mat::from_fn(
            2 * r,
            b.ncols(),
            |i, j| if i < r { 0.0 } else { b[(i - r, j)] },
        );
        let cm = Mat::from_fn(d.nrows(), 2 * r, |i, j| if j < r { d[(i, j)] } else { 0.0 });
        StateSpace::new(a, bm, cm).unwrap()
    }

    /// A loop the structured spectrum refuses (two coupled modes with the
    /// same M: a repeated eigenvalue pair): the dense ρ where the loop is
    /// small enough, an error naming `validation.modes` where it is not.
    #[test]
    fn an_uncertified_loop_falls_back_or_is_refused() {
        let mut rng = Lcg(5);
        for (q, dense) in [(20, true), (700, false)] {
            let n = 4;
            let modes: Vec<[f64; 4]> = (0..q)
                .map(|i| {
                    let th = 0.01 + 3.0 * (i.max(1) as f64) / q as f64;
                    let rho = 0.99;
                    [
                        rho * th.cos(),
                        -rho * th.sin(),
                        rho * th.sin(),
                        rho * th.cos(),
                    ]
                })
                .collect();
            let phi = Mat::from_fn(n, n, |i, j| if i == j { 0.5 } else { 0.05 * rng.next() });
            let e = Mat::from_fn(2, n, |_, _| rng.next());
            let f = Mat::from_fn(2 * q, 2, |_, _| 0.01 * rng.next());
            let s = Mat::from_fn(2, 2 * q, |_, _| rng.next());
            let t = Mat::from_fn(n, 2, |_, _| 0.01 * rng.next());
            let system = CoupledLoop {
                phi: phi.as_ref(),
                modes: &modes,
                drive: (e.as_ref(), f.as_ref()),
                feedback: Some((s.as_ref(), t.as_ref())),
            };
            assert!(matches!(
                coupled_spectrum(&system),
                Err(SimError::Uncertified { .. })
            ));
            match filter_radius(&system) {
                Ok(rho) if dense => {
                    let want = spectral_radius("loop", system.dense().as_ref()).unwrap();
                    assert_eq!(rho, want);
                }
                Err(DesignError::Invalid { field, rule }) if !dense => {
                    assert_eq!(field, "validation.modes");
                    assert!(
                        rule.contains("could not be certified") && rule.contains("1200"),
                        "{rule}"
                    );
                }
                other => panic!("q {q}: {other:?}"),
            }
        }
    }

    /// The split loop (the added modes as 2×2 recursions, ρ from the
    /// kept loop with full state) against the dense 2N-state loop it
    /// replaces, on seeded modal models, full state and LQG with
    /// non-collocated sensors (observation spillover), stable and not.
    #[test]
    fn the_split_loop_gives_the_dense_loops_numbers() {
        let (dt, samples, locations) = (1e-3, 2000, 3);
        let mut unstable = 0;
        for seed in 0..6u64 {
            let mut rng = Lcg(seed + 1);
            let (big, small) = (12 + seed as usize, 3);
            let (o, z, b, d) = modal(&mut rng, big, locations);
            let nominal = state_space(
                &o[..small],
                &z[..small],
                b.subrows(0, small),
                d.subcols(0, small),
            );
            let full = state_space(&o, &z, b.as_ref(), d.as_ref());
            let (a, gamma) =
                zoh(nominal.a.as_ref(), Mat::<f64>::identity(6, 6).as_ref(), dt).unwrap();
            let place = [1 + seed as usize % 3, 1 + (seed as usize + 1) % 3];
            let bp = Mat::from_fn(6, 2, |i, j| (&gamma * &nominal.b)[(i, place[j] - 1)]);
            let q = Mat::from_fn(6, 6, |i, j| {
                if i != j {
                    0.0
                } else if i < small {
                    o[i] * o[i]
                } else {
                    1.0
                }
            });
            let r = Mat::from_fn(2, 2, |i, j| {
                if i == j {
                    1e-3 * (1.0 + seed as f64)
                } else {
                    0.0
                }
            });
            let options = DareOptions::default();
            let lqr = dlqr_with(
                a.as_ref(),
                bp.as_ref(),
                &Weights::new(q.as_ref(), r.as_ref()).unwrap(),
                &options,
            )
            .unwrap();
            // Displacement sensors at two outputs' places: they see every mode.
            let sensors = |n: usize, modes: usize| {
                Mat::from_fn(2, 2 * n, |i, j| {
                    if j < n.min(modes) {
                        d[(2 * i + 1, j)]
                    } else {
                        0.0
                    }
                })
            };
            let mut x0_big = vec![0.0; 2 * big];
            for (i, x) in x0_big.iter_mut().take(big).enumerate() {
                *x = 1e-3 / (1.0 + i as f64);
            }
            let mut x0 = x0_big[..small].to_vec();
            x0.resize(6, 0.0);
            for lqg in [false, true] {
                let filter = lqg.then(|| {
                    let noise = Mat::from_fn(6, 3, |i, j| {
                        if i >= small {
                            gamma[(i, small + j)]
                        } else {
                            0.0
                        }
                    });
                    Estimator {
                        sensors: Sensors::Fixed(sensors(small, small)),
                        process_noise: noise.clone(),
                        force_std: 0.1,
                        measurement_noise_std: 1e-4 * (1.0 + seed as f64),
                    }
                    .prepare(6, locations, 2, noise)
                    .unwrap()
                    .close(a.as_ref(), bp.as_ref(), lqr.k.as_ref(), &place, &options)
                    .unwrap()
                });
                let validation = Validation {
                    model: full.clone(),
                    initial_state: x0_big.clone(),
                    sensors: lqg.then(|| Sensors::Fixed(sensors(big, big))),
                    rank: true,
                };
                let split = validation
                    .clone()
                    .prepare(6, locations, 5, &SumAbsDisplacement, dt)
                    .unwrap();
                assert!(
                    matches!(split.form, Form::Modal(_)),
                    "modal damping: block diagonal"
                );
                let dense = validation
                    .prepare_as(6, locations, 5, &SumAbsDisplacement, dt, false)
                    .unwrap();
                let run = |p: &Prepared| {
                    p.validate(
                        &SumAbsDisplacement,
                        lqr.k.as_ref(),
                        &place,
                        filter.as_ref(),
                        samples,
                    )
                    .unwrap()
                };
                let (got, want) = (run(&split), run(&dense));
                let case = format!("seed {seed}, lqg {lqg}: {got:?} vs {want:?}");
                assert_eq!(got.stable, want.stable, "{case}");
                let rel = |g: f64, w: f64| (g - w).abs() <= 1e-11 * w.abs();
                assert!(rel(got.spectral_radius, want.spectral_radius), "{case}");
                match (got.cost, want.cost, got.residual_share, want.residual_share) {
                    (Some(g), Some(w), Some(gs), Some(ws)) => {
                        assert!(rel(g, w) && (gs - ws).abs() <= 1e-12, "{case}");
                        assert!(ws > 0.0, "{case}: the added modes respond");
                    }
                    (None, None, None, None) => unstable += 1,
                    _ => panic!("{case}"),
                }
            }
        }
        eprintln!("{unstable} unstable validation loops");
    }
}
