//! The `Designer`: one ZOH for every location, then any placement; a user's
//! own (A, B, C) continuous or discrete; criteria lists, partial
//! placements and the input limit.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use faer::{mat, Mat};
use quell_criterion::{
    by_name, ControlEffort, Criterion, HacLiu, PeakInput, QuadraticCost, SumAbsDisplacement,
};
use quell_design::{DesignError, Designer};
use quell_linalg::StateSpace;
use quell_plant::Chain;

mod common;
use common::paper;

fn paper_plant() -> quell_plant::SecondOrderSystem {
    Chain::paper().build().unwrap()
}

#[test]
fn the_paper_table_from_a_users_own_state_space() {
    // The README's path: a user's continuous (A, B) with C, dt, Q, R → K, P,
    // A − BK and J of one placement, Table 1's numbers.
    let ss = paper_plant().state_space(&[1, 2, 3]).unwrap();
    let designer = Designer::from_state_space(&ss, paper().build().unwrap()).unwrap();
    let want = [(1, "2.2392"), (2, "4.8963"), (3, "1.7075")];
    for (location, j) in want {
        let d = designer.design(&[location]).unwrap();
        assert_eq!(format!("{:.4}", d.cost), j, "location {location}");
        assert!(d.lqr.spectral_radius < 1.0);
    }
    let k = designer.design(&[3]).unwrap().lqr.k;
    let k: Vec<String> = (0..4).map(|j| format!("{:.4}", k[(0, j)])).collect();
    assert_eq!(k, ["12.3341", "-3.4247", "-1.1017", "-11.5433"]);
}

#[test]
fn a_plant_and_its_state_space_design_alike_to_the_bit() {
    let plant = paper_plant();
    let from_plant = Designer::new(&plant, paper().build().unwrap()).unwrap();
    let ss = plant.state_space(&[1, 2, 3]).unwrap();
    let from_ss = Designer::from_state_space(&ss, paper().build().unwrap()).unwrap();
    assert_eq!(from_plant.discrete(), from_ss.discrete());
    assert_eq!(from_plant.locations(), 3);
    for l in 1..=3 {
        assert_eq!(
            from_plant.design(&[l]).unwrap(),
            from_ss.design(&[l]).unwrap()
        );
    }
}

#[test]
fn a_discrete_model_designs_as_its_continuous_one() {
    let plant = paper_plant();
    let spec = || paper().criterion(Box::new(QuadraticCost)).build().unwrap();
    let continuous = Designer::new(&plant, spec()).unwrap();
    let discrete = Designer::from_discrete(continuous.discrete(), spec()).unwrap();
    for l in 1..=3 {
        let (a, b) = (
            continuous.design(&[l]).unwrap(),
            discrete.design(&[l]).unwrap(),
        );
        assert_eq!(a, b, "location {l}");
    }
    // No continuous model: the gramian criteria are refused, naming the field.
    let gramian = paper().criterion(Box::new(HacLiu)).build().unwrap();
    let e = Designer::from_discrete(continuous.discrete(), gramian).err();
    assert!(
        matches!(&e, Some(DesignError::Invalid { field: "criteria", rule }) if rule.contains("hac_liu")),
        "{e:?}"
    );
    // Its dt is the spec's.
    let other_dt = paper().dt(2e-3).build().unwrap();
    let e = Designer::from_discrete(continuous.discrete(), other_dt).err();
    assert!(
        matches!(e, Some(DesignError::Invalid { field: "dt", .. })),
        "{e:?}"
    );
}

#[test]
fn a_bad_user_model_names_the_matrix() {
    let ss = StateSpace {
        a: Mat::identity(2, 2),
        b: Mat::zeros(3, 1),
        c: Mat::zeros(1, 2),
    };
    let e = Designer::from_state_space(&ss, paper().build().unwrap()).err();
    assert!(
        matches!(
            &e,
            Some(DesignError::Discretisation(
                quell_linalg::LinalgError::DimensionMismatch { what: "B", .. }
            ))
        ),
        "{e:?}"
    );
    // Q has 4 rows: a 2-state model does not fit, named `q`.
    let ss = StateSpace {
        a: mat![[0.0, 1.0], [-1.0, -0.1]],
        b: mat![[0.0], [1.0]],
        c: mat![[1.0, 0.0]],
    };
    let e = Designer::from_state_space(&ss, paper().build().unwrap()).err();
    assert!(
        matches!(e, Some(DesignError::Invalid { field: "q", .. })),
        "{e:?}"
    );
}

