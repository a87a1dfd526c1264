//! What every figure shares, below the modules that draw them: the
//! [`Figure`] they return, the page frame ([`draw_svg`]), the font, the axis
//! text, colours as `#rrggbb`, HTML escaping of hand-written SVG text,
//! padded axis ranges and the mapping of plotters' errors.

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{ReportError, Result};

/// Escapes text for HTML content and attribute values.
pub use quell_study::table::escape_html as escape;

/// The font family of every figure's text (generic: no font files needed).
pub(crate) const FONT: &str = "sans-serif";

/// One figure: where it goes, what it shows, and the SVG text.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Path inside the output folder, e.g. `figures/response-3-m1.svg`.
    pub file: String,
    /// The title drawn on the figure.
    pub title: String,
    /// A one-sentence caption for the report.
    pub caption: String,
    /// The SVG document (no XML prolog, so it can be inlined in HTML).
    pub svg: String,
}

/// `#rrggbb`, for SVG written by hand beside plotters' output.
pub(crate) fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// Draws one figure as SVG of that size: a white page handed to `draw`,
/// then presented; plotters' errors name `file`. The frame every figure shares.
pub(crate) fn draw_svg(
    file: &str,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
) -> Result<String> {
    let err = plot_err(file.to_owned());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        draw(&root)?;
        root.present().map_err(&err)?;
    }
    Ok(svg)
}

/// The axis text of every chart: descriptions at 16 px, tick labels at 13 px.
pub(crate) fn axis_text<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.axis_desc_style((FONT, 16)).label_style((FONT, 13))
}

/// Maps a plotters error to [`ReportError::Plot`] naming the figure's file.
pub(crate) fn plot_err<E: std::fmt::Display>(file: String) -> impl Fn(E) -> ReportError {
    move |e| ReportError::Plot {
        figure: file.clone(),
        message: e.to_string(),
    }
}

/// An axis range over `values` with 8 % padding (±50 % of |v|, or ±1, when
/// all are equal).
pub(crate) fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi > lo {
        let pad = 0.08 * (hi - lo);
        (lo - pad, hi + pad)
    } else {
        let pad = if lo == 0.0 { 1.0 } else { 0.5 * lo.abs() };
        (lo - pad, lo + pad)
    }
}
