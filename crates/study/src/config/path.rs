//! The JSON path and message of a serde error, shared by the readers of the
//! config (`parse`) and of its `search` object (`search`).

use serde::de::DeserializeOwned;

use quell_plant::PlantError;

use crate::ConfigError;

/// Reads `value` as a `T`; an error's path is under `base` (e.g. `search.population`).
pub(super) fn at<T: DeserializeOwned>(
    base: &str,
    value: serde_json::Value,
) -> Result<T, ConfigError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = json_path(base, &e.path().to_string());
        ConfigError::new(path, describe(e.inner()))
    })
}

/// `base` joined with serde_path_to_error's path; `.` for the whole document.
/// A trailing `?` (a map key not yet read, e.g. in a syntax error) is dropped.
pub(super) fn json_path(base: &str, path: &str) -> String {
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
pub(super) fn describe(e: &serde_json::Error) -> String {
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

/// The field a plant error names (with its index for an entry of a list), as
/// its message begins; `None` for errors of the plant as a whole.
pub(super) fn plant_field(e: &PlantError) -> Option<String> {
    match e {
        PlantError::Parameter { field, index, .. }
        | PlantError::NotIn {
            field,
            index: Some(index),
            ..
        }
        | PlantError::Repeated { field, index, .. } => Some(format!("{field}[{index}]")),
        PlantError::Length { field, .. }
        | PlantError::Value { field, .. }
        | PlantError::Shape { field, .. }
        | PlantError::Matrix { field, .. }
        | PlantError::Choice { field, .. }
        | PlantError::TooMany { field, .. }
        | PlantError::SplitCluster { field, .. }
        | PlantError::TooManyDofs { field, .. }
        | PlantError::ModeCount { field, .. }
        | PlantError::NotIn {
            field, index: None, ..
        }
        | PlantError::NoEntries { field, .. }
        | PlantError::HeldNode { field, .. }
        | PlantError::NotHeld { field }
        | PlantError::StaticDeflection { field, .. }
        | PlantError::RatioCount { field, .. }
        | PlantError::IndexOutOfRange { field, .. } => Some((*field).to_string()),
        PlantError::Empty
        | PlantError::LocationOutOfRange { .. }
        | PlantError::RepeatedLocation { .. }
        | PlantError::Eigensolver(_)
        | PlantError::Modes(_) => None,
    }
}
