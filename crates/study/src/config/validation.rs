//! `validation` and `rank_by`: the schema of a spillover check (the
//! validation model is built by `validate`).

use serde::de::{Deserializer, Visitor};
use serde::{Deserialize, Serialize};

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
