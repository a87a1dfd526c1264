//! Every config in docs/examples runs through the study and gives sane
//! results, and its report can be drawn.

// Test helpers may panic: clippy.toml allows it in #[test] functions only.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use quell_study::Study;

fn examples() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
}

#[test]
fn the_paper_example_is_the_embedded_config() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/examples");
    let shipped = std::fs::read_to_string(dir.join("paper.json")).unwrap();
    assert_eq!(shipped, quell_study::PAPER_CONFIG);
}

#[test]
fn every_example_runs_and_is_sane() {
    let files = examples();
    assert!(files.len() >= 3, "{files:?}");
    let mut two_actuators = false;
    for file in files {
        let name = file.display().to_string();
        let study = Study::from_file(&file).unwrap_or_else(|e| panic!("{name}: {e}"));
        let started = std::time::Instant::now();
        let results = study.run(None).unwrap_or_else(|e| panic!("{name}: {e}"));
        let elapsed = started.elapsed();
        let n = study.model().coordinates();
        let count = study.config().actuators.count;
        two_actuators |= count == 2;

        let best = results
            .best
            .as_ref()
            .unwrap_or_else(|| panic!("{name}: no feasible placement"));
        let entry = results
            .evaluated
            .iter()
            .find(|e| e.locations == best.locations)
            .unwrap_or_else(|| panic!("{name}: best was not evaluated"));
        assert_eq!(
            entry.cost,
            Some(best.cost),
            "{name}: best is feasible, same J"
        );
        let min = results
            .evaluated
            .iter()
            .filter_map(|e| e.cost)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(best.cost, min, "{name}: best has the least J");
        assert!(best.cost.is_finite() && best.cost > 0.0, "{name}");
        for e in &results.evaluated {
            assert_eq!(e.locations.len(), count, "{name}");
            if let Some(k) = &e.gain {
                assert_eq!(k.len(), count, "{name}: K has count rows");
                assert!(
                    k.iter().all(|row| row.len() == 2 * n),
                    "{name}: K has 2n columns"
                );
                let rho = e.spectral_radius.unwrap();
                assert!(rho < 1.0, "{name}: closed loop stable, ρ = {rho}");
            }
        }

        // The report draws for every example (n masses, one or two actuators).
        let sim = quell_report::simulate(&study, &results, quell_report::SHOWN_PLACEMENTS).unwrap();
        assert!(!sim.responses.is_empty(), "{name}");
        assert_eq!(
            sim.responses[0].locations, best.locations,
            "{name}: best first"
        );
        let figures = quell_report::figures::all(&sim, &results).unwrap();
        let responses = figures
            .iter()
            .filter(|f| f.file.starts_with("figures/response-"))
            .count();
        assert_eq!(
            responses,
            sim.responses.len() * sim.shown_outputs.len(),
            "{name}"
        );
        // Mode shapes always; a beam's or plate's drawing and a modal model's input map.
        let drawn = study.model().beam.is_some() || study.model().plate.is_some();
        let structure = 1 + usize::from(drawn) + usize::from(study.model().modal);
        let pareto = figures
            .iter()
            .filter(|f| f.file.starts_with("figures/pareto-"))
            .count();
        // The robust spread is drawn exactly when the study is robust.
        let spread = usize::from(results.config.robust.is_some());
        assert_eq!(
            figures
                .iter()
                .filter(|f| f.file == "figures/robust-spread.svg")
                .count(),
            spread,
            "{name}"
        );
        assert_eq!(
            figures.len(),
            1 + usize::from(!results.search.history.is_empty())
                + responses
                + structure
                + pareto
                + spread,
            "{name}"
        );
        let html = quell_report::html::report(&study, &results, &sim, &figures);
        // Every figure once, and no other inline drawing.
        assert_eq!(html.matches("<svg").count(), figures.len(), "{name}");
        if results.config.validation.is_some() {
            assert!(html.contains("Spillover"), "{name}");
            for e in results.evaluated.iter().filter(|e| e.cost.is_some()) {
                let v = e.validation.unwrap();
                assert!(v.stable && e.cost == v.cost, "{name}: {:?}", e.locations);
                assert!(e.filter_gain.is_some() == results.config.estimator.is_some());
            }
        }
        if results.config.robust.is_some() {
            // The example is chosen so: the nominally best is not the robustly best.
            let nominal_best = results
                .evaluated
                .iter()
                .filter_map(|e| e.robust.map(|r| (r.nominal, &e.locations)))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap();
            assert_ne!(nominal_best.1, &best.locations, "{name}");
            assert!(html.contains("They differ"), "{name}");
            assert_eq!(results.uncertainty.as_ref().unwrap().drawn.len(), 32);
        }
        eprintln!(
            "{name}: {} placements in {elapsed:?}",
            results.evaluated.len()
        );
    }
    assert!(two_actuators, "an example places two actuators");
}
