//! `actuators.candidates`: a list of locations, `"all"`, a range
//! `{"from": a, "to": b}`, or a list mixing locations and ranges.
//!
//! * each form resolves to its locations, in the written order
//!   (`Validated::candidates`), and results.json echoes the form written;
//! * a study over `"all"` or a range evaluates what the explicit list does;
//! * every mistake names its JSON path and the rule.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // integration tests fail by panicking

use quell_study::Study;
use serde_json::{json, Value};

/// A chain of 8 masses: 9 locations (its springs).
fn chain(candidates: Value, count: usize) -> Value {
    json!({
        "plant": {"chain": {
            "masses": [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
            "stiffness": [100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0, 100.0],
            "damping": [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
        }},
        "actuators": {"candidates": candidates, "count": count},
        "control": {"dt": 0.01, "q": 1.0, "r": 1.0},
        "simulation": {"horizon": 2.0, "initial_state": {"mode": 1, "peak_displacement": 0.001}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
}

fn study(candidates: Value) -> Study {
    Study::from_json(&chain(candidates, 1).to_string()).unwrap()
}

fn error(candidates: Value, count: usize) -> String {
    match Study::from_json(&chain(candidates, count).to_string()) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn each_form_names_its_locations_in_order() {
    let cases = [
        (json!([3, 1, 2]), vec![3, 1, 2]),
        (json!("all"), (1..=9).collect()),
        (json!({"from": 3, "to": 6}), vec![3, 4, 5, 6]),
        (json!({"from": 9, "to": 9}), vec![9]),
        (json!([8, {"from": 2, "to": 4}, 1]), vec![8, 2, 3, 4, 1]),
        (
            json!([{"from": 5, "to": 9}, {"from": 1, "to": 4}]),
            (5..=9).chain(1..=4).collect(),
        ),
    ];
    for (written, locations) in cases {
        let s = study(written.clone());
        assert_eq!(s.validated().candidates, locations, "{written}");
        assert_eq!(s.space().candidates(), locations.len(), "{written}");
        // The config keeps the form written, and reads back as itself.
        let echoed = serde_json::to_value(s.config()).unwrap();
        assert_eq!(echoed["actuators"]["candidates"], written);
        let again = quell_study::config::parse(&echoed.to_string()).unwrap();
        assert_eq!(&again, s.config());
    }
}

#[test]
fn all_and_ranges_search_what_the_list_does() {
    let listed = study(json!([1, 2, 3, 4, 5, 6, 7, 8, 9])).run(None).unwrap();
    for written in [
        json!("all"),
        json!({"from": 1, "to": 9}),
        json!([{"from": 1, "to": 4}, 5, {"from": 6, "to": 9}]),
    ] {
        let s = study(written.clone());
        let results = s.run(None).unwrap();
        assert_eq!(results.evaluated, listed.evaluated, "{written}");
        assert_eq!(results.best, listed.best, "{written}");
        assert_eq!(
            results.config.actuators.candidates,
            s.config().actuators.candidates
        );
    }
    // A subset: placements only of its locations, two actuators among four.
    let text = chain(json!([9, {"from": 2, "to": 4}]), 2).to_string();
    let results = Study::from_json(&text).unwrap().run(None).unwrap();
    let mut placements: Vec<Vec<usize>> = results
        .evaluated
        .iter()
        .map(|e| e.locations.clone())
        .collect();
    placements.sort();
    let expected = [[2, 3], [2, 4], [2, 9], [3, 4], [3, 9], [4, 9]];
    assert_eq!(placements, expected.map(|p| p.to_vec()));
}

#[test]
fn mistakes_name_the_path_and_the_rule() {
    let cases = [
        (
            json!({"from": 3, "to": 2}),
            1,
            "actuators.candidates.to: must be ≥ from (3), got 2",
        ),
        (
            json!({"from": 0, "to": 2}),
            1,
            "actuators.candidates.from: locations are numbered from 1, got 0",
        ),
        (
            json!({"from": 1, "to": 40}),
            1,
            "actuators.candidates.to: a location must be in 1 … 9 for this plant, got 40",
        ),
        (
            json!({"from": 1, "to": u64::MAX}),
            1,
            "actuators.candidates.to: a location must be in 1 … 9 for this plant, got 18446744073709551615",
        ),
        (
            json!([1, {"from": 5, "to": 9}, 7]),
            1,
            "actuators.candidates[2]: location 7 is listed twice (also in actuators.candidates[1])",
        ),
        (
            json!([{"from": 1, "to": 3}, {"from": 3, "to": 5}]),
            1,
            "actuators.candidates[1]: location 3 is listed twice (also in actuators.candidates[0])",
        ),
        (
            json!([1, 2, 2]),
            1,
            "actuators.candidates[2]: location 2 is listed twice (also in actuators.candidates[1])",
        ),
        (
            json!([1, {"from": 4, "to": 2}]),
            1,
            "actuators.candidates[1].to: must be ≥ from (4), got 2",
        ),
        (
            json!([1, {"from": 0, "to": 2}]),
            1,
            "actuators.candidates[1].from: locations are numbered from 1, got 0",
        ),
        (
            json!([1, {"from": 2, "to": 12}]),
            1,
            "actuators.candidates[1].to: a location must be in 1 … 9 for this plant, got 12",
        ),
        (
            json!([1, 10]),
            1,
            "actuators.candidates[1]: a location must be in 1 … 9 for this plant, got 10",
        ),
        (
            json!([]),
            1,
            "actuators.candidates: needs at least one location",
        ),
        (
            json!("all"),
            10,
            "actuators.count: must be in 1 … 9 (the number of candidates), got 10",
        ),
        (
            json!({"from": 2, "to": 4}),
            4,
            "actuators.count: must be in 1 … 3 (the number of candidates), got 4",
        ),
        (
            json!("al"),
            1,
            "actuators.candidates: invalid value: string \"al\", expected \"all\", a range {\"from\": a, \"to\": b} or a list of locations and ranges",
        ),
        (
            json!(-1),
            1,
            "actuators.candidates: invalid type: integer `-1`, expected \"all\", a range {\"from\": a, \"to\": b} or a list of locations and ranges",
        ),
        (
            json!([1, "all"]),
            1,
            "actuators.candidates[1]: invalid type: string \"all\", expected a location (1-based) or a range {\"from\": a, \"to\": b}",
        ),
        (
            json!([1.5]),
            1,
            "actuators.candidates[0]: invalid type: floating point `1.5`, expected a location (1-based) or a range {\"from\": a, \"to\": b}",
        ),
    ];
    for (written, count, message) in cases {
        assert_eq!(error(written.clone(), count), message, "{written}");
    }
    // A range's own fields: the missing one, an unknown one.
    let e = error(json!({"from": 1}), 1);
    assert!(
        e.starts_with("actuators.candidates: ") && e.contains("missing field `to`"),
        "{e}"
    );
    let e = error(json!([2, {"from": 1, "to": 2, "step": 1}]), 1);
    assert!(
        e.starts_with("actuators.candidates[1].step: ") && e.contains("unknown field `step`"),
        "{e}"
    );
}
