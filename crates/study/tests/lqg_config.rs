//! Bad input to `sensors`, `estimator`, `validation`, `rank_by`,
//! `uncertainty` and `robust`: every rule a typed error under the JSON path
//! of the value at fault (the CLI maps these to exit status 2, tested in
//! crates/cli/tests/study.rs), never a panic or a silently wrong number.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell_study::Study;
use serde_json::{json, Value};

fn beam() -> Value {
    json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002, "youngs_modulus": 70e9,
            "density": 2700, "supports": "clamped-free", "elements": 10, "modes": 3,
            "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}
        }},
        "actuators": {"candidates": [1, 5], "count": 1},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": 0.05, "initial_state": {"static_load": {"node": 10, "force": 0.05}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"},
        "sensors": {"collocated": "displacement"},
        "estimator": {"process_noise": {"force_std": 0.1, "at": "all"}, "measurement_noise_std": 1e-6}
    })
}

fn chain() -> Value {
    let mut c: Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    c["simulation"]["horizon"] = json!(0.5);
    c
}

/// The error path and message of a config.
fn error(config: &Value) -> (String, String) {
    match Study::from_json(&config.to_string()) {
        Ok(_) => panic!("accepted: {config}"),
        Err(e) => (e.path, e.message),
    }
}

fn edit(base: Value, f: impl FnOnce(&mut Value)) -> Value {
    let mut v = base;
    f(&mut v);
    v
}

#[test]
fn the_base_configs_are_valid() {
    Study::from_json(&beam().to_string()).unwrap();
    let mut v = beam();
    v["validation"] = json!({"modes": 6});
    v["uncertainty"] = json!({"samples": 2, "seed": 1, "natural_frequency_std": 0.03});
    v["robust"] = json!({"quantile": 0.5});
    Study::from_json(&v.to_string()).unwrap();
}

