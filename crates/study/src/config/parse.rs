//! Reading a config from JSON text with the JSON path of every error, e.g.
//! `plant.chain.masses[1]: a mass must be finite and > 0, got -5`.

use serde::Deserialize;

use super::path::{describe, json_path};
use super::schema::{
    ActuatorConfig, Config, ControlConfig, EstimatorConfig, OutputConfig, PlantConfig, RankBy,
    RobustConfig, SensorsConfig, SimulationConfig, UncertaintyConfig, ValidationConfig,
};
use super::search::parse_search;
use crate::ConfigError;

/// [`Config`] with the search settings left as JSON: the first pass of [`parse`].
///
/// serde's internally tagged enums buffer their content and so lose the JSON
/// path of an error inside it (`search` instead of `search.population`);
/// [`parse_search`] reads that part with its own path tracking.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfig {
    plant: PlantConfig,
    actuators: ActuatorConfig,
    control: ControlConfig,
    simulation: SimulationConfig,
    criterion: String,
    #[serde(default)]
    criteria: Vec<String>,
    search: serde_json::Value,
    #[serde(default)]
    sensors: Option<SensorsConfig>,
    #[serde(default)]
    estimator: Option<EstimatorConfig>,
    #[serde(default)]
    validation: Option<ValidationConfig>,
    #[serde(default)]
    rank_by: Option<RankBy>,
    #[serde(default)]
    uncertainty: Option<UncertaintyConfig>,
    #[serde(default)]
    robust: Option<RobustConfig>,
    #[serde(default)]
    output: OutputConfig,
}

/// Parses a config from JSON text; the error names the JSON path.
pub fn parse(text: &str) -> Result<Config, ConfigError> {
    // Well-formed JSON is first checked for objects where the schema has
    // them; text that is not JSON gets its error (and path) from the typed
    // parse below.
    if let Ok(value) = serde_json::from_str::<serde_json::Value>(text) {
        require_objects(&value)?;
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let raw: RawConfig = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = json_path("", &e.path().to_string());
        ConfigError::new(path, describe(e.inner()))
    })?;
    // Only whitespace may follow the document.
    de.end().map_err(|e| ConfigError::new(".", describe(&e)))?;
    Ok(Config {
        plant: raw.plant,
        actuators: raw.actuators,
        control: raw.control,
        simulation: raw.simulation,
        criterion: raw.criterion,
        criteria: raw.criteria,
        search: parse_search(raw.search)?,
        sensors: raw.sensors,
        estimator: raw.estimator,
        validation: raw.validation,
        rank_by: raw.rank_by,
        uncertainty: raw.uncertainty,
        robust: raw.robust,
        output: raw.output,
    })
}

/// The places of the schema that hold an object. serde also reads a struct
/// from an array of its fields in order (`"actuators": [[1, 2, 3], 1]`),
/// which would make configs depend on field order; they are refused here.
/// (`search` is checked by `parse_search`, with its own message.)
const OBJECTS: [&str; 17] = [
    "",
    "/plant",
    "/plant/chain",
    "/plant/second_order",
    "/plant/beam",
    "/plant/beam/patch",
    "/plant/fe_model",
    "/simulation/initial_state/static_load",
    "/actuators",
    "/control",
    "/simulation",
    "/output",
    "/sensors",
    "/estimator",
    "/estimator/process_noise",
    "/validation",
    "/uncertainty",
];

