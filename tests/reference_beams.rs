//! Beam studies against an independent numpy/SciPy model
//! (`tests/fixtures/beams.json`, made by `scripts/reference/beams.py`, with
//! an mpmath reference for the cantilever from `scripts/reference/beams_mp.py`).
//!
//! Each case is a full quell study config. For every placement, quell's
//! `Study::design` must reproduce the ZOH pair (A, B), the Riccati solution P,
//! the gain K and the criterion J (`sum_abs_displacement`,
//! `sum_squared_displacement`, `quadratic_cost`, for every initial state of
//! the case), and `Study::model` the natural frequencies.
//!
//! Tolerances, from the conditioning and the reference's own accuracy:
//!
//! * Frequencies, 1e-11 relative. The float64 problem is well conditioned:
//!   rounding the assembled K and M moves f₁ of the cantilever by 6e-14
//!   (mpmath). A plain backward-stable dense eigensolver is not: it gets λᵢ
//!   only to u·λ_max/λᵢ, and `scipy.linalg.eigh` is off by 8.7e-10 on that
//!   f₁ (λ_max/λ₁ = 4.6e7), more than the 1e-10 first planned. The
//!   generator therefore refines eigh's modes by inverse subspace iteration
//!   with extended-precision stiffness solves, which brings every frequency
//!   and Φ to ≤ 6e-14 of the mpmath values; 1e-11 leaves two orders of
//!   magnitude for quell's solver.
//! * A and B, 1e-12 (Frobenius): one exponential of an augmented matrix of
//!   norm < 1 from modes good to 1e-13; the reference's A and B are within
//!   5e-15 of mpmath.
//! * P and K, 1e-9: SciPy's Schur-based DARE leaves residuals ≤ 3e-13 and the
//!   measured relative condition of P (`dare_sensitivity`) is ≤ 6e2, so the
//!   reference itself is good to ~2e-10 (1.7e-11 measured against mpmath).
//! * J, 1e-9: a smooth function of P and K (x₀ᵀPx₀, or 10⁴ samples of a
//!   recursion with ρ(Φ) < 1); 4e-11 between SciPy and mpmath.
//! * Against the mpmath digits (the cantilever): the same for f, A and B,
//!   and 1e-10 for P, K and J, which quell is expected to meet since only its
//!   own DARE and summation stand between it and the exact values.
//! * Modes are signed by their largest w entry; a pinned-pinned or
//!   clamped-clamped beam has mirror-image ties, which the tie rule decides.
//!   B, P, K and x(0) are compared after aligning the fixture's mode signs
//!   with quell's Φ_w (B → S B, P → S P S, K → K S, x₀ → S x₀); where no tie
//!   exists (the cantilever, the clamped-pinned beam) the signs must agree
//!   outright. J is sign-free and compared everywhere.
//! * Mirror placements of the symmetric beams must have equal J (to 1e-10,
//!   quell against itself): an analytical check independent of SciPy.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::collections::BTreeMap;

use common::{load, rel_err_fro, rel_err_scalar, to_mat, within, Generator, Rows, Worst};
use quell::linalg::{Mat, MatRef};
use quell::study::Study;
use serde::Deserialize;
use serde_json::Value;

const CRITERIA: [&str; 3] = [
    "sum_abs_displacement",
    "sum_squared_displacement",
    "quadratic_cost",
];

const TOL_F: f64 = 1e-11;
const TOL_AB: f64 = 1e-12;
const TOL_LQR: f64 = 1e-9;
const TOL_J: f64 = 1e-9;
const TOL_LQR_MP: f64 = 1e-10;
const TOL_J_MP: f64 = 1e-10;
const TOL_X0: f64 = 1e-10;
const TOL_MIRROR: f64 = 1e-10;
/// Φ_w of quell and SciPy, after sign alignment: a sanity check that the
/// same modes are kept, and to the accuracy of B's column space.
const TOL_MODES: f64 = 1e-11;

