//! Outputs proportionate for a model in physical coordinates (issue 20): an
//! unreduced `fe_model` of 100 DOFs — a fixed–fixed chain of equal masses
//! and springs, every DOF a displacement output — writes the q and v of 64
//! of them (the largest open-loop peaks, said on stderr and in
//! results.json's `model.written_outputs`), not 200 state columns, while J
//! still sums all 100.
//!
//! Its open loop from x(0) = a·φ₁, φ₁ᵢ = sin(πi/(n+1)) (the chain's first
//! mode, exactly), stays in that mode under modal damping, so DOF i peaks at
//! a·sin(πi/101)·max|η₁(t)/η₁(0)|: the 64 largest are the middle DOFs
//! 19 … 82, known without quell. And J = Σₖ Σᵢ |qᵢ(k)| adds up over any
//! split of the outputs (the gain depends on Q = blkdiag(K, M), R, not on
//! them): the 100 outputs' J is the sum of the J of `displacement_dofs`
//! 19 … 82, 1 … 18 and 83 … 100, each of which is also the sum of |q|
//! over its own CSV, whose columns then cover all 100 outputs.
//!
//! The chain is 100 DOFs rather than the 1 000 an unreduced model may have:
//! one 2 000-state study takes minutes in a test build (docs/performance.md,
//! "Physical models of 1 000 DOFs, default outputs", has that size measured).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::fmt::Write as _;
use std::path::Path;

use common::{quell_in, read_json};
use serde_json::{json, Value};

const N: usize = 100;
/// The DOFs (1-based) the forces of the two locations act on.
const FORCED: [usize; 2] = [20, 75];
const SAMPLES: usize = 300;

/// M.mtx, K.mtx, F.mtx of the chain (k = 10⁶ N/m, m = 1 kg) into `dir`.
fn write_chain(dir: &Path) {
    let mut k = format!(
        "%%MatrixMarket matrix coordinate real symmetric\n{N} {N} {}\n",
        2 * N - 1
    );
    for i in 1..=N {
        writeln!(k, "{i} {i} 2e6").unwrap();
        if i < N {
            writeln!(k, "{} {i} -1e6", i + 1).unwrap();
        }
    }
    let mut m = format!("%%MatrixMarket matrix coordinate real symmetric\n{N} {N} {N}\n");
    for i in 1..=N {
        writeln!(m, "{i} {i} 1").unwrap();
    }
    let mut f = format!(
        "%%MatrixMarket matrix coordinate real general\n{N} {} {}\n",
        FORCED.len(),
        FORCED.len()
    );
    for (l, d) in FORCED.iter().enumerate() {
        writeln!(f, "{d} {} 1", l + 1).unwrap();
    }
    std::fs::write(dir.join("K.mtx"), k).unwrap();
    std::fs::write(dir.join("M.mtx"), m).unwrap();
    std::fs::write(dir.join("F.mtx"), f).unwrap();
}

/// The study's config, with `displacement_dofs` when given.
fn config(displacement_dofs: Option<Vec<usize>>) -> Value {
    let mut fe = json!({
        "mass": "M.mtx", "stiffness": "K.mtx", "influence": "F.mtx",
        "damping_ratio": 0.01
    });
    if let Some(d) = displacement_dofs {
        fe["displacement_dofs"] = json!(d);
    }
    // x(0) = 1 mm · φ₁ at rest.
    let mut x0: Vec<f64> = (1..=N)
        .map(|i| 1e-3 * (std::f64::consts::PI * i as f64 / (N + 1) as f64).sin())
        .collect();
    x0.resize(2 * N, 0.0);
    json!({
        "plant": {"fe_model": fe},
        "actuators": {"candidates": "all", "count": 1},
        "control": {"dt": 1e-3, "q": "energy", "r": 1e-6},
        "simulation": {"horizon": SAMPLES as f64 * 1e-3, "initial_state": x0},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    })
}

/// Runs the study of `config` in `dir` into `dir/<out>`; returns its stderr.
fn run(dir: &Path, config: &Value, out: &str) -> String {
    let file = format!("{out}.json");
    std::fs::write(dir.join(&file), config.to_string()).unwrap();
    let output = quell_in(dir, &["study", "--config", &file, "--out", out]);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "{stderr}");
    stderr
}

/// Each placement's J (by its label, `1` or `2`) in a results.json.
fn costs(results: &Value) -> Vec<(String, f64)> {
    results["evaluated"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let l: Vec<String> = e["locations"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l.to_string())
                .collect();
            (l.join("+"), e["cost"].as_f64().unwrap())
        })
        .collect()
}

/// A CSV's header and Σ|value| of each column over its rows.
fn column_sums(path: &Path) -> (Vec<String>, Vec<f64>, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut sums = vec![0.0; header.len()];
    let mut rows = 0;
    for line in lines {
        rows += 1;
        for (s, v) in sums.iter_mut().zip(line.split(',')) {
            *s += v.parse::<f64>().unwrap().abs();
        }
    }
    (header, sums, rows)
}

