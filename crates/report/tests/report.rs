//! The report of the paper's study and of a two-actuator study, end to end
//! through a staging folder.

// Test helpers may panic: clippy.toml allows it in #[test] functions only.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell_report::figures::Figure;
use quell_report::{csv, figures, html, simulate, Simulation, SHOWN_PLACEMENTS};
use quell_study::output::Staging;
use quell_study::results::StudyResults;
use quell_study::Study;

fn paper() -> Study {
    Study::from_json(quell_study::PAPER_CONFIG).unwrap()
}

/// The study's results and its report's figures, `shown` placements simulated.
fn run_with_figures(study: &Study, shown: usize) -> (StudyResults, Simulation, Vec<Figure>) {
    let results = study.run(None).unwrap();
    let sim = simulate(study, &results, shown).unwrap();
    let figs = figures::all(&sim, &results).unwrap();
    (results, sim, figs)
}

#[test]
fn trajectories_match_the_design() {
    let study = paper();
    let results = study.run(None).unwrap();
    let sim = simulate(&study, &results, SHOWN_PLACEMENTS).unwrap();
    assert_eq!((sim.dof, sim.samples, sim.dt), (2, 10_000, 1e-3));
    // Best first, as the paper shows them (Figs 8–9, then 10–11, 12–13).
    let order: Vec<&str> = sim.responses.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(order, ["3", "1", "2"]);
    let design = study.design(&[3]).unwrap();
    let r = &sim.responses[0];
    assert_eq!(r.controlled.states.nrows(), 10_000);
    // x(0), then u(0) = −K x(0) = −K₁₁ · 1 mm.
    assert_eq!(r.controlled.states[(0, 0)], 1e-3);
    assert!((r.controlled.forces[(0, 0)] + design.lqr.k[(0, 0)] * 1e-3).abs() < 1e-15);
    // The criterion is the sum of |q| of this very trajectory.
    let j: f64 = (0..10_000)
        .map(|k| r.controlled.states[(k, 0)].abs() + r.controlled.states[(k, 1)].abs())
        .sum();
    assert!((j - r.cost).abs() < 1e-9 * r.cost, "{j} vs {}", r.cost);
    // The open loop is the same whichever actuator is (not) used.
    assert_eq!(r.uncontrolled, sim.responses[1].uncontrolled);
    assert!(r.uncontrolled.forces.norm_max() == 0.0);

    let row = |text: &str| -> Vec<f64> {
        text.lines()
            .nth(2)
            .unwrap()
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect()
    };
    let (text, open_text) = (
        csv::trajectory_csv(&sim, r),
        csv::open_loop_csv(&sim, &r.uncontrolled),
    );
    // Proportionate: at most 16 bytes a number (10 digits, sign, point,
    // exponent, comma), fewer where the transient has decayed.
    assert!(text.len() <= 16 * 6 * 10_001, "{}", text.len());
    assert!(open_text.len() <= 16 * 5 * 10_001, "{}", open_text.len());
    let controlled = row(&text);
    let open = row(&open_text);
    assert_eq!(
        (controlled.len(), open.len()),
        (6, 5),
        "t, q, v, u; t, q, v"
    );
    assert_eq!((controlled[0], open[0]), (1e-3, 1e-3));
    // 10 significant digits of the column's peak: within half a unit of
    // the peak's 10th digit.
    let close = |text: f64, x: f64, column: faer::ColRef<'_, f64>| {
        let peak = column.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        (text - x).abs() <= 5e-10 * peak
    };
    let (c, u) = (&r.controlled, &r.uncontrolled);
    assert!(close(controlled[1], c.states[(1, 0)], c.states.col(0)));
    assert!(close(controlled[3], c.states[(1, 2)], c.states.col(2)));
    assert!(close(controlled[5], c.forces[(1, 0)], c.forces.col(0)));
    assert!(close(open[1], u.states[(1, 0)], u.states.col(0)));
    assert!(close(open[4], u.states[(1, 3)], u.states.col(3)));
    // The actuator (element 3) pushes mass 2: its velocity differs after one step.
    assert!((controlled[4] - open[4]).abs() > 1e-3 * open[4].abs());
}