#[derive(Debug, Deserialize)]
struct Placement {
    locations: Vec<usize>,
    a: Rows,
    b: Rows,
    p: Rows,
    k: Rows,
    dare_sensitivity: f64,
    spectral_radius: f64,
    j: BTreeMap<String, Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct MpPlacement {
    locations: Vec<usize>,
    a: Rows,
    b: Rows,
    p: Rows,
    k: Rows,
    j: BTreeMap<String, Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct MpReference {
    dps: u32,
    states: Vec<usize>,
    natural_frequencies_hz: Vec<f64>,
    x0: Vec<Vec<f64>>,
    placements: Vec<MpPlacement>,
}

#[derive(Debug, Deserialize)]
struct Mirror {
    placements: Vec<Vec<usize>>,
    states: Vec<usize>,
}

#[derive(Debug, Deserialize)]
struct Case {
    name: String,
    config: Value,
    samples: usize,
    natural_frequencies_hz: Vec<f64>,
    sign_ties: Vec<bool>,
    mode_displacements: Rows,
    initial_states: Vec<Value>,
    x0: Vec<Vec<f64>>,
    mirror_pairs: Vec<Mirror>,
    placements: Vec<Placement>,
    mpmath: Option<MpReference>,
}

#[derive(Debug, Deserialize)]
struct Fixture {
    generator: Generator,
    cases: Vec<Case>,
}

/// The case's config with another initial state and criterion.
fn study(case: &Case, state: usize, criterion: &str) -> Study {
    let mut cfg = case.config.clone();
    cfg["simulation"]["initial_state"] = case.initial_states[state].clone();
    cfg["criterion"] = Value::String(criterion.to_string());
    let text = serde_json::to_string(&cfg).unwrap();
    Study::from_json(&text).unwrap_or_else(|e| panic!("{}: config rejected: {e}", case.name))
}

/// S (2r): sᵢ = ±1 per mode, the sign that turns the fixture's mode i into quell's.
fn mode_signs(ours: MatRef<'_, f64>, reference: &Mat<f64>) -> Vec<f64> {
    (0..reference.ncols())
        .map(|i| {
            let dot: f64 = (0..reference.nrows())
                .map(|o| ours[(o, i)] * reference[(o, i)])
                .sum();
            if dot < 0.0 {
                -1.0
            } else {
                1.0
            }
        })
        .collect()
}

/// diag(s) M diag(t) for sign vectors (None: identity).
fn signed(m: &Mat<f64>, rows: Option<&[f64]>, cols: Option<&[f64]>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
        rows.map_or(1.0, |s| s[i]) * m[(i, j)] * cols.map_or(1.0, |s| s[j])
    })
}

struct Checker {
    worst: BTreeMap<String, Worst>,
    failures: Vec<String>,
}

impl Checker {
    fn check(&mut self, what: &str, err: f64, tol: f64, at: impl Fn() -> String) {
        self.worst
            .entry(what.to_string())
            .or_default()
            .record(err / tol, || {
                format!("{} (error {err:.3e}, tolerance {tol:.3e})", at())
            });
        if !within(err, tol) {
            self.failures
                .push(format!("{}: {what} error {err:.3e} > {tol:.3e}", at()));
        }
    }
}

