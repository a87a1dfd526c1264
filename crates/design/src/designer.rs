//! The per-placement pipeline, written once: the placement's columns of one
//! all-locations zero-order hold → the certified DLQR gain → every criterion
//! (one simulation of the transient) → the input limit.

use std::sync::OnceLock;

use faer::{Mat, Side};
use quell_criterion::{evaluate_all, Criterion, Design, Noise, PeakInput};
use quell_linalg::{lyapunov_discrete, zoh, DiscreteStateSpace, StateSpace};
use quell_lqr::{dlqr_with, Dlqr, Weights};
use quell_plant::{check_placement, Plant};

use crate::estimator::{Estimator, LqgLoop, Prepared};
use crate::robust::{self, RobustStats, Uncertainty};
use crate::validation::{self, Validated, Validation};
use crate::{DesignError, DesignSpec, Result};

/// The input unit of a user's own state space, whose units quell cannot know.
const USER_UNIT: &str = "units";

/// Designs placements of one plant with one spec.
///
/// Built once: [`Designer::new`] takes the plant's continuous model with an
/// actuator at every candidate location, ẋ = A_c x + B_c u, y = C x, and
/// does the study's one zero-order hold
///
/// ```text
///     [[A, Γ], [0, I]] = exp([[A_c, I], [0, 0]]·dt),   B = Γ B_c,
/// ```
///
/// so that a placement only picks columns of B: the ZOH's cost does not
/// grow with the number of locations or placements. Then
/// [`Designer::design`] gives any placement's discrete model, gain and
/// costs.
pub struct Designer {
    /// The continuous model with every location (absent when built from a
    /// discrete model): A_c and B_c for the gramian criteria.
    continuous: Option<StateSpace>,
    /// A, B (one column per location), C and dt.
    discrete: DiscreteStateSpace,
    spec: DesignSpec,
    /// Q with R's leading m×m block for a placement of m actuators
    /// (`weights[m − 1]`; the last is the spec's own).
    weights: Vec<Weights>,
    /// The plant's input unit, for the input limit's message.
    unit: &'static str,
    /// Γ = ∫₀^dt e^{A_c s} ds of the one ZOH (B = Γ B_c), for the process
    /// noise's input; absent when built from a discrete model.
    gamma: Option<Mat<f64>>,
    /// The estimator of an output-feedback (LQG) design; `None`: full state.
    estimator: Option<Prepared>,
    /// The spillover validation model, discretised once.
    validation: Option<validation::Prepared>,
    /// The sampled plants of a robust evaluation, discretised once.
    robust: Option<robust::Prepared>,
    /// ρ = λ_min(R): the relaxation's weight of every actuator.
    rho: f64,
    /// Q with R = ρ·I of m actuators (`relaxed[m − 1]`), made when first needed.
    relaxed: Vec<OnceLock<Weights>>,
}

/// One placement's design.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementDesign {
    /// Locations (1-based) as given: input j is the actuator at `locations[j]`.
    pub locations: Vec<usize>,
    /// Its zero-order hold x(k+1) = A x(k) + B u(k), y(k) = C x(k) at the
    /// spec's dt (B: the placement's columns).
    pub discrete: DiscreteStateSpace,
    /// The gain K (u = −K x), the Riccati solution P, the closed loop
    /// A − BK and their certificates.
    pub lqr: Dlqr,
    /// The ranked criterion's J.
    pub cost: f64,
    /// The other criteria of the spec, in its order: name and J, `None`
    /// where one could not be evaluated (e.g. no gramian of an undamped plant).
    pub criteria: Vec<(String, Option<f64>)>,
    /// With an estimator: the Kalman filter and the LQG loop the criteria scored.
    pub lqg: Option<LqgLoop>,
    /// The ranked criterion's J on the design model (`cost` unless a
    /// validation ranks).
    pub nominal_cost: f64,
    /// The spillover validation, when the designer has one.
    pub validation: Option<Validated>,
    /// J over the sampled plants, when the designer has them.
    pub robust: Option<RobustStats>,
}

