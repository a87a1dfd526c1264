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

use faer::{Mat, MatRef};
use quell_criterion::Criterion;
use quell_linalg::{spectral_radius, zoh, StateSpace};

use crate::estimator::{LqgLoop, Sensors};
use crate::replay;
use crate::{DesignError, Result};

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
    a: Mat<f64>,
    b: Mat<f64>,
    /// [D_v 0], [D_kept 0], [D_added 0] (outputs × 2N).
    c: Mat<f64>,
    kept: Mat<f64>,
    added: Mat<f64>,
    sensors: Option<Sensors>,
    x0: Vec<f64>,
    /// N coordinates of the validation model, r of the nominal one.
    big: usize,
    small: usize,
    pub(crate) rank: bool,
}

impl Validation {
    /// Checks it against the nominal model (`states` = 2r, `locations`,
    /// its displacement outputs `outputs`) and discretises at `dt`; errors
    /// name `validation`.
    pub(crate) fn prepare(
        self,
        states: usize,
        locations: usize,
        outputs: usize,
        ranked: &dyn Criterion,
        dt: f64,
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
        let (a, gamma) = zoh(m.a.as_ref(), Mat::<f64>::identity(big2, big2).as_ref(), dt)?;
        let b = &gamma * &m.b;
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
        Ok(Prepared {
            kept: split(true),
            added: split(false),
            c: m.c.clone(),
            a,
            b,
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
        // State i of the nominal model is validation state sel(i).
        let sel = |i: usize| if i < small { i } else { big + i - small };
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
        let (phi, gain) = replay::closed_loop(
            self.a.as_ref(),
            b.as_ref(),
            k,
            sel,
            lqg.zip(rows.as_ref().map(|r| r.as_ref())),
        );
        let mut x0 = self.x0.clone();
        x0.resize(phi.nrows(), 0.0);
        let rho = spectral_radius("the validation loop", phi.as_ref())?;
        if rho.is_nan() || rho >= 1.0 {
            return Ok(Validated {
                stable: false,
                spectral_radius: rho,
                cost: None,
                residual_share: None,
            });
        }
        let (cost, s) = replay::transient_cost(
            ranked,
            phi.as_ref(),
            gain.as_ref(),
            self.c.as_ref(),
            &[self.kept.as_ref(), self.added.as_ref()],
            &x0,
            samples,
        )?;
        let whole = s[0].sum_abs + s[1].sum_abs;
        Ok(Validated {
            stable: true,
            spectral_radius: rho,
            cost: Some(cost),
            residual_share: Some(if whole > 0.0 {
                s[1].sum_abs / whole
            } else {
                0.0
            }),
        })
    }
}