#[test]
fn figures_are_decimated_labelled_svg() {
    let study = paper();
    let (_, _, figs) = run_with_figures(&study, SHOWN_PLACEMENTS);
    let files: Vec<&str> = figs.iter().map(|f| f.file.as_str()).collect();
    assert_eq!(files[0], "figures/cost.svg");
    assert!(files.contains(&"figures/response-3-m1.svg"));
    assert!(files.contains(&"figures/response-2-m2.svg"));
    assert!(files.contains(&"figures/modes.svg"));
    assert_eq!(figs.len(), 2 + 3 * 2);
    for f in &figs {
        assert!(
            f.svg.starts_with("<svg") && f.svg.trim_end().ends_with("</svg>"),
            "{}",
            f.file
        );
        assert!(f.svg.contains("<text"), "{}: text is SVG text", f.file);
        // No line longer than MAX_POINTS points.
        for line in f.svg.lines().filter(|l| l.starts_with("<polyline")) {
            let points = line
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            assert!(
                points.split_whitespace().count() <= figures::MAX_POINTS,
                "{}",
                f.file
            );
        }
    }
    let cost = &figs[0].svg;
    assert!(cost.contains("J = sum over samples of |q| (m)"));
    for j in ["2.24", "4.90", "1.71"] {
        assert!(cost.contains(j), "bar label {j}");
    }
}

/// The paper's study on a four-mass chain, two actuators of its five springs.
fn four_masses_two_actuators() -> serde_json::Value {
    let mut v: serde_json::Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    v["plant"]["chain"] = serde_json::json!({
        "masses": [3, 2, 2, 3],
        "stiffness": [500, 400, 400, 400, 500],
        "damping": [0.3, 0.2, 0.2, 0.2, 0.3]
    });
    v["actuators"] = serde_json::json!({"candidates": [1, 2, 3, 4, 5], "count": 2});
    v["control"] = serde_json::json!({"dt": 0.005, "q": 1, "r": 0.01});
    v["simulation"] =
        serde_json::json!({"horizon": 2.0, "initial_state": [0.001, 0, 0, 0, 0, 0, 0, 0]});
    v
}

#[test]
fn two_actuators_with_ga_write_everything() {
    let mut v = four_masses_two_actuators();
    v["search"] = serde_json::json!({"strategy": "ga", "seed": 2, "population": 6, "generations": 5, "elite": 1});
    let study = Study::from_json(&v.to_string()).unwrap();
    let results = study.run(None).unwrap();
    assert!(!results.search.history.is_empty());
    let sim = simulate(&study, &results, 3).unwrap();
    assert_eq!(sim.responses.len(), 3);
    assert_eq!(sim.responses[0].controlled.forces.ncols(), 2);
    let figs = figures::all(&sim, &results).unwrap();
    assert!(figs.iter().any(|f| f.file == "figures/convergence.svg"));
    assert!(figs.iter().any(|f| f.file == "figures/modes.svg"));
    assert_eq!(figs.len(), 3 + 3 * 4);
    let label = &sim.responses[0].label;
    assert!(label.contains('+'));

    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let staging = Staging::new(&out).unwrap();
    let written = csv::write(&staging, &sim, quell_study::config::Trajectories::Shown).unwrap();
    figures::write(&staging, &figs).unwrap();
    staging
        .write("report.html", html::report(&study, &results, &sim, &figs))
        .unwrap();
    staging.commit().unwrap();
    assert_eq!(written[0], format!("trajectories/{label}.csv"));
    assert_eq!(written.len(), 3 + 1, "and the open loop once");
    assert_eq!(written.last().unwrap(), csv::OPEN_LOOP_FILE);
    let open = std::fs::read_to_string(out.join(csv::OPEN_LOOP_FILE)).unwrap();
    assert!(open.starts_with(&format!("{}\n", csv::open_loop_header(4))));
    assert_eq!(open.lines().count(), 1 + 400);
    let text = std::fs::read_to_string(out.join(&written[0])).unwrap();
    assert!(text.starts_with(&format!("{}\n", csv::header(4, 2))));
    assert_eq!(text.lines().count(), 1 + 400);
    assert!(out
        .join(format!("figures/response-{label}-m4.svg"))
        .is_file());
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("GA convergence") && page.contains("seed"));
}

/// The value of attribute `name` of one SVG element's line.
fn svg_attr<'a>(line: &'a str, name: &str) -> &'a str {
    let value = line.split(&format!(" {name}=\"")).nth(1).unwrap();
    value.split('"').next().unwrap()
}

/// A polyline of a plotters SVG: stroke width, opacity, points in px.
type Polyline = (String, String, Vec<(f64, f64)>);

fn polylines(svg: &str) -> Vec<Polyline> {
    svg.lines()
        .filter(|l| l.starts_with("<polyline"))
        .map(|l| {
            let points = svg_attr(l, "points")
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            (
                svg_attr(l, "stroke-width").to_string(),
                svg_attr(l, "opacity").to_string(),
                points,
            )
        })
        .collect()
}

