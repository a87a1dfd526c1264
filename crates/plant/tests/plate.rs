//! The Kirchhoff plate (BFS elements) against numbers from outside quell.
//!
//! * Simply supported on all edges: the exact ωₘₙ = π²((m/a)² + (n/b)²)
//!   √(D/ρh) (Navier), at aspect ratios 1, 4/3 and 2, and the convergence
//!   from above of a conforming element as the mesh is refined.
//! * Square CCCC and CFFF plates against λ = ω a² √(ρh/D): CCCC 35.99,
//!   73.41, 73.41, 108.3, 131.6 (Leissa 1969, 4 digits); CFFF (ν = 0.3) the
//!   converged 3.471, 8.506, 21.28, 27.20, 30.96 (not Leissa's 1969 Ritz
//!   upper bounds 3.492, 8.525, 21.43, 27.33, 31.11).
//! * The patch load by hand, the DOF layout, errors naming their field.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;

use quell_linalg::lanczos::{eigsh_shift_invert, LanczosOptions};
use quell_plant::{Edge, Edges, PlantError, Plate, PlatePatch, PointLoad, RigidBodyModes};

fn plate(a: f64, b: f64, edges: Edges, elements: [usize; 2], nu: f64) -> Plate {
    Plate {
        length_x: a,
        length_y: b,
        thickness: 0.002,
        youngs_modulus: 70e9,
        poisson_ratio: nu,
        density: 2700.0,
        edges,
        elements,
        patch: PlatePatch {
            youngs_modulus: 63e9,
            poisson_ratio: 0.3,
            d31: -1.71e-10,
            thickness: 0.0005,
        },
    }
}

/// The lowest `count` ω (rad/s) of the assembled plate, by Lanczos on the
/// sparse matrices (converged to 1e-12 relative residual).
fn omegas(p: &Plate, count: usize) -> Vec<f64> {
    let fe = p.assemble().unwrap();
    let options = LanczosOptions {
        tol: 1e-12,
        ..LanczosOptions::default()
    };
    let pairs =
        eigsh_shift_invert(fe.stiffness.as_ref(), fe.mass.as_ref(), count, &options).unwrap();
    pairs.values.iter().map(|l| l.sqrt()).collect()
}

/// √(D/ρh) (m²/s).
fn wave_scale(p: &Plate) -> f64 {
    (p.bending_stiffness() / (p.density * p.thickness)).sqrt()
}

/// The exact simply supported frequencies, ascending, the lowest `count`.
fn navier(p: &Plate, count: usize) -> Vec<f64> {
    let mut w: Vec<f64> = (1..=12)
        .flat_map(|m| (1..=12).map(move |n| (m, n)))
        .map(|(m, n)| {
            let (m, n) = (f64::from(m), f64::from(n));
            PI * PI * ((m / p.length_x).powi(2) + (n / p.length_y).powi(2)) * wave_scale(p)
        })
        .collect();
    w.sort_by(f64::total_cmp);
    w.truncate(count);
    w
}

#[test]
fn simply_supported_plates_match_navier_at_three_aspect_ratios() {
    for (a, b) in [(0.3, 0.3), (0.4, 0.3), (0.6, 0.3)] {
        let nx = (a / 0.3 * 24.0_f64).round() as usize;
        let p = plate(a, b, Edges::all(Edge::SimplySupported), [nx, 24], 0.33);
        let exact = navier(&p, 8);
        let fe = omegas(&p, 8);
        for (i, (f, e)) in fe.iter().zip(&exact).enumerate() {
            let rel = (f - e) / e;
            // 24 elements on the short side: the error is O(h⁴), 1.3e-5 for
            // the (1, 3) mode; conforming, so never below the exact value.
            assert!(
                (-1e-12..2e-5).contains(&rel),
                "{a}×{b} mode {}: {f} vs exact {e} ({rel:e})",
                i + 1
            );
        }
    }
}

