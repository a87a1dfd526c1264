//! Criteria that score a controlled placement, each with its sense
//! ([`Sense`]: lower or higher is better).
//!
//! A criterion sees one [`Design`]: the closed loop Φ = A − BK, the gain K,
//! the Riccati solution P, the continuous open-loop pair (A_c, B_c) of the
//! placement, the initial state and the horizon. The built-in ones:
//!
//! | name | J | sense |
//! |---|---|---|
//! | `sum_abs_displacement` | Σₖ₌₀^{N−1} Σᵢ \|qᵢ(k)\| — the paper's Table 1 | minimise |
//! | `sum_squared_displacement` | Σₖ₌₀^{N−1} Σᵢ qᵢ(k)² | minimise |
//! | `quadratic_cost` | x₀ᵀ P x₀ — the LQR cost-to-go from x₀ over an infinite horizon | minimise |
//! | `expected_quadratic_cost` | tr P — the expected LQR cost for x₀ ~ (0, I) | minimise |
//! | `control_effort` | Σₖ₌₀^{N−1} u(k)ᵀu(k), u = −K x (N², N·m² or V²) | minimise |
//! | `peak_input` | maxₖ maxⱼ \|uⱼ(k)\| (N or V) | minimise |
//! | `hac_liu` | tr(W)·(∏ᵢ λᵢ(W))^{1/2n}, A_c W + W A_cᵀ + B_c B_cᵀ = 0 (Hac & Liu 1993) | maximise |
//! | `open_loop_h2` | ‖C (sI − A_c)⁻¹ B_c‖₂² = tr(C W Cᵀ) | maximise |
//! | `lqg_cost` | E[xᵀQx + uᵀRu] per step in steady state under the design's [`Noise`] | minimise |
//!
//! qᵢ are the displacements y = C x ([`Design::displacements`]): the first n
//! of the 2n states x = [q; q̇] for a chain, the transverse deflections of a
//! beam's free nodes for a modal beam model. The
//! paper's eq. (1) prints Σ(x₁ + x₂) without absolute values; only
//! Σ(|x₁| + |x₂|) over 10 s reproduces its Table 1 (J = 2.24, 4.90, 1.71), so
//! that is `sum_abs_displacement`.
//!
//! # One pass over the transient
//!
//! The four time-domain criteria are functions of one [`Transient`]: Σ|y|,
//! Σy², max|y| of the displacements y = C x and of the inputs u = −K x,
//! which [`quell_sim::output_stats`] computes in ONE simulation of
//! x(k+1) = Φ x(k) (C and K as two row blocks of the same SIMD row kernel).
//! A study that scores a placement by several criteria calls
//! [`evaluate_all`]: it simulates once if any criterion
//! [`Criterion::uses_transient`], hands the [`Transient`] to each of them
//! ([`Criterion::of_transient`]) and calls [`Criterion::evaluate`] for
//! the others. [`Criterion::evaluate`] alone, the single-criterion path of
//! a study, simulates only what its criterion needs (the displacement
//! criteria exactly as before: [`quell_sim::fold_outputs`]). For the
//! displacement criteria both paths give the same value to the bit (the
//! displacement block of [`quell_sim::output_stats`] is laid out and summed
//! as [`quell_sim::fold_outputs`]); for the input criteria to rounding
//! (≤ 10⁻¹² relative; tested). Evaluating the four time-domain criteria
//! together costs one simulation with m more output rows.
//!
//! # Gramian criteria
//!
//! `hac_liu` and `open_loop_h2` read the controllability gramian W of the
//! continuous open loop (A_c, B_c) ([`quell_linalg::lyapunov_continuous`]), a
//! measure of how much the actuators can excite the structure, free of the
//! controller and of x(0). An open loop with an undamped mode has no
//! gramian: they fail with [`CriterionError::NoGramian`], which says why.

use faer::MatRef;
use quell_sim::OutputStats;
use serde::{Deserialize, Serialize};
use thiserror::Error;

mod bound;
mod gramian;

pub use bound::ModalRiccati;
pub use gramian::{controllability_gramian, HacLiu, OpenLoopH2};

