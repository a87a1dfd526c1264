//! Free–free structures: rigid-body modes found, reported at 0 Hz and
//! excluded (by default) or kept, the elastic modes against published and
//! analytical values.
//!
//! * The rotor of the Exudyn multibody code's test data
//!   (`tests/fixtures/rotor`, see its README): 345 DOFs, no support, six
//!   rigid-body modes, exported from ANSYS (Matrix Market as written) and
//!   Abaqus (converted by `scripts/fixtures/rotor_abaqus.py`). Exudyn's test
//!   (`compareAbaqusAnsysRotorEigenfrequencies.py`) publishes the first
//!   elastic frequency 104.63701055079783 Hz (ANSYS) and
//!   104.6370132606291 Hz (Abaqus, with K scaled by 1e-2: the export is in
//!   other units, so the unscaled file gives 10× that).
//! * Free-free and pinned-free beams: ω = (βL)² √(EI/(ρA L⁴)), βL the roots
//!   of cos βL cosh βL = 1 (free-free) and tan βL = tanh βL (pinned-free).
//! * A free plate with ν = 0 has the beam's modes exactly among its own
//!   (w independent of y leaves M_y = −D(w,yy + ν w,xx) = 0 on the free
//!   edges y = 0, b), so they appear at the free-free beam's frequencies.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use quell::study::Study;
use serde_json::json;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/rotor")
}

