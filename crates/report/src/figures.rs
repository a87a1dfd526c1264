//! `figures/*.svg`: the paper's figures and two more.
//!
//! * `figures/response-<placement>-m<i>.svg`: displacement output i (mm) —
//!   mass i of a chain, or a beam's node — against time (s), controlled
//!   (u = −Kx) and uncontrolled, for each placement shown (see
//!   [`crate::shown_placements`]) and each output shown
//!   ([`Simulation::shown_outputs`]) — the paper's Figs 8–13.
//! * `figures/cost.svg`: J per placement, the best highlighted.
//! * `figures/convergence.svg` (GA only): best-so-far and mean cost per generation.
//! * `figures/pareto-<name>.svg` (one per extra criterion): J against that
//!   criterion over the feasible placements, the Pareto front marked.
//! * `figures/robust-spread.svg` (with `uncertainty`): see [`crate::spread`].
//! * `figures/structure.svg`, `figures/modes.svg`, `figures/modal-input.svg`:
//!   the structure (see [`crate::structure`]).
//!
//! Lines are decimated uniformly to at most [`MAX_POINTS`] points (see
//! [`decimate`]); the CSV files keep every sample. Text is SVG `<text>` in
//! the generic `sans-serif` family: no font files are needed to draw or to view.

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::SegmentValue;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use quell_study::output::Staging;
use quell_study::results::{placement_label, sig3, GenerationSummary};
use quell_study::StudyResults;

pub use crate::svg::Figure;
use crate::svg::{axis_text, draw_svg, escape, hex, padded, plot_err, FONT};
use crate::{output_at, ReportError, Response, Result, Simulation, CHART_PLACEMENTS};

/// "mass M1" → "Mass M1".
fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

/// Points per line at most.
pub const MAX_POINTS: usize = 2000;

/// Width and height of the response and convergence figures (px).
const SIZE: (u32, u32) = (800, 450);

/// Uncontrolled line: a muted blue.
const OPEN: RGBColor = RGBColor(90, 120, 200);
/// Controlled line and best bar: a red.
const CONTROLLED: RGBColor = RGBColor(200, 30, 30);

/// The samples a line keeps: every s-th of `len`, s = ⌈len / (max − 1)⌉,
/// plus the last one; all of them when `len` ≤ `max`. At most `max` indices.
pub fn decimate(len: usize, max: usize) -> Vec<usize> {
    if len <= max {
        return (0..len).collect();
    }
    if max < 2 {
        // No room for both ends: the first sample, or nothing.
        return (0..max).collect();
    }
    let stride = len.div_ceil(max - 1);
    let mut idx: Vec<usize> = (0..len).step_by(stride).collect();
    if idx.last() != Some(&(len - 1)) {
        idx.push(len - 1);
    }
    idx
}

/// A tick label with as many decimals as an axis spanning `span` needs
/// (about ten ticks), and no "-0.0".
fn tick(v: f64, span: f64) -> String {
    let decimals = if span > 0.0 && span.is_finite() {
        (1 - span.log10().floor() as i32).clamp(0, 12) as usize
    } else {
        1
    };
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// What a criterion measures, with its unit (u: actuator forces in N, or
/// patch voltages in V; W: the controllability gramian of the open loop).
pub fn criterion_measure(criterion: &str) -> String {
    match criterion {
        "sum_abs_displacement" => "sum over samples of |q| (m)".to_string(),
        "sum_squared_displacement" => "sum over samples of q^2 (m^2)".to_string(),
        "quadratic_cost" => "x0' P x0 (LQR cost)".to_string(),
        "expected_quadratic_cost" => "trace P (LQR cost)".to_string(),
        "control_effort" => "sum over samples of u^2 (N^2 or V^2)".to_string(),
        "peak_input" => "max over samples of |u| (N or V)".to_string(),
        "hac_liu" => "tr W (prod eig W)^(1/2n) (Hac & Liu)".to_string(),
        "open_loop_h2" => "tr(C W C') (open-loop H2 norm^2, m^2)".to_string(),
        other => other.to_string(),
    }
}

/// The J axis label of a criterion, with its unit.
pub fn criterion_axis(criterion: &str) -> String {
    match criterion {
        "sum_abs_displacement"
        | "sum_squared_displacement"
        | "quadratic_cost"
        | "expected_quadratic_cost"
        | "control_effort"
        | "peak_input"
        | "hac_liu"
        | "open_loop_h2" => format!("J = {}", criterion_measure(criterion)),
        other => format!("J ({other})"),
    }
}

/// "higher is better" or "lower is better".
pub fn better(maximises: bool) -> &'static str {
    if maximises {
        "higher is better"
    } else {
        "lower is better"
    }
}

