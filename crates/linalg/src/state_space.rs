//! The two state-space models of the field, in python-control's words
//! (`StateSpace(A, B, C, D, dt)`): a continuous ẋ = A x + B u, y = C x and
//! its sampled x(k+1) = A x(k) + B u(k), y(k) = C x(k). Mechanical outputs
//! (displacements) have no feedthrough, so there is no D.

use faer::Mat;

use crate::norm::{ensure_finite, ensure_shape, ensure_square};
use crate::{zoh, LinalgError, Result};

/// A continuous-time model ẋ = A x + B u, y = C x.
///
/// Written A_c, B_c in the docs where it meets the discrete (A, B) of its
/// zero-order hold. The columns of B are a plant's actuator inputs (every
/// candidate location, or one placement's); the rows of C its outputs (the
/// displacements the criteria score).
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// The state matrix A (n×n).
    pub a: Mat<f64>,
    /// The input matrix B (n×m), one column per input.
    pub b: Mat<f64>,
    /// The output matrix C (p×n), one row per output.
    pub c: Mat<f64>,
}

/// A discrete-time model x(k+1) = A x(k) + B u(k), y(k) = C x(k), sampled
/// every `dt` seconds; from a continuous model by [`StateSpace::zoh`]:
///
/// ```text
///     A = e^{A_c dt},   B = ∫₀^dt e^{A_c s} ds · B_c,   C = C_c.
/// ```
///
/// The sample time travels with the matrices, so nothing downstream (the
/// horizon's sample count, a simulation's time axis) can pair them with
/// another dt.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteStateSpace {
    /// State transition matrix A (n×n).
    pub a: Mat<f64>,
    /// Input matrix B (n×m).
    pub b: Mat<f64>,
    /// Output matrix C (p×n).
    pub c: Mat<f64>,
    /// Sample time dt (s), finite and > 0.
    pub dt: f64,
}

/// A square, B with A's rows, C with A's columns, every entry finite.
fn check(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> Result<()> {
    ensure_square("A", a.as_ref())?;
    let n = a.nrows();
    ensure_shape("B", b.as_ref(), n, b.ncols())?;
    ensure_shape("C", c.as_ref(), c.nrows(), n)?;
    ensure_finite("A", a.as_ref())?;
    ensure_finite("B", b.as_ref())?;
    ensure_finite("C", c.as_ref())
}

impl StateSpace {
    /// A checked model: A square, B with A's rows, C with A's columns, all
    /// finite; the error names the matrix.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>) -> Result<Self> {
        check(&a, &b, &c)?;
        Ok(Self { a, b, c })
    }

    /// Number of states n.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs m.
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of outputs p.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    /// The zero-order hold at `dt` (s): python-control's `c2d(sys, dt, 'zoh')`.
    ///
    /// ```
    /// use quell_linalg::{Mat, StateSpace};
    /// // A single integrator ẋ = u, y = x: A = 1, B = dt, C = 1.
    /// let sys = StateSpace::new(Mat::zeros(1, 1), Mat::identity(1, 1), Mat::identity(1, 1)).unwrap();
    /// let d = sys.zoh(0.25).unwrap();
    /// assert_eq!((d.a[(0, 0)], d.c[(0, 0)], d.dt), (1.0, 1.0, 0.25));
    /// assert!((d.b[(0, 0)] - 0.25).abs() < 1e-16);
    /// ```
    pub fn zoh(&self, dt: f64) -> Result<DiscreteStateSpace> {
        ensure_shape("C", self.c.as_ref(), self.c.nrows(), self.states())?;
        let (a, b) = zoh(self.a.as_ref(), self.b.as_ref(), dt)?;
        Ok(DiscreteStateSpace {
            a,
            b,
            c: self.c.clone(),
            dt,
        })
    }
}

impl DiscreteStateSpace {
    /// A checked model (see [`StateSpace::new`]) with dt finite and > 0.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, dt: f64) -> Result<Self> {
        check(&a, &b, &c)?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(LinalgError::InvalidScalar {
                what: "dt",
                rule: "finite and > 0",
                value: dt,
            });
        }
        Ok(Self { a, b, c, dt })
    }

    /// Number of states n.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs m.
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of outputs p.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn shapes_and_values_are_checked_naming_the_matrix() {
        let a = mat![[0.0, 1.0], [-1.0, 0.0]];
        let b = mat![[0.0], [1.0]];
        let c = mat![[1.0, 0.0]];
        assert!(StateSpace::new(a.clone(), b.clone(), c.clone()).is_ok());
        let wide_c = Mat::<f64>::zeros(1, 3);
        assert!(matches!(
            StateSpace::new(a.clone(), b.clone(), wide_c),
            Err(LinalgError::DimensionMismatch { what: "C", .. })
        ));
        let mut nan_b = b.clone();
        nan_b[(1, 0)] = f64::NAN;
        assert!(matches!(
            StateSpace::new(a.clone(), nan_b, c.clone()),
            Err(LinalgError::NonFinite { what: "B", .. })
        ));
        assert!(matches!(
            DiscreteStateSpace::new(a, b, c, 0.0),
            Err(LinalgError::InvalidScalar { what: "dt", .. })
        ));
    }

    #[test]
    fn zoh_keeps_c_and_dt() {
        // ẍ = −x + u sampled at 0.1 s: C is carried over, A and B are the pair of `zoh`.
        let sys = StateSpace::new(
            mat![[0.0, 1.0], [-1.0, 0.0]],
            mat![[0.0], [1.0]],
            mat![[2.0, 0.0]],
        )
        .unwrap();
        let d = sys.zoh(0.1).unwrap();
        let (a, b) = zoh(sys.a.as_ref(), sys.b.as_ref(), 0.1).unwrap();
        assert_eq!((d.states(), d.inputs(), d.outputs()), (2, 1, 1));
        assert_eq!(d.c, sys.c);
        assert_eq!((d.a, d.b, d.dt), (a, b, 0.1));
    }
}
