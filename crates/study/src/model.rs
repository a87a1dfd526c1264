//! The structural model a study controls, whatever the config's plant kind:
//! quell-plant's [`Model`] (system in the controller's coordinates,
//! displacement map D, labels, modes, beam layout), built from the config by
//! [`PlantConfig::build`](crate::config::PlantConfig::build).

pub use quell_plant::{
    BeamLayout, Model, ModelKind, ModelSummary, PlateLayout, WrittenOutputs, MAX_WRITTEN_OUTPUTS,
};