/// A study of the rotor's `which` export, one unit force at DOF 1 (x of node 1).
fn rotor(which: &str, rigid: Option<&str>) -> Study {
    let dir = std::env::temp_dir().join(format!("quell-rotor-{which}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut f = String::from("%%MatrixMarket matrix array real general\n345 1\n1\n");
    f.push_str(&"0\n".repeat(344));
    std::fs::write(dir.join("F.mtx"), f).unwrap();
    let mut fe = json!({
        "mass": fixtures().join(format!("{which}_M.mtx")),
        "stiffness": fixtures().join(format!("{which}_K.mtx")),
        "influence": "F.mtx",
        "damping_ratio": 0.01,
        "modes": 4
    });
    if let Some(r) = rigid {
        fe["rigid_body_modes"] = json!(r);
    }
    let config = json!({
        "plant": {"fe_model": fe},
        "actuators": {"candidates": [1], "count": 1},
        "control": {"dt": 1e-4, "q": "energy", "r": 1e-3},
        "simulation": {"horizon": 0.01, "initial_state": {"mode": 1, "peak_displacement": 1e-4}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    });
    let path = dir.join("config.json");
    std::fs::write(&path, config.to_string()).unwrap();
    Study::from_file(&path).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn rotor_exports_give_the_published_first_elastic_frequency() {
    for (which, published) in [
        ("ansys", 104.637_010_550_797_83),
        ("abaqus", 1_046.370_132_606_291),
    ] {
        let study = rotor(which, None);
        let model = study.model();
        let f = &model.natural_frequencies_hz;
        assert!(
            rel(f[0], published) < 1e-8,
            "{which}: {} vs {published}",
            f[0]
        );
        // The first elastic pair is degenerate (the rotor's axial symmetry).
        assert!(rel(f[1], published) < 1e-8, "{which}: {f:?}");
        let summary = model.summary();
        let rigid = summary.rigid_body_modes.unwrap();
        assert_eq!((rigid.found, rigid.excluded), (6, 6), "{which}");
        let json = serde_json::to_value(&summary).unwrap();
        assert_eq!(json["rigid_body_modes"], json!({"found": 6, "excluded": 6}));
    }
}

#[test]
fn included_rigid_body_modes_are_reported_at_zero() {
    let study = rotor("ansys", Some("include"));
    let f = &study.model().natural_frequencies_hz;
    // modes: 4 keeps the four lowest, all rigid at exactly 0, and the rest
    // of their degenerate cluster (a cluster is never split): six.
    assert_eq!(f.len(), 6, "{f:?}");
    assert!(f.iter().all(|&x| x == 0.0), "{f:?}");
    let rigid = study.model().summary().rigid_body_modes.unwrap();
    assert_eq!((rigid.found, rigid.excluded), (6, 0));
}

/// √(EI/(ρA L⁴)) of the beam configs below.
fn beam_scale() -> f64 {
    let (l, b, t, e, rho) = (0.5_f64, 0.02_f64, 0.002_f64, 70e9_f64, 2700.0_f64);
    (e * b * t.powi(3) / 12.0 / (rho * b * t * l.powi(4))).sqrt()
}

fn beam(supports: &str, elements: usize, rigid: &str) -> Study {
    let config = json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002,
            "youngs_modulus": 70e9, "density": 2700, "supports": supports,
            "elements": elements, "modes": 3, "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005},
            "rigid_body_modes": rigid
        }},
        "actuators": {"candidates": [1, 2], "count": 1},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": 0.1, "initial_state": {"mode": 1, "peak_displacement": 1e-3}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    });
    Study::from_json(&config.to_string()).unwrap()
}

/// The root of f in [lo, hi] by bisection.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let flo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) < 0.0) == (flo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn free_free_roots() -> Vec<f64> {
    // cos x cosh x = 1, written as cos x − 1/cosh x = 0.
    let f = |x: f64| x.cos() - 1.0 / x.cosh();
    [(4.0, 5.0), (7.0, 8.0), (10.0, 11.5)]
        .iter()
        .map(|&(a, b)| bisect(f, a, b))
        .collect()
}

#[test]
fn free_free_and_pinned_free_beams_match_the_analytical_frequencies() {
    let roots = free_free_roots();
    // The printed values (Blevins): 4.73004074, 7.85320462, 10.9956078.
    for (r, printed) in roots.iter().zip([4.730_040_74, 7.853_204_62, 10.995_607_8]) {
        assert!((r - printed).abs() < 1e-7, "{r}");
    }
    // tan x = tanh x, as sin x cosh x − cos x sinh x = 0: 3.92660231, 7.06858275, 10.2101761.
    let g = |x: f64| x.sin() * x.cosh() - x.cos() * x.sinh();
    let pinned: Vec<f64> = [(3.5, 4.2), (6.8, 7.3), (10.0, 10.5)]
        .iter()
        .map(|&(a, b)| bisect(g, a, b))
        .collect();
    let scale = beam_scale();
    for (supports, roots, rigid) in [("free-free", &roots, 2), ("pinned-free", &pinned, 1)] {
        let study = beam(supports, 80, "exclude");
        let f = &study.model().natural_frequencies_hz;
        for (i, r) in roots.iter().enumerate() {
            let exact = r * r * scale / (2.0 * PI);
            // Hermite elements: O(h⁴); 40 elements leave 1e-6 on the second
            // mode, 80 elements 16 times less.
            assert!(
                rel(f[i], exact) < 1e-6,
                "{supports} mode {}: {} vs {exact}",
                i + 1,
                f[i]
            );
            assert!(f[i] >= exact * (1.0 - 1e-12), "{supports}: from above");
        }
        let s = study.model().summary().rigid_body_modes.unwrap();
        assert_eq!((s.found, s.excluded), (rigid, rigid), "{supports}");
        // Included, the rigid modes lead at 0 Hz and the elastic ones follow.
        let study = beam(supports, 80, "include");
        let f = &study.model().natural_frequencies_hz;
        assert!(f[..rigid].iter().all(|&x| x == 0.0), "{supports}: {f:?}");
        let exact = roots[0] * roots[0] * scale / (2.0 * PI);
        assert!(rel(f[rigid], exact) < 1e-6, "{supports}: {f:?}");
    }
}

#[test]
fn a_free_plate_has_the_free_free_beam_among_its_modes() {
    let (a, b, h) = (0.5_f64, 0.05_f64, 0.002_f64);
    let config = json!({
        "plant": {"plate": {
            "length_x": a, "length_y": b, "thickness": h,
            "youngs_modulus": 70e9, "poisson_ratio": 0.0, "density": 2700,
            "edges": {"x0": "free", "x1": "free", "y0": "free", "y1": "free"},
            "elements": [80, 2], "modes": 8, "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "poisson_ratio": 0.3, "d31": -1.71e-10, "thickness": 0.0005}
        }},
        "actuators": {"candidates": [1, 2], "count": 1},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": 0.1, "initial_state": {"mode": 1, "peak_displacement": 1e-3}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    });
    let study = Study::from_json(&config.to_string()).unwrap();
    let model = study.model();
    let s = model.summary().rigid_body_modes.unwrap();
    assert_eq!(
        (s.found, s.excluded),
        (3, 3),
        "w, and rotations about x and y"
    );
    // √(D/(ρh a⁴)), D = E h³/12 at ν = 0.
    let scale = (70e9 * h.powi(3) / 12.0 / (2700.0 * h * a.powi(4))).sqrt();
    let f = &model.natural_frequencies_hz;
    for r in free_free_roots() {
        let exact = r * r * scale / (2.0 * PI);
        let nearest = f
            .iter()
            .map(|&x| rel(x, exact))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-6, "beam mode {exact} Hz not among {f:?}");
    }
    // 972 DOFs: the sparse path, shift-invert Lanczos at σ < 0.
    assert!(model.dofs > quell::plant::fe::DENSE_EIGEN_LIMIT);
}

/// A patch's pin-force moments do no work on a rigid motion (no curvature),
/// so with the rigid-body modes included no patch can stabilise them: every
/// placement is infeasible, none best, and the reason is the Hautus test's:
/// the eigenvalue 1 of both rigid-body modes is reached by no input, along
/// two directions (translation and rotation), named as modes 1 and 2.
#[test]
fn included_rigid_body_modes_no_patch_can_move_make_every_placement_infeasible() {
    let study = beam("free-free", 20, "include");
    let results = study.run(None).unwrap();
    assert!(results.best.is_none());
    assert_eq!(results.evaluated.len(), 2);
    for e in &results.evaluated {
        assert!(e.cost.is_none(), "{:?}", e.locations);
        let error = e.error.as_deref().unwrap();
        for part in [
            "LQR: (A, B) is not stabilisable: the eigenvalue λ = 1.000000000 of A",
            "along 2 directions",
            "mode 1 (0 Hz, a rigid-body mode), mode 2 (0 Hz, a rigid-body mode)",
            "rigid_body_modes: \"exclude\"",
        ] {
            assert!(
                error.contains(part),
                "{:?}: {error} lacks {part}",
                e.locations
            );
        }
    }
}
