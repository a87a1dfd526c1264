//! `report.html`: one self-contained page — the outcome, the config, the
//! structure (model summary, beam drawing, mode shapes, modal input), the
//! table, and every figure inlined as SVG text (no external files, scripts,
//! fonts or styles; the trajectory CSVs are linked relatively).

use std::fmt::Write as _;

use quell_study::config::{
    CandidateItem, Candidates, InitialState, PlantConfig, Weight, WeightName,
};
use quell_study::format::{config_number, optimality};
use quell_study::results::{placement_label, sig3};
use quell_study::ModelKind;
use quell_study::{Study, StudyResults};

use crate::figures::{response_file, Figure};
use crate::structure;
use crate::{csv, Simulation, CHART_PLACEMENTS};

pub use crate::svg::escape;

const STYLE: &str = "body{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\
table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:0.25em 0.6em;text-align:left;vertical-align:top}\
th{background:#f3f3f3}td.num{text-align:right;font-variant-numeric:tabular-nums}tr.best td{font-weight:bold}\
pre{background:#f7f7f7;padding:0.5em;overflow-x:auto}figure{margin:1em 0}figure svg{max-width:100%;height:auto}\
figcaption{font-size:0.9em;color:#555}.figs{display:flex;flex-wrap:wrap;gap:1em}.figs figure{flex:1 1 30em}";

/// Numbers of the config (and x(0) beside them), as [`config_number`] prints them.
fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| config_number(v))
        .collect::<Vec<_>>()
        .join(", ")
}

fn matrix(rows: &[Vec<f64>]) -> String {
    let body: Vec<String> = rows.iter().map(|r| format!("[{}]", list(r))).collect();
    format!("<pre>{}</pre>", escape(&body.join("\n")))
}

fn weight(w: &Weight, size: usize) -> String {
    match w {
        Weight::Scalar(s) => format!("{}·I ({size}×{size})", config_number(*s)),
        Weight::Matrix(rows) => matrix(rows),
        Weight::Named(WeightName::Energy) => {
            format!("energy: blkdiag(K, M) ({size}×{size}), xᵀQx = twice the mechanical energy")
        }
    }
}

/// A search setting: a count or seed as the integer it is, a real number
/// as [`config_number`] prints it, anything else as JSON.
fn setting(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) if !(n.is_u64() || n.is_i64()) => {
            n.as_f64().map_or_else(|| n.to_string(), config_number)
        }
        other => other.to_string(),
    }
}

fn row(out: &mut String, key: &str, value: &str) {
    let _ = writeln!(out, "<tr><th>{}</th><td>{value}</td></tr>", escape(key));
}

