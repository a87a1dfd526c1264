//! The files a config reads, listed from the config alone (no plant is
//! built). Every field that names a file is listed here, and only here, so
//! that what depends on a study's inputs (a shard part's digest,
//! [`crate::shard`]) covers a new one without being changed.

use super::schema::{Config, PlantConfig};

/// A file named in a config.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// The JSON path of the field that names it, e.g. `plant.fe_model.mass`.
    pub field: String,
    /// The name as written: relative to the config's folder unless absolute.
    pub name: String,
}

impl Config {
    /// Every file the study of this config reads, in the schema's field order.
    pub fn input_files(&self) -> Vec<InputFile> {
        let file = |field: &str, name: &str| InputFile {
            field: field.to_string(),
            name: name.to_string(),
        };
        // Exhaustive: a new plant kind has to say which files it reads.
        match &self.plant {
            PlantConfig::FeModel(f) => {
                let mut files = vec![
                    file("plant.fe_model.mass", &f.mass),
                    file("plant.fe_model.stiffness", &f.stiffness),
                    file("plant.fe_model.influence", &f.influence),
                ];
                files.extend(
                    f.damping
                        .as_deref()
                        .map(|c| file("plant.fe_model.damping", c)),
                );
                files
            }
            PlantConfig::Chain(_)
            | PlantConfig::SecondOrder(_)
            | PlantConfig::Beam(_)
            | PlantConfig::Plate(_) => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_fe_model_reads_its_matrices_and_a_chain_nothing() {
        let mut config = crate::config::parse(crate::PAPER_CONFIG).unwrap();
        assert_eq!(config.input_files(), []);
        let text = include_str!("../../../../docs/examples/membrane-fe-model.json");
        config = crate::config::parse(text).unwrap();
        let files: Vec<(String, String)> = config
            .input_files()
            .into_iter()
            .map(|f| (f.field, f.name))
            .collect();
        let expected = [
            ("plant.fe_model.mass", "membrane/M.mtx"),
            ("plant.fe_model.stiffness", "membrane/K.mtx"),
            ("plant.fe_model.influence", "membrane/F.mtx"),
        ];
        let expected: Vec<(String, String)> = expected
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        assert_eq!(files, expected);
        if let PlantConfig::FeModel(f) = &mut config.plant {
            f.damping = Some("C.mtx".into());
        }
        let last = config.input_files().pop().unwrap();
        assert_eq!(
            (last.field.as_str(), last.name.as_str()),
            ("plant.fe_model.damping", "C.mtx")
        );
    }
}
