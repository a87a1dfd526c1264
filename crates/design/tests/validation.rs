//! The validation loop on a model whose added mode no actuator drives and
//! no output or sensor sees: it must give exactly the nominal loop's J, a
//! zero residual share, and ρ = max(ρ_nominal, the added mode's |λ|).
#![allow(clippy::unwrap_used)]

use faer::Mat;
use quell_criterion::SumAbsDisplacement;
use quell_design::{DesignSpec, Designer, Estimator, Sensors, Validation};
use quell_linalg::StateSpace;

/// ẋ = A x + B u, x = [η; η̇] of decoupled modes ω, ζ; B rows `b` per mode,
/// C = [c 0].
fn modal(omega: &[f64], zeta: f64, b: &[[f64; 2]], c: &[f64]) -> StateSpace {
    let r = omega.len();
    let a = Mat::from_fn(2 * r, 2 * r, |i, j| match (i < r, j < r) {
        (true, false) => f64::from(u8::from(j - r == i)),
        (false, true) if i - r == j => -omega[j] * omega[j],
        (false, false) if i == j => -2.0 * zeta * omega[i - r],
        _ => 0.0,
    });
    let bm = Mat::from_fn(2 * r, 2, |i, j| if i < r { 0.0 } else { b[i - r][j] });
    let cm = Mat::from_fn(1, 2 * r, |_, j| if j < r { c[j] } else { 0.0 });
    StateSpace::new(a, bm, cm).unwrap()
}

#[test]
fn an_unseen_undriven_mode_changes_nothing() {
    let nominal = modal(&[10.0, 27.0], 0.02, &[[1.0, 0.3], [-0.5, 1.0]], &[1.0, 0.7]);
    let big = modal(
        &[10.0, 27.0, 60.0],
        0.02,
        &[[1.0, 0.3], [-0.5, 1.0], [0.0, 0.0]],
        &[1.0, 0.7, 0.0],
    );
    let x0 = [1e-3, -5e-4, 0.0, 0.0];
    let spec = DesignSpec::builder()
        .dt(1e-3)
        .weights(
            Mat::identity(4, 4).as_ref(),
            Mat::from_fn(1, 1, |_, _| 0.1).as_ref(),
        )
        .criterion(Box::new(SumAbsDisplacement))
        .initial_state(&x0)
        .samples(3000)
        .build()
        .unwrap();
    // Sensors on η₁ and η̇₂ (and not on the added mode).
    let sensors = |n: usize| {
        Mat::from_fn(2, n, |i, j| {
            f64::from(u8::from((i, j) == (0, 0) || (i, j) == (1, n / 2 + 1)))
        })
    };
    let mut x0_big = vec![0.0; 6];
    x0_big[..2].copy_from_slice(&x0[..2]);
    let rho_added = (-0.02 * 60.0 * 1e-3f64).exp();
    for lqg in [false, true] {
        let mut d = Designer::from_state_space(&nominal, spec.clone()).unwrap();
        if lqg {
            d = d
                .with_estimator(Estimator {
                    sensors: Sensors::Fixed(sensors(4)),
                    process_noise: Mat::from_fn(4, 2, |i, j| f64::from(u8::from(i == j + 2))),
                    force_std: 0.1,
                    measurement_noise_std: 1e-3,
                })
                .unwrap();
        }
        let d = d
            .with_validation(Validation {
                model: big.clone(),
                initial_state: x0_big.clone(),
                sensors: lqg.then(|| Sensors::Fixed(sensors(6))),
                rank: true,
            })
            .unwrap();
        let e = d.evaluate(&[2]).unwrap();
        let v = e.validation.unwrap();
        assert!(v.stable);
        let rel = (v.cost.unwrap() - e.nominal_cost).abs() / e.nominal_cost;
        assert!(rel < 1e-12, "lqg {lqg}: {rel:e}");
        assert_eq!(e.cost, v.cost.unwrap());
        assert_eq!(v.residual_share, Some(0.0));
        let want = e
            .lqr
            .spectral_radius
            .max(rho_added)
            .max(e.lqg.as_ref().map_or(0.0, |l| l.kalman.spectral_radius));
        assert!(
            (v.spectral_radius - want).abs() < 1e-12,
            "lqg {lqg}: {} vs {want}",
            v.spectral_radius
        );
    }
}
