//! Properties of the chain builder.
//!
//! * M, C, K are symmetric, exactly: the assembly adds each element's
//!   contribution to (l, r) and (r, l) with the same operation.
//! * The energy identity qᵀKq = Σₑ kₑ (q_e − q_{e−1})² (walls q₀ = q_{n+1} = 0),
//!   and the same for C, to rounding (≤ 8·n·u·Σ|terms|).
//! * K is positive definite when a wall spring exists (k₁ > 0 or kₙ₊₁ > 0)
//!   and every spring is > 0 (Cholesky succeeds); with both wall springs 0,
//!   K·1 = 0 (the rigid-body mode).
//! * The state space is G = [[0, I], [−M⁻¹K, −M⁻¹C]], H = [0; M⁻¹F] (to 8 u:
//!   the Cholesky solve with the diagonal M rounds through √mᵢ).
//! * Invalid parameters (NaN, ±∞, negative; a zero mass) are rejected with
//!   the field and index of the first bad value; wrong lengths with the field.
//!
//! `PROPTEST_CASES` overrides the case counts.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use faer::Side;
use proptest::prelude::*;
use quell_plant::{Chain, PlantError};
use quell_test_support::config;

const U: f64 = f64::EPSILON / 2.0;

/// A positive value spread over many decades.
fn positive() -> impl Strategy<Value = f64> {
    (-6.0f64..6.0, 1.0f64..10.0).prop_map(|(e, m)| m * 10f64.powf(e))
}

/// A non-negative value: zero in about one case out of five.
fn non_negative() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 4 => positive()]
}

/// A valid chain of 1 … 30 masses.
fn chain() -> impl Strategy<Value = Chain> {
    (1usize..=30).prop_flat_map(|n| {
        (
            prop::collection::vec(positive(), n),
            prop::collection::vec(non_negative(), n + 1),
            prop::collection::vec(non_negative(), n + 1),
        )
            .prop_map(|(masses, stiffness, damping)| Chain {
                masses,
                stiffness,
                damping,
            })
    })
}

/// A chain whose springs are all > 0 (so a wall spring exists).
fn stiff_chain() -> impl Strategy<Value = Chain> {
    (1usize..=30).prop_flat_map(|n| {
        (
            prop::collection::vec(positive(), n),
            prop::collection::vec(positive(), n + 1),
            prop::collection::vec(non_negative(), n + 1),
        )
            .prop_map(|(masses, stiffness, damping)| Chain {
                masses,
                stiffness,
                damping,
            })
    })
}

/// Σₑ wₑ (q_e − q_{e−1})² with walls at 0, and Σ|terms| for the tolerance.
fn element_energy(w: &[f64], q: &[f64]) -> (f64, f64) {
    let n = q.len();
    let at = |i: isize| -> f64 {
        if i < 0 || i as usize >= n {
            0.0
        } else {
            q[i as usize]
        }
    };
    let mut sum = 0.0;
    for (e, &we) in w.iter().enumerate() {
        let d = at(e as isize) - at(e as isize - 1);
        sum += we * d * d;
    }
    (sum, sum.abs())
}

