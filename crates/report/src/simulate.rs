//! The transients behind the CSV files and the response figures.

use quell_sim::{trajectory, Trajectory};
use quell_study::model::{WrittenOutputs, MAX_WRITTEN_OUTPUTS};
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
    /// n, the model's coordinates; states are [q₁ … qₙ, q̇₁ … q̇ₙ] (modal
    /// coordinates η for reduced models).
    pub dof: usize,
    /// C = [D 0]: row i gives displacement output i from the state (m).
    pub displacement: faer::Mat<f64>,
    /// One label per displacement output, e.g. `x1` or `w(node 20)` (CSV columns).
    pub labels: Vec<String>,
    /// One name per output for figures: `M1` (a chain's masses, as the
    /// paper names them), `w(node 20)`, `x3`.
    pub names: Vec<String>,
    /// Whether the outputs are a chain's masses (figures say "Mass M1").
    pub masses: bool,
    /// Whether the states are modal coordinates (the CSV then adds the displacements).
    pub modal: bool,
    /// The outputs that get response figures (0-based): every one when there
    /// are at most [`SHOWN_OUTPUTS`], else the one with the largest
    /// uncontrolled peak.
    pub shown_outputs: Vec<usize>,
    /// The outputs the trajectory CSVs carry (0-based, ascending): every
    /// one when there are at most [`MAX_WRITTEN_OUTPUTS`], else the
    /// [`MAX_WRITTEN_OUTPUTS`] with the largest uncontrolled peak.
    pub written_outputs: Vec<usize>,
    /// What the trajectory CSVs carry of them ([`WrittenColumns`]).
    pub columns: WrittenColumns,
    /// N, samples per transient.
    pub samples: usize,
    /// One per placement shown, best first (see [`shown_placements`]).
    pub responses: Vec<Response>,
    /// What the structure figures show of the model (modes, beam layout, modal input).
    pub structure: crate::structure::Structure,
}

/// The feasible placements to show, best first in the criterion's sense
/// ([`StudyResults::by_rank`]: least J, or largest for a maximised
/// criterion): all of them when there are at most `limit`, else the `limit`
/// best. Ties go by locations.
pub fn shown_placements(results: &StudyResults, limit: usize) -> Vec<&EvaluatedPlacement> {
    let mut rows: Vec<&EvaluatedPlacement> = results
        .evaluated
        .iter()
        .filter(|e| e.cost.is_some() && e.gain.is_some())
        .collect();
    rows.sort_by(|a, b| results.by_rank(a, b));
    rows.truncate(limit);
    rows
}

/// Simulates the placements [`shown_placements`] picks: each one is designed
/// again with [`Study::design`] (A, B, K) and run with
/// [`quell_sim::trajectory`] with and without its gain.
pub fn simulate(study: &Study, results: &StudyResults, limit: usize) -> Result<Simulation> {
    let samples = study.samples();
    let x0 = study.initial_state();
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
        let controlled = match &design.lqg {
            None => trajectory(a, b, Some(design.lqr.k.as_ref()), x0, samples).map_err(sim_err)?,
            Some(l) => lqg_trajectory(a, b, l, x0, samples).map_err(sim_err)?,
        };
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
    let model = study.model();
    let displacement = study.validated().output.clone();
    let all: Vec<usize> = (0..displacement.nrows()).collect();
    let peaks = match responses.first() {
        Some(r) if displacement.nrows() > SHOWN_OUTPUTS => peaks(&displacement, &r.uncontrolled),
        _ => Vec::new(),
    };
    let shown_outputs = if peaks.is_empty() {
        all.clone()
    } else {
        largest(&peaks, 1)
    };
    let written_outputs = if peaks.is_empty() || all.len() <= MAX_WRITTEN_OUTPUTS {
        all
    } else {
        largest(&peaks, MAX_WRITTEN_OUTPUTS)
    };
    let columns = WrittenColumns::of(
        model.modal,
        model.coordinates(),
        &displacement,
        &written_outputs,
    );
    Ok(Simulation {
        dt: study.config().control.dt,
        dof: model.coordinates(),
        labels: model.displacement_labels.clone(),
        names: match model.kind {
            quell_study::ModelKind::Chain => (1..=model.displacement_labels.len())
                .map(|i| format!("M{i}"))
                .collect(),
            _ => model.displacement_labels.clone(),
        },
        modal: model.modal,
        masses: model.kind == quell_study::ModelKind::Chain,
        displacement,
        shown_outputs,
        written_outputs,
        columns,
        samples,
        responses,
        structure: crate::structure::Structure::of(model, &study.validated().candidates),
    })
}

