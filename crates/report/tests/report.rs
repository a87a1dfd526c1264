//! The report of the paper's study and of a two-actuator study, end to end
//! through a staging folder.

// Test helpers may panic: clippy.toml allows it in #[test] functions only.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell_report::{csv, figures, html, simulate, SHOWN_PLACEMENTS};
use quell_study::output::Staging;
use quell_study::Study;

fn paper() -> Study {
    Study::from_json(quell_study::PAPER_CONFIG).unwrap()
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

    let text = csv::trajectory_csv(&sim, r);
    let row: Vec<f64> = text
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert_eq!(row[0], 1e-3);
    assert_eq!(row[1], r.controlled.states[(1, 0)]);
    assert_eq!(row[5], r.controlled.forces[(1, 0)]);
    assert_eq!(row[6], r.uncontrolled.states[(1, 0)]);
}

#[test]
fn figures_are_decimated_labelled_svg() {
    let study = paper();
    let results = study.run(None).unwrap();
    let sim = simulate(&study, &results, SHOWN_PLACEMENTS).unwrap();
    let figs = figures::all(&sim, &results).unwrap();
    let files: Vec<&str> = figs.iter().map(|f| f.file.as_str()).collect();
    assert_eq!(files[0], "figures/cost.svg");
    assert!(files.contains(&"figures/response-3-m1.svg"));
    assert!(files.contains(&"figures/response-2-m2.svg"));
    assert_eq!(figs.len(), 1 + 3 * 2);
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

#[test]
fn two_actuators_with_ga_write_everything() {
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
    v["search"] = serde_json::json!({"strategy": "ga", "seed": 2, "population": 6, "generations": 5, "elite": 1});
    let study = Study::from_json(&v.to_string()).unwrap();
    let results = study.run(None).unwrap();
    assert!(!results.search.history.is_empty());
    let sim = simulate(&study, &results, 3).unwrap();
    assert_eq!(sim.responses.len(), 3);
    assert_eq!(sim.responses[0].controlled.forces.ncols(), 2);
    let figs = figures::all(&sim, &results).unwrap();
    assert!(figs.iter().any(|f| f.file == "figures/convergence.svg"));
    assert_eq!(figs.len(), 2 + 3 * 4);
    let label = &sim.responses[0].label;
    assert!(label.contains('+'));

    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let staging = Staging::new(&out).unwrap();
    let written = csv::write(&staging, &sim).unwrap();
    figures::write(&staging, &figs).unwrap();
    staging
        .write("report.html", html::report(&study, &results, &sim, &figs))
        .unwrap();
    staging.commit().unwrap();
    assert_eq!(written[0], format!("trajectories/{label}.csv"));
    let text = std::fs::read_to_string(out.join(&written[0])).unwrap();
    assert!(text.starts_with(&format!("{}\n", csv::header(4, 2))));
    assert_eq!(text.lines().count(), 1 + 400);
    assert!(out
        .join(format!("figures/response-{label}-m4.svg"))
        .is_file());
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("GA convergence") && page.contains("seed"));
}