/// The mode lines of modes.svg (stroke width 2; axes are 1) and the y (px)
/// of the zero line (the one drawn at half opacity).
fn mode_lines(svg: &str) -> (Vec<Vec<(f64, f64)>>, f64) {
    let all = polylines(svg);
    let zero = all.iter().find(|(_, o, _)| o == "0.5").unwrap();
    assert_eq!(zero.2[0].1, zero.2[1].1, "the zero line is level");
    let y = zero.2[0].1;
    let lines = all
        .into_iter()
        .filter(|(w, _, _)| w == "2")
        .map(|(_, _, p)| p)
        .collect();
    (lines, y)
}

fn figure<'a>(figs: &'a [Figure], file: &str) -> &'a Figure {
    figs.iter()
        .find(|f| f.file == file)
        .unwrap_or_else(|| panic!("{file} missing"))
}

#[test]
fn the_chain_report_shows_its_modes() {
    let study = paper();
    let (results, sim, figs) = run_with_figures(&study, SHOWN_PLACEMENTS);
    // No beam drawing and no modal input for a chain (physical coordinates).
    assert!(!figs
        .iter()
        .any(|f| f.file == "figures/structure.svg" || f.file == "figures/modal-input.svg"));
    let modes = figure(&figs, "figures/modes.svg");
    // M = diag(10, 5), K = [[1500, −500], [−500, 833⅓]]: det(K − λM) = 0 is
    // 50λ² − 15833⅓λ + 10⁶ = 0.
    let (a, b, c): (f64, f64, f64) = (
        50.0,
        -(1500.0 * 5.0 + 2500.0 / 3.0 * 10.0),
        1500.0 * 2500.0 / 3.0 - 250_000.0,
    );
    let root: f64 = (b * b - 4.0 * a * c).sqrt();
    let lambda = [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)];
    for (i, l) in lambda.iter().enumerate() {
        let hz = l.sqrt() / (2.0 * std::f64::consts::PI);
        let label = format!("mode {}: {} Hz", i + 1, quell_study::results::sig3(hz));
        assert!(modes.svg.contains(&label), "{label}");
    }
    let (lines, zero) = mode_lines(&modes.svg);
    assert_eq!(lines.len(), 2);
    for (i, line) in lines.iter().enumerate() {
        assert_eq!(line.len(), 2, "one point per mass");
        // Mode i: x₁/x₂ = 500 / (1500 − 10λᵢ); the peak (+1) is mass 2 for both.
        let ratio = 500.0 / (1500.0 - 10.0 * lambda[i]);
        let peak = line[1].1;
        let drawn = (line[0].1 - zero) / (peak - zero);
        // Pixels are whole: about 1/170 of the unit.
        assert!(
            (drawn - ratio).abs() < 0.015,
            "mode {}: {drawn} vs {ratio}",
            i + 1
        );
    }
    let page = html::report(&study, &results, &sim, &figs);
    assert!(page.contains("<h2>Structure</h2>") && page.contains("id=\"figures/modes.svg\""));
    assert!(page.contains("as given: q(0) = [0.001, 0] m, q̇(0) = [0, 0] m/s"));
    // Everything it had: the table, the bar chart, every response figure.
    assert!(page.contains("id=\"figures/cost.svg\""));
    for f in figs
        .iter()
        .filter(|f| f.file.starts_with("figures/response-"))
    {
        assert!(page.contains(&format!("id=\"{}\"", f.file)), "{}", f.file);
    }
    assert_eq!(page.matches("<figure").count(), figs.len());
}

/// The cantilever example with a 0.2 s horizon (the figures do not depend on it).
fn cantilever(file: &str, search: Option<serde_json::Value>) -> Study {
    cantilever_edited(file, |v| {
        if let Some(s) = search {
            v["search"] = s;
        }
    })
}

/// [`cantilever`] with any edit of its JSON.
fn cantilever_edited(file: &str, edit: impl FnOnce(&mut serde_json::Value)) -> Study {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../docs/examples")
            .join(file),
    )
    .unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["simulation"]["horizon"] = serde_json::json!(0.2);
    edit(&mut v);
    Study::from_json(&v.to_string()).unwrap()
}