/// The J axis label with the direction that is better, e.g.
/// "J = sum over samples of |q| (m); lower is better".
pub fn ranked_axis(results: &StudyResults) -> String {
    format!(
        "{}; {}",
        criterion_axis(&results.criterion),
        better(results.maximises())
    )
}

/// Whether an extra criterion is maximised (unknown names: minimised, as
/// the study ranks them).
fn maximised(criterion: &str) -> bool {
    quell_criterion::by_name(criterion).is_ok_and(|c| c.sense() == quell_criterion::Sense::Maximise)
}

/// A chart builder on `root` with the title above and the line and bar
/// charts' margins and axis-label areas.
fn captioned<'a, 'b, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(title, (FONT, 20))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(72);
    builder
}

/// [`axis_text`] and the faint grid of the line and bar charts.
fn light_grid<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    axis_text(mesh).light_line_style(RGBColor(242, 242, 242))
}

/// The series legend of the line charts: upper right, in a white box.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
}

fn actuators_phrase(locations: &[usize]) -> String {
    if locations.len() == 1 {
        format!("actuator at location {}", locations[0])
    } else {
        format!("actuators at locations {}", placement_label(locations))
    }
}

/// The file of displacement output `mass` (0-based) of a placement.
pub fn response_file(response: &Response, mass: usize) -> String {
    format!("figures/response-{}-m{}.svg", response.label, mass + 1)
}

/// Displacement output `mass` (0-based) over time, controlled and uncontrolled.
pub fn response_figure(sim: &Simulation, response: &Response, mass: usize) -> Result<Figure> {
    let file = response_file(response, mass);
    let err = plot_err(file.clone());
    let n = response.controlled.states.nrows();
    let dt = sim.dt;
    // The axis spans the horizon N·dt; the last sample is at (N − 1)·dt.
    let t_end = n.max(1) as f64 * dt;
    let mm = |t: &quell_sim::Trajectory, k: usize| 1e3 * output_at(&sim.displacement, t, mass, k);
    let name = sim.names.get(mass).cloned().unwrap_or_default();
    let what = if sim.masses {
        format!("mass {name}")
    } else {
        name.clone()
    };
    let peak = (0..n)
        .map(|k| {
            mm(&response.controlled, k)
                .abs()
                .max(mm(&response.uncontrolled, k).abs())
        })
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y = if peak > 0.0 { 1.08 * peak } else { 1.0 };
    let idx = decimate(n, MAX_POINTS);
    let line = |t: &quell_sim::Trajectory| -> Vec<(f64, f64)> {
        idx.iter().map(|&k| (k as f64 * dt, mm(t, k))).collect()
    };
    let title = format!(
        "{}: {} (J = {})",
        capitalise(&what),
        actuators_phrase(&response.locations),
        sig3(response.cost)
    );
    let caption = format!(
        "Controlled and uncontrolled time response of {what} when the {}.",
        actuators_phrase(&response.locations)
            .replacen("actuator", "actuator is", 1)
            .replacen("actuators", "actuators are", 1)
    );
    let svg = draw_svg(&file, SIZE, |root| {
        let mut chart = captioned(root, &title)
            .build_cartesian_2d(0.0..t_end, -y..y)
            .map_err(&err)?;
        light_grid(&mut chart.configure_mesh())
            .x_desc("time (s)")
            .y_desc(format!("displacement of {name} (mm)"))
            .y_label_formatter(&|v| tick(*v, 2.0 * y))
            .draw()
            .map_err(&err)?;
        chart
            .draw_series(LineSeries::new(
                line(&response.uncontrolled),
                OPEN.stroke_width(1),
            ))
            .map_err(&err)?
            .label("uncontrolled")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], OPEN.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                line(&response.controlled),
                CONTROLLED.stroke_width(2),
            ))
            .map_err(&err)?
            .label("controlled (LQR)")
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], CONTROLLED.stroke_width(2))
            });
        legend(&mut chart).map_err(&err)?;
        Ok(())
    })?;
    Ok(Figure {
        file,
        title,
        caption,
        svg,
    })
}