/// Errors of criterion evaluation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CriterionError {
    /// The simulation rejected its input.
    #[error(transparent)]
    Sim(#[from] quell_sim::SimError),
    /// A criterion name is not known.
    #[error("unknown criterion {name:?}; known: {known}")]
    Unknown {
        /// The name given.
        name: String,
        /// The names known, comma-separated.
        known: String,
    },
    /// The criterion came out non-finite.
    #[error("criterion {name} is not finite ({value})")]
    NonFinite {
        /// Which criterion.
        name: String,
        /// The value.
        value: f64,
    },
    /// A matrix of the design has the wrong size.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// Which matrix.
        what: &'static str,
        /// Size needed, in words.
        expected: String,
        /// Size given.
        got: String,
    },
    /// The criterion needs the design's noise ([`Design::noise`]), which it has not.
    #[error("criterion {name} needs process and measurement noise (an `estimator`), and the design has none")]
    NoNoise {
        /// Which criterion.
        name: String,
    },
    /// The closed loop has no steady-state covariance (ρ ≥ 1, or the
    /// doubling did not settle).
    #[error("criterion {name}: no steady-state covariance: {source}")]
    NoCovariance {
        /// Which criterion.
        name: String,
        /// The discrete Lyapunov solver's error.
        #[source]
        source: quell_linalg::LinalgError,
    },
    /// The continuous open loop (A_c, B_c) has no controllability gramian: A_c is
    /// not asymptotically stable (an undamped or unstable mode), or its
    /// Lyapunov equation could not be solved.
    #[error("the open-loop plant has no controllability gramian: {0}")]
    NoGramian(#[source] quell_linalg::LinalgError),
}

/// Result alias of this crate.
pub type Result<T, E = CriterionError> = std::result::Result<T, E>;

/// Whether lower or higher values of a criterion are better; serialised
/// as `"minimise"` / `"maximise"` (configs, results.json).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    #[default]
    /// Lower is better (costs: displacements, inputs, LQR costs).
    Minimise,
    /// Higher is better (controllability measures).
    Maximise,
}

impl Sense {
    /// "minimise" or "maximise", as in configs and results.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Minimise => "minimise",
            Self::Maximise => "maximise",
        }
    }

    /// J as a minimiser sees it: J when minimised, −J when maximised. The
    /// one place where a maximised criterion's sign is flipped for the
    /// search (costs, budgets, limits, histograms); the map is its own
    /// inverse, so it also takes a searched value back to J.
    pub fn minimised(self, j: f64) -> f64 {
        match self {
            Self::Minimise => j,
            Self::Maximise => -j,
        }
    }

    /// Whether `a` is strictly better than `b` in this sense.
    pub fn better(self, a: f64, b: f64) -> bool {
        self.minimised(a) < self.minimised(b)
    }
}

/// Everything a criterion may look at for one placement of m actuators on a
/// plant of 2n states.
#[derive(Debug, Clone, Copy)]
pub struct Design<'a> {
    /// Closed loop Φ = A − BK (2n × 2n).
    pub closed_loop: MatRef<'a, f64>,
    /// The LQR gain K (m × 2n), u = −K x.
    pub gain: MatRef<'a, f64>,
    /// Riccati solution P (2n × 2n).
    pub riccati: MatRef<'a, f64>,
    /// A_c (2n × 2n) of the continuous open loop ẋ = A_c x + B_c u of the placement.
    pub continuous_a: MatRef<'a, f64>,
    /// B_c (2n × m) of the continuous open loop: the placement's actuator columns.
    pub continuous_b: MatRef<'a, f64>,
    /// Initial state x(0) = [q(0); q̇(0)].
    pub initial_state: &'a [f64],
    /// Number of samples N (k = 0 … N−1).
    pub samples: usize,
    /// C (outputs × 2n): the displacements y = C x that the displacement
    /// criteria sum, e.g. [I 0] for a chain (x = [q; q̇]) or [Φ_w 0] for a
    /// modal beam model (the transverse w at every free node).
    pub displacements: MatRef<'a, f64>,
    /// The noise the loop runs under, when the design has an estimator
    /// (what `lqg_cost` reads); `None` for a noise-free design.
    pub noise: Option<Noise<'a>>,
}