/// The configuration table prints the config's numbers as an engineer
/// writes them (`quell_study::format::config_number`), not as 70000000000.
#[test]
fn the_configuration_prints_engineering_numbers() {
    let config = html::config_summary(&cantilever("cantilever-one-patch.json", None));
    for row in [
        "<tr><th>beam</th><td>L = 0.5 m, b = 0.02 m, t = 0.002 m, E = 7e10 Pa, ρ = 2700 kg/m³</td></tr>",
        "<td>E_p = 6.3e10 Pa, d₃₁ = -1.71e-10 m/V, t_p = 5e-4 m, b_p = 0.02 m (",
        "<tr><th>sample time dt (s)</th><td>2e-4</td></tr>",
        "<tr><th>input weight R</th><td>1e-8·I (1×1)</td></tr>",
        "<tr><th>horizon (s)</th><td>0.2 (N = 1000 samples",
        // η(0) is computed (K⁻¹f projected on the modes), printed in full:
        // its last digit depends on the SIMD path (AVX-512 machines give
        // …8604e-4, AVX2 …861e-4), so 15 digits are asserted.
        "the static deflection under F = 0.05 N at node 20, at rest: η(0) = [2.51749497055286",
    ] {
        assert!(config.contains(row), "{row}\n{config}");
    }
    // Search settings: counts and seeds as integers, reals by the same rule.
    let ga = html::config_summary(&cantilever("cantilever-two-patches-ga.json", None));
    for setting in [
        "crossover_fraction = 0.8,",
        "fitness_limit = null,",
        "function_tolerance = 1e-6,",
        "mutation_factor = 4,",
        "mutation_initial_scale = 1,",
        "population = 20,",
        "seed = 3,",
    ] {
        assert!(ga.contains(setting), "{setting}\n{ga}");
    }
}

/// `"all"` and ranges of candidates: the page says the form written and
/// how many it names, and every figure is the explicit list's.
#[test]
fn all_and_ranges_of_candidates_draw_what_the_list_does() {
    let row = |study: &Study| {
        html::config_summary(study)
            .lines()
            .find(|l| l.contains("<th>candidate locations</th>"))
            .unwrap()
            .to_string()
    };
    let listed = cantilever("cantilever-one-patch.json", None);
    let every: Vec<String> = (1..=20).map(|l| l.to_string()).collect();
    assert!(row(&listed).contains(&format!("<td>{}</td>", every.join(", "))));
    let (_, _, listed_figs) = run_with_figures(&listed, SHOWN_PLACEMENTS);
    for (written, text) in [
        (
            serde_json::json!("all"),
            "all locations, 1 … 20 (20 candidates)",
        ),
        (
            // Ascending: the beam drawing draws its sites in the candidates' order.
            serde_json::json!([1, {"from": 2, "to": 10}, {"from": 11, "to": 20}]),
            "1, 2 … 10, 11 … 20 (20 candidates)",
        ),
    ] {
        let study = cantilever_edited("cantilever-one-patch.json", |v| {
            v["actuators"]["candidates"] = written.clone();
        });
        assert!(
            row(&study).contains(&format!("<td>{text}</td>")),
            "{}",
            row(&study)
        );
        let (_, _, figs) = run_with_figures(&study, SHOWN_PLACEMENTS);
        assert_eq!(figs.len(), listed_figs.len());
        assert_eq!(figs, listed_figs, "{written}");
    }
    // A range of half the sites draws those ten.
    let half = cantilever_edited("cantilever-one-patch.json", |v| {
        v["actuators"]["candidates"] = serde_json::json!({"from": 11, "to": 20});
    });
    let (_, _, figs) = run_with_figures(&half, SHOWN_PLACEMENTS);
    let drawing = &figure(&figs, "figures/structure.svg").svg;
    assert_eq!(drawing.matches("class=\"site\"").count(), 10);
    assert!(drawing.contains("class=\"site\" data-element=\"11\""));
    assert!(!drawing.contains("class=\"site\" data-element=\"10\""));
}

#[test]
fn a_maximised_criterion_colours_its_largest_j_as_the_best() {
    let mut study = cantilever("cantilever-one-patch.json", None);
    study = study.with_criterion(quell_criterion::by_name("hac_liu").unwrap());
    let (results, _, figs) = run_with_figures(&study, SHOWN_PLACEMENTS);
    let drawing = &figure(&figs, "figures/structure.svg").svg;
    assert!(
        drawing.contains("yellow = largest"),
        "the legend says which way"
    );
    let best = results.best.as_ref().unwrap();
    let yellow = quell_report::structure::viridis(1.0);
    let fill = format!("#{:02x}{:02x}{:02x}", yellow.0, yellow.1, yellow.2);
    let rect = drawing
        .lines()
        .find(|l| {
            l.contains(&format!(
                "class=\"site\" data-element=\"{}\"",
                best.locations[0]
            ))
        })
        .unwrap();
    assert!(
        rect.contains(&format!("fill=\"{fill}\"")),
        "the best (largest J) is yellow: {rect}"
    );
}

