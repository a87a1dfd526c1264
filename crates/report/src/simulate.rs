//! The transients behind the CSV files and the response figures.

use quell_sim::{trajectory, Trajectory};
use quell_study::results::{placement_label, EvaluatedPlacement};
use quell_study::{Study, StudyResults};

use crate::{ReportError, Result};

/// The controlled and uncontrolled transient of one placement, from the
/// study's initial state, samples k = 0 … N−1 at t = k·dt.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Locations, 1-based, ascending; force column j is the actuator at `locations[j]`.
    pub locations: Vec<usize>,
    /// `3` or `2+5`.
    pub label: String,
    /// J of the placement.
    pub cost: f64,
    /// Closed loop u = −Kx: states (N × 2n, m and m/s) and forces (N × count, N).
    pub controlled: Trajectory,
    /// Open loop u = 0 (the same for every placement): states and zero forces.
    pub uncontrolled: Trajectory,
}

/// The transients of the placements shown, best first.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Sample time (s).
    pub dt: f64,
    /// n, the number of displacements (masses); states are [q₁ … qₙ, q̇₁ … q̇ₙ].
    pub dof: usize,
    /// N, samples per transient.
    pub samples: usize,
    /// One per placement shown, best (least J) first.
    pub responses: Vec<Response>,
}

/// The feasible placements to show, best (least J) first: all of them when
/// there are at most `limit`, else the `limit` best. Ties go by locations.
pub fn shown_placements(results: &StudyResults, limit: usize) -> Vec<&EvaluatedPlacement> {
    let mut rows: Vec<&EvaluatedPlacement> = results
        .evaluated
        .iter()
        .filter(|e| e.cost.is_some() && e.gain.is_some())
        .collect();
    rows.sort_by(|a, b| quell_study::results::by_cost(a, b));
    rows.truncate(limit);
    rows
}

/// Simulates the placements [`shown_placements`] picks: each one is designed
/// again with [`Study::design`] (A, B, K) and run with
/// [`quell_sim::trajectory`] with and without its gain.
pub fn simulate(study: &Study, results: &StudyResults, limit: usize) -> Result<Simulation> {
    let samples = study.samples();
    let x0 = &study.config().simulation.initial_state;
    let mut responses = Vec::new();
    let mut uncontrolled: Option<Trajectory> = None;
    for row in shown_placements(results, limit) {
        let label = placement_label(&row.locations);
        let design = study
            .design(&row.locations)
            .map_err(|source| ReportError::Placement {
                placement: label.clone(),
                source,
            })?;
        let sim_err = |source| ReportError::Sim {
            placement: label.clone(),
            source,
        };
        let (a, b) = (design.discrete.a.as_ref(), design.discrete.b.as_ref());
        let controlled =
            trajectory(a, b, Some(design.lqr.k.as_ref()), x0, samples).map_err(sim_err)?;
        // A does not depend on the placement: the open loop is simulated once.
        let open = match &uncontrolled {
            Some(t) if t.forces.ncols() == b.ncols() => t.clone(),
            _ => {
                let t = trajectory(a, b, None, x0, samples).map_err(sim_err)?;
                uncontrolled = Some(t.clone());
                t
            }
        };
        responses.push(Response {
            locations: design.locations,
            label,
            cost: design.cost,
            controlled,
            uncontrolled: open,
        });
    }
    Ok(Simulation {
        dt: study.config().control.dt,
        dof: study.validated().system.dof(),
        samples,
        responses,
    })
}
