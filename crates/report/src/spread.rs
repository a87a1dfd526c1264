//! `figures/robust-spread.svg`: J of each placement's nominal controller over
//! the sampled plants (`uncertainty`) — nominal, mean, 90 % quantile and
//! worst on one row per placement, best (as ranked) at the top; the
//! robustly best and, when it differs, the nominally best row shaded.
//! A placement with an unstable sample has no worst J: its row runs to
//! the right edge in red and says so.

use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;
use quell_study::results::{placement_label, EvaluatedPlacement, RobustSummary};
use quell_study::StudyResults;

use crate::svg::{axis_text, draw_svg, padded, plot_err, Figure, FONT};
use crate::Result;

/// The figure's file in the output folder.
pub const FILE: &str = "figures/robust-spread.svg";

/// Rows drawn at most (the best by the ranked statistic).
const ROWS: usize = 20;

const NOMINAL: RGBColor = RGBColor(221, 102, 0);
const MEAN: RGBColor = RGBColor(0, 34, 68);
const SPREAD: RGBColor = RGBColor(136, 170, 187);
const UNSTABLE: RGBColor = RGBColor(204, 51, 51);

/// One drawn row: label, the statistics, and whether it is the robustly
/// or the nominally best.
struct Row {
    label: String,
    stats: RobustSummary,
    robust_best: bool,
    nominal_best: bool,
}

/// The rows, best first: the feasible placements with robust statistics
/// in the study's ranking, at most [`ROWS`].
fn rows(results: &StudyResults) -> Vec<Row> {
    let mut ok: Vec<&EvaluatedPlacement> = results
        .evaluated
        .iter()
        .filter(|e| e.cost.is_some() && e.robust.is_some())
        .collect();
    ok.sort_by(|a, b| results.by_rank(a, b));
    let nominal = |e: &&EvaluatedPlacement| e.robust.map_or(f64::INFINITY, |r| r.nominal);
    let nominal_best = ok
        .iter()
        .min_by(|a, b| nominal(a).total_cmp(&nominal(b)))
        .map(|e| e.locations.clone());
    let best = results.best.as_ref().map(|b| b.locations.clone());
    ok.truncate(ROWS);
    ok.into_iter()
        .filter_map(|e| {
            Some(Row {
                label: placement_label(&e.locations),
                stats: e.robust?,
                robust_best: best.as_ref() == Some(&e.locations),
                nominal_best: nominal_best.as_ref() == Some(&e.locations),
            })
        })
        .collect()
}

