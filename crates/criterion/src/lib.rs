//! Criteria that score a controlled placement; lower is better.
//!
//! A criterion sees one [`Design`]: the closed loop Φ = A − BK, the Riccati
//! solution P, the initial state and the horizon. The built-in ones:
//!
//! | name | J |
//! |---|---|
//! | `sum_abs_displacement` | Σₖ₌₀^{N−1} Σᵢ₌₁ⁿ \|qᵢ(k)\| — the paper's Table 1 |
//! | `sum_squared_displacement` | Σₖ₌₀^{N−1} Σᵢ₌₁ⁿ qᵢ(k)² |
//! | `quadratic_cost` | x₀ᵀ P x₀ — the LQR cost-to-go from x₀ over an infinite horizon |
//! | `expected_quadratic_cost` | tr P — the expected LQR cost for x₀ ~ (0, I) |
//!
//! qᵢ are the displacements y = C x ([`Design::displacements`]): the first n
//! of the 2n states x = [q; q̇] for a chain, the transverse deflections of a
//! beam's free nodes for a modal beam model. The
//! paper's eq. (1) prints Σ(x₁ + x₂) without absolute values; only
//! Σ(|x₁| + |x₂|) over 10 s reproduces its Table 1 (J = 2.24, 4.90, 1.71), so
//! that is `sum_abs_displacement`.

use faer::MatRef;
use thiserror::Error;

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
        name: &'static str,
        /// The value.
        value: f64,
    },
}

/// Result alias of this crate.
pub type Result<T, E = CriterionError> = std::result::Result<T, E>;

/// Everything a criterion may look at for one placement.
#[derive(Debug, Clone, Copy)]
pub struct Design<'a> {
    /// Closed loop Φ = A − BK (2n × 2n).
    pub closed_loop: MatRef<'a, f64>,
    /// Riccati solution P (2n × 2n).
    pub riccati: MatRef<'a, f64>,
    /// Initial state x(0) = [q(0); q̇(0)].
    pub initial_state: &'a [f64],
    /// Number of samples N (k = 0 … N−1).
    pub samples: usize,
    /// C (outputs × 2n): the displacements y = C x that the displacement
    /// criteria sum, e.g. [I 0] for a chain (x = [q; q̇]) or [Φ_w 0] for a
    /// modal beam model (the transverse w at every free node).
    pub displacements: MatRef<'a, f64>,
}

/// C = [I 0] (dof × states): the displacements are the first `dof` states,
/// as in x = [q; q̇] of a chain or any physical second-order model.
pub fn leading_displacements(dof: usize, states: usize) -> faer::Mat<f64> {
    faer::Mat::from_fn(dof, states, |i, j| f64::from(u8::from(i == j)))
}

/// A placement criterion; lower is better.
pub trait Criterion: Send + Sync {
    /// The criterion's name, as in the config.
    fn name(&self) -> &'static str;
    /// J for one design.
    fn evaluate(&self, design: &Design<'_>) -> Result<f64>;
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

fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CriterionError::NonFinite { name, value })
    }
}

impl Criterion for SumAbsDisplacement {
    fn name(&self) -> &'static str {
        "sum_abs_displacement"
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let j = quell_sim::fold_outputs(
            d.closed_loop,
            d.displacements,
            d.initial_state,
            d.samples,
            f64::abs,
        )?;
        finite(self.name(), j)
    }
}

impl Criterion for SumSquaredDisplacement {
    fn name(&self) -> &'static str {
        "sum_squared_displacement"
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let j = quell_sim::fold_outputs(
            d.closed_loop,
            d.displacements,
            d.initial_state,
            d.samples,
            |v| v * v,
        )?;
        finite(self.name(), j)
    }
}

impl Criterion for QuadraticCost {
    fn name(&self) -> &'static str {
        "quadratic_cost"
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
    fn name(&self) -> &'static str {
        "expected_quadratic_cost"
    }
    fn evaluate(&self, d: &Design<'_>) -> Result<f64> {
        let p = d.riccati;
        let j = (0..p.nrows().min(p.ncols())).map(|i| p[(i, i)]).sum();
        finite(self.name(), j)
    }
}

/// The names of the built-in criteria.
pub const BUILT_IN: [&str; 4] = [
    "sum_abs_displacement",
    "sum_squared_displacement",
    "quadratic_cost",
    "expected_quadratic_cost",
];

/// The built-in criterion of that name.
pub fn by_name(name: &str) -> Result<Box<dyn Criterion>> {
    Ok(match name {
        "sum_abs_displacement" => Box::new(SumAbsDisplacement),
        "sum_squared_displacement" => Box::new(SumSquaredDisplacement),
        "quadratic_cost" => Box::new(QuadraticCost),
        "expected_quadratic_cost" => Box::new(ExpectedQuadraticCost),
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
    use faer::mat;

    #[test]
    fn criteria_on_a_decaying_scalar_pair() {
        // Φ = diag(0.5, 0.25), dof = 1 (q = x₀, q̇ = x₁), x₀ = (1, 1), 3 samples.
        let phi = mat![[0.5, 0.0], [0.0, 0.25]];
        let p = mat![[2.0, 0.5], [0.5, 3.0]];
        let c = mat![[1.0, 0.0]];
        let d = Design {
            closed_loop: phi.as_ref(),
            riccati: p.as_ref(),
            initial_state: &[1.0, -1.0],
            samples: 3,
            displacements: c.as_ref(),
        };
        assert_eq!(SumAbsDisplacement.evaluate(&d).unwrap(), 1.75);
        assert_eq!(
            SumSquaredDisplacement.evaluate(&d).unwrap(),
            1.0 + 0.25 + 0.0625
        );
        assert_eq!(QuadraticCost.evaluate(&d).unwrap(), 2.0 - 1.0 + 3.0);
        assert_eq!(ExpectedQuadraticCost.evaluate(&d).unwrap(), 5.0);
        for name in BUILT_IN {
            assert_eq!(by_name(name).unwrap().name(), name);
        }
        assert!(matches!(
            by_name("nope"),
            Err(CriterionError::Unknown { .. })
        ));
    }
}