/// J per placement as bars, the best in the criterion's sense (least J, or
/// largest when maximised) in red; `None` if no placement is feasible.
///
/// The placements are those of the table: all in lexicographic order when
/// there are at most [`CHART_PLACEMENTS`], else that many best first.
pub fn cost_figure(results: &StudyResults) -> Result<Option<Figure>> {
    let file = "figures/cost.svg".to_string();
    let err = plot_err(file.clone());
    let best = results.best.as_ref().map(|b| b.locations.clone());
    let bars: Vec<(String, f64, bool)> = results
        .table_rows(CHART_PLACEMENTS)
        .into_iter()
        .filter_map(|r| {
            r.cost.map(|c| {
                (
                    placement_label(&r.locations),
                    c,
                    best.as_ref() == Some(&r.locations),
                )
            })
        })
        .collect();
    if bars.is_empty() {
        return Ok(None);
    }
    let n = bars.len();
    let top = bars.iter().map(|b| b.1).fold(0.0_f64, f64::max);
    let top = if top > 0.0 { 1.15 * top } else { 1.0 };
    let width = u32::try_from(120 + 40 * n)
        .unwrap_or(u32::MAX)
        .clamp(640, 1600);
    let title = format!("J per placement ({})", results.criterion);
    let caption = format!(
        "The criterion J ({}) of {} placement{}; the best ({} J) in red.",
        results.criterion,
        n,
        if n == 1 { "" } else { "s" },
        if results.maximises() {
            "largest"
        } else {
            "least"
        }
    );
    let svg = draw_svg(&file, (width, SIZE.1), |root| {
        let mut chart = captioned(root, &title)
            .build_cartesian_2d((0..n - 1).into_segmented(), 0.0..top)
            .map_err(&err)?;
        let label = |v: &SegmentValue<usize>| match v {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                bars.get(*i).map_or(String::new(), |b| b.0.clone())
            }
            SegmentValue::Last => String::new(),
        };
        light_grid(&mut chart.configure_mesh())
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&label)
            .x_desc("placement (actuator locations)")
            .y_desc(ranked_axis(results))
            .draw()
            .map_err(&err)?;
        chart
            .draw_series(bars.iter().enumerate().map(|(i, (_, j, is_best))| {
                let color = if *is_best { CONTROLLED } else { OPEN };
                let mut bar = Rectangle::new(
                    [
                        (SegmentValue::Exact(i), 0.0),
                        (SegmentValue::Exact(i + 1), *j),
                    ],
                    color.filled(),
                );
                bar.set_margin(0, 0, 6, 6);
                bar
            }))
            .map_err(&err)?;
        if n <= 15 {
            let style = TextStyle::from((FONT, 13).into_font()).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Bottom,
                ),
            );
            chart
                .draw_series(bars.iter().enumerate().map(|(i, (_, j, _))| {
                    Text::new(sig3(*j), (SegmentValue::CenterOf(i), *j), style.clone())
                }))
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