/// The columns of the trajectory CSVs after t: the q and v (η, η̇) of
/// `coordinates`, the forces, then `outputs` as D x by their labels.
///
/// A modal model's state is small: every modal coordinate, then the written
/// displacement outputs. A model in physical coordinates *is* its
/// displacements: up to [`MAX_WRITTEN_OUTPUTS`] coordinates every q and v
/// (as always); above, only the coordinates its written outputs read — the
/// same columns, values and names as in the full file, so that a script
/// reading `q17` reads both —, and as labelled columns the written outputs
/// that are not a single coordinate (massless DOFs of a condensed model).
/// The forces, with x(0) and K in results.json, reproduce every coordinate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WrittenColumns {
    /// Coordinates (0-based, ascending) whose q and v (η, η̇) are written.
    pub coordinates: Vec<usize>,
    /// Displacement outputs (0-based, ascending) written as D x after the forces.
    pub outputs: Vec<usize>,
}

impl WrittenColumns {
    /// The columns for a model of `dof` coordinates (`modal` or physical)
    /// whose outputs C = [D 0] are written as `written` says.
    pub fn of(modal: bool, dof: usize, c: &faer::Mat<f64>, written: &[usize]) -> Self {
        let every = (0..dof).collect();
        if modal {
            return Self {
                coordinates: every,
                outputs: written.to_vec(),
            };
        }
        if dof <= MAX_WRITTEN_OUTPUTS {
            return Self {
                coordinates: every,
                outputs: Vec::new(),
            };
        }
        let (mut coordinates, mut outputs) = (Vec::new(), Vec::new());
        for &i in written {
            match single_coordinate(c, i, dof) {
                Some(j) => coordinates.push(j),
                None => outputs.push(i),
            }
        }
        coordinates.sort_unstable();
        coordinates.dedup();
        Self {
            coordinates,
            outputs,
        }
    }
}

/// The coordinate j when output i reads it alone (row i of C is e_jᵀ).
fn single_coordinate(c: &faer::Mat<f64>, i: usize, dof: usize) -> Option<usize> {
    let mut found = None;
    for j in 0..c.ncols() {
        let v = c[(i, j)];
        if v == 0.0 {
            continue;
        }
        if v != 1.0 || found.is_some() || j >= dof {
            return None;
        }
        found = Some(j);
    }
    found
}

/// The LQG loop's true states and applied inputs: z = [x; x̂] advanced by
/// [[A, 0], [L C_s, A − L C_s]] z + [B; B] u with u = −[0 K] z (the loop
/// the criteria scored), z(0) = [x(0); 0], the x̂ columns dropped.
fn lqg_trajectory(
    a: faer::MatRef<'_, f64>,
    b: faer::MatRef<'_, f64>,
    l: &quell_design::LqgLoop,
    x0: &[f64],
    samples: usize,
) -> quell_sim::Result<Trajectory> {
    let n = a.nrows();
    let lc = &l.kalman.l * &l.sensors;
    let a2 = faer::Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => 0.0,
        (false, true) => lc[(i - n, j)],
        (false, false) => a[(i - n, j - n)] - lc[(i - n, j - n)],
    });
    let b2 = faer::Mat::from_fn(2 * n, b.ncols(), |i, j| b[(i % n, j)]);
    let mut z0 = x0.to_vec();
    z0.resize(2 * n, 0.0);
    let t = trajectory(
        a2.as_ref(),
        b2.as_ref(),
        Some(l.gain.as_ref()),
        &z0,
        samples,
    )?;
    Ok(Trajectory {
        states: t.states.subcols(0, n).to_owned(),
        forces: t.forces,
    })
}

