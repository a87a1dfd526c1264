//! Random spring–mass–damper chains against SciPy
//! (`tests/fixtures/random_chains.json`): for every placement of one or two
//! actuators, the ZOH pair (A, B), the Riccati solution P, the gain K, the
//! closed-loop spectral radius and the criterion J; and the best placement.
//!
//! Tolerances: A and B come from one exponential of a well-conditioned
//! (‖·‖₁ ≲ 1) augmented matrix, so 1e-12. P and K go through a DARE whose
//! closed-loop poles sit within 1e-4 of the unit circle, and SciPy's
//! Schur-based solver and quell's doubling differ by up to ~κ(DARE)·u, so 1e-6
//! (relative, Frobenius), as is J, a smooth function of K. The generator
//! redraws chains whose best and second-best J are within 1e-3, so the argmin
//! is well defined at that accuracy.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{load, rel_err_fro, rel_err_scalar, to_mat, within, Generator, Rows, Worst};
use quell::criterion::{leading_displacements, Criterion, Design, SumAbsDisplacement};
use quell::linalg::{zoh, Mat};
use quell::lqr::{dlqr, DareOptions};
use quell::plant::Chain;
use serde::Deserialize;

#[derive(Debug, Deserialize)]
struct Placement {
    locations: Vec<usize>,
    a: Rows,
    b: Rows,
    p: Rows,
    k: Rows,
    spectral_radius: f64,
    j: f64,
}

#[derive(Debug, Deserialize)]
struct RandomChain {
    index: usize,
    masses: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    dt: f64,
    actuators: usize,
    q_diag: Vec<f64>,
    r: f64,
    x0: Vec<f64>,
    horizon: f64,
    samples: usize,
    placements: Vec<Placement>,
    best: Vec<usize>,
    best_margin: f64,
}

#[derive(Debug, Deserialize)]
struct Fixture {
    generator: Generator,
    chains: Vec<RandomChain>,
}

const TOL_AB: f64 = 1e-12;
const TOL_LQR: f64 = 1e-6;

/// Number of k-subsets of an n-set.
fn binomial(n: usize, k: usize) -> usize {
    (0..k).fold(1, |acc, i| acc * (n - i) / (i + 1))
}

#[test]
fn every_placement_of_every_chain_matches_scipy() {
    let f: Fixture = load("random_chains.json");
    assert!(f.chains.len() >= 20, "only {} chains", f.chains.len());
    let mut worst: [(&str, Worst); 6] = [
        ("A", Worst::default()),
        ("B", Worst::default()),
        ("P", Worst::default()),
        ("K", Worst::default()),
        ("J", Worst::default()),
        ("ρ (absolute)", Worst::default()),
    ];
    let mut failures = Vec::new();
    let mut placements_checked = 0;
    for chain in &f.chains {
        let n = chain.masses.len();
        let sys = Chain {
            masses: chain.masses.clone(),
            stiffness: chain.stiffness.clone(),
            damping: chain.damping.clone(),
        }
        .build()
        .unwrap();
        assert_eq!(sys.dof(), n);
        assert_eq!(sys.locations(), n + 1, "chain {}", chain.index);
        assert_eq!(
            chain.placements.len(),
            binomial(n + 1, chain.actuators),
            "chain {}: the fixture must hold every placement",
            chain.index
        );
        let samples = quell::sim::samples(chain.horizon, chain.dt).unwrap();
        assert_eq!(samples, chain.samples, "chain {}", chain.index);
        let q = Mat::from_fn(
            2 * n,
            2 * n,
            |i, j| if i == j { chain.q_diag[i] } else { 0.0 },
        );
        let m = chain.actuators;
        let r = Mat::from_fn(m, m, |i, j| if i == j { chain.r } else { 0.0 });

        let mut ours_j = Vec::with_capacity(chain.placements.len());
        for pl in &chain.placements {
            let at = || format!("chain {} placement {:?}", chain.index, pl.locations);
            assert_eq!(pl.locations.len(), m, "{}", at());
            let ss = sys.state_space(&pl.locations).unwrap();
            let (a, b) = zoh(ss.a.as_ref(), ss.b.as_ref(), chain.dt).unwrap();
            let lqr = dlqr(
                a.as_ref(),
                b.as_ref(),
                q.as_ref(),
                r.as_ref(),
                &DareOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{}: dlqr failed: {e}", at()));
            let j = SumAbsDisplacement
                .evaluate(&Design {
                    closed_loop: lqr.closed_loop.as_ref(),
                    gain: lqr.k.as_ref(),
                    riccati: lqr.p.as_ref(),
                    continuous_a: ss.a.as_ref(),
                    continuous_b: ss.b.as_ref(),
                    initial_state: &chain.x0,
                    samples,
                    displacements: leading_displacements(n, 2 * n).as_ref(),
                    noise: None,
                })
                .unwrap();
            ours_j.push(j);
            let errs = [
                rel_err_fro(a.as_ref(), to_mat(&pl.a).as_ref()),
                rel_err_fro(b.as_ref(), to_mat(&pl.b).as_ref()),
                rel_err_fro(lqr.p.as_ref(), to_mat(&pl.p).as_ref()),
                rel_err_fro(lqr.k.as_ref(), to_mat(&pl.k).as_ref()),
                rel_err_scalar(j, pl.j),
                (lqr.spectral_radius - pl.spectral_radius).abs(),
            ];
            let tols = [TOL_AB, TOL_AB, TOL_LQR, TOL_LQR, TOL_LQR, TOL_LQR];
            for ((name, w), (&err, &tol)) in worst.iter_mut().zip(errs.iter().zip(&tols)) {
                w.record(err, at);
                if !within(err, tol) {
                    failures.push(format!("{}: {name} error {err:.3e} > {tol:.0e}", at()));
                }
            }
            placements_checked += 1;
        }

        let best = ours_j
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, _)| &chain.placements[i].locations)
            .unwrap();
        if *best != chain.best {
            failures.push(format!(
                "chain {}: quell's best placement {best:?} ≠ SciPy's {:?} (margin {:.3e})",
                chain.index, chain.best, chain.best_margin
            ));
        }
    }
    eprintln!(
        "{placements_checked} placements in {} chains (SciPy {})",
        f.chains.len(),
        f.generator.scipy
    );
    for (name, w) in &worst {
        eprintln!("largest {name} error {:.3e} at {}", w.value, w.at);
    }
    assert!(failures.is_empty(), "mismatches:\n{}", failures.join("\n"));
}