#[test]
fn a_beam_report_draws_the_structure() {
    let study = cantilever("cantilever-one-patch.json", None);
    let (results, sim, figs) = run_with_figures(&study, SHOWN_PLACEMENTS);

    // The beam: one patch per candidate site (elements 1 … 20), coloured by
    // J from yellow (least) to dark purple (largest), the best labelled.
    let drawing = &figure(&figs, "figures/structure.svg").svg;
    assert_eq!(drawing.matches("class=\"site\"").count(), 20);
    assert_eq!(drawing.matches("class=\"bar\"").count(), 20);
    assert!(drawing.contains("class=\"support\""), "the clamped wall");
    let best = results.best.as_ref().unwrap();
    assert_eq!(best.locations.len(), 1);
    assert!(drawing.contains(&format!("best: element {}", best.locations[0])));
    let costs: Vec<f64> = (1..=20)
        .map(|e| {
            results
                .evaluated
                .iter()
                .find(|p| p.locations == [e])
                .unwrap()
                .cost
                .unwrap()
        })
        .collect();
    let sites = quell_report::structure::site_costs(&results, &study.validated().candidates);
    assert_eq!(sites.len(), 20);
    let (lo, hi) = costs.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &j| {
        (lo.min(j), hi.max(j))
    });
    for (e, j) in sites {
        assert_eq!(j, Some(costs[e - 1]), "one actuator: the placement's J");
        let c = quell_report::structure::viridis(1.0 - (costs[e - 1] - lo) / (hi - lo));
        let fill = format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2);
        let rect = drawing
            .lines()
            .find(|l| l.contains(&format!("class=\"site\" data-element=\"{e}\"")))
            .unwrap();
        assert!(
            rect.contains(&format!("fill=\"{fill}\"")),
            "element {e}: {rect}"
        );
    }
    assert_eq!(best.cost, lo);

    // Four mode shapes of a cantilever: w = 0 at the clamped node, the
    // first one's shape is the analytical φ₁ (βL = 1.8751…), peak at the tip.
    let modes = &figure(&figs, "figures/modes.svg").svg;
    let (lines, zero) = mode_lines(modes);
    assert_eq!(lines.len(), 4);
    assert!(lines.iter().all(|l| l.len() == 21 && l[0].1 == zero));
    let bl: f64 = 1.875_104_068_711_961;
    let sigma = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
    let phi = |s: f64| {
        let b = bl * s;
        b.cosh() - b.cos() - sigma * (b.sinh() - b.sin())
    };
    let first = &lines[0];
    let unit = first[20].1 - zero;
    for node in [5, 10, 15] {
        let drawn = (first[node].1 - zero) / unit;
        let exact = phi(node as f64 / 20.0) / phi(1.0);
        assert!(
            (drawn - exact).abs() < 0.015,
            "node {node}: {drawn} vs {exact}"
        );
    }
    // f₁ = (βL)² / (2π L²) √(EI / ρA) with E = 70 GPa, b = 20 mm, t = 2 mm, ρ = 2700 kg/m³.
    let (e, b, t, rho, l): (f64, f64, f64, f64, f64) = (70e9, 0.02, 0.002, 2700.0, 0.5);
    let f1 = bl * bl / (2.0 * std::f64::consts::PI * l * l)
        * (e * b * t * t * t / 12.0 / (rho * b * t)).sqrt();
    assert!(modes.contains(&format!("mode 1: {} Hz", quell_study::results::sig3(f1))));

    // The modal input: one cell per mode and location, rows named by frequency.
    let input = &figure(&figs, "figures/modal-input.svg").svg;
    let freqs = &study.model().natural_frequencies_hz;
    assert_eq!(freqs.len(), 6);
    for (i, f) in freqs.iter().enumerate() {
        let label = format!("{} ({} Hz)", i + 1, quell_study::results::sig3(*f));
        assert!(input.contains(&label), "{label}");
    }
    let strongest = viridis_hex(1.0);
    assert!(input.contains(&format!("fill=\"{strongest}\"")));

    // The page: a Structure section with the summary and the three figures,
    // x(0) named as the static load and given as η(0).
    let page = html::report(&study, &results, &sim, &figs);
    let structure = page.split("<h2>Structure</h2>").nth(1).unwrap();
    let structure = structure.split("<h2>").next().unwrap();
    for file in quell_report::structure::FILES {
        assert!(structure.contains(&format!("id=\"{file}\"")), "{file}");
    }
    assert!(structure.contains("40 (of the structure, before reduction); 6 modal coordinates kept"));
    assert!(structure.contains(&format!("1: {}", quell_study::results::sig3(freqs[0]))));
    assert!(page.contains("the static deflection under F = 0.05 N at node 20, at rest: η(0) = ["));
    assert_eq!(page.matches("<figure").count(), figs.len());
}