/// The file of the trade-off figure of extra criterion `name`.
pub fn pareto_file(name: &str) -> String {
    format!("figures/pareto-{name}.svg")
}

/// A feasible placement on a trade-off figure: label, J, the extra
/// criterion, whether it is on the Pareto front.
type TradeOff = (String, f64, f64, bool);

/// The ranking criterion J (x) against extra criterion `name` (y) over the
/// feasible evaluated placements with both values; `None` if there are none.
///
/// The Pareto-front placements ([`EvaluatedPlacement::pareto`](quell_study::results::EvaluatedPlacement::pareto),
/// over J and every
/// extra criterion) are red discs labelled with their placement and joined
/// in order of J; the others are hollow blue circles. Markers, the front's
/// line and its labels are hand-written SVG (`class="placement"`,
/// `class="placement pareto"`, `class="front"`, `class="front-label"`) over
/// the plotters axes.
pub fn pareto_figure(results: &StudyResults, name: &str) -> Result<Option<Figure>> {
    let file = pareto_file(name);
    let err = plot_err(file.clone());
    let mut points: Vec<TradeOff> = results
        .evaluated
        .iter()
        .filter_map(|e| {
            let y = (*e.criteria.get(name)?)?;
            let x = e.cost?;
            (x.is_finite() && y.is_finite())
                .then(|| (placement_label(&e.locations), x, y, e.pareto))
        })
        .collect();
    if points.is_empty() {
        return Ok(None);
    }
    points.sort_by(|a, b| a.1.total_cmp(&b.1).then_with(|| a.2.total_cmp(&b.2)));
    let (x0, x1) = padded(points.iter().map(|p| p.1));
    let (y0, y1) = padded(points.iter().map(|p| p.2));
    let front = points.iter().filter(|p| p.3).count();
    let title = format!("Trade-off: {} against {name}", results.criterion);
    let caption = format!(
        "J ({}) against {name} for {} feasible placement{}; the {front} on the Pareto front \
         (no other placement at least as good on J and every extra criterion, and better on one) \
         in red, labelled and joined in order of J.",
        results.criterion,
        points.len(),
        if points.len() == 1 { "" } else { "s" },
    );
    let mut drawn: Vec<(i32, i32)> = Vec::new();
    let mut legend_y = 0;
    let mut svg = draw_svg(&file, SIZE, |root| {
        // The title, then a band for the legend, then the plot.
        let titled = root
            .margin(14, 0, 0, 0)
            .titled(&title, (FONT, 20))
            .map_err(&err)?;
        let (band, plot) = titled.split_vertically(22);
        legend_y = band.get_pixel_range().1.start + 11;
        let mut chart = ChartBuilder::on(&plot)
            .margin(14)
            .margin_top(4)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(&err)?;
        light_grid(&mut chart.configure_mesh())
            .x_desc(ranked_axis(results))
            .y_desc(format!(
                "{}; {}",
                criterion_measure(name),
                better(maximised(name))
            ))
            .x_label_formatter(&|v| tick(*v, x1 - x0))
            .y_label_formatter(&|v| tick(*v, y1 - y0))
            .draw()
            .map_err(&err)?;
        drawn.extend(points.iter().map(|p| chart.backend_coord(&(p.1, p.2))));
        Ok(())
    })?;
    let (red, blue) = (hex(CONTROLLED), hex(OPEN));
    let mut marks = String::new();
    let line: Vec<String> = points
        .iter()
        .zip(&drawn)
        .filter(|(p, _)| p.3)
        .map(|(_, (x, y))| format!("{x},{y}"))
        .collect();
    if line.len() > 1 {
        marks.push_str(&format!(
            "<polyline class=\"front\" points=\"{}\" fill=\"none\" stroke=\"{red}\" stroke-width=\"1.5\"/>\n",
            line.join(" ")
        ));
    }
    for (p, (x, y)) in points.iter().zip(&drawn) {
        let tip = format!(
            "{}: J = {}, {name} = {}{}",
            p.0,
            sig3(p.1),
            sig3(p.2),
            if p.3 { " (Pareto front)" } else { "" }
        );
        let (class, style) = if p.3 {
            (
                "placement pareto",
                format!("r=\"5\" fill=\"{red}\" stroke=\"none\""),
            )
        } else {
            (
                "placement",
                format!("r=\"4\" fill=\"white\" stroke=\"{blue}\" stroke-width=\"1.5\""),
            )
        };
        marks.push_str(&format!(
            "<circle class=\"{class}\" data-placement=\"{}\" cx=\"{x}\" cy=\"{y}\" {style}><title>{}</title></circle>\n",
            escape(&p.0),
            escape(&tip)
        ));
        if p.3 {
            marks.push_str(&format!(
                "<text class=\"front-label\" x=\"{}\" y=\"{}\" font-family=\"{FONT}\" font-size=\"13\" fill=\"#000\">{}</text>\n",
                x + 7,
                y - 7,
                escape(&p.0)
            ));
        }
    }
    // The legend, centred in the band between the title and the plot.
    let lx = i64::from(SIZE.0) / 2 - 90;
    let ty = legend_y + 4;
    marks.push_str(&format!(
        "<g class=\"legend\" font-family=\"{FONT}\" font-size=\"13\">\
         <circle cx=\"{}\" cy=\"{legend_y}\" r=\"5\" fill=\"{red}\"/><text x=\"{}\" y=\"{ty}\">Pareto front</text>\
         <circle cx=\"{}\" cy=\"{legend_y}\" r=\"4\" fill=\"white\" stroke=\"{blue}\" stroke-width=\"1.5\"/><text x=\"{}\" y=\"{ty}\">dominated</text></g>\n",
        lx,
        lx + 10,
        lx + 120,
        lx + 130
    ));
    match svg.rfind("</svg>") {
        Some(at) => svg.insert_str(at, &marks),
        None => {
            return Err(ReportError::Plot {
                figure: file,
                message: "plotters wrote no </svg>".to_string(),
            })
        }
    }
    Ok(Some(Figure {
        file,
        title,
        caption,
        svg,
    }))
}