/// The config as a table: plant, actuators, control, simulation, criterion, search.
pub fn config_summary(study: &Study) -> String {
    let c = study.config();
    let n = study.model().coordinates();
    let mut out = String::from("<table class=\"config\">\n");
    match &c.plant {
        PlantConfig::Chain(ch) => {
            row(
                &mut out,
                "plant",
                &format!(
                    "chain of {n} mass{} between two walls, {} elements",
                    if n == 1 { "" } else { "es" },
                    n + 1
                ),
            );
            row(&mut out, "masses (kg)", &escape(&list(&ch.masses)));
            row(&mut out, "stiffness (N/m)", &escape(&list(&ch.stiffness)));
            row(&mut out, "damping (N·s/m)", &escape(&list(&ch.damping)));
        }
        PlantConfig::SecondOrder(s) => {
            row(
                &mut out,
                "plant",
                &format!(
                    "second-order system M q̈ + C q̇ + K q = F u, {n} degrees of freedom, {} locations",
                    study.model().system.locations()
                ),
            );
            row(&mut out, "M (kg)", &matrix(&s.mass));
            row(&mut out, "C (N·s/m)", &matrix(&s.damping));
            row(&mut out, "K (N/m)", &matrix(&s.stiffness));
            row(&mut out, "F", &matrix(&s.influence));
        }
        PlantConfig::Beam(b) => {
            row(
                &mut out,
                "plant",
                &escape(&format!(
                    "Euler–Bernoulli beam, {}, {} Hermite elements (candidate patch sites), {} modes kept",
                    b.supports, b.elements, b.modes
                )),
            );
            row(
                &mut out,
                "beam",
                &escape(&format!(
                    "L = {} m, b = {} m, t = {} m, E = {} Pa, ρ = {} kg/m³",
                    config_number(b.length),
                    config_number(b.width),
                    config_number(b.thickness),
                    config_number(b.youngs_modulus),
                    config_number(b.density)
                )),
            );
            row(
                &mut out,
                "patch",
                &escape(&format!(
                    "E_p = {} Pa, d₃₁ = {} m/V, t_p = {} m, b_p = {} m (pin-force model; patch mass and stiffness neglected)",
                    config_number(b.patch.youngs_modulus),
                    config_number(b.patch.d31),
                    config_number(b.patch.thickness),
                    config_number(b.patch.width.unwrap_or(b.width))
                )),
            );
        }
        PlantConfig::Plate(p) => {
            let e = &p.edges;
            row(
                &mut out,
                "plant",
                &escape(&format!(
                    "Kirchhoff plate, edges x0 {}, x1 {}, y0 {}, y1 {}; {} × {} BFS elements (candidate patch sites), {} modes kept",
                    e.x0.as_str(),
                    e.x1.as_str(),
                    e.y0.as_str(),
                    e.y1.as_str(),
                    p.elements[0],
                    p.elements[1],
                    p.modes
                )),
            );
            row(
                &mut out,
                "plate",
                &escape(&format!(
                    "a = {} m, b = {} m, h = {} m, E = {} Pa, ν = {}, ρ = {} kg/m³",
                    config_number(p.length_x),
                    config_number(p.length_y),
                    config_number(p.thickness),
                    config_number(p.youngs_modulus),
                    config_number(p.poisson_ratio),
                    config_number(p.density)
                )),
            );
            row(
                &mut out,
                "patch",
                &escape(&format!(
                    "E_p = {} Pa, ν_p = {}, d₃₁ = {} m/V, t_p = {} m, covering its element (pin-force model; patch mass and stiffness neglected)",
                    config_number(p.patch.youngs_modulus),
                    config_number(p.patch.poisson_ratio),
                    config_number(p.patch.d31),
                    config_number(p.patch.thickness)
                )),
            );
        }
        PlantConfig::FeModel(f) => {
            row(
                &mut out,
                "plant",
                &escape(&format!(
                    "FE model from Matrix Market files, {} DOFs, {} locations, {}",
                    study.model().dofs,
                    study.model().system.locations(),
                    f.modes
                        .map_or("unreduced".to_string(), |r| format!("{r} modes kept"))
                )),
            );
            row(
                &mut out,
                "files",
                &escape(&format!(
                    "M = {}, K = {}, F = {}{}",
                    f.mass,
                    f.stiffness,
                    f.influence,
                    f.damping
                        .as_ref()
                        .map_or(String::new(), |c| format!(", C = {c}"))
                )),
            );
        }
    }
    let a = &c.actuators;
    row(
        &mut out,
        "candidate locations",
        &escape(&candidates(&a.candidates, study)),
    );
    row(&mut out, "actuators", &a.count.to_string());
    row(&mut out, "sample time dt (s)", &config_number(c.control.dt));
    row(&mut out, "state weight Q", &weight(&c.control.q, 2 * n));
    row(&mut out, "input weight R", &weight(&c.control.r, a.count));
    row(
        &mut out,
        "horizon (s)",
        &format!(
            "{} (N = {} samples, k = 0 … N−1)",
            config_number(c.simulation.horizon),
            study.samples()
        ),
    );
    row(&mut out, "initial state", &escape(&initial_state(study)));
    row(&mut out, "criterion", &escape(&c.criterion));
    let search = serde_json::to_value(&c.search).unwrap_or_default();
    let settings: Vec<String> = search
        .as_object()
        .map(|m| {
            m.iter()
                .filter(|(k, _)| k.as_str() != "strategy")
                .map(|(k, v)| format!("{k} = {}", setting(v)))
                .collect()
        })
        .unwrap_or_default();
    let strategy = search
        .get("strategy")
        .and_then(|s| s.as_str())
        .unwrap_or("?");
    let text = if settings.is_empty() {
        strategy.to_string()
    } else {
        format!("{strategy}: {}", settings.join(", "))
    };
    row(&mut out, "search", &escape(&text));
    out.push_str("</table>\n");
    out
}

