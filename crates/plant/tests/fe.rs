//! The FE builder (`quell_plant::fe`) on matrices whose modes are known
//! from the dense generalized eigensolver: a small chain (dense reduction,
//! and unreduced) and a 460-DOF membrane (shift-invert Lanczos); static
//! deflections against K⁻¹f solved here; every refused input naming its field.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use quell_linalg::eigh_generalized;
use quell_plant::fe::{FeDamping, FeModelSpec, MassMatrix, DENSE_EIGEN_LIMIT};
use quell_plant::{BuiltModel, Chain, ModelKind, PlantError, PointLoad};

use quell_test_support::sparse;

/// A six-mass chain between walls, masses and springs all different (no
/// degenerate modes), as dense (K, M).
fn chain() -> (Mat<f64>, Mat<f64>) {
    let system = Chain {
        masses: vec![1.0, 2.0, 1.5, 0.7, 1.2, 0.9],
        stiffness: vec![900.0, 500.0, 700.0, 650.0, 800.0, 450.0, 600.0],
        damping: vec![0.0; 7],
    }
    .build()
    .unwrap();
    (system.stiffness().to_owned(), system.mass().to_owned())
}

/// A membrane on a 20×23 grid of interior nodes (460 DOFs, above
/// DENSE_EIGEN_LIMIT), edges held, different tensions along x and y and an
/// uneven lumped mass, as dense (K, M).
fn membrane() -> (Mat<f64>, Mat<f64>) {
    let (nx, ny) = (20, 23);
    let n = nx * ny;
    let (tx, ty) = (1.0, 1.37);
    let mut k = Mat::zeros(n, n);
    let mut m = Mat::zeros(n, n);
    for j in 0..ny {
        for i in 0..nx {
            let p = i + nx * j;
            k[(p, p)] = 2.0 * tx + 2.0 * ty;
            if i + 1 < nx {
                k[(p, p + 1)] = -tx;
                k[(p + 1, p)] = -tx;
            }
            if j + 1 < ny {
                k[(p, p + nx)] = -ty;
                k[(p + nx, p)] = -ty;
            }
            m[(p, p)] = 1.0 + 0.5 * ((7 * p) % 11) as f64 / 11.0;
        }
    }
    (k, m)
}

/// F: unit loads at the given DOFs (0-based), one location each.
fn influence(n: usize, at: &[usize]) -> Mat<f64> {
    Mat::from_fn(n, at.len(), |i, j| f64::from(u8::from(at[j] == i)))
}

fn build(
    k: &Mat<f64>,
    m: &Mat<f64>,
    modes: Option<usize>,
    damping: FeDamping<'_>,
    load: Option<PointLoad>,
) -> Result<BuiltModel, PlantError> {
    let (ks, ms) = (sparse(k.as_ref()), sparse(m.as_ref()));
    let f = influence(k.nrows(), &[0, 2]);
    FeModelSpec {
        mass: MassMatrix::new(ms.as_ref())?,
        stiffness: ks.as_ref(),
        influence: f.as_ref(),
        damping,
        modes,
        displacement_dofs: None,
        static_load: load,
        rigid_body_modes: Default::default(),
    }
    .build()
}

/// √λ / 2π of the dense solver's lowest `count` pairs.
fn dense_hz(k: &Mat<f64>, m: &Mat<f64>, count: usize) -> Vec<f64> {
    let pairs = eigh_generalized(k.as_ref(), m.as_ref(), count).unwrap();
    pairs.values.iter().map(|l| l.sqrt() / (2.0 * PI)).collect()
}

fn assert_close(got: &[f64], want: &[f64], rel: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let scale = want.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= rel * scale,
            "{what}[{i}]: {g} vs {w} (scale {scale})"
        );
    }
}

/// η = Φᵀ M K⁻¹ f, with Φ the model's D (every DOF an output) and K⁻¹f by a
/// dense Cholesky here.
fn projected_static(k: &Mat<f64>, m: &Mat<f64>, phi: &Mat<f64>, dof: usize, f: f64) -> Vec<f64> {
    let mut rhs = Mat::zeros(k.nrows(), 1);
    rhs[(dof, 0)] = f;
    let w = k.llt(Side::Lower).unwrap().solve(&rhs);
    let eta = phi.transpose() * (m * &w);
    (0..eta.nrows()).map(|i| eta[(i, 0)]).collect()
}