#[test]
fn beam_studies_match_scipy() {
    let f: Fixture = load("beams.json");
    assert!(f.cases.len() >= 5, "only {} cases", f.cases.len());
    let mut c = Checker {
        worst: BTreeMap::new(),
        failures: Vec::new(),
    };
    // (quell − mp, SciPy − mp) relative errors, for the summary.
    let mut nearer: BTreeMap<&str, (f64, f64)> = BTreeMap::new();
    let mut dare_condition: f64 = 0.0;
    let mut dps = 0;
    let mut note = |what: &'static str, ours: f64, scipy: f64| {
        let e = nearer.entry(what).or_insert((0.0, 0.0));
        e.0 = e.0.max(ours);
        e.1 = e.1.max(scipy);
    };
    for case in &f.cases {
        let name = case.name.as_str();
        let base = study(case, 0, "sum_abs_displacement");
        let model = base.model();
        let r = case.natural_frequencies_hz.len();
        assert_eq!(model.coordinates(), r, "{name}: modes kept");
        assert_eq!(base.samples(), case.samples, "{name}: samples");

        // Frequencies.
        for (i, (&ours, &theirs)) in model
            .natural_frequencies_hz
            .iter()
            .zip(&case.natural_frequencies_hz)
            .enumerate()
        {
            c.check("f", rel_err_scalar(ours, theirs), TOL_F, || {
                format!("{name} mode {}", i + 1)
            });
            if let Some(mp) = &case.mpmath {
                dps = mp.dps;
                let exact = mp.natural_frequencies_hz[i];
                let (eq, es) = (rel_err_scalar(ours, exact), rel_err_scalar(theirs, exact));
                note("f", eq, es);
                c.check("f vs mpmath", eq, TOL_F, || {
                    format!("{name} mode {}", i + 1)
                });
            }
        }

        // Mode signs: S turns the fixture's modes into quell's.
        let phi_w = to_mat(&case.mode_displacements);
        let ours_w = model.displacement.as_ref();
        assert_eq!(
            (ours_w.nrows(), ours_w.ncols()),
            (phi_w.nrows(), phi_w.ncols()),
            "{name}: Φ_w shape"
        );
        let s = mode_signs(ours_w, &phi_w);
        let aligned_w = signed(&phi_w, None, Some(&s));
        c.check(
            "Φ_w",
            rel_err_fro(ours_w, aligned_w.as_ref()),
            TOL_MODES,
            || name.to_string(),
        );
        let tie = case.sign_ties.iter().any(|&t| t);
        if !tie {
            for (i, &si) in s.iter().enumerate() {
                if si < 0.0 {
                    c.failures.push(format!(
                        "{name}: mode {} has the opposite sign to SciPy's with no tie to decide",
                        i + 1
                    ));
                }
            }
        }
        let s2: Vec<f64> = s.iter().chain(&s).copied().collect();

        // x(0) of every initial state, sign-aligned.
        for (k, x0) in case.x0.iter().enumerate() {
            let st = study(case, k, "sum_abs_displacement");
            let ours = st.initial_state();
            let theirs: Vec<f64> = x0.iter().zip(&s2).map(|(v, s)| v * s).collect();
            let d: f64 = ours
                .iter()
                .zip(&theirs)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            let n: f64 = theirs.iter().map(|v| v * v).sum::<f64>().sqrt();
            c.check("x0", d / n, TOL_X0, || format!("{name} state {k}"));
            if let Some(mp) = &case.mpmath {
                if let Some(col) = mp.states.iter().position(|&s| s == k) {
                    let err = |v: &[f64]| {
                        let exact = &mp.x0[col];
                        let d: f64 = v.iter().zip(exact).map(|(a, b)| (a - b) * (a - b)).sum();
                        let n: f64 = exact.iter().map(|b| b * b).sum();
                        (d / n).sqrt()
                    };
                    let (eq, es) = (err(ours), err(x0));
                    note("x0", eq, es);
                    c.check("x0 vs mpmath", eq, TOL_X0, || format!("{name} state {k}"));
                }
            }
        }

        // A, B, P, K from the base study (they do not depend on x0 or the criterion).
        for pl in &case.placements {
            let at = || format!("{name} {:?}", pl.locations);
            let d = base
                .design(&pl.locations)
                .unwrap_or_else(|e| panic!("{}: design failed: {e}", at()));
            assert_eq!(d.locations, pl.locations);
            dare_condition = dare_condition.max(pl.dare_sensitivity);
            let a_ref = to_mat(&pl.a);
            let b_ref = signed(&to_mat(&pl.b), Some(&s2), None);
            let p_ref = signed(&to_mat(&pl.p), Some(&s2), Some(&s2));
            let k_ref = signed(&to_mat(&pl.k), None, Some(&s2));
            let (a, b) = (d.discrete.a.as_ref(), d.discrete.b.as_ref());
            let (p, k) = (d.lqr.p.as_ref(), d.lqr.k.as_ref());
            c.check("A", rel_err_fro(a, a_ref.as_ref()), TOL_AB, at);
            c.check("B", rel_err_fro(b, b_ref.as_ref()), TOL_AB, at);
            c.check("P", rel_err_fro(p, p_ref.as_ref()), TOL_LQR, at);
            c.check("K", rel_err_fro(k, k_ref.as_ref()), TOL_LQR, at);
            c.check(
                "ρ (absolute)",
                (d.lqr.spectral_radius - pl.spectral_radius).abs(),
                TOL_LQR,
                at,
            );
            if let Some(mp) = &case.mpmath {
                if let Some(m) = mp.placements.iter().find(|m| m.locations == pl.locations) {
                    // No sign ties in the cantilever: the mp modes are signed as quell's.
                    let pairs: [(&'static str, MatRef<'_, f64>, &Rows, &Rows, f64); 4] = [
                        ("A", a, &m.a, &pl.a, TOL_AB),
                        ("B", b, &m.b, &pl.b, TOL_AB),
                        ("P", p, &m.p, &pl.p, TOL_LQR_MP),
                        ("K", k, &m.k, &pl.k, TOL_LQR_MP),
                    ];
                    for (what, ours, exact, scipy, tol) in pairs {
                        let exact = to_mat(exact);
                        let eq = rel_err_fro(ours, exact.as_ref());
                        let es_ = rel_err_fro(to_mat(scipy).as_ref(), exact.as_ref());
                        note(what, eq, es_);
                        c.check(&format!("{what} vs mpmath"), eq, tol, at);
                    }
                }
            }
        }

        // J for every criterion and initial state.
        let mut ours_j: BTreeMap<(&str, usize, Vec<usize>), f64> = BTreeMap::new();
        for crit in CRITERIA {
            for k in 0..case.initial_states.len() {
                let st = study(case, k, crit);
                for pl in &case.placements {
                    let at = || format!("{name} {:?} {crit} state {k}", pl.locations);
                    let j = st
                        .design(&pl.locations)
                        .unwrap_or_else(|e| panic!("{}: design failed: {e}", at()))
                        .cost;
                    c.check("J", rel_err_scalar(j, pl.j[crit][k]), TOL_J, at);
                    if let Some(mp) = &case.mpmath {
                        let m = mp.placements.iter().find(|m| m.locations == pl.locations);
                        if let (Some(m), Some(col)) = (m, mp.states.iter().position(|&s| s == k)) {
                            let exact = m.j[crit][col];
                            let (eq, es_) = (
                                rel_err_scalar(j, exact),
                                rel_err_scalar(pl.j[crit][k], exact),
                            );
                            note("J", eq, es_);
                            c.check("J vs mpmath", eq, TOL_J_MP, at);
                        }
                    }
                    ours_j.insert((crit, k, pl.locations.clone()), j);
                }
            }
        }
        for pair in &case.mirror_pairs {
            for crit in CRITERIA {
                for &k in &pair.states {
                    let j0 = ours_j[&(crit, k, pair.placements[0].clone())];
                    let j1 = ours_j[&(crit, k, pair.placements[1].clone())];
                    c.check("J mirror", rel_err_scalar(j1, j0), TOL_MIRROR, || {
                        format!("{name} {:?} {crit} state {k}", pair.placements)
                    });
                }
            }
        }
    }
    eprintln!(
        "{} beam cases (numpy {}, SciPy {})",
        f.cases.len(),
        f.generator.numpy,
        f.generator.scipy
    );
    for (what, w) in &c.worst {
        eprintln!(
            "largest {what} error / tolerance {:.3} at {}",
            w.value, w.at
        );
    }
    eprintln!("largest DARE relative condition (dare_sensitivity) {dare_condition:.3e}");
    for (what, (ours, scipy)) in &nearer {
        eprintln!(
            "largest error vs mpmath ({dps} digits), {what}: quell {ours:.3e}, SciPy {scipy:.3e}"
        );
    }
    assert!(
        c.failures.is_empty(),
        "mismatches:\n{}",
        c.failures.join("\n")
    );
}