/// `actuators.candidates` as written: a list as `1, 2, 3`; a range as
/// `5 … 9`; `"all"` as `all locations, 1 … L`; with the number of
/// candidates unless it is a plain list.
fn candidates(given: &Candidates, study: &Study) -> String {
    let item = |i: &CandidateItem| match i {
        CandidateItem::Location(l) => l.to_string(),
        CandidateItem::Range(r) => format!("{} … {}", r.from, r.to),
    };
    let text = match given {
        Candidates::List(items) => {
            let text = items.iter().map(item).collect::<Vec<_>>().join(", ");
            // A list of locations shows its own count.
            if items
                .iter()
                .all(|i| matches!(i, CandidateItem::Location(_)))
            {
                return text;
            }
            text
        }
        Candidates::Range(r) => item(&CandidateItem::Range(*r)),
        Candidates::All => format!("all locations, 1 … {}", study.model().system.locations()),
    };
    format!("{text} ({} candidates)", study.validated().candidates.len())
}

/// The initial-state row: the configured form, then x(0) as simulated —
/// q(0), q̇(0) in m and m/s, or η(0), η̇(0) for modal models (mass-normalised
/// modal coordinates).
pub fn initial_state(study: &Study) -> String {
    let model = study.model();
    let n = model.coordinates();
    let at = match model.kind {
        ModelKind::Beam | ModelKind::Plate => "node",
        ModelKind::Chain => "mass",
        ModelKind::SecondOrder | ModelKind::FeModel => "DOF",
    };
    let form = match &study.config().simulation.initial_state {
        InitialState::State(_) => "as given".to_string(),
        InitialState::Mode {
            mode,
            peak_displacement,
        } => format!(
            "mode {mode}{} alone, scaled to a peak displacement of {} m, at rest",
            model
                .natural_frequencies_hz
                .get(mode.saturating_sub(1))
                .map_or(String::new(), |f| format!(" ({} Hz)", sig3(*f))),
            config_number(*peak_displacement)
        ),
        InitialState::StaticLoad { static_load } => format!(
            "the static deflection under F = {} N at {at} {}, at rest",
            config_number(static_load.force),
            static_load.node
        ),
    };
    let x0 = study.initial_state();
    let (q0, v0) = x0.split_at(n.min(x0.len()));
    let values = if model.modal {
        format!(
            "η(0) = [{}], η̇(0) = [{}] (modal coordinates, mass-normalised modes)",
            list(q0),
            list(v0)
        )
    } else {
        format!("q(0) = [{}] m, q̇(0) = [{}] m/s", list(q0), list(v0))
    };
    format!("{form}: {values}")
}

/// The model the controller sees: kind, DOFs, states, the natural
/// frequencies of its (kept) modes, and the reduction's warnings.
pub fn structure_summary(study: &Study) -> String {
    let model = study.model();
    let s = model.summary();
    let mut out = String::from("<table class=\"structure\">\n");
    let kind = match s.kind {
        ModelKind::Chain => "chain of masses between two walls".to_string(),
        ModelKind::SecondOrder => "second-order system M q̈ + C q̇ + K q = F u".to_string(),
        ModelKind::Beam => format!(
            "Euler–Bernoulli beam ({}), modal",
            model.beam.as_ref().map_or("?", |b| b.supports.as_str())
        ),
        ModelKind::Plate => "Kirchhoff plate (BFS elements), modal".to_string(),
        ModelKind::FeModel => format!(
            "FE model from files, {}",
            if model.modal { "modal" } else { "unreduced" }
        ),
    };
    row(&mut out, "kind", &escape(&kind));
    row(
        &mut out,
        "degrees of freedom",
        &escape(&if model.modal {
            format!(
                "{} (of the structure, before reduction); {} modal coordinates kept",
                s.dofs,
                model.coordinates()
            )
        } else {
            s.dofs.to_string()
        }),
    );
    row(
        &mut out,
        "states",
        &escape(&format!(
            "{} ({})",
            s.states,
            if model.modal {
                "η and η̇"
            } else {
                "q and q̇"
            }
        )),
    );
    let f: Vec<String> = s
        .natural_frequencies_hz
        .iter()
        .enumerate()
        .map(|(i, f)| format!("{}: {}", i + 1, sig3(*f)))
        .collect();
    row(
        &mut out,
        if model.modal {
            "natural frequencies of the kept modes (Hz)"
        } else {
            "natural frequencies (Hz)"
        },
        &escape(&f.join(", ")),
    );
    let warnings = if s.warnings.is_empty() {
        "none".to_string()
    } else {
        s.warnings
            .iter()
            .map(|w| escape(w))
            .collect::<Vec<_>>()
            .join("<br>")
    };
    row(&mut out, "warnings of the reduction", &warnings);
    out.push_str("</table>\n");
    out
}