/// The noise of a design's loop x̃(k+1) = Φ x̃(k) + ξ(k), whose leading
/// states are the plant's true state x (the rest, if any, the estimate x̂),
/// u = −G x̃ with G = [`Design::gain`].
#[derive(Debug, Clone, Copy)]
pub struct Noise<'a> {
    /// Ξ = E[ξ ξᵀ] per step (loop states × loop states): blkdiag(W, L V Lᵀ)
    /// for the LQG loop [x; x̂].
    pub covariance: MatRef<'a, f64>,
    /// Q over the true state x (its n × n block; the loop's leading n states).
    pub state_weight: MatRef<'a, f64>,
    /// R (inputs × inputs).
    pub input_weight: MatRef<'a, f64>,
}

/// C = [I 0] (dof × states): the displacements are the first `dof` states,
/// as in x = [q; q̇] of a chain or any physical second-order model.
pub fn leading_displacements(dof: usize, states: usize) -> faer::Mat<f64> {
    faer::Mat::from_fn(dof, states, |i, j| f64::from(u8::from(i == j)))
}

/// What one simulation of the closed loop gives every time-domain
/// criterion: the statistics of the displacements y = C x and of the
/// inputs u = −K x over k = 0 … N−1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transient {
    /// Σ|y|, Σy², max|y| of y = C x ([`Design::displacements`]).
    pub displacement: OutputStats,
    /// Σ|u|, Σu² (= Σₖ u(k)ᵀu(k)), max|u| of u = −K x ([`Design::gain`]).
    pub input: OutputStats,
}

impl Transient {
    /// Both blocks from one simulation ([`quell_sim::output_stats`]).
    pub fn of(d: &Design<'_>) -> Result<Self> {
        let s = quell_sim::output_stats(
            d.closed_loop,
            &[d.displacements, d.gain],
            d.initial_state,
            d.samples,
        )?;
        match s[..] {
            [displacement, input] => Ok(Self {
                displacement,
                input,
            }),
            // output_stats returns one entry per block.
            _ => Err(quell_sim::SimError::Dimension {
                what: "transient statistics",
                expected: "2 blocks".into(),
                got: s.len().to_string(),
            }
            .into()),
        }
    }
}

