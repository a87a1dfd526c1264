//! `{"strategy": "branch_and_bound"}` against exhaustive search on chains,
//! cantilevers and an FE model: the same optimum, proved, with fewer Riccati
//! solves; the certificate of every strategy (`search.certificate`) true;
//! budget-cut runs, shards merged, a plug-in monotone criterion, and the
//! refusal of a criterion that is not monotone.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell::criterion::{Criterion, Design};
use quell::search::Shard;
use quell::study::{Study, StudyResults};
use serde_json::{json, Value};

/// The targets' cantilever ([`quell_test_support::cantilever_config`]) with x(0) = `initial`.
fn cantilever(elements: usize, count: usize, criterion: &str, initial: Value) -> Value {
    let mut c = quell_test_support::cantilever_config(elements, count, criterion);
    c["simulation"]["initial_state"] = initial;
    c
}

fn mode1() -> Value {
    json!({"mode": 1, "peak_displacement": 1e-3})
}

/// A chain of `masses` masses between walls, varied springs and dampers:
/// physical coordinates, no modal bound.
fn chain(masses: usize, count: usize, criterion: &str) -> Value {
    let m: Vec<f64> = (0..masses).map(|i| 1.0 + 0.3 * (i % 3) as f64).collect();
    let k: Vec<f64> = (0..=masses)
        .map(|i| 100.0 + 40.0 * (i % 4) as f64)
        .collect();
    let c: Vec<f64> = (0..=masses).map(|i| 0.5 + 0.2 * (i % 2) as f64).collect();
    let mut x0 = vec![0.0; 2 * masses];
    x0[0] = 1e-3;
    x0[masses / 2] = -5e-4;
    json!({
        "plant": {"chain": {"masses": m, "stiffness": k, "damping": c}},
        "actuators": {"candidates": "all", "count": count},
        "control": {"dt": 1e-3, "q": 1.0, "r": 0.01},
        "simulation": {"horizon": 0.05, "initial_state": x0},
        "criterion": criterion,
        "search": {"strategy": "exhaustive"}
    })
}

fn with_search(mut config: Value, search: Value) -> Value {
    config["search"] = search;
    config
}

fn run(config: &Value) -> StudyResults {
    Study::from_json(&config.to_string())
        .unwrap()
        .run(None)
        .unwrap()
}

/// Branch and bound against exhaustive search: the same best J (the same
/// placement unless tied), proved, and fewer solves in all.
fn agrees(config: &Value, kind: &str) -> (StudyResults, StudyResults) {
    let ex = run(config);
    let bb = run(&with_search(
        config.clone(),
        json!({"strategy": "branch_and_bound"}),
    ));
    let (e, b) = (ex.best.clone().unwrap(), bb.best.clone().unwrap());
    assert!(
        (b.cost - e.cost).abs() <= 1e-9 * e.cost.abs(),
        "{}: branch and bound {b:?}, exhaustive {e:?}",
        ex.criterion
    );
    let c = bb.search.certificate.clone().unwrap();
    assert!(c.proved_optimal, "{c:?}");
    assert_eq!(c.kind, kind);
    assert_eq!(c.gap, Some(0.0));
    let ce = ex.search.certificate.clone().unwrap();
    assert!(ce.proved_optimal && ce.kind == "exhaustive" && ce.gap == Some(0.0));
    let solves = bb.search.unique_evaluations + bb.search.bound_evaluations;
    eprintln!(
        "{} ({kind}): {} exact + {} bound solves, exhaustive {}",
        ex.criterion,
        bb.search.unique_evaluations,
        bb.search.bound_evaluations,
        ex.search.unique_evaluations
    );
    // At most exhaustive's solves plus the one first bound taken on credit.
    assert!(
        solves <= ex.search.unique_evaluations + 1,
        "{}: {solves} solves against exhaustive's {}",
        ex.criterion,
        ex.search.unique_evaluations
    );
    (ex, bb)
}

#[test]
fn cantilever_quadratic_costs_are_proved_by_the_modal_bound() {
    // 3 of 16 (560 placements) and 2 of 24 (276).
    for (elements, count) in [(16, 3), (24, 2)] {
        let (ex, bb) = agrees(
            &cantilever(elements, count, "quadratic_cost", mode1()),
            "modal",
        );
        let solves = bb.search.unique_evaluations + bb.search.bound_evaluations;
        assert!(
            solves * 10 <= ex.search.unique_evaluations,
            "mode-1 x0: {solves} solves of {}",
            ex.search.unique_evaluations
        );
        let (ex, bb) = agrees(
            &cantilever(elements, count, "expected_quadratic_cost", mode1()),
            "modal",
        );
        let solves = bb.search.unique_evaluations + bb.search.bound_evaluations;
        assert!(
            solves * 10 <= ex.search.unique_evaluations,
            "tr P: {solves}"
        );
    }
    // x(0) on several modes (the static deflection): the R-splitting bound.
    let deflected = json!({"static_load": {"node": 16, "force": 0.05}});
    agrees(&cantilever(16, 2, "quadratic_cost", deflected), "modal");
}

