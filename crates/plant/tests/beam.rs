//! The beam FE model and the modal reduction, against numbers from outside quell.
//!
//! * Natural frequencies ω = (βL)² √(EI/(ρA L⁴)) with βL the roots of the
//!   classical characteristic equations (Blevins, *Formulas for natural
//!   frequency and mode shape*, table 8-1): cantilever cos βL cosh βL = −1,
//!   clamped-clamped cos βL cosh βL = 1, clamped-pinned tan βL = tanh βL,
//!   pinned-pinned βL = jπ. The printed roots are checked against the
//!   equations, then refined to double precision by bisection so that the
//!   convergence check is not limited by their 9 digits.
//! * A steel cantilever's frequencies as printed in the textbooks.
//! * Mass- and stiffness-orthogonality of the modes, the sign convention, the
//!   mirror symmetry of the modal inputs, the patch constant by hand.
//! * Every invalid field refused with its name; degenerate clusters.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;

use faer::Mat;
use quell_linalg::Eigenpairs;
use quell_plant::{
    reduce, Beam, FeModel, ModalDamping, ModalModel, ModelKind, Patch, PlantError, PointLoad,
    Support, Supports,
};

/// An aluminium strip with a PZT-5A patch (d31 = −171 pm/V).
fn beam(supports: &str, elements: usize) -> Beam {
    Beam {
        length: 0.5,
        width: 0.03,
        thickness: 0.002,
        youngs_modulus: 70e9,
        density: 2700.0,
        supports: supports.parse().unwrap(),
        elements,
        patch: Patch {
            youngs_modulus: 63e9,
            d31: -171e-12,
            thickness: 0.0005,
            width: 0.03,
        },
    }
}

fn modal(b: &Beam, modes: usize) -> (FeModel, ModalModel) {
    b.modal(modes, &ModalDamping::Ratios(vec![0.01])).unwrap()
}

/// √(EI/(ρA L⁴)) (rad/s per (βL)²).
fn omega_scale(b: &Beam) -> f64 {
    let i = b.width * b.thickness.powi(3) / 12.0;
    let a = b.width * b.thickness;
    (b.youngs_modulus * i / (b.density * a * b.length.powi(4))).sqrt()
}