/// A placement's design without its model: what a search keeps
/// ([`Designer::evaluate`], which copies no matrix of the plant).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Locations (1-based) as given.
    pub locations: Vec<usize>,
    /// K, P, A − BK and their certificates.
    pub lqr: Dlqr,
    /// The ranked criterion's J.
    pub cost: f64,
    /// The other criteria, as in [`PlacementDesign::criteria`].
    pub criteria: Vec<(String, Option<f64>)>,
    /// As in [`PlacementDesign::lqg`].
    pub lqg: Option<LqgLoop>,
    /// As in [`PlacementDesign::nominal_cost`].
    pub nominal_cost: f64,
    /// As in [`PlacementDesign::validation`].
    pub validation: Option<Validated>,
    /// As in [`PlacementDesign::robust`].
    pub robust: Option<RobustStats>,
}

impl Designer {
    /// The designer of `plant`'s placements: its model with an actuator at
    /// every location 1 … L, discretised once.
    pub fn new<P: Plant + ?Sized>(plant: &P, spec: DesignSpec) -> Result<Self> {
        let all: Vec<usize> = (1..=plant.locations()).collect();
        let continuous = plant.state_space(&all)?;
        Self::build(continuous, spec, plant.input_unit())
    }

    /// The designer of a user's continuous model ẋ = A x + B u, y = C x:
    /// column ℓ of B is location ℓ + 1, C gives the displacements the
    /// criteria score.
    pub fn from_state_space(system: &StateSpace, spec: DesignSpec) -> Result<Self> {
        let checked = StateSpace::new(system.a.clone(), system.b.clone(), system.c.clone())?;
        Self::build(checked, spec, USER_UNIT)
    }

    /// The designer of a user's discrete model x(k+1) = A x(k) + B u(k),
    /// y(k) = C x(k): column ℓ of B is location ℓ + 1. Its dt must be the
    /// spec's. Without a continuous model the gramian criteria
    /// ([`Criterion::uses_continuous`]) are refused, naming `criteria`.
    pub fn from_discrete(system: &DiscreteStateSpace, spec: DesignSpec) -> Result<Self> {
        let d = system;
        let checked = DiscreteStateSpace::new(d.a.clone(), d.b.clone(), d.c.clone(), d.dt)?;
        if checked.dt != spec.dt() {
            return Err(DesignError::Invalid {
                field: "dt",
                rule: format!(
                    "must be the discrete model's sample time {}, got {}",
                    checked.dt,
                    spec.dt()
                ),
            });
        }
        if let Some(c) = spec.criteria().find(|c| c.uses_continuous()) {
            return Err(DesignError::Invalid {
                field: "criteria",
                rule: format!(
                    "`{}` reads the continuous model (A_c, B_c), which a discrete model does not \
                     have: build the designer from the plant or a continuous StateSpace",
                    c.name()
                ),
            });
        }
        Self::with_model(None, checked, spec, USER_UNIT)
    }

    fn build(continuous: StateSpace, spec: DesignSpec, unit: &'static str) -> Result<Self> {
        let n = continuous.states();
        let (a, gamma) = zoh(
            continuous.a.as_ref(),
            Mat::<f64>::identity(n, n).as_ref(),
            spec.dt(),
        )?;
        let discrete = DiscreteStateSpace {
            b: &gamma * &continuous.b,
            a,
            c: continuous.c.clone(),
            dt: spec.dt(),
        };
        let mut d = Self::with_model(Some(continuous), discrete, spec, unit)?;
        d.gamma = Some(gamma);
        Ok(d)
    }

    fn with_model(
        continuous: Option<StateSpace>,
        discrete: DiscreteStateSpace,
        spec: DesignSpec,
        unit: &'static str,
    ) -> Result<Self> {
        spec.check_states(discrete.states())?;
        let r = spec.weights().r().nrows();
        let mut weights = (1..r)
            .map(|m| spec.weights().leading(m))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        weights.push(spec.weights().clone());
        // R is symmetric positive definite (checked by `Weights`).
        let rho = spec
            .weights()
            .r()
            .self_adjoint_eigenvalues(Side::Lower)
            .ok()
            .and_then(|l| l.first().copied())
            .unwrap_or(f64::NAN);
        let relaxed = (0..discrete.inputs()).map(|_| OnceLock::new()).collect();
        Ok(Self {
            continuous,
            discrete,
            spec,
            weights,
            unit,
            gamma: None,
            estimator: None,
            validation: None,
            robust: None,
            rho,
            relaxed,
        })
    }