#[test]
fn conforming_frequencies_converge_from_above() {
    let exact = navier(
        &plate(0.4, 0.3, Edges::all(Edge::SimplySupported), [1, 1], 0.33),
        6,
    );
    let mut previous: Option<Vec<f64>> = None;
    let mut errors = Vec::new();
    for n in [4, 8, 16] {
        let p = plate(0.4, 0.3, Edges::all(Edge::SimplySupported), [n, n], 0.33);
        let fe = omegas(&p, 6);
        for (i, (f, e)) in fe.iter().zip(&exact).enumerate() {
            assert!(f >= e, "{n}×{n} mode {}: {f} below exact {e}", i + 1);
            if let Some(prev) = &previous {
                assert!(
                    *f <= prev[i],
                    "{n}×{n} mode {}: {f} above coarser {}",
                    i + 1,
                    prev[i]
                );
            }
        }
        errors.push((fe[0] - exact[0]) / exact[0]);
        previous = Some(fe);
    }
    // The fundamental's error falls as h⁴ (the Hermite cubics' order): ×16 per halving.
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (13.0..19.0).contains(&ratio),
            "error ratio {ratio} ({errors:?})"
        );
    }
    // The cantilever has no closed form: its λ₁ decreases monotonically too.
    let mut last = f64::INFINITY;
    for n in [2, 4, 8, 16] {
        let p = plate(0.3, 0.3, cantilever(), [n, n], 0.3);
        let lambda = omegas(&p, 1)[0] * 0.09 / wave_scale(&p);
        assert!(lambda < last && lambda > 3.471 - 5e-4, "{n}: {lambda}");
        last = lambda;
    }
}

fn cantilever() -> Edges {
    Edges {
        x0: Edge::Clamped,
        ..Edges::all(Edge::Free)
    }
}

/// λ = ω a² √(ρh/D) of a square plate.
fn lambdas(p: &Plate, count: usize) -> Vec<f64> {
    let a2 = p.length_x * p.length_x;
    omegas(p, count)
        .iter()
        .map(|w| w * a2 / wave_scale(p))
        .collect()
}

/// λ of the 16×16 and 32×32 meshes, extrapolated to h → 0 by the h⁴ law
/// (Richardson: λ₃₂ − (λ₁₆ − λ₃₂)/15), and the 32×32 values.
fn converged(edges: Edges, count: usize) -> (Vec<f64>, Vec<f64>) {
    let coarse = lambdas(&plate(0.3, 0.3, edges, [16, 16], 0.3), count);
    let fine = lambdas(&plate(0.3, 0.3, edges, [32, 32], 0.3), count);
    let limit = coarse
        .iter()
        .zip(&fine)
        .map(|(c, f)| f - (c - f) / 15.0)
        .collect();
    (limit, fine)
}

/// Half a unit of the last of 4 printed significant digits of r.
fn half_unit(r: f64) -> f64 {
    0.5 * 10f64.powf(r.log10().floor() - 3.0)
}

#[test]
fn square_clamped_plate_matches_leissa() {
    let (limit, fine) = converged(Edges::all(Edge::Clamped), 5);
    // Leissa's 4 digits are Ritz upper bounds (73.41 and 108.3 are 0.02 %
    // and 0.08 % above the converged 73.394 and 108.22): the limit lies at
    // most half a printed unit above each and less than 0.1 % below.
    for (i, (g, r)) in limit
        .iter()
        .zip([35.99, 73.41, 73.41, 108.3, 131.6])
        .enumerate()
    {
        assert!(
            *g <= r + half_unit(r) && *g >= r * (1.0 - 1e-3),
            "CCCC mode {}: {g} vs Leissa {r}",
            i + 1
        );
    }
    // The degenerate pair (modes 2 and 3, by the square's symmetry) is exact.
    assert!((fine[1] - fine[2]).abs() < 1e-9 * fine[1], "{fine:?}");
}

#[test]
fn square_cantilever_plate_matches_the_converged_values() {
    let (limit, fine) = converged(cantilever(), 5);
    for (i, (g, r)) in limit
        .iter()
        .zip([3.471, 8.506, 21.28, 27.20, 30.96])
        .enumerate()
    {
        assert!(
            (g - r).abs() <= half_unit(r),
            "CFFF mode {}: {g} vs {r}",
            i + 1
        );
    }
    // Even the 32×32 mesh lies clearly below Leissa's 1969 Ritz bounds.
    for (g, ritz) in fine.iter().zip([3.492, 8.525, 21.43, 27.33, 31.11]) {
        assert!(*g < ritz - 0.01, "{g} not below Leissa's bound {ritz}");
    }
}

#[test]
fn dof_layout_follows_the_edges() {
    // 2×1 elements, 3×2 nodes: SS on x0 holds w and w,y of nodes 0 and 3;
    // clamped y1 holds all four DOFs of nodes 3, 4, 5.
    let edges = Edges {
        x0: Edge::SimplySupported,
        x1: Edge::Free,
        y0: Edge::Free,
        y1: Edge::Clamped,
    };
    let p = plate(0.4, 0.3, edges, [2, 1], 0.3);
    let free = p.free_dofs();
    let expected: Vec<usize> = [1, 3].into_iter().chain(4..12).collect();
    assert_eq!(free, expected);
}