fn require_objects(value: &serde_json::Value) -> Result<(), ConfigError> {
    for pointer in OBJECTS {
        // `Value::pointer` unescapes each token into a new String; these
        // tokens have nothing to unescape.
        let found = pointer
            .split('/')
            .skip(1)
            .try_fold(value, |v, key| v.get(key));
        if let Some(v) = found {
            if !v.is_object() {
                let path = if pointer.is_empty() {
                    ".".to_string()
                } else {
                    pointer[1..].replace('/', ".")
                };
                let kind = match v {
                    serde_json::Value::Null => "null",
                    serde_json::Value::Bool(_) => "a boolean",
                    serde_json::Value::Number(_) => "a number",
                    serde_json::Value::String(_) => "a string",
                    serde_json::Value::Array(_) => "an array",
                    serde_json::Value::Object(_) => "an object",
                };
                return Err(ConfigError::new(
                    path,
                    format!("must be an object, got {kind}"),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_config_parses_and_validates() {
        let c = parse(crate::PAPER_CONFIG).unwrap();
        let v = c.validate(std::path::Path::new(".")).unwrap();
        assert_eq!(v.samples, 10_000);
        assert_eq!(v.model.system.locations(), 3);
        assert_eq!(v.r[(0, 0)], 0.01);
    }

    fn err_of(edit: impl Fn(&mut serde_json::Value)) -> ConfigError {
        let mut v: serde_json::Value = serde_json::from_str(crate::PAPER_CONFIG).unwrap();
        edit(&mut v);
        match parse(&v.to_string()) {
            Err(e) => e,
            Ok(c) => c.validate(std::path::Path::new(".")).err().unwrap(),
        }
    }

    #[test]
    fn arrays_and_nulls_in_place_of_objects_are_refused() {
        let e = err_of(|v| v["actuators"] = serde_json::json!([[1, 2, 3], 1]));
        assert_eq!(e.to_string(), "actuators: must be an object, got an array");
        let e = err_of(|v| v["plant"] = serde_json::Value::Null);
        assert_eq!(e.to_string(), "plant: must be an object, got null");
        let e =
            err_of(|v| v["plant"]["chain"] = serde_json::json!([[10, 5], [1, 2, 3], [0, 0, 0]]));
        assert_eq!(e.path, "plant.chain");
        assert!(parse("{\"plant\": ")
            .unwrap_err()
            .message
            .starts_with("malformed JSON"));
    }

    #[test]
    fn errors_name_the_path() {
        let e = err_of(|v| v["plant"]["chain"]["masses"][1] = (-5.0).into());
        assert_eq!(
            e.to_string(),
            "plant.chain.masses[1]: a mass must be finite and > 0, got -5"
        );
        let e = err_of(|v| v["plant"]["chain"]["bogus"] = 1.into());
        assert_eq!(e.path, "plant.chain.bogus");
        assert!(e.message.contains("unknown field `bogus`"), "{e}");
        let e = err_of(|v| v["control"]["dt"] = "fast".into());
        assert_eq!(e.path, "control.dt");
        let e = err_of(|v| v["actuators"]["candidates"][1] = 7.into());
        assert_eq!(e.path, "actuators.candidates[1]");
        let e = err_of(|v| v["control"]["r"] = serde_json::json!([[-1.0]]));
        assert_eq!(e.path, "control.r");
        let e = err_of(|v| v["search"] = serde_json::json!({"strategy": "ga", "populaton": 3}));
        assert_eq!(e.path, "search.populaton");
        assert!(e.message.contains("unknown field `populaton`"), "{e}");
        let e =
            err_of(|v| v["search"] = serde_json::json!({"strategy": "ga", "population": "ten"}));
        assert_eq!(e.path, "search.population");
        let e = err_of(|v| v["search"] = serde_json::json!({"strategy": "ga", "elite": 10}));
        assert_eq!(e.path, "search.elite");
        let e = err_of(|v| v["search"] = serde_json::json!({"strategy": "rand"}));
        assert_eq!(e.path, "search.strategy");
        let e = err_of(|v| v["control"]["q"] = "I".into());
        assert_eq!(e.path, "control.q");
        assert!(
            e.message.contains("a number s (meaning s·I), a matrix"),
            "{e}"
        );
        let e = err_of(|v| v["control"]["q"][2][2] = "x".into());
        assert_eq!(e.path, "control.q[2][2]");
        let e = err_of(|v| v["control"]["q"] = serde_json::json!([[1.0]]));
        assert_eq!(
            e.to_string(),
            "control.q: Q must be 4×4 (one row and column per state, 2n = 4), got 1 rows"
        );
        let e = parse(&crate::PAPER_CONFIG.replace("[10, 5]", "[10, 1e999]")).unwrap_err();
        assert_eq!(e.path, "plant.chain.masses[1]");
        assert!(e.message.contains("must be finite"), "{e}");
        let e = parse(&crate::PAPER_CONFIG[..60]).unwrap_err();
        assert!(e.message.starts_with("malformed JSON: EOF"), "{e}");
        let e = parse(&format!("{} }}", crate::PAPER_CONFIG)).unwrap_err();
        assert_eq!(e.path, ".");
        assert!(e.message.contains("trailing characters"), "{e}");
    }

    /// The two-pass parse reads exactly what the derived `Deserialize` reads.
    #[test]
    fn parse_agrees_with_serde() {
        let searches = [
            serde_json::json!({"strategy": "exhaustive"}),
            serde_json::json!({"strategy": "random", "samples": 2}),
            serde_json::json!({"strategy": "random", "samples": 2, "seed": 7}),
            serde_json::json!({"strategy": "ga"}),
            serde_json::json!({"strategy": "ga", "seed": 3, "population": 12, "fitness_limit": null}),
            serde_json::json!({"population": 12, "strategy": "ga", "fitness_limit": 1.5}),
        ];
        for search in searches {
            for q in [
                serde_json::json!(1.0),
                serde_json::json!(2),
                serde_json::json!(rows_of_identity(4)),
            ] {
                let mut v: serde_json::Value = serde_json::from_str(crate::PAPER_CONFIG).unwrap();
                v["search"] = search.clone();
                v["control"]["q"] = q;
                let text = v.to_string();
                let ours = parse(&text).unwrap();
                let theirs: Config = serde_json::from_str(&text).unwrap();
                assert_eq!(ours, theirs, "{text}");
                let again = parse(&serde_json::to_string(&ours).unwrap()).unwrap();
                assert_eq!(again, ours);
            }
        }
    }

    fn rows_of_identity(n: usize) -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
            .collect()
    }
}
