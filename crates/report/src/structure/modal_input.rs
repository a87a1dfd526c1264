//! `figures/modal-input.svg`: |φᵢᵀ f_ℓ| per mode and location, as a heat map.

use plotters::prelude::*;
use quell_study::ModelKind;

use super::model::Structure;
use super::scale::{hz, viridis, Scale, LOG_DECADES};
use crate::svg::{axis_text, draw_svg, plot_err, Figure, FONT};
use crate::Result;

/// Rows (modes) of the modal-input heat map at most (the lowest modes).
pub const HEAT_MAP_MODES: usize = 30;

/// Columns (locations) of the modal-input heat map at most.
pub const HEAT_MAP_LOCATIONS: usize = 200;

/// `figures/modal-input.svg` for modal models; `None` otherwise.
///
/// Columns are every location when there are at most
/// [`HEAT_MAP_LOCATIONS`], else the candidates (at most that many); rows the
/// lowest [`HEAT_MAP_MODES`] modes, mode 1 on top.
pub fn modal_input_figure(s: &Structure) -> Result<Option<Figure>> {
    let Some(input) = &s.modal_input else {
        return Ok(None);
    };
    let rows = input.nrows().min(HEAT_MAP_MODES);
    let all = input.ncols();
    let mut locations: Vec<usize> = if all <= HEAT_MAP_LOCATIONS {
        (1..=all).collect()
    } else {
        let mut c: Vec<usize> = s
            .candidates
            .iter()
            .copied()
            .filter(|&l| (1..=all).contains(&l))
            .collect();
        c.sort_unstable();
        c.dedup();
        c
    };
    let cut = locations.len() > HEAT_MAP_LOCATIONS;
    locations.truncate(HEAT_MAP_LOCATIONS);
    let cols = locations.len();
    if rows == 0 || cols == 0 {
        return Ok(None);
    }
    let value = |i: usize, j: usize| input[(i, locations[j] - 1)];
    let values: Vec<f64> = (0..rows)
        .flat_map(|i| (0..cols).map(move |j| (i, j)))
        .map(|(i, j)| value(i, j))
        .collect();
    let Some(scale) = Scale::magnitudes(&values) else {
        return Ok(None);
    };
    let file = "figures/modal-input.svg".to_string();
    let err = plot_err(file.clone());
    let site = if s.kind == ModelKind::Beam {
        "patch site (element)"
    } else {
        "location (column of F)"
    };
    let title = "Modal input |φᵢᵀ f| per mode and location".to_string();
    let caption = format!(
        "How strongly each {} drives each mode: |φᵢᵀ f_ℓ|, the modal input of location ℓ to mode i (mass-normalised modes; {}), {} colour scale{}.{}",
        if s.kind == ModelKind::Beam {
            "patch site"
        } else {
            "location"
        },
        if s.kind == ModelKind::Beam {
            "modal moment per volt"
        } else {
            "per unit input"
        },
        if scale.log {
            format!(
                "logarithmic over {LOG_DECADES} decades (smaller values take the darkest colour)"
            )
        } else {
            "linear from 0".to_string()
        },
        if cols < all {
            format!("; {cols} of {all} locations (the candidates)")
        } else {
            String::new()
        },
        if cut || rows < input.nrows() {
            format!(
                " Shown: the first {rows} of {} modes and {cols} locations.",
                input.nrows()
            )
        } else {
            String::new()
        }
    );
    // Coordinates in half cells (plotters formats integer key points only):
    // cell (i, j) spans 2j … 2j + 2, its label sits at the centre 2j + 1.
    let every = cols.div_ceil(20);
    let x_ticks: Vec<i64> = (0..cols)
        .filter(|j| j % every == 0)
        .map(|j| 2 * j as i64 + 1)
        .collect();
    // Mode 1 on top: row i is drawn at y = rows − 1 − i.
    let y_of = |i: usize| (rows - 1 - i) as i64;
    let y_ticks: Vec<i64> = (0..rows).map(|i| 2 * y_of(i) + 1).collect();
    let row_label = |v: &i64| {
        let i = rows as i64 - 1 - (v - 1) / 2;
        usize::try_from(i).ok().map_or_else(String::new, |i| {
            s.frequencies_hz.get(i).map_or_else(
                || format!("mode {}", i + 1),
                |f| format!("{} ({})", i + 1, hz(*f)),
            )
        })
    };
    let col_label = |v: &i64| {
        usize::try_from((v - 1) / 2)
            .ok()
            .and_then(|j| locations.get(j))
            .map_or_else(String::new, usize::to_string)
    };
    let height = (140 + 26 * rows as u32).clamp(320, 900);
    let svg = draw_svg(&file, (900, height), |root| {
        let root = root.titled(&title, (FONT, 20)).map_err(&err)?;
        let (main, bar) = root.split_horizontally(790);
        let mut chart = ChartBuilder::on(&main)
            .margin(10)
            .x_label_area_size(48)
            .y_label_area_size(120)
            .build_cartesian_2d(
                (0..2 * cols as i64).with_key_points(x_ticks),
                (0..2 * rows as i64).with_key_points(y_ticks),
            )
            .map_err(&err)?;
        axis_text(&mut chart.configure_mesh())
            .disable_mesh()
            .x_label_formatter(&col_label)
            .y_label_formatter(&row_label)
            .x_desc(site)
            .y_desc("mode (natural frequency)")
            .draw()
            .map_err(&err)?;
        chart
            .draw_series((0..rows).flat_map(|i| {
                let y = 2 * y_of(i);
                (0..cols).map(move |j| {
                    let x = 2 * j as i64;
                    Rectangle::new(
                        [(x, y), (x + 2, y + 2)],
                        viridis(scale.t(value(i, j))).filled(),
                    )
                })
            }))
            .map_err(&err)?;
        colour_bar(&bar, scale, "|φᵢᵀ f|", &file)?;
        Ok(())
    })?;
    Ok(Some(Figure {
        file,
        title,
        caption,
        svg,
    }))
}

/// A vertical colour bar of a scale, ticks labelled with values.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    scale: Scale,
    name: &str,
    file: &str,
) -> Result<()> {
    let err = plot_err(file.to_string());
    // t in thousandths (plotters formats integer key points only).
    let milli = |t: f64| (t * 1000.0).round() as i64;
    let ticks: Vec<(i64, String)> = scale
        .ticks()
        .into_iter()
        .map(|(t, l)| (milli(t), l))
        .collect();
    let t_values: Vec<i64> = ticks.iter().map(|t| t.0).collect();
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(58)
        .margin_right(10)
        .caption(name, (FONT, 14))
        .y_label_area_size(0)
        .right_y_label_area_size(56)
        .build_cartesian_2d(0..1_i64, (0..1000_i64).with_key_points(t_values))
        .map_err(&err)?;
    let label = |v: &i64| {
        ticks
            .iter()
            .find(|t| t.0 == *v)
            .map_or_else(String::new, |t| t.1.clone())
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&label)
        .label_style((FONT, 12))
        .draw()
        .map_err(&err)?;
    const STEPS: usize = 64;
    chart
        .draw_series((0..STEPS).map(|k| {
            let (a, b) = (k as f64 / STEPS as f64, (k + 1) as f64 / STEPS as f64);
            Rectangle::new(
                [(0_i64, milli(a)), (1_i64, milli(b))],
                viridis(0.5 * (a + b)).filled(),
            )
        }))
        .map_err(&err)?;
    Ok(())
}