#[test]
fn every_criterion_of_the_list_is_its_own_value() {
    // Σ|q| ranks; x₀ᵀPx₀ and Σuᵀu beside it equal their values as the ranked one.
    let plant = paper_plant();
    let names = ["sum_abs_displacement", "quadratic_cost", "control_effort"];
    let list: Vec<Box<dyn Criterion>> = names.iter().map(|n| by_name(n).unwrap()).collect();
    let spec = paper().criteria(list).build().unwrap();
    assert_eq!(spec.criteria().len(), 3);
    let all = Designer::new(&plant, spec).unwrap().design(&[2]).unwrap();
    assert_eq!(all.criteria.len(), 2);
    for (i, (name, value)) in all.criteria.iter().enumerate() {
        assert_eq!(name, names[i + 1]);
        let single = paper().criterion(by_name(name).unwrap()).build().unwrap();
        let alone = Designer::new(&plant, single).unwrap().design(&[2]).unwrap();
        let v = value.unwrap();
        // The shared transient sums u as the single pass does, to rounding.
        assert!(
            (v - alone.cost).abs() <= 1e-12 * alone.cost.abs(),
            "{name}: {v} vs {}",
            alone.cost
        );
    }
    let single = Designer::new(&plant, paper().build().unwrap()).unwrap();
    assert_eq!(all.cost, single.design(&[2]).unwrap().cost);
    // Replacing the ranked criterion keeps the others.
    let swapped = Designer::new(
        &plant,
        paper()
            .criteria(vec![Box::new(SumAbsDisplacement), Box::new(ControlEffort)])
            .build()
            .unwrap(),
    )
    .unwrap()
    .with_criterion(Box::new(QuadraticCost));
    let d = swapped.design(&[2]).unwrap();
    assert_eq!(d.criteria[0].0, "control_effort");
    assert_eq!(swapped.spec().criterion().name(), "quadratic_cost");
}

#[test]
fn the_input_limit_refuses_a_larger_peak_with_the_plants_unit() {
    let plant = paper_plant();
    let peak = Designer::new(
        &plant,
        paper().criterion(Box::new(PeakInput)).build().unwrap(),
    )
    .unwrap()
    .design(&[3])
    .unwrap()
    .cost;
    assert!(peak > 0.0);
    let ok = paper().max_input(peak * 1.01).build().unwrap();
    assert!(Designer::new(&plant, ok).unwrap().design(&[3]).is_ok());
    let tight = paper().max_input(peak * 0.99).build().unwrap();
    let e = Designer::new(&plant, tight)
        .unwrap()
        .design(&[3])
        .unwrap_err();
    match e {
        DesignError::InputLimit { peak: p, max, unit } => {
            assert_eq!((p, unit), (peak, "N"));
            assert_eq!(max, peak * 0.99);
        }
        other => panic!("{other:?}"),
    }
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = paper().max_input(bad).build().unwrap_err();
        assert!(
            matches!(
                e,
                DesignError::Invalid {
                    field: "max_input",
                    ..
                }
            ),
            "{bad}"
        );
    }
}

#[test]
fn a_partial_placement_takes_rs_leading_block() {
    // R = diag(0.01, 5): one actuator is weighted 0.01, exactly as with R = 0.01.
    let plant = paper_plant();
    let r2 = mat![[0.01, 0.0], [0.0, 5.0]];
    let two = paper()
        .weights(Mat::<f64>::identity(4, 4).as_ref(), r2.as_ref())
        .build()
        .unwrap();
    let two = Designer::new(&plant, two).unwrap();
    let one = Designer::new(&plant, paper().build().unwrap()).unwrap();
    assert_eq!(two.design(&[3]).unwrap(), one.design(&[3]).unwrap());
    assert_eq!(two.design(&[3, 1]).unwrap().lqr.k.nrows(), 2);
    // More actuators than R has rows: named `r`.
    let e = one.design(&[1, 3]).unwrap_err();
    assert!(
        matches!(e, DesignError::Invalid { field: "r", .. }),
        "{e:?}"
    );
    assert!(matches!(
        one.design(&[]).unwrap_err(),
        DesignError::Invalid { field: "r", .. }
    ));
}

#[test]
fn evaluate_is_design_without_the_model() {
    let designer = Designer::new(&paper_plant(), paper().build().unwrap()).unwrap();
    let d = designer.design(&[1]).unwrap();
    let e = designer.evaluate(&[1]).unwrap();
    assert_eq!((e.locations, e.lqr, e.cost), (d.locations, d.lqr, d.cost));
    assert_eq!(d.discrete.a, designer.discrete().a);
    assert_eq!(d.discrete.c, designer.discrete().c);
}
