//! Plant and placement → ZOH → DLQR → criterion.

use faer::MatRef;
use quell_criterion::{evaluate_all, Criterion, Design};
use quell_linalg::{zoh, DiscreteStateSpace};
use quell_lqr::{dlqr_discrete, DareOptions, Dlqr, LqrError, Weights};
use quell_plant::{Plant, StateSpace};

use crate::{DesignSpec, Result};

/// One placement's design: the models, the LQR design and the cost.
#[derive(Debug, Clone, PartialEq)]
pub struct LqrDesign {
    /// Locations (1-based) as given: input j is the actuator at `locations[j]`.
    pub locations: Vec<usize>,
    /// The continuous model ẋ = A_c x + B_c u of the placement.
    pub continuous: StateSpace,
    /// Its zero-order hold x(k+1) = A x(k) + B u(k) at the spec's dt.
    pub discrete: DiscreteStateSpace,
    /// The gain K (u = −K x), the Riccati solution P, the closed loop
    /// A − BK and their certificates.
    pub lqr: Dlqr,
    /// The criterion's J of the closed-loop transient from x(0).
    pub cost: f64,
}

/// What the criteria see of a placement besides its LQR design.
#[derive(Debug, Clone, Copy)]
pub struct Scoring<'a> {
    /// A_c of the continuous open loop (the gramian criteria's).
    pub continuous_a: MatRef<'a, f64>,
    /// B_c of the continuous open loop: the placement's actuator columns.
    pub continuous_b: MatRef<'a, f64>,
    /// x(0) of the transient.
    pub initial_state: &'a [f64],
    /// N samples k = 0 … N−1.
    pub samples: usize,
    /// C: the displacements y = C x.
    pub displacements: MatRef<'a, f64>,
}

/// Designs and scores one placement of `plant` in one call: its continuous
/// model, the zero-order hold at `spec.dt()`, the discrete LQR gain with
/// the spec's Q and R, and the spec's criterion on the closed-loop
/// transient from x(0) over N samples.
///
/// `locations` are 1-based, in the order of the inputs (input j is the
/// actuator at `locations[j]`). Q and x(0) must have one entry per state and
/// R one per actuator; a mismatch is [`crate::DesignError::Invalid`] naming
/// `q`, `r` or `initial_state`. The paper's design at location 3 (eq. 13,
/// Table 1):
///
/// ```
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use quell_criterion::SumAbsDisplacement;
/// use quell_design::{design, DesignSpec};
/// use quell_plant::Chain;
/// use faer::Mat;
///
/// let plant = Chain::paper().build()?;
/// let spec = DesignSpec::builder()
///     .dt(1e-3)
///     .weights(Mat::identity(4, 4).as_ref(), Mat::from_fn(1, 1, |_, _| 0.01).as_ref())
///     .criterion(Box::new(SumAbsDisplacement))
///     .initial_state(&[1e-3, 0.0, 0.0, 0.0])
///     .horizon(10.0)
///     .build()?;
/// let d = design(&plant, &[3], &spec)?;
/// let k: Vec<String> = (0..4).map(|j| format!("{:.4}", d.lqr.k[(0, j)])).collect();
/// assert_eq!(k, ["12.3341", "-3.4247", "-1.1017", "-11.5433"]);
/// assert_eq!(format!("{:.4}", d.cost), "1.7075");
/// assert_eq!(d.discrete.dt, 1e-3);
/// # Ok(())
/// # }
/// ```
pub fn design<P: Plant + ?Sized>(
    plant: &P,
    locations: &[usize],
    spec: &DesignSpec,
) -> Result<LqrDesign> {
    let continuous = plant.state_space(locations)?;
    spec.check_fits(continuous.a.nrows(), continuous.b.ncols())?;
    let discrete = zoh(continuous.a.as_ref(), continuous.b.as_ref(), spec.dt())?;
    let displacements = plant.displacement_outputs();
    let scoring = Scoring {
        continuous_a: continuous.a.as_ref(),
        continuous_b: continuous.b.as_ref(),
        initial_state: spec.initial_state(),
        samples: spec.samples(),
        displacements: displacements.as_ref(),
    };
    let (lqr, values) = design_discrete(
        &discrete,
        spec.weights(),
        spec.options(),
        &scoring,
        &[spec.criterion()],
    )?;
    // One criterion, one value.
    let cost = values.into_iter().next().unwrap_or(Ok(f64::NAN))?;
    Ok(LqrDesign {
        locations: locations.to_vec(),
        continuous,
        discrete,
        lqr,
        cost,
    })
}

/// The step every design shares once its discrete model is known: the
/// certified DLQR gain, then every criterion's J on the closed loop, in
/// order, with one simulation for the time-domain ones ([`evaluate_all`]).
/// [`design`] calls it after its zero-order hold, and so does a study for
/// each placement (on the columns of its one all-locations ZOH).
pub fn design_discrete(
    discrete: &DiscreteStateSpace,
    weights: &Weights,
    options: &DareOptions,
    scoring: &Scoring<'_>,
    criteria: &[&dyn Criterion],
) -> std::result::Result<(Dlqr, Vec<quell_criterion::Result<f64>>), LqrError> {
    let lqr = dlqr_discrete(discrete, weights, options)?;
    let values = evaluate_all(
        criteria,
        &Design {
            closed_loop: lqr.closed_loop.as_ref(),
            gain: lqr.k.as_ref(),
            riccati: lqr.p.as_ref(),
            continuous_a: scoring.continuous_a,
            continuous_b: scoring.continuous_b,
            initial_state: scoring.initial_state,
            samples: scoring.samples,
            displacements: scoring.displacements,
        },
    );
    Ok((lqr, values))
}
