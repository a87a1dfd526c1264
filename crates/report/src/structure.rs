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
//! * `figures/modal-input.svg` (modal models): |φᵢᵀ f_ℓ|, mode i × location ℓ,
//!   as a heat map — which location reaches which mode.
//!
//! The drawing of the beam is hand-written SVG (text as `<text>` in
//! `sans-serif`, like the plotters figures); the other two use plotters.

use std::fmt::Write as _;

use faer::Mat;
use plotters::prelude::*;
use quell_study::format::config_number;
use quell_study::model::BeamLayout;
use quell_study::results::{placement_label, sig3};
use quell_study::{Model, ModelKind, StudyResults};

use crate::figures::{axis_text, draw_svg, hex, plot_err, Figure, FONT};
use crate::html::escape;
use crate::Result;

/// Mode shapes drawn in `figures/modes.svg` at most (the lowest ones).
pub const SHOWN_MODES: usize = 4;

/// Rows (modes) of the modal-input heat map at most (the lowest modes).
pub const HEAT_MAP_MODES: usize = 30;

/// Columns (locations) of the modal-input heat map at most.
pub const HEAT_MAP_LOCATIONS: usize = 200;

/// Below this ratio of the largest to the smallest positive |φᵢᵀ f_ℓ| the
/// heat map's colours are linear in the value, above it logarithmic (over
/// [`LOG_DECADES`] decades), so that a mode whose inputs are all much
/// smaller than another's still shows which locations reach it.
const LOG_ABOVE: f64 = 30.0;

/// Decades a logarithmic colour scale spans below its maximum.
const LOG_DECADES: f64 = 3.0;

/// Units of a beam's length on the mode-shape figure's (integer) x axis.
const X_UNITS: i64 = 100_000;

/// Colours of the mode shapes, mode 1 first.
const MODE_COLOURS: [RGBColor; SHOWN_MODES] = [
    RGBColor(31, 90, 180),
    RGBColor(200, 30, 30),
    RGBColor(30, 140, 60),
    RGBColor(230, 140, 0),
];

/// Sites that are infeasible or were not evaluated.
const GREY: &str = "#bdbdbd";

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
            modal_input,
            candidates: candidates.to_vec(),
        }
    }
}

/// J per candidate site: the site's location and J of the best (in the
/// criterion's sense) feasible evaluated placement that contains it; `None` if no evaluated
/// placement containing it is feasible (or none was evaluated). With one
/// actuator this is the J of the placement at the site itself. In the
/// order of `candidates`, the study's resolved `actuators.candidates`
/// ([`Validated::candidates`](quell_study::config::Validated::candidates)).
pub fn site_costs(results: &StudyResults, candidates: &[usize]) -> Vec<(usize, Option<f64>)> {
    candidates
        .iter()
        .map(|&site| {
            let best = results
                .evaluated
                .iter()
                .filter(|e| e.locations.contains(&site))
                .filter_map(|e| e.cost)
                .filter(|c| c.is_finite())
                .fold(None, |acc: Option<f64>, c| {
                    // The best in the criterion's sense.
                    let better = |a: f64| {
                        if results.maximises() {
                            a.max(c)
                        } else {
                            a.min(c)
                        }
                    };
                    Some(acc.map_or(c, better))
                });
            (site, best)
        })
        .collect()
}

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

/// Viridis (matplotlib's perceptually uniform map) at t ∈ [0, 1]: dark
/// purple at 0, yellow at 1; linear between nine of its colours.
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (72, 40, 120),
        (62, 73, 137),
        (49, 104, 142),
        (38, 130, 142),
        (31, 158, 137),
        (53, 183, 121),
        (110, 206, 88),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// "Nice" ticks (steps of 1, 2 or 5 × 10ᵏ) in [lo, hi], about `target` of
/// them, and the step.
fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return (vec![lo], 1.0);
    }
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|k| k as f64 * step).collect(), step)
}

/// A tick label with the decimals a step needs ("0.1", "0.25", "20").
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10() - 1e-9).ceil().clamp(0.0, 12.0) as usize;
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// "6.58 Hz" (three significant digits).
fn hz(f: f64) -> String {
    format!("{} Hz", sig3(f))
}

