//! The study config (JSON) and its validation.
//!
//! Every error names the JSON path of the offending value and the rule, e.g.
//! `plant.chain.masses[1]: a mass must be finite and > 0, got -5`. Unknown
//! fields are rejected. See `docs/config.md` for the whole schema.

use faer::Mat;
use quell_plant::{Chain, PlantError, SecondOrderSystem};
use quell_search::{GaParams, RandomParams};
use serde::de::{DeserializeOwned, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::ConfigError;

/// Most degrees of freedom a plant may have (2000 states: a ZOH and a
/// Riccati solve of that size take minutes per placement already).
pub const MAX_DOF: usize = 1000;

/// Most samples a transient may have.
pub const MAX_SAMPLES: usize = 10_000_000;

/// A placement study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The structure.
    pub plant: PlantConfig,
    /// Where actuators may go, and how many.
    pub actuators: ActuatorConfig,
    /// Sampling and LQR weights.
    pub control: ControlConfig,
    /// The transient that the criterion scores.
    pub simulation: SimulationConfig,
    /// The criterion's name (see `quell_criterion::BUILT_IN`).
    pub criterion: String,
    /// The search strategy and its settings.
    pub search: SearchConfig,
}

/// The structure to control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantConfig {
    /// n masses between two walls; actuator locations are the n+1 elements.
    Chain(ChainConfig),
    /// M q̈ + C q̇ + K q = F u; actuator locations are the columns of F.
    SecondOrder(SecondOrderConfig),
}

/// A spring–damper chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChainConfig {
    /// n masses (kg).
    pub masses: Vec<f64>,
    /// n+1 stiffnesses (N/m), wall to wall.
    pub stiffness: Vec<f64>,
    /// n+1 damping coefficients (N·s/m).
    pub damping: Vec<f64>,
}

/// A general second-order system; matrices are lists of rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondOrderConfig {
    /// M, n×n, symmetric positive definite.
    pub mass: Vec<Vec<f64>>,
    /// C, n×n, symmetric.
    pub damping: Vec<Vec<f64>>,
    /// K, n×n, symmetric.
    pub stiffness: Vec<Vec<f64>>,
    /// F, n×L: column ℓ−1 is the force pattern of location ℓ.
    pub influence: Vec<Vec<f64>>,
}

/// Candidate locations (1-based, as the plant numbers them) and the actuator count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorConfig {
    /// Distinct locations to choose from.
    pub candidates: Vec<usize>,
    /// Actuators to place (1 ≤ count ≤ candidates).
    pub count: usize,
}

/// A weight matrix: a full matrix (list of rows) or a number s meaning s·I.
///
/// Deserialised by hand (not `#[serde(untagged)]`) so that a wrong type says
/// what is expected and an error inside the matrix keeps its JSON path.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Weight {
    /// s·I.
    Scalar(f64),
    /// The full matrix, row by row.
    Matrix(Vec<Vec<f64>>),
}

impl<'de> Deserialize<'de> for Weight {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct WeightVisitor;
        impl<'de> Visitor<'de> for WeightVisitor {
            type Value = Weight;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number s (meaning s·I) or a matrix as a list of rows")
            }
            fn visit_f64<E>(self, v: f64) -> Result<Weight, E> {
                Ok(Weight::Scalar(v))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Weight, E> {
                Ok(Weight::Scalar(v as f64))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Weight, E> {
                Ok(Weight::Scalar(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Weight, A::Error> {
                let mut rows = Vec::new();
                while let Some(row) = seq.next_element::<Vec<f64>>()? {
                    rows.push(row);
                }
                Ok(Weight::Matrix(rows))
            }
        }
        deserializer.deserialize_any(WeightVisitor)
    }
}

/// Sampling and LQR weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    /// Sample time (s) of the zero-order hold and the discrete controller.
    pub dt: f64,
    /// State weight Q (2n×2n), symmetric positive semidefinite.
    pub q: Weight,
    /// Input weight R (count×count), symmetric positive definite.
    pub r: Weight,
}

/// The transient scored by the criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Length (s); N = round(horizon / dt) samples k = 0 … N−1.
    pub horizon: f64,
    /// x(0) = [q(0); q̇(0)], 2n entries (m, m/s).
    pub initial_state: Vec<f64>,
}

/// The search strategy, tagged by `"strategy"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "strategy", rename_all = "snake_case")]
pub enum SearchConfig {
    /// Every placement.
    Exhaustive(ExhaustiveConfig),
    /// `samples` distinct placements at random.
    Random(RandomParams),
    /// The genetic algorithm.
    Ga(GaParams),
}

/// Settings of the exhaustive search (none yet).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExhaustiveConfig {}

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
    search: serde_json::Value,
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
        search: parse_search(raw.search)?,
    })
}