#[test]
fn patch_load_is_the_virtual_work_of_the_moments() {
    // A free 1×1 plate: ∫ N,xx dA over the element is ∫ [N,x] dy along the
    // edges x = 0 and x = a. For w,x of corner (0, 0), N = H₂(x) H₁(y):
    // ∫ N,xx dA = [H₂'(a) − H₂'(0)] ∫ H₁ dy = (0 − 1)·b/2; N,yy part
    // = ∫ H₂ dx · [H₁'(b) − H₁'(0)] = 0. For w,xy of corner (1, 1),
    // N = H₄(x) H₄(y): ∫ N,xx dA = 1 · ∫ H₄ dy = −b²/12, and alike −a²/12.
    let (a, b) = (0.4, 0.3);
    let p = plate(a, b, Edges::all(Edge::Free), [1, 1], 0.3);
    let free = p.free_dofs();
    let f = p.influence(&free).unwrap();
    let c = p.patch_constant();
    let by_hand = 63e9 * -1.71e-10 * (0.002 + 0.0005) / (2.0 * 0.7);
    assert!((c - by_hand).abs() < 1e-15 * by_hand.abs());
    let expect = [
        (0, 0.0),                             // w of corner (0, 0)
        (1, -b / 2.0),                        // w,x of (0, 0)
        (2, -a / 2.0),                        // w,y of (0, 0)
        (4 * 3 + 3, -(a * a + b * b) / 12.0), // w,xy of node 3 = (1, 1)
    ];
    for (dof, v) in expect {
        let got = f[(dof, 0)];
        assert!(
            (got - c * v).abs() < 1e-12 * c.abs(),
            "DOF {dof}: {got} vs {}",
            c * v
        );
    }
}

#[test]
fn model_is_a_plate_with_nodes_and_sites() {
    let p = plate(0.4, 0.3, cantilever(), [4, 3], 0.33);
    let built = p
        .model(
            4,
            vec![0.01],
            Some(PointLoad { at: 19, force: 1.0 }),
            RigidBodyModes::Exclude,
        )
        .unwrap();
    let m = &built.model;
    assert_eq!(m.kind, quell_plant::ModelKind::Plate);
    assert_eq!(quell_plant::Plant::locations(m), 12);
    // 5×4 nodes, the 4 on x0 held: 16 outputs, node 1 first.
    assert_eq!(m.displacement_labels.len(), 16);
    assert_eq!(m.displacement_labels[0], "w(node 1)");
    assert!(built.static_state.is_some());
    let layout = m.plate.as_ref().unwrap();
    assert_eq!(layout.elements, [4, 3]);
    assert_eq!(layout.edges[0], "clamped");
}

#[test]
fn bad_fields_are_named() {
    let mut p = plate(0.4, 0.3, cantilever(), [4, 3], 0.33);
    p.poisson_ratio = 0.5;
    let e = p.assemble().unwrap_err();
    assert!(
        matches!(
            e,
            PlantError::Value {
                field: "poisson_ratio",
                ..
            }
        ),
        "{e}"
    );
    let mut p = plate(0.4, 0.3, cantilever(), [4, 0], 0.33);
    let e = p.assemble().unwrap_err();
    assert_eq!(
        e.to_string(),
        "elements[1]: must be between 1 and 1000, got 0"
    );
    p.elements = [4, 3];
    let e = p
        .model(
            2,
            vec![0.01],
            Some(PointLoad { at: 5, force: 1.0 }),
            RigidBodyModes::Exclude,
        )
        .unwrap_err();
    assert!(
        matches!(
            e,
            PlantError::HeldNode {
                field: "static_load.node",
                node: 5
            }
        ),
        "{e}"
    );
    let e = p
        .model(
            2,
            vec![0.01],
            Some(PointLoad { at: 20, force: 1.0 }),
            RigidBodyModes::Exclude,
        )
        .unwrap_err();
    assert!(e.to_string().contains("0 … 19"), "{e}");
}