#[test]
fn small_chain_reduced_densely_has_the_dense_frequencies() {
    let (k, m) = chain();
    let load = PointLoad { at: 4, force: 2.5 };
    let built = build(&k, &m, Some(3), FeDamping::Ratios(vec![0.02]), Some(load)).unwrap();
    let model = &built.model;
    assert_eq!(model.kind, ModelKind::FeModel);
    assert!(model.modal);
    assert_eq!(model.dofs, 6);
    assert_eq!(model.coordinates(), 3);
    assert_eq!(
        model.displacement_labels,
        ["x1", "x2", "x3", "x4", "x5", "x6"]
    );
    assert_close(
        &model.natural_frequencies_hz,
        &dense_hz(&k, &m, 3),
        1e-10,
        "frequencies",
    );
    // M = I, K = Ω², C = 2ζΩ.
    let s = &model.system;
    for i in 0..3 {
        let omega = 2.0 * PI * model.natural_frequencies_hz[i];
        assert!((s.stiffness()[(i, i)] - omega * omega).abs() <= 1e-12 * omega * omega);
        assert!((s.damping()[(i, i)] - 2.0 * 0.02 * omega).abs() <= 1e-12 * omega);
        assert_eq!(s.mass()[(i, i)], 1.0);
    }
    // Static deflection at DOF 4 (1-based) projected on the kept modes.
    let want = projected_static(&k, &m, &model.displacement, 3, 2.5);
    assert_close(built.static_state.as_ref().unwrap(), &want, 1e-12, "η");
}

#[test]
fn small_chain_unreduced_keeps_every_mode_and_solves_k_inverse_f() {
    let (k, m) = chain();
    let load = PointLoad { at: 6, force: -1.0 };
    let built = build(&k, &m, None, FeDamping::Ratios(vec![0.01]), Some(load)).unwrap();
    let model = &built.model;
    assert!(!model.modal);
    assert_eq!(model.coordinates(), 6);
    assert_close(
        &model.natural_frequencies_hz,
        &dense_hz(&k, &m, 6),
        1e-10,
        "frequencies",
    );
    let mut f = Mat::zeros(6, 1);
    f[(5, 0)] = -1.0;
    let w = k.llt(Side::Lower).unwrap().solve(&f);
    let want: Vec<f64> = (0..6).map(|i| w[(i, 0)]).collect();
    assert_close(built.static_state.as_ref().unwrap(), &want, 1e-14, "q");
    // Modal damping in physical coordinates: Φᵀ C Φ = 2ζΩ.
    let phi = &model.modes;
    let modal_c = phi.transpose() * model.system.damping() * phi;
    for i in 0..6 {
        let omega = 2.0 * PI * model.natural_frequencies_hz[i];
        for j in 0..6 {
            let want = if i == j { 0.02 * omega } else { 0.0 };
            assert!((modal_c[(i, j)] - want).abs() < 1e-10, "({i}, {j})");
        }
    }
}

#[test]
fn large_membrane_goes_to_lanczos_with_the_dense_frequencies() {
    let (k, m) = membrane();
    let n = k.nrows();
    assert!(n > DENSE_EIGEN_LIMIT);
    // C = a K: its projection ΦᵀCΦ is a Λ.
    let a = 1e-3;
    let c = sparse(Mat::from_fn(n, n, |i, j| a * k[(i, j)]).as_ref());
    let load = PointLoad {
        at: 231,
        force: 2.0,
    };
    let built = build(&k, &m, Some(6), FeDamping::Matrix(c.as_ref()), Some(load)).unwrap();
    let model = &built.model;
    assert_eq!(model.dofs, n);
    assert_eq!(model.coordinates(), 6);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert_close(
        &model.natural_frequencies_hz,
        &dense_hz(&k, &m, 6),
        1e-10,
        "frequencies",
    );
    let s = &model.system;
    for i in 0..6 {
        let lambda = s.stiffness()[(i, i)];
        assert!((s.damping()[(i, i)] - a * lambda).abs() <= 1e-9 * a * lambda);
    }
    let want = projected_static(&k, &m, &model.displacement, 230, 2.0);
    assert_close(built.static_state.as_ref().unwrap(), &want, 1e-10, "η");
}

#[test]
fn displacement_dofs_pick_rows_of_the_modes_in_their_order() {
    let (k, m) = chain();
    let (ks, ms) = (sparse(k.as_ref()), sparse(m.as_ref()));
    let f = influence(6, &[1]);
    let spec = |dofs: Option<&'static [usize]>| FeModelSpec {
        mass: MassMatrix::new(ms.as_ref()).unwrap(),
        stiffness: ks.as_ref(),
        influence: f.as_ref(),
        damping: FeDamping::Ratios(vec![0.0]),
        modes: Some(2),
        displacement_dofs: dofs,
        static_load: None,
        rigid_body_modes: Default::default(),
    };
    let all = spec(None).build().unwrap().model;
    let some = spec(Some(&[5, 2])).build().unwrap().model;
    assert_eq!(some.displacement_labels, ["x5", "x2"]);
    for j in 0..2 {
        assert_eq!(some.displacement[(0, j)], all.displacement[(4, j)]);
        assert_eq!(some.displacement[(1, j)], all.displacement[(1, j)]);
    }
}

