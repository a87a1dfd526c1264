//! The spec's checks name the field; `design` rejects a spec that does not
//! fit the plant or the placement, naming the field too.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use faer::{mat, Mat};
use quell_criterion::{QuadraticCost, SumAbsDisplacement};
use quell_design::{design, DesignError, DesignSpec};
use quell_lqr::DareOptions;
use quell_plant::{Chain, PlantError};

mod common;
use common::paper;

fn field_of(e: DesignError) -> &'static str {
    match e {
        DesignError::Missing { field } | DesignError::Invalid { field, .. } => field,
        other => panic!("not a spec error: {other:?}"),
    }
}

#[test]
fn the_paper_spec_builds() {
    let s = paper().build().unwrap();
    assert_eq!(s.dt(), 1e-3);
    assert_eq!(s.samples(), 10_000);
    assert_eq!(s.initial_state(), &[1e-3, 0.0, 0.0, 0.0]);
    assert_eq!(s.criterion().name(), "sum_abs_displacement");
    assert_eq!(s.weights().r()[(0, 0)], 0.01);
    assert_eq!(paper().samples(25).build().unwrap().samples(), 25);
}

#[test]
fn every_required_field_is_named_when_missing() {
    let q = Mat::<f64>::identity(4, 4);
    let r = Mat::<f64>::identity(1, 1);
    let full = |skip: &str| {
        let mut b = DesignSpec::builder();
        if skip != "dt" {
            b = b.dt(1e-3);
        }
        if skip != "weights" {
            b = b.weights(q.as_ref(), r.as_ref());
        }
        if skip != "criterion" {
            b = b.criterion(Box::new(SumAbsDisplacement));
        }
        if skip != "initial_state" {
            b = b.initial_state(&[1.0, 0.0, 0.0, 0.0]);
        }
        if skip != "horizon" {
            b = b.samples(10);
        }
        b.build()
    };
    assert!(full("").is_ok());
    for field in ["dt", "weights", "criterion", "initial_state", "horizon"] {
        assert_eq!(
            full(field).unwrap_err(),
            DesignError::Missing { field },
            "{field}"
        );
    }
}

#[test]
fn invalid_fields_are_named() {
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(field_of(paper().dt(dt).build().unwrap_err()), "dt");
    }
    let q_indefinite = mat![[1.0, 0.0], [0.0, -1.0]];
    let r = mat![[1.0]];
    let e = paper().weights(q_indefinite.as_ref(), r.as_ref()).build();
    assert_eq!(field_of(e.unwrap_err()), "q");
    let q = Mat::<f64>::identity(2, 2);
    for r_bad in [mat![[0.0]], mat![[f64::NAN]]] {
        let e = paper().weights(q.as_ref(), r_bad.as_ref()).build();
        assert_eq!(field_of(e.unwrap_err()), "r");
    }
    let r_asym = mat![[1.0, 0.5], [0.0, 1.0]];
    let e = paper().weights(q.as_ref(), r_asym.as_ref()).build();
    assert_eq!(field_of(e.unwrap_err()), "r");
    let e = paper().initial_state(&[0.0, f64::NAN]).build();
    assert_eq!(field_of(e.unwrap_err()), "initial_state");
    // Shorter than one sample, and not finite.
    for t in [1e-4, f64::INFINITY] {
        assert_eq!(field_of(paper().horizon(t).build().unwrap_err()), "horizon");
    }
    assert_eq!(field_of(paper().samples(0).build().unwrap_err()), "samples");
    let bad = DareOptions {
        tolerance: -1.0,
        ..DareOptions::default()
    };
    assert_eq!(
        field_of(paper().options(bad).build().unwrap_err()),
        "options"
    );
}

#[test]
fn a_spec_that_does_not_fit_the_plant_names_the_field() {
    let plant = Chain::paper().build().unwrap();
    let spec = paper().build().unwrap();
    // R is 1×1: one actuator only.
    let e = design(&plant, &[1, 3], &spec).unwrap_err();
    assert_eq!(field_of(e), "r");
    let q3 = Mat::<f64>::identity(3, 3);
    let r = mat![[0.01]];
    let spec = paper().weights(q3.as_ref(), r.as_ref()).build().unwrap();
    assert_eq!(field_of(design(&plant, &[3], &spec).unwrap_err()), "q");
    let spec = paper().initial_state(&[1e-3, 0.0]).build().unwrap();
    assert_eq!(
        field_of(design(&plant, &[3], &spec).unwrap_err()),
        "initial_state"
    );
    let spec = paper().build().unwrap();
    assert_eq!(
        design(&plant, &[4], &spec).unwrap_err(),
        DesignError::Plant(PlantError::LocationOutOfRange {
            location: 4,
            count: 3
        })
    );
}

#[test]
fn two_actuators_and_another_criterion() {
    // x₀ᵀ P x₀ is the LQR cost-to-go: the design's own P gives it back.
    let plant = Chain::paper().build().unwrap();
    let q = Mat::<f64>::identity(4, 4);
    let r = Mat::from_fn(2, 2, |i, j| if i == j { 0.01 } else { 0.0 });
    let x0 = [1e-3, 0.0, 0.0, 0.0];
    let spec = paper()
        .weights(q.as_ref(), r.as_ref())
        .criterion(Box::new(QuadraticCost))
        .build()
        .unwrap();
    let d = design(&plant, &[3, 1], &spec).unwrap();
    assert_eq!(d.locations, vec![3, 1]);
    assert_eq!((d.lqr.k.nrows(), d.lqr.k.ncols()), (2, 4));
    assert_eq!((d.discrete.b.nrows(), d.discrete.b.ncols()), (4, 2));
    // Input j is the actuator at locations[j]: the ZOH of the plant's model
    // in that order (Γ·B_c against the augmented exponential: to rounding).
    let ss = plant.state_space(&[3, 1]).unwrap();
    let (_, b) = quell_linalg::zoh(ss.a.as_ref(), ss.b.as_ref(), 1e-3).unwrap();
    assert!((&d.discrete.b - &b).norm_max() <= 1e-15 * b.norm_max());
    assert!((ss.b[(3, 0)] + 1.0 / 5.0).abs() < 1e-16, "−1/M₂ on q̇₂");
    let p = &d.lqr.p;
    let want: f64 = (0..4)
        .flat_map(|i| (0..4).map(move |j| (i, j)))
        .map(|(i, j)| x0[i] * p[(i, j)] * x0[j])
        .sum();
    assert!(
        (d.cost - want).abs() <= 1e-14 * want.abs(),
        "{} vs {want}",
        d.cost
    );
    assert!(d.lqr.spectral_radius < 1.0);
}