/// The first target on its own cantilever, 3 of 40 (9 880 placements): the
/// exhaustive optimum, proved, with at most 1 % of exhaustive's solves.
#[test]
fn three_of_forty_with_one_percent_of_the_solves() {
    for criterion in ["quadratic_cost", "expected_quadratic_cost"] {
        let (ex, bb) = agrees(&cantilever(40, 3, criterion, mode1()), "modal");
        let solves = bb.search.unique_evaluations + bb.search.bound_evaluations;
        assert_eq!(ex.search.unique_evaluations, 9880);
        assert!(solves * 100 <= 9880, "{criterion}: {solves} solves");
    }
}

/// The second target, 4 of 80 (1 581 580 placements): proved with at most
/// 1 000 Riccati solves (its exhaustive optimum is in docs/performance.md).
#[test]
fn four_of_eighty_with_at_most_a_thousand_solves() {
    for criterion in ["quadratic_cost", "expected_quadratic_cost"] {
        let config = with_search(
            cantilever(80, 4, criterion, mode1()),
            json!({"strategy": "branch_and_bound"}),
        );
        let r = run(&config);
        assert_eq!(r.search.space_size, Some(1_581_580));
        let c = r.search.certificate.unwrap();
        assert!(c.proved_optimal && c.kind == "modal", "{c:?}");
        let solves = r.search.unique_evaluations + r.search.bound_evaluations;
        eprintln!(
            "4 of 80, {criterion}: {} exact + {} bound solves ({} single-mode), best {:?}",
            r.search.unique_evaluations, r.search.bound_evaluations, c.single_mode_solves, r.best
        );
        assert!(solves <= 1000, "{criterion}: {solves} solves");
    }
}

#[test]
fn chains_are_proved_by_the_monotone_bound() {
    for (masses, count) in [(7, 2), (9, 3)] {
        let (_, bb) = agrees(&chain(masses, count, "expected_quadratic_cost"), "monotone");
        assert!(bb.search.bound_evaluations > 0);
        agrees(&chain(masses, count, "quadratic_cost"), "monotone");
    }
}

#[test]
fn maximised_gramian_criteria_are_proved() {
    let (_, bb) = agrees(&cantilever(12, 2, "hac_liu", mode1()), "monotone");
    // The certificate's bound is an upper bound when maximised: here the optimum.
    let c = bb.search.certificate.unwrap();
    assert_eq!(c.bound, Some(bb.best.unwrap().cost));
    agrees(&chain(6, 2, "open_loop_h2"), "monotone");
}

#[test]
fn an_fe_model_is_proved() {
    let text = std::fs::read_to_string("docs/examples/membrane-fe-model.json").unwrap();
    let mut config: Value = serde_json::from_str(&text).unwrap();
    config["criterion"] = json!("expected_quadratic_cost");
    config["actuators"]["count"] = json!(2);
    let dir = std::path::Path::new("docs/examples");
    let study = |c: &Value| {
        Study::in_folder(quell::study::config::parse(&c.to_string()).unwrap(), dir).unwrap()
    };
    let ex = study(&config).run(None).unwrap();
    let bb = study(&with_search(
        config,
        json!({"strategy": "branch_and_bound"}),
    ))
    .run(None)
    .unwrap();
    let (e, b) = (ex.best.unwrap(), bb.best.unwrap());
    assert!((b.cost - e.cost).abs() <= 1e-9 * e.cost, "{b:?} vs {e:?}");
    let c = bb.search.certificate.unwrap();
    assert!(c.proved_optimal && c.kind == "modal", "{c:?}");
    eprintln!(
        "membrane 2 of 8: {} exact + {} bound solves, exhaustive {}",
        bb.search.unique_evaluations, bb.search.bound_evaluations, ex.search.unique_evaluations
    );
    assert!(bb.search.unique_evaluations <= ex.search.unique_evaluations);
}

/// tr P / 2: monotone (it is half of a monotone one), written outside quell,
/// with no modal bound of its own: the monotone bound.
struct HalfTrace;

impl Criterion for HalfTrace {
    fn name(&self) -> &str {
        "half_trace"
    }
    fn evaluate(&self, d: &Design<'_>) -> quell::criterion::Result<f64> {
        Ok((0..d.riccati.nrows())
            .map(|i| d.riccati[(i, i)])
            .sum::<f64>()
            / 2.0)
    }
    fn monotone(&self) -> bool {
        true
    }
}

