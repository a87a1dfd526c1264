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
    require_objects(text)?;
    // Paths are tracked only to name an error: a valid config is read
    // without (the tracking keeps every key as a String), a failed read is
    // repeated with it and reports what it finds.
    let raw: RawConfig = match serde_json::from_str(text) {
        Ok(raw) => raw,
        Err(_) => return Err(tracked(text)),
    };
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

/// The error of reading `text` as a [`RawConfig`], with its JSON path.
fn tracked(text: &str) -> ConfigError {
    let mut de = serde_json::Deserializer::from_str(text);
    match serde_path_to_error::deserialize::<_, RawConfig>(&mut de) {
        Err(e) => {
            let path = json_path("", &e.path().to_string());
            ConfigError::new(path, describe(e.inner()))
        }
        // Only whitespace may follow the document.
        Ok(_) => match de.end() {
            Err(e) => ConfigError::new(".", describe(&e)),
            Ok(()) => ConfigError::new(".", "the config could not be read"),
        },
    }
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

/// The JSON kind of a value, as the messages name it.
#[derive(Clone, Copy)]
enum Kind {
    Null,
    Bool,
    Number,
    Str,
    Array,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Null => "null",
            Kind::Bool => "a boolean",
            Kind::Number => "a number",
            Kind::Str => "a string",
            Kind::Array => "an array",
        }
    }
}

/// Refuses a value that is not an object at a place of [`OBJECTS`]; the
/// first such place in that list is reported. Text that is not JSON is
/// left to the typed parse, which reports it with its path.
fn require_objects(text: &str) -> Result<(), ConfigError> {
    // Walked straight from the text, nothing allocated: building a
    // `serde_json::Value` tree of the whole config only for this check cost
    // more than the typed parse itself. A duplicate key is checked as the
    // tree would hold it: the last occurrence wins.
    let mut found = [None; OBJECTS.len()];
    let mut de = serde_json::Deserializer::from_str(text);
    let walked = serde::de::DeserializeSeed::deserialize(
        Walk {
            at: Some(""),
            found: &mut found,
        },
        &mut de,
    );
    if walked.and_then(|()| de.end()).is_err() {
        return Ok(());
    }
    match OBJECTS
        .iter()
        .zip(found)
        .find_map(|(p, k)| k.map(|k| (p, k)))
    {
        None => Ok(()),
        Some((pointer, kind)) => {
            let path = if pointer.is_empty() {
                ".".to_string()
            } else {
                pointer[1..].replace('/', ".")
            };
            Err(ConfigError::new(
                path,
                format!("must be an object, got {}", kind.name()),
            ))
        }
    }
}

/// One value of the walk: `at` is its JSON pointer when it is a place of
/// [`OBJECTS`] or on the way to one, `None` elsewhere.
struct Walk<'a> {
    at: Option<&'static str>,
    found: &'a mut [Option<Kind>; OBJECTS.len()],
}

impl Walk<'_> {
    /// Records `kind` if this value must be an object.
    fn not_object<E>(self, kind: Kind) -> Result<(), E> {
        if let Some(i) = self.at.and_then(|at| OBJECTS.iter().position(|p| *p == at)) {
            self.found[i] = Some(kind);
        }
        Ok(())
    }
}

/// The pointer of `key` under `parent` when a place of [`OBJECTS`] is at or
/// below it, borrowed from that entry.
fn child(parent: &str, key: &str) -> Option<&'static str> {
    let len = parent.len() + 1 + key.len();
    OBJECTS.iter().find_map(|p| {
        let hit = p.len() >= len
            && p.starts_with(parent)
            && p[parent.len()..].starts_with('/')
            && p[parent.len() + 1..].starts_with(key)
            && (p.len() == len || p[len..].starts_with('/'));
        hit.then(|| &p[..len])
    })
}

