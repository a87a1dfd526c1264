//! `figures/modes.svg`: the lowest mode shapes at the displacement outputs.

use faer::Mat;
use plotters::prelude::*;
use quell_study::model::BeamLayout;
use quell_study::ModelKind;

use super::model::{Structure, SHOWN_MODES};
use super::scale::{hz, nice_ticks, tick_label};
use crate::svg::{axis_text, draw_svg, plot_err, Figure, FONT};
use crate::Result;

/// Units of a beam's length on the mode-shape figure's (integer) x axis.
const X_UNITS: i64 = 100_000;

/// Colours of the mode shapes, mode 1 first.
const MODE_COLOURS: [RGBColor; SHOWN_MODES] = [
    RGBColor(31, 90, 180),
    RGBColor(200, 30, 30),
    RGBColor(30, 140, 60),
    RGBColor(230, 140, 0),
];

/// Each column scaled by its entry of largest magnitude, so its peak is +1
/// (the sign of a mode is arbitrary; this fixes it for display). An
/// all-zero column stays zero.
pub fn peak_normalised(shapes: &Mat<f64>) -> Mat<f64> {
    let peaks: Vec<f64> = (0..shapes.ncols())
        .map(|j| {
            (0..shapes.nrows())
                .map(|i| shapes[(i, j)])
                .fold(0.0, |p: f64, v| if v.abs() > p.abs() { v } else { p })
        })
        .collect();
    Mat::from_fn(shapes.nrows(), shapes.ncols(), |i, j| {
        if peaks[j] == 0.0 {
            0.0
        } else {
            shapes[(i, j)] / peaks[j]
        }
    })
}

/// The full w of each shown mode at every beam node 0 … E (w = 0 at the
/// nodes the supports hold), peak-normalised: (x, w) per mode.
fn beam_lines(beam: &BeamLayout, shapes: &Mat<f64>) -> Vec<Vec<(f64, f64)>> {
    (0..shapes.ncols())
        .map(|j| {
            beam.node_positions
                .iter()
                .enumerate()
                .map(|(node, &x)| {
                    let w = beam
                        .displacement_nodes
                        .iter()
                        .position(|&n| n == node)
                        .map_or(0.0, |i| shapes[(i, j)]);
                    (x, w)
                })
                .collect()
        })
        .collect()
}

/// `figures/modes.svg`; `None` if the model has no mode or no output.
pub fn modes_figure(s: &Structure) -> Result<Option<Figure>> {
    let shown = s.mode_shapes.ncols();
    let outputs = s.mode_shapes.nrows();
    if shown == 0 || outputs == 0 {
        return Ok(None);
    }
    let file = "figures/modes.svg".to_string();
    let err = plot_err(file.clone());
    let shapes = peak_normalised(&s.mode_shapes);
    // x is an integer coordinate (plotters formats integer key points only):
    // a beam's x in units of L / X_UNITS, else the output's 1-based index.
    let (lines, x_end, x_ticks, x_desc, markers) = match &s.beam {
        Some(beam) => {
            let unit = |x: f64| (x / beam.length * X_UNITS as f64).round() as i64;
            let (ticks, step) = nice_ticks(0.0, beam.length, 8);
            let ticks: Vec<(i64, String)> = ticks
                .into_iter()
                .map(|v| (unit(v), tick_label(v, step)))
                .collect();
            let lines = beam_lines(beam, &shapes)
                .into_iter()
                .map(|l| l.into_iter().map(|(x, w)| (unit(x), w)).collect())
                .collect();
            (
                lines,
                X_UNITS,
                ticks,
                "position along the beam x (m)".to_string(),
                beam.node_positions.len() <= 41,
            )
        }
        None => {
            let every = outputs.div_ceil(12);
            let ticks = (1..=outputs)
                .filter(|i| (i - 1) % every == 0)
                .map(|i| (i as i64, i.to_string()))
                .collect();
            let lines = (0..shown)
                .map(|j| {
                    (0..outputs)
                        .map(|i| ((i + 1) as i64, shapes[(i, j)]))
                        .collect()
                })
                .collect();
            let what = if s.kind == ModelKind::Chain {
                "mass"
            } else {
                "displacement output (DOF)"
            };
            (
                lines,
                outputs as i64 + 1,
                ticks,
                what.to_string(),
                outputs <= 60,
            )
        }
    };
    let lines: Vec<Vec<(i64, f64)>> = lines;
    let title = format!(
        "Mode shape{} {}",
        if shown == 1 { "" } else { "s" },
        if shown == 1 {
            "1".to_string()
        } else {
            format!("1–{shown}")
        }
    );
    let caption = format!(
        "The {} lowest mode shape{} at the displacement outputs{}, each scaled so that its largest displacement is +1 (the true shapes are mass-normalised; only their form matters here).",
        shown,
        if shown == 1 { "" } else { "s" },
        if s.beam.is_some() {
            " (w at every node, 0 at the supports)"
        } else {
            ""
        }
    );
    let tick_values: Vec<i64> = x_ticks.iter().map(|t| t.0).collect();
    let svg = draw_svg(&file, (900, 450), |root| {
        let root = root.titled(&title, (FONT, 20)).map_err(&err)?;
        // The legend goes beside the plot, never over a line.
        let (plot, side) = root.split_horizontally(730);
        let mut chart = ChartBuilder::on(&plot)
            .margin(14)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d((0..x_end).with_key_points(tick_values), -1.12..1.12)
            .map_err(&err)?;
        let x_label = |v: &i64| {
            x_ticks
                .iter()
                .find(|t| t.0 == *v)
                .map_or_else(String::new, |t| t.1.clone())
        };
        axis_text(&mut chart.configure_mesh())
            .x_label_formatter(&x_label)
            .y_labels(5)
            .y_label_formatter(&|v| tick_label(*v, 0.5))
            .x_desc(x_desc)
            .y_desc("displacement / peak")
            .bold_line_style(RGBColor(232, 232, 232))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(&err)?;
        chart
            .draw_series(LineSeries::new(
                [(0, 0.0), (x_end, 0.0)],
                BLACK.mix(0.5).stroke_width(1),
            ))
            .map_err(&err)?;
        for (j, line) in lines.iter().enumerate() {
            let colour = MODE_COLOURS[j % MODE_COLOURS.len()];
            chart
                .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))
                .map_err(&err)?;
            if markers {
                chart
                    .draw_series(line.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                    .map_err(&err)?;
            }
            let y = 40 + 26 * j as i32;
            side.draw(&Rectangle::new([(6, y - 2), (30, y + 2)], colour.filled()))
                .map_err(&err)?;
            let label = format!(
                "mode {}: {}",
                j + 1,
                s.frequencies_hz.get(j).map_or("?".to_string(), |f| hz(*f))
            );
            side.draw(&Text::new(
                label,
                (38, y - 8),
                (FONT, 14).into_font().color(&BLACK),
            ))
            .map_err(&err)?;
        }
        Ok(())
    })?;
    Ok(Some(Figure {
        file,
        title,
        caption,
        svg,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_is_plus_one() {
        let m = Mat::from_fn(3, 2, |i, j| [[1.0, -4.0], [-2.0, 2.0], [0.5, 1.0]][i][j]);
        let n = peak_normalised(&m);
        assert_eq!((n[(1, 0)], n[(0, 0)]), (1.0, -0.5));
        assert_eq!((n[(0, 1)], n[(2, 1)]), (1.0, -0.25));
    }
}