/// The outcome: best placement, evaluations, termination.
pub fn outcome_summary(results: &StudyResults) -> String {
    let mut out = String::from("<table class=\"outcome\">\n");
    let best = match &results.best {
        Some(b) => format!(
            "{} (J = {}, {:.6})",
            placement_label(&b.locations),
            sig3(b.cost),
            b.cost
        ),
        None => "none: no placement is feasible".to_string(),
    };
    row(&mut out, "best placement", &escape(&best));
    let s = &results.search;
    let space = s
        .space_size
        .map_or("more than 2⁶⁴".to_string(), |n| n.to_string());
    row(
        &mut out,
        "evaluations",
        &escape(&format!(
            "{} asked, {} distinct, of {space} placements",
            s.evaluations, s.unique_evaluations
        )),
    );
    row(&mut out, "termination", &escape(&s.termination));
    if let Some(c) = &s.certificate {
        let bound = c.bound.map_or("none".to_string(), sig3);
        let limit = if results.maximises() { "≤" } else { "≥" };
        row(
            &mut out,
            "optimality",
            &escape(&format!(
                "{} (by the {} bound: the best J {limit} {bound}; {} bound evaluations)",
                optimality(c.proved_optimal, c.gap),
                c.kind,
                s.bound_evaluations
            )),
        );
    }
    if let Some(seed) = s.seed {
        row(&mut out, "seed", &seed.to_string());
    }
    row(&mut out, "quell version", &escape(&results.quell_version));
    out.push_str("</table>\n");
    out
}

/// The paper's Table 1 as HTML ([`quell_study::table::Table::to_html`]):
/// placement, J, J / J_best (J_best / J for a maximised criterion), gain K
/// (or why it failed).
pub fn table(results: &StudyResults) -> String {
    results.table(CHART_PLACEMENTS).to_html()
}

