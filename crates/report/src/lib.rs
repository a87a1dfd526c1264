//! What a study shows a vibration engineer, besides results.json and table.md:
//! the transients of the placements, as CSV and as the paper's figures, and
//! one self-contained HTML page with everything.
//!
//! * [`simulate`] computes the controlled and uncontrolled transients of the placements shown.
//! * [`csv`] writes `trajectories/<placement>.csv`.
//! * [`figures`] draws `figures/*.svg`: responses (the paper's Figs 8–13),
//!   J per placement, GA convergence, and the trade-offs between the
//!   ranking criterion and each extra one (`figures/pareto-<name>.svg`).
//! * [`structure`] draws the structure: `figures/modes.svg` (mode shapes),
//!   `figures/structure.svg` (a beam, its supports and J per patch site) and
//!   `figures/modal-input.svg` (|φᵢᵀ f| of modal models).
//! * [`checks`]: nominal against validated J (spillover) and the spread
//!   of J over sampled plants, as report tables.
//! * [`html`] builds `report.html`, with the config, the table and every figure inline.
//! * `svg.rs` (private) holds what every figure shares: [`figures::Figure`],
//!   the page frame, the font, the axis text and the error mapping.
//!
//! Every writer takes the [`Study`](quell_study::Study) and its
//! [`StudyResults`](quell_study::StudyResults) (or what was computed from
//! them) and writes through [`Staging::write`](quell_study::output::Staging::write),
//! so a failed run leaves nothing behind. The file layout is documented in
//! `docs/results.md`.

pub mod checks;
pub mod csv;
pub mod figures;
pub mod html;
mod simulate;
pub mod spread;
pub mod structure;
mod svg;

pub use simulate::{
    output_at, shown_placements, simulate, Response, Simulation, WrittenColumns, SHOWN_OUTPUTS,
};

/// Placements that get trajectories and response figures: all feasible ones
/// when there are at most this many, else this many best (in the criterion's sense).
pub const SHOWN_PLACEMENTS: usize = 6;

/// Placements in the J bar chart (and the report's table): all when there
/// are at most this many, else this many best (in the criterion's sense).
pub const CHART_PLACEMENTS: usize = 30;

/// Errors while producing the report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Re-designing a placement that the search had found feasible failed.
    #[error("placement {placement}: {source}")]
    Placement {
        /// The placement's label, e.g. `2+5`.
        placement: String,
        /// The cause.
        source: quell_study::DesignError,
    },
    /// Simulating a transient failed.
    #[error("simulating placement {placement}: {source}")]
    Sim {
        /// The placement's label.
        placement: String,
        /// The cause.
        source: quell_sim::SimError,
    },
    /// Drawing a figure failed.
    #[error("drawing {figure}: {message}")]
    Plot {
        /// The figure's file.
        figure: String,
        /// What plotters reported.
        message: String,
    },
    /// Writing a file failed.
    #[error(transparent)]
    Study(#[from] quell_study::StudyError),
}

/// Result alias of this crate.
pub type Result<T, E = ReportError> = std::result::Result<T, E>;