/// The trade-off figures ([`pareto_figure`]), one per extra criterion in
/// `results.config.criteria` order; none without extra criteria.
pub fn pareto_figures(results: &StudyResults) -> Result<Vec<Figure>> {
    let mut out = Vec::new();
    for name in &results.config.criteria {
        out.extend(pareto_figure(results, name)?);
    }
    Ok(out)
}

/// One statistic of a GA generation.
type Stat = fn(&GenerationSummary) -> Option<f64>;

/// Best-so-far and mean cost per GA generation; `None` without a history.
pub fn convergence_figure(results: &StudyResults) -> Result<Option<Figure>> {
    let history = &results.search.history;
    if history.is_empty() {
        return Ok(None);
    }
    let file = "figures/convergence.svg".to_string();
    let err = plot_err(file.clone());
    let last = history.iter().map(|g| g.generation).max().unwrap_or(0);
    let x_end = last.max(1) as f64;
    let values = history
        .iter()
        .flat_map(|g| [g.best, g.mean])
        .flatten()
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        let pad = 0.08 * (hi - lo);
        (lo - pad, hi + pad)
    } else if lo.is_finite() {
        (
            lo - 0.5 * lo.abs().max(1e-12),
            lo + 0.5 * lo.abs().max(1e-12),
        )
    } else {
        (0.0, 1.0)
    };
    // A line per run of generations with a value: a generation with no
    // feasible individual has no mean.
    let runs = |f: Stat| {
        let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for g in history {
            match f(g).filter(|v| v.is_finite()) {
                Some(v) => out
                    .last_mut()
                    .map_or((), |r| r.push((g.generation as f64, v))),
                None => out.push(Vec::new()),
            }
        }
        out.retain(|r| !r.is_empty());
        out
    };
    let title = format!("GA convergence ({} generations)", last + 1);
    let caption = format!(
        "Best-so-far and mean cost J ({}) of each generation of the genetic algorithm; generation 0 is the initial population.",
        results.criterion
    );
    let svg = draw_svg(&file, SIZE, |root| {
        let mut chart = captioned(root, &title)
            .build_cartesian_2d(0.0..x_end, lo..hi)
            .map_err(&err)?;
        light_grid(&mut chart.configure_mesh())
            .x_desc("generation")
            .y_desc(ranked_axis(results))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .draw()
            .map_err(&err)?;
        let series: [(&str, RGBColor, Stat); 2] = [
            ("mean of generation", OPEN, |g| g.mean),
            ("best so far", CONTROLLED, |g| g.best),
        ];
        for (name, color, f) in series {
            let mut labelled = false;
            for run in runs(f) {
                let points = run.clone();
                let drawn = chart
                    .draw_series(LineSeries::new(run, color.stroke_width(2)))
                    .map_err(&err)?;
                if !labelled {
                    drawn.label(name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
                    });
                    labelled = true;
                }
                chart
                    .draw_series(
                        points
                            .into_iter()
                            .map(|p| Circle::new(p, 3, color.filled())),
                    )
                    .map_err(&err)?;
            }
        }
        legend(&mut chart).map_err(&err)?;
        Ok(())
    })?;
    Ok(Some(Figure {
        file,
        title,
        caption,
        svg,
    }))
}