/// A placement criterion. Implement [`Criterion::name`] and
/// [`Criterion::evaluate`]; a criterion of the transient may also
/// implement [`Criterion::uses_transient`] and [`Criterion::of_transient`]
/// to share [`evaluate_all`]'s single simulation.
pub trait Criterion: Send + Sync {
    /// The criterion's name, as in the config.
    fn name(&self) -> &str;
    /// Whether lower (the default) or higher J is better.
    fn sense(&self) -> Sense {
        Sense::Minimise
    }
    /// J for one design.
    fn evaluate(&self, design: &Design<'_>) -> Result<f64>;
    /// `true` when J is a function of the [`Transient`] alone, so that
    /// [`evaluate_all`] hands it the shared one.
    fn uses_transient(&self) -> bool {
        false
    }
    /// J from the shared transient of `design`; by default
    /// [`Criterion::evaluate`] (for criteria that do not use it).
    fn of_transient(&self, transient: &Transient, design: &Design<'_>) -> Result<f64> {
        let _ = transient;
        self.evaluate(design)
    }
    /// `true` when J reads the continuous open loop ([`Design::continuous_a`],
    /// [`Design::continuous_b`]), as the gramian criteria do; a design built
    /// from a discrete model alone has none and refuses such a criterion.
    fn uses_continuous(&self) -> bool {
        false
    }
    /// `true` when J is monotone in the placement: adding actuators never
    /// makes it worse in its [`Criterion::sense`], so that J of a superset
    /// S ⊇ T, designed with R = λ_min(R)·I for all of S's actuators, is at
    /// least as good as J(T) (the bound branch and bound prunes with,
    /// docs/search.md). The default is `false`; `branch_and_bound` refuses a
    /// criterion that does not claim it.
    fn monotone(&self) -> bool {
        false
    }
    /// A lower bound on J (minimised criteria) from the modal-decoupling
    /// bound's per-mode Riccati matrices ([`ModalRiccati`]), valid for every
    /// placement they were computed for; `None` (the default) when J is not
    /// a function of P the bound reaches.
    fn modal_bound(&self, modes: &dyn ModalRiccati) -> Option<f64> {
        let _ = modes;
        None
    }
}

/// Every criterion's J for one design, in order, with one simulation of the
/// transient shared by all criteria that [`Criterion::uses_transient`]
/// (none when no criterion does). A failed simulation is every such
/// criterion's error; the others are evaluated on their own.
pub fn evaluate_all(criteria: &[&dyn Criterion], design: &Design<'_>) -> Vec<Result<f64>> {
    // One time-domain criterion needs no shared pass: its own (the paper's
    // Σ|q| on the leading-entry kernel) is the faster one, and gives the same J.
    let shared = criteria.iter().filter(|c| c.uses_transient()).count() > 1;
    let transient = shared.then(|| Transient::of(design));
    criteria
        .iter()
        .map(|c| match (&transient, c.uses_transient()) {
            (Some(Ok(t)), true) => c.of_transient(t, design),
            (Some(Err(e)), true) => Err(e.clone()),
            _ => c.evaluate(design),
        })
        .collect()
}

/// The paper's J = Σₖ Σᵢ |qᵢ(k)| (m·samples).
#[derive(Debug, Clone, Copy, Default)]
pub struct SumAbsDisplacement;

/// J = Σₖ Σᵢ qᵢ(k)² (m²·samples).
#[derive(Debug, Clone, Copy, Default)]
pub struct SumSquaredDisplacement;

/// J = x₀ᵀ P x₀, the optimal LQR cost from x₀.
#[derive(Debug, Clone, Copy, Default)]
pub struct QuadraticCost;

/// J = tr P, the LQR cost averaged over x₀ with identity covariance.
#[derive(Debug, Clone, Copy, Default)]
pub struct ExpectedQuadraticCost;

/// J = Σₖ u(k)ᵀu(k), u = −K x: the control energy of the transient
/// (input units² · samples).
#[derive(Debug, Clone, Copy, Default)]
pub struct ControlEffort;

/// J = maxₖ maxⱼ |uⱼ(k)|: the largest actuator input of the transient
/// (N for forces, V for piezo patches).
#[derive(Debug, Clone, Copy, Default)]
pub struct PeakInput;

fn finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CriterionError::NonFinite {
            name: name.to_owned(),
            value,
        })
    }
}

/// Σₖ Σᵢ h((map x(k))ᵢ) over the design's closed loop, checked finite: what
/// the time-domain criteria compute when evaluated on their own (without a
/// shared [`Transient`]).
fn folded(name: &str, d: &Design<'_>, map: MatRef<'_, f64>, h: impl Fn(f64) -> f64) -> Result<f64> {
    let j = quell_sim::fold_outputs(d.closed_loop, map, d.initial_state, d.samples, h)?;
    finite(name, j)
}

/// The [`Criterion`] impl of a sum Σₖ Σᵢ h((map x(k))ᵢ) over the transient
/// (`map` a field of [`Design`]): one fold when evaluated alone, the
/// statistic `block.stat` of the shared [`Transient`] otherwise.
macro_rules! sum_over_transient {
    ($ty:ty, $name:literal, $map:ident, $h:expr, $block:ident . $stat:ident) => {
        impl Criterion for $ty {
            fn name(&self) -> &str {
                $name
            }
            fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
                folded(self.name(), d, d.$map, $h)
            }
            fn uses_transient(&self) -> bool {
                true
            }
            fn of_transient(&self, t: &Transient, _: &Design<'_>) -> Result<f64> {
                finite(self.name(), t.$block.$stat)
            }
        }
    };
}