/// The Pareto front over J and the extra criteria, best J first, as a
/// table: placement, J, then each extra criterion (three significant digits).
pub fn trade_offs(results: &StudyResults) -> String {
    let names = &results.config.criteria;
    let mut front: Vec<_> = results.evaluated.iter().filter(|e| e.pareto).collect();
    front.sort_by(|a, b| results.by_rank(a, b));
    let mut out = format!(
        "<p>{} of {} feasible placements are on the Pareto front: no other is at least as good on J and on every extra criterion, and better on one.</p>\n<table class=\"pareto\">\n<tr><th>placement</th><th>J ({})</th>",
        front.len(),
        results.evaluated.iter().filter(|e| e.cost.is_some()).count(),
        escape(&results.criterion)
    );
    for n in names {
        let _ = write!(out, "<th>{}</th>", escape(n));
    }
    out.push_str("</tr>\n");
    for e in front {
        let _ = write!(
            out,
            "<tr><td>{}</td><td class=\"num\">{}</td>",
            escape(&placement_label(&e.locations)),
            e.cost.map_or("–".to_string(), sig3)
        );
        for n in names {
            let v = e.criteria.get(n).copied().flatten();
            let _ = write!(
                out,
                "<td class=\"num\">{}</td>",
                v.map_or("–".to_string(), sig3)
            );
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
    out
}

fn figure(out: &mut String, f: &Figure) {
    let _ = writeln!(
        out,
        "<figure id=\"{}\">\n{}<figcaption>{} <a href=\"{}\">{}</a></figcaption>\n</figure>",
        escape(&f.file),
        f.svg,
        escape(&f.caption),
        escape(&f.file),
        escape(&f.file)
    );
}

/// The whole page.
pub fn report(
    study: &Study,
    results: &StudyResults,
    sim: &Simulation,
    figures: &[Figure],
) -> String {
    let best = results
        .best
        .as_ref()
        .map_or("no feasible placement".to_string(), |b| {
            format!("best {}", placement_label(&b.locations))
        });
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>quell study: {}</title>\n<style>{STYLE}</style>\n</head>\n<body>",
        escape(&best)
    );
    out.push_str("<h1>Actuator placement study</h1>\n");
    out.push_str("<h2>Outcome</h2>\n");
    out.push_str(&outcome_summary(results));
    out.push_str("<h2>Configuration</h2>\n");
    out.push_str(&config_summary(study));
    let by_file = |file: &str| figures.iter().find(|f| f.file == file);
    out.push_str("<h2>Structure</h2>\n");
    out.push_str(&structure_summary(study));
    for file in structure::FILES {
        if let Some(f) = by_file(file) {
            figure(&mut out, f);
        }
    }
    out.push_str("<h2>Placements</h2>\n");
    let _ = writeln!(
        out,
        "<p>Criterion {}: {}.</p>",
        escape(&results.criterion),
        if results.maximises() {
            "maximised, the largest J is best"
        } else {
            "minimised, the least J is best"
        }
    );
    out.push_str(&table(results));
    let trade_off = |f: &&Figure| f.file.starts_with("figures/pareto-");
    for f in figures.iter().filter(|f| {
        !f.file.starts_with("figures/response-")
            && !trade_off(f)
            && f.file != crate::spread::FILE
            && !structure::FILES.contains(&f.file.as_str())
    }) {
        figure(&mut out, f);
    }
    if let Some(table) = crate::checks::validation(results) {
        out.push_str("<h2>Spillover: the truncated modes put back</h2>\n");
        out.push_str(&table);
    }
    if let Some(table) = crate::checks::robustness(results) {
        out.push_str("<h2>Robustness: J over the sampled plants</h2>\n");
        out.push_str(&table);
        if let Some(f) = by_file(crate::spread::FILE) {
            figure(&mut out, f);
        }
    }
    if figures.iter().any(|f| trade_off(&f)) {
        out.push_str("<h2>Trade-offs</h2>\n");
        out.push_str(&trade_offs(results));
        for f in figures.iter().filter(trade_off) {
            figure(&mut out, f);
        }
    }
    if !sim.responses.is_empty() {
        out.push_str("<h2>Time responses</h2>\n");
        let outputs = sim.labels.len();
        // Many outputs: say which one is plotted and what the CSVs keep.
        let what = match sim.shown_outputs[..] {
            [one] if outputs > 1 => format!(
                "Displacement {} (the largest open-loop peak of the {outputs} outputs)",
                escape(&sim.labels[one])
            ),
            _ => "Displacement of each mass".to_string(),
        };
        let csv = if sim.written_outputs.len() < outputs {
            format!(
                "The CSVs carry {} of the {outputs} displacement outputs, those of largest open-loop \
                 peak (results.json <code>model.written_outputs</code>); J sums all of them.",
                sim.written_outputs.len()
            )
        } else {
            "Every sample is in the linked CSV.".to_string()
        };
        let _ = writeln!(
            out,
            "<p>{what} from x(0), with the LQR controller (u = −Kx) and without (u = 0); \
             {} of {} feasible placements, best first. {csv}</p>",
            sim.responses.len(),
            results
                .evaluated
                .iter()
                .filter(|e| e.cost.is_some())
                .count()
        );
    }
    let with_csv = csv::count(sim, results.config.output.trajectories);
    if with_csv > 0 {
        let file = escape(csv::OPEN_LOOP_FILE);
        let _ = writeln!(
            out,
            "<p>The uncontrolled run (the same for every placement): <a href=\"{file}\">{file}</a></p>"
        );
    }
    for (i, r) in sim.responses.iter().enumerate() {
        let mark = if results
            .best
            .as_ref()
            .is_some_and(|b| b.locations == r.locations)
        {
            " (best)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "<h3>Placement {}{mark}: J = {}</h3>",
            escape(&r.label),
            sig3(r.cost)
        );
        if i < with_csv {
            let file = escape(&csv::file_name(r));
            let _ = writeln!(out, "<p>Trajectories: <a href=\"{file}\">{file}</a></p>");
        }
        out.push_str("<div class=\"figs\">\n");
        for &mass in &sim.shown_outputs {
            if let Some(f) = by_file(&response_file(r, mass)) {
                figure(&mut out, f);
            }
        }
        out.push_str("</div>\n");
    }
    let config = serde_json::to_string_pretty(&results.config).unwrap_or_default();
    let _ = writeln!(
        out,
        "<details><summary>The config as read (JSON)</summary><pre>{}</pre></details>\n</body>\n</html>",
        escape(&config)
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
    }
}