/// The places of the schema that hold an object. serde also reads a struct
/// from an array of its fields in order (`"actuators": [[1, 2, 3], 1]`),
/// which would make configs depend on field order; they are refused here.
/// (`search` is checked by `parse_search`, with its own message.)
const OBJECTS: [&str; 7] = [
    "",
    "/plant",
    "/plant/chain",
    "/plant/second_order",
    "/actuators",
    "/control",
    "/simulation",
];

fn require_objects(value: &serde_json::Value) -> Result<(), ConfigError> {
    for pointer in OBJECTS {
        if let Some(v) = value.pointer(pointer) {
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

/// The strategies, as `"strategy"` names them.
const STRATEGIES: &str = "`exhaustive`, `random`, `ga`";

/// The `search` object: `"strategy"`, then that strategy's settings.
fn parse_search(value: serde_json::Value) -> Result<SearchConfig, ConfigError> {
    let serde_json::Value::Object(mut map) = value else {
        return Err(ConfigError::new(
            "search",
            format!(
                "must be an object with a \"strategy\" field (one of {STRATEGIES}), got {value}"
            ),
        ));
    };
    let strategy = match map.remove("strategy") {
        None => {
            return Err(ConfigError::new(
                "search",
                format!("missing field `strategy` (one of {STRATEGIES})"),
            ))
        }
        Some(serde_json::Value::String(s)) => s,
        Some(other) => {
            return Err(ConfigError::new(
                "search.strategy",
                format!("must be a string, one of {STRATEGIES}; got {other}"),
            ))
        }
    };
    let rest = serde_json::Value::Object(map);
    match strategy.as_str() {
        "exhaustive" => Ok(SearchConfig::Exhaustive(settings(rest)?)),
        "random" => Ok(SearchConfig::Random(settings(rest)?)),
        "ga" => Ok(SearchConfig::Ga(settings(rest)?)),
        other => Err(ConfigError::new(
            "search.strategy",
            format!("unknown strategy `{other}`, expected one of {STRATEGIES}"),
        )),
    }
}

/// One strategy's settings, errors under `search.`.
fn settings<T: DeserializeOwned>(value: serde_json::Value) -> Result<T, ConfigError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = json_path("search", &e.path().to_string());
        ConfigError::new(path, describe(e.inner()))
    })
}

/// `base` joined with serde_path_to_error's path; `.` for the whole document.
/// A trailing `?` (a map key not yet read, e.g. in a syntax error) is dropped.
fn json_path(base: &str, path: &str) -> String {
    let path = path.trim_end_matches('?').trim_end_matches('.');
    let path = if path == "." { "" } else { path };
    match (base.is_empty(), path.is_empty()) {
        (true, true) => ".".to_string(),
        (true, false) => path.to_string(),
        (false, true) => base.to_string(),
        (false, false) => format!("{base}.{path}"),
    }
}

/// serde_json's message, with the rule spelled out: syntax errors keep
/// " at line L column C" (it locates them) and say "malformed JSON"; type
/// errors, which have a path, drop the position.
fn describe(e: &serde_json::Error) -> String {
    let text = e.to_string();
    if text.starts_with("number out of range") {
        return format!("a number must be finite, and this one overflows a 64-bit float ({text})");
    }
    if e.is_syntax() || e.is_eof() {
        format!("malformed JSON: {text}")
    } else {
        match text.rfind(" at line ") {
            Some(i) => text[..i].to_string(),
            None => text,
        }
    }
}

/// A validated config: the plant, the weights, the sampling.
#[derive(Debug, Clone)]
pub struct Validated {
    /// The plant model.
    pub system: SecondOrderSystem,
    /// Q, 2n×2n.
    pub q: Mat<f64>,
    /// R, count×count.
    pub r: Mat<f64>,
    /// N samples.
    pub samples: usize,
}

