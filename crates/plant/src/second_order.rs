//! The general second-order model M q̈ + C q̇ + K q = F u.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};
use quell_linalg::{asymmetry, StateSpace};

use crate::{PlantError, Result};

/// Relative asymmetry above which M, C or K is rejected.
const SYMMETRY_TOL: f64 = 1e-12;

/// A validated second-order mechanical system with candidate actuator locations.
///
/// Invariants, checked by [`SecondOrderSystem::new`]: M, C, K are n×n, finite
/// and symmetric; M is positive definite; F is n×L with L ≥ 1 finite columns,
/// column ℓ−1 being the force pattern of an actuator at location ℓ.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondOrderSystem {
    mass: Mat<f64>,
    damping: Mat<f64>,
    stiffness: Mat<f64>,
    influence: Mat<f64>,
    /// M⁻¹K and M⁻¹C, computed once: every placement shares them.
    minv_k: Mat<f64>,
    minv_c: Mat<f64>,
    minv_f: Mat<f64>,
}

impl SecondOrderSystem {
    /// Validates and builds the model from M, C, K and the force-influence matrix F.
    pub fn new(
        mass: Mat<f64>,
        damping: Mat<f64>,
        stiffness: Mat<f64>,
        influence: Mat<f64>,
    ) -> Result<Self> {
        let n = mass.nrows();
        if n == 0 {
            return Err(PlantError::Empty);
        }
        for (field, m) in [
            ("mass", &mass),
            ("damping", &damping),
            ("stiffness", &stiffness),
        ] {
            check_shape(field, m.as_ref(), n, n)?;
            check_finite(field, m.as_ref())?;
            let asym = asymmetry(m.as_ref());
            if asym > SYMMETRY_TOL {
                return Err(PlantError::Matrix {
                    field,
                    rule: format!("must be symmetric (relative asymmetry {asym:.3e})"),
                });
            }
        }
        check_shape("influence", influence.as_ref(), n, influence.ncols())?;
        if influence.ncols() == 0 {
            return Err(PlantError::Matrix {
                field: "influence",
                rule: "needs at least one actuator location (column)".into(),
            });
        }
        check_finite("influence", influence.as_ref())?;
        // A modal model's M = I: the factor and solves would return the
        // right-hand sides bit for bit, at 2n³ flops each (16 GFlop at 2 000 modes).
        let (minv_k, minv_c, minv_f) = if is_identity(mass.as_ref()) {
            (stiffness.clone(), damping.clone(), influence.clone())
        } else {
            let llt = mass.llt(Side::Lower).map_err(|_| PlantError::Matrix {
                field: "mass",
                rule: "must be positive definite".into(),
            })?;
            (
                llt.solve(&stiffness),
                llt.solve(&damping),
                llt.solve(&influence),
            )
        };
        // Finite M, K, C, F can still give an M⁻¹K (…) beyond double range
        // (a mass of 1e-320 kg): the state space would not be finite.
        for (field, name, m) in [
            ("stiffness", "K", &minv_k),
            ("damping", "C", &minv_c),
            ("influence", "F", &minv_f),
        ] {
            if !quell_linalg::is_finite(m.as_ref()) {
                return Err(PlantError::Matrix {
                    field,
                    rule: format!(
                        "M⁻¹{name} overflows (the masses are too small for these values)"
                    ),
                });
            }
        }
        Ok(Self {
            mass,
            damping,
            stiffness,
            influence,
            minv_k,
            minv_c,
            minv_f,
        })
    }

    /// Number of degrees of freedom n.
    pub fn dof(&self) -> usize {
        self.mass.nrows()
    }

    /// Number of states 2n.
    pub fn states(&self) -> usize {
        2 * self.dof()
    }

    /// Number of candidate actuator locations L (locations are 1 … L).
    pub fn locations(&self) -> usize {
        self.influence.ncols()
    }