/// Σₖ Σᵢ |qᵢ(k)| over a placement's CSV's q columns.
fn sum_abs_q(path: &Path) -> f64 {
    let (header, sums, rows) = column_sums(path);
    assert_eq!(rows, SAMPLES);
    header
        .iter()
        .zip(&sums)
        .filter(|(c, _)| c.starts_with('q'))
        .map(|(_, s)| s)
        .sum()
}

fn names(prefix: &str, dofs: impl Iterator<Item = usize>, suffix: &str) -> Vec<String> {
    dofs.map(|i| format!("{prefix}{i}{suffix}")).collect()
}

#[test]
fn a_100_dof_unreduced_model_writes_64_outputs_and_j_still_sums_all() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path();
    write_chain(dir);
    let stderr = run(dir, &config(None), "all");
    assert!(
        stderr.contains("carry 64 of the 100 displacement outputs"),
        "{stderr}"
    );
    let all = read_json(&dir.join("all/results.json"));
    assert_eq!(all["model"]["kind"], "fe_model");
    assert_eq!(all["model"]["states"], 2 * N);
    let written = &all["model"]["written_outputs"];
    assert_eq!((&written["count"], &written["of"]), (&json!(64), &json!(N)));
    // The largest open-loop peaks: the middle of the first mode.
    assert_eq!(written["labels"], json!(names("x", 19..=82, "")));

    // The report says what its figure plots and what the CSVs keep.
    let html = std::fs::read_to_string(dir.join("all/report.html")).unwrap();
    assert!(
        html.contains("the largest open-loop peak of the 100 outputs")
            && html.contains("The CSVs carry 64 of the 100 displacement outputs"),
        "report.html"
    );

    // The files: q and v of those 64 DOFs (the full file's names), the force.
    let mut head = vec!["t".to_string()];
    head.extend(names("q", 19..=82, ""));
    head.extend(names("v", 19..=82, ""));
    let mut placement = head.clone();
    placement.push("u1".to_string());
    let mut open = vec!["t".to_string()];
    open.extend(names("q", 19..=82, "_open"));
    open.extend(names("v", 19..=82, "_open"));
    for (file, expected) in [("1", &placement), ("2", &placement), ("open_loop", &open)] {
        let path = dir.join(format!("all/trajectories/{file}.csv"));
        let (header, _, rows) = column_sums(&path);
        assert_eq!(&header, expected, "{file}.csv");
        assert_eq!(rows, SAMPLES);
        // Bounded whatever n: 130 columns of ≤ 17 bytes a row, not 202.
        let bytes = std::fs::metadata(&path).unwrap().len();
        assert!(bytes <= (SAMPLES as u64 + 1) * 130 * 17, "{file}: {bytes}");
    }

    // J sums all 100 outputs: the three splits add up to it, and each
    // split's J is the sum of |q| over its own CSV.
    let splits: [Vec<usize>; 3] = [(19..=82).collect(), (1..=18).collect(), (83..=N).collect()];
    let mut total = [0.0; 2];
    let mut from_csv = [0.0; 2];
    for (s, dofs) in splits.iter().enumerate() {
        let out = format!("split{s}");
        let stderr = run(dir, &config(Some(dofs.clone())), &out);
        assert!(!stderr.contains("displacement outputs"), "{stderr}");
        let results = read_json(&dir.join(format!("{out}/results.json")));
        assert!(results["model"].get("written_outputs").is_none());
        for (p, (label, j)) in costs(&results).into_iter().enumerate() {
            let csv = dir.join(format!("{out}/trajectories/{label}.csv"));
            let (header, _, _) = column_sums(&csv);
            assert_eq!(header[1..=dofs.len()], names("q", dofs.iter().copied(), ""));
            let q = sum_abs_q(&csv);
            assert!((q - j).abs() <= 1e-8 * j, "{out} {label}: {q} vs J {j}");
            total[p] += j;
            from_csv[p] += q;
        }
    }
    let j_all = costs(&all);
    assert_eq!(j_all.len(), 2);
    for (p, (label, j)) in j_all.iter().enumerate() {
        assert!(
            (total[p] - j).abs() <= 1e-11 * j,
            "{label}: {} vs {j}",
            total[p]
        );
        assert!(
            (from_csv[p] - j).abs() <= 1e-8 * j,
            "{label}: {} vs {j}",
            from_csv[p]
        );
        // The 64 written are the columns of the run that outputs only them.
        let file = format!("trajectories/{label}.csv");
        let read = |out: &str| std::fs::read(dir.join(out).join(&file)).unwrap();
        assert!(read("all") == read("split0"), "{file}");
    }
}
