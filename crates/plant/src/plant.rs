//! What a single design needs of a plant, whatever kind it is.

use crate::{PlantError, Result, SecondOrderSystem, StateSpace};

/// A plant with candidate actuator locations 1 … L: the continuous model of
/// any placement, whose outputs are the displacements the criteria score.
///
/// [`SecondOrderSystem`] is one (outputs q, the first half of x = [q; q̇]);
/// a study's model in modal coordinates, with displacements at chosen
/// nodes, is another. `quell_design::Designer::new` takes any of them.
pub trait Plant {
    /// The number of candidate locations L: placements pick from 1 … L.
    fn locations(&self) -> usize;

    /// ẋ = A x + B u, y = C x with actuators at `locations` (1-based), input
    /// j of B being the actuator at `locations[j]`, C the displacement
    /// outputs; an invalid placement is an error.
    fn state_space(&self, locations: &[usize]) -> Result<StateSpace>;

    /// The unit of an actuator's input u in messages: `N` for forces (the
    /// default), `V` for piezoelectric patches.
    fn input_unit(&self) -> &'static str {
        "N"
    }
}

impl Plant for SecondOrderSystem {
    fn locations(&self) -> usize {
        SecondOrderSystem::locations(self)
    }

    /// C = [I 0]: every coordinate q of x = [q; q̇].
    fn state_space(&self, locations: &[usize]) -> Result<StateSpace> {
        SecondOrderSystem::state_space(self, locations)
    }
}

/// Checks a placement among L locations: every location in 1 … L, none
/// repeated. Every plant and the designer share this one rule.
pub fn check_placement(locations: &[usize], count: usize) -> Result<()> {
    for (i, &location) in locations.iter().enumerate() {
        if location == 0 || location > count {
            return Err(PlantError::LocationOutOfRange { location, count });
        }
        if locations[..i].contains(&location) {
            return Err(PlantError::RepeatedLocation { location });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{mat, Mat};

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
        let ss = plant.state_space(&[1]).unwrap();
        let want = mat![[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]];
        assert_eq!(ss.c, want);
        assert_eq!(ss, s.state_space(&[1]).unwrap());
        assert_eq!((plant.locations(), plant.input_unit()), (1, "N"));
    }
}