/// The centre deflection of a simply supported square plate under a central
/// point load P, by Navier's double series (Timoshenko & Woinowsky-Krieger
/// §30): w = 4 P a² / (π⁴ D) Σ_{m, n odd} 1 / (m² + n²)² (α = 0.01160 for
/// w = α P a² / D), summed to m, n < 4 001 (tail below 1e-7 relative).
fn navier_centre_deflection(p: &Plate, force: f64) -> f64 {
    let d = p.youngs_modulus * p.thickness.powi(3) / (12.0 * (1.0 - p.poisson_ratio.powi(2)));
    let mut sum = 0.0;
    for m in (1..4001).step_by(2) {
        for n in (1..4001).step_by(2) {
            let s = f64::from(m * m + n * n);
            sum += 1.0 / (s * s);
        }
    }
    4.0 * force * p.length_x.powi(2) / (PI.powi(4) * d) * sum
}

/// The output row of `node`'s w and the static state η of a loaded model.
fn loaded(built: &quell_plant::BuiltModel, node: usize) -> (usize, &[f64]) {
    let label = format!("w(node {node})");
    let out = built
        .model
        .displacement_labels
        .iter()
        .position(|l| *l == label)
        .unwrap();
    (out, built.static_state.as_deref().unwrap())
}

/// The static-load initial state with every mode kept is the FE static
/// deflection K⁻¹f; at the centre of a simply supported square plate it
/// converges to Navier's series from below (a conforming element is too
/// stiff), at the rate h².
#[test]
fn a_static_point_load_with_every_mode_is_the_static_deflection() {
    let force = 2.5;
    let exact = {
        let p = plate(0.3, 0.3, Edges::all(Edge::SimplySupported), [2, 2], 0.3);
        navier_centre_deflection(&p, force)
    };
    let alpha = exact * (70e9 * 0.002_f64.powi(3) / (12.0 * (1.0 - 0.09))) / (force * 0.09);
    assert!((alpha - 0.01160).abs() < 5e-6, "α = {alpha}");
    let (mut last, mut errors) = (0.0, Vec::new());
    for n in [4, 8] {
        let p = plate(0.3, 0.3, Edges::all(Edge::SimplySupported), [n, n], 0.3);
        let free = p.assemble().unwrap().free_dofs.len();
        let centre = (n / 2) * (n + 1) + n / 2;
        let built = p
            .model(
                free,
                vec![0.01],
                Some(PointLoad { at: centre, force }),
                RigidBodyModes::Exclude,
            )
            .unwrap();
        let (out, eta) = loaded(&built, centre);
        let m = &built.model;
        let w: f64 = (0..eta.len())
            .map(|j| m.displacement[(out, j)] * eta[j])
            .sum();
        let rel = (w - exact) / exact;
        assert!(
            w > last && rel < 0.0,
            "{n}×{n}: w = {w} vs {exact} ({rel:e})"
        );
        last = w;
        errors.push(rel);
    }
    // −1.1 % at 4×4, −0.28 % at 8×8: O(h²) under a point load (its
    // singular moment field), the error a quarter per halving.
    assert!(errors[1] > -3.5e-3, "8×8: {errors:?}");
    let rate = errors[0] / errors[1];
    assert!((3.5..4.5).contains(&rate), "error ratio {rate}: {errors:?}");
}

/// With fewer modes the initial state is the static deflection projected on
/// them, ηᵢ = φᵢᵀ M K⁻¹ f = φᵢ(node) F / ωᵢ² (K φᵢ = ωᵢ² M φᵢ): checked on
/// a 16×12 cantilever (sparse path) against the model's own mode shapes
/// and frequencies, a different formula from the one that built it.
#[test]
fn a_static_point_load_on_fewer_modes_is_its_modal_projection() {
    let p = plate(0.4, 0.3, cantilever(), [16, 12], 0.33);
    let (node, force) = (12 * 17 + 16, -0.7); // the corner (x1, y1)
    let built = p
        .model(
            8,
            vec![0.01],
            Some(PointLoad { at: node, force }),
            RigidBodyModes::Exclude,
        )
        .unwrap();
    let m = &built.model;
    assert!(m.dofs > quell_plant::fe::DENSE_EIGEN_LIMIT);
    let (out, eta) = loaded(&built, node);
    for (i, &e) in eta.iter().enumerate() {
        let omega = 2.0 * PI * m.natural_frequencies_hz[i];
        let want = m.mode_displacements[(out, i)] * force / (omega * omega);
        assert!(
            (e - want).abs() <= 1e-9 * want.abs().max(1e-3 * eta[0].abs()),
            "mode {}: η = {e} vs φ(node) F / ω² = {want}",
            i + 1
        );
    }
    // The tip corner moves the way the load pushes it.
    let w: f64 = (0..eta.len())
        .map(|j| m.displacement[(out, j)] * eta[j])
        .sum();
    assert!(w < 0.0, "{w}");
}