/// The root of f in [lo, hi] by bisection, to the last bit.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let flo = f(lo);
    assert!(flo * f(hi) < 0.0, "no sign change in [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if (f(mid) < 0.0) == (flo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The printed βL (9 digits) of `supports`, each checked against its
/// characteristic equation and refined.
fn roots(supports: &str) -> Vec<f64> {
    let (printed, f): (Vec<f64>, fn(f64) -> f64) = match supports {
        "clamped-free" => (vec![1.87510407, 4.69409113, 7.85475744, 10.99554073], |x| {
            x.cos() + 1.0 / x.cosh()
        }),
        "clamped-clamped" => (vec![4.73004074, 7.85320462, 10.99560784], |x| {
            x.cos() - 1.0 / x.cosh()
        }),
        "clamped-pinned" => (vec![3.92660231, 7.06858275, 10.21017612], |x| {
            x.sin() - x.cos() * x.tanh()
        }),
        "pinned-pinned" => (vec![PI, 2.0 * PI, 3.0 * PI, 4.0 * PI], |x| x.sin()),
        _ => unreachable!(),
    };
    printed
        .iter()
        .map(|&p| {
            let r = bisect(f, p - 1e-6, p + 1e-6);
            assert!((r - p).abs() <= 5e-9, "{supports}: root {r} vs printed {p}");
            r
        })
        .collect()
}

/// Relative errors of the FE frequencies against the exact ones.
fn frequency_errors(supports: &str, elements: usize) -> Vec<f64> {
    let exact = roots(supports);
    let b = beam(supports, elements);
    let (_, m) = modal(&b, exact.len());
    let scale = omega_scale(&b);
    exact
        .iter()
        .zip(&m.omega)
        .map(|(bl, w)| (w - bl * bl * scale) / (bl * bl * scale))
        .collect()
}

#[test]
fn frequencies_converge_to_the_analytical_ones() {
    for supports in [
        "clamped-free",
        "pinned-pinned",
        "clamped-clamped",
        "clamped-pinned",
    ] {
        let meshes = [5, 10, 20, 40];
        let errors: Vec<Vec<f64>> = meshes
            .iter()
            .map(|&e| frequency_errors(supports, e))
            .collect();
        for (e, err) in meshes.iter().zip(&errors) {
            let text: Vec<String> = err.iter().map(|x| format!("{x:.3e}")).collect();
            eprintln!(
                "{supports:16} E = {e:2}: relative errors {}",
                text.join(" ")
            );
        }
        for (mode, e20) in errors[2].iter().enumerate() {
            assert!(e20.abs() < 5e-4, "{supports} mode {}: {e20:e}", mode + 1);
        }
        for mode in 0..errors[0].len() {
            for k in 1..meshes.len() {
                // The consistent mass makes the FE model a Rayleigh–Ritz one:
                // frequencies from above, decreasing with refinement.
                let (coarse, fine) = (errors[k - 1][mode], errors[k][mode]);
                assert!(
                    fine > 0.0 && fine < coarse,
                    "{supports} mode {}: {coarse:e} ({} el.) → {fine:e} ({} el.)",
                    mode + 1,
                    meshes[k - 1],
                    meshes[k]
                );
            }
        }
    }
}

#[test]
fn mirrored_supports_give_the_same_frequencies() {
    for (a, b) in [
        ("clamped-free", "free-clamped"),
        ("clamped-pinned", "pinned-clamped"),
    ] {
        let (_, ma) = modal(&beam(a, 12), 4);
        let (_, mb) = modal(&beam(b, 12), 4);
        for (wa, wb) in ma.omega.iter().zip(&mb.omega) {
            assert!((wa - wb).abs() <= 1e-10 * wa, "{a} vs {b}: {wa} vs {wb}");
        }
    }
}

#[test]
fn steel_cantilever_textbook_frequencies() {
    let b = Beam {
        length: 1.0,
        width: 0.05,
        thickness: 0.05,
        youngs_modulus: 200e9,
        density: 7850.0,
        supports: "clamped-free".parse().unwrap(),
        // 40 elements: the FE error (3e-6 on mode 4) is below the last digit.
        elements: 40,
        patch: beam("clamped-free", 1).patch,
    };
    let (_, m) = modal(&b, 4);
    let hz: Vec<f64> = m.omega.iter().map(|w| w / (2.0 * PI)).collect();
    eprintln!("steel cantilever: {hz:?} Hz");
    for (f, (printed, unit)) in
        hz.iter()
            .zip([(40.77, 0.01), (255.5, 0.1), (715.4, 0.1), (1401.9, 0.1)])
    {
        assert!(
            (f - printed).abs() <= unit / 2.0,
            "{f} Hz vs printed {printed}"
        );
    }
}

#[test]
fn modes_are_orthonormal_and_signed() {
    let all = quell_test_support::BEAM_SUPPORTS
        .iter()
        .chain(&quell_test_support::FREE_BEAM_SUPPORTS);
    for supports in all {
        for elements in [7, 20] {
            let (fe, m) = modal(&beam(supports, elements), 6);
            let phi = &m.shapes;
            let r = m.omega.len();
            assert_eq!(r, 6);
            let mm = phi.transpose() * &fe.mass * phi;
            let kk = phi.transpose() * &fe.stiffness * phi;
            let w2max = m.omega[r - 1].powi(2);
            for i in 0..r {
                for j in 0..r {
                    let id = f64::from(u8::from(i == j));
                    assert!((mm[(i, j)] - id).abs() < 1e-10, "{supports} ΦᵀMΦ[{i},{j}]");
                    let want = id * m.omega[i].powi(2);
                    assert!(
                        (kk[(i, j)] - want).abs() < 1e-10 * w2max,
                        "{supports} ΦᵀKΦ[{i},{j}]"
                    );
                }
            }
            // The reduced system is M = I, K = Ω², C = 2ζΩ (ζ = 0.01).
            let s = &m.system;
            for i in 0..r {
                for j in 0..r {
                    let id = f64::from(u8::from(i == j));
                    assert_eq!(s.mass()[(i, j)], id);
                    assert!(
                        (s.stiffness()[(i, j)] - id * m.omega[i].powi(2)).abs() <= 1e-12 * w2max
                    );
                    assert!(
                        (s.damping()[(i, j)] - id * 0.02 * m.omega[i]).abs() <= 1e-15 * m.omega[i]
                    );
                }
            }
            let modal_f = phi.transpose() * &fe.influence;
            assert!((&modal_f - s.influence()).norm_max() == 0.0);
            // Φ_w: the w rows, one per unsupported node, in node order.
            assert_eq!(m.displacement.nrows(), fe.displacement_dofs.len());
            for (row, &d) in fe.displacement_dofs.iter().enumerate() {
                for j in 0..r {
                    assert_eq!(m.displacement[(row, j)], phi[(d, j)]);
                }
            }
            // Sign: the first translational entry within 1e-9 of the largest
            // magnitude is positive.
            for j in 0..r {
                let col: Vec<f64> = (0..m.displacement.nrows())
                    .map(|i| m.displacement[(i, j)])
                    .collect();
                let largest = col.iter().fold(0.0f64, |a, v| a.max(v.abs()));
                let anchor = col
                    .iter()
                    .find(|v| v.abs() >= largest * (1.0 - 1e-9))
                    .unwrap();
                assert!(*anchor > 0.0, "{supports} mode {}", j + 1);
            }
        }
    }
}

#[test]
fn sign_convention_on_known_shapes() {
    // Cantilever: every mode's largest |w| is at the free tip.
    let (fe, m) = modal(&beam("clamped-free", 20), 4);
    let tip = fe.displacement_dofs.len() - 1;
    assert_eq!(fe.displacement_nodes[tip], 20);
    for j in 0..4 {
        assert!(m.displacement[(tip, j)] > 0.0);
    }
    // Pinned-pinned, mode 2 = sin(2πx/L): peaks of equal magnitude at L/4
    // (node 5) and 3L/4 (node 15); the tie goes to the lower node.
    let (fe, m) = modal(&beam("pinned-pinned", 20), 3);
    let at = |node: usize| {
        let row = fe
            .displacement_nodes
            .iter()
            .position(|&n| n == node)
            .unwrap();
        m.displacement[(row, 1)]
    };
    assert!((at(5) + at(15)).abs() <= 1e-9 * at(5).abs());
    assert!(at(5) > 0.0 && at(15) < 0.0);
}

#[test]
fn symmetric_beams_have_mirrored_modal_inputs() {
    for supports in ["pinned-pinned", "clamped-clamped"] {
        for elements in [20, 21, 80] {
            let (_, m) = modal(&beam(supports, elements), 6);
            let f = m.system.influence();
            let mut worst = 0.0f64;
            for i in 0..f.nrows() {
                let scale = (0..elements).fold(0.0f64, |a, e| a.max(f[(i, e)].abs()));
                for e in 1..=elements {
                    let mirror = elements + 1 - e;
                    let d = (f[(i, e - 1)].abs() - f[(i, mirror - 1)].abs()).abs() / scale;
                    if d > 1e-12 {
                        eprintln!(
                            "mode {i} e {e}: {:e} {:e} scale {scale:e} d {d:e}",
                            f[(i, e - 1)],
                            f[(i, mirror - 1)]
                        );
                    }
                    worst = worst.max(d);
                }
            }
            eprintln!("{supports} E = {elements}: worst mirrored-input mismatch {worst:.2e}");
            assert!(worst <= 1e-12, "{supports} E = {elements}: {worst:e}");
        }
    }
}

#[test]
fn patch_constant_and_load_pattern() {
    let b = beam("clamped-free", 4);
    // Ka = E_p·d31·b_p·(t_b + t_p)/2 = 63e9 · (−171e-12) · 0.03 · 0.0025 / 2
    //    = −10.773 · 0.03 · 0.00125 = −4.039875e-4 N·m/V.
    let ka = b.patch_constant();
    assert!((ka - -4.039875e-4).abs() <= 1e-15 * 4.04e-4, "{ka}");

    // Cantilever: w₀, θ₀ removed, so free DOF i is global DOF i + 2.
    let fe = b.assemble().unwrap();
    assert_eq!(b.free_dofs(), (2..10).collect::<Vec<_>>());
    assert_eq!(fe.total_dofs, 10);
    assert_eq!((fe.influence.nrows(), fe.influence.ncols()), (8, 4));
    assert_eq!(fe.displacement_dofs, vec![0, 2, 4, 6]);
    assert_eq!(fe.displacement_nodes, vec![1, 2, 3, 4]);
    assert_eq!(fe.node_positions, vec![0.0, 0.125, 0.25, 0.375, 0.5]);
    let theta = |node: usize| 2 * node + 1 - 2;
    for e in 1..=4 {
        for i in 0..8 {
            let want = if e > 1 && i == theta(e - 1) {
                -ka
            } else if i == theta(e) {
                ka
            } else {
                0.0
            };
            assert_eq!(fe.influence[(i, e - 1)], want, "element {e}, free DOF {i}");
        }
    }

    // Clamped-clamped, 3 elements: free DOFs w₁ θ₁ w₂ θ₂ (globals 2 … 5);
    // element 1 keeps only +Ka on θ₁, element 3 only −Ka on θ₂.
    let fe = beam("clamped-clamped", 3).assemble().unwrap();
    let want = [
        [0.0, 0.0, 0.0],
        [ka, -ka, 0.0],
        [0.0, 0.0, 0.0],
        [0.0, ka, -ka],
    ];
    for (i, row) in want.iter().enumerate() {
        for (j, w) in row.iter().enumerate() {
            assert_eq!(fe.influence[(i, j)], *w);
        }
    }
    // Pinned-pinned keeps both end rotations: θ₀ is free DOF 0.
    let fe = beam("pinned-pinned", 3).assemble().unwrap();
    assert_eq!(fe.influence[(0, 0)], -ka);
    assert_eq!(fe.influence[(fe.influence.nrows() - 1, 2)], ka);
}

#[test]
fn element_matrices_by_hand() {
    // One cantilever element: K and M on (w₁, θ₁) are the lower-right blocks.
    let b = beam("clamped-free", 1);
    let fe = b.assemble().unwrap();
    let (l, ei) = (
        b.length,
        b.youngs_modulus * b.width * b.thickness.powi(3) / 12.0,
    );
    let rho_a = b.density * b.width * b.thickness;
    let k = [[12.0, -6.0 * l], [-6.0 * l, 4.0 * l * l]];
    let m = [[156.0, -22.0 * l], [-22.0 * l, 4.0 * l * l]];
    for i in 0..2 {
        for j in 0..2 {
            let kw = ei / l.powi(3) * k[i][j];
            let mw = rho_a * l / 420.0 * m[i][j];
            assert!((fe.stiffness[(i, j)] - kw).abs() <= 1e-14 * kw.abs());
            assert!((fe.mass[(i, j)] - mw).abs() <= 1e-14 * mw.abs());
        }
    }
}

fn field_of(e: PlantError) -> String {
    match e {
        PlantError::Value { field, .. }
        | PlantError::Choice { field, .. }
        | PlantError::TooMany { field, .. }
        | PlantError::Length { field, .. }
        | PlantError::SplitCluster { field, .. }
        | PlantError::Shape { field, .. } => field.to_owned(),
        PlantError::Parameter { field, index, .. } => format!("{field}[{index}]"),
        other => panic!("unexpected error {other:?}"),
    }
}

#[test]
fn invalid_fields_are_refused_by_name() {
    type Setter = fn(&mut Beam, f64);
    let fields: [(&str, Setter); 9] = [
        ("length", |b, v| b.length = v),
        ("width", |b, v| b.width = v),
        ("thickness", |b, v| b.thickness = v),
        ("youngs_modulus", |b, v| b.youngs_modulus = v),
        ("density", |b, v| b.density = v),
        ("patch.youngs_modulus", |b, v| b.patch.youngs_modulus = v),
        ("patch.d31", |b, v| b.patch.d31 = v),
        ("patch.thickness", |b, v| b.patch.thickness = v),
        ("patch.width", |b, v| b.patch.width = v),
    ];
    for (name, set) in fields {
        let bad: &[f64] = if name == "patch.d31" {
            &[0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
        } else {
            &[0.0, -1.0, f64::NAN, f64::INFINITY]
        };
        for &v in bad {
            let mut b = beam("clamped-free", 4);
            set(&mut b, v);
            assert_eq!(field_of(b.validate().unwrap_err()), name, "{name} = {v}");
            assert_eq!(field_of(b.assemble().unwrap_err()), name);
        }
    }
    // d31 of either sign is fine.
    let mut b = beam("clamped-free", 4);
    b.patch.d31 = 171e-12;
    assert!(b.validate().is_ok());

    for (supports, elements) in [
        ("clamped-free", 0),
        ("clamped-free", 2001),
        ("pinned-pinned", 1),
        ("clamped-clamped", 1),
        ("clamped-pinned", 1),
    ] {
        let mut b = beam("clamped-free", 4);
        b.supports = supports.parse().unwrap();
        b.elements = elements;
        assert_eq!(field_of(b.validate().unwrap_err()), "elements");
    }
    for elements in [1, 2000] {
        let mut b = beam("clamped-free", 4);
        b.elements = elements;
        assert!(b.validate().is_ok());
    }

    for bad in ["Clamped-free", "clamped", "clamped-free-free", ""] {
        let e = bad.parse::<Supports>().unwrap_err();
        let text = e.to_string();
        for ok in quell_test_support::BEAM_SUPPORTS
            .iter()
            .chain(&quell_test_support::FREE_BEAM_SUPPORTS)
        {
            assert!(text.contains(ok), "{text}");
        }
        assert_eq!(field_of(e), "supports");
    }
    // Free ends are accepted: their rigid-body modes are the model's to treat.
    let mut b = beam("clamped-free", 4);
    b.supports = Supports {
        left: Support::Free,
        right: Support::Free,
    };
    assert!(b.validate().is_ok());
    for s in [
        "clamped-free",
        "free-clamped",
        "pinned-clamped",
        "free-free",
    ] {
        assert_eq!(s.parse::<Supports>().unwrap().to_string(), s);
    }
}

#[test]
fn modes_and_damping_are_checked() {
    // A 2-element cantilever has 4 free DOFs.
    let b = beam("clamped-free", 2);
    let zeta = ModalDamping::Ratios(vec![0.02]);
    assert_eq!(
        b.modal(5, &zeta).unwrap_err(),
        PlantError::TooMany {
            field: "modes",
            requested: 5,
            available: 4,
            of: "free DOFs"
        }
    );
    assert_eq!(field_of(b.modal(0, &zeta).unwrap_err()), "modes");
    let (_, m) = b.modal(4, &zeta).unwrap();
    assert_eq!(m.omega.len(), 4);
    assert!(m.warnings.is_empty());

    let b = beam("clamped-free", 10);
    for (ratios, field) in [
        (vec![1.0], "damping_ratio"),
        (vec![-0.01], "damping_ratio"),
        (vec![f64::NAN], "damping_ratio"),
        (vec![0.01, 0.02, 1.5], "damping_ratio[2]"),
        (vec![0.01, -0.02, 0.03], "damping_ratio[1]"),
        (vec![0.01, 0.02], "damping_ratio"),
        (vec![], "damping_ratio"),
    ] {
        let e = b.modal(3, &ModalDamping::Ratios(ratios)).unwrap_err();
        assert_eq!(field_of(e), field);
    }
    let (_, m) = b
        .modal(3, &ModalDamping::Ratios(vec![0.0, 0.02, 0.05]))
        .unwrap();
    for (i, z) in [0.0, 0.02, 0.05].iter().enumerate() {
        assert!((m.system.damping()[(i, i)] - 2.0 * z * m.omega[i]).abs() <= 1e-15 * m.omega[i]);
    }
    let c = Mat::from_fn(3, 3, |i, j| if i == j { 0.1 } else { 0.01 });
    let (_, m) = b.modal(3, &ModalDamping::Projected(c.clone())).unwrap();
    assert_eq!(m.system.damping(), c.as_ref());
    let e = b
        .modal(3, &ModalDamping::Projected(Mat::zeros(2, 2)))
        .unwrap_err();
    assert_eq!(field_of(e), "damping");
}

/// Eigenpairs with M = I: unit vectors, the given eigenvalues.
#[test]
fn beam_model_has_the_modal_reduction_its_layout_and_the_static_deflection() {
    use faer::linalg::solvers::Solve;
    let b = beam("clamped-free", 10);
    let zeta = ModalDamping::Ratios(vec![0.01]);
    let load = PointLoad {
        at: 10,
        force: 0.05,
    };
    let built = b.model(3, &zeta, Some(load)).unwrap();
    let model = &built.model;
    let (fe, modal) = b.modal(3, &zeta).unwrap();
    assert_eq!(model.kind, ModelKind::Beam);
    assert!(model.modal);
    assert_eq!(model.dofs, 20);
    assert_eq!(model.system, modal.system);
    assert_eq!(model.displacement, modal.displacement);
    let hz: Vec<f64> = modal.omega.iter().map(|w| w / (2.0 * PI)).collect();
    assert_eq!(model.natural_frequencies_hz, hz);
    let labels: Vec<String> = (1..=10).map(|n| format!("w(node {n})")).collect();
    assert_eq!(model.displacement_labels, labels);
    let layout = model.beam.as_ref().unwrap();
    assert_eq!(layout.supports, "clamped-free");
    assert_eq!(layout.length, 0.5);
    assert_eq!(layout.node_positions, fe.node_positions);
    assert_eq!(layout.displacement_nodes, (1..=10).collect::<Vec<_>>());
    // η = Φᵀ M K⁻¹ f, f the force on the tip's w.
    let mut f = Mat::zeros(20, 1);
    f[(fe.displacement_dofs[9], 0)] = 0.05;
    let w = fe.stiffness.llt(faer::Side::Lower).unwrap().solve(&f);
    let eta = modal.shapes.transpose() * (&fe.mass * &w);
    let got = built.static_state.unwrap();
    for (i, g) in got.iter().enumerate() {
        assert!(
            (g - eta[(i, 0)]).abs() <= 1e-12 * eta[(0, 0)].abs(),
            "η[{i}]"
        );
    }

    let refused = |modes, at| {
        let load = Some(PointLoad { at, force: 1.0 });
        b.model(modes, &zeta, load).unwrap_err().to_string()
    };
    assert_eq!(
        refused(3, 11),
        "static_load.node: must be a node in 0 … 10, got 11"
    );
    assert_eq!(
        refused(3, 0),
        "static_load.node: node 0 is held by a support: a force there does nothing"
    );
    assert_eq!(refused(0, 5), "modes: must be in 1 … 1000, got 0");
    assert_eq!(refused(1001, 5), "modes: must be in 1 … 1000, got 1001");
    assert_eq!(
        refused(21, 5),
        "modes: 21 requested, but there are only 20 free DOFs"
    );
}

fn unit_pairs(values: &[f64], n: usize) -> Eigenpairs {
    Eigenpairs {
        values: values.to_vec(),
        vectors: Mat::from_fn(n, values.len(), |i, j| f64::from(u8::from(i == j))),
    }
}

#[test]
fn degenerate_cluster_is_kept_whole() {
    let l = (2.0 * PI * 123.4f64).powi(2);
    let pairs = unit_pairs(&[1.0, l, l, 4.0 * l], 6);
    let f = Mat::from_fn(6, 2, |i, j| (i + 2 * j) as f64);
    let dofs = [0, 1, 2, 3, 4, 5];
    let one = ModalDamping::Ratios(vec![0.01]);
    let m = reduce(&pairs, f.as_ref(), &dofs, 2, &one).unwrap();
    assert_eq!(m.omega.len(), 3);
    assert_eq!(
        m.warnings,
        vec!["modes 2 and 3 have equal frequencies (123.4 Hz): keeping both, 3 modes"]
    );
    assert_eq!(m.system.dof(), 3);
    assert_eq!(m.shapes.ncols(), 3);
    // Per-mode ratios sized for the 2 modes asked for: an error that says why.
    let e = reduce(
        &pairs,
        f.as_ref(),
        &dofs,
        2,
        &ModalDamping::Ratios(vec![0.01, 0.02]),
    )
    .unwrap_err();
    assert_eq!(
        e,
        PlantError::SplitCluster {
            field: "damping_ratio",
            modes: 2,
            next: 3,
            kept: 3
        }
    );
    assert!(e.to_string().contains("never split"), "{e}");
    assert!(reduce(
        &pairs,
        f.as_ref(),
        &dofs,
        2,
        &ModalDamping::Ratios(vec![0.01; 3])
    )
    .is_ok());
    let e = reduce(
        &pairs,
        f.as_ref(),
        &dofs,
        2,
        &ModalDamping::Projected(Mat::zeros(2, 2)),
    );
    assert!(matches!(
        e,
        Err(PlantError::SplitCluster {
            field: "damping",
            ..
        })
    ));
    // No cluster at the truncation: nothing added.
    for modes in [1, 3, 4] {
        let m = reduce(&pairs, f.as_ref(), &dofs, modes, &one).unwrap();
        assert_eq!(m.omega.len(), modes);
        assert!(m.warnings.is_empty());
    }
    // Within 1e-6 relative is a cluster, 2e-6 is not.
    let near = unit_pairs(&[1.0, l, l * (1.0 + 5e-7), 4.0 * l], 6);
    assert_eq!(
        reduce(&near, f.as_ref(), &dofs, 2, &one)
            .unwrap()
            .omega
            .len(),
        3
    );
    let apart = unit_pairs(&[1.0, l, l * (1.0 + 2e-6), 4.0 * l], 6);
    assert_eq!(
        reduce(&apart, f.as_ref(), &dofs, 2, &one)
            .unwrap()
            .omega
            .len(),
        2
    );
    // A triple cluster straddling the truncation, reaching the last pair computed.
    let triple = unit_pairs(&[1.0, l, l, l], 6);
    let m = reduce(&triple, f.as_ref(), &dofs, 3, &one).unwrap();
    assert_eq!(m.omega.len(), 4);
    assert_eq!(
        m.warnings[0],
        "modes 2, 3 and 4 have equal frequencies (123.4 Hz): keeping all 3, 4 modes"
    );
    assert!(m.warnings[1].contains("may continue"), "{:?}", m.warnings);
    // Only as many pairs as modes: the cluster cannot be seen, nothing added.
    let m = reduce(&unit_pairs(&[1.0, l], 6), f.as_ref(), &dofs, 2, &one).unwrap();
    assert_eq!(m.omega.len(), 2);
}

#[test]
fn reduce_checks_its_inputs_and_signs() {
    let f = Mat::from_fn(4, 1, |i, _| i as f64);
    let one = ModalDamping::Ratios(vec![0.01]);
    // Tie between w entries ±1: the first (lowest node) becomes positive.
    let mut pairs = unit_pairs(&[1.0, 2.0], 4);
    pairs.vectors[(0, 0)] = -(0.5f64.sqrt());
    pairs.vectors[(2, 0)] = 0.5f64.sqrt();
    pairs.vectors[(1, 1)] = -1.0; // no w motion: signed over all entries
    let m = reduce(&pairs, f.as_ref(), &[0, 2], 2, &one).unwrap();
    assert!(m.shapes[(0, 0)] > 0.0 && m.shapes[(2, 0)] < 0.0);
    assert_eq!(m.shapes[(1, 1)], 1.0);
    assert_eq!(m.displacement[(0, 0)], m.shapes[(0, 0)]);
    assert_eq!(m.displacement[(1, 0)], m.shapes[(2, 0)]);

    let pairs = unit_pairs(&[1.0, 2.0], 4);
    assert_eq!(
        reduce(&pairs, f.as_ref(), &[0], 3, &one).unwrap_err(),
        PlantError::TooMany {
            field: "modes",
            requested: 3,
            available: 2,
            of: "eigenpairs computed"
        }
    );
    assert!(matches!(
        reduce(&pairs, f.as_ref(), &[0], 5, &one),
        Err(PlantError::TooMany {
            of: "free DOFs",
            ..
        })
    ));
    assert!(matches!(
        reduce(&pairs, f.as_ref(), &[4], 1, &one),
        Err(PlantError::IndexOutOfRange { index: 4, .. })
    ));
    // λ = 0 is a rigid-body mode kept by `include`; below 0 is refused.
    assert!(reduce(&unit_pairs(&[0.0, 2.0], 4), f.as_ref(), &[0], 1, &one).is_ok());
    assert!(matches!(
        reduce(&unit_pairs(&[-1.0, 2.0], 4), f.as_ref(), &[0], 1, &one),
        Err(PlantError::Parameter {
            field: "eigenvalues",
            index: 0,
            ..
        })
    ));
    assert!(matches!(
        reduce(&unit_pairs(&[2.0, 1.0], 4), f.as_ref(), &[0], 1, &one),
        Err(PlantError::Parameter {
            field: "eigenvalues",
            index: 1,
            ..
        })
    ));
    let short = Mat::<f64>::zeros(3, 1);
    assert!(matches!(
        reduce(&pairs, short.as_ref(), &[0], 1, &one),
        Err(PlantError::Shape {
            field: "influence",
            ..
        })
    ));
}