/// A colour scale from values to t ∈ [0, 1] (then [`viridis`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Scale {
    /// Linear from the least to the largest finite value.
    fn linear(values: impl Iterator<Item = f64>) -> Option<Self> {
        let (lo, hi) =
            values
                .filter(|v| v.is_finite())
                .fold(None, |acc: Option<(f64, f64)>, v| {
                    Some(acc.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
                })?;
        Some(Self { lo, hi, log: false })
    }

    /// For magnitudes ≥ 0: linear from 0 to the largest, or logarithmic
    /// over [`LOG_DECADES`] decades below it when the positive values span
    /// more than [`LOG_ABOVE`].
    fn magnitudes(values: &[f64]) -> Option<Self> {
        let hi = values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        if hi <= 0.0 {
            return None;
        }
        let least = values
            .iter()
            .copied()
            .filter(|v| v.is_finite() && *v > 0.0)
            .fold(hi, f64::min);
        if hi / least > LOG_ABOVE {
            Some(Self {
                lo: hi * 10f64.powf(-LOG_DECADES),
                hi,
                log: true,
            })
        } else {
            Some(Self {
                lo: 0.0,
                hi,
                log: false,
            })
        }
    }

    /// t of a value, clamped to [0, 1]; 0.5 when the scale is one value.
    fn t(&self, v: f64) -> f64 {
        if self.hi <= self.lo {
            return 0.5;
        }
        let t = if self.log {
            (v.max(self.lo) / self.lo).log10() / (self.hi / self.lo).log10()
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        t.clamp(0.0, 1.0)
    }

    /// Ticks of a colour bar: (t, label).
    fn ticks(&self) -> Vec<(f64, String)> {
        if self.hi <= self.lo {
            return vec![(0.5, sig3(self.hi))];
        }
        if self.log {
            let first = self.lo.log10().ceil() as i32;
            let last = self.hi.log10().floor() as i32;
            return (first..=last)
                .map(|e| {
                    let v = 10f64.powi(e);
                    (self.t(v), format!("1e{e}"))
                })
                .collect();
        }
        let (ticks, _) = nice_ticks(self.lo, self.hi, 5);
        ticks.into_iter().map(|v| (self.t(v), sig3(v))).collect()
    }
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

/// Geometry of the beam drawing (px).
struct Frame {
    /// x of the beam's ends (x = 0 and x = L).
    left: f64,
    right: f64,
    length: f64,
}

impl Frame {
    fn x(&self, metres: f64) -> f64 {
        self.left + (self.right - self.left) * metres / self.length
    }
}

/// Top of the beam, its thickness, the patches' height (px).
const BEAM_TOP: f64 = 110.0;
const BEAM_H: f64 = 14.0;
const PATCH_H: f64 = 12.0;
/// The J strip: its baseline and the height of its tallest bar (px).
const STRIP_BASE: f64 = 392.0;
const STRIP_H: f64 = 130.0;

/// A support drawn at one end; `outward` is −1 at x = 0, +1 at x = L.
fn support(out: &mut String, kind: &str, x: f64, outward: f64) {
    let (top, bottom) = (BEAM_TOP - 34.0, BEAM_TOP + BEAM_H + 34.0);
    match kind {
        "clamped" => {
            let w = 22.0;
            let x0 = if outward < 0.0 { x - w } else { x };
            let _ = writeln!(
                out,
                r##"<rect class="support" x="{x0:.1}" y="{top:.1}" width="{w:.1}" height="{:.1}" fill="#e8e8e8" stroke="none"/>"##,
                bottom - top
            );
            let mut y = top;
            while y < bottom - 1.0 {
                let (xa, xb) = (x, x + outward * w);
                let _ = writeln!(
                    out,
                    r##"<line x1="{xa:.1}" y1="{:.1}" x2="{xb:.1}" y2="{:.1}" stroke="#555" stroke-width="1"/>"##,
                    y + 10.0,
                    y
                );
                y += 8.0;
            }
            let _ = writeln!(
                out,
                r##"<line x1="{x:.1}" y1="{top:.1}" x2="{x:.1}" y2="{bottom:.1}" stroke="#222" stroke-width="2.5"/>"##
            );
        }
        "pinned" => {
            let (apex, base, half) = (BEAM_TOP + BEAM_H, BEAM_TOP + BEAM_H + 22.0, 12.0);
            let _ = writeln!(
                out,
                r##"<polygon class="support" points="{x:.1},{apex:.1} {:.1},{base:.1} {:.1},{base:.1}" fill="#e8e8e8" stroke="#222" stroke-width="1.5"/>"##,
                x - half,
                x + half
            );
            let _ = writeln!(
                out,
                r##"<line x1="{:.1}" y1="{base:.1}" x2="{:.1}" y2="{base:.1}" stroke="#222" stroke-width="2"/>"##,
                x - 18.0,
                x + 18.0
            );
            let mut xi = x - 16.0;
            while xi <= x + 16.0 {
                let _ = writeln!(
                    out,
                    r##"<line x1="{xi:.1}" y1="{base:.1}" x2="{:.1}" y2="{:.1}" stroke="#555" stroke-width="1"/>"##,
                    xi - 6.0,
                    base + 7.0
                );
                xi += 8.0;
            }
        }
        _ => {}
    }
}

fn text(out: &mut String, x: f64, y: f64, size: u32, anchor: &str, extra: &str, body: &str) {
    let _ = writeln!(
        out,
        r##"<text x="{x:.1}" y="{y:.1}" font-family="{FONT}" font-size="{size}" text-anchor="{anchor}"{extra}>{}</text>"##,
        escape(body)
    );
}

/// `figures/structure.svg` for beams; `None` otherwise.
pub fn structure_figure(s: &Structure, results: &StudyResults) -> Result<Option<Figure>> {
    let Some(beam) = &s.beam else {
        return Ok(None);
    };
    let elements = beam.node_positions.len().saturating_sub(1);
    if elements == 0 || beam.length.is_nan() || beam.length <= 0.0 {
        return Ok(None);
    }
    let file = "figures/structure.svg".to_string();
    let count = results.config.actuators.count;
    let sites: Vec<(usize, Option<f64>)> = site_costs(results, &s.candidates)
        .into_iter()
        .filter(|(e, _)| (1..=elements).contains(e))
        .collect();
    let scale = Scale::linear(sites.iter().filter_map(|s| s.1));
    // 0 for the best J in the criterion's sense, 1 for the worst: the best is
    // yellow (as a strong input is in the modal-input map) and on top of the legend.
    let maximises = results.maximises();
    let from_best = move |t: f64| if maximises { 1.0 - t } else { t };
    let best_word = if maximises { "largest" } else { "least" };
    let colour = |j: Option<f64>| match (j, scale) {
        (Some(j), Some(sc)) => hex(viridis(1.0 - from_best(sc.t(j)))),
        _ => GREY.to_string(),
    };
    let best: Vec<usize> = results
        .best
        .as_ref()
        .map(|b| b.locations.clone())
        .unwrap_or_default();
    let (width, height) = (960.0, 460.0);
    let frame = Frame {
        left: 90.0,
        right: 770.0,
        length: beam.length,
    };
    let (left_support, right_support) = beam
        .supports
        .split_once('-')
        .unwrap_or((beam.supports.as_str(), ""));
    let title = format!("The beam ({}) and J per patch site", beam.supports);
    let per_site = if count == 1 {
        "the J of the placement with its one patch there".to_string()
    } else {
        format!(
            "the best J among the evaluated placements of {count} patches that include the site"
        )
    };
    let caption = format!(
        "The beam from x = 0 to L = {} m ({left_support} at x = 0, {right_support} at x = L) with its {} candidate patch sites, each coloured by {per_site} (yellow = the best, {best_word} J; grey: infeasible or not evaluated); the best placement ({}) outlined and labelled. Below: the same J as bars at the sites' positions.",
        config_number(beam.length),
        sites.len(),
        if best.is_empty() {
            "none".to_string()
        } else {
            placement_label(&best)
        }
    );
    let mut out = String::new();
    let _ = writeln!(
        out,
        r##"<svg width="{width}" height="{height}" viewBox="0 0 {width} {height}" xmlns="http://www.w3.org/2000/svg">"##
    );
    let _ = writeln!(
        out,
        r##"<rect x="0" y="0" width="{width}" height="{height}" fill="#ffffff"/>"##
    );
    text(&mut out, width / 2.0, 30.0, 20, "middle", "", &title);
    // The beam.
    let _ = writeln!(
        out,
        r##"<rect class="beam" x="{:.1}" y="{BEAM_TOP:.1}" width="{:.1}" height="{BEAM_H:.1}" fill="#9aa4ad" stroke="#444" stroke-width="1"/>"##,
        frame.left,
        frame.right - frame.left
    );
    support(&mut out, left_support, frame.left, -1.0);
    support(&mut out, right_support, frame.right, 1.0);
    // Patches on the top face, then the best ones' outlines and labels on top of them all.
    let span = |e: usize| {
        let (a, b) = (beam.node_positions[e - 1], beam.node_positions[e]);
        let (xa, xb) = (frame.x(a), frame.x(b));
        let inset = ((xb - xa) * 0.08).min(1.5);
        (xa + inset, (xb - xa - 2.0 * inset).max(0.5))
    };
    for &(e, j) in &sites {
        let (x, w) = span(e);
        let _ = writeln!(
            out,
            r##"<rect class="site" data-element="{e}" x="{x:.2}" y="{:.1}" width="{w:.2}" height="{PATCH_H:.1}" fill="{}" stroke="#333" stroke-width="0.5"><title>element {e}: J = {}</title></rect>"##,
            BEAM_TOP - PATCH_H,
            colour(j),
            j.map_or("infeasible or not evaluated".to_string(), sig3)
        );
    }
    let mut last_label: Option<f64> = None;
    let mut row = 0;
    for &e in best.iter().filter(|e| (1..=elements).contains(*e)) {
        let (x, w) = span(e);
        let _ = writeln!(
            out,
            r##"<rect class="best" x="{:.2}" y="{:.1}" width="{:.2}" height="{:.1}" fill="none" stroke="#000" stroke-width="2.5"/>"##,
            x - 1.5,
            BEAM_TOP - PATCH_H - 1.5,
            w + 3.0,
            PATCH_H + 3.0
        );
        let cx = x + w / 2.0;
        // Labels of neighbouring best patches go on alternate rows so they do not overlap.
        row = match last_label {
            Some(prev) if cx - prev < 90.0 => 1 - row,
            _ => 0,
        };
        last_label = Some(cx);
        let y = BEAM_TOP - PATCH_H - 10.0 - 18.0 * f64::from(row);
        // Near an end the label runs inward, clear of the support.
        let (lx, anchor) = if cx - frame.left < 70.0 {
            (x, "start")
        } else if frame.right - cx < 70.0 {
            (x + w, "end")
        } else {
            (cx, "middle")
        };
        text(
            &mut out,
            lx,
            y,
            14,
            anchor,
            r#" font-weight="bold" class="best-label""#,
            &format!("best: element {e}"),
        );
    }
    // x axis under the beam (m).
    let axis_y = BEAM_TOP + BEAM_H + 62.0;
    let _ = writeln!(
        out,
        r##"<line x1="{:.1}" y1="{axis_y:.1}" x2="{:.1}" y2="{axis_y:.1}" stroke="#222" stroke-width="1"/>"##,
        frame.left, frame.right
    );
    let (ticks, step) = nice_ticks(0.0, beam.length, 10);
    for v in ticks {
        let x = frame.x(v);
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{axis_y:.1}" x2="{x:.1}" y2="{:.1}" stroke="#222" stroke-width="1"/>"##,
            axis_y + 5.0
        );
        text(
            &mut out,
            x,
            axis_y + 19.0,
            13,
            "middle",
            "",
            &tick_label(v, step),
        );
    }
    text(
        &mut out,
        frame.right + 30.0,
        axis_y + 4.0,
        14,
        "start",
        "",
        "x (m)",
    );
    // The strip of J per site.
    let strip_top = STRIP_BASE - STRIP_H;
    text(
        &mut out,
        frame.left,
        strip_top - 16.0,
        15,
        "start",
        "",
        &format!(
            "J per site along the beam{}",
            if count == 1 {
                String::new()
            } else {
                " (best placement containing the site)".to_string()
            }
        ),
    );
    let top_j = sites
        .iter()
        .filter_map(|s| s.1)
        .filter(|j| j.is_finite())
        .fold(0.0_f64, f64::max);
    let (j_ticks, _) = nice_ticks(0.0, if top_j > 0.0 { top_j } else { 1.0 }, 4);
    let j_top = j_ticks
        .last()
        .copied()
        .filter(|t| *t >= top_j && *t > 0.0)
        .unwrap_or(if top_j > 0.0 { top_j } else { 1.0 });
    let bar_y = |j: f64| STRIP_BASE - STRIP_H * (j / j_top).clamp(0.0, 1.0);
    for &t in &j_ticks {
        let y = bar_y(t);
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ececec" stroke-width="1"/>"##,
            frame.left, frame.right
        );
        text(&mut out, frame.left - 8.0, y + 4.0, 12, "end", "", &sig3(t));
    }
    let _ = writeln!(
        out,
        r##"<line x1="{:.1}" y1="{strip_top:.1}" x2="{:.1}" y2="{STRIP_BASE:.1}" stroke="#222" stroke-width="1"/>"##,
        frame.left, frame.left
    );
    text(
        &mut out,
        22.0,
        STRIP_BASE - STRIP_H / 2.0,
        14,
        "middle",
        &format!(
            r#" transform="rotate(-90 22 {:.1})""#,
            STRIP_BASE - STRIP_H / 2.0
        ),
        "J",
    );
    for &(e, j) in &sites {
        let (x, w) = span(e);
        match j {
            Some(j) => {
                let y = bar_y(j);
                let _ = writeln!(
                    out,
                    r##"<rect class="bar" data-element="{e}" x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{:.2}" fill="{}"><title>element {e}: J = {}</title></rect>"##,
                    STRIP_BASE - y,
                    colour(Some(j)),
                    sig3(j)
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    r##"<rect class="bar" data-element="{e}" x="{x:.2}" y="{:.2}" width="{w:.2}" height="4" fill="{GREY}"><title>element {e}: infeasible or not evaluated</title></rect>"##,
                    STRIP_BASE - 4.0
                );
            }
        }
    }
    let _ = writeln!(
        out,
        r##"<line x1="{:.1}" y1="{STRIP_BASE:.1}" x2="{:.1}" y2="{STRIP_BASE:.1}" stroke="#222" stroke-width="1"/>"##,
        frame.left, frame.right
    );
    // Element numbers under the strip: every one when they fit, else every k-th.
    let per = (frame.right - frame.left) / elements as f64;
    let every = (28.0 / per).ceil().max(1.0) as usize;
    let labelled = |e: usize| e % every == 0 || (e == 1 && (every - 1) as f64 * per >= 24.0);
    for &(e, _) in sites.iter().filter(|(e, _)| labelled(*e)) {
        let (x, w) = span(e);
        text(
            &mut out,
            x + w / 2.0,
            STRIP_BASE + 16.0,
            12,
            "middle",
            "",
            &e.to_string(),
        );
    }
    text(
        &mut out,
        (frame.left + frame.right) / 2.0,
        STRIP_BASE + 36.0,
        14,
        "middle",
        "",
        "patch site (element)",
    );
    // The colour legend.
    let (lx, ly, lw, lh) = (840.0, 110.0, 18.0, 200.0);
    text(
        &mut out,
        lx + lw / 2.0,
        ly - 28.0,
        14,
        "middle",
        "",
        "J per site",
    );
    text(
        &mut out,
        lx + lw / 2.0,
        ly - 12.0,
        12,
        "middle",
        "",
        &format!("(yellow = {best_word})"),
    );
    if let Some(sc) = scale {
        const STEPS: usize = 50;
        for k in 0..STEPS {
            // Top of the bar is the best J (yellow), as on the beam.
            let t = (k as f64 + 0.5) / STEPS as f64;
            let y = ly + lh * k as f64 / STEPS as f64;
            let _ = writeln!(
                out,
                r##"<rect x="{lx:.1}" y="{y:.2}" width="{lw:.1}" height="{:.2}" fill="{}" stroke="none"/>"##,
                lh / STEPS as f64 + 0.3,
                hex(viridis(1.0 - t))
            );
        }
        let _ = writeln!(
            out,
            r##"<rect x="{lx:.1}" y="{ly:.1}" width="{lw:.1}" height="{lh:.1}" fill="none" stroke="#444" stroke-width="0.8"/>"##
        );
        let ticks: Vec<(f64, String)> = if sc.hi > sc.lo {
            let (t, _) = nice_ticks(sc.lo, sc.hi, 5);
            let mut t: Vec<(f64, String)> = t.into_iter().map(|v| (v, sig3(v))).collect();
            if t.len() < 2 {
                t = vec![(sc.lo, sig3(sc.lo)), (sc.hi, sig3(sc.hi))];
            }
            t
        } else {
            vec![(sc.lo, sig3(sc.lo))]
        };
        for (v, label) in ticks {
            let y = ly + lh * from_best(sc.t(v));
            let _ = writeln!(
                out,
                r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#444" stroke-width="1"/>"##,
                lx + lw,
                lx + lw + 4.0
            );
            text(&mut out, lx + lw + 7.0, y + 4.0, 12, "start", "", &label);
        }
    }
    let gy = ly + lh + 24.0;
    let _ = writeln!(
        out,
        r##"<rect x="{lx:.1}" y="{gy:.1}" width="{lw:.1}" height="12" fill="{GREY}" stroke="#444" stroke-width="0.8"/>"##
    );
    text(
        &mut out,
        lx + lw + 7.0,
        gy + 10.0,
        12,
        "start",
        "",
        "infeasible /",
    );
    text(
        &mut out,
        lx + lw + 7.0,
        gy + 24.0,
        12,
        "start",
        "",
        "not evaluated",
    );
    out.push_str("</svg>\n");
    Ok(Some(Figure {
        file,
        title,
        caption,
        svg: out,
    }))
}