/// The spread figure; `None` without `uncertainty` or with no feasible
/// placement.
pub fn spread_figure(results: &StudyResults) -> Result<Option<Figure>> {
    if results.uncertainty.is_none() {
        return Ok(None);
    }
    let rows = rows(results);
    if rows.is_empty() {
        return Ok(None);
    }
    let file = FILE.to_string();
    let err = plot_err(file.clone());
    let n = rows.len();
    // The axis spans the statistics, not 0 … max: the spread is often a
    // few per cent of J. An unstable row runs to the right edge.
    let (lo, top) = padded(rows.iter().flat_map(|r| {
        let s = &r.stats;
        [Some(s.nominal), s.mean, s.worst, s.quantile_90]
            .into_iter()
            .flatten()
            .filter(|v| v.is_finite())
    }));
    let samples = results.uncertainty.as_ref().map_or(0, |u| u.drawn.len());
    let title = format!("J over {samples} sampled plants ({})", results.criterion);
    let caption = format!(
        "Each placement's nominal controller on the sampled plants: nominal J (circle), mean (bar), \
         90 % quantile (triangle) and worst (square); {n} placement{}, best as ranked at the top. \
         Red: a sample's loop is unstable, so there is no worst J. Shaded: the robustly best{}.",
        if n == 1 { "" } else { "s" },
        if rows.iter().any(|r| r.nominal_best && !r.robust_best) {
            " (red) and the nominally best (blue)"
        } else {
            ""
        }
    );
    // Row r (best first) is drawn at segment n − 1 − r, so the best is on top.
    let at = |r: usize| n - 1 - r;
    let height = u32::try_from(110 + 28 * n).unwrap_or(u32::MAX).max(260);
    let svg =
        draw_svg(&file, (860, height), |root| {
            let mut chart = ChartBuilder::on(root)
                .caption(&title, (FONT, 20))
                .margin(14)
                .x_label_area_size(48)
                .y_label_area_size(110)
                .build_cartesian_2d(lo..top, (0..n - 1).into_segmented())
                .map_err(&err)?;
            let label = |v: &SegmentValue<usize>| match v {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => rows
                    .get(n - 1 - (*i).min(n - 1))
                    .map_or(String::new(), |r| r.label.clone()),
                SegmentValue::Last => String::new(),
            };
            axis_text(&mut chart.configure_mesh())
                .light_line_style(RGBColor(242, 242, 242))
                .disable_y_mesh()
                .y_labels(n)
                .y_label_formatter(&label)
                .y_desc("placement")
                .x_desc(format!("J ({})", results.criterion))
                .draw()
                .map_err(&err)?;
            let band = |r: usize, color: RGBColor| {
                Rectangle::new(
                    [
                        (lo, SegmentValue::Exact(at(r))),
                        (top, SegmentValue::Exact(at(r) + 1)),
                    ],
                    color.mix(0.12).filled(),
                )
            };
            chart
                .draw_series(rows.iter().enumerate().filter_map(|(r, row)| {
                    if row.robust_best {
                        Some(band(r, UNSTABLE))
                    } else if row.nominal_best {
                        Some(band(r, RGBColor(40, 90, 200)))
                    } else {
                        None
                    }
                }))
                .map_err(&err)?;
            let centre = |r: usize| SegmentValue::CenterOf(at(r));
            // The spread: nominal (or the mean, if lower) to the worst J, or to
            // the right edge in red when a sample is unstable.
            for (r, row) in rows.iter().enumerate() {
                let s = &row.stats;
                let low = s.mean.map_or(s.nominal, |m| m.min(s.nominal));
                let (end, color) = s.worst.map_or((top, UNSTABLE), |w| (w, SPREAD));
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(low, centre(r)), (end, centre(r))],
                        color.stroke_width(5),
                    )))
                    .map_err(&err)?;
                if s.worst.is_none() {
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!(
                                "unstable sample ({:.0} % stable)",
                                100.0 * s.stable_fraction
                            ),
                            (lo + 0.55 * (top - lo), SegmentValue::Exact(at(r))),
                            (FONT, 12).into_font().color(&UNSTABLE),
                        )))
                        .map_err(&err)?;
                }
            }
            chart
                .draw_series(rows.iter().enumerate().filter_map(|(r, row)| {
                    row.stats.worst.map(|w| {
                        EmptyElement::at((w, centre(r)))
                            + Rectangle::new([(-5, -5), (5, 5)], MEAN.filled())
                    })
                }))
                .map_err(&err)?;
            chart
                .draw_series(rows.iter().enumerate().filter_map(|(r, row)| {
                    row.stats
                        .quantile_90
                        .map(|q| TriangleMarker::new((q, centre(r)), 6, MEAN.filled()))
                }))
                .map_err(&err)?;
            chart
                .draw_series(rows.iter().enumerate().filter_map(|(r, row)| {
                    row.stats.mean.map(|m| {
                        EmptyElement::at((m, centre(r)))
                            + PathElement::new(vec![(0, -9), (0, 9)], MEAN.stroke_width(3))
                    })
                }))
                .map_err(&err)?;
            chart
                .draw_series(rows.iter().enumerate().map(|(r, row)| {
                    Circle::new((row.stats.nominal, centre(r)), 5, NOMINAL.filled())
                }))
                .map_err(&err)?;
            Ok(())
        })?;
    Ok(Some(Figure {
        file,
        title,
        caption,
        svg,
    }))
}