    /// The designer that also runs every placement's nominal controller on
    /// sampled plants ([`crate::robust`]), the same samples for every
    /// placement; with a ranked statistic the cost is that statistic, and
    /// a placement without it (an unstable sample under `Worst`) is
    /// infeasible. Errors name `uncertainty` or `robust`.
    pub fn with_uncertainty(mut self, uncertainty: Uncertainty) -> Result<Self> {
        let prepared = uncertainty.prepare(
            self.discrete.states(),
            self.locations(),
            self.spec.criterion(),
            self.spec.dt(),
        )?;
        self.robust = Some(prepared);
        Ok(self)
    }

    /// The designer that also runs every placement's controller on a
    /// validation model with more modes ([`crate::validation`]); with
    /// `rank` the cost is the validation loop's J and an unstable
    /// validation loop makes the placement infeasible. Errors name
    /// `validation`.
    pub fn with_validation(mut self, validation: Validation) -> Result<Self> {
        let prepared = validation.prepare(
            self.discrete.states(),
            self.locations(),
            self.discrete.c.nrows(),
            self.spec.criterion(),
            self.spec.dt(),
        )?;
        if self.estimator.is_some() && !prepared.has_sensors() {
            return Err(DesignError::Invalid {
                field: "validation",
                rule: "an LQG design's validation needs the sensors on the validation model".into(),
            });
        }
        self.validation = Some(prepared);
        Ok(self)
    }

    /// The designer of output-feedback (LQG) designs: every placement then
    /// gets the steady-state Kalman filter of its sensors (certified like
    /// the gain; sensors that do not detect the model make it infeasible)
    /// and its criteria score the loop on [x; x̂] ([`crate::estimator`]):
    /// the true state's displacements, the applied u = −K x̂, x̂(0) = 0.
    /// Errors name `estimator.<field>`.
    pub fn with_estimator(mut self, estimator: Estimator) -> Result<Self> {
        let gamma_d = match &self.gamma {
            Some(g) if g.ncols() == estimator.process_noise.nrows() => g * &estimator.process_noise,
            Some(_) => {
                return Err(DesignError::Invalid {
                    field: "estimator.process_noise",
                    rule: format!(
                        "must have {} rows (one per state), got {}",
                        self.discrete.states(),
                        estimator.process_noise.nrows()
                    ),
                })
            }
            None => estimator.process_noise.clone(),
        };
        let prepared = estimator.prepare(
            self.discrete.states(),
            self.locations(),
            self.weights.len(),
            gamma_d,
        )?;
        self.estimator = Some(prepared);
        Ok(self)
    }

    /// Whether placements get a Kalman filter (an LQG design).
    pub fn has_estimator(&self) -> bool {
        self.estimator.is_some()
    }

    /// The spec.
    pub fn spec(&self) -> &DesignSpec {
        &self.spec
    }

    /// The designer with `criterion` ranking instead of the spec's first.
    pub fn with_criterion(mut self, criterion: Box<dyn Criterion>) -> Self {
        self.spec = self.spec.with_criterion(criterion);
        self
    }

    /// The designer with `criterion` evaluated after the spec's others.
    pub fn with_extra_criterion(mut self, criterion: Box<dyn Criterion>) -> Self {
        self.spec = self.spec.with_extra_criterion(criterion);
        self
    }

    /// The continuous model with every location (A_c, B_c, C); `None` for
    /// a designer built from a discrete model.
    pub fn continuous(&self) -> Option<&StateSpace> {
        self.continuous.as_ref()
    }

    /// The discrete model with every location: A, B (one column per
    /// location), C, dt.
    pub fn discrete(&self) -> &DiscreteStateSpace {
        &self.discrete
    }

    /// The number of candidate locations L.
    pub fn locations(&self) -> usize {
        self.discrete.inputs()
    }