impl Config {
    /// Checks every rule and builds the plant and the weights.
    pub fn validate(&self) -> Result<Validated, ConfigError> {
        let system = self.plant.build()?;
        let n_loc = system.locations();
        let acts = &self.actuators;
        if acts.candidates.is_empty() {
            return Err(ConfigError::new(
                "actuators.candidates",
                "needs at least one location",
            ));
        }
        for (i, &c) in acts.candidates.iter().enumerate() {
            let path = format!("actuators.candidates[{i}]");
            if c == 0 || c > n_loc {
                return Err(ConfigError::new(
                    path,
                    format!("a location must be in 1 … {n_loc} for this plant, got {c}"),
                ));
            }
            if acts.candidates[..i].contains(&c) {
                return Err(ConfigError::new(
                    path,
                    format!("location {c} is listed twice"),
                ));
            }
        }
        if acts.count == 0 || acts.count > acts.candidates.len() {
            return Err(ConfigError::new(
                "actuators.count",
                format!(
                    "must be in 1 … {} (the number of candidates), got {}",
                    acts.candidates.len(),
                    acts.count
                ),
            ));
        }
        let ctl = &self.control;
        if !(ctl.dt.is_finite() && ctl.dt > 0.0) {
            return Err(ConfigError::new(
                "control.dt",
                format!("must be finite and > 0, got {}", ctl.dt),
            ));
        }
        let states = system.states();
        let q = weight("control.q", &ctl.q, states, false)?;
        let r = weight("control.r", &ctl.r, acts.count, true)?;
        let sim = &self.simulation;
        if !(sim.horizon.is_finite() && sim.horizon >= ctl.dt) {
            return Err(ConfigError::new(
                "simulation.horizon",
                format!(
                    "must be finite and ≥ control.dt = {}, got {}",
                    ctl.dt, sim.horizon
                ),
            ));
        }
        let samples = quell_sim::samples(sim.horizon, ctl.dt)
            .map_err(|e| ConfigError::new("simulation.horizon", e.to_string()))?;
        // Trajectories of the best placements are kept in memory for the outputs.
        if samples > MAX_SAMPLES {
            return Err(ConfigError::new(
                "simulation.horizon",
                format!(
                    "gives {samples} samples (horizon / dt); at most {MAX_SAMPLES} are supported"
                ),
            ));
        }
        if sim.initial_state.len() != states {
            return Err(ConfigError::new(
                "simulation.initial_state",
                format!(
                    "needs {states} entries (n displacements then n velocities), got {}",
                    sim.initial_state.len()
                ),
            ));
        }
        quell_criterion::by_name(&self.criterion)
            .map_err(|e| ConfigError::new("criterion", e.to_string()))?;
        match &self.search {
            SearchConfig::Exhaustive(_) => {}
            SearchConfig::Random(r) => r.validate().map_err(search_error)?,
            SearchConfig::Ga(g) => g.validate().map_err(search_error)?,
        }
        Ok(Validated {
            system,
            q,
            r,
            samples,
        })
    }
}

fn search_error(e: quell_search::SearchError) -> ConfigError {
    match e {
        quell_search::SearchError::Parameter { field, rule, value } => {
            ConfigError::new(format!("search.{field}"), format!("{rule}, got {value}"))
        }
        other => ConfigError::new("search", other.to_string()),
    }
}

impl PlantConfig {
    /// Builds the plant; errors carry the JSON path.
    pub fn build(&self) -> Result<SecondOrderSystem, ConfigError> {
        // Checked before anything n×n is allocated.
        let (path, dof) = match self {
            PlantConfig::Chain(c) => ("plant.chain.masses", c.masses.len()),
            PlantConfig::SecondOrder(s) => ("plant.second_order.mass", s.mass.len()),
        };
        if dof > MAX_DOF {
            return Err(ConfigError::new(
                path,
                format!("{dof} degrees of freedom; at most {MAX_DOF} are supported"),
            ));
        }
        match self {
            PlantConfig::Chain(c) => {
                let chain = Chain {
                    masses: c.masses.clone(),
                    stiffness: c.stiffness.clone(),
                    damping: c.damping.clone(),
                };
                chain.build().map_err(|e| plant_error("plant.chain", e))
            }
            PlantConfig::SecondOrder(s) => {
                let base = "plant.second_order";
                let n = s.mass.len();
                let mass = matrix(&format!("{base}.mass"), &s.mass, n, n)?;
                let damping = matrix(&format!("{base}.damping"), &s.damping, n, n)?;
                let stiffness = matrix(&format!("{base}.stiffness"), &s.stiffness, n, n)?;
                let cols = s.influence.first().map_or(0, Vec::len);
                let influence = matrix(&format!("{base}.influence"), &s.influence, n, cols)?;
                SecondOrderSystem::new(mass, damping, stiffness, influence)
                    .map_err(|e| plant_error(base, e))
            }
        }
    }
}

