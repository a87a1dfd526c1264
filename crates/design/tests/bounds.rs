//! The bounds branch and bound prunes with, on random modal plants (modes
//! with random ω, ζ, modal inputs; Q = blkdiag(Ω², I) or a random positive
//! diagonal; a random diagonal R, not a multiple of I) and random
//! placements, nodes and supersets:
//!
//! * the modal-decoupling bound of every node holding T is ≤ J(T), for
//!   `quadratic_cost` (x(0) on one mode and on several) and
//!   `expected_quadratic_cost`;
//! * the monotone bound: J of the relaxation of a superset S ⊇ T is at
//!   least as good as J(T) for every built-in that claims `monotone`, and
//!   adding a location to a placement never makes J worse.
//!
//! Tolerance: the study lowers every bound by 1e-9 relative (`MARGIN`), so
//! each property allows 1e-9·|J|.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::sync::atomic::{AtomicUsize, Ordering};

/// Cases where the modal property was checked (a feasible T).
static CHECKED: AtomicUsize = AtomicUsize::new(0);

use faer::Mat;
use proptest::prelude::*;
use quell_criterion::{by_name, Sense};
use quell_design::{DesignSpec, Designer, ModalBound};
use quell_linalg::StateSpace;

/// A random modal plant and its designer's inputs.
#[derive(Debug, Clone)]
struct Case {
    omega: Vec<f64>,
    zeta: Vec<f64>,
    /// Modal inputs, modes × locations.
    inputs: Vec<Vec<f64>>,
    dt: f64,
    r: Vec<f64>,
    energy: bool,
    q: Vec<f64>,
    x0: Vec<f64>,
    /// Seeds of the placement, node and superset choices.
    picks: Vec<u32>,
}

fn case() -> impl Strategy<Value = Case> {
    (1usize..5, 3usize..8, 1usize..4).prop_flat_map(|(modes, locations, count)| {
        let count = count.min(locations);
        (
            prop::collection::vec(1.0f64..60.0, modes),
            prop::collection::vec(0.005f64..0.1, modes),
            prop::collection::vec(prop::collection::vec(-1.0f64..1.0, locations), modes),
            1e-3f64..2e-2,
            prop::collection::vec(1e-3f64..1.0, count),
            any::<bool>(),
            prop::collection::vec(0.1f64..10.0, 2 * modes),
            prop::collection::vec(-1.0f64..1.0, 2 * modes),
            prop::collection::vec(any::<u32>(), 3 * locations + 2),
        )
            .prop_map(|(omega, zeta, inputs, dt, r, energy, q, x0, picks)| Case {
                omega,
                zeta,
                inputs,
                dt,
                r,
                energy,
                q,
                x0,
                picks,
            })
    })
}

impl Case {
    fn modes(&self) -> usize {
        self.omega.len()
    }
    fn locations(&self) -> usize {
        self.inputs[0].len()
    }
    fn count(&self) -> usize {
        self.r.len()
    }

    /// x(0) on mode `only` alone, or on every mode.
    fn designer(&self, criterion: &str, only: Option<usize>) -> Designer {
        let n = self.modes();
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) if i - n == j => -self.omega[j] * self.omega[j],
            (false, false) if i == j => -2.0 * self.zeta[i - n] * self.omega[i - n],
            _ => 0.0,
        });
        let b = Mat::from_fn(2 * n, self.locations(), |i, t| {
            if i < n {
                0.0
            } else {
                self.inputs[i - n][t]
            }
        });
        let c = Mat::from_fn(n, 2 * n, |i, j| f64::from(u8::from(i == j)));
        let q = Mat::from_fn(2 * n, 2 * n, |i, j| match (i == j, self.energy, i < n) {
            (false, _, _) => 0.0,
            (true, true, true) => self.omega[i] * self.omega[i],
            (true, true, false) => 1.0,
            (true, false, _) => self.q[i],
        });
        let r = Mat::from_fn(self.count(), self.count(), |i, j| {
            if i == j {
                self.r[i]
            } else {
                0.0
            }
        });
        let x0: Vec<f64> = (0..2 * n)
            .map(|s| match only {
                Some(m) if s % n != m => 0.0,
                _ => self.x0[s],
            })
            .collect();
        let spec = DesignSpec::builder()
            .dt(self.dt)
            .weights(q.as_ref(), r.as_ref())
            .criterion(by_name(criterion).unwrap())
            .initial_state(&x0)
            .samples(10)
            .build()
            .unwrap();
        Designer::from_state_space(&StateSpace::new(a, b, c).unwrap(), spec).unwrap()
    }

    /// A placement T (1-based, ascending), a node (F ⊆ T, a pool ⊇ T ∖ F
    /// disjoint from F) and a superset S ⊇ T.
    fn sets(&self) -> (Vec<usize>, Vec<usize>, Vec<usize>, Vec<usize>) {
        let l = self.locations();
        let mut order: Vec<usize> = (1..=l).collect();
        for i in (1..l).rev() {
            order.swap(i, self.picks[i] as usize % (i + 1));
        }
        let mut t: Vec<usize> = order[..self.count()].to_vec();
        t.sort_unstable();
        let fixed_n = self.picks[l] as usize % (t.len() + 1);
        let fixed: Vec<usize> = t[..fixed_n].to_vec();
        let mut pool: Vec<usize> = t[fixed_n..].to_vec();
        let mut superset = t.clone();
        for (k, &o) in order[self.count()..].iter().enumerate() {
            if self.picks[l + 1 + k] % 2 == 0 {
                pool.push(o);
            }
            if self.picks[2 * l + 1 + k] % 2 == 0 {
                superset.push(o);
            }
        }
        pool.sort_unstable();
        superset.sort_unstable();
        (t, fixed, pool, superset)
    }
}