#[test]
fn a_plug_in_monotone_criterion_is_proved() {
    let config = cantilever(10, 2, "expected_quadratic_cost", mode1());
    let ex = run(&config);
    let bb =
        Study::from_json(&with_search(config, json!({"strategy": "branch_and_bound"})).to_string())
            .unwrap()
            .with_criterion(Box::new(HalfTrace))
            .run(None)
            .unwrap();
    let b = bb.best.unwrap();
    assert!((2.0 * b.cost - ex.best.unwrap().cost).abs() <= 1e-9 * b.cost);
    let c = bb.search.certificate.unwrap();
    assert!(c.proved_optimal && c.kind == "monotone");
}

#[test]
fn a_criterion_that_is_not_monotone_is_refused() {
    for criterion in [
        "sum_abs_displacement",
        "control_effort",
        "peak_input",
        "sum_squared_displacement",
    ] {
        let config = with_search(
            chain(4, 2, criterion),
            json!({"strategy": "branch_and_bound"}),
        );
        let err = Study::from_json(&config.to_string()).err().unwrap();
        assert_eq!(err.path, "search.strategy");
        assert!(err.message.contains(criterion), "{err}");
    }
    // A plug-in replacing a monotone criterion is refused when the search runs.
    struct NotMonotone;
    impl Criterion for NotMonotone {
        fn name(&self) -> &str {
            "not_monotone"
        }
        fn evaluate(&self, _: &Design<'_>) -> quell::criterion::Result<f64> {
            Ok(1.0)
        }
    }
    let config = with_search(
        chain(4, 2, "quadratic_cost"),
        json!({"strategy": "branch_and_bound"}),
    );
    let study = Study::from_json(&config.to_string())
        .unwrap()
        .with_criterion(Box::new(NotMonotone));
    let err = study.run(None).unwrap_err();
    assert!(
        matches!(err, quell::study::StudyError::Config(ref e) if e.path == "search.strategy"),
        "{err}"
    );
    // Without a bound there is no certificate, never a made-up one.
    let r = run(&with_search(
        chain(4, 2, "sum_abs_displacement"),
        json!({"strategy": "greedy"}),
    ));
    assert!(r.search.certificate.is_none());
}

#[test]
fn every_strategy_gets_a_true_certificate() {
    let config = cantilever(16, 3, "expected_quadratic_cost", mode1());
    let optimum = run(&config).best.unwrap().cost;
    for search in [
        json!({"strategy": "greedy"}),
        json!({"strategy": "random", "seed": 3, "samples": 20}),
        json!({"strategy": "ga", "seed": 1, "population": 6, "generations": 3}),
        // Budget-limited: not proved, the bound still true.
        json!({"strategy": "branch_and_bound", "max_evaluations": 2}),
    ] {
        let r = run(&with_search(config.clone(), search.clone()));
        let best = r.best.unwrap().cost;
        let c = r.search.certificate.unwrap();
        let bound = c.bound.unwrap();
        assert!(
            bound <= optimum * (1.0 + 1e-12),
            "{search}: bound {bound} above the optimum {optimum}"
        );
        let gap = c.gap.unwrap();
        assert!(
            ((best - bound) / best - gap).abs() <= 1e-12,
            "{search}: {c:?}"
        );
        if c.proved_optimal {
            assert!(
                (best - optimum).abs() <= 1e-9 * optimum,
                "{search}: proved {best}, optimum {optimum}"
            );
        } else {
            assert!(gap > 0.0);
        }
        assert_eq!(c.kind, "modal");
    }
}

#[test]
fn shards_merged_are_one_run() {
    for config in [
        cantilever(12, 2, "quadratic_cost", mode1()),
        chain(7, 2, "expected_quadratic_cost"),
    ] {
        let config = with_search(config, json!({"strategy": "branch_and_bound"}));
        let study = Study::from_json(&config.to_string()).unwrap();
        let one = study.run(None).unwrap();
        let parts: Vec<StudyResults> = (0..3)
            .map(|i| study.run_shard(Shard::new(i, 3).unwrap(), None).unwrap())
            .collect();
        for p in &parts {
            assert!(p.search.certificate.as_ref().unwrap().proved_optimal);
        }
        let merged = study.merge(parts).unwrap();
        assert_eq!(merged.best, one.best);
        let c = merged.search.certificate.unwrap();
        assert!(c.proved_optimal && c.gap == Some(0.0));
        assert_eq!(c.bound, Some(one.best.unwrap().cost));
    }
}