/// The structure's figures: the beam drawing (beams), the mode shapes, the
/// modal-input map (modal models).
pub fn figures(s: &Structure, results: &StudyResults) -> Result<Vec<Figure>> {
    let mut out = Vec::new();
    out.extend(structure_figure(s, results)?);
    out.extend(modes_figure(s)?);
    out.extend(modal_input_figure(s)?);
    Ok(out)
}

/// The files the structure figures go to, in the order [`figures`] makes them.
pub const FILES: [&str; 3] = [
    "figures/structure.svg",
    "figures/modes.svg",
    "figures/modal-input.svg",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_middle() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(38, 130, 142));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }

    #[test]
    fn ticks_are_nice() {
        let (t, step) = nice_ticks(0.0, 0.5, 8);
        assert_eq!(step, 0.1);
        assert_eq!(t.len(), 6);
        let (t, step) = nice_ticks(0.0, 0.5, 10);
        assert_eq!((t.len(), step), (11, 0.05));
        assert_eq!(tick_label(0.1, 0.1), "0.1");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(-0.5, 0.5), "-0.5");
        assert_eq!(tick_label(40.0, 20.0), "40");
        let (t, _) = nice_ticks(11.1, 78.4, 5);
        assert_eq!(t, vec![20.0, 40.0, 60.0]);
    }

    #[test]
    fn log_scale_when_magnitudes_spread() {
        let s = Scale::magnitudes(&[0.0, 1.0, 85.0]).unwrap();
        assert!(s.log);
        assert!((s.t(85.0) - 1.0).abs() < 1e-12 && s.t(0.0) == 0.0);
        assert!(
            (s.t(8.5) - 2.0 / 3.0).abs() < 1e-12,
            "8.5 is two of the three decades 0.085 … 85 up"
        );
        let s = Scale::magnitudes(&[0.0, 1.0, 3.0]).unwrap();
        assert!(!s.log);
        assert_eq!(s.t(1.5), 0.5);
    }

    #[test]
    fn peak_is_plus_one() {
        let m = Mat::from_fn(3, 2, |i, j| [[1.0, -4.0], [-2.0, 2.0], [0.5, 1.0]][i][j]);
        let n = peak_normalised(&m);
        assert_eq!((n[(1, 0)], n[(0, 0)]), (1.0, -0.5));
        assert_eq!((n[(0, 1)], n[(2, 1)]), (1.0, -0.25));
    }
}