/// (bound − J)/(1e-9·|J|) for a lower bound (≤ 1 passes).
fn excess(bound: f64, j: f64) -> f64 {
    (bound - j) / (1e-9 * j.abs().max(f64::MIN_POSITIVE))
}

#[test]
fn the_modal_bound_is_below_j() {
    quell_test_support::run("modal bound ≤ J", 64, case(), |c| {
        let (t, fixed, pool, _) = c.sets();
        let m = t.len() - fixed.len();
        let mut worst = f64::NEG_INFINITY;
        for (criterion, only) in [
            ("quadratic_cost", Some(0)),
            ("quadratic_cost", None),
            ("expected_quadratic_cost", None),
        ] {
            let d = c.designer(criterion, only);
            let Ok(e) = d.evaluate(&t) else { continue };
            let Some(bound) = ModalBound::of(&d) else {
                panic!("no modal bound for {c:?}");
            };
            assert_eq!(bound.modes(), c.modes());
            let solves = AtomicUsize::new(0);
            let crit = d.spec().criterion();
            let node = bound.node(crit, &fixed, &pool, m, &solves).unwrap();
            let leaf = bound.node(crit, &t, &[], 0, &solves).unwrap();
            worst = worst.max(excess(node, e.cost)).max(excess(leaf, e.cost));
            CHECKED.fetch_add(1, Ordering::Relaxed);
            // One mode and R = r·I: the bound is the problem itself, J up to the grid (0.5 %).
            if c.modes() == 1 && c.r.iter().all(|&r| r == c.r[0]) {
                assert!(
                    leaf >= 0.99 * e.cost,
                    "{criterion}: leaf {leaf} against J {}",
                    e.cost
                );
            }
            // The node's bound is also below the leaf's: its relaxation is wider.
            worst = worst.max(excess(node, leaf));
        }
        worst
    });
    assert!(
        CHECKED.load(Ordering::Relaxed) >= 100,
        "too few designs were feasible"
    );
}

#[test]
fn the_monotone_bound_holds_for_every_monotone_built_in() {
    quell_test_support::run("relaxed superset vs J", 48, case(), |c| {
        let (t, _, _, superset) = c.sets();
        let mut worst = f64::NEG_INFINITY;
        for name in quell_criterion::BUILT_IN {
            let crit = by_name(name).unwrap();
            if !crit.monotone() {
                continue;
            }
            let d = c.designer(name, None);
            let (Ok(e), Ok(relaxed)) = (d.evaluate(&t), d.relaxed_cost(&superset)) else {
                continue;
            };
            let s = crit.sense();
            worst = worst.max(excess(s.minimised(relaxed), s.minimised(e.cost)));
            // J itself is monotone: one more location (R = ρ·I for both) is no worse.
            if superset.len() > t.len() {
                let fewer = d.relaxed_cost(&superset[..superset.len() - 1]).unwrap();
                worst = worst.max(excess(s.minimised(relaxed), s.minimised(fewer)));
            }
            assert!(s == Sense::Minimise || name == "hac_liu" || name == "open_loop_h2");
        }
        worst
    });
}

#[test]
fn the_modal_bound_needs_decoupled_modes() {
    // A chain in physical coordinates: no modal bound.
    let chain = quell_plant::Chain::paper().build().unwrap();
    let spec = DesignSpec::builder()
        .dt(1e-3)
        .weights(
            Mat::identity(4, 4).as_ref(),
            Mat::from_fn(1, 1, |_, _| 0.01).as_ref(),
        )
        .criterion(by_name("quadratic_cost").unwrap())
        .initial_state(&[1e-3, 0.0, 0.0, 0.0])
        .samples(10)
        .build()
        .unwrap();
    let d = Designer::new(&chain, spec).unwrap();
    assert!(ModalBound::of(&d).is_none());
    // Its relaxation of one location is the location's own J (R = 0.01 = ρ).
    let j = d.evaluate(&[2]).unwrap().cost;
    assert!((d.relaxed_cost(&[2]).unwrap() - j).abs() <= 1e-12 * j);
    assert!(d.relaxed_cost(&[1, 2, 3]).unwrap() <= j);
}
