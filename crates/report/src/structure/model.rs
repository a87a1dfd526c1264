//! [`Structure`]: what the structure figures take of a study's model.

use faer::Mat;
use quell_study::model::{BeamLayout, PlateLayout};
use quell_study::{Model, ModelKind};

/// Mode shapes drawn in `figures/modes.svg` at most (the lowest ones).
pub const SHOWN_MODES: usize = 4;

/// What the structure figures need of a study's [`Model`], copied once.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// The config's plant kind.
    pub kind: ModelKind,
    /// Whether the controller's coordinates are modal (beams, reduced FE models).
    pub modal: bool,
    /// Undamped natural frequencies (Hz) of the model's modes, ascending.
    pub frequencies_hz: Vec<f64>,
    /// The first [`SHOWN_MODES`] (or fewer) mode shapes at the displacement
    /// outputs (outputs × shown modes; D·φᵢ, mass-normalised, not rescaled).
    pub mode_shapes: Mat<f64>,
    /// One label per displacement output, e.g. `x1` or `w(node 3)`.
    pub output_labels: Vec<String>,
    /// The beam's nodes and supports, for beams.
    pub beam: Option<BeamLayout>,
    /// The plate's grid and edges, for plates.
    pub plate: Option<PlateLayout>,
    /// |Φᵀ F| (modes × locations) for modal models: entry (i, ℓ) is the
    /// magnitude of location ℓ's modal input to mode i (F's column ℓ in the
    /// model's units per unit input; for a beam patch, the modal moment
    /// couple per volt).
    pub modal_input: Option<Mat<f64>>,
    /// The candidate locations (the resolved `actuators.candidates`), in the config's order.
    pub candidates: Vec<usize>,
}

impl Structure {
    /// Takes what the figures show from the model and the candidate locations.
    pub fn of(model: &Model, candidates: &[usize]) -> Self {
        let shapes = &model.mode_displacements;
        let shown = shapes.ncols().min(SHOWN_MODES);
        let modal_input = model.modal.then(|| {
            let f = model.system.influence();
            Mat::from_fn(f.nrows(), f.ncols(), |i, j| f[(i, j)].abs())
        });
        Self {
            kind: model.kind,
            modal: model.modal,
            frequencies_hz: model.natural_frequencies_hz.clone(),
            mode_shapes: Mat::from_fn(shapes.nrows(), shown, |i, j| shapes[(i, j)]),
            output_labels: model.displacement_labels.clone(),
            beam: model.beam.clone(),
            plate: model.plate.clone(),
            modal_input,
            candidates: candidates.to_vec(),
        }
    }
}
