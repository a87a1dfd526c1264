//! `validation` and `rank_by`: the schema of a spillover check, and the
//! plant config of the validation model (the same structure with more
//! modes), checked under the JSON paths.

use serde::de::{Deserializer, Visitor};
use serde::{Deserialize, Serialize};

use super::schema::{DampingRatio, PlantConfig};
use crate::ConfigError;

/// `validation`: run every placement's controller on more modes.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationConfig {
    /// N > `modes`, or `"all"` (an FE model's every mode).
    pub modes: ValidationModes,
}

/// `validation.modes`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValidationModes {
    /// N modes.
    Count(usize),
    /// `"all"`: every mode of the FE model.
    All,
}

/// `rank_by`: what the search ranks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RankBy {
    /// J on the design model.
    Nominal,
    /// J on the validation model (the default with `validation`).
    Validation,
}

impl Serialize for ValidationModes {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::All => serializer.serialize_str("all"),
            Self::Count(n) => serializer.serialize_u64(*n as u64),
        }
    }
}

impl<'de> Deserialize<'de> for ValidationModes {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = ValidationModes;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a number of modes or \"all\"")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<ValidationModes, E> {
                usize::try_from(v)
                    .map(ValidationModes::Count)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<ValidationModes, E> {
                match v {
                    "all" => Ok(ValidationModes::All),
                    other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
                }
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// Most DOFs `"all"` takes (every mode of an FE model, in modal coordinates).
pub const MAX_ALL_MODES: usize = quell_plant::MAX_DOF;

/// The plant config of the validation model: the same structure with
/// N modes (a per-mode damping list extended by its last ratio); `dofs`
/// is the FE model's size, for `"all"`. Chains, second-order plants and
/// unreduced FE models are their own full model: an error.
pub(super) fn validation_plant(
    plant: &PlantConfig,
    v: &ValidationConfig,
    dofs: usize,
) -> Result<PlantConfig, ConfigError> {
    let full = |what: &str| {
        ConfigError::new(
            "validation",
            format!(
                "{what} is already its own full model: there are no truncated modes to put back"
            ),
        )
    };
    let (kept, out) = match plant {
        PlantConfig::Chain(_) => return Err(full("a chain")),
        PlantConfig::SecondOrder(_) => return Err(full("a second_order plant")),
        PlantConfig::FeModel(f) if f.modes.is_none() => return Err(full("an unreduced fe_model")),
        PlantConfig::Beam(b) => (b.modes, plant.clone()),
        PlantConfig::FeModel(f) => (f.modes.unwrap_or(dofs), plant.clone()),
    };
    let big = match v.modes {
        ValidationModes::Count(n) => n,
        ValidationModes::All => match plant {
            PlantConfig::FeModel(_) if dofs <= MAX_ALL_MODES => dofs,
            PlantConfig::FeModel(_) => {
                return Err(ConfigError::new(
                    "validation.modes",
                    format!("\"all\" takes at most {MAX_ALL_MODES} DOFs, the model has {dofs}"),
                ))
            }
            _ => {
                return Err(ConfigError::new(
                    "validation.modes",
                    "\"all\" is for an fe_model; give a beam's number of modes",
                ))
            }
        },
    };
    if big <= kept {
        return Err(ConfigError::new(
            "validation.modes",
            format!("must be more than the {kept} modes the controller is designed on, got {big}"),
        ));
    }
    if big > dofs {
        return Err(ConfigError::new(
            "validation.modes",
            format!("the structure has {dofs} DOFs (modes), got {big}"),
        ));
    }
    let extend = |d: &DampingRatio| match d {
        DampingRatio::PerMode(list) => {
            let mut l = list.clone();
            let last = l.last().copied().unwrap_or(0.0);
            l.resize(big, last);
            DampingRatio::PerMode(l)
        }
        uniform => uniform.clone(),
    };
    Ok(match out {
        PlantConfig::Beam(mut b) => {
            b.modes = big;
            b.damping_ratio = extend(&b.damping_ratio);
            PlantConfig::Beam(b)
        }
        PlantConfig::FeModel(mut f) => {
            f.modes = Some(big);
            f.damping_ratio = f.damping_ratio.as_ref().map(extend);
            PlantConfig::FeModel(f)
        }
        other => other,
    })
}
