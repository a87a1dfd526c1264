//! Plate studies (`plant.plate`) against what must hold without a reference
//! code: mirror-symmetric patch sites of a symmetric plate and load give the
//! same J, to 1e-9 relative.
//!
//! The cantilever of docs/examples/cantilever-plate-greedy.json (clamped at
//! x = 0, 16 × 12 elements) is symmetric about y = b/2, and so is its initial
//! state (the static deflection under a load at node 118, the middle of the
//! free edge x = a). Element (i, j) (location j·16 + i + 1) mirrors to
//! (i, 11 − j). The modes are symmetric or antisymmetric about y = b/2,
//! signed by their largest w, so the mirror maps η to S η with S = diag(±1):
//! an orthogonal change of coordinates under which Q (energy), R and the
//! criterion are invariant. J differs only by the eigenvectors' rounding.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell::study::Study;

const EXAMPLE: &str = include_str!("../docs/examples/cantilever-plate-greedy.json");

fn location(i: usize, j: usize) -> usize {
    j * 16 + i + 1
}

#[test]
fn mirror_symmetric_sites_have_equal_cost() {
    let study = Study::from_json(EXAMPLE).unwrap();
    let mut worst = 0.0_f64;
    for (i, j) in [(0, 0), (3, 2), (8, 5), (15, 0), (15, 4), (10, 3)] {
        let a = study.design(&[location(i, j)]).unwrap().cost;
        let b = study.design(&[location(i, 11 - j)]).unwrap().cost;
        let rel = (a - b).abs() / a.abs().max(b.abs());
        worst = worst.max(rel);
        assert!(rel < 1e-9, "({i}, {j}): J {a} vs mirror {b} ({rel:e})");
    }
    // Two and three patches: the mirrored placement as a whole.
    let pairs = [
        (
            vec![location(0, 2), location(7, 6)],
            vec![location(0, 9), location(7, 5)],
        ),
        (
            vec![location(1, 1), location(4, 4), location(12, 3)],
            vec![location(1, 10), location(4, 7), location(12, 8)],
        ),
    ];
    for (p, q) in pairs {
        let a = study.design(&p).unwrap().cost;
        let b = study.design(&q).unwrap().cost;
        let rel = (a - b).abs() / a.abs().max(b.abs());
        assert!(rel < 1e-9, "{p:?}: J {a} vs mirror {q:?} {b} ({rel:e})");
        worst = worst.max(rel);
    }
    eprintln!("worst mirror difference {worst:e}");
}