sum_over_transient!(
    SumAbsDisplacement,
    "sum_abs_displacement",
    displacements,
    f64::abs,
    displacement.sum_abs
);
sum_over_transient!(
    SumSquaredDisplacement,
    "sum_squared_displacement",
    displacements,
    |v| v * v,
    displacement.sum_squares
);
sum_over_transient!(
    ControlEffort,
    "control_effort",
    gain,
    |v| v * v,
    input.sum_squares
);

impl PeakInput {
    /// max|u| from the input block, refused unless its sums are finite too
    /// (a max ignores a NaN sample).
    fn of(&self, input: OutputStats) -> Result<f64> {
        finite(self.name(), input.sum_squares)?;
        finite(self.name(), input.max_abs)
    }
}

impl Criterion for PeakInput {
    fn name(&self) -> &str {
        "peak_input"
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let s = quell_sim::output_stats(d.closed_loop, &[d.gain], d.initial_state, d.samples)?;
        self.of(s.first().copied().unwrap_or_default())
    }
    fn uses_transient(&self) -> bool {
        true
    }
    fn of_transient(&self, t: &Transient, _: &Design<'_>) -> Result<f64> {
        self.of(t.input)
    }
}

impl Criterion for QuadraticCost {
    fn name(&self) -> &str {
        "quadratic_cost"
    }
    fn monotone(&self) -> bool {
        true
    }
    fn modal_bound(&self, modes: &dyn ModalRiccati) -> Option<f64> {
        bound::quadratic(modes)
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let p = d.riccati;
        let x = d.initial_state;
        if p.ncols() != p.nrows() {
            return Err(quell_sim::SimError::Dimension {
                what: "Riccati solution",
                expected: "square".into(),
                got: format!("{}×{}", p.nrows(), p.ncols()),
            }
            .into());
        }
        if x.len() != p.nrows() {
            return Err(quell_sim::SimError::Dimension {
                what: "initial state",
                expected: format!("{} entries", p.nrows()),
                got: format!("{} entries", x.len()),
            }
            .into());
        }
        let mut j = 0.0;
        for c in 0..p.ncols() {
            for r in 0..p.nrows() {
                j += x[r] * p[(r, c)] * x[c];
            }
        }
        finite(self.name(), j)
    }
}

impl Criterion for ExpectedQuadraticCost {
    fn name(&self) -> &str {
        "expected_quadratic_cost"
    }
    fn monotone(&self) -> bool {
        true
    }
    fn modal_bound(&self, modes: &dyn ModalRiccati) -> Option<f64> {
        bound::expected(modes)
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let p = d.riccati;
        let j = (0..p.nrows().min(p.ncols())).map(|i| p[(i, i)]).sum();
        finite(self.name(), j)
    }
}

/// J = E[x(k)ᵀQx(k) + u(k)ᵀRu(k)] in steady state under the design's
/// [`Noise`]: Σ = Φ Σ Φᵀ + Ξ (a discrete Lyapunov solve, no simulation),
/// J = tr(Q Σ_xx) + tr(R G Σ Gᵀ), Σ_xx the true state's block. Minimise.
#[derive(Debug, Clone, Copy, Default)]
pub struct LqgCost;

impl Criterion for LqgCost {
    fn name(&self) -> &str {
        "lqg_cost"
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let name = || self.name().to_owned();
        let noise = d
            .noise
            .ok_or_else(|| CriterionError::NoNoise { name: name() })?;
        let (phi, g) = (d.closed_loop, d.gain);
        let (q, r) = (noise.state_weight, noise.input_weight);
        let states = phi.nrows();
        let dimension = |what, expected: String, m: MatRef<'_, f64>| CriterionError::Dimension {
            what,
            expected,
            got: format!("{}×{}", m.nrows(), m.ncols()),
        };
        if g.ncols() != states {
            return Err(dimension("gain", format!("{states} columns"), g));
        }
        if q.nrows() != q.ncols() || q.nrows() > states {
            return Err(dimension(
                "state weight Q",
                format!("square, ≤ {states}"),
                q,
            ));
        }
        if r.nrows() != g.nrows() || r.ncols() != g.nrows() {
            return Err(dimension(
                "input weight R",
                format!("{0}×{0}", g.nrows()),
                r,
            ));
        }
        let sigma = quell_linalg::lyapunov_discrete(phi, noise.covariance).map_err(|source| {
            CriterionError::NoCovariance {
                name: name(),
                source,
            }
        })?;
        let n = q.nrows();
        let state: f64 = (0..n)
            .map(|i| (0..n).map(|j| q[(i, j)] * sigma[(j, i)]).sum::<f64>())
            .sum();
        let gs = g * &sigma;
        let ggt = &gs * g.transpose();
        let m = r.nrows();
        let input: f64 = (0..m)
            .map(|i| (0..m).map(|j| r[(i, j)] * ggt[(j, i)]).sum::<f64>())
            .sum();
        finite(self.name(), state + input)
    }
}