fn quad(m: faer::MatRef<'_, f64>, q: &[f64]) -> (f64, f64) {
    let n = q.len();
    let mut s = 0.0;
    let mut a = 0.0;
    for i in 0..n {
        for j in 0..n {
            let t = q[i] * m[(i, j)] * q[j];
            s += t;
            a += t.abs();
        }
    }
    (s, a)
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn matrices_are_symmetric_and_match_the_energy(c in chain(), seed in any::<u64>()) {
        let s = c.build().unwrap();
        let n = c.masses.len();
        for (name, m) in [("M", s.mass()), ("C", s.damping()), ("K", s.stiffness())] {
            for i in 0..n {
                for j in 0..n {
                    prop_assert_eq!(m[(i, j)].to_bits(), m[(j, i)].to_bits(), "{} ({}, {})", name, i, j);
                    if i.abs_diff(j) > 1 {
                        prop_assert_eq!(m[(i, j)], 0.0, "{} is tridiagonal", name);
                    }
                }
            }
        }
        for i in 0..n {
            prop_assert_eq!(s.mass()[(i, i)], c.masses[i]);
        }
        // A pseudo-random displacement from the seed.
        let q: Vec<f64> = (0..n)
            .map(|i| (((seed >> (i % 60)) & 0xff) as f64 - 127.5) / 100.0)
            .collect();
        for (name, m, w) in [("K", s.stiffness(), &c.stiffness), ("C", s.damping(), &c.damping)] {
            let (x, ax) = quad(m, &q);
            let (y, ay) = element_energy(w, &q);
            prop_assert!(
                (x - y).abs() <= 8.0 * n as f64 * U * (ax + ay) + f64::MIN_POSITIVE,
                "{}: qᵀ{}q = {} vs Σ wₑ Δq² = {}", name, name, x, y
            );
        }
    }

    #[test]
    fn stiffness_is_positive_definite_with_a_wall_spring(c in stiff_chain(), which in 0usize..3) {
        // Keep k₁ > 0, kₙ₊₁ > 0 or both; the other wall spring may be removed.
        let mut c = c;
        let n = c.masses.len();
        match which {
            0 => c.stiffness[n] = 0.0,
            1 => c.stiffness[0] = 0.0,
            _ => {}
        }
        let s = c.build().unwrap();
        let k = s.stiffness();
        prop_assert!(k.llt(Side::Lower).is_ok(), "K not PD: {:?}", c.stiffness);
        let eig = k.self_adjoint_eigenvalues(Side::Lower).unwrap();
        prop_assert!(eig.iter().all(|&l| l > 0.0), "eigenvalues {:?}", eig);
    }

    #[test]
    fn free_chain_has_a_rigid_body_mode(c in stiff_chain()) {
        let mut c = c;
        let n = c.masses.len();
        c.stiffness[0] = 0.0;
        c.stiffness[n] = 0.0;
        c.damping[0] = 0.0;
        c.damping[n] = 0.0;
        let s = c.build().unwrap();
        for (name, m, w) in [("K", s.stiffness(), &c.stiffness), ("C", s.damping(), &c.damping)] {
            let scale: f64 = w.iter().sum();
            for i in 0..n {
                let row: f64 = (0..n).map(|j| m[(i, j)]).sum();
                prop_assert!(row.abs() <= 4.0 * U * scale, "{}·1 row {}: {}", name, i, row);
            }
        }
    }

    #[test]
    fn state_space_has_the_first_order_form(c in chain(), loc_seed in any::<u64>()) {
        let s = c.build().unwrap();
        let n = c.masses.len();
        prop_assert_eq!(s.locations(), n + 1);
        prop_assert_eq!(s.states(), 2 * n);
        let location = (loc_seed % (n as u64 + 1)) as usize + 1;
        let ss = s.state_space(&[location]).unwrap();
        prop_assert_eq!((ss.a.nrows(), ss.a.ncols(), ss.b.nrows(), ss.b.ncols()), (2 * n, 2 * n, 2 * n, 1));
        for i in 0..n {
            for j in 0..n {
                prop_assert_eq!(ss.a[(i, j)], 0.0);
                prop_assert_eq!(ss.a[(i, n + j)], f64::from(u8::from(i == j)));
                // M is diagonal: −M⁻¹K is −K/mᵢ row by row.
                let want_k = -s.stiffness()[(i, j)] / c.masses[i];
                let want_c = -s.damping()[(i, j)] / c.masses[i];
                prop_assert!(
                    (ss.a[(n + i, j)] - want_k).abs() <= 8.0 * U * want_k.abs(),
                    "A[{}, {}] = {:e}, want {:e}", n + i, j, ss.a[(n + i, j)], want_k
                );
                prop_assert!(
                    (ss.a[(n + i, n + j)] - want_c).abs() <= 8.0 * U * want_c.abs(),
                    "A[{}, {}] = {:e}, want {:e}", n + i, n + j, ss.a[(n + i, n + j)], want_c
                );
            }
            prop_assert_eq!(ss.b[(i, 0)], 0.0);
            // Element e pushes mass e (+1) and mass e−1 (−1), 1-based.
            let f = if i + 1 == location {
                1.0
            } else if i + 2 == location {
                -1.0
            } else {
                0.0
            };
            let want = f / c.masses[i];
            prop_assert!(
                (ss.b[(n + i, 0)] - want).abs() <= 8.0 * U * want.abs(),
                "B[{}] = {:e}, want {:e}", n + i, ss.b[(n + i, 0)], want
            );
        }
    }

    #[test]
    fn bad_parameters_name_field_and_index(
        c in chain(),
        field in 0usize..3,
        index_seed in any::<usize>(),
        bad in prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(-f64::MIN_POSITIVE),
            Just(-5e-324),
            (-300.0f64..300.0).prop_map(|e| -(10f64.powf(e))),
            Just(0.0),
            Just(-0.0),
        ],
    ) {
        let mut c = c;
        let (name, list): (&str, &mut Vec<f64>) = match field {
            0 => ("masses", &mut c.masses),
            1 => ("stiffness", &mut c.stiffness),
            _ => ("damping", &mut c.damping),
        };
        let index = index_seed % list.len();
        list[index] = bad;
        // Zero (either sign) is a valid stiffness or damping, not a valid mass.
        let valid = field > 0 && bad == 0.0;
        let result = c.validate();
        if valid {
            prop_assert!(result.is_ok(), "{:?}", result);
            prop_assert!(c.build().is_ok());
        } else {
            match result {
                Err(PlantError::Parameter { field: f, index: i, value, .. }) => {
                    prop_assert_eq!(f, name);
                    prop_assert_eq!(i, index);
                    prop_assert!(value.to_bits() == bad.to_bits(), "value {} vs {}", value, bad);
                }
                other => prop_assert!(false, "expected Parameter for {}[{}] = {}, got {:?}", name, index, bad, other),
            }
            prop_assert!(c.build().is_err());
        }
    }

    /// Two bad values: the first in the order masses, stiffness, damping and
    /// by index is reported.
    #[test]
    fn the_first_bad_value_is_reported(c in chain(), a in any::<(usize, usize)>(), b in any::<(usize, usize)>()) {
        let mut c = c;
        let place = |c: &mut Chain, (f, i): (usize, usize)| -> (usize, usize) {
            let list = match f % 3 {
                0 => &mut c.masses,
                1 => &mut c.stiffness,
                _ => &mut c.damping,
            };
            let i = i % list.len();
            list[i] = f64::NAN;
            (f % 3, i)
        };
        let first = place(&mut c, a).min(place(&mut c, b));
        let name = ["masses", "stiffness", "damping"][first.0];
        let got = c.validate();
        let ok = matches!(
            &got,
            Err(PlantError::Parameter { field, index, .. }) if *field == name && *index == first.1
        );
        prop_assert!(ok, "expected {}[{}], got {:?}", name, first.1, got);
    }

    #[test]
    fn wrong_lengths_name_the_field(c in chain(), field in 0usize..2, delta in prop_oneof![Just(-1isize), 1isize..4]) {
        let mut c = c;
        let n = c.masses.len();
        let name = ["stiffness", "damping"][field];
        let list = if field == 0 { &mut c.stiffness } else { &mut c.damping };
        let len = (list.len() as isize + delta).max(0) as usize;
        list.resize(len, 1.0);
        prop_assert_eq!(
            c.validate(),
            Err(PlantError::Length { field: name, expected: n + 1, got: len })
        );
    }
}

