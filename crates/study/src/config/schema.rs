//! The config schema: the serde types of every field, documented in
//! `docs/config.md` (those of `search` live in the `search` module and are
//! re-exported here). Reading them with JSON paths is [`super::parse`]'s
//! job, checking their rules the (private) `validate` module's and building
//! the plant the `plant` module's.

use serde::de::{Deserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

pub use super::lqg::{EstimatorConfig, SensorsConfig};
pub use super::search::{
    BudgetConfig, ExhaustiveConfig, GreedyConfig, SearchConfig, SearchSection, BUDGET_FIELDS,
};
pub use super::uncertainty::{Drawn, RobustConfig, UncertaintyConfig};
pub use super::validation::{RankBy, ValidationConfig, ValidationModes};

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
    /// The criterion's name (see `quell_criterion::BUILT_IN`): it ranks the placements.
    pub criterion: String,
    /// Extra criteria evaluated for every placement (optional), in the same
    /// simulation pass; each evaluated entry lists them and whether it is on
    /// the Pareto front.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub criteria: Vec<String>,
    /// The search strategy, its settings and the shared budget.
    pub search: SearchSection,
    /// Sensors of an output-feedback (LQG) design (optional; with `estimator`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<SensorsConfig>,
    /// The steady-state Kalman filter's noise (optional; with `sensors`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<EstimatorConfig>,
    /// Spillover validation: the controller run on more modes (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<ValidationConfig>,
    /// What the search ranks: `"nominal"` or `"validation"` (the default
    /// with `validation`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_by: Option<RankBy>,
    /// Sampled plants for robust evaluation (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<UncertaintyConfig>,
    /// The robust statistic the search ranks: `"mean"`, `"worst"` or
    /// `{"quantile": q}` (optional; needs `uncertainty`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<RobustConfig>,
    /// What the study keeps and writes (optional).
    #[serde(default, skip_serializing_if = "OutputConfig::is_default")]
    pub output: OutputConfig,
}

/// `output`: how much of the search results.json keeps, and which
/// placements get trajectory files.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// `keep_evaluated`: N (the best N) or `"all"`; absent: every placement
    /// up to [`KEEP_ALL_UP_TO`], else the best [`KEEP_BEST`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub keep_evaluated: Option<KeepEvaluated>,
    /// `trajectories`: `shown` (the placements the report plots, the
    /// default), `best` or `none`.
    #[serde(default, skip_serializing_if = "Trajectories::is_default")]
    pub trajectories: Trajectories,
}

/// Without `output.keep_evaluated`, results.json lists every placement up to this many…
pub const KEEP_ALL_UP_TO: usize = 100_000;
/// … and beyond that the best this many.
pub const KEEP_BEST: usize = 1_000;

impl OutputConfig {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The executor's retention policy for this config.
    pub fn keep(&self) -> quell_search::Keep {
        match self.keep_evaluated {
            None => quell_search::Keep {
                all_up_to: KEEP_ALL_UP_TO,
                best: KEEP_BEST,
            },
            Some(KeepEvaluated::All) => quell_search::Keep::ALL,
            Some(KeepEvaluated::Best(n)) => quell_search::Keep::best(n),
        }
    }
}

/// `output.keep_evaluated`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeepEvaluated {
    /// `"all"`.
    All,
    /// N ≥ 1: the best N.
    Best(usize),
}

impl Serialize for KeepEvaluated {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::All => serializer.serialize_str("all"),
            Self::Best(n) => serializer.serialize_u64(*n as u64),
        }
    }
}

/// `output.trajectories`: which placements get `trajectories/<placement>.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Trajectories {
    /// The placements the report plots.
    #[default]
    Shown,
    /// The best placement only.
    Best,
    /// None.
    None,
}

impl Trajectories {
    fn is_default(&self) -> bool {
        *self == Self::Shown
    }
}

