//! Several criteria per study: the ranking criterion's sense, extra
//! criteria from one simulation, the input limit and the Pareto front, on
//! the paper's plant (values against tests/fixtures/criteria.json's SciPy
//! numbers are checked in tests/reference_criteria.rs).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell::study::{Study, StudyResults, PAPER_CONFIG};
use serde_json::json;

fn paper_with(edit: impl Fn(&mut serde_json::Value)) -> Result<StudyResults, String> {
    let mut v: serde_json::Value = serde_json::from_str(PAPER_CONFIG).unwrap();
    edit(&mut v);
    let study = Study::from_json(&v.to_string()).map_err(|e| e.to_string())?;
    study.run(None).map_err(|e| e.to_string())
}

const EXTRA: [&str; 4] = [
    "sum_abs_displacement",
    "peak_input",
    "control_effort",
    "open_loop_h2",
];

#[test]
fn a_maximised_criterion_ranks_the_other_way() {
    let r = paper_with(|v| v["criterion"] = json!("hac_liu")).unwrap();
    assert_eq!(
        (r.criterion.as_str(), r.sense.as_str()),
        ("hac_liu", "maximise")
    );
    let best = r.best.as_ref().unwrap();
    let max = r
        .evaluated
        .iter()
        .filter_map(|e| e.cost)
        .fold(f64::MIN, f64::max);
    assert_eq!(best.cost, max, "best is the largest hac_liu");
    assert_eq!(best.locations, vec![3]);
    // cost is J as defined, positive, never negated.
    assert!(r.evaluated.iter().all(|e| e.cost.unwrap() > 0.0));
    // The table's ratio column is J_best / J ≥ 1.
    for e in &r.evaluated {
        let ratio: f64 = r.ratio(e.cost.unwrap(), best.cost).parse().unwrap();
        assert!(ratio >= 1.0, "{ratio}");
    }
    assert!(r.table(30).to_markdown().contains("| 3 (best) |"));
    // The minimised criterion on the same plant: sense recorded too.
    let r = paper_with(|_| {}).unwrap();
    assert_eq!(r.sense.as_str(), "minimise");
}

#[test]
fn extra_criteria_and_the_pareto_front() {
    let r = paper_with(|v| v["criteria"] = json!(EXTRA)).unwrap();
    let senses = |name: &str| quell::criterion::by_name(name).unwrap().sense();
    // The ranking criterion's value is the same as its extra entry.
    for e in &r.evaluated {
        assert_eq!(e.criteria.len(), EXTRA.len());
        assert_eq!(e.criteria["sum_abs_displacement"], e.cost);
    }
    // pareto by brute force over every criterion in its sense.
    let lower_is_better = |name: &str, v: f64| {
        if senses(name) == quell::criterion::Sense::Maximise {
            -v
        } else {
            v
        }
    };
    let point = |e: &quell::study::results::EvaluatedPlacement| -> Vec<f64> {
        EXTRA
            .iter()
            .map(|n| lower_is_better(n, e.criteria[*n].unwrap()))
            .collect()
    };
    for e in &r.evaluated {
        let p = point(e);
        let dominated = r.evaluated.iter().any(|o| {
            let q = point(o);
            q.iter().zip(&p).all(|(a, b)| a <= b) && q.iter().zip(&p).any(|(a, b)| a < b)
        });
        assert_eq!(e.pareto, !dominated, "{:?}", e.locations);
    }
    // Location 3 is best on J, control effort and H2: on the front.
    assert!(r.evaluated.iter().any(|e| e.locations == [3] && e.pareto));
    // Without extra criteria there is no front.
    let plain = paper_with(|_| {}).unwrap();
    assert!(plain
        .evaluated
        .iter()
        .all(|e| !e.pareto && e.criteria.is_empty()));
}

#[test]
fn the_input_limit_makes_placements_infeasible_and_the_search_goes_on() {
    // Peak |u| of the paper's placements: 0.1669, 0.1365, 0.1447 N (SciPy, criteria.json).
    let r = paper_with(|v| v["control"]["max_input"] = json!(0.15)).unwrap();
    let one = r.evaluated.iter().find(|e| e.locations == [1]).unwrap();
    assert_eq!(one.cost, None);
    let msg = one.error.as_deref().unwrap();
    assert!(
        msg.contains("peak input 0.2 N exceeds max_input 0.15 N"),
        "{msg}"
    );
    assert_eq!(r.best.as_ref().unwrap().locations, vec![3]);
    let r = paper_with(|v| v["control"]["max_input"] = json!(0.1)).unwrap();
    assert!(r.best.is_none());
    assert!(r.require_feasible().is_err());
}

#[test]
fn bad_criteria_settings_name_their_path() {
    let e = paper_with(|v| v["criteria"] = json!(["peak_input", "peak_input"])).unwrap_err();
    assert!(
        e.starts_with("criteria[1]: criterion `peak_input` is listed twice"),
        "{e}"
    );
    let e = paper_with(|v| v["criteria"] = json!(["peak"])).unwrap_err();
    assert!(
        e.starts_with("criteria[0]:") && e.contains("hac_liu"),
        "{e}"
    );
    let e = paper_with(|v| v["criterion"] = json!("nope")).unwrap_err();
    assert!(e.contains("known:") && e.contains("open_loop_h2"), "{e}");
    for bad in [json!(0), json!(-3.0), json!("high")] {
        let e = paper_with(|v| v["control"]["max_input"] = bad.clone()).unwrap_err();
        assert!(e.starts_with("control.max_input:"), "{e}");
    }
}

/// A GA on `hac_liu` (maximised) over 2 of the five-mass chain's 6 elements
/// (15 placements) with `fitness_limit`, which is J's: "stop once the best
/// J is at least this".
fn hac_liu_ga(fitness_limit: f64) -> StudyResults {
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../docs/examples/five-mass-chain.json")).unwrap();
    v["criterion"] = json!("hac_liu");
    v["actuators"]["count"] = json!(2);
    v["search"] = json!({"strategy": "ga", "seed": 5, "population": 6, "generations": 30,
                         "fitness_limit": fitness_limit});
    Study::from_json(&v.to_string()).unwrap().run(None).unwrap()
}

#[test]
fn the_ga_fitness_limit_of_a_maximised_criterion_is_js() {
    // Every placement's J, from an exhaustive run of the same study.
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../docs/examples/five-mass-chain.json")).unwrap();
    v["criterion"] = json!("hac_liu");
    v["actuators"]["count"] = json!(2);
    let all = Study::from_json(&v.to_string()).unwrap().run(None).unwrap();
    let mut j: Vec<f64> = all.evaluated.iter().filter_map(|e| e.cost).collect();
    j.sort_by(|a, b| b.total_cmp(a));
    assert_eq!(j.len(), 15);
    // A limit no placement reaches never stops the GA (compared unflipped
    // with −J, every J > 0 "reached" it at generation 0).
    let never = hac_liu_ga(2.0 * j[0]);
    assert_ne!(never.search.termination, "fitness_limit");
    // A limit the third best reaches stops it with a best J at least as good.
    let reached = hac_liu_ga(j[2]);
    assert_eq!(reached.search.termination, "fitness_limit");
    assert!(reached.best.unwrap().cost >= j[2]);
}
