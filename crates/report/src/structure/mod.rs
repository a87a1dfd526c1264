//! The structure a study controls, drawn for people:
//!
//! * `figures/modes.svg` (every kind): the first [`SHOWN_MODES`] mode shapes at
//!   the displacement outputs, each scaled to peak 1, frequencies in the
//!   legend. A beam's are drawn as w along x (m) with w = 0 at the supported
//!   nodes; others per displacement output (index on the x axis, markers).
//! * `figures/structure.svg` (beams): the beam from x = 0 to L with its
//!   supports (clamped: hatched wall; pinned: triangle; free: nothing), each
//!   candidate patch site coloured by J per site (see [`site_costs`]), the best
//!   placement outlined and labelled, and a strip of J per site along the beam.
//! * For plates (`plate.rs`), `figures/structure.svg` is the plate from
//!   above — the element grid, candidate sites coloured by J, the best
//!   outlined and numbered, the edges by their support — and
//!   `figures/modes.svg` the lowest modes as colour maps of w.
//! * `figures/modal-input.svg` (modal models): |φᵢᵀ f_ℓ|, mode i × location ℓ,
//!   as a heat map — which location reaches which mode.
//!
//! The drawing of the beam is hand-written SVG (text as `<text>` in
//! `sans-serif`, like the plotters figures); the other two use plotters.
//!
//! Inside: `model.rs` holds [`Structure`], `scale.rs` the colour scales and
//! ticks the figures share, `sites.rs` what the beam and plate drawings share
//! (J per site, its colours and legend), `beam.rs`, `plate.rs`, `modes.rs`
//! and `modal_input.rs` their figures.

mod beam;
mod modal_input;
mod model;
mod modes;
mod plate;
mod scale;
mod sites;

pub use beam::structure_figure;
pub use modal_input::{modal_input_figure, HEAT_MAP_LOCATIONS, HEAT_MAP_MODES};
pub use model::{Structure, SHOWN_MODES};
pub use modes::{modes_figure, peak_normalised};
pub use scale::viridis;
pub use sites::site_costs;

use quell_study::StudyResults;

use crate::svg::Figure;
use crate::Result;

/// The structure's figures: the beam drawing (beams), the mode shapes, the
/// modal-input map (modal models).
pub fn figures(s: &Structure, results: &StudyResults) -> Result<Vec<Figure>> {
    let mut out = Vec::new();
    out.extend(structure_figure(s, results)?);
    out.extend(plate::structure_figure(s, results)?);
    // A plate's modes are colour maps over the plate, the others' curves.
    if s.plate.is_some() {
        out.extend(plate::modes_figure(s)?);
    } else {
        out.extend(modes_figure(s)?);
    }
    out.extend(modal_input_figure(s)?);
    Ok(out)
}

/// The files the structure figures go to, in the order [`figures`] makes them.
pub const FILES: [&str; 3] = [
    "figures/structure.svg",
    "figures/modes.svg",
    "figures/modal-input.svg",
];