fn plant_error(base: &str, e: PlantError) -> ConfigError {
    match &e {
        PlantError::Parameter {
            field,
            index,
            rule,
            value,
        } => ConfigError::new(
            format!("{base}.{field}[{index}]"),
            format!("{rule}, got {value}"),
        ),
        PlantError::Length {
            field,
            expected,
            got,
        } => ConfigError::new(
            format!("{base}.{field}"),
            format!("needs {expected} entries (one per element, n+1), got {got}"),
        ),
        PlantError::Shape { field, .. } | PlantError::Matrix { field, .. } => {
            ConfigError::new(format!("{base}.{field}"), e.to_string())
        }
        PlantError::Empty => ConfigError::new(base, e.to_string()),
        PlantError::LocationOutOfRange { .. } | PlantError::RepeatedLocation { .. } => {
            ConfigError::new("actuators.candidates", e.to_string())
        }
    }
}

/// A rows×cols matrix from a list of rows, each entry finite.
fn matrix(
    path: &str,
    rows_in: &[Vec<f64>],
    rows: usize,
    cols: usize,
) -> Result<Mat<f64>, ConfigError> {
    if rows_in.len() != rows {
        return Err(ConfigError::new(
            path,
            format!("needs {rows} rows, got {}", rows_in.len()),
        ));
    }
    for (i, row) in rows_in.iter().enumerate() {
        if row.len() != cols {
            return Err(ConfigError::new(
                format!("{path}[{i}]"),
                format!("needs {cols} entries, got {}", row.len()),
            ));
        }
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(ConfigError::new(
                format!("{path}[{i}][{j}]"),
                format!("a matrix entry must be finite, got {}", row[j]),
            ));
        }
    }
    Ok(Mat::from_fn(rows, cols, |i, j| rows_in[i][j]))
}

/// Q or R: a full matrix or s·I, then the definiteness rule of quell-lqr.
fn weight(path: &str, w: &Weight, size: usize, strict: bool) -> Result<Mat<f64>, ConfigError> {
    let (what, role) = if strict {
        (
            "R",
            format!("one row and column per actuator, actuators.count = {size}"),
        )
    } else {
        ("Q", format!("one row and column per state, 2n = {size}"))
    };
    let m = match w {
        Weight::Scalar(s) => {
            if !s.is_finite() {
                return Err(ConfigError::new(path, format!("must be finite, got {s}")));
            }
            Mat::from_fn(size, size, |i, j| if i == j { *s } else { 0.0 })
        }
        Weight::Matrix(rows) => {
            if rows.len() != size {
                return Err(ConfigError::new(
                    path,
                    format!(
                        "{what} must be {size}×{size} ({role}), got {} rows",
                        rows.len()
                    ),
                ));
            }
            if let Some((i, row)) = rows.iter().enumerate().find(|(_, r)| r.len() != size) {
                return Err(ConfigError::new(
                    format!("{path}[{i}]"),
                    format!(
                        "{what} must be {size}×{size} ({role}), got a row of {}",
                        row.len()
                    ),
                ));
            }
            matrix(path, rows, size, size)?
        }
    };
    quell_lqr::check_weight(what, m.as_ref(), strict)
        .map_err(|e| ConfigError::new(path, e.to_string()))?;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_config_parses_and_validates() {
        let c = parse(crate::PAPER_CONFIG).unwrap();
        let v = c.validate().unwrap();
        assert_eq!(v.samples, 10_000);
        assert_eq!(v.system.locations(), 3);
        assert_eq!(v.r[(0, 0)], 0.01);
    }

    fn err_of(edit: impl Fn(&mut serde_json::Value)) -> ConfigError {
        let mut v: serde_json::Value = serde_json::from_str(crate::PAPER_CONFIG).unwrap();
        edit(&mut v);
        match parse(&v.to_string()) {
            Err(e) => e,
            Ok(c) => c.validate().err().unwrap(),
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
            e.message.contains("a number s (meaning s·I) or a matrix"),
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