/// Viridis at t as the plotters SVG writes colours (upper-case hex).
fn viridis_hex(t: f64) -> String {
    let c = quell_report::structure::viridis(t);
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

#[test]
fn two_patches_colour_each_site_by_its_best_placement() {
    let study = cantilever(
        "cantilever-two-patches-ga.json",
        Some(serde_json::json!({"strategy": "ga", "seed": 3, "population": 12, "generations": 4})),
    );
    let (results, sim, figs) = run_with_figures(&study, 2);
    let drawing = &figure(&figs, "figures/structure.svg");
    assert_eq!(drawing.svg.matches("class=\"site\"").count(), 40);
    assert!(drawing
        .caption
        .contains("the best J among the evaluated placements of 2 patches"));
    let best = results.best.as_ref().unwrap();
    assert_eq!(drawing.svg.matches("class=\"best\"").count(), 2);
    let sites = quell_report::structure::site_costs(&results, &study.validated().candidates);
    for &e in &best.locations {
        assert!(drawing.svg.contains(&format!("best: element {e}")));
        // No placement beats the best, so a site of the best has the best's J.
        assert_eq!(sites[e - 1], (e, Some(best.cost)));
    }
    // Sites in no feasible evaluated placement are grey, the others not.
    for (e, j) in sites {
        let rect = drawing
            .svg
            .lines()
            .find(|l| l.contains(&format!("class=\"site\" data-element=\"{e}\"")))
            .unwrap();
        assert_eq!(rect.contains("fill=\"#bdbdbd\""), j.is_none(), "{rect}");
        let in_feasible = results
            .evaluated
            .iter()
            .any(|p| p.cost.is_some() && p.locations.contains(&e));
        assert_eq!(j.is_some(), in_feasible, "element {e}");
    }
    let page = html::report(&study, &results, &sim, &figs);
    assert!(page.contains(
        "mode 1 (6.58 Hz) alone, scaled to a peak displacement of 0.002 m, at rest: η(0) = ["
    ));
}

/// The bars of cost.svg, left to right: (x px, height px, red?).
fn bars(svg: &str) -> Vec<(f64, f64, bool)> {
    let mut out: Vec<(f64, f64, bool)> = svg
        .lines()
        .filter(|l| l.starts_with("<rect") && !l.contains("fill=\"#FFFFFF\""))
        .map(|l| {
            (
                svg_attr(l, "x").parse().unwrap(),
                svg_attr(l, "height").parse().unwrap(),
                l.contains("fill=\"#C81E1E\""),
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[test]
fn a_maximised_criterion_with_extra_criteria_shows_its_trade_offs() {
    let mut v: serde_json::Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    v["criterion"] = serde_json::json!("hac_liu");
    v["criteria"] = serde_json::json!(["sum_abs_displacement", "control_effort"]);
    let study = Study::from_json(&v.to_string()).unwrap();
    let results = study.run(None).unwrap();
    assert!(results.maximises());
    let j = |loc: usize| {
        results
            .evaluated
            .iter()
            .find(|e| e.locations == [loc])
            .unwrap()
            .cost
            .unwrap()
    };
    // Location 3 has the largest hac_liu: shown first, then the others by J descending.
    assert!(j(3) > j(1) && j(3) > j(2));
    let sim = simulate(&study, &results, SHOWN_PLACEMENTS).unwrap();
    let order: Vec<&str> = sim.responses.iter().map(|r| r.label.as_str()).collect();
    let second = if j(1) > j(2) {
        ["3", "1", "2"]
    } else {
        ["3", "2", "1"]
    };
    assert_eq!(order, second);

    let figs = figures::all(&sim, &results).unwrap();
    // cost, two trade-offs, modes, 3 placements × 2 masses.
    assert_eq!(figs.len(), 4 + 3 * 2);
    let cost = figure(&figs, "figures/cost.svg");
    assert!(
        cost.svg.contains("higher is better"),
        "the J axis says which way"
    );
    assert!(cost.caption.contains("largest J"));
    // Bars in location order 1, 2, 3; only the tallest (3) red, heights ∝ J.
    let b = bars(&cost.svg);
    assert_eq!(b.len(), 3);
    assert_eq!(
        b.iter().map(|b| b.2).collect::<Vec<_>>(),
        [false, false, true]
    );
    for (i, loc) in [1, 2].into_iter().enumerate() {
        let drawn = b[i].1 / b[2].1;
        let exact = j(loc) / j(3);
        // Whole pixels on a bar of ~300 px.
        assert!((drawn - exact).abs() < 0.01, "{loc}: {drawn} vs {exact}");
    }

    let feasible: Vec<_> = results
        .evaluated
        .iter()
        .filter(|e| e.cost.is_some())
        .collect();
    let front: Vec<String> = feasible
        .iter()
        .filter(|e| e.pareto)
        .map(|e| quell_study::results::placement_label(&e.locations))
        .collect();
    // 3 has the largest hac_liu and the least of both extra criteria (lower
    // is better): it dominates 1 and 2, which the study marks accordingly.
    for e in &feasible {
        let loc = e.locations[0];
        if loc != 3 {
            let c = |l: usize, n: &str| results.evaluated[l - 1].criteria[n].unwrap();
            assert!(c(3, "sum_abs_displacement") < c(loc, "sum_abs_displacement"));
            assert!(c(3, "control_effort") < c(loc, "control_effort"));
        }
    }
    assert_eq!(front, ["3"]);
    for name in ["sum_abs_displacement", "control_effort"] {
        let f = figure(&figs, &format!("figures/pareto-{name}.svg"));
        assert_eq!(
            f.svg.matches("class=\"placement").count(),
            feasible.len(),
            "{name}"
        );
        assert_eq!(
            f.svg.matches("class=\"placement pareto\"").count(),
            front.len()
        );
        assert_eq!(f.svg.matches("class=\"front-label\"").count(), front.len());
        for label in &front {
            assert!(
                f.svg.contains(&format!(">{label}</text>")),
                "{name}: {label}"
            );
            assert!(f.svg.contains(&format!(
                "class=\"placement pareto\" data-placement=\"{label}\""
            )));
        }
        assert!(f.svg.contains(&format!(
            "{}; lower is better",
            figures::criterion_measure(name)
        )));
        assert!(f.svg.contains("hac_liu") || f.svg.contains("Hac &amp; Liu"));
        assert!(f.svg.contains("higher is better"));
    }

    // The page: the ratio is J_best / J, the trade-offs have their section.
    let page = html::report(&study, &results, &sim, &figs);
    assert!(page.contains("<th>J_best / J</th>"));
    assert!(page.contains(&format!("<td class=\"num\">{:.2}</td>", j(3) / j(1))));
    let trade = page.split("<h2>Trade-offs</h2>").nth(1).unwrap();
    let trade = trade.split("<h2>").next().unwrap();
    for name in ["sum_abs_displacement", "control_effort"] {
        assert!(trade.contains(&format!("id=\"figures/pareto-{name}.svg\"")));
    }
    assert_eq!(page.matches("<figure").count(), figs.len());
}

#[test]
fn the_pareto_front_is_joined_in_order_of_j() {
    // Two actuators of five on a four-mass chain, J against the peak input:
    // damping more costs more input, so several placements trade one for the other.
    let mut v = four_masses_two_actuators();
    v["criteria"] = serde_json::json!(["peak_input"]);
    let study = Study::from_json(&v.to_string()).unwrap();
    let results = study.run(None).unwrap();
    let f = figures::pareto_figure(&results, "peak_input")
        .unwrap()
        .unwrap();
    let mut front: Vec<(f64, f64)> = results
        .evaluated
        .iter()
        .filter(|e| e.pareto)
        .map(|e| (e.cost.unwrap(), e.criteria["peak_input"].unwrap()))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(front.len() >= 2, "{front:?}");
    // With one extra criterion the front is a staircase: J up, peak input down.
    assert!(front.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 < w[0].1));
    let line = f
        .svg
        .lines()
        .find(|l| l.starts_with("<polyline class=\"front\""))
        .unwrap();
    let points: Vec<(f64, f64)> = line
        .split("points=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect();
    assert_eq!(points.len(), front.len());
    // Left to right in J; the peak input falls, so the line runs down the page (y px grows).
    assert!(points
        .windows(2)
        .all(|w| w[1].0 >= w[0].0 && w[1].1 >= w[0].1));
    assert_eq!(
        f.svg.matches("class=\"placement").count(),
        results
            .evaluated
            .iter()
            .filter(|e| e.cost.is_some())
            .count()
    );
}

#[test]
fn a_modal_models_csv_names_its_coordinates_and_adds_the_displacements() {
    let study = cantilever("cantilever-one-patch.json", None);
    let results = study.run(None).unwrap();
    let sim = simulate(&study, &results, 2).unwrap();
    assert!(sim.modal);
    let (r, modes, outputs) = (&sim.responses[0], sim.dof, sim.labels.len());
    assert!(outputs > 0 && sim.labels[0].starts_with("w(node "));
    let text = csv::trajectory_csv(&sim, r);
    let open = csv::open_loop_csv(&sim, &r.uncontrolled);
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let open_head: Vec<&str> = open.lines().next().unwrap().split(',').collect();
    assert_eq!(head.len(), 1 + 2 * modes + 1 + outputs);
    assert_eq!(open_head.len(), 1 + 2 * modes + outputs);
    assert_eq!((head[1], head[1 + modes]), ("eta1", "etadot1"));
    assert_eq!(head[1 + 2 * modes], "u1");
    assert_eq!(head[2 + 2 * modes], sim.labels[0]);
    assert_eq!(open_head[1], "eta1_open");
    assert_eq!(open_head[1 + 2 * modes], format!("{}_open", sim.labels[0]));
    // The displacement columns are C·x of the same row, to the precision
    // of the column's peak.
    let k = 25;
    for (csv_text, run, first) in [
        (&text, &r.controlled, 2 + 2 * modes),
        (&open, &r.uncontrolled, 1 + 2 * modes),
    ] {
        let row: Vec<f64> = csv_text
            .lines()
            .nth(1 + k)
            .unwrap()
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect();
        for i in 0..outputs {
            let w = |k| quell_report::output_at(&sim.displacement, run, i, k);
            let peak = (0..sim.samples).fold(0.0f64, |m, k| m.max(w(k).abs()));
            assert!((row[first + i] - w(k)).abs() <= 5e-10 * peak, "output {i}");
        }
    }
}

/// The robust spread figure of a small robust study: one row per feasible
/// placement, its nominal circle where its nominal J is (the circles' x
/// are one affine map of `robust.nominal`), a legend, and the figure in
/// the report's robustness section.
#[test]
fn the_robust_spread_figure_places_each_placement_at_its_j() {
    let study = cantilever_edited("cantilever-robust-2-of-40.json", |v| {
        v["actuators"]["candidates"] = serde_json::json!([1, 2, 3, 10, 20, 40]);
        v["uncertainty"]["samples"] = serde_json::json!(6);
        v["simulation"]["horizon"] = serde_json::json!(0.05);
    });
    let (results, sim, figs) = run_with_figures(&study, 2);
    let f = figure(&figs, quell_report::spread::FILE);
    let nominal: Vec<(f64, f64)> = f
        .svg
        .lines()
        .filter(|l| l.contains("<circle") && l.to_lowercase().contains("#dd6600"))
        .map(|l| {
            (
                svg_attr(l, "cx").parse().unwrap(),
                svg_attr(l, "cy").parse().unwrap(),
            )
        })
        .collect();
    let feasible: Vec<_> = results
        .evaluated
        .iter()
        .filter(|e| e.cost.is_some())
        .collect();
    assert_eq!(nominal.len(), feasible.len(), "{}", f.svg);
    // Best (as ranked) at the top: sorted by y, the rows are in rank order.
    let mut ranked = feasible.clone();
    ranked.sort_by(|a, b| results.by_rank(a, b));
    let by_y = {
        let mut rows = nominal.clone();
        rows.sort_by(|a, b| a.1.total_cmp(&b.1));
        rows
    };
    let j: Vec<f64> = ranked.iter().map(|e| e.robust.unwrap().nominal).collect();
    // x = x0 + s·J for every row: fit on the first and last, check the rest.
    let (x_a, x_b) = (by_y[0].0, by_y[by_y.len() - 1].0);
    let (j_a, j_b) = (j[0], j[j.len() - 1]);
    let s = (x_b - x_a) / (j_b - j_a);
    for (row, jr) in by_y.iter().zip(&j) {
        assert!(
            (x_a + s * (jr - j_a) - row.0).abs() < 1.0,
            "circle at x = {} for J = {jr}",
            row.0
        );
    }
    assert!(f.caption.contains("robustly best"));
    for mark in [
        "nominal J (circle)",
        "mean (bar)",
        "90 % quantile (triangle)",
        "worst (square)",
    ] {
        assert!(
            f.caption.contains(mark),
            "the caption does not explain {mark}"
        );
    }
    let page = html::report(&study, &results, &sim, &figs);
    let section = &page[page.find("<h2>Robustness").unwrap()..];
    assert!(section.contains("id=\"figures/robust-spread.svg\""));
}