/// The structure to control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantConfig {
    /// n masses between two walls; actuator locations are the n+1 elements.
    Chain(ChainConfig),
    /// M q̈ + C q̇ + K q = F u; actuator locations are the columns of F.
    SecondOrder(SecondOrderConfig),
    /// An Euler–Bernoulli beam with piezoelectric patches; locations are its elements.
    Beam(BeamConfig),
    /// M, K, F (and C) from Matrix Market files; locations are the columns of F.
    FeModel(FeModelConfig),
    /// A rectangular Kirchhoff plate with piezoelectric patches; locations are its elements.
    Plate(PlateConfig),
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

/// A beam built by quell: Hermite elements, pin-force patch actuators, modal reduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamConfig {
    /// L (m).
    pub length: f64,
    /// b (m).
    pub width: f64,
    /// t_b (m).
    pub thickness: f64,
    /// E (Pa).
    pub youngs_modulus: f64,
    /// ρ (kg/m³).
    pub density: f64,
    /// `clamped-free`, `pinned-pinned`, `clamped-clamped`, `clamped-pinned`, `free-free`, `pinned-free`, … (first word at x = 0).
    pub supports: String,
    /// E, the number of elements (and of candidate patch sites).
    pub elements: usize,
    /// r, the modes kept.
    pub modes: usize,
    /// ζ of every kept mode, or one per mode.
    pub damping_ratio: DampingRatio,
    /// The piezoelectric patch.
    pub patch: PatchConfig,
    /// `exclude` (default: the controlled model keeps the elastic modes) or
    /// `include` the rigid-body modes of a structure no support holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_body_modes: Option<quell_plant::RigidBodyModes>,
}

/// A Kirchhoff plate built by quell: BFS elements, pin-force patch actuators, modal reduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateConfig {
    /// a (m), along x.
    pub length_x: f64,
    /// b (m), along y.
    pub length_y: f64,
    /// h (m).
    pub thickness: f64,
    /// E (Pa).
    pub youngs_modulus: f64,
    /// ν.
    pub poisson_ratio: f64,
    /// ρ (kg/m³).
    pub density: f64,
    /// `clamped`, `simply_supported` or `free` for each of x0, x1, y0, y1.
    pub edges: quell_plant::Edges,
    /// [nx, ny]: the element grid (and the patch sites).
    pub elements: [usize; 2],
    /// r, the modes kept.
    pub modes: usize,
    /// ζ of every kept mode, or one per mode.
    pub damping_ratio: DampingRatio,
    /// The piezoelectric patch.
    pub patch: PlatePatchConfig,
    /// `exclude` (default: the controlled model keeps the elastic modes) or
    /// `include` the rigid-body modes of a structure no support holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_body_modes: Option<quell_plant::RigidBodyModes>,
}

/// A plate's piezoelectric patch (the same at every site, covering its element).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatePatchConfig {
    /// E_p (Pa).
    pub youngs_modulus: f64,
    /// ν_p.
    pub poisson_ratio: f64,
    /// d₃₁ (m/V).
    pub d31: f64,
    /// t_p (m).
    pub thickness: f64,
}

/// A piezoelectric patch (the same at every site).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatchConfig {
    /// E_p (Pa).
    pub youngs_modulus: f64,
    /// d₃₁ (m/V).
    pub d31: f64,
    /// t_p (m).
    pub thickness: f64,
    /// b_p (m); the beam's width when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
}

/// Matrices exported from FE software, as Matrix Market files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeModelConfig {
    /// M (n×n, symmetric positive definite); path relative to the config file.
    pub mass: String,
    /// K (n×n, symmetric).
    pub stiffness: String,
    /// F (n×L): column ℓ is location ℓ.
    pub influence: String,
    /// Modal damping: ζ of every mode, or one per kept mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<DampingRatio>,
    /// C (n×n, symmetric), a file; projected ΦᵀCΦ when `modes` is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<String>,
    /// r, the modes kept; absent: the full model, unreduced.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modes: Option<usize>,
    /// The DOFs (1-based) whose displacements the criteria and plots use; absent: all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub displacement_dofs: Option<Vec<usize>>,
    /// `exclude` (default: the controlled model keeps the elastic modes) or
    /// `include` the rigid-body modes of a structure no support holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_body_modes: Option<quell_plant::RigidBodyModes>,
}