#[test]
fn empty_chain_is_rejected() {
    let c = Chain {
        masses: vec![],
        stiffness: vec![1.0],
        damping: vec![0.0],
    };
    assert_eq!(c.validate(), Err(PlantError::Empty));
    assert!(c.build().is_err());
}

/// Finite, valid parameters whose M⁻¹K overflows are rejected at build time
/// (the state space would not be finite).
#[test]
fn overflowing_state_space_is_rejected() {
    for (m, k, c) in [
        (1e-320, 1.0, 0.0),
        (1e-300, 1e10, 0.0),
        (1e-10, 1e300, 0.0),
        (1e-310, 0.0, 1.0),
    ] {
        let chain = Chain {
            masses: vec![m, 1.0],
            stiffness: vec![k, k, k],
            damping: vec![c, c, c],
        };
        match chain.build() {
            Err(PlantError::Matrix { field, .. }) => {
                assert!(
                    ["stiffness", "damping", "influence"].contains(&field),
                    "{field}"
                )
            }
            Ok(s) => {
                let ss = s.state_space(&[1]).unwrap();
                panic!(
                    "m = {m:e}, k = {k:e}: built, A finite: {}",
                    quell_linalg::is_finite(ss.a.as_ref())
                );
            }
            Err(e) => panic!("unexpected {e:?}"),
        }
    }
    // Huge but finite springs that overflow in the assembly (k + k = ∞).
    let chain = Chain {
        masses: vec![1.0, 1.0],
        stiffness: vec![1e308, 1e308, 1e308],
        damping: vec![0.0; 3],
    };
    assert!(matches!(
        chain.build(),
        Err(PlantError::Matrix {
            field: "stiffness",
            ..
        })
    ));
}
