//! The spring–damper chain between two walls.
//!
//! ```text
//!   wall ─[k₁,c₁]─ m₁ ─[k₂,c₂]─ m₂ ─ … ─ mₙ ─[kₙ₊₁,cₙ₊₁]─ wall
//! ```
//!
//! Element i (1 … n+1) joins mass i−1 and mass i, masses 0 and n+1 being the
//! walls. An actuator on element i pushes mass i with +f and mass i−1 with −f
//! (a wall takes its reaction without moving). For the paper's two masses this
//! gives the input matrix B the paper prints as H: location 1: (0, 0, 1/M₁, 0); location 2:
//! (0, 0, −1/M₁, 1/M₂); location 3: (0, 0, 0, −1/M₂).
//!
//! A zero wall stiffness (kₙ₊₁ = 0, say) gives a chain free at that end.

use faer::Mat;

use crate::{PlantError, Result, SecondOrderSystem};

/// The parameters of a chain: n masses, n+1 stiffnesses and n+1 dampings.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Masses m₁ … mₙ (kg), each > 0.
    pub masses: Vec<f64>,
    /// Spring stiffnesses k₁ … kₙ₊₁ (N/m), each ≥ 0.
    pub stiffness: Vec<f64>,
    /// Damping coefficients c₁ … cₙ₊₁ (N·s/m), each ≥ 0.
    pub damping: Vec<f64>,
}

impl Chain {
    /// The paper's plant: M₁ = 2M₂ = 10 kg, K₁ = 2K₂ = 3K₃ = 1000 N/m,
    /// C = (0.3, 0.25, 0.2) N·s/m.
    pub fn paper() -> Self {
        Self {
            masses: vec![10.0, 5.0],
            stiffness: vec![1000.0, 500.0, 1000.0 / 3.0],
            damping: vec![0.3, 0.25, 0.2],
        }
    }

    /// Checks the parameters; the error names the list and the index.
    pub fn validate(&self) -> Result<()> {
        let n = self.masses.len();
        if n == 0 {
            return Err(PlantError::Empty);
        }
        for (field, list) in [("stiffness", &self.stiffness), ("damping", &self.damping)] {
            if list.len() != n + 1 {
                return Err(PlantError::Length {
                    field,
                    expected: n + 1,
                    got: list.len(),
                });
            }
        }
        let checks: [(&'static str, &Vec<f64>, bool, &'static str); 3] = [
            (
                "masses",
                &self.masses,
                true,
                "a mass must be finite and > 0",
            ),
            (
                "stiffness",
                &self.stiffness,
                false,
                "a stiffness must be finite and ≥ 0",
            ),
            (
                "damping",
                &self.damping,
                false,
                "a damping must be finite and ≥ 0",
            ),
        ];
        for (field, list, strict, rule) in checks {
            for (index, &value) in list.iter().enumerate() {
                let ok = value.is_finite() && if strict { value > 0.0 } else { value >= 0.0 };
                if !ok {
                    return Err(PlantError::Parameter {
                        field,
                        index,
                        rule,
                        value,
                    });
                }
            }
        }
        Ok(())
    }

    /// Assembles M, C, K and the n×(n+1) influence matrix F.
    pub fn build(&self) -> Result<SecondOrderSystem> {
        self.validate()?;
        let n = self.masses.len();
        let mass = Mat::from_fn(n, n, |i, j| if i == j { self.masses[i] } else { 0.0 });
        let damping = assemble(&self.damping, n);
        let stiffness = assemble(&self.stiffness, n);
        // Column e−1 is element e: +1 on mass e (row e−1), −1 on mass e−1 (row e−2).
        let influence = Mat::from_fn(n, n + 1, |row, col| {
            if row == col {
                1.0
            } else if row + 1 == col {
                -1.0
            } else {
                0.0
            }
        });
        SecondOrderSystem::new(mass, damping, stiffness, influence)
    }
}

/// The tridiagonal matrix of n+1 elements in series: element e joins dof e−1 and e.
fn assemble(elements: &[f64], n: usize) -> Mat<f64> {
    let mut m = Mat::zeros(n, n);
    for (e, &k) in elements.iter().enumerate() {
        // Element e (0-based) joins dof e−1 (left) and dof e (right).
        let left = e.checked_sub(1);
        let right = (e < n).then_some(e);
        if let Some(l) = left {
            m[(l, l)] += k;
        }
        if let Some(r) = right {
            m[(r, r)] += k;
        }
        if let (Some(l), Some(r)) = (left, right) {
            m[(l, r)] -= k;
            m[(r, l)] -= k;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_state_space_matches_eq_6_and_printed_h() {
        let s = Chain::paper().build().unwrap();
        let (m1, m2) = (10.0, 5.0);
        let (k1, k2, k3) = (1000.0, 500.0, 1000.0 / 3.0);
        let (c1, c2, c3) = (0.3, 0.25, 0.2);
        let ss = s.state_space(&[3]).unwrap();
        let want_a = [
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-(k1 + k2) / m1, k2 / m1, -(c1 + c2) / m1, c2 / m1],
            [k2 / m2, -(k2 + k3) / m2, c2 / m2, -(c2 + c3) / m2],
        ];
        for i in 0..4 {
            for j in 0..4 {
                let w: f64 = want_a[i][j];
                assert!(
                    (ss.a[(i, j)] - w).abs() <= 1e-15 * w.abs().max(1.0),
                    "A[{i},{j}]"
                );
            }
        }
        let want_b = [
            [0.0, 0.0, 1.0 / m1, 0.0],
            [0.0, 0.0, -1.0 / m1, 1.0 / m2],
            [0.0, 0.0, 0.0, -1.0 / m2],
        ];
        for (loc, b) in want_b.iter().enumerate() {
            let ss = s.state_space(&[loc + 1]).unwrap();
            for i in 0..4 {
                assert!((ss.b[(i, 0)] - b[i]).abs() < 1e-16, "location {}", loc + 1);
            }
        }
    }

    #[test]
    fn validation_names_field_and_index() {
        let mut c = Chain::paper();
        c.masses[1] = -5.0;
        assert_eq!(
            c.validate(),
            Err(PlantError::Parameter {
                field: "masses",
                index: 1,
                rule: "a mass must be finite and > 0",
                value: -5.0
            })
        );
        let mut c = Chain::paper();
        c.damping.pop();
        assert_eq!(
            c.validate(),
            Err(PlantError::Length {
                field: "damping",
                expected: 3,
                got: 2
            })
        );
        let mut c = Chain::paper();
        c.stiffness[2] = f64::NAN;
        assert!(matches!(
            c.validate(),
            Err(PlantError::Parameter {
                field: "stiffness",
                index: 2,
                ..
            })
        ));
    }

    #[test]
    fn stiffness_is_symmetric_tridiagonal_and_positive_definite() {
        let c = Chain {
            masses: vec![1.0; 5],
            stiffness: vec![3.0, 1.0, 4.0, 1.0, 5.0, 9.0],
            damping: vec![0.0; 6],
        };
        let s = c.build().unwrap();
        let k = s.stiffness();
        assert_eq!(k[(0, 0)], 4.0);
        assert_eq!(k[(0, 1)], -1.0);
        assert_eq!(k[(4, 4)], 14.0);
        assert_eq!(k[(0, 2)], 0.0);
        assert!(k.llt(faer::Side::Lower).is_ok());
    }
}