/// ζ: one for every mode, or one per mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum DampingRatio {
    /// The same ζ for every mode.
    Uniform(f64),
    /// ζᵢ, one per kept mode.
    PerMode(Vec<f64>),
}

/// Candidate locations (1-based, as the plant numbers them) and the actuator count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorConfig {
    /// Distinct locations to choose from, as written; the list they name is
    /// [`Validated::candidates`](super::Validated::candidates).
    pub candidates: Candidates,
    /// Actuators to place (1 ≤ count ≤ candidates).
    pub count: usize,
}

/// `actuators.candidates`, kept in the form written (results.json echoes it
/// so, and a study of every location does not list them all).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Candidates {
    /// `"all"`: every location of the plant, 1 … L.
    All,
    /// `{"from": a, "to": b}`: a … b, inclusive.
    Range(LocationRange),
    /// `[3, 7, {"from": 10, "to": 20}]`: locations and ranges, in this
    /// order, no location twice.
    List(Vec<CandidateItem>),
}

/// One item of a [`Candidates::List`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum CandidateItem {
    /// A location.
    Location(usize),
    /// A range of locations.
    Range(LocationRange),
}

/// Locations `from` … `to`, inclusive, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LocationRange {
    /// The first location.
    pub from: usize,
    /// The last location (≥ `from`).
    pub to: usize,
}

impl Serialize for Candidates {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::All => serializer.serialize_str("all"),
            Self::Range(r) => r.serialize(serializer),
            Self::List(items) => items.serialize(serializer),
        }
    }
}

/// A weight matrix: a full matrix (list of rows), a number s meaning s·I,
/// or (Q only) `"energy"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Weight {
    /// s·I.
    Scalar(f64),
    /// The full matrix, row by row.
    Matrix(Vec<Vec<f64>>),
    /// `"energy"`: Q = blkdiag(K, M) of the model's coordinates, so that
    /// xᵀQx is twice the mechanical energy (blkdiag(Ω², I) for modal models).
    Named(WeightName),
}

/// The named weights.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightName {
    /// Q = blkdiag(K, M).
    Energy,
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
    /// The actuators' limit (N, or V for patches): a placement whose peak |u|
    /// over the transient exceeds it is infeasible.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_input: Option<f64>,
}

/// The transient scored by the criterion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Length (s); N = round(horizon / dt) samples k = 0 … N−1.
    pub horizon: f64,
    /// x(0): the state itself, or a mode shape, or a static deflection.
    pub initial_state: InitialState,
}

/// x(0), given directly or derived from the structure.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum InitialState {
    /// x(0) = [q(0); q̇(0)] (2n entries; for modal models [η; η̇]).
    State(Vec<f64>),
    /// Mode `mode` (1-based) alone, scaled to a peak displacement `peak_displacement` (m).
    Mode {
        /// The mode, 1 = lowest.
        mode: usize,
        /// The largest |displacement| over the displacement outputs (m).
        peak_displacement: f64,
    },
    /// The static deflection under one force, at rest.
    StaticLoad {
        /// Where and how large.
        static_load: StaticLoad,
    },
}

/// A static point force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticLoad {
    /// Beam: node 0 … E; chain: mass 1 … n; second-order and FE model: DOF 1 … n.
    pub node: usize,
    /// F (N), positive along the displacement.
    pub force: f64,
}

/// Deserialises one of several JSON shapes by hand (not `#[serde(untagged)]`),
/// so that a wrong type says what is expected and an error inside keeps its
/// JSON path. Each `visit_*` left out refuses that shape.
macro_rules! shaped {
    ($ty:ty, $expecting:literal, { $($visit:item)* }) => {
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct V;
                impl<'de> Visitor<'de> for V {
                    type Value = $ty;
                    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                        f.write_str($expecting)
                    }
                    $($visit)*
                }
                deserializer.deserialize_any(V)
            }
        }
    };
}

/// Reads every element of a JSON list.
fn list<'de, A: SeqAccess<'de>, T: Deserialize<'de>>(mut seq: A) -> Result<Vec<T>, A::Error> {
    let mut out = Vec::new();
    while let Some(v) = seq.next_element::<T>()? {
        out.push(v);
    }
    Ok(out)
}