#[test]
fn every_refused_input_names_its_field() {
    let (k, m) = chain();
    let (ks, ms) = (sparse(k.as_ref()), sparse(m.as_ref()));
    let f = influence(6, &[0]);
    let base = || FeModelSpec {
        mass: MassMatrix::new(ms.as_ref()).unwrap(),
        stiffness: ks.as_ref(),
        influence: f.as_ref(),
        damping: FeDamping::Ratios(vec![0.02]),
        modes: Some(2),
        displacement_dofs: None,
        static_load: None,
        rigid_body_modes: Default::default(),
    };
    let refused = |spec: FeModelSpec<'_>| spec.build().unwrap_err().to_string();

    for (modes, message) in [
        (0, "modes: must be in 1 … 6 (the model has 6 DOFs), got 0"),
        (7, "modes: must be in 1 … 6 (the model has 6 DOFs), got 7"),
    ] {
        let spec = FeModelSpec {
            modes: Some(modes),
            ..base()
        };
        assert_eq!(refused(spec), message);
    }
    let e = FeModelSpec {
        modes: Some(0),
        ..base()
    }
    .build()
    .unwrap_err();
    assert!(matches!(
        e,
        PlantError::ModeCount {
            field: "modes",
            max: 6,
            dofs: Some(6),
            got: 0
        }
    ));

    let dofs = |d: &'static [usize]| FeModelSpec {
        displacement_dofs: Some(d),
        ..base()
    };
    assert_eq!(
        refused(dofs(&[])),
        "displacement_dofs: needs at least one DOF"
    );
    assert_eq!(
        refused(dofs(&[1, 0])),
        "displacement_dofs[1]: must be a DOF in 1 … 6, got 0"
    );
    assert_eq!(
        refused(dofs(&[3, 7])),
        "displacement_dofs[1]: must be a DOF in 1 … 6, got 7"
    );
    assert_eq!(
        refused(dofs(&[2, 4, 2])),
        "displacement_dofs[2]: DOF 2 is listed twice"
    );

    let load = |at| FeModelSpec {
        static_load: Some(PointLoad { at, force: 1.0 }),
        rigid_body_modes: Default::default(),
        ..base()
    };
    assert_eq!(
        refused(load(0)),
        "static_load.node: must be a DOF in 1 … 6, got 0"
    );
    assert_eq!(
        refused(load(7)),
        "static_load.node: must be a DOF in 1 … 6, got 7"
    );

    let small = sparse(k.submatrix(0, 0, 5, 5));
    assert_eq!(
        refused(FeModelSpec {
            stiffness: small.as_ref(),
            ..base()
        }),
        "stiffness: expected 6×6, got 5×5"
    );
    let c = sparse(k.submatrix(0, 0, 5, 5));
    assert_eq!(
        refused(FeModelSpec {
            damping: FeDamping::Matrix(c.as_ref()),
            ..base()
        }),
        "damping: expected 6×6, got 5×5"
    );
    let f5 = influence(5, &[0]);
    assert!(refused(FeModelSpec {
        influence: f5.as_ref(),
        ..base()
    })
    .starts_with("influence: expected 6×1"));

    // Unreduced: one ratio or one per DOF.
    assert_eq!(
        refused(FeModelSpec {
            modes: None,
            damping: FeDamping::Ratios(vec![0.01, 0.02]),
            ..base()
        }),
        "damping_ratio: the unreduced model has 6 modes: give one ratio, or 6, got 2"
    );
    // Reduced: one per kept mode.
    assert!(refused(FeModelSpec {
        damping: FeDamping::Ratios(vec![0.01, 0.02, 0.03]),
        ..base()
    })
    .starts_with("damping_ratio: "));
    assert!(refused(FeModelSpec {
        modes: None,
        damping: FeDamping::Ratios(vec![1.5]),
        ..base()
    })
    .starts_with("damping_ratio: must be finite, ≥ 0 and < 1"));
}

#[test]
fn a_mass_that_is_not_positive_definite_is_refused_by_name() {
    // Singular, but not through a massless DOF (no zero row): refused. A
    // zero row and column is a massless DOF, condensed (tests/reference_massless.rs).
    let mut m = Mat::<f64>::identity(3, 3);
    m[(0, 1)] = 1.0;
    m[(1, 0)] = 1.0;
    let ms = sparse(m.as_ref());
    let e = MassMatrix::new(ms.as_ref()).unwrap_err();
    assert!(
        matches!(&e, PlantError::Matrix { field: "mass", rule } if rule.starts_with("must be positive definite")),
        "{e}"
    );
    let rect = sparse(Mat::<f64>::identity(3, 2).as_ref());
    assert_eq!(
        MassMatrix::new(rect.as_ref()).unwrap_err().to_string(),
        "mass: must be square and not empty, got 3×2"
    );
}

#[test]
fn a_static_load_on_a_free_structure_is_refused() {
    // Free-free: no walls, so K is singular (a rigid-body mode).
    let n = 4;
    let k = Mat::from_fn(n, n, |i, j| {
        if i == j {
            if i == 0 || i == n - 1 {
                1.0
            } else {
                2.0
            }
        } else if i.abs_diff(j) == 1 {
            -1.0
        } else {
            0.0
        }
    });
    let m = Mat::<f64>::identity(n, n);
    let load = PointLoad { at: 2, force: 1.0 };
    let e = build(&k, &m, None, FeDamping::Ratios(vec![0.0]), Some(load)).unwrap_err();
    assert!(
        matches!(
            e,
            PlantError::NotHeld {
                field: "static_load"
            }
        ),
        "{e}"
    );
}