    /// Designs and scores the placement `locations` (1-based, in the order
    /// of the inputs): its columns of B, the certified DLQR gain with Q and
    /// R (R's leading block for fewer actuators than R has rows, as a
    /// search's partial placements), every criterion of the spec on the
    /// closed-loop transient from x(0), and the input limit.
    ///
    /// The paper's design at location 3 (eq. 13, Table 1):
    ///
    /// ```
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// use faer::Mat;
    /// use quell_criterion::SumAbsDisplacement;
    /// use quell_design::{DesignSpec, Designer};
    /// use quell_plant::Chain;
    ///
    /// let spec = DesignSpec::builder()
    ///     .dt(1e-3)
    ///     .weights(Mat::identity(4, 4).as_ref(), Mat::from_fn(1, 1, |_, _| 0.01).as_ref())
    ///     .criterion(Box::new(SumAbsDisplacement))
    ///     .initial_state(&[1e-3, 0.0, 0.0, 0.0])
    ///     .horizon(10.0)
    ///     .build()?;
    /// let designer = Designer::new(&Chain::paper().build()?, spec)?;
    /// let d = designer.design(&[3])?;
    /// let k: Vec<String> = (0..4).map(|j| format!("{:.4}", d.lqr.k[(0, j)])).collect();
    /// assert_eq!(k, ["12.3341", "-3.4247", "-1.1017", "-11.5433"]);
    /// assert_eq!(format!("{:.4}", d.cost), "1.7075");
    /// assert_eq!(d.discrete.dt, 1e-3);
    /// # Ok(())
    /// # }
    /// ```
    pub fn design(&self, locations: &[usize]) -> Result<PlacementDesign> {
        let b = self.columns(locations)?;
        let e = self.evaluate_columns(locations, &b)?;
        let d = &self.discrete;
        Ok(PlacementDesign {
            locations: e.locations,
            discrete: DiscreteStateSpace {
                a: d.a.clone(),
                b,
                c: d.c.clone(),
                dt: d.dt,
            },
            lqr: e.lqr,
            cost: e.cost,
            criteria: e.criteria,
            lqg: e.lqg,
            nominal_cost: e.nominal_cost,
            validation: e.validation,
            robust: e.robust,
        })
    }

    /// [`Designer::design`] without the placement's model: the same gain
    /// and costs, with no copy of A or C (a search's per-placement path).
    pub fn evaluate(&self, locations: &[usize]) -> Result<Evaluation> {
        let b = self.columns(locations)?;
        self.evaluate_columns(locations, &b)
    }

    /// ρ = λ_min(R), the weight of every actuator in [`Designer::relaxed_cost`].
    pub fn relaxed_weight(&self) -> f64 {
        self.rho
    }

    /// The ranked criterion's J of the relaxation of `locations` (1-based,
    /// distinct, any number from 1 to L): their columns of B with
    /// R = ρ·I, ρ = λ_min(R) ([`Designer::relaxed_weight`]), scored without
    /// the input limit and the other criteria. R ⪰ ρ·I and an actuator may
    /// stay idle, so for a criterion that is
    /// [monotone](Criterion::monotone) J of any placement T ⊆ `locations`
    /// is no better than this (the monotone bound, docs/search.md).
    pub fn relaxed_cost(&self, locations: &[usize]) -> Result<f64> {
        check_placement(locations, self.locations())?;
        if locations.is_empty() || self.rho.is_nan() || self.rho <= 0.0 {
            return Err(DesignError::Invalid {
                field: "r",
                rule: "the relaxation needs an actuator and a positive definite R".into(),
            });
        }
        let m = locations.len();
        let cell = &self.relaxed[m - 1];
        if cell.get().is_none() {
            let r = Mat::from_fn(m, m, |i, j| if i == j { self.rho } else { 0.0 });
            // Another thread may have set it meanwhile: the same weights.
            let _ = cell.set(Weights::new(self.spec.weights().q(), r.as_ref())?);
        }
        let weights = cell.get().ok_or(DesignError::Invalid {
            field: "r",
            rule: "the relaxation's weights could not be made".into(),
        })?;
        let b = self.pick(locations);
        Ok(self.pipeline(locations, &b, weights, true)?.cost)
    }