/// The names of the built-in criteria.
pub const BUILT_IN: [&str; 9] = [
    "sum_abs_displacement",
    "sum_squared_displacement",
    "quadratic_cost",
    "expected_quadratic_cost",
    "control_effort",
    "peak_input",
    "hac_liu",
    "open_loop_h2",
    "lqg_cost",
];

/// The built-in criterion of that name.
pub fn by_name(name: &str) -> Result<Box<dyn Criterion>> {
    Ok(match name {
        "sum_abs_displacement" => Box::new(SumAbsDisplacement),
        "sum_squared_displacement" => Box::new(SumSquaredDisplacement),
        "quadratic_cost" => Box::new(QuadraticCost),
        "expected_quadratic_cost" => Box::new(ExpectedQuadraticCost),
        "control_effort" => Box::new(ControlEffort),
        "peak_input" => Box::new(PeakInput),
        "hac_liu" => Box::new(HacLiu),
        "open_loop_h2" => Box::new(OpenLoopH2),
        "lqg_cost" => Box::new(LqgCost),
        _ => {
            return Err(CriterionError::Unknown {
                name: name.to_owned(),
                known: BUILT_IN.join(", "),
            })
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{mat, Mat};

    #[test]
    fn criteria_on_a_decaying_scalar_pair() {
        // Φ = diag(0.5, 0.25), dof = 1 (q = x₀, q̇ = x₁), x₀ = (1, 1), 3 samples.
        let phi = mat![[0.5, 0.0], [0.0, 0.25]];
        let p = mat![[2.0, 0.5], [0.5, 3.0]];
        let c = mat![[1.0, 0.0]];
        let k = mat![[1.0, 2.0]];
        let g = mat![[0.0, 1.0], [-4.0, -0.4]];
        let h = mat![[0.0], [1.0]];
        let d = Design {
            closed_loop: phi.as_ref(),
            gain: k.as_ref(),
            riccati: p.as_ref(),
            continuous_a: g.as_ref(),
            continuous_b: h.as_ref(),
            initial_state: &[1.0, -1.0],
            samples: 3,
            displacements: c.as_ref(),
            noise: None,
        };
        assert_eq!(SumAbsDisplacement.evaluate(&d).unwrap(), 1.75);
        assert_eq!(
            SumSquaredDisplacement.evaluate(&d).unwrap(),
            1.0 + 0.25 + 0.0625
        );
        assert_eq!(QuadraticCost.evaluate(&d).unwrap(), 2.0 - 1.0 + 3.0);
        assert_eq!(ExpectedQuadraticCost.evaluate(&d).unwrap(), 5.0);
        // u = −(x₀ + 2x₁): x = (1, −1), (0.5, −0.25), (0.25, −0.0625) → u = 1, 0, −0.125.
        assert_eq!(ControlEffort.evaluate(&d).unwrap(), 1.0 + 0.015625);
        assert_eq!(PeakInput.evaluate(&d).unwrap(), 1.0);
        for name in BUILT_IN {
            assert_eq!(by_name(name).unwrap().name(), name);
        }
        let err = by_name("nope").err().unwrap();
        assert!(matches!(err, CriterionError::Unknown { .. }));
        for name in BUILT_IN {
            assert!(err.to_string().contains(name), "{err}");
        }
    }

    #[test]
    fn senses() {
        let maximised: Vec<&str> = BUILT_IN
            .iter()
            .copied()
            .filter(|n| by_name(n).unwrap().sense() == Sense::Maximise)
            .collect();
        assert_eq!(maximised, ["hac_liu", "open_loop_h2"]);
        assert_eq!(Sense::Minimise.as_str(), "minimise");
        assert_eq!(Sense::Maximise.as_str(), "maximise");
    }

    /// ẍ + 2ζω ẋ + ω² x = b u: W = b²/(4ζω)·diag(1/ω², 1), so
    /// tr W = b²(1 + ω²)/(4ζω³), √(λ₁λ₂) = b²/(4ζω²) and, for C = [1 0],
    /// tr(C W Cᵀ) = b²/(4ζω³).
    #[test]
    fn gramian_criteria_of_one_oscillator() {
        let (omega, zeta, b) = (3.0, 0.02, 0.5);
        let g = mat![[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]];
        let h = mat![[0.0], [b]];
        let (phi, p, k) = (
            Mat::<f64>::identity(2, 2),
            Mat::<f64>::identity(2, 2),
            mat![[0.0, 0.0]],
        );
        let c = mat![[1.0, 0.0]];
        let d = Design {
            closed_loop: phi.as_ref(),
            gain: k.as_ref(),
            riccati: p.as_ref(),
            continuous_a: g.as_ref(),
            continuous_b: h.as_ref(),
            initial_state: &[0.0, 0.0],
            samples: 1,
            displacements: c.as_ref(),
            noise: None,
        };
        let v = b * b / (4.0 * zeta * omega);
        let hac = v * (1.0 + 1.0 / (omega * omega)) * v / omega;
        let h2 = v / (omega * omega);
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        assert!(rel(HacLiu.evaluate(&d).unwrap(), hac) < 1e-13);
        assert!(rel(OpenLoopH2.evaluate(&d).unwrap(), h2) < 1e-13);

        // Undamped: no gramian, and the message says why.
        let undamped = mat![[0.0, 1.0], [-omega * omega, 0.0]];
        let d0 = Design {
            continuous_a: undamped.as_ref(),
            ..d
        };
        for c in [&HacLiu as &dyn Criterion, &OpenLoopH2] {
            let err = c.evaluate(&d0).unwrap_err();
            assert!(matches!(err, CriterionError::NoGramian(_)), "{err}");
            assert!(
                err.to_string().contains("not asymptotically stable"),
                "{err}"
            );
        }
    }

    /// Two decoupled oscillators, the actuator on the first only: the second
    /// mode is uncontrollable, W is singular and Hac–Liu is 0, not NaN.
    #[test]
    fn uncontrollable_mode_gives_zero_hac_liu() {
        let g = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 2) | (1, 3) => 1.0,
            (2, 0) => -4.0,
            (3, 1) => -9.0,
            (2, 2) => -0.1,
            (3, 3) => -0.2,
            _ => 0.0,
        });
        let h = mat![[0.0], [0.0], [1.0], [0.0]];
        let i4 = Mat::<f64>::identity(4, 4);
        let k = Mat::<f64>::zeros(1, 4);
        let c = leading_displacements(2, 4);
        let d = Design {
            closed_loop: i4.as_ref(),
            gain: k.as_ref(),
            riccati: i4.as_ref(),
            continuous_a: g.as_ref(),
            continuous_b: h.as_ref(),
            initial_state: &[0.0; 4],
            samples: 1,
            displacements: c.as_ref(),
            noise: None,
        };
        assert_eq!(HacLiu.evaluate(&d).unwrap(), 0.0);
        // W₁₁ = 1/(4ζω³) with 2ζω = 0.1, ω = 2.
        let h2 = OpenLoopH2.evaluate(&d).unwrap();
        assert!((h2 - 1.0 / (2.0 * 0.1 * 4.0)).abs() < 1e-13, "{h2}");
    }

    /// `evaluate_all` (one simulation) against each criterion's own
    /// `evaluate`: the displacement criteria to the bit, the others to 1e-12.
    #[test]
    fn evaluate_all_agrees_with_evaluate() {
        let n = 6;
        let phi = Mat::from_fn(n, n, |i, j| {
            let (s, c) = (0.01 * (1 + i / 2) as f64).sin_cos();
            match (i / 2 == j / 2, i % 2, j % 2) {
                (true, 0, 0) | (true, 1, 1) => 0.999 * c,
                (true, 0, 1) => -0.999 * s,
                (true, 1, 0) => 0.999 * s,
                _ if j == i + 2 => 1e-3,
                _ => 0.0,
            }
        });
        let g = Mat::from_fn(n, n, |i, j| {
            if i < 3 {
                f64::from(u8::from(j == i + 3))
            } else if j < 3 {
                -f64::from(u8::from(i - 3 == j)) * (1 + j) as f64
            } else {
                -0.05 * f64::from(u8::from(i == j))
            }
        });
        let h = Mat::from_fn(n, 2, |i, j| f64::from(u8::from(i == 3 + j)));
        let k = Mat::from_fn(2, n, |i, j| ((i + 3 * j) as f64).sin());
        let p = Mat::<f64>::identity(n, n);
        let x0 = [1e-3, 0.0, -2e-3, 0.0, 5e-4, 0.0];
        let modal = Mat::from_fn(4, n, |i, j| {
            if j < 3 {
                ((i + 1) as f64 * (j + 1) as f64).sin()
            } else {
                0.0
            }
        });
        let lead = leading_displacements(3, n);
        let (eye, r2) = (Mat::<f64>::identity(n, n), Mat::<f64>::identity(2, 2));
        for c in [&lead, &modal] {
            for samples in [10, 5000] {
                let d = Design {
                    closed_loop: phi.as_ref(),
                    gain: k.as_ref(),
                    riccati: p.as_ref(),
                    continuous_a: g.as_ref(),
                    continuous_b: h.as_ref(),
                    initial_state: &x0,
                    samples,
                    displacements: c.as_ref(),
                    noise: Some(Noise {
                        covariance: eye.as_ref(),
                        state_weight: eye.as_ref(),
                        input_weight: r2.as_ref(),
                    }),
                };
                let all: Vec<Box<dyn Criterion>> =
                    BUILT_IN.iter().map(|n| by_name(n).unwrap()).collect();
                let refs: Vec<&dyn Criterion> = all.iter().map(|c| c.as_ref()).collect();
                for (c, got) in refs.iter().zip(evaluate_all(&refs, &d)) {
                    let got = got.unwrap();
                    let want = c.evaluate(&d).unwrap();
                    if c.name().ends_with("displacement") {
                        assert_eq!(got.to_bits(), want.to_bits(), "{}", c.name());
                    } else {
                        assert!(
                            (got - want).abs() <= 1e-12 * want.abs(),
                            "{}: {got} vs {want}",
                            c.name()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn sense_flips_a_maximised_criterion_and_reads_as_in_configs() {
        assert_eq!(Sense::Minimise.minimised(2.5), 2.5);
        assert_eq!(Sense::Maximise.minimised(2.5), -2.5);
        // Its own inverse: a searched value goes back to J.
        assert_eq!(
            Sense::Maximise.minimised(Sense::Maximise.minimised(3.0)),
            3.0
        );
        assert!(Sense::Minimise.better(1.0, 2.0) && !Sense::Minimise.better(2.0, 1.0));
        assert!(Sense::Maximise.better(2.0, 1.0) && !Sense::Maximise.better(1.0, 1.0));
        assert_eq!(
            serde_json::to_string(&Sense::Maximise).unwrap(),
            "\"maximise\""
        );
        let s: Sense = serde_json::from_str("\"minimise\"").unwrap();
        assert_eq!((s, s.as_str()), (Sense::Minimise, "minimise"));
        assert!(HacLiu.uses_continuous() && OpenLoopH2.uses_continuous());
        assert!(!QuadraticCost.uses_continuous());
    }
}
