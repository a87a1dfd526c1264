//! The paper's two-mass example end to end: printed gains (eqs. 9, 11, 13),
//! Table 1 and its ratios, and every intermediate matrix against SciPy
//! (`tests/fixtures/paper.json`, from `scripts/reference/generate.py`).

// Integration tests report failure by panicking; helpers outside #[test] too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{load, rel_err_1, rel_err_fro, rel_err_scalar, to_mat, Generator, Rows};
use quell::criterion::SumAbsDisplacement;
use quell::design::{design, DesignSpec, PlacementDesign};
use quell::linalg::{expm, Mat};
use quell::plant::{Chain, SecondOrderSystem};
use quell::study::{Study, PAPER_CONFIG};
use serde::Deserialize;

#[derive(Debug, Deserialize)]
struct Plant {
    masses: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct Location {
    location: usize,
    h: Rows,
    expm_augmented_dt: Rows,
    a: Rows,
    b: Rows,
    p: Rows,
    k: Rows,
    k_control: Rows,
    spectral_radius: f64,
    j: f64,
}

#[derive(Debug, Deserialize)]
struct Paper {
    generator: Generator,
    plant: Plant,
    dt: f64,
    samples: usize,
    x0: Vec<f64>,
    q: Rows,
    r: Rows,
    g: Rows,
    expm_g_dt: Rows,
    locations: Vec<Location>,
}

/// The gains printed in the paper, to 4 decimals: eq. (11), (13), (9).
const PRINTED_K: [[f64; 4]; 3] = [
    [7.2806, -13.6271, 15.8683, -0.3105],
    [-7.4276, -3.5422, -0.1913, 11.1165],
    [12.3341, -3.4247, -1.1017, -11.5433],
];

/// Table 1: J for locations 1, 2, 3, to 2 decimals.
const PRINTED_J: [f64; 3] = [2.24, 4.90, 1.71];

fn fixture() -> Paper {
    let p: Paper = load("paper.json");
    assert_eq!(p.locations.len(), 3);
    for (i, loc) in p.locations.iter().enumerate() {
        assert_eq!(loc.location, i + 1);
    }
    p
}

fn system() -> SecondOrderSystem {
    Chain::paper().build().unwrap()
}

/// The paper's spec: ZOH at 1 ms, Q = I, R = 0.01, its J = Σ(|x₁| + |x₂|)
/// over 10 s from x(0) = (1 mm, 0, 0, 0).
fn spec() -> DesignSpec {
    DesignSpec::builder()
        .dt(0.001)
        .weights(
            Mat::<f64>::identity(4, 4).as_ref(),
            Mat::from_fn(1, 1, |_, _| 0.01).as_ref(),
        )
        .criterion(Box::new(SumAbsDisplacement))
        .initial_state(&[0.001, 0.0, 0.0, 0.0])
        .horizon(10.0)
        .build()
        .unwrap()
}

/// quell's design at one location (1-based), in one call.
fn paper_design(sys: &SecondOrderSystem, location: usize) -> PlacementDesign {
    design(sys, &[location], &spec()).unwrap()
}

fn round_to(x: f64, decimals: i32) -> f64 {
    let s = 10f64.powi(decimals);
    (x * s).round() / s
}

#[test]
fn fixture_is_the_papers_plant() {
    let f = fixture();
    let c = Chain::paper();
    assert_eq!(f.plant.masses, c.masses);
    assert_eq!(f.plant.stiffness, c.stiffness);
    assert_eq!(f.plant.damping, c.damping);
    assert_eq!(f.dt, 0.001);
    assert_eq!(f.x0, vec![0.001, 0.0, 0.0, 0.0]);
    assert_eq!(
        f.q,
        vec![
            vec![1.0, 0.0, 0.0, 0.0],
            vec![0.0, 1.0, 0.0, 0.0],
            vec![0.0, 0.0, 1.0, 0.0],
            vec![0.0, 0.0, 0.0, 1.0]
        ]
    );
    assert_eq!(f.r, vec![vec![0.01]]);
    // The horizon of Table 1 is 10 s, i.e. 10 000 samples including x(0).
    assert_eq!(quell::sim::samples(10.0, f.dt).unwrap(), f.samples);
    assert_eq!(f.samples, 10_000);
    assert!(!f.generator.scipy.is_empty() && !f.generator.numpy.is_empty());
    assert!(!f.generator.control.is_empty());
}

#[test]
fn printed_gains_to_four_decimals() {
    let sys = system();
    for (i, printed) in PRINTED_K.iter().enumerate() {
        let d = paper_design(&sys, i + 1);
        assert_eq!((d.lqr.k.nrows(), d.lqr.k.ncols()), (1, 4));
        for (j, &want) in printed.iter().enumerate() {
            let k = d.lqr.k[(0, j)];
            assert!(
                (k - want).abs() <= 0.5e-4 + 1e-12,
                "location {}: K[{j}] = {k} does not round to the printed {want}",
                i + 1
            );
            assert_eq!(round_to(k, 4), want, "location {}: K[{j}] = {k}", i + 1);
        }
    }
}

#[test]
fn table_1_and_its_ratios() {
    let sys = system();
    let f = fixture();
    assert_eq!(spec().samples(), f.samples);
    let j: Vec<f64> = (1..=3).map(|loc| paper_design(&sys, loc).cost).collect();
    for (loc, (&got, &want)) in j.iter().zip(&PRINTED_J).enumerate() {
        assert_eq!(round_to(got, 2), want, "location {}: J = {got}", loc + 1);
    }
    // Abstract: location 1 costs 1.31 times, location 2 2.87 times location 3.
    assert_eq!(round_to(j[0] / j[2], 2), 1.31, "J1/J3 = {}", j[0] / j[2]);
    assert_eq!(round_to(j[1] / j[2], 2), 2.87, "J2/J3 = {}", j[1] / j[2]);
    let best = (1..=3)
        .min_by(|&a, &b| j[a - 1].total_cmp(&j[b - 1]))
        .unwrap();
    assert_eq!(best, 3, "J = {j:?}");
}

#[test]
fn location_3_in_one_call() {
    // The README's library example: eq. (13) to its printed digits and the
    // J behind Table 1's 1.71.
    let d = paper_design(&system(), 3);
    let k: Vec<f64> = (0..4).map(|j| round_to(d.lqr.k[(0, j)], 4)).collect();
    assert_eq!(k, PRINTED_K[2], "K = {:?}", d.lqr.k);
    assert_eq!(round_to(d.cost, 4), 1.7075, "J = {}", d.cost);
    assert_eq!(d.locations, vec![3]);
    assert_eq!(d.discrete.dt, 0.001);
}

#[test]
fn one_call_design_is_the_studys() {
    // One pipeline: `design`, a `Designer` of the plant and `Study::design`
    // all pick B's columns from one all-locations ZOH (B = Γ B_c) and run
    // the same DLQR → criteria → limit steps, so they agree to the bit. The
    // study's model is a plant `design` takes too.
    let study = Study::from_json(PAPER_CONFIG).unwrap();
    let sys = system();
    for location in 1..=3 {
        let one = paper_design(&sys, location);
        let of_model = design(study.model(), &[location], &spec()).unwrap();
        assert_eq!(of_model, one, "location {location}");
        assert_eq!(
            study.design(&[location]).unwrap(),
            one,
            "location {location}"
        );
        assert_eq!(one.discrete.dt, 1e-3);
    }
}

#[test]
fn closed_loops_are_stable_and_lightly_damped() {
    let sys = system();
    let f = fixture();
    for loc in &f.locations {
        let rho = paper_design(&sys, loc.location).lqr.spectral_radius;
        assert!(
            rho < 1.0 && rho > 1.0 - 1e-3,
            "location {}: ρ = {rho}",
            loc.location
        );
        assert!(
            (rho - loc.spectral_radius).abs() <= 1e-12,
            "location {}: ρ = {rho}, SciPy {}",
            loc.location,
            loc.spectral_radius
        );
    }
}

#[test]
fn state_space_matches_fixture() {
    let sys = system();
    let f = fixture();
    let g_ref = to_mat(&f.g);
    for loc in &f.locations {
        let ss = sys.state_space(&[loc.location]).unwrap();
        // A_c and B_c (the fixture's g, h) are a handful of divisions; both
        // sides round the same way.
        let ea = rel_err_fro(ss.a.as_ref(), g_ref.as_ref());
        let eb = rel_err_fro(ss.b.as_ref(), to_mat(&loc.h).as_ref());
        assert!(
            ea <= 1e-15 && eb <= 1e-15,
            "location {}: A_c {ea:e}, B_c {eb:e}",
            loc.location
        );
    }
}

#[test]
fn exponentials_match_scipy() {
    let sys = system();
    let f = fixture();
    let ss = sys.state_space(&[1]).unwrap();
    let a_dt = Mat::from_fn(4, 4, |i, j| ss.a[(i, j)] * f.dt);
    let e = expm(a_dt.as_ref()).unwrap();
    let err = rel_err_1(e.as_ref(), to_mat(&f.expm_g_dt).as_ref());
    eprintln!("expm(A_c dt): relative 1-norm error {err:.3e}");
    assert!(err <= 1e-13, "expm(A_c dt): {err:e}");
    for loc in &f.locations {
        let ss = sys.state_space(&[loc.location]).unwrap();
        let aug = Mat::from_fn(5, 5, |i, j| match (i < 4, j < 4) {
            (true, true) => ss.a[(i, j)] * f.dt,
            (true, false) => ss.b[(i, 0)] * f.dt,
            _ => 0.0,
        });
        let e = expm(aug.as_ref()).unwrap();
        let err = rel_err_1(e.as_ref(), to_mat(&loc.expm_augmented_dt).as_ref());
        eprintln!("expm(augmented), location {}: {err:.3e}", loc.location);
        assert!(
            err <= 1e-13,
            "expm(augmented), location {}: {err:e}",
            loc.location
        );
    }
}

#[test]
fn zoh_riccati_gain_and_criterion_match_scipy() {
    let sys = system();
    let f = fixture();
    assert_eq!(spec().samples(), f.samples);
    for loc in &f.locations {
        let PlacementDesign {
            discrete: d,
            lqr,
            cost,
            ..
        } = paper_design(&sys, loc.location);
        assert_eq!(d.dt, f.dt);
        let k_ref = to_mat(&loc.k);
        let errs = [
            (
                "A",
                rel_err_fro(d.a.as_ref(), to_mat(&loc.a).as_ref()),
                1e-12,
            ),
            (
                "B",
                rel_err_fro(d.b.as_ref(), to_mat(&loc.b).as_ref()),
                1e-12,
            ),
            (
                "P",
                rel_err_fro(lqr.p.as_ref(), to_mat(&loc.p).as_ref()),
                1e-9,
            ),
            ("K", rel_err_fro(lqr.k.as_ref(), k_ref.as_ref()), 1e-9),
            (
                "K (control.dlqr)",
                rel_err_fro(lqr.k.as_ref(), to_mat(&loc.k_control).as_ref()),
                1e-9,
            ),
            ("J", rel_err_scalar(cost, loc.j), 1e-9),
        ];
        for (what, err, tol) in errs {
            eprintln!("location {}: {what} relative error {err:.3e}", loc.location);
            assert!(
                err <= tol,
                "location {}: {what} relative error {err:e} > {tol:e}",
                loc.location
            );
        }
    }
}

#[test]
fn fixture_agrees_with_the_paper_too() {
    // Guards the fixture itself: SciPy's numbers reproduce the printed ones.
    let f = fixture();
    for (loc, (printed_k, printed_j)) in f.locations.iter().zip(PRINTED_K.iter().zip(PRINTED_J)) {
        for (j, &want) in printed_k.iter().enumerate() {
            assert_eq!(
                round_to(loc.k[0][j], 4),
                want,
                "fixture location {}",
                loc.location
            );
        }
        assert_eq!(
            round_to(loc.j, 2),
            printed_j,
            "fixture location {}",
            loc.location
        );
    }
}
