//! Massless DOFs condensed statically (K̃ = K_mm − K_ms K_ss⁻¹ K_sm).
//!
//! * The Harwell–Boeing oil rig (`tests/fixtures/hb`, see its README):
//!   BCSSTK04/BCSSTM04, 132 DOFs of which 66 (the rotations) have no mass,
//!   must give the frequencies of BCSSTK02, the same rig statically
//!   condensed (66 DOFs), to 1e-9: SciPy's `eigh` of BCSSTK02 with the
//!   masses of BCSSTM04 (`reference.json`, `scripts/fixtures/harwell_boeing.py`).
//!   The two files are independent roundings of the model (12 digits each),
//!   which is why 1e-9 and not 1e-12.
//! * The mode shapes on all 132 DOFs (massless ones recovered statically)
//!   satisfy the uncondensed K φ = λ M φ.
//! * The sparse path (more than 400 DOFs with mass): a lumped-mass
//!   cantilever whose rotations are massless, against a dense Schur
//!   complement and the dense eigensolver here.
//! * Refusals: any other singular M (naming the file), a massless DOF no
//!   stiffness holds, damping on a massless DOF, an output on a massless DOF
//!   when the inputs load massless DOFs.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use faer::sparse::SparseColMat;
use faer::{linalg::solvers::Solve, Mat, Side};
use quell::linalg::eigh_generalized;
use quell::plant::fe::{FeDamping, FeModelSpec, MassMatrix};
use quell::study::Study;
use serde_json::{json, Value};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/hb")
}

fn reference() -> Value {
    serde_json::from_str(&std::fs::read_to_string(fixtures().join("reference.json")).unwrap())
        .unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A study of the oil rig, its config's `fe_model` extended by `extra`.
fn rig(name: &str, extra: Value) -> Result<Study, quell::study::ConfigError> {
    let dir = std::env::temp_dir().join(format!("quell-rig-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut fe = json!({
        "mass": fixtures().join("bcsstm04.mtx"),
        "stiffness": fixtures().join("bcsstk04.mtx"),
        "influence": fixtures().join("F.mtx"),
        "damping_ratio": 0.02
    });
    for (k, v) in extra.as_object().unwrap() {
        fe[k] = v.clone();
    }
    let config = json!({
        "plant": {"fe_model": fe},
        "actuators": {"candidates": [1, 2, 3], "count": 1},
        "control": {"dt": 1e-2, "q": "energy", "r": 1e-3},
        "simulation": {"horizon": 1.0, "initial_state": {"mode": 1, "peak_displacement": 1e-2}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    });
    let path = dir.join("config.json");
    std::fs::write(&path, config.to_string()).unwrap();
    Study::from_file(&path)
}

fn assert_rel(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * w.abs(),
            "{what}[{i}]: {g} vs {w}: {:e}",
            (g - w).abs() / w.abs()
        );
    }
}

#[test]
fn bcsstk04_condensed_gives_bcsstk02_frequencies() {
    let r = reference();
    let want = floats(&r["bcsstk02_hz"]);
    let massless: Vec<usize> = r["massless_dofs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(massless.len(), 66);

    // Unreduced: every mode of the 66 DOFs with mass.
    let study = rig("full", json!({})).unwrap();
    let model = study.model();
    assert_eq!((model.dofs, model.coordinates()), (132, 66));
    assert_eq!(model.condensed_dofs, massless);
    assert_rel(&model.natural_frequencies_hz, &want, 1e-9, "unreduced");
    // Default outputs: the DOFs with mass, in the file's numbering.
    assert_eq!(model.displacement_labels.len(), 66);
    assert_eq!(model.displacement_labels[3], "x7");
    let summary = model.summary();
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["condensed_dofs"].as_array().unwrap().len(), 66);
    assert_eq!(json["condensed_dofs"][0], 4);

    // Reduced to 10 modes (the dense path: 66 ≤ 400).
    let study = rig("reduced", json!({"modes": 10})).unwrap();
    assert_rel(
        &study.model().natural_frequencies_hz,
        &want[..10],
        1e-9,
        "reduced",
    );
    assert_eq!(study.model().condensed_dofs, massless);
    // A placement designs and runs on the condensed model.
    let results = study.run(None).unwrap();
    assert!(results.best.is_some());
    assert_eq!(
        results.model.condensed_dofs.len(),
        66,
        "results.json model.condensed_dofs"
    );
}

