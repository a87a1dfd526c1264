//! What a single design needs of a plant, whatever kind it is.

use faer::Mat;

use crate::{Result, SecondOrderSystem, StateSpace};

/// A plant with candidate actuator locations: the continuous model of any
/// placement and the displacements the criteria score.
///
/// [`SecondOrderSystem`] is one (displacements q, the first half of
/// x = [q; q̇]); a study's model in modal coordinates, with displacements
/// at chosen nodes, is another. `quell_design::design` takes any of them.
pub trait Plant {
    /// ẋ = A x + B u with actuators at `locations` (1-based), input j of B
    /// being the actuator at `locations[j]`; an invalid placement is an error.
    fn state_space(&self, locations: &[usize]) -> Result<StateSpace>;

    /// C (outputs × states): the displacements y = C x.
    fn displacement_outputs(&self) -> Mat<f64>;
}

impl Plant for SecondOrderSystem {
    fn state_space(&self, locations: &[usize]) -> Result<StateSpace> {
        SecondOrderSystem::state_space(self, locations)
    }

    /// C = [I 0]: every coordinate q of x = [q; q̇].
    fn displacement_outputs(&self) -> Mat<f64> {
        Mat::identity(self.dof(), self.states())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn second_order_outputs_are_the_coordinates() {
        let s = SecondOrderSystem::new(
            Mat::identity(2, 2),
            Mat::zeros(2, 2),
            mat![[2.0, -1.0], [-1.0, 2.0]],
            mat![[1.0], [0.0]],
        )
        .unwrap();
        let plant: &dyn Plant = &s;
        let c = plant.displacement_outputs();
        let want = mat![[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]];
        assert_eq!(c, want);
        assert_eq!(
            plant.state_space(&[1]).unwrap(),
            s.state_space(&[1]).unwrap()
        );
    }
}