/// Outputs plotted one by one at most; beyond, only the largest.
pub const SHOWN_OUTPUTS: usize = 6;

/// Displacement output i at sample k: row i of C times x(k).
pub fn output_at(c: &faer::Mat<f64>, t: &Trajectory, i: usize, k: usize) -> f64 {
    (0..c.ncols()).map(|j| c[(i, j)] * t.states[(k, j)]).sum()
}

/// Each output's uncontrolled peak |w|.
fn peaks(c: &faer::Mat<f64>, open: &Trajectory) -> Vec<f64> {
    (0..c.nrows())
        .map(|i| {
            (0..open.states.nrows())
                .map(|k| output_at(c, open, i, k).abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

/// The `count` outputs of largest peak (the first on ties), ascending.
fn largest(peaks: &[f64], count: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..peaks.len()).collect();
    order.sort_by(|&a, &b| peaks[b].total_cmp(&peaks[a]).then(a.cmp(&b)));
    order.truncate(count);
    order.sort_unstable();
    order
}

impl Simulation {
    /// What results.json says of the written outputs: `None` when all are.
    pub fn written_outputs_note(&self) -> Option<WrittenOutputs> {
        (self.written_outputs.len() < self.labels.len()).then(|| WrittenOutputs {
            count: self.written_outputs.len(),
            of: self.labels.len(),
            rule:
                "the displacement outputs with the largest open-loop peak |w|; the criteria use all"
                    .to_string(),
            labels: self
                .written_outputs
                .iter()
                .map(|&i| self.labels[i].clone())
                .collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{largest, WrittenColumns, MAX_WRITTEN_OUTPUTS};

    #[test]
    fn physical_models_above_64_coordinates_write_their_written_outputs_only() {
        // C = [D 0] of n coordinates whose outputs are rows of the identity,
        // but for output 2 (a lifted massless DOF: 0.5 q₃ + 0.5 q₄).
        let c = |n: usize| {
            faer::Mat::from_fn(4, 2 * n, |i, j| match (i, j) {
                (2, 3 | 4) => 0.5,
                (0, 9) | (1, 2) | (3, 7) => 1.0,
                _ => 0.0,
            })
        };
        let written = [0, 2, 3];
        let n = MAX_WRITTEN_OUTPUTS + 1;
        let thin = WrittenColumns::of(false, n, &c(n), &written);
        assert_eq!(thin.coordinates, [7, 9]);
        assert_eq!(thin.outputs, [2]);
        // Up to 64 coordinates every q and v, as before; modal models keep
        // every coordinate and add the written outputs.
        let n = MAX_WRITTEN_OUTPUTS;
        let every: Vec<usize> = (0..n).collect();
        let full = WrittenColumns::of(false, n, &c(n), &written);
        assert_eq!((full.coordinates, full.outputs), (every.clone(), vec![]));
        let modal = WrittenColumns::of(true, n, &c(n), &written);
        assert_eq!(
            (modal.coordinates, modal.outputs),
            (every, written.to_vec())
        );
        // A unit entry in the velocity half reads no coordinate's q alone.
        let v = faer::Mat::from_fn(1, 2 * 70, |_, j| f64::from(u8::from(j == 75)));
        assert_eq!(WrittenColumns::of(false, 70, &v, &[0]).outputs, [0]);
    }

    #[test]
    fn largest_keeps_output_order_and_breaks_ties_by_index() {
        assert_eq!(largest(&[1.0, 5.0, 3.0, 5.0, 0.5], 3), [1, 2, 3]);
        assert_eq!(largest(&[2.0, 2.0, 2.0], 2), [0, 1]);
    }
}