/// Every DOF an output (rotations recovered statically): the lifted modes
/// satisfy the 132-DOF pencil, K φ = λ M φ, and a massless DOF's output is
/// −K_ss⁻¹ K_sm of the others.
#[test]
fn modes_on_every_dof_satisfy_the_uncondensed_pencil() {
    let all: Vec<usize> = (1..=132).collect();
    let study = rig("every-dof", json!({"displacement_dofs": all})).unwrap();
    let model = study.model();
    let phi = &model.mode_displacements; // 132 × 66, the file's DOFs
    assert_eq!((phi.nrows(), phi.ncols()), (132, 66));
    let k = quell::mtx::read(&fixtures().join("bcsstk04.mtx"))
        .unwrap()
        .to_dense();
    let m = quell::mtx::read(&fixtures().join("bcsstm04.mtx"))
        .unwrap()
        .to_dense();
    let k_norm = (0..132)
        .map(|j| (0..132).map(|i| k[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    for (j, f) in model.natural_frequencies_hz.iter().enumerate() {
        let lambda = (2.0 * PI * f).powi(2);
        let v = phi.col(j).to_owned();
        let res = &k * &v - (&m * &v) * faer::Scale(lambda);
        let rel = res.norm_l2() / (k_norm * v.norm_l2());
        assert!(rel < 1e-12, "mode {}: ‖Kφ − λMφ‖ = {rel:e}", j + 1);
    }
}

/// A static load on a massless DOF (a moment): the condensed model's rest
/// state is the DOFs with mass of K⁻¹f on the full model.
#[test]
fn a_static_moment_on_a_massless_dof() {
    let k = quell::mtx::read(&fixtures().join("bcsstk04.mtx"))
        .unwrap()
        .to_dense();
    let study = rig("moment", json!({})).unwrap();
    let model = study.model();
    let spec_mass = quell::mtx::read(&fixtures().join("bcsstm04.mtx"))
        .unwrap()
        .to_sparse()
        .unwrap();
    let spec_k = quell::mtx::read(&fixtures().join("bcsstk04.mtx"))
        .unwrap()
        .to_sparse()
        .unwrap();
    let f = quell::mtx::read(&fixtures().join("F.mtx"))
        .unwrap()
        .to_dense();
    let built = FeModelSpec {
        mass: MassMatrix::new(spec_mass.as_ref()).unwrap(),
        stiffness: spec_k.as_ref(),
        influence: f.as_ref(),
        damping: FeDamping::Ratios(vec![0.02]),
        modes: None,
        displacement_dofs: None,
        static_load: Some(quell::plant::PointLoad { at: 5, force: 1e3 }),
        rigid_body_modes: Default::default(),
    }
    .build()
    .unwrap();
    let q = built.static_state.unwrap();
    let mut rhs = Mat::zeros(132, 1);
    rhs[(4, 0)] = 1e3;
    let w = k.llt(Side::Lower).unwrap().solve(&rhs);
    let kept: Vec<usize> = (0..132).filter(|d| d % 6 < 3).collect();
    assert_eq!(q.len(), 66);
    let scale = kept.iter().fold(0.0f64, |s, &d| s.max(w[(d, 0)].abs()));
    for (i, &d) in kept.iter().enumerate() {
        assert!((q[i] - w[(d, 0)]).abs() <= 1e-10 * scale, "DOF {}", d + 1);
    }
    assert_eq!(model.coordinates(), 66);
}

/// A clamped-free beam of `e` elements on an elastic foundation (so that
/// λ_max/λ₁ stays near 1e5 and a dense eigensolver is a fair reference),
/// lumped masses on w, none on θ: K, M (2e × 2e, DOFs w₁ θ₁ … w_e θ_e) dense.
fn lumped_beam(e: usize) -> (Mat<f64>, Mat<f64>) {
    let (l, ei, rho_a) = (1.0 / e as f64, 2.0, 3.0);
    let n = 2 * e;
    let mut k = Mat::zeros(n, n);
    let mut m = Mat::zeros(n, n);
    let ke = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    for el in 0..e {
        // Element el joins nodes el and el + 1; node 0 is clamped.
        let dofs: [Option<usize>; 4] = if el == 0 {
            [None, None, Some(0), Some(1)]
        } else {
            [
                Some(2 * el - 2),
                Some(2 * el - 1),
                Some(2 * el),
                Some(2 * el + 1),
            ]
        };
        for a in 0..4 {
            for b in 0..4 {
                if let (Some(i), Some(j)) = (dofs[a], dofs[b]) {
                    k[(i, j)] += ei / l.powi(3) * ke[a][b];
                }
            }
        }
        for i in [dofs[0], dofs[2]].into_iter().flatten() {
            m[(i, i)] += 0.5 * rho_a * l;
            k[(i, i)] += 0.5 * 1e6 * rho_a * l;
        }
    }
    (k, m)
}

fn sparse(a: &Mat<f64>) -> SparseColMat<usize, f64> {
    quell_test_support::sparse(a.as_ref())
}

/// 450 DOFs with mass (> 400): the condensed model goes to Lanczos; its
/// lowest modes match the dense Schur complement's (eigh, refined by
/// subspace iteration) to 1e-10.
#[test]
fn the_sparse_path_condenses_too() {
    let e = 450;
    let (k, m) = lumped_beam(e);
    let (ks, ms) = (sparse(&k), sparse(&m));
    let f = Mat::from_fn(2 * e, 1, |i, _| f64::from(u8::from(i == 2 * e - 2)));
    let built = FeModelSpec {
        mass: MassMatrix::new(ms.as_ref()).unwrap(),
        stiffness: ks.as_ref(),
        influence: f.as_ref(),
        damping: FeDamping::Ratios(vec![0.01]),
        modes: Some(6),
        displacement_dofs: Some(&[2 * e - 1, 2 * e]),
        static_load: None,
        rigid_body_modes: Default::default(),
    }
    .build()
    .unwrap();
    let model = built.model;
    assert_eq!(model.condensed_dofs.len(), e);
    // Dense reference: K̃ = K_ww − K_wθ K_θθ⁻¹ K_θw.
    let w: Vec<usize> = (0..e).map(|i| 2 * i).collect();
    let t: Vec<usize> = (0..e).map(|i| 2 * i + 1).collect();
    let pick = |a: &Mat<f64>, r: &[usize], c: &[usize]| {
        Mat::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])])
    };
    let k_tt = pick(&k, &t, &t);
    let x = k_tt.llt(Side::Lower).unwrap().solve(&pick(&k, &t, &w));
    let kc = pick(&k, &w, &w) - pick(&k, &w, &t) * &x;
    let mc = pick(&m, &w, &w);
    // eigh alone is good to about u·λ_max/λ₁; subspace steps refine it.
    let pairs = eigh_generalized(kc.as_ref(), mc.as_ref(), 8).unwrap();
    let pairs = quell::plant::refine(kc.as_ref(), mc.as_ref(), &pairs, 6).unwrap();
    let want: Vec<f64> = pairs
        .values
        .iter()
        .take(6)
        .map(|l| l.sqrt() / (2.0 * PI))
        .collect();
    assert_rel(&model.natural_frequencies_hz, &want, 1e-10, "sparse path");
    // The tip's w and θ (θ massless, recovered statically) of mode 1 match
    // the dense eigenvector, up to sign, as far as a vector with a relative
    // gap of 3e-4 to the next is determined (u·‖K‖/(λ₂ − λ₁) ≈ 1e-7).
    let v = pairs.vectors.col(0);
    let tip_w = v[e - 1];
    let tip_theta = -(0..e).map(|j| x[(e - 1, j)] * v[j]).sum::<f64>();
    let d = &model.mode_displacements;
    let sign = (d[(0, 0)] / tip_w).signum();
    assert!(
        (d[(0, 0)] - sign * tip_w).abs() < 1e-6 * tip_w.abs(),
        "{} vs {tip_w}",
        d[(0, 0)]
    );
    assert!((d[(1, 0)] - sign * tip_theta).abs() < 1e-6 * tip_theta.abs());
}

