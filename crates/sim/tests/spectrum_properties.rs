//! The certificate of `coupled_spectrum` is never violated.
//!
//! On seeded random coupled loops — a core of damped rotations (and, in a
//! third of the cases, a badly conditioned pair: a rotated block
//! [[a − d, b], [0, a + d]] with κ ≈ b / 2d up to ~1e6, whose disks are
//! wide), 1 … 60 decoupled 2×2 modes, drive and feedback couplings of rank
//! 1 … 2 and scale 1e-3 … 0.3 — every certified spectrum must have
//!
//! * n + 2q eigenvalues, every one of faer's dense eigenvalues of the loop
//!   within a certified disk (`error_bound`) of one of them;
//! * ρ within `spectral_radius_bound` of the dense ρ, and that bound within
//!   `ACCURACY`·max(1, ρ) and at most `error_bound`.
//!
//! The dense reference is itself off by ~κ ε ‖A‖; where that is not far
//! below the disk (the well-conditioned cases, disks ~1e-14) a floor of
//! 1e-10 stands for it, far below any missed or misplaced root (which is
//! off by the coupling, ≥ 1e-6 here). A refused loop (`Uncertified`) is
//! no violation; the test requires that most are certified.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::cell::Cell;

use faer::{c64, Mat};
use proptest::prelude::*;
use quell_sim::{coupled_spectrum, CoupledLoop, SimError, ACCURACY};
use quell_test_support::run;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What the dense reference is good to on the well-conditioned loops.
const REFERENCE_FLOOR: f64 = 1e-10;

fn random(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> Mat<f64> {
    Mat::from_fn(rows, cols, |_, _| scale * rng.random_range(-1.0..1.0))
}

/// The loop of one case: (Φ, modes, E, F, S, T).
struct Case {
    phi: Mat<f64>,
    modes: Vec<[f64; 4]>,
    e: Mat<f64>,
    f: Mat<f64>,
    s: Mat<f64>,
    t: Mat<f64>,
}

fn case(seed: u64, pairs: usize, q: usize, ill: bool) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = 2 * pairs;
    let r = rng.random_range(1..=2usize);
    let s = rng.random_range(0..=2usize);
    let coupling = 10f64.powf(rng.random_range(-3.0..-0.5));
    let mut blocks: Vec<[f64; 4]> = (0..pairs)
        .map(|k| {
            let th = 0.2 + 2.5 * (k as f64 + rng.random_range(0.0..0.5)) / pairs as f64;
            let rho = 0.6 + 0.3 * rng.random_range(0.0..1.0);
            [
                rho * th.cos(),
                -rho * th.sin(),
                rho * th.sin(),
                rho * th.cos(),
            ]
        })
        .collect();
    if ill {
        // κ ≈ b / 2d; rotated so that the rounding is ~ε b.
        let (a, d) = (rng.random_range(0.1..0.5), 0.01);
        let b = 10f64.powf(rng.random_range(2.0..4.0));
        let (c, sn) = (f64::cos(0.6), f64::sin(0.6));
        let m = [[a - d, b], [0.0, a + d]];
        let rot = [[c, -sn], [sn, c]];
        let at = |i: usize, j: usize| -> f64 {
            (0..2)
                .map(|k| (0..2).map(|l| rot[i][k] * m[k][l] * rot[j][l]).sum::<f64>())
                .sum()
        };
        blocks[0] = [at(0, 0), at(0, 1), at(1, 0), at(1, 1)];
    }
    let phi = Mat::from_fn(n, n, |i, j| {
        if i / 2 == j / 2 {
            blocks[i / 2][2 * (i % 2) + j % 2]
        } else {
            0.0
        }
    });
    let modes: Vec<[f64; 4]> = (0..q)
        .map(|i| {
            let th = 0.01 + 3.0 * (i as f64 + rng.random_range(0.1..0.9)) / q as f64;
            let rho = 0.999 - 0.2 * rng.random_range(0.0..1.0);
            let k = 1.0 + 0.3 * rng.random_range(-1.0..1.0);
            let (c, sn) = (rho * th.cos(), rho * th.sin());
            [c, -sn * k, sn / k, c]
        })
        .collect();
    let mut e = random(&mut rng, r, n, 1.0);
    let f = random(&mut rng, 2 * q, r, coupling);
    let sm = random(&mut rng, s, 2 * q, 1.0);
    let mut t = random(&mut rng, n, s, coupling);
    if ill {
        // The modes neither drive nor see the ill block (through its large
        // entries they would move its roots far): its κ is its own.
        for i in 0..2 {
            for b in 0..r {
                e[(b, i)] = 0.0;
            }
            for a in 0..s {
                t[(i, a)] = 0.0;
            }
        }
    }
    Case {
        phi,
        modes,
        e,
        f,
        s: sm,
        t,
    }
}

#[test]
fn the_certificate_holds_the_dense_spectrum() {
    let (certified, refused, wide) = (Cell::new(0u32), Cell::new(0u32), Cell::new(0u32));
    run(
        "coupled spectrum certificate",
        96,
        (1usize..=8, 1usize..=60, 0u32..3, any::<u64>()),
        |(pairs, q, kind, seed)| {
            let c = case(seed, pairs, q, kind == 0);
            let system = CoupledLoop {
                phi: c.phi.as_ref(),
                modes: &c.modes,
                drive: (c.e.as_ref(), c.f.as_ref()),
                feedback: (c.s.nrows() > 0).then(|| (c.s.as_ref(), c.t.as_ref())),
            };
            let got = match coupled_spectrum(&system) {
                Ok(got) => got,
                Err(SimError::Uncertified { .. }) => {
                    refused.set(refused.get() + 1);
                    return 0.0;
                }
                Err(e) => panic!("{e}"),
            };
            certified.set(certified.get() + 1);
            if got.error_bound > ACCURACY {
                wide.set(wide.get() + 1);
            }
            let dense = quell_linalg::eigenvalues("loop", system.dense().as_ref()).unwrap();
            assert_eq!(got.eigenvalues.len(), dense.len());
            let allowed = got.error_bound.max(REFERENCE_FLOOR);
            let mut worst = 0.0f64;
            for &(re, im) in &dense {
                let want = c64::new(re, im);
                let near = got
                    .eigenvalues
                    .iter()
                    .map(|z| (z - want).norm())
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(near / allowed);
            }
            let rho = quell_linalg::radius_of(&dense);
            let rho_allowed = got.spectral_radius_bound.max(REFERENCE_FLOOR);
            worst = worst.max((got.spectral_radius - rho).abs() / rho_allowed);
            // The bound's own promises.
            assert!(got.spectral_radius_bound <= ACCURACY * got.spectral_radius.max(1.0));
            assert!(
                got.spectral_radius_bound
                    <= got.error_bound + 4.0 * f64::EPSILON * got.spectral_radius
            );
            worst
        },
    );
    eprintln!(
        "{} certified ({} with a disk wider than ACCURACY), {} refused",
        certified.get(),
        wide.get(),
        refused.get()
    );
    assert!(
        certified.get() >= 3 * refused.get() && wide.get() > 0,
        "{} certified, {} wide, {} refused",
        certified.get(),
        wide.get(),
        refused.get()
    );
}