shaped!(
    Weight,
    "a number s (meaning s·I), a matrix as a list of rows, or \"energy\" (Q only)",
    {
        fn visit_f64<E>(self, v: f64) -> Result<Weight, E> {
            Ok(Weight::Scalar(v))
        }
        fn visit_u64<E>(self, v: u64) -> Result<Weight, E> {
            Ok(Weight::Scalar(v as f64))
        }
        fn visit_i64<E>(self, v: i64) -> Result<Weight, E> {
            Ok(Weight::Scalar(v as f64))
        }
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Weight, E> {
            match v {
                "energy" => Ok(Weight::Named(WeightName::Energy)),
                other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
            }
        }
        fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Weight, A::Error> {
            list(seq).map(Weight::Matrix)
        }
    }
);

shaped!(
    DampingRatio,
    "a damping ratio ζ or a list with one ζ per mode",
    {
        fn visit_f64<E>(self, v: f64) -> Result<DampingRatio, E> {
            Ok(DampingRatio::Uniform(v))
        }
        fn visit_u64<E>(self, v: u64) -> Result<DampingRatio, E> {
            Ok(DampingRatio::Uniform(v as f64))
        }
        fn visit_i64<E>(self, v: i64) -> Result<DampingRatio, E> {
            Ok(DampingRatio::Uniform(v as f64))
        }
        fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<DampingRatio, A::Error> {
            list(seq).map(DampingRatio::PerMode)
        }
    }
);

shaped!(KeepEvaluated, "a number of placements N ≥ 1 or \"all\"", {
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<KeepEvaluated, E> {
        match usize::try_from(v) {
            Ok(n) if n >= 1 => Ok(KeepEvaluated::Best(n)),
            _ => Err(E::invalid_value(serde::de::Unexpected::Unsigned(v), &self)),
        }
    }
    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<KeepEvaluated, E> {
        match v {
            "all" => Ok(KeepEvaluated::All),
            other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
        }
    }
});

shaped!(
    Candidates,
    "\"all\", a range {\"from\": a, \"to\": b} or a list of locations and ranges",
    {
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Candidates, E> {
            match v {
                "all" => Ok(Candidates::All),
                other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
            }
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Candidates, A::Error> {
            LocationRange::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                .map(Candidates::Range)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Candidates, A::Error> {
            list(seq).map(Candidates::List)
        }
    }
);

shaped!(
    CandidateItem,
    "a location (1-based) or a range {\"from\": a, \"to\": b}",
    {
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<CandidateItem, E> {
            usize::try_from(v)
                .map(CandidateItem::Location)
                .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<CandidateItem, A::Error> {
            LocationRange::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                .map(CandidateItem::Range)
        }
    }
);

/// The object forms of `initial_state`, read with unknown fields refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialStateObject {
    mode: Option<usize>,
    peak_displacement: Option<f64>,
    static_load: Option<StaticLoad>,
}

shaped!(InitialState, "a list of 2n numbers, {\"mode\": i, \"peak_displacement\": a} or {\"static_load\": {\"node\": j, \"force\": F}}", {
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<InitialState, A::Error> {
        list(seq).map(InitialState::State)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<InitialState, A::Error> {
        use serde::de::Error;
        let o = InitialStateObject::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
        match (o.mode, o.peak_displacement, o.static_load) {
            (Some(mode), Some(peak_displacement), None) => Ok(InitialState::Mode { mode, peak_displacement }),
            (None, None, Some(static_load)) => Ok(InitialState::StaticLoad { static_load }),
            (Some(_), None, None) => Err(A::Error::missing_field("peak_displacement")),
            (None, Some(_), None) => Err(A::Error::missing_field("mode")),
            (None, None, None) => Err(A::Error::custom(
                "needs `mode` and `peak_displacement`, or `static_load`",
            )),
            _ => Err(A::Error::custom(
                "give either `mode` with `peak_displacement`, or `static_load`, not both",
            )),
        }
    }
});
