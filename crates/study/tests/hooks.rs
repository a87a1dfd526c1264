//! The library hooks of a study: an `fe_model`'s matrices given in memory
//! (`Study::with_matrices`) and an extra criterion (`Study::with_extra_criterion`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use quell_criterion::{Criterion, Design, QuadraticCost};
use quell_study::config::{self, Matrices};
use quell_study::{Study, PAPER_CONFIG};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples")
}

#[test]
fn matrices_in_memory_are_the_files() {
    let path = examples().join("membrane-fe-model.json");
    let from_files = Study::from_file(&path).unwrap();
    let mut matrices = Matrices::new();
    for (field, file) in [("mass", "M"), ("stiffness", "K"), ("influence", "F")] {
        let m = quell_mtx::read(&examples().join(format!("membrane/{file}.mtx"))).unwrap();
        matrices.insert(field.into(), m);
    }
    // The config's names point nowhere: the matrices given are used instead.
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("membrane/", "nowhere/");
    let in_memory =
        Study::with_matrices(config::parse(&text).unwrap(), &examples(), &matrices).unwrap();
    for locations in [[1, 2], [3, 8]] {
        let (a, b) = (
            from_files.design(&locations).unwrap(),
            in_memory.design(&locations).unwrap(),
        );
        assert_eq!(a.lqr.k, b.lqr.k);
        assert_eq!(a.cost, b.cost);
    }
    // Without them, the missing files are the error.
    let e = Study::with_matrices(config::parse(&text).unwrap(), &examples(), &Matrices::new())
        .err()
        .unwrap();
    assert_eq!(e.path, "plant.fe_model.mass");
}

#[test]
fn matrices_need_an_fe_model_and_known_fields() {
    let m = quell_mtx::read(&examples().join("membrane/M.mtx")).unwrap();
    let paper = || config::parse(PAPER_CONFIG).unwrap();
    let one = |field: &str| Matrices::from([(field.to_string(), m.clone())]);
    let e = Study::with_matrices(paper(), Path::new("."), &one("mass"))
        .err()
        .unwrap();
    assert_eq!(e.path, "plant");
    let e = Study::with_matrices(paper(), Path::new("."), &one("masses"))
        .err()
        .unwrap();
    assert_eq!(e.path, "plant.fe_model");
    assert!(e.message.contains("`masses`"), "{e}");
}

/// 2 x₀ᵀ P x₀, named `twice`.
struct Twice;

impl Criterion for Twice {
    fn name(&self) -> &str {
        "twice"
    }
    fn evaluate(&self, d: &Design<'_>) -> quell_criterion::Result<f64> {
        Ok(2.0 * QuadraticCost.evaluate(d)?)
    }
}

#[test]
fn an_extra_criterion_is_reported_beside_the_configs() {
    let text = PAPER_CONFIG.replacen(
        "\"criterion\": \"sum_abs_displacement\"",
        "\"criterion\": \"sum_abs_displacement\", \"criteria\": [\"quadratic_cost\"]",
        1,
    );
    let study = Study::from_json(&text)
        .unwrap()
        .with_extra_criterion(Box::new(Twice));
    let results = study.run(None).unwrap();
    assert_eq!(results.evaluated.len(), 3);
    for e in &results.evaluated {
        let qc = e.criteria["quadratic_cost"].unwrap();
        // x₀ᵀ P x₀ from the placement's P: P₁₁ · 1e-6 for x₀ = (1e-3, 0, 0, 0).
        let p = study.design(&e.locations).unwrap().lqr.p;
        assert!((qc - p[(0, 0)] * 1e-6).abs() <= 1e-12 * qc);
        assert_eq!(e.criteria["twice"], Some(2.0 * qc));
    }
    // The ranking criterion is unchanged: the paper's best is location 3.
    assert_eq!(results.best.unwrap().locations, [3]);
}
