//! Structural plants in the study: `plant.beam` and `plant.fe_model` (Matrix
//! Market files), the initial-state forms they allow, `control.q = "energy"`
//! and the `model` summary of results.json.
//!
//! * every field, when wrong, gives a [`ConfigError`] with its JSON path and
//!   the rule (section a), and bad `.mtx` files name the file and line (b);
//! * `modes` beyond the free DOFs is an error, not a panic (c);
//! * x(0) from a mode or a static load against hand calculations and the
//!   cantilever's F L³ / (3EI); Q = "energy" against blkdiag(Ω², I) and
//!   blkdiag(K, M) (d);
//! * a double eigenvalue at the truncation keeps both modes, with a warning
//!   in results.json (e), and the `model` summary of every kind (f);
//! * the shipped membrane example (sparse Lanczos path) against the exact
//!   eigenvalues of its Kronecker-product matrices.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // integration tests fail by panicking

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use quell_study::{config, ConfigError, Study};
use serde_json::{json, Value};

// ---------------------------------------------------------------- helpers

/// The text that stands for a number JSON cannot hold: `"@inf"` in a value
/// becomes `1e999` in the config text.
const HUGE: &str = "@inf";

/// One change to a config; paths are JSON paths without list indices.
enum Edit {
    /// Sets (or adds) the value at the path.
    Set(&'static str, Value),
    /// Removes the field at the path.
    Remove(&'static str),
}

fn pointer(path: &str) -> String {
    format!("/{}", path.replace('.', "/"))
}

/// The config text after `edit` (with `"@inf"` made `1e999`).
fn edited(base: &Value, edit: &Edit) -> String {
    let mut v = base.clone();
    let (path, value) = match edit {
        Edit::Set(p, value) => (*p, Some(value.clone())),
        Edit::Remove(p) => (*p, None),
    };
    let (parent, key) = path.rsplit_once('.').unwrap();
    let object = v
        .pointer_mut(&pointer(parent))
        .unwrap_or_else(|| panic!("no {parent}"))
        .as_object_mut()
        .unwrap();
    match value {
        Some(value) => {
            object.insert(key.to_string(), value);
        }
        None => {
            assert!(object.remove(key).is_some(), "no {path} to remove");
        }
    }
    v.to_string().replace(&format!("\"{HUGE}\""), "1e999")
}

/// The study of a config text, file names relative to `base`.
fn study(text: &str, base: &Path) -> Result<Study, ConfigError> {
    Study::in_folder(config::parse(text)?, base)
}

fn study_of(v: &Value, base: &Path) -> Study {
    study(&v.to_string(), base).unwrap_or_else(|e| panic!("{e}\n{v:#}"))
}

/// Asserts that `text` is refused with exactly `path` and a message holding `rule`.
fn assert_refused(case: &str, text: &str, base: &Path, path: &str, rule: &str) {
    match study(text, base) {
        Ok(_) => panic!("{case}: accepted, expected `{path}: …{rule}…`"),
        Err(e) => {
            assert_eq!(e.path, path, "{case}: path of `{e}`");
            assert!(
                e.message.contains(rule),
                "{case}: `{e}` should state the rule `{rule}`"
            );
        }
    }
}

/// Each case: (edit, expected path, rule).
fn assert_cases(base: &Value, folder: &Path, cases: &[(Edit, &str, &str)]) {
    for (edit, path, rule) in cases {
        let case = match edit {
            Edit::Set(p, v) => format!("{p} = {v}"),
            Edit::Remove(p) => format!("without {p}"),
        };
        assert_refused(&case, &edited(base, edit), folder, path, rule);
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A 20-element aluminium cantilever as in the shipped examples, with a
/// short transient (the tests look at the model, not at control).
fn beam() -> Value {
    json!({
        "plant": {"beam": {
            "length": 0.5, "width": 0.02, "thickness": 0.002,
            "youngs_modulus": 70e9, "density": 2700.0,
            "supports": "clamped-free", "elements": 8, "modes": 4, "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "d31": -1.71e-10, "thickness": 0.0005, "width": 0.02}
        }},
        "actuators": {"candidates": [1, 2, 3, 4, 5, 6, 7, 8], "count": 1},
        "control": {"dt": 0.0002, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": 0.01, "initial_state": {"mode": 1, "peak_displacement": 0.001}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
}

fn paper() -> Value {
    serde_json::from_str(quell_study::PAPER_CONFIG).unwrap()
}

/// The paper's chain: M = diag(10, 5), k = (1000, 500, 1000/3).
const PAPER_MASSES: [f64; 2] = [10.0, 5.0];
const PAPER_K: [f64; 3] = [1000.0, 500.0, 333.333_333_333_333_3];

/// K of the paper's chain, by hand.
fn paper_stiffness() -> [[f64; 2]; 2] {
    let [k1, k2, k3] = PAPER_K;
    [[k1 + k2, -k2], [-k2, k2 + k3]]
}

/// Matrix Market text, `coordinate real symmetric`, from 1-based lower-triangle entries.
fn symmetric_mtx(n: usize, entries: &[(usize, usize, f64)]) -> String {
    let mut s = format!(
        "%%MatrixMarket matrix coordinate real symmetric\n{n} {n} {}\n",
        entries.len()
    );
    for (i, j, v) in entries {
        assert!(i >= j);
        s += &format!("{i} {j} {v:e}\n");
    }
    s
}

/// Matrix Market text, `array real general`, from rows.
fn array_mtx(rows: &[Vec<f64>]) -> String {
    let (r, c) = (rows.len(), rows[0].len());
    let mut s = format!("%%MatrixMarket matrix array real general\n{r} {c}\n");
    for j in 0..c {
        for row in rows {
            s += &format!("{:e}\n", row[j]);
        }
    }
    s
}

/// Lower-triangle entries of k·tridiag(−1, 2, −1) (a chain of n masses
/// between walls, every spring k).
fn chain_stiffness(n: usize, k: f64) -> Vec<(usize, usize, f64)> {
    let mut e = Vec::new();
    for i in 1..=n {
        e.push((i, i, 2.0 * k));
        if i > 1 {
            e.push((i, i - 1, -k));
        }
    }
    e
}

fn diagonal(values: &[f64]) -> Vec<(usize, usize, f64)> {
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| (i + 1, i + 1, v))
        .collect()
}

/// A folder holding the given files.
fn folder(files: &[(&str, String)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    dir
}

/// Spring constant and mass of the 3-DOF FE model.
const FE_K: f64 = 1000.0;
const FE_M: f64 = 2.0;

/// A 3-mass chain (every spring `FE_K`, every mass `FE_M`) as M.mtx, K.mtx,
/// F.mtx (two point forces) and C.mtx.
fn fe_files() -> Vec<(&'static str, String)> {
    vec![
        ("M.mtx", symmetric_mtx(3, &diagonal(&[FE_M; 3]))),
        ("K.mtx", symmetric_mtx(3, &chain_stiffness(3, FE_K))),
        (
            "F.mtx",
            array_mtx(&[vec![1.0, 0.0], vec![0.0, 0.0], vec![0.0, 1.0]]),
        ),
        ("C.mtx", symmetric_mtx(3, &chain_stiffness(3, 0.5))),
    ]
}

fn fe_study() -> Value {
    json!({
        "plant": {"fe_model": {
            "mass": "M.mtx", "stiffness": "K.mtx", "influence": "F.mtx",
            "damping_ratio": 0.02, "modes": 2
        }},
        "actuators": {"candidates": [1, 2], "count": 1},
        "control": {"dt": 0.001, "q": 1, "r": 0.0001},
        "simulation": {"horizon": 0.05, "initial_state": {"static_load": {"node": 2, "force": 1.0}}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
}

/// ω_j² of the `FE_K`/`FE_M` chain of n masses: (k/m)(2 − 2cos(jπ/(n+1))).
fn chain_eigenvalue(n: usize, j: usize) -> f64 {
    FE_K / FE_M * (2.0 - 2.0 * (j as f64 * PI / (n as f64 + 1.0)).cos())
}

fn hz(lambda: f64) -> f64 {
    lambda.sqrt() / (2.0 * PI)
}

// ------------------------------------------------- (a) fields of plant.beam

#[test]
fn every_wrong_beam_field_names_its_path_and_rule() {
    let base = beam();
    let here = Path::new(".");
    study_of(&base, here);
    let mut cases: Vec<(Edit, &str, &str)> = Vec::new();
    // The positive numbers: missing, wrong type, beyond f64, negative, zero.
    for (field, path, parent, key) in [
        (
            "plant.beam.length",
            "plant.beam.length",
            "plant.beam",
            "length",
        ),
        (
            "plant.beam.width",
            "plant.beam.width",
            "plant.beam",
            "width",
        ),
        (
            "plant.beam.thickness",
            "plant.beam.thickness",
            "plant.beam",
            "thickness",
        ),
        (
            "plant.beam.youngs_modulus",
            "plant.beam.youngs_modulus",
            "plant.beam",
            "youngs_modulus",
        ),
        (
            "plant.beam.density",
            "plant.beam.density",
            "plant.beam",
            "density",
        ),
        (
            "plant.beam.patch.youngs_modulus",
            "plant.beam.patch.youngs_modulus",
            "plant.beam.patch",
            "youngs_modulus",
        ),
        (
            "plant.beam.patch.thickness",
            "plant.beam.patch.thickness",
            "plant.beam.patch",
            "thickness",
        ),
        (
            "plant.beam.patch.width",
            "plant.beam.patch.width",
            "plant.beam.patch",
            "",
        ),
    ] {
        if !key.is_empty() {
            let missing: &'static str =
                Box::leak(format!("missing field `{key}`").into_boxed_str());
            cases.push((Edit::Remove(field), parent, missing));
            cases.push((Edit::Set(field, Value::Null), path, "invalid type: null"));
        }
        cases.extend([
            (
                Edit::Set(field, json!("ten")),
                path,
                "invalid type: string \"ten\", expected f64",
            ),
            (Edit::Set(field, json!(HUGE)), path, "must be finite"),
            (
                Edit::Set(field, json!(-1.0)),
                path,
                "must be finite and > 0, got -1",
            ),
            (
                Edit::Set(field, json!(0.0)),
                path,
                "must be finite and > 0, got 0",
            ),
        ]);
    }
    let d31 = "plant.beam.patch.d31";
    cases.extend([
        (Edit::Remove(d31), "plant.beam.patch", "missing field `d31`"),
        (
            Edit::Set(d31, json!("x")),
            d31,
            "invalid type: string \"x\", expected f64",
        ),
        (Edit::Set(d31, json!(HUGE)), d31, "must be finite"),
        (
            Edit::Set(d31, json!(0.0)),
            d31,
            "must be finite and nonzero, got 0",
        ),
    ]);
    let supports = "plant.beam.supports";
    for bad in ["clamped", "Clamped-Free", "free-free-free", ""] {
        cases.push((
            Edit::Set(supports, json!(bad)),
            supports,
            "is not accepted; expected one of clamped-free, free-clamped, pinned-pinned",
        ));
    }
    cases.extend([
        (
            Edit::Remove(supports),
            "plant.beam",
            "missing field `supports`",
        ),
        (
            Edit::Set(supports, json!(3)),
            supports,
            "invalid type: integer `3`, expected a string",
        ),
    ]);
    let elements = "plant.beam.elements";
    cases.extend([
        (
            Edit::Remove(elements),
            "plant.beam",
            "missing field `elements`",
        ),
        (
            Edit::Set(elements, json!("x")),
            elements,
            "invalid type: string \"x\", expected usize",
        ),
        (
            Edit::Set(elements, json!(-1)),
            elements,
            "invalid value: integer `-1`, expected usize",
        ),
        (
            Edit::Set(elements, json!(2.5)),
            elements,
            "invalid type: floating point `2.5`, expected usize",
        ),
        (Edit::Set(elements, json!(HUGE)), elements, "must be finite"),
        (
            Edit::Set(elements, json!(0)),
            elements,
            "must be between 1 and 2000, got 0",
        ),
        (
            Edit::Set(elements, json!(2001)),
            elements,
            "must be between 1 and 2000, got 2001",
        ),
    ]);
    let modes = "plant.beam.modes";
    cases.extend([
        (Edit::Remove(modes), "plant.beam", "missing field `modes`"),
        (
            Edit::Set(modes, json!("x")),
            modes,
            "invalid type: string \"x\", expected usize",
        ),
        (
            Edit::Set(modes, json!(-2)),
            modes,
            "invalid value: integer `-2`, expected usize",
        ),
        (Edit::Set(modes, json!(HUGE)), modes, "must be finite"),
        (
            Edit::Set(modes, json!(0)),
            modes,
            "must be in 1 … 1000, got 0",
        ),
        (
            Edit::Set(modes, json!(1001)),
            modes,
            "must be in 1 … 1000, got 1001",
        ),
    ]);
    let zeta = "plant.beam.damping_ratio";
    cases.extend([
        (
            Edit::Remove(zeta),
            "plant.beam",
            "missing field `damping_ratio`",
        ),
        (
            Edit::Set(zeta, json!("x")),
            zeta,
            "expected a damping ratio ζ or a list with one ζ per mode",
        ),
        (
            Edit::Set(zeta, Value::Null),
            zeta,
            "expected a damping ratio ζ or a list with one ζ per mode",
        ),
        (Edit::Set(zeta, json!(HUGE)), zeta, "must be finite"),
        (
            Edit::Set(zeta, json!(-0.1)),
            zeta,
            "a damping ratio must be finite and in [0, 1), got -0.1",
        ),
        (
            Edit::Set(zeta, json!(1)),
            zeta,
            "a damping ratio must be finite and in [0, 1), got 1",
        ),
        (
            Edit::Set(zeta, json!([0.01, 0.01, 2, 0.01])),
            "plant.beam.damping_ratio[2]",
            "a damping ratio must be finite and in [0, 1), got 2",
        ),
        (
            Edit::Set(zeta, json!([0.01, "x", 0.01, 0.01])),
            "plant.beam.damping_ratio[1]",
            "invalid type: string \"x\", expected f64",
        ),
        (
            Edit::Set(zeta, json!([0.01, 0.01, 0.01, HUGE])),
            "plant.beam.damping_ratio[3]",
            "must be finite",
        ),
        (
            Edit::Set(zeta, json!([])),
            zeta,
            "needs at least one damping ratio",
        ),
        // 4 modes: one ratio, or 4.
        (
            Edit::Set(zeta, json!([0.01, 0.02])),
            zeta,
            "needs 4 entries (one per kept mode), got 2",
        ),
        (
            Edit::Set(zeta, json!([0.01, 0.02, 0.03, 0.04, 0.05])),
            zeta,
            "needs 4 entries (one per kept mode), got 5",
        ),
    ]);
    cases.extend([
        (
            Edit::Remove("plant.beam.patch"),
            "plant.beam",
            "missing field `patch`",
        ),
        (
            Edit::Set("plant.beam.patch", json!([63e9, -1.71e-10, 0.0005, 0.02])),
            "plant.beam.patch",
            "must be an object, got an array",
        ),
        (
            Edit::Set("plant.beam.patch.bogus", json!(1)),
            "plant.beam.patch.bogus",
            "unknown field `bogus`",
        ),
        (
            Edit::Set("plant.beam.bogus", json!(1)),
            "plant.beam.bogus",
            "unknown field `bogus`",
        ),
        (
            Edit::Set("plant.beam", json!(7)),
            "plant.beam",
            "must be an object, got a number",
        ),
    ]);
    assert_cases(&base, here, &cases);

    // Both ends holding w need two elements, else no node moves.
    let mut one = base.clone();
    one["plant"]["beam"]["supports"] = json!("pinned-pinned");
    one["plant"]["beam"]["modes"] = json!(1);
    one["actuators"]["candidates"] = json!([1]);
    assert_cases(
        &one,
        here,
        &[(
            Edit::Set("plant.beam.elements", json!(1)),
            "plant.beam.elements",
            "must be at least 2 when both ends are supported",
        )],
    );
}

#[test]
fn every_accepted_support_and_an_optional_patch_width_build() {
    let here = Path::new(".");
    for s in quell_test_support::BEAM_SUPPORTS {
        let mut v = beam();
        v["plant"]["beam"]["supports"] = json!(s);
        let study = study_of(&v, here);
        assert_eq!(study.model().beam.as_ref().unwrap().supports, s);
    }
    // The mirrors have the same frequencies.
    let freq = |s: &str| {
        let mut v = beam();
        v["plant"]["beam"]["supports"] = json!(s);
        study_of(&v, here).model().natural_frequencies_hz.clone()
    };
    for (a, b) in [
        ("clamped-free", "free-clamped"),
        ("pinned-clamped", "clamped-pinned"),
    ] {
        for (x, y) in freq(a).iter().zip(freq(b)) {
            assert!(rel(*x, y) < 1e-10, "{a} vs {b}: {x} vs {y}");
        }
    }

    // b_p defaults to the beam's width; B is linear in b_p and in d31
    // (Ka = E_p d31 b_p (t_b + t_p)/2), so its sign follows d31's.
    let input = |edit: &dyn Fn(&mut Value)| {
        let mut v = beam();
        edit(&mut v);
        study_of(&v, here).model().system.influence().to_owned()
    };
    let given = input(&|_| {});
    let default = input(&|v| {
        v["plant"]["beam"]["patch"]
            .as_object_mut()
            .unwrap()
            .remove("width");
    });
    let half = input(&|v| v["plant"]["beam"]["patch"]["width"] = json!(0.01));
    let flipped = input(&|v| v["plant"]["beam"]["patch"]["d31"] = json!(1.71e-10));
    assert!(given.norm_max() > 0.0);
    assert_eq!(given, default);
    for i in 0..given.nrows() {
        for j in 0..given.ncols() {
            let g = given[(i, j)];
            assert!((half[(i, j)] - g / 2.0).abs() <= 1e-15 * given.norm_max());
            assert_eq!(flipped[(i, j)], -g);
        }
    }
}

// ---------------------------------------------- (a) fields of plant.fe_model

#[test]
fn every_wrong_fe_model_field_names_its_path_and_rule() {
    let dir = folder(&fe_files());
    let here = dir.path();
    let base = fe_study();
    study_of(&base, here);
    let fe = "plant.fe_model";
    let mut cases: Vec<(Edit, &str, &str)> = Vec::new();
    for (field, key) in [
        ("plant.fe_model.mass", "mass"),
        ("plant.fe_model.stiffness", "stiffness"),
        ("plant.fe_model.influence", "influence"),
    ] {
        let missing: &'static str = Box::leak(format!("missing field `{key}`").into_boxed_str());
        cases.extend([
            (Edit::Remove(field), fe, missing),
            (
                Edit::Set(field, json!(3)),
                field,
                "invalid type: integer `3`, expected a string",
            ),
            (
                Edit::Set(field, json!("nope.mtx")),
                field,
                "nope.mtx: cannot read",
            ),
            (Edit::Set(field, json!(".")), field, "cannot read"),
        ]);
    }
    let zeta = "plant.fe_model.damping_ratio";
    cases.extend([
        (
            Edit::Set("plant.fe_model.damping", json!("C.mtx")),
            fe,
            "give either `damping_ratio` or `damping`, not both",
        ),
        (
            Edit::Remove(zeta),
            fe,
            "needs `damping_ratio` (modal damping) or `damping`",
        ),
        (
            Edit::Set(zeta, json!("x")),
            zeta,
            "expected a damping ratio ζ or a list with one ζ per mode",
        ),
        (Edit::Set(zeta, json!(HUGE)), zeta, "must be finite"),
        (
            Edit::Set(zeta, json!(-0.1)),
            zeta,
            "must be finite and in [0, 1), got -0.1",
        ),
        (
            Edit::Set(zeta, json!(1.5)),
            zeta,
            "must be finite and in [0, 1), got 1.5",
        ),
        (
            Edit::Set(zeta, json!([0.01, 2])),
            "plant.fe_model.damping_ratio[1]",
            "must be finite and in [0, 1), got 2",
        ),
        (
            Edit::Set(zeta, json!([])),
            zeta,
            "needs at least one damping ratio",
        ),
        (
            Edit::Set(zeta, json!([0.01, 0.01, 0.01])),
            zeta,
            "needs 2 entries (one per kept mode), got 3",
        ),
    ]);
    let modes = "plant.fe_model.modes";
    for bad in [0, 4, 1001] {
        let rule: &'static str = Box::leak(
            format!("must be in 1 … 3 (the model has 3 DOFs), got {bad}").into_boxed_str(),
        );
        cases.push((Edit::Set(modes, json!(bad)), modes, rule));
    }
    cases.extend([
        (
            Edit::Set(modes, json!("x")),
            modes,
            "invalid type: string \"x\", expected usize",
        ),
        (
            Edit::Set(modes, json!(-1)),
            modes,
            "invalid value: integer `-1`, expected usize",
        ),
        (
            Edit::Set(modes, json!(1.5)),
            modes,
            "invalid type: floating point `1.5`, expected usize",
        ),
        (Edit::Set(modes, json!(HUGE)), modes, "must be finite"),
    ]);
    let dofs = "plant.fe_model.displacement_dofs";
    cases.extend([
        (Edit::Set(dofs, json!([])), dofs, "needs at least one DOF"),
        (
            Edit::Set(dofs, json!([0])),
            "plant.fe_model.displacement_dofs[0]",
            "must be a DOF in 1 … 3, got 0",
        ),
        (
            Edit::Set(dofs, json!([2, 4])),
            "plant.fe_model.displacement_dofs[1]",
            "must be a DOF in 1 … 3, got 4",
        ),
        (
            Edit::Set(dofs, json!([1, 3, 1])),
            "plant.fe_model.displacement_dofs[2]",
            "DOF 1 is listed twice",
        ),
        (
            Edit::Set(dofs, json!([1, -1])),
            "plant.fe_model.displacement_dofs[1]",
            "invalid value: integer `-1`, expected usize",
        ),
        (
            Edit::Set(dofs, json!([1, HUGE])),
            "plant.fe_model.displacement_dofs[1]",
            "must be finite",
        ),
        (
            Edit::Set(dofs, json!(2)),
            dofs,
            "invalid type: integer `2`, expected a sequence",
        ),
        (
            Edit::Set("plant.fe_model.bogus", json!(1)),
            "plant.fe_model.bogus",
            "unknown field `bogus`",
        ),
        (
            Edit::Set("plant.fe_model", json!(["M.mtx", "K.mtx", "F.mtx"])),
            fe,
            "must be an object, got an array",
        ),
    ]);
    assert_cases(&base, here, &cases);

    // With a damping file instead of ratios.
    let mut damped = base.clone();
    let object = damped["plant"]["fe_model"].as_object_mut().unwrap();
    object.remove("damping_ratio");
    object.insert("damping".into(), json!("C.mtx"));
    study_of(&damped, here);
    assert_cases(
        &damped,
        here,
        &[
            (
                Edit::Set("plant.fe_model.damping", json!("nope.mtx")),
                "plant.fe_model.damping",
                "nope.mtx: cannot read",
            ),
            (
                Edit::Set("plant.fe_model.damping", json!(0.02)),
                "plant.fe_model.damping",
                "invalid type: floating point `0.02`, expected a string",
            ),
        ],
    );

    // Unreduced (no `modes`): the ratios are one, or one per DOF.
    let mut full = base.clone();
    full["plant"]["fe_model"]
        .as_object_mut()
        .unwrap()
        .remove("modes");
    study_of(&full, here);
    assert_cases(
        &full,
        here,
        &[(
            Edit::Set(zeta, json!([0.01, 0.02])),
            zeta,
            "the unreduced model has 3 modes: give one ratio, or 3, got 2",
        )],
    );
}

#[test]
fn wrong_initial_states_name_their_path() {
    let dir = folder(&fe_files());
    let init = "simulation.initial_state";
    let node = "simulation.initial_state.static_load.node";
    let force = "simulation.initial_state.static_load.force";
    let load = |n: usize, f: Value| json!({"static_load": {"node": n, "force": f}});
    let beam_cases = [
        (
            Edit::Set(init, load(9, json!(1.0))),
            node,
            "must be a node in 0 … 8, got 9",
        ),
        (
            Edit::Set(init, load(0, json!(1.0))),
            node,
            "node 0 is held by a support",
        ),
        (
            Edit::Set(init, load(8, json!(HUGE))),
            force,
            "must be finite",
        ),
        (
            Edit::Set(init, json!({"mode": 0, "peak_displacement": 0.001})),
            "simulation.initial_state.mode",
            "must be a mode in 1 … 4, got 0",
        ),
        (
            Edit::Set(init, json!({"mode": 5, "peak_displacement": 0.001})),
            "simulation.initial_state.mode",
            "must be a mode in 1 … 4, got 5",
        ),
        (
            Edit::Set(init, json!({"mode": 1, "peak_displacement": 0.0})),
            "simulation.initial_state.peak_displacement",
            "must be finite and non-zero, got 0",
        ),
        (
            Edit::Set(init, json!({"mode": 1})),
            init,
            "missing field `peak_displacement`",
        ),
        (
            Edit::Set(
                init,
                json!({"mode": 1, "peak_displacement": 0.001, "static_load": {"node": 8, "force": 1}}),
            ),
            init,
            "not both",
        ),
        (
            Edit::Set(
                init,
                json!({"static_load": {"node": 8, "force": 1, "at": 2}}),
            ),
            "simulation.initial_state.static_load.at",
            "unknown field `at`",
        ),
        (
            Edit::Set(init, json!([0.001, 0.0])),
            init,
            "needs 8 entries (the 4 modal coordinates η then their rates η̇), got 2",
        ),
    ];
    assert_cases(&beam(), Path::new("."), &beam_cases);
    assert_cases(
        &paper(),
        Path::new("."),
        &[
            (
                Edit::Set(init, load(3, json!(1.0))),
                node,
                "must be a mass in 1 … 2, got 3",
            ),
            (
                Edit::Set(init, load(0, json!(1.0))),
                node,
                "must be a mass in 1 … 2, got 0",
            ),
        ],
    );
    assert_cases(
        &fe_study(),
        dir.path(),
        &[(
            Edit::Set(init, load(4, json!(1.0))),
            node,
            "must be a DOF in 1 … 3, got 4",
        )],
    );
}

/// The size limit and a structure free to move are refused under the path
/// of the field at fault, with the plant's rule.
#[test]
fn too_many_dofs_and_an_unheld_structure_name_their_path() {
    let mut v = paper();
    v["plant"]["chain"]["masses"] = json!(vec![1.0; 1001]);
    assert_refused(
        "1001 masses",
        &v.to_string(),
        Path::new("."),
        "plant.chain.masses",
        "1001 degrees of freedom; at most 1000 are supported",
    );

    let n = 1001;
    let dir = folder(&[
        ("M.mtx", symmetric_mtx(n, &diagonal(&vec![FE_M; n]))),
        ("K.mtx", symmetric_mtx(n, &chain_stiffness(n, FE_K))),
        ("F.mtx", array_mtx(&vec![vec![1.0]; n])),
    ]);
    let mut v = fe_study();
    v["plant"]["fe_model"]
        .as_object_mut()
        .unwrap()
        .remove("modes");
    v["actuators"]["candidates"] = json!([1]);
    assert_refused(
        "an unreduced FE model of 1001 DOFs",
        &v.to_string(),
        dir.path(),
        "plant.fe_model.mass",
        "1001 degrees of freedom; at most 1000 are supported",
    );

    // No wall springs: the chain can move as a rigid body.
    let mut v = paper();
    v["plant"]["chain"]["stiffness"] = json!([0.0, 500.0, 0.0]);
    v["simulation"]["initial_state"] = json!({"static_load": {"node": 1, "force": 1.0}});
    assert_refused(
        "a free chain under a static load",
        &v.to_string(),
        Path::new("."),
        "simulation.initial_state.static_load",
        "the stiffness matrix is not positive definite (the structure can move as a rigid \
         body), so a static deflection does not exist",
    );
}

// ------------------------------------------------------ (b) bad .mtx files

#[test]
fn bad_matrix_market_files_name_the_file_and_line() {
    let good = fe_files();
    let with = |name: &str, text: &str| {
        let mut files = good.clone();
        files.iter_mut().find(|(n, _)| *n == name).unwrap().1 = text.to_string();
        folder(&files)
    };
    let k_general = "%%MatrixMarket matrix coordinate real general\n\
                     3 3 7\n\
                     1 1 2000\n\
                     2 1 -1000\n\
                     1 2 -1500\n\
                     2 2 2000\n\
                     3 2 -1000\n\
                     2 3 -1000\n\
                     3 3 2000\n";
    let cases: Vec<(&str, String, &str, Vec<&str>)> = vec![
        (
            "M.mtx",
            "%%MatrixMarket matrix coordinate real\n3 3 1\n1 1 2\n".into(),
            "plant.fe_model.mass",
            vec!["M.mtx:1:"],
        ),
        (
            "M.mtx",
            "hello\n3 3 1\n1 1 2\n".into(),
            "plant.fe_model.mass",
            vec!["M.mtx:1:"],
        ),
        (
            "K.mtx",
            "%%MatrixMarket matrix coordinate real symmetric\n3 3 2\n1 1 2\n2 x 1\n".into(),
            "plant.fe_model.stiffness",
            vec!["K.mtx:4:"],
        ),
        (
            "K.mtx",
            "%%MatrixMarket matrix coordinate real symmetric\n3 3 4\n1 1 2\n2 2 2\n3 3 2\n".into(),
            "plant.fe_model.stiffness",
            vec!["K.mtx", "4"],
        ),
        (
            "K.mtx",
            symmetric_mtx(2, &chain_stiffness(2, 1000.0)),
            "plant.fe_model.stiffness",
            vec!["K.mtx: must be 3×3, got 2×2"],
        ),
        (
            "M.mtx",
            array_mtx(&[vec![1.0, 0.0], vec![0.0, 1.0], vec![0.0, 0.0]]),
            "plant.fe_model.mass",
            vec!["M.mtx: must be 3×3, got 3×2"],
        ),
        (
            "F.mtx",
            array_mtx(&[vec![1.0, 0.0], vec![0.0, 1.0]]),
            "plant.fe_model.influence",
            vec!["F.mtx: must be 3×L with L ≥ 1 locations, got 2×2"],
        ),
        (
            "K.mtx",
            k_general.into(),
            "plant.fe_model.stiffness",
            vec![
                "K.mtx:4:",
                "must be symmetric",
                "a(2, 1) = -1000 but a(1, 2) = -1500",
            ],
        ),
        (
            "M.mtx",
            symmetric_mtx(3, &diagonal(&[1.0, -1.0, 1.0])),
            "plant.fe_model.mass",
            vec!["M.mtx", "positive definite"],
        ),
        (
            // Singular, but not through a massless DOF (no zero row).
            "M.mtx",
            "%%MatrixMarket matrix coordinate real symmetric\n3 3 4\n1 1 1\n2 1 1\n2 2 1\n3 3 1\n"
                .into(),
            "plant.fe_model.mass",
            vec!["M.mtx", "positive definite"],
        ),
        (
            "M.mtx",
            "%%MatrixMarket matrix coordinate real symmetric\n3 3 3\n1 1 2\n2 2 nan\n3 3 2\n"
                .into(),
            "plant.fe_model.mass",
            vec!["M.mtx:4:", "NaN"],
        ),
        (
            "F.mtx",
            "%%MatrixMarket matrix array real general\n3 1\n1\ninf\n0\n".into(),
            "plant.fe_model.influence",
            vec!["F.mtx:4:", "infinite"],
        ),
    ];
    // Reduced (dense eigensolver) and unreduced models read the files alike.
    for modes in [Some(2), None] {
        let mut v = fe_study();
        match modes {
            Some(r) => v["plant"]["fe_model"]["modes"] = json!(r),
            None => {
                v["plant"]["fe_model"]
                    .as_object_mut()
                    .unwrap()
                    .remove("modes");
            }
        }
        for (file, text, path, needles) in &cases {
            let dir = with(file, text);
            let case = format!("{file} (modes {modes:?}): {text}");
            let e = study(&v.to_string(), dir.path())
                .err()
                .unwrap_or_else(|| panic!("{case}: accepted"));
            assert_eq!(&e.path, path, "{case}: {e}");
            for needle in needles {
                assert!(e.message.contains(needle), "{case}: `{e}` lacks `{needle}`");
            }
        }
    }
}

#[test]
fn a_missing_file_is_named() {
    let good = fe_files();
    for (missing, path) in [
        ("M.mtx", "plant.fe_model.mass"),
        ("K.mtx", "plant.fe_model.stiffness"),
        ("F.mtx", "plant.fe_model.influence"),
    ] {
        let files: Vec<_> = good
            .iter()
            .filter(|(n, _)| *n != missing)
            .cloned()
            .collect();
        let dir = folder(&files);
        let e = study(&fe_study().to_string(), dir.path()).err().unwrap();
        assert_eq!(e.path, path, "{e}");
        assert!(
            e.message.contains(&format!("{missing}: cannot read")),
            "{e}"
        );
    }
}

/// An exporter's rounding: K in `general` form, one entry and its mirror
/// 1e-12 apart relative (below the file check's 1e-10, above the plant's
/// norm-wise 1e-12 were the matrix taken as written). The study builds, on
/// the unreduced path and the modal one, and designs as with the exact K.
#[test]
fn a_rounding_level_asymmetry_in_a_file_is_symmetrised() {
    let general = |k21: f64| {
        format!(
            "%%MatrixMarket matrix coordinate real general\n3 3 7\n1 1 2000\n2 1 {k21:e}\n\
             1 2 -1000\n2 2 2000\n3 2 -1000\n2 3 -1000\n3 3 1000\n"
        )
    };
    let exact = general(-1000.0);
    let rounded = general(-1000.0 * (1.0 + 4e-12));
    for modes in [None, Some(2)] {
        let mut v = fe_study();
        match modes {
            None => v["plant"]["fe_model"]
                .as_object_mut()
                .unwrap()
                .remove("modes"),
            Some(m) => v["plant"]["fe_model"]
                .as_object_mut()
                .unwrap()
                .insert("modes".into(), json!(m)),
        };
        let run = |k: &str| {
            let mut files = fe_files();
            files.iter_mut().find(|(n, _)| *n == "K.mtx").unwrap().1 = k.to_string();
            let dir = folder(&files);
            let study =
                study(&v.to_string(), dir.path()).unwrap_or_else(|e| panic!("{modes:?}: {e}"));
            study.run(None).unwrap().best.unwrap()
        };
        let (a, b) = (run(&exact), run(&rounded));
        assert_eq!(a.locations, b.locations, "{modes:?}");
        assert!(
            rel(a.cost, b.cost) < 1e-9,
            "{modes:?}: {} vs {}",
            a.cost,
            b.cost
        );
    }
}

/// Above `DENSE_EIGEN_LIMIT` DOFs the model goes to the sparse eigensolver,
/// which would not see an indefinite or singular M among the highest modes:
/// the file check must. A DOF without any mass (a zero row and column) is
/// not singular that way: it is condensed out statically.
#[test]
fn a_large_mass_matrix_that_is_not_positive_definite_is_refused() {
    let n = config::DENSE_EIGEN_LIMIT + 20;
    let mut f = vec![vec![0.0; 1]; n];
    f[n / 2][0] = 1.0;
    for last in [0.0, -1.0] {
        let mut m = vec![FE_M; n];
        m[n - 1] = last;
        let dir = folder(&[
            ("M.mtx", symmetric_mtx(n, &diagonal(&m))),
            ("K.mtx", symmetric_mtx(n, &chain_stiffness(n, FE_K))),
            ("F.mtx", array_mtx(&f)),
        ]);
        let mut v = fe_study();
        v["actuators"]["candidates"] = json!([1]);
        v["simulation"]["initial_state"] = json!({"static_load": {"node": 1, "force": 1.0}});
        if last == 0.0 {
            let s = study(&v.to_string(), dir.path()).unwrap();
            assert_eq!(s.model().condensed_dofs, [n]);
            assert_eq!(s.model().dofs, n);
            continue;
        }
        let e = study(&v.to_string(), dir.path()).err().unwrap();
        assert_eq!(e.path, "plant.fe_model.mass", "M[n, n] = {last}: {e}");
        assert!(
            e.message.contains("M.mtx") && e.message.contains("positive definite"),
            "M[n, n] = {last}: {e}"
        );
    }
}

// ------------------------------------------------ (c) modes beyond the DOFs

#[test]
fn more_modes_than_free_dofs_is_an_error() {
    // A 2-element cantilever has 4 free DOFs (w, θ at nodes 1 and 2).
    let mut v = beam();
    v["plant"]["beam"]["elements"] = json!(2);
    v["actuators"]["candidates"] = json!([1, 2]);
    for modes in [5, 7, 1000] {
        v["plant"]["beam"]["modes"] = json!(modes);
        let e = study(&v.to_string(), Path::new(".")).err().unwrap();
        assert_eq!(e.path, "plant.beam.modes", "{e}");
        assert!(
            e.message.contains(&format!(
                "{modes} requested, but there are only 4 free DOFs"
            )),
            "{e}"
        );
    }
    // All 4 is fine, and gives the whole model.
    v["plant"]["beam"]["modes"] = json!(4);
    let s = study_of(&v, Path::new("."));
    assert_eq!(s.model().natural_frequencies_hz.len(), 4);
    assert_eq!(s.model().dofs, 4);

    // An FE model: modes = n is the whole model, n + 1 an error.
    let dir = folder(&fe_files());
    let mut v = fe_study();
    v["plant"]["fe_model"]["modes"] = json!(3);
    let s = study_of(&v, dir.path());
    for (j, f) in s.model().natural_frequencies_hz.iter().enumerate() {
        assert!(
            rel(*f, hz(chain_eigenvalue(3, j + 1))) < 1e-12,
            "mode {}",
            j + 1
        );
    }
    v["plant"]["fe_model"]["modes"] = json!(4);
    let e = study(&v.to_string(), dir.path()).err().unwrap();
    assert_eq!(e.path, "plant.fe_model.modes");
}

// --------------------------------------------------- (d) initial states, Q

#[test]
fn the_mode_form_excites_one_mode_at_the_given_peak() {
    // A beam (modal coordinates): x(0) = [a/max|Φ_w e_i| e_i; 0].
    for (mode, peak) in [(1, 0.001), (2, -0.003), (4, 0.0005)] {
        let mut v = beam();
        v["simulation"]["initial_state"] = json!({"mode": mode, "peak_displacement": peak});
        let s = study_of(&v, Path::new("."));
        let x = s.initial_state();
        let r = s.model().coordinates();
        assert_eq!(x.len(), 2 * r);
        for (j, xj) in x.iter().enumerate() {
            if j != mode - 1 {
                assert_eq!(*xj, 0.0, "mode {mode}: x[{j}]");
            }
        }
        let d = &s.model().displacement;
        let w: Vec<f64> = (0..d.nrows())
            .map(|i| (0..r).map(|j| d[(i, j)] * x[j]).sum())
            .collect();
        let max = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(rel(max, f64::abs(peak)) < 1e-14, "mode {mode}: {max}");
        // The sign convention makes the largest entry of each mode positive,
        // so the peak has the sign asked for.
        let at = w.iter().position(|v| v.abs() == max).unwrap();
        assert_eq!(w[at].signum(), f64::signum(peak));
    }

    // The paper's chain (physical coordinates): q(0) ∝ φ_i, so η = Φᵀ M q(0)
    // has only η_i nonzero, and max |q_i(0)| = a.
    for mode in [1, 2] {
        let mut v = paper();
        v["simulation"]["initial_state"] = json!({"mode": mode, "peak_displacement": 0.002});
        let s = study_of(&v, Path::new("."));
        let x = s.initial_state();
        assert_eq!(x.len(), 4);
        assert_eq!(&x[2..], &[0.0, 0.0]);
        let max = x[..2].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(rel(max, 0.002) < 1e-14);
        // Mode shapes by hand: (K − λM) φ = 0 gives φ ∝ (k₂, k₁ + k₂ − λ m₁).
        let [phi, other] = [mode, 3 - mode].map(paper_mode);
        let m_dot =
            |a: [f64; 2], b: &[f64]| PAPER_MASSES[0] * a[0] * b[0] + PAPER_MASSES[1] * a[1] * b[1];
        let m_norm = |a: [f64; 2]| m_dot(a, &a).sqrt();
        let q = [x[0], x[1]];
        // η_j = φ_jᵀ M q(0) / ‖φ_j‖_M: the other one vanishes, this one is all of q(0).
        let eta_other = m_dot(other, &q) / m_norm(other);
        let eta = m_dot(phi, &q) / m_norm(phi);
        assert!(
            eta_other.abs() < 1e-13 * m_norm(q),
            "mode {mode}: η_other = {eta_other}"
        );
        assert!(rel(eta.abs(), m_norm(q)) < 1e-13, "mode {mode}");
    }
}

/// Mode `mode` (1 or 2) of the paper's chain, unnormalised, by hand.
fn paper_mode(mode: usize) -> [f64; 2] {
    let k = paper_stiffness();
    let lambda = paper_eigenvalues()[mode - 1];
    [-k[0][1], k[0][0] - lambda * PAPER_MASSES[0]]
}

/// λ = ω² of the paper's chain: det(K − λM) = 0, a quadratic.
fn paper_eigenvalues() -> [f64; 2] {
    let k = paper_stiffness();
    let [m1, m2] = PAPER_MASSES;
    let a = m1 * m2;
    let b = -(k[0][0] * m2 + k[1][1] * m1);
    let c = k[0][0] * k[1][1] - k[0][1] * k[1][0];
    let root = (b * b - 4.0 * a * c).sqrt();
    [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)]
}

#[test]
fn the_static_load_form_of_a_chain_is_k_inverse_f() {
    let k = paper_stiffness();
    let det = k[0][0] * k[1][1] - k[0][1] * k[1][0];
    // K⁻¹ = adj(K)/det.
    let inverse = [
        [k[1][1] / det, -k[0][1] / det],
        [-k[1][0] / det, k[0][0] / det],
    ];
    for (node, force) in [(1usize, 2.0), (2, -0.5)] {
        let mut v = paper();
        v["simulation"]["initial_state"] = json!({"static_load": {"node": node, "force": force}});
        let s = study_of(&v, Path::new("."));
        let x = s.initial_state();
        assert_eq!(x.len(), 4);
        for i in 0..2 {
            let want = inverse[i][node - 1] * force;
            assert!(
                rel(x[i], want) < 1e-13,
                "node {node}: q{} = {} vs {want}",
                i + 1,
                x[i]
            );
        }
        assert_eq!(&x[2..], &[0.0, 0.0], "at rest");
    }
}

#[test]
fn the_static_load_form_of_a_cantilever_gives_the_tip_deflection() {
    // Hermite elements are exact for a point load at a node, so the only
    // error left is the modal truncation: w = Φ_w Φᵀ M K⁻¹ f.
    let (length, width, thickness, e) = (0.5, 0.02, 0.002, 70e9);
    let force = 0.05;
    let inertia = width * f64::powi(thickness, 3) / 12.0;
    let exact = force * f64::powi(length, 3) / (3.0 * e * inertia);
    let tip = |modes: usize| {
        let mut v = beam();
        let b = &mut v["plant"]["beam"];
        b["elements"] = json!(20);
        b["modes"] = json!(modes);
        v["actuators"]["candidates"] = json!([1, 20]);
        v["simulation"]["initial_state"] = json!({"static_load": {"node": 20, "force": force}});
        let s = study_of(&v, Path::new("."));
        let m = s.model();
        assert_eq!(
            m.beam.as_ref().unwrap().displacement_nodes.last(),
            Some(&20)
        );
        let d = &m.displacement;
        let x = s.initial_state();
        assert!(x[modes..].iter().all(|&v| v == 0.0), "at rest");
        let last = d.nrows() - 1;
        (0..modes).map(|j| d[(last, j)] * x[j]).sum::<f64>()
    };
    let errors: Vec<f64> = [1, 2, 4, 6, 10]
        .iter()
        .map(|&r| rel(tip(r), exact))
        .collect();
    eprintln!("tip deflection error for 1, 2, 4, 6, 10 modes: {errors:?}");
    assert!(errors[3] <= 0.01, "6 modes: {}", errors[3]);
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    // All 40 modes: the FE solution itself, which is exact at the nodes.
    assert!(rel(tip(40), exact) < 1e-9);
}

#[test]
fn energy_weights_are_stiffness_and_mass() {
    // A beam: blkdiag(Ω², I) in modal coordinates.
    let s = study_of(&beam(), Path::new("."));
    let q = &s.validated().q;
    let f = &s.model().natural_frequencies_hz;
    let r = f.len();
    assert_eq!((q.nrows(), q.ncols()), (2 * r, 2 * r));
    for i in 0..2 * r {
        for j in 0..2 * r {
            let want = match (i == j, i < r) {
                (true, true) => f64::powi(2.0 * PI * f[i], 2),
                (true, false) => 1.0,
                (false, _) => 0.0,
            };
            assert!(
                (q[(i, j)] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "Q[{i}, {j}] = {} vs {want}",
                q[(i, j)]
            );
        }
    }
    // The paper's chain: blkdiag(K, M) by hand.
    let mut v = paper();
    v["control"]["q"] = json!("energy");
    let s = study_of(&v, Path::new("."));
    let q = &s.validated().q;
    let k = paper_stiffness();
    for i in 0..4 {
        for j in 0..4 {
            let want = match (i < 2, j < 2) {
                (true, true) => k[i][j],
                (false, false) if i == j => PAPER_MASSES[i - 2],
                _ => 0.0,
            };
            assert!(
                (q[(i, j)] - want).abs() <= 1e-12 * want.abs().max(1.0),
                "Q[{i}, {j}] = {} vs {want}",
                q[(i, j)]
            );
        }
    }
    // "energy" is a state weight only.
    let mut v = paper();
    v["control"]["r"] = json!("energy");
    assert_refused(
        "r = energy",
        &v.to_string(),
        Path::new("."),
        "control.r",
        "\"energy\" is a state weight",
    );
}

// ------------------------------------------- (e) a double eigenvalue at the cut

/// Two identical uncoupled 2-mass chains: every eigenvalue of (K, M) is double.
fn twin_files() -> Vec<(&'static str, String)> {
    let mut k = chain_stiffness(2, FE_K);
    k.extend(
        chain_stiffness(2, FE_K)
            .iter()
            .map(|&(i, j, v)| (i + 2, j + 2, v)),
    );
    vec![
        ("M.mtx", symmetric_mtx(4, &diagonal(&[FE_M; 4]))),
        ("K.mtx", symmetric_mtx(4, &k)),
        (
            "F.mtx",
            array_mtx(&[
                vec![1.0, 0.0, 1.0],
                vec![0.0, 0.0, 0.0],
                vec![0.0, 1.0, 1.0],
                vec![0.0, 0.0, 0.0],
            ]),
        ),
        ("C.mtx", symmetric_mtx(4, &diagonal(&[0.3; 4]))),
    ]
}

#[test]
fn a_degenerate_pair_at_the_truncation_is_kept_whole_with_a_warning() {
    let dir = folder(&twin_files());
    let mut v = fe_study();
    v["plant"]["fe_model"]["modes"] = json!(1);
    v["actuators"]["candidates"] = json!([1, 2, 3]);
    let s = study_of(&v, dir.path());
    let results = serde_json::to_value(s.run(None).unwrap()).unwrap();
    let model = &results["model"];
    assert_eq!(model["kind"], "fe_model");
    assert_eq!(model["dofs"], 4);
    assert_eq!(model["states"], 4, "both modes of the pair kept: {model}");
    let f = model["natural_frequencies_hz"].as_array().unwrap();
    assert_eq!(f.len(), 2);
    // The lowest mode of each 2-mass chain: (k/m)(2 − 2cos(π/3)) = k/m.
    for fi in f {
        assert!(
            rel(fi.as_f64().unwrap(), hz(chain_eigenvalue(2, 1))) < 1e-12,
            "{f:?}"
        );
    }
    let warnings = model["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = warnings[0].as_str().unwrap();
    assert!(
        w.contains("modes 1 and 2 have equal frequencies") && w.contains("keeping both, 2 modes"),
        "{w}"
    );
    // Both chains' modes are in the model: a force on either chain controls it.
    let evaluated = results["evaluated"].as_array().unwrap();
    assert!(
        evaluated.iter().all(|e| e["cost"].is_number()),
        "{evaluated:?}"
    );

    // Without the pair at the cut, no warning.
    v["plant"]["fe_model"]["modes"] = json!(2);
    let model =
        &serde_json::to_value(study_of(&v, dir.path()).run(None).unwrap()).unwrap()["model"];
    assert_eq!(model["states"], 4);
    assert!(model.get("warnings").is_none(), "{model}");

    // Ratios sized for the modes asked for, when the cut widened: an error
    // that says how many to give.
    v["plant"]["fe_model"]["modes"] = json!(3);
    v["plant"]["fe_model"]["damping_ratio"] = json!([0.01, 0.02, 0.03]);
    assert_refused(
        "3 ratios, 4 modes kept",
        &v.to_string(),
        dir.path(),
        "plant.fe_model.damping_ratio",
        "so 4 modes are kept: give 4",
    );
    // A damping file is projected onto every kept mode.
    let object = v["plant"]["fe_model"].as_object_mut().unwrap();
    object.remove("damping_ratio");
    object.insert("damping".into(), json!("C.mtx"));
    let s = study_of(&v, dir.path());
    assert_eq!(s.model().coordinates(), 4);
    assert_eq!(s.model().warnings.len(), 1, "{:?}", s.model().warnings);
    // C = 0.3 I and M = 2 I: ΦᵀCΦ = 0.15 I.
    let c = s.model().system.damping();
    for i in 0..4 {
        for j in 0..4 {
            let want = if i == j { 0.3 / FE_M } else { 0.0 };
            assert!(
                (c[(i, j)] - want).abs() < 1e-14,
                "C[{i}, {j}] = {}",
                c[(i, j)]
            );
        }
    }
}

// ---------------------------------------------- (f) the model in results.json

#[test]
fn results_json_summarises_the_model_of_every_kind() {
    let summary = |v: &Value, base: &Path| {
        let s = study_of(v, base);
        serde_json::to_value(s.run(None).unwrap()).unwrap()["model"].clone()
    };
    let floats = |m: &Value| -> Vec<f64> {
        m["natural_frequencies_hz"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_f64().unwrap())
            .collect()
    };
    let keys = |m: &Value| -> Vec<String> {
        let mut k: Vec<String> = m.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    let expected_keys = ["dofs", "kind", "natural_frequencies_hz", "states"];

    // The paper's chain: the undamped frequencies of (K, M) by hand.
    let chain = summary(&paper(), Path::new("."));
    assert_eq!(keys(&chain), expected_keys);
    assert_eq!(chain["kind"], "chain");
    assert_eq!(chain["dofs"], 2);
    assert_eq!(chain["states"], 4);
    let f = floats(&chain);
    let lambda = paper_eigenvalues();
    assert_eq!(f.len(), 2);
    for (fi, l) in f.iter().zip(lambda) {
        assert!(rel(*fi, hz(l)) < 1e-13, "{f:?} vs λ = {lambda:?}");
    }

    // The same chain as a second-order plant.
    let k = paper_stiffness();
    let mut second = paper();
    second["plant"] = json!({"second_order": {
        "mass": [[PAPER_MASSES[0], 0.0], [0.0, PAPER_MASSES[1]]],
        "damping": [[0.55, -0.25], [-0.25, 0.45]],
        "stiffness": [[k[0][0], k[0][1]], [k[1][0], k[1][1]]],
        "influence": [[1.0, -1.0, 0.0], [0.0, 1.0, -1.0]]
    }});
    let so = summary(&second, Path::new("."));
    assert_eq!(keys(&so), expected_keys);
    assert_eq!(so["kind"], "second_order");
    assert_eq!(
        (so["dofs"].as_u64(), so["states"].as_u64()),
        (Some(2), Some(4))
    );
    for (a, b) in floats(&so).iter().zip(&f) {
        assert!(rel(*a, *b) < 1e-13);
    }

    // A beam: 8 clamped-free elements have 16 free DOFs; 4 modes, 8 states;
    // the frequencies approach (β_i L)² √(EI/ρA) / (2π L²).
    let b = summary(&beam(), Path::new("."));
    assert_eq!(keys(&b), expected_keys);
    assert_eq!(b["kind"], "beam");
    assert_eq!(
        (b["dofs"].as_u64(), b["states"].as_u64()),
        (Some(16), Some(8))
    );
    let (length, width, thickness, e, rho) = (0.5, 0.02, 0.002, 70e9, 2700.0);
    let scale = (e * width * f64::powi(thickness, 3) / 12.0 / (rho * width * thickness)).sqrt()
        / (2.0 * PI * length * length);
    let beta_l = [
        1.875_104_068_711_961,
        4.694_091_132_974_175,
        7.854_757_438_237_613,
        10.995_540_734_875_467,
    ];
    let fb = floats(&b);
    assert_eq!(fb.len(), 4);
    for (i, (fi, bl)) in fb.iter().zip(beta_l).enumerate() {
        let tol = [1e-5, 1e-4, 1e-3, 5e-3][i];
        assert!(
            rel(*fi, bl * bl * scale) < tol,
            "mode {}: {fi} vs {}",
            i + 1,
            bl * bl * scale
        );
    }

    // An FE model: 3 DOFs, 2 modes kept; and unreduced, all 3 in physical coordinates.
    let dir = folder(&fe_files());
    for (modes, states) in [(Some(2), 4), (None, 6)] {
        let mut v = fe_study();
        if modes.is_none() {
            v["plant"]["fe_model"]
                .as_object_mut()
                .unwrap()
                .remove("modes");
        }
        let m = summary(&v, dir.path());
        assert_eq!(keys(&m), expected_keys);
        assert_eq!(m["kind"], "fe_model");
        assert_eq!(
            (m["dofs"].as_u64(), m["states"].as_u64()),
            (Some(3), Some(states))
        );
        let f = floats(&m);
        assert_eq!(f.len() as u64, states / 2);
        for (j, fj) in f.iter().enumerate() {
            assert!(
                rel(*fj, hz(chain_eigenvalue(3, j + 1))) < 1e-12,
                "{modes:?}: {f:?}"
            );
        }
    }
}

// ------------------------------------------------ the shipped membrane example

fn membrane_example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/membrane-fe-model.json")
}

/// The membrane's K = T(K₁⊗M₁ + M₁⊗K₁), M = ρ M₁⊗M₁ (linear elements on
/// a uniform grid of `elements` per side, edges fixed) has the eigenvalues
/// (T/ρ)(μ_i + μ_j) of the 1-D pencil (K₁, M₁), whose are known exactly:
/// μ_k = (6/h²)(1 − cos kπh/a)/(2 + cos kπh/a).
#[test]
fn the_membrane_example_has_the_exact_kronecker_eigenvalues() {
    let text = std::fs::read_to_string(membrane_example()).unwrap();
    let generator =
        std::fs::read_to_string(membrane_example().with_file_name("membrane/generate.py")).unwrap();
    // The constants the script used, read from it.
    let constant = |name: &str| -> f64 {
        let line = generator
            .lines()
            .find(|l| l.starts_with(&format!("{name} = ")))
            .unwrap_or_else(|| panic!("generate.py sets {name}"));
        line.split('=')
            .nth(1)
            .unwrap()
            .split('#')
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    let (side, elements, tension, density) = (
        constant("SIDE"),
        constant("ELEMENTS") as usize,
        constant("TENSION"),
        constant("DENSITY"),
    );
    let interior = elements - 1;
    let h = side / elements as f64;
    let mu = |k: usize| {
        let c = (k as f64 * PI / elements as f64).cos();
        6.0 / (h * h) * (1.0 - c) / (2.0 + c)
    };
    let mut exact: Vec<f64> = (1..=interior)
        .flat_map(|i| (1..=interior).map(move |j| (i, j)))
        .filter(|&(i, j)| i + j <= 12)
        .map(|(i, j)| hz(tension / density * (mu(i) + mu(j))))
        .collect();
    exact.sort_by(f64::total_cmp);

    let study = Study::from_file(&membrane_example()).unwrap();
    let model = study.model();
    assert!(model.dofs > config::DENSE_EIGEN_LIMIT, "the sparse path");
    assert_eq!(model.dofs, interior * interior);
    let v: Value = serde_json::from_str(&text).unwrap();
    let modes = v["plant"]["fe_model"]["modes"].as_u64().unwrap() as usize;
    assert_eq!(model.coordinates(), modes, "no pair split at the cut");
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    for (i, (f, want)) in model.natural_frequencies_hz.iter().zip(&exact).enumerate() {
        assert!(rel(*f, *want) < 1e-9, "mode {}: {f} vs {want}", i + 1);
    }
    // The load sits on the anti-diagonal i + j = 26, so the mirror in it,
    // which swaps actuators 2 and 3 and fixes 1, 4 and 5, leaves J alone: a
    // test that the degenerate pairs' basis (arbitrary from Lanczos) does
    // not matter. The mirror in the main diagonal (4 ↔ 5) moves the load.
    let results = study.run(None).unwrap();
    let j = |a: usize, b: usize| {
        results
            .evaluated
            .iter()
            .find(|e| e.locations == [a, b])
            .and_then(|e| e.cost)
            .unwrap()
    };
    for ((a, b), (c, d)) in [((1, 2), (1, 3)), ((2, 4), (3, 4)), ((2, 5), (3, 5))] {
        assert!(
            rel(j(a, b), j(c, d)) < 1e-9,
            "J{a}{b} = {} vs J{c}{d} = {}",
            j(a, b),
            j(c, d)
        );
    }
    assert!(rel(j(1, 4), j(1, 5)) > 1e-3);

    // Cutting inside a pair keeps it whole.
    let mut cut = config::parse(&text).unwrap();
    if let config::PlantConfig::FeModel(fe) = &mut cut.plant {
        fe.modes = Some(modes - 1);
    }
    let split = Study::in_folder(cut, membrane_example().parent().unwrap()).unwrap();
    assert_eq!(split.model().coordinates(), modes);
    assert_eq!(
        split.model().warnings.len(),
        1,
        "{:?}",
        split.model().warnings
    );
    assert!(split.model().warnings[0].contains(&format!("modes {} and {modes}", modes - 1)));
}

// ------------------------------------------------------------ export

/// A beam exported as an `fe_model` (what `export-model` writes) is the same
/// model: frequencies, and x(0) of a static load once the beam's node is
/// mapped to the DOF of its w ([`config::Exported::initial_state`]).
#[test]
fn an_exported_beam_reads_back_as_the_same_model() {
    let mut v = beam();
    v["plant"]["beam"]["elements"] = json!(10);
    v["actuators"]["candidates"] = json!([1, 5, 10]);
    v["simulation"]["initial_state"] = json!({"static_load": {"node": 7, "force": 0.05}});
    let here = Path::new(".");
    let original = study_of(&v, here);
    let mut c = config::parse(&v.to_string()).unwrap();
    let e = c.plant.export(here).unwrap();
    // Node 7's w: free DOFs are (w, θ) of nodes 1 … 10, so DOF 2·7 − 1.
    let moved = e.initial_state(&c.simulation.initial_state);
    assert_eq!(
        serde_json::to_value(&moved).unwrap(),
        json!({"static_load": {"node": 13, "force": 0.05}})
    );
    let dir = tempfile::tempdir().unwrap();
    quell_mtx::write_coordinate(&dir.path().join("M.mtx"), e.mass.as_ref(), true).unwrap();
    quell_mtx::write_coordinate(&dir.path().join("K.mtx"), e.stiffness.as_ref(), true).unwrap();
    quell_mtx::write_array(&dir.path().join("F.mtx"), e.influence.as_ref()).unwrap();
    c.plant = config::PlantConfig::FeModel(e.fe_model.clone());
    c.simulation.initial_state = moved;
    let again = Study::in_folder(c, dir.path()).unwrap();
    let (f0, f1) = (
        &original.model().natural_frequencies_hz,
        &again.model().natural_frequencies_hz,
    );
    assert_eq!(f0.len(), f1.len());
    for (a, b) in f0.iter().zip(f1) {
        assert!(rel(*a, *b) < 1e-12, "{f0:?} vs {f1:?}");
    }
    let (x0, x1) = (original.initial_state(), again.initial_state());
    let scale = x0.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (a, b) in x0.iter().zip(x1) {
        assert!((a - b).abs() <= 1e-12 * scale, "{x0:?} vs {x1:?}");
    }
    // Other forms, and chains, are unchanged.
    let paper_export = config::parse(quell_study::PAPER_CONFIG)
        .unwrap()
        .plant
        .export(here)
        .unwrap();
    let load = config::parse(&beam().to_string())
        .unwrap()
        .simulation
        .initial_state;
    assert_eq!(e.initial_state(&load), load);
    let chain_load: config::InitialState =
        serde_json::from_value(json!({"static_load": {"node": 2, "force": 1.0}})).unwrap();
    assert_eq!(paper_export.initial_state(&chain_load), chain_load);
}