    /// The placement's columns of B, after checking it.
    fn columns(&self, locations: &[usize]) -> Result<Mat<f64>> {
        check_placement(locations, self.locations())?;
        let r = self.weights.len();
        if locations.is_empty() || locations.len() > r {
            return Err(DesignError::Invalid {
                field: "r",
                rule: format!(
                    "must be {m}×{m} (one row per actuator), got {r}×{r}",
                    m = locations.len()
                ),
            });
        }
        Ok(self.pick(locations))
    }

    /// Columns `locations` (checked) of B.
    fn pick(&self, locations: &[usize]) -> Mat<f64> {
        let all = &self.discrete.b;
        Mat::from_fn(all.nrows(), locations.len(), |i, j| {
            all[(i, locations[j] - 1)]
        })
    }

    /// The pipeline on the placement's columns `b` of B.
    fn evaluate_columns(&self, locations: &[usize], b: &Mat<f64>) -> Result<Evaluation> {
        self.pipeline(locations, b, &self.weights[locations.len() - 1], false)
    }

    /// DLQR with `weights`, then the criteria and the input limit (only the
    /// ranked criterion and no limit for a relaxation).
    fn pipeline(
        &self,
        locations: &[usize],
        b: &Mat<f64>,
        weights: &Weights,
        relaxation: bool,
    ) -> Result<Evaluation> {
        let lqr = dlqr_with(
            self.discrete.a.as_ref(),
            b.as_ref(),
            weights,
            self.spec.options(),
        )?;
        // A_c (the same for every placement) and the placement's columns of
        // B_c, for the gramian criteria; empty without a continuous model
        // (no criterion that reads them is accepted then).
        let empty = Mat::<f64>::zeros(0, 0);
        let (a_c, b_c) = match &self.continuous {
            Some(c) => (
                c.a.as_ref(),
                Mat::from_fn(c.b.nrows(), locations.len(), |i, j| {
                    c.b[(i, locations[j] - 1)]
                }),
            ),
            None => (empty.as_ref(), Mat::zeros(0, locations.len())),
        };
        // One simulation serves the ranked criterion, the others and the
        // input limit's peak |u|.
        let peak = PeakInput;
        let mut all: Vec<&dyn Criterion> = if relaxation {
            vec![self.spec.criterion()]
        } else {
            self.spec.criteria().collect()
        };
        let limit = self.spec.max_input().filter(|_| !relaxation);
        if limit.is_some() {
            all.push(&peak);
        }
        let lqg = match &self.estimator {
            Some(e) => Some(e.close(
                self.discrete.a.as_ref(),
                b.as_ref(),
                lqr.k.as_ref(),
                locations,
                self.spec.options(),
            )?),
            None => None,
        };
        let values = match &lqg {
            None => evaluate_all(
                &all,
                &Design {
                    closed_loop: lqr.closed_loop.as_ref(),
                    gain: lqr.k.as_ref(),
                    riccati: lqr.p.as_ref(),
                    continuous_a: a_c,
                    continuous_b: b_c.as_ref(),
                    initial_state: self.spec.initial_state(),
                    samples: self.spec.samples(),
                    displacements: self.discrete.c.as_ref(),
                    noise: None,
                },
            ),
            Some(l) => {
                let n = self.discrete.states();
                let c = &self.discrete.c;
                let displacements =
                    Mat::from_fn(c.nrows(), 2 * n, |i, j| if j < n { c[(i, j)] } else { 0.0 });
                let mut x0 = self.spec.initial_state().to_vec();
                x0.resize(2 * n, 0.0);
                let riccati = self.loop_cost_to_go(l, weights)?;
                evaluate_all(
                    &all,
                    &Design {
                        closed_loop: l.closed_loop.as_ref(),
                        gain: l.gain.as_ref(),
                        riccati: riccati.as_ref(),
                        continuous_a: a_c,
                        continuous_b: b_c.as_ref(),
                        initial_state: &x0,
                        samples: self.spec.samples(),
                        displacements: displacements.as_ref(),
                        noise: Some(Noise {
                            covariance: l.noise_covariance.as_ref(),
                            state_weight: weights.q(),
                            input_weight: weights.r(),
                        }),
                    },
                )
            }
        };
        let mut values = values.into_iter();
        let cost = values.next().unwrap_or(Ok(f64::NAN))?;
        let criteria: Vec<(String, Option<f64>)> = self
            .spec
            .criteria()
            .skip(1)
            .zip(values.by_ref())
            .map(|(c, v)| (c.name().to_string(), v.ok()))
            .collect();
        if let Some(max) = limit {
            let peak = values.next().unwrap_or(Ok(f64::NAN))?;
            // A NaN peak is no proof of staying within the limit.
            if peak.is_nan() || peak > max {
                return Err(DesignError::InputLimit {
                    peak,
                    max,
                    unit: self.unit,
                });
            }
        }
        let nominal_cost = cost;
        let mut cost = cost;
        let validation = match &self.validation {
            None => None,
            Some(v) => {
                let r = v.validate(
                    self.spec.criterion(),
                    lqr.k.as_ref(),
                    locations,
                    lqg.as_ref(),
                    self.spec.samples(),
                )?;
                if v.rank {
                    match r.cost {
                        Some(j) => cost = j,
                        None => {
                            return Err(DesignError::ValidationUnstable {
                                spectral_radius: r.spectral_radius,
                                nominal_cost,
                            })
                        }
                    }
                }
                Some(r)
            }
        };
        let robust = match &self.robust {
            None => None,
            Some(r) => {
                let stats = r.evaluate(
                    self.spec.criterion(),
                    lqr.k.as_ref(),
                    locations,
                    lqg.as_ref(),
                    nominal_cost,
                    self.discrete.c.as_ref(),
                    self.spec.initial_state(),
                    self.spec.samples(),
                )?;
                if let Some(statistic) = r.rank {
                    cost = stats.ranked(statistic).ok_or(DesignError::NotRobust {
                        stable_fraction: stats.stable_fraction,
                        nominal_cost,
                    })?;
                }
                Some(stats)
            }
        };
        Ok(Evaluation {
            locations: locations.to_vec(),
            lqr,
            cost,
            criteria,
            lqg,
            nominal_cost,
            validation,
            robust,
        })
    }

