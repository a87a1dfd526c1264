//! `sensors` and `estimator`: the schema of an output-feedback (LQG) study
//! and their mapping to the design crate's [`Estimator`], the matrices built
//! by the plant crate ([`Model::collocated_outputs`], [`Model::dof_outputs`],
//! [`Model::force_inputs`]), errors under their JSON paths.

use quell_design::{Estimator, Sensors};
use quell_plant::{PlantError, SensorKind};
use serde::de::{Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

use super::path::plant_field;
use crate::model::Model;
use crate::ConfigError;

/// `sensors`: `{"collocated": kind}` or `{"dofs": [j, …], "kind": kind}`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsConfig {
    /// Each actuator location also measures with its own force pattern.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collocated: Option<SensorKindConfig>,
    /// Sensors at these DOFs (`static_load`'s numbering), the same for every placement.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<Vec<usize>>,
    /// What the `dofs` sensors read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<SensorKindConfig>,
}

/// `"displacement"` or `"velocity"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorKindConfig {
    /// y = cᵀ q.
    Displacement,
    /// y = cᵀ q̇.
    Velocity,
}

impl From<SensorKindConfig> for SensorKind {
    fn from(k: SensorKindConfig) -> Self {
        match k {
            SensorKindConfig::Displacement => Self::Displacement,
            SensorKindConfig::Velocity => Self::Velocity,
        }
    }
}

/// `estimator`: the steady-state Kalman filter's noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorConfig {
    /// Unit forces of standard deviation `force_std` at `at`.
    pub process_noise: ProcessNoiseConfig,
    /// σ_v of every sensor: V = σ_v² I.
    pub measurement_noise_std: f64,
}

/// `estimator.process_noise`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessNoiseConfig {
    /// σ_w (N): W = σ_w² Γ_d Γ_dᵀ.
    pub force_std: f64,
    /// Where the forces act.
    pub at: NoiseAt,
}

/// `estimator.process_noise.at`: `"all"` (every displacement output) or DOFs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NoiseAt {
    /// `"all"`.
    All,
    /// DOFs in `static_load`'s numbering.
    Dofs(Vec<usize>),
}

impl Serialize for NoiseAt {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::All => serializer.serialize_str("all"),
            Self::Dofs(d) => d.serialize(serializer),
        }
    }
}

impl<'de> Deserialize<'de> for NoiseAt {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = NoiseAt;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("\"all\" or a list of DOFs")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<NoiseAt, E> {
                match v {
                    "all" => Ok(NoiseAt::All),
                    other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<NoiseAt, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = seq.next_element()? {
                    out.push(v);
                }
                Ok(NoiseAt::Dofs(out))
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// The design crate's estimator of `sensors` and `estimator` on `model`;
/// `None` without them. Either one without the other is an error.
pub(super) fn estimator(
    sensors: Option<&SensorsConfig>,
    estimator: Option<&EstimatorConfig>,
    model: &Model,
) -> Result<Option<Estimator>, ConfigError> {
    let (s, e) = match (sensors, estimator) {
        (None, None) => return Ok(None),
        (Some(s), Some(e)) => (s, e),
        (Some(_), None) => {
            return Err(ConfigError::new(
                "estimator",
                "is required with `sensors`: the controller estimates the state from them",
            ))
        }
        (None, Some(_)) => {
            return Err(ConfigError::new(
                "sensors",
                "is required with `estimator`: what does the filter measure?",
            ))
        }
    };
    for (path, v) in [
        (
            "estimator.process_noise.force_std",
            e.process_noise.force_std,
        ),
        ("estimator.measurement_noise_std", e.measurement_noise_std),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ConfigError::new(
                path,
                format!("must be finite and > 0, got {v}"),
            ));
        }
    }
    let sensors = match (s.collocated, &s.dofs, s.kind) {
        (Some(kind), None, None) => Sensors::Collocated(model.collocated_outputs(kind.into())),
        (None, Some(dofs), Some(kind)) => Sensors::Fixed(
            model
                .dof_outputs("sensors.dofs", dofs, kind.into())
                .map_err(at_path)?,
        ),
        (None, Some(_), None) => {
            return Err(ConfigError::new(
                "sensors.kind",
                "is required with `dofs`: \"displacement\" or \"velocity\"",
            ))
        }
        (None, None, _) => {
            return Err(ConfigError::new(
                "sensors",
                "needs `collocated` or `dofs` (with `kind`)",
            ))
        }
        (Some(_), _, _) => {
            return Err(ConfigError::new(
                "sensors",
                "give either `collocated` or `dofs` with `kind`, not both",
            ))
        }
    };
    let at = match &e.process_noise.at {
        NoiseAt::All => None,
        NoiseAt::Dofs(d) => Some(d.as_slice()),
    };
    let process_noise = model
        .force_inputs("estimator.process_noise.at", at)
        .map_err(at_path)?;
    Ok(Some(Estimator {
        sensors,
        process_noise,
        force_std: e.process_noise.force_std,
        measurement_noise_std: e.measurement_noise_std,
    }))
}

/// A plant error whose field is already a JSON path, under that path.
fn at_path(e: PlantError) -> ConfigError {
    let text = e.to_string();
    match plant_field(&e) {
        Some(path) => {
            let message = text.strip_prefix(&format!("{path}: ")).unwrap_or(&text);
            ConfigError::new(path, message.to_string())
        }
        None => ConfigError::new("sensors", text),
    }
}