impl<'de> serde::de::DeserializeSeed<'de> for Walk<'_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Walk<'_> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        self.not_object(Kind::Bool)
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        self.not_object(Kind::Number)
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        self.not_object(Kind::Number)
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        self.not_object(Kind::Number)
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        self.not_object(Kind::Str)
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        self.not_object(Kind::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let Walk { at, found } = self;
        while seq
            .next_element_seed(Walk {
                at: None,
                found: &mut *found,
            })?
            .is_some()
        {}
        Walk { at, found }.not_object(Kind::Array)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let Walk { at, found } = self;
        while let Some(below) = map.next_key_seed(Key(at))? {
            if let Some(p) = below {
                // A later duplicate replaces what an earlier one left.
                for (slot, q) in found.iter_mut().zip(OBJECTS) {
                    if q.starts_with(p) && (q.len() == p.len() || q[p.len()..].starts_with('/')) {
                        *slot = None;
                    }
                }
            }
            map.next_value_seed(Walk {
                at: below,
                found: &mut *found,
            })?;
        }
        Ok(())
    }
}

/// A map key, read without allocating: the child pointer of [`child`].
struct Key(Option<&'static str>);

impl<'de> serde::de::DeserializeSeed<'de> for Key {
    type Value = Option<&'static str>;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Key {
    type Value = Option<&'static str>;
    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a key")
    }
    fn visit_str<E>(self, key: &str) -> Result<Self::Value, E> {
        Ok(self.0.and_then(|parent| child(parent, key)))
    }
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

    /// The check on a `serde_json::Value` tree that the walk replaced: the
    /// first place of `OBJECTS` whose value is there and not an object.
    fn objects_by_tree(text: &str) -> Option<(String, String)> {
        let value: serde_json::Value = serde_json::from_str(text).ok()?;
        OBJECTS.iter().find_map(|pointer| {
            let v = value.pointer(pointer)?;
            let kind = match v {
                serde_json::Value::Object(_) => return None,
                serde_json::Value::Null => "null",
                serde_json::Value::Bool(_) => "a boolean",
                serde_json::Value::Number(_) => "a number",
                serde_json::Value::String(_) => "a string",
                serde_json::Value::Array(_) => "an array",
            };
            let path = if pointer.is_empty() {
                ".".to_string()
            } else {
                pointer[1..].replace('/', ".")
            };
            Some((path, format!("must be an object, got {kind}")))
        })
    }

    /// The walk without a tree reports what the tree did: the same place
    /// (the first of `OBJECTS`, not of the text), the same kind, the last
    /// of duplicate keys, escaped keys unescaped, nothing for text that is
    /// not JSON.
    #[test]
    fn object_check_agrees_with_the_tree() {
        let paper = crate::PAPER_CONFIG.trim();
        let body = &paper[1..paper.len() - 1];
        let texts = [
            paper.to_string(),
            "[1, 2]".to_string(),
            "null".to_string(),
            "{\"plant\": 3}".to_string(),
            format!("{{{body}, \"actuators\": [[1, 2, 3], 1], \"plant\": null}}"),
            format!("{{\"actuators\": [[1, 2, 3], 1], {body}}}"),
            format!("{{\"plant\": null, {body}}}"),
            format!("{{{body}, \"plant\": null}}"),
            "{\"pl\\u0061nt\": {\"chain\": []}}".to_string(),
            "{\"plant\": {\"beam\": {\"patch\": \"x\"}}, \"output\": true}".to_string(),
            "{\"simulation\": {\"initial_state\": {\"static_load\": [1]}}}".to_string(),
            "{\"simulation\": {\"initial_state\": [{\"static_load\": 1}]}}".to_string(),
            "{\"simulation\": {\"initial_state\": \"mode\"}, \"estimator\": {\"process_noise\": 1.5}}".to_string(),
            "{\"plant\": {\"chain\": 1}, \"plant\": {\"chain\": {}}}".to_string(),
            "{\"plant\": {\"chain\": {}}, \"plant\": {\"chain\": 1}}".to_string(),
            "{\"plant\": {\"chain\": [1, {\"plant\": 2}]}, \"plants\": 1, \"plan\": 2}".to_string(),
            "{\"plant\": 1e999}".to_string(),
            "{\"plant\": 1} x".to_string(),
            "{\"plant\": ".to_string(),
        ];
        for text in &texts {
            let walked = require_objects(text).err().map(|e| (e.path, e.message));
            assert_eq!(walked, objects_by_tree(text), "{text}");
        }
        assert!(objects_by_tree(&texts[4]).is_some());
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