    /// The LQG loop's cost-to-go over the true state, what `riccati` is to
    /// the quadratic criteria there: X = Φᵀ X Φ + blkdiag(Q, 0) + [0 K]ᵀ R [0 K]
    /// on z = [x; x̂], returned as blkdiag(X_xx, 0) so that with x̂(0) = 0
    /// x(0)ᵀ X_xx x(0) is the loop's Σ xᵀQx + uᵀRu and tr X_xx its mean for
    /// x(0) ~ (0, I).
    fn loop_cost_to_go(&self, l: &LqgLoop, weights: &Weights) -> Result<Mat<f64>> {
        let n = self.discrete.states();
        let (q, r) = (weights.q(), weights.r());
        let grg = &(l.gain.transpose() * r) * &l.gain;
        let stage = Mat::from_fn(2 * n, 2 * n, |i, j| {
            grg[(i, j)] + if i < n && j < n { q[(i, j)] } else { 0.0 }
        });
        let x = lyapunov_discrete(l.closed_loop.transpose(), stage.as_ref())
            .map_err(DesignError::Loop)?;
        Ok(Mat::from_fn(2 * n, 2 * n, |i, j| {
            if i < n && j < n {
                x[(i, j)]
            } else {
                0.0
            }
        }))
    }
}

/// Designs and scores one placement of `plant` in one call:
/// [`Designer::new`]`(plant, spec)` then [`Designer::design`]`(locations)`.
/// To design many placements of one plant, build the [`Designer`] once.
pub fn design<P: Plant + ?Sized>(
    plant: &P,
    locations: &[usize],
    spec: &DesignSpec,
) -> Result<PlacementDesign> {
    Designer::new(plant, spec.clone())?.design(locations)
}