#[test]
fn other_singular_masses_and_uncondensable_models_are_refused() {
    // A singular M with no zero row names the mass file.
    let dir = std::env::temp_dir().join(format!("quell-rig-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // m₂₁ = m₁₁ = m₂₂ makes rows 1 and 2 equal: singular, but no zero row.
    let text = std::fs::read_to_string(fixtures().join("bcsstm04.mtx"))
        .unwrap()
        .replace("132 132 132\n", "132 132 133\n2 1 0.09213858051\n");
    let bad = dir.join("M_singular.mtx");
    std::fs::write(&bad, text).unwrap();
    let Err(e) = rig("bad-mass", json!({"mass": bad})) else {
        panic!("a singular M was accepted")
    };
    assert_eq!(e.path, "plant.fe_model.mass");
    assert!(e.message.contains("M_singular.mtx"), "{}", e.message);
    assert!(
        e.message
            .contains("singular only through DOFs with no mass"),
        "{}",
        e.message
    );

    // An output on a massless DOF while an input loads a massless DOF.
    let f = dir.join("F_moment.mtx");
    std::fs::write(
        &f,
        "%%MatrixMarket matrix coordinate real general\n132 3 3\n4 1 1\n1 2 1\n7 3 1\n",
    )
    .unwrap();
    let Err(e) = rig(
        "feedthrough",
        json!({"influence": f, "displacement_dofs": [1, 4]}),
    ) else {
        panic!("an output with feedthrough was accepted")
    };
    assert_eq!(e.path, "plant.fe_model.displacement_dofs");
    assert!(e.message.contains("DOF 4 has no mass"), "{}", e.message);
    // The same input with outputs on DOFs with mass is fine (F̃ = LᵀF).
    assert!(rig("moment-input", json!({"influence": f})).is_ok());
}

#[test]
fn damping_or_no_stiffness_on_a_massless_dof_is_refused() {
    // K with its last DOF held by nothing, M without mass there.
    let mut k = Mat::<f64>::identity(3, 3);
    k[(2, 2)] = 0.0;
    let mut m = Mat::<f64>::identity(3, 3);
    m[(2, 2)] = 0.0;
    let (ks, ms) = (sparse(&k), sparse(&m));
    let f = Mat::from_fn(3, 1, |i, _| f64::from(u8::from(i == 0)));
    let spec = |damping| FeModelSpec {
        mass: MassMatrix::new(ms.as_ref()).unwrap(),
        stiffness: ks.as_ref(),
        influence: f.as_ref(),
        damping,
        modes: None,
        displacement_dofs: None,
        static_load: None,
        rigid_body_modes: Default::default(),
    };
    let e = spec(FeDamping::Ratios(vec![0.01])).build().unwrap_err();
    assert!(
        e.to_string().starts_with("stiffness: the 1 massless DOFs"),
        "{e}"
    );

    // Held now, but damped where it has no mass.
    k[(2, 2)] = 1.0;
    let ks = sparse(&k);
    let c = sparse(&Mat::<f64>::identity(3, 3));
    let e = FeModelSpec {
        stiffness: ks.as_ref(),
        ..spec(FeDamping::Matrix(c.as_ref()))
    }
    .build()
    .unwrap_err();
    assert!(
        e.to_string().starts_with("damping: damps a massless DOF"),
        "{e}"
    );
}
