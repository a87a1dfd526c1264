//! `quell study --shard I/N` then `quell merge`: for exhaustive and random
//! search the merged results.json is the one-process run's; the GA keeps
//! every island; bad sets of parts are refused with exit 2 and nothing written.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::path::{Path, PathBuf};

use common::{chain_2_of_8, ok, quell_in, read_json};
use serde_json::{json, Value};

/// `quell study --quiet --config <config> --out <out>` and `extra`, asserting success.
fn study(root: &Path, config: &str, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "study",
        "--quiet",
        "--config",
        config,
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    ok(root, &args);
}

/// Writes the config, runs `shards` parts and the one-process study; returns (parts, one run).
fn parts(root: &Path, search: Value, shards: usize) -> (Vec<PathBuf>, Value) {
    let config = root.join("chain.json");
    std::fs::write(&config, chain_2_of_8(search)).unwrap();
    let c = config.to_str().unwrap();
    let mut out = Vec::new();
    for i in 0..shards {
        let part = root.join(format!("part{i}"));
        let shard = format!("{i}/{shards}");
        study(root, c, &part, &["--shard", &shard]);
        assert!(part.join("results.json").is_file());
        assert!(!part.join("report.html").exists(), "a part has no report");
        out.push(part);
    }
    let one = root.join("one");
    study(root, c, &one, &[]);
    (out, read_json(&one.join("results.json")))
}

fn merge(root: &Path, out: &Path, parts: &[PathBuf]) -> std::process::Output {
    let mut args = vec!["merge", "--quiet", "--out", out.to_str().unwrap()];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    quell_in(root, &args)
}

#[test]
fn exhaustive_and_random_shards_merge_to_the_one_run() {
    for search in [
        json!({"strategy": "exhaustive"}),
        json!({"strategy": "random", "seed": 3, "samples": 17}),
    ] {
        let root = tempfile::tempdir().unwrap();
        let (parts, one) = parts(root.path(), search.clone(), 3);
        let sizes: Vec<usize> = parts
            .iter()
            .map(|p| {
                read_json(&p.join("results.json"))["evaluated"]
                    .as_array()
                    .unwrap()
                    .len()
            })
            .collect();
        let total = one["evaluated"].as_array().unwrap().len();
        assert_eq!(sizes.iter().sum::<usize>(), total, "{search}");
        assert!(
            sizes
                .iter()
                .all(|&s| s + 1 >= total / 3 && s <= total / 3 + 1),
            "{sizes:?}"
        );
        let out = root.path().join("merged");
        // Any order of parts on the command line.
        let reversed: Vec<PathBuf> = parts.iter().rev().cloned().collect();
        let output = merge(root.path(), &out, &reversed);
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let merged = read_json(&out.join("results.json"));
        assert_eq!(merged, one, "{search}: merged results.json = one run's");
        assert!(out.join("report.html").is_file() && out.join("table.md").is_file());
    }
}