#[test]
fn every_new_field_names_its_path() {
    let cases: Vec<(Value, &str, &str)> = vec![
        // sensors
        (
            edit(beam(), |v| v["sensors"] = json!({"dofs": [3]})),
            "sensors.kind",
            "required",
        ),
        (
            edit(beam(), |v| {
                v["sensors"] = json!({"dofs": [11], "kind": "velocity"})
            }),
            "sensors.dofs[0]",
            "0 … 10",
        ),
        (
            edit(beam(), |v| {
                v["sensors"] = json!({"dofs": [0], "kind": "velocity"})
            }),
            "sensors.dofs",
            "held by a support",
        ),
        (
            edit(beam(), |v| {
                v["sensors"] = json!({"dofs": [3, 3], "kind": "velocity"})
            }),
            "sensors.dofs[1]",
            "",
        ),
        (
            edit(beam(), |v| {
                v["sensors"] = json!({"dofs": [], "kind": "velocity"})
            }),
            "sensors.dofs",
            "",
        ),
        (
            edit(beam(), |v| v["sensors"] = json!({"collocated": "strain"})),
            "sensors.collocated",
            "strain",
        ),
        (
            edit(
                beam(),
                |v| {
                    v["sensors"] =
                        json!({"collocated": "velocity", "dofs": [3], "kind": "velocity"})
                },
            ),
            "sensors",
            "not both",
        ),
        (
            edit(beam(), |v| v["sensors"] = json!({"where": 1})),
            "sensors.where",
            "unknown field",
        ),
        (
            edit(beam(), |v| {
                v.as_object_mut().unwrap().remove("estimator");
            }),
            "estimator",
            "required",
        ),
        (
            edit(beam(), |v| {
                v.as_object_mut().unwrap().remove("sensors");
            }),
            "sensors",
            "required",
        ),
        // estimator
        (
            edit(beam(), |v| {
                v["estimator"]["measurement_noise_std"] = json!(-1.0)
            }),
            "estimator.measurement_noise_std",
            "> 0",
        ),
        (
            edit(beam(), |v| {
                v["estimator"]["process_noise"]["force_std"] = json!(0.0)
            }),
            "estimator.process_noise.force_std",
            "> 0",
        ),
        (
            edit(beam(), |v| {
                v["estimator"]["process_noise"]["at"] = json!([12])
            }),
            "estimator.process_noise.at[0]",
            "0 … 10",
        ),
        (
            edit(beam(), |v| {
                v["estimator"]["process_noise"]["at"] = json!("some")
            }),
            "estimator.process_noise.at",
            "all",
        ),
        // validation
        (
            edit(beam(), |v| v["validation"] = json!({"modes": 3})),
            "validation.modes",
            "more than the 3 modes",
        ),
        (
            edit(beam(), |v| v["validation"] = json!({"modes": 2})),
            "validation.modes",
            "more than",
        ),
        (
            edit(beam(), |v| v["validation"] = json!({"modes": 500})),
            "validation.modes",
            "DOFs",
        ),
        (
            edit(beam(), |v| v["validation"] = json!({"modes": "all"})),
            "validation.modes",
            "fe_model",
        ),
        (
            edit(chain(), |v| v["validation"] = json!({"modes": 4})),
            "validation",
            "own full model",
        ),
        (
            edit(beam(), |v| v["rank_by"] = json!("validation")),
            "rank_by",
            "validation",
        ),
        (
            edit(beam(), |v| v["rank_by"] = json!("best")),
            "rank_by",
            "best",
        ),
        (
            edit(beam(), |v| {
                v["validation"] = json!({"modes": 6});
                v["criterion"] = json!("quadratic_cost");
            }),
            "validation",
            "transient",
        ),
        // uncertainty and robust
        (
            edit(beam(), |v| v["robust"] = json!("worst")),
            "robust",
            "uncertainty",
        ),
        (
            edit(beam(), |v| {
                v["uncertainty"] = json!({"samples": 0, "seed": 1})
            }),
            "uncertainty.samples",
            "1 …",
        ),
        (
            edit(
                beam(),
                |v| {
                    v["uncertainty"] =
                        json!({"samples": 2, "seed": 1, "natural_frequency_std": -0.1})
                },
            ),
            "uncertainty.natural_frequency_std",
            "≥ 0",
        ),
        (
            edit(beam(), |v| {
                v["uncertainty"] = json!({"samples": 2, "seed": 1, "actuator_gain_std": "much"})
            }),
            "uncertainty.actuator_gain_std",
            "",
        ),
        (
            edit(
                beam(),
                |v| {
                    v["uncertainty"] =
                        json!({"samples": 2, "seed": 1, "damping_ratio_range": [0.02, 0.01]})
                },
            ),
            "uncertainty.damping_ratio_range",
            "empty",
        ),
        (
            edit(
                beam(),
                |v| {
                    v["uncertainty"] =
                        json!({"samples": 2, "seed": 1, "damping_ratio_range": [0.01, 1.5]})
                },
            ),
            "uncertainty.damping_ratio_range",
            "[0, 1)",
        ),
        (
            edit(beam(), |v| {
                v["uncertainty"] = json!({"samples": 2, "seed": 1, "mass_std": 0.1})
            }),
            "uncertainty.mass_std",
            "chains",
        ),
        (
            edit(
                chain(),
                |v| {
                    v["uncertainty"] =
                        json!({"samples": 2, "seed": 1, "natural_frequency_std": 0.1})
                },
            ),
            "uncertainty.natural_frequency_std",
            "modal",
        ),
        (
            edit(chain(), |v| {
                v["uncertainty"] = json!({"samples": 40, "seed": 1, "mass_std": 10.0})
            }),
            "uncertainty.mass_std",
            "too large",
        ),
        (
            edit(beam(), |v| {
                v["uncertainty"] = json!({"samples": 2, "seed": 1});
                v["robust"] = json!({"quantile": 1.5});
            }),
            "robust.quantile",
            "[0, 1]",
        ),
        (
            edit(beam(), |v| {
                v["uncertainty"] = json!({"samples": 2, "seed": 1});
                v["robust"] = json!("median");
            }),
            "robust",
            "median",
        ),
        (
            edit(beam(), |v| {
                v["uncertainty"] = json!({"samples": 2, "seed": 1, "spread": 1});
            }),
            "uncertainty.spread",
            "unknown field",
        ),
        (
            edit(beam(), |v| {
                v["uncertainty"] = json!({"samples": 2, "seed": 1});
                v["robust"] = json!("mean");
                v["rank_by"] = json!("nominal");
            }),
            "rank_by",
            "not both",
        ),
    ];
    for (config, path, words) in cases {
        let (got_path, message) = error(&config);
        assert_eq!(got_path, path, "{message}");
        assert!(
            message.contains(words),
            "{path}: {message:?} lacks {words:?}"
        );
    }
}

/// Undetectable or uncontrollable placements are infeasible, not config
/// errors; a study whose every placement fails says so.
#[test]
fn a_chain_takes_the_physical_uncertainty_fields() {
    let mut c = chain();
    c["uncertainty"] = json!({"samples": 3, "seed": 7, "mass_std": 0.05, "stiffness_std": 0.05, "damping_std": 0.2});
    c["robust"] = json!("mean");
    let r = Study::from_json(&c.to_string()).unwrap().run(None).unwrap();
    let drawn = &r.uncertainty.as_ref().unwrap().drawn;
    assert_eq!(drawn.len(), 3);
    let text = serde_json::to_value(drawn).unwrap();
    assert_eq!(text[0]["mass_scale"].as_array().unwrap().len(), 2);
    assert_eq!(text[0]["stiffness_scale"].as_array().unwrap().len(), 3);
    assert_eq!(text[0]["damping_scale"].as_array().unwrap().len(), 3);
    for e in &r.evaluated {
        let s = e.robust.unwrap();
        assert_eq!(e.cost, s.mean);
        assert_eq!(e.nominal_cost, Some(s.nominal));
    }
}