/// Every figure: J per placement, convergence (GA), the trade-offs (extra
/// criteria only), the robust spread (`uncertainty` only), the structure's (see
/// [`crate::structure::figures`]: the beam drawing, mode shapes, modal input),
/// then each placement's responses, mass by mass.
pub fn all(sim: &Simulation, results: &StudyResults) -> Result<Vec<Figure>> {
    let mut figures = Vec::new();
    figures.extend(cost_figure(results)?);
    figures.extend(convergence_figure(results)?);
    figures.extend(pareto_figures(results)?);
    figures.extend(crate::spread::spread_figure(results)?);
    figures.extend(crate::structure::figures(&sim.structure, results)?);
    for r in &sim.responses {
        for &output in &sim.shown_outputs {
            figures.push(response_figure(sim, r, output)?);
        }
    }
    Ok(figures)
}

/// Writes the figures to their files.
pub fn write(staging: &Staging, figures: &[Figure]) -> Result<()> {
    for f in figures {
        staging.write(&f.file, &f.svg)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_at_most_max_points_and_both_ends() {
        for len in [0, 1, 2, 1999, 2000, 2001, 9999, 10_000, 123_457] {
            let idx = decimate(len, MAX_POINTS);
            assert!(idx.len() <= MAX_POINTS, "{len}: {}", idx.len());
            assert_eq!(idx.len(), len.min(idx.len()));
            if len > 0 {
                assert_eq!(idx[0], 0);
                assert_eq!(*idx.last().unwrap(), len - 1);
            }
            assert!(idx.windows(2).all(|w| w[0] < w[1]));
            if len <= MAX_POINTS {
                assert_eq!(idx.len(), len);
            }
        }
        assert_eq!(decimate(10_000, MAX_POINTS).len(), 1668);
    }

    #[test]
    fn tick_labels() {
        assert_eq!(tick(-0.0, 2.0), "0.0");
        assert_eq!(tick(-0.00001, 2.0), "0.0");
        assert_eq!(tick(-0.4, 2.0), "-0.4");
        assert_eq!(tick(0.02, 0.1), "0.02");
        assert_eq!(tick(20.0, 50.0), "20");
    }
}