#[test]
fn ga_islands_merge_keeping_every_evaluation_and_the_best() {
    let root = tempfile::tempdir().unwrap();
    let search = json!({"strategy": "ga", "seed": 5, "population": 6, "generations": 4});
    let (parts, _) = parts(root.path(), search, 2);
    let islands: Vec<Value> = parts
        .iter()
        .map(|p| read_json(&p.join("results.json")))
        .collect();
    assert_eq!(islands[0]["search"]["seed"], json!(5));
    assert_eq!(islands[1]["search"]["seed"], json!(6));
    let out = root.path().join("merged");
    let output = merge(root.path(), &out, &parts);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let merged = read_json(&out.join("results.json"));
    let locs = |v: &Value| -> Vec<Value> {
        v["evaluated"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["locations"].clone())
            .collect()
    };
    let all = locs(&merged);
    for island in &islands {
        for l in locs(island) {
            assert!(all.contains(&l), "{l} kept");
        }
    }
    let best = islands
        .iter()
        .map(|i| i["best"]["cost"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(merged["best"]["cost"].as_f64().unwrap(), best);
    let evals: u64 = islands
        .iter()
        .map(|i| i["search"]["evaluations"].as_u64().unwrap())
        .sum();
    assert_eq!(merged["search"]["evaluations"].as_u64().unwrap(), evals);
    assert!(merged.get("shard").is_none());
}

#[test]
fn bad_sets_of_parts_are_refused_and_nothing_is_written() {
    let root = tempfile::tempdir().unwrap();
    let (parts, _) = parts(root.path(), json!({"strategy": "exhaustive"}), 3);
    // A part of another config: the same chain, random search.
    let other_root = root.path().join("other");
    std::fs::create_dir(&other_root).unwrap();
    let (other, _) = parts_of_other(&other_root);
    let damaged = root.path().join("damaged");
    std::fs::create_dir(&damaged).unwrap();
    let text = std::fs::read_to_string(parts[2].join("results.json")).unwrap();
    std::fs::write(damaged.join("results.json"), &text[..text.len() / 2]).unwrap();
    let cases: Vec<(&str, Vec<PathBuf>, String)> = vec![
        ("missing", parts[..2].to_vec(), "2/3".to_string()),
        (
            "repeated",
            vec![parts[0].clone(), parts[1].clone(), parts[1].clone()],
            parts[1].display().to_string(),
        ),
        (
            "other config",
            vec![parts[0].clone(), parts[1].clone(), other[2].clone()],
            other[2].display().to_string(),
        ),
        (
            "damaged",
            vec![parts[0].clone(), parts[1].clone(), damaged.clone()],
            damaged.display().to_string(),
        ),
    ];
    for (case, set, named) in cases {
        let out = root.path().join("merged");
        let output = merge(root.path(), &out, &set);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{case}: {stderr}");
        assert!(stderr.contains(&named), "{case}: names {named}: {stderr}");
        assert!(!out.exists(), "{case}: nothing written");
    }
}

fn parts_of_other(root: &Path) -> (Vec<PathBuf>, Value) {
    parts(
        root,
        json!({"strategy": "random", "seed": 1, "samples": 9}),
        3,
    )
}

#[test]
fn shard_auto_needs_the_environment() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("part");
    let output = quell_in(
        root.path(),
        &["study", "--shard", "auto", "--out", out.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("SLURM_ARRAY_TASK_ID"), "{stderr}");
    assert!(!out.exists());
}

/// Copies docs/examples/membrane-fe-model.json and its matrices into `dir`; returns the config.
fn membrane_in(dir: &Path) -> PathBuf {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples");
    std::fs::create_dir_all(dir.join("membrane")).unwrap();
    for m in ["M.mtx", "K.mtx", "F.mtx"] {
        std::fs::copy(
            examples.join("membrane").join(m),
            dir.join("membrane").join(m),
        )
        .unwrap();
    }
    let config = dir.join("membrane-fe-model.json");
    std::fs::copy(examples.join("membrane-fe-model.json"), &config).unwrap();
    config
}

/// Asserts that merging `set` from `cwd` is refused (status 2, nothing
/// written) with a message containing every one of `named`.
fn assert_refused(cwd: &Path, set: &[PathBuf], case: &str, named: &[&str]) {
    let out = cwd.join("refused");
    let output = merge(cwd, &out, set);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{case}: {stderr}");
    for n in named {
        assert!(stderr.contains(n), "{case}: names {n}: {stderr}");
    }
    assert!(!out.exists(), "{case}: nothing written");
}

#[test]
fn fe_model_shards_merge_from_any_folder_and_not_once_its_matrices_change() {
    let root = tempfile::tempdir().unwrap();
    let root = root.path();
    let config = membrane_in(&root.join("cfg"));
    for d in ["a", "b", "c"] {
        std::fs::create_dir(root.join(d)).unwrap();
    }
    // Shard 0 from a/ by absolute path, shard 1 from b/ by a relative one;
    // the matrix names (membrane/M.mtx, …) are relative to cfg/.
    let parts = [root.join("p0"), root.join("p1")];
    study(
        &root.join("a"),
        config.to_str().unwrap(),
        &parts[0],
        &["--shard", "0/2"],
    );
    study(
        &root.join("b"),
        "../cfg/membrane-fe-model.json",
        &parts[1],
        &["--shard", "1/2"],
    );
    let one = root.join("one");
    study(&root.join("a"), config.to_str().unwrap(), &one, &[]);
    // The merge runs in c/, where membrane/M.mtx does not exist.
    let out = root.join("merged");
    let output = merge(&root.join("c"), &out, &parts);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        read_json(&out.join("results.json")),
        read_json(&one.join("results.json"))
    );
    assert!(out.join("report.html").is_file());

    // F changed behind the same name after the shards ran: refused.
    let f = root.join("cfg/membrane/F.mtx");
    let original = std::fs::read_to_string(&f).unwrap();
    let header = "%%MatrixMarket matrix array real general\n% unit point forces, written by docs/examples/membrane/generate.py\n625 8\n0\n";
    assert!(original.starts_with(header), "F.mtx's first entry");
    let changed = original.replacen(header, &header.replace("8\n0\n", "8\n0.001\n"), 1);
    std::fs::write(&f, &changed).unwrap();
    let f_name = f.canonicalize().unwrap().display().to_string();
    assert_refused(
        &root.join("c"),
        &parts,
        "F.mtx changed",
        &["plant.fe_model.influence", &f_name, "changed"],
    );
    // A shard run on the changed F does not merge with one run on the old F.
    let p1_changed = root.join("p1-changed");
    study(
        &root.join("b"),
        "../cfg/membrane-fe-model.json",
        &p1_changed,
        &["--shard", "1/2"],
    );
    std::fs::write(&f, &original).unwrap();
    assert_refused(
        &root.join("c"),
        &[parts[0].clone(), p1_changed.clone()],
        "shards of two Fs",
        &[&p1_changed.display().to_string(), "input files"],
    );
    // F as it was: the parts merge again.
    assert!(merge(&root.join("c"), &root.join("again"), &parts)
        .status
        .success());
}

/// A change made by hand to a part's results.json.
type Edit = fn(&mut Value);

/// Rewrites a part's results.json through `edit` (on its JSON).
fn edit_part(part: &Path, to: &Path, edit: Edit) {
    let mut doc = read_json(&part.join("results.json"));
    edit(&mut doc);
    std::fs::create_dir_all(to).unwrap();
    std::fs::write(
        to.join("results.json"),
        serde_json::to_string_pretty(&doc).unwrap(),
    )
    .unwrap();
}

#[test]
fn parts_edited_by_hand_are_refused() {
    let root = tempfile::tempdir().unwrap();
    let root = root.path();
    let (parts, _) = parts(root, json!({"strategy": "exhaustive"}), 3);
    let with_last = |edited: &Path| vec![parts[0].clone(), parts[1].clone(), edited.to_path_buf()];
    // Written again unchanged (keys reordered, whitespace changed): still merges.
    let rewritten = root.join("rewritten");
    edit_part(&parts[2], &rewritten, |_| {});
    let output = merge(root, &root.join("merged"), &with_last(&rewritten));
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let cases: [(&str, Edit, &str); 4] = [
        (
            "config edited",
            |d| d["config"]["control"]["dt"] = json!(0.004),
            "config_digest",
        ),
        (
            "entry edited",
            |d| d["evaluated"][0]["cost"] = json!(1e-9),
            "results_digest",
        ),
        (
            "count edited",
            |d| d["search"]["unique_evaluations"] = json!(1),
            "results_digest",
        ),
        (
            "shard index ≥ N",
            |d| d["shard"]["index"] = json!(3),
            "shard 3 of 3 does not exist",
        ),
    ];
    for (case, edit, named) in cases {
        let edited = root.join(case.replace(' ', "-"));
        edit_part(&parts[2], &edited, edit);
        let path = edited.display().to_string();
        assert_refused(root, &with_last(&edited), case, &[&path, "damaged", named]);
    }
}

#[test]
fn greedy_cannot_be_sharded() {
    let root = tempfile::tempdir().unwrap();
    let config = root.path().join("chain.json");
    std::fs::write(&config, chain_2_of_8(json!({"strategy": "greedy"}))).unwrap();
    let out = root.path().join("part");
    let output = quell_in(
        root.path(),
        &[
            "study",
            "--quiet",
            "--config",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--shard",
            "0/2",
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("shard: "), "{stderr}");
    assert!(stderr.contains("greedy"), "{stderr}");
    assert!(!out.exists());
}