    /// The mass matrix M.
    pub fn mass(&self) -> MatRef<'_, f64> {
        self.mass.as_ref()
    }

    /// The damping matrix C.
    pub fn damping(&self) -> MatRef<'_, f64> {
        self.damping.as_ref()
    }

    /// The stiffness matrix K.
    pub fn stiffness(&self) -> MatRef<'_, f64> {
        self.stiffness.as_ref()
    }

    /// The force-influence matrix F (n × L).
    pub fn influence(&self) -> MatRef<'_, f64> {
        self.influence.as_ref()
    }

    /// Checks a placement: every location in 1 … L, none repeated.
    pub fn check_placement(&self, locations: &[usize]) -> Result<()> {
        crate::check_placement(locations, self.locations())
    }

    /// The continuous model with actuators at `locations` (1-based), in that
    /// order (input j of B is the actuator at `locations[j]`), x = [q; q̇]:
    ///
    /// ```text
    ///     A = [[0, I], [−M⁻¹K, −M⁻¹C]],   B = [[0], [M⁻¹F]],   C = [I 0]
    /// ```
    ///
    /// (F: the placement's columns; the outputs are the coordinates q).
    pub fn state_space(&self, locations: &[usize]) -> Result<StateSpace> {
        self.check_placement(locations)?;
        let n = self.dof();
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => -self.minv_k[(i - n, j)],
            (false, false) => -self.minv_c[(i - n, j - n)],
        });
        let b = Mat::from_fn(2 * n, locations.len(), |i, j| {
            if i < n {
                0.0
            } else {
                self.minv_f[(i - n, locations[j] - 1)]
            }
        });
        let c = Mat::from_fn(n, 2 * n, |i, j| f64::from(u8::from(i == j)));
        Ok(StateSpace { a, b, c })
    }
}

/// Whether `m` is exactly the identity.
fn is_identity(m: MatRef<'_, f64>) -> bool {
    (0..m.ncols()).all(|j| (0..m.nrows()).all(|i| m[(i, j)] == f64::from(u8::from(i == j))))
}

fn check_shape(field: &'static str, m: MatRef<'_, f64>, rows: usize, cols: usize) -> Result<()> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(PlantError::Shape {
            field,
            expected_rows: rows,
            expected_cols: cols,
            rows: m.nrows(),
            cols: m.ncols(),
        })
    }
}

fn check_finite(field: &'static str, m: MatRef<'_, f64>) -> Result<()> {
    if quell_linalg::is_finite(m) {
        Ok(())
    } else {
        Err(PlantError::Matrix {
            field,
            rule: "every entry must be finite".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn single_mass_oscillator() {
        let s = SecondOrderSystem::new(mat![[2.0]], mat![[0.4]], mat![[8.0]], mat![[1.0, -3.0]])
            .unwrap();
        let ss = s.state_space(&[2]).unwrap();
        let want_a = mat![[0.0, 1.0], [-4.0, -0.2]];
        let want_b = mat![[0.0], [-1.5]];
        assert!((&ss.a - &want_a).norm_max() < 1e-15);
        assert!((&ss.b - &want_b).norm_max() < 1e-15);
    }

    #[test]
    fn rejects_indefinite_mass_and_asymmetry() {
        let e = SecondOrderSystem::new(mat![[-1.0]], mat![[0.0]], mat![[1.0]], mat![[1.0]]);
        assert!(matches!(e, Err(PlantError::Matrix { field: "mass", .. })));
        let e = SecondOrderSystem::new(
            Mat::identity(2, 2),
            Mat::zeros(2, 2),
            mat![[2.0, -1.0], [-1.5, 2.0]],
            mat![[1.0], [0.0]],
        );
        assert!(matches!(
            e,
            Err(PlantError::Matrix {
                field: "stiffness",
                ..
            })
        ));
    }

    #[test]
    fn placement_checks() {
        let s = SecondOrderSystem::new(mat![[1.0]], mat![[0.0]], mat![[1.0]], mat![[1.0, 2.0]])
            .unwrap();
        assert_eq!(
            s.state_space(&[3]),
            Err(PlantError::LocationOutOfRange {
                location: 3,
                count: 2
            })
        );
        assert_eq!(
            s.state_space(&[0]),
            Err(PlantError::LocationOutOfRange {
                location: 0,
                count: 2
            })
        );
        assert_eq!(
            s.state_space(&[2, 2]),
            Err(PlantError::RepeatedLocation { location: 2 })
        );
    }
}
