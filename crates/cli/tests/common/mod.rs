//! Helpers shared by the `quell` binary's tests.

#![allow(dead_code, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;
use std::process::{Command, Output};

use serde_json::{json, Value};

/// Runs `quell` with `args` in the folder `cwd`.
pub fn quell_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_quell"))
        .args(args)
        .current_dir(cwd)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_ARRAY_TASK_COUNT")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .expect("quell runs")
}

/// Runs `quell`, asserting exit status 0; returns stdout.
pub fn ok(cwd: &Path, args: &[&str]) -> String {
    let output = quell_in(cwd, args);
    assert!(
        output.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// A file's JSON.
pub fn read_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// A 7-mass chain with actuators at 2 of its 8 elements (C(8, 2) = 28
/// placements), under the given `search` section.
pub fn chain_2_of_8(search: Value) -> String {
    let config = json!({
        "plant": {"chain": {
            "masses": [5, 4, 3, 2, 3, 4, 5],
            "stiffness": [1000, 800, 600, 500, 500, 600, 800, 1000],
            "damping": [0.5, 0.4, 0.3, 0.2, 0.2, 0.3, 0.4, 0.5]
        }},
        "actuators": {"candidates": [1, 2, 3, 4, 5, 6, 7, 8], "count": 2},
        "control": {"dt": 0.002, "q": 1, "r": [[0.01, 0], [0, 0.01]]},
        "simulation": {"horizon": 2.0, "initial_state":
            [0.001, 0, 0, 0, 0, 0, -0.001, 0, 0, 0, 0, 0, 0, 0]},
        "criterion": "sum_abs_displacement",
        "search": search
    });
    serde_json::to_string_pretty(&config).unwrap()
}
