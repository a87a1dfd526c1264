//! Fuzzing the config reader with proptest (a cargo-fuzz target would need
//! nightly): `Study::from_json` must never panic, whatever the text.
//!
//! Inputs:
//!
//! * arbitrary JSON values (null, booleans, integers and floats including
//!   huge, negative, fractional, −0 and subnormal ones, strings, arrays,
//!   objects whose keys are often the schema's own names);
//! * mutations of the shipped examples (`docs/examples/*.json`): replace a
//!   random node (leaf or subtree) by an arbitrary value, delete a key, add a
//!   key, up to four times;
//! * text mutations of the same: truncation, a character inserted or
//!   deleted, a number literal replaced by one JSON cannot hold (`1e999`,
//!   `NaN`, `-0`, `01`, 400 digits).
//!
//! For each: no panic (checked with `catch_unwind`); on `Ok`, the invariants
//! of `validated()` hold (see `check_valid`); on `Err`, the message is not
//! empty and the error text starts with its JSON path (`path: message`), the
//! path being `.` or naming a schema field first.
//!
//! 256 cases per strategy by default; a long session:
//! `PROPTEST_CASES=200000 cargo test --release -p quell-study --test config_fuzz`
//! (see docs/robustness.md).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::panic::{catch_unwind, AssertUnwindSafe};

use faer::Side;
use proptest::prelude::*;

use quell_study::config::SearchConfig;
use quell_study::Study;
use serde_json::{Map, Number, Value};

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        failure_persistence: None,
        // Shrinking JSON is slow and the failing text is printed anyway.
        max_shrink_iters: 256,
        ..ProptestConfig::default()
    }
}

/// The schema's names: keys and string values the fuzzer should hit often.
const NAMES: &[&str] = &[
    "plant",
    "chain",
    "second_order",
    "masses",
    "stiffness",
    "damping",
    "mass",
    "influence",
    "actuators",
    "candidates",
    "all",
    "from",
    "to",
    "count",
    "control",
    "dt",
    "q",
    "r",
    "simulation",
    "horizon",
    "initial_state",
    "criterion",
    "criteria",
    "output",
    "search",
    "strategy",
    "exhaustive",
    "random",
    "ga",
    "seed",
    "samples",
    "population",
    "generations",
    "stall_generations",
    "elite",
    "crossover_fraction",
    "function_tolerance",
    "fitness_limit",
    "mutation_initial_scale",
    "mutation_factor",
    "mutation_min_scale",
    "duplicate_retries",
    "sum_abs_displacement",
    "sum_squared_displacement",
    "quadratic_cost",
    "expected_quadratic_cost",
];

/// The top-level fields: an error path names one of them first.
const TOP: &[&str] = &[
    "sensors",
    "estimator",
    "validation",
    "rank_by",
    "uncertainty",
    "robust",
    "plant",
    "actuators",
    "control",
    "simulation",
    "criterion",
    "criteria",
    "output",
    "search",
];

fn key() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(NAMES).prop_map(str::to_owned),
        1 => "[a-z_]{0,12}",
        1 => any::<String>().prop_map(|s| s.chars().take(8).collect()),
    ]
}

fn number() -> impl Strategy<Value = Value> {
    let special = prop::sample::select(vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        2.5,
        1e-3,
        1e308,
        -1e308,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        9007199254740993.0,
        1e19,
        1e300,
    ]);
    prop_oneof![
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        (0u64..12).prop_map(Value::from),
        (-1e6f64..1e6).prop_map(Value::from),
        any::<f64>().prop_filter_map("finite", |v| Number::from_f64(v).map(Value::Number)),
        special.prop_map(Value::from),
    ]
}

fn leaf() -> impl Strategy<Value = Value> {
    prop_oneof![
        1 => Just(Value::Null),
        1 => any::<bool>().prop_map(Value::Bool),
        3 => number(),
        1 => prop::sample::select(NAMES).prop_map(Value::from),
        1 => ".{0,10}".prop_map(Value::from),
    ]
}

/// Arbitrary JSON, at most 4 levels deep.
fn value() -> impl Strategy<Value = Value> {
    leaf().prop_recursive(4, 48, 8, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..8).prop_map(Value::Array),
            prop::collection::vec((key(), inner), 0..8)
                .prop_map(|kv| Value::Object(kv.into_iter().collect::<Map<_, _>>())),
        ]
    })
}

/// The shipped examples, parsed.
fn examples() -> Vec<Value> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples");
    let mut out = vec![serde_json::from_str(quell_study::PAPER_CONFIG).unwrap()];
    if let Ok(entries) = std::fs::read_dir(&dir) {
        let mut paths: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            if p.extension().is_some_and(|e| e == "json") {
                let text = std::fs::read_to_string(&p).unwrap();
                out.push(serde_json::from_str(&text).unwrap());
            }
        }
    }
    out
}

/// JSON pointers of every node of `v` (the root is "").
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                pointers(x, format!("{at}/{i}"), out);
            }
        }
        Value::Object(map) => {
            for (k, x) in map {
                let esc = k.replace('~', "~0").replace('/', "~1");
                pointers(x, format!("{at}/{esc}"), out);
            }
        }
        _ => {}
    }
    out.push(at);
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace node #i (mod the node count) by a value.
    Replace(usize, Value),
    /// Delete a key of object node #i (the k-th, mod its size).
    Delete(usize, usize),
    /// Add (or overwrite) a key of object node #i.
    Add(usize, String, Value),
    /// Multiply number leaf #i by a factor (often keeping the config valid).
    Scale(usize, f64),
    /// Remove (`false`) or duplicate (`true`) element k of array node #i.
    Resize(usize, usize, bool),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<usize>(), value()).prop_map(|(i, v)| Mutation::Replace(i, v)),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, k)| Mutation::Delete(i, k)),
        1 => (any::<usize>(), key(), value()).prop_map(|(i, k, v)| Mutation::Add(i, k, v)),
        3 => (any::<usize>(), prop_oneof![
            Just(0.0), Just(-1.0), Just(0.5), Just(2.0), Just(1e-6), Just(1e6), Just(1e300),
            -10.0f64..10.0,
        ]).prop_map(|(i, f)| Mutation::Scale(i, f)),
        2 => (any::<usize>(), any::<usize>(), any::<bool>()).prop_map(|(i, k, d)| Mutation::Resize(i, k, d)),
    ]
}

fn apply(doc: &mut Value, m: &Mutation) {
    let mut all = Vec::new();
    pointers(doc, String::new(), &mut all);
    let nodes_where = |pred: fn(&Value) -> bool| -> Vec<String> {
        all.iter()
            .filter(|p| doc.pointer(p).is_some_and(pred))
            .cloned()
            .collect()
    };
    match m {
        Mutation::Scale(i, f) => {
            let numbers = nodes_where(Value::is_number);
            if let Some(p) = numbers.get(i % numbers.len().max(1)) {
                let node = doc.pointer_mut(p).unwrap();
                let x = node.as_f64().unwrap_or(0.0) * f;
                // Integers stay integers where the product is one (counts, locations).
                *node = if node.is_u64() && x >= 0.0 && x.fract() == 0.0 && x < 1e15 {
                    Value::from(x as u64)
                } else {
                    Value::from(x)
                };
            }
        }
        Mutation::Resize(i, k, duplicate) => {
            let arrays = nodes_where(Value::is_array);
            if let Some(p) = arrays.get(i % arrays.len().max(1)) {
                if let Some(Value::Array(items)) = doc.pointer_mut(p) {
                    if !items.is_empty() {
                        let k = k % items.len();
                        if *duplicate {
                            let x = items[k].clone();
                            items.insert(k, x);
                        } else {
                            items.remove(k);
                        }
                    }
                }
            }
        }
        Mutation::Replace(i, v) => {
            let p = &all[i % all.len()];
            if let Some(node) = doc.pointer_mut(p) {
                *node = v.clone();
            }
        }
        Mutation::Delete(i, _) | Mutation::Add(i, _, _) => {
            let objects: Vec<&String> = all
                .iter()
                .filter(|p| doc.pointer(p).is_some_and(Value::is_object))
                .collect();
            if objects.is_empty() {
                return;
            }
            let p = objects[i % objects.len()].clone();
            if let Some(Value::Object(map)) = doc.pointer_mut(&p) {
                match m {
                    Mutation::Delete(_, k) if !map.is_empty() => {
                        let key = map.keys().nth(k % map.len()).cloned().unwrap();
                        map.remove(&key);
                    }
                    Mutation::Add(_, key, v) => {
                        map.insert(key.clone(), v.clone());
                    }
                    _ => {}
                }
            }
        }
    }
}

#[derive(Debug, Clone)]
enum TextEdit {
    Truncate(usize),
    Insert(usize, char),
    Remove(usize),
    /// Replace the k-th number literal.
    Number(usize, &'static str),
}

fn text_edit() -> impl Strategy<Value = TextEdit> {
    let odd = prop::sample::select(vec![
        "1e999",
        "-1e999",
        "NaN",
        "Infinity",
        "-0",
        "01",
        "1.",
        ".5",
        "0x10",
        "+1",
        "1e-400",
        "18446744073709551616",
        "-9223372036854775809",
        "99999999999999999999999999999999999999999999999999999999999999999999999999999999\
         99999999999999999999999999999999999999999999999999999999999999999999999999999999\
         99999999999999999999999999999999999999999999999999999999999999999999999999999999\
         99999999999999999999999999999999999999999999999999999999999999999999999999999999\
         99999999999999999999999999999999999999999999999999999999999999999999999999999999",
    ]);
    prop_oneof![
        any::<usize>().prop_map(TextEdit::Truncate),
        (any::<usize>(), any::<char>()).prop_map(|(i, c)| TextEdit::Insert(i, c)),
        (
            any::<usize>(),
            prop::sample::select(vec!['{', '}', '[', ']', ',', ':', '"', '\\'])
        )
            .prop_map(|(i, c)| TextEdit::Insert(i, c)),
        any::<usize>().prop_map(TextEdit::Remove),
        (any::<usize>(), odd).prop_map(|(k, s)| TextEdit::Number(k, s)),
    ]
}

/// Byte offsets of the char boundaries of `s` (including its end).
fn boundaries(s: &str) -> Vec<usize> {
    s.char_indices().map(|(i, _)| i).chain([s.len()]).collect()
}

fn edit_text(text: &str, e: &TextEdit) -> String {
    let b = boundaries(text);
    match e {
        TextEdit::Truncate(i) => text[..b[i % b.len()]].to_owned(),
        TextEdit::Insert(i, c) => {
            let at = b[i % b.len()];
            format!("{}{c}{}", &text[..at], &text[at..])
        }
        TextEdit::Remove(i) => {
            if b.len() < 2 {
                return text.to_owned();
            }
            let k = i % (b.len() - 1);
            format!("{}{}", &text[..b[k]], &text[b[k + 1]..])
        }
        TextEdit::Number(k, lit) => {
            // Number literals: maximal runs of [-0-9.eE+] starting with - or a digit.
            let bytes = text.as_bytes();
            let mut spans = Vec::new();
            let mut i = 0;
            while i < bytes.len() {
                if bytes[i] == b'-' || bytes[i].is_ascii_digit() {
                    let start = i;
                    while i < bytes.len() && b"-+.eE0123456789".contains(&bytes[i]) {
                        i += 1;
                    }
                    spans.push((start, i));
                } else {
                    i += 1;
                }
            }
            if spans.is_empty() {
                return text.to_owned();
            }
            let (s, t) = spans[k % spans.len()];
            format!("{}{lit}{}", &text[..s], &text[t..])
        }
    }
}

/// The invariants a validated study satisfies.
fn check_valid(study: &Study, text: &str) {
    let cfg = study.config();
    let v = study.validated();
    let sys = &v.model.system;
    let (n, states, locations) = (sys.dof(), sys.states(), sys.locations());
    assert!(n >= 1 && states == 2 * n && locations >= 1, "{text}");
    // M, C, K symmetric and finite, M positive definite.
    for m in [sys.mass(), sys.damping(), sys.stiffness()] {
        assert_eq!((m.nrows(), m.ncols()), (n, n), "{text}");
        assert!(quell_linalg::is_finite(m), "{text}");
        assert!(quell_linalg::asymmetry(m) <= 1e-12, "{text}");
    }
    assert!(sys.mass().llt(Side::Lower).is_ok(), "M not PD: {text}");
    // Candidates (resolved from a list, a range or "all") distinct, in
    // range; 1 ≤ count ≤ candidates.
    let acts = &cfg.actuators;
    let candidates = &v.candidates;
    assert!(!candidates.is_empty(), "{text}");
    if acts.candidates == quell_study::config::Candidates::All {
        assert_eq!(*candidates, (1..=locations).collect::<Vec<_>>(), "{text}");
    }
    for (i, &c) in candidates.iter().enumerate() {
        assert!(c >= 1 && c <= locations, "candidate {c}: {text}");
        assert!(!candidates[..i].contains(&c), "repeated {c}: {text}");
        // Every candidate gives a finite state space.
        let ss = sys.state_space(&[c]).unwrap();
        assert!(
            quell_linalg::is_finite(ss.a.as_ref()) && quell_linalg::is_finite(ss.b.as_ref()),
            "non-finite state space at location {c}: {text}"
        );
    }
    assert!(acts.count >= 1 && acts.count <= candidates.len(), "{text}");
    // Q symmetric PSD (2n × 2n), R symmetric PD (count × count), finite.
    let (q, r) = (v.q.as_ref(), v.r.as_ref());
    assert_eq!((q.nrows(), q.ncols()), (states, states), "{text}");
    assert_eq!((r.nrows(), r.ncols()), (acts.count, acts.count), "{text}");
    assert!(
        quell_linalg::is_finite(q) && quell_linalg::is_finite(r),
        "{text}"
    );
    quell_lqr::check_weight("Q", q, false).unwrap();
    quell_lqr::check_weight("R", r, true).unwrap();
    // Sampling.
    let (dt, horizon) = (cfg.control.dt, cfg.simulation.horizon);
    assert!(dt.is_finite() && dt > 0.0, "{text}");
    assert!(horizon.is_finite() && horizon >= dt, "{text}");
    assert!(v.samples >= 1 && v.samples as f64 <= 1e9, "{text}");
    assert_eq!(v.samples, (horizon / dt).round() as usize, "{text}");
    assert_eq!(study.samples(), v.samples);
    let x0 = &v.initial_state;
    assert_eq!(x0.len(), states, "{text}");
    assert!(x0.iter().all(|x| x.is_finite()), "{text}");
    assert!(
        quell_criterion::BUILT_IN.contains(&cfg.criterion.as_str()),
        "{text}"
    );
    match &cfg.search.strategy {
        SearchConfig::Exhaustive(_) | SearchConfig::Greedy(_) | SearchConfig::BranchAndBound(_) => {
        }
        SearchConfig::Random(p) => p.validate().unwrap(),
        SearchConfig::Ga(p) => p.validate().unwrap(),
    }
}

fn check_error(e: &quell_study::ConfigError, text: &str) {
    assert!(!e.message.trim().is_empty(), "empty message for {text}");
    assert!(!e.path.is_empty(), "empty path for {text}");
    let shown = e.to_string();
    assert!(
        shown.starts_with(&format!("{}: ", e.path)),
        "`{shown}` does not start with its path, for {text}"
    );
    // `.` (the whole document), a path whose first segment is a schema field
    // or an unknown field named by the error itself, or `[i]…`: serde reads a
    // struct from an array too (fields by position), so a top-level array
    // has index paths.
    let first = e.path.split(['.', '[']).next().unwrap_or("");
    assert!(
        e.path == "."
            || TOP.contains(&first)
            || e.path.starts_with('[')
            || e.message.contains("unknown field"),
        "path `{}` does not name a field (message `{}`), for {text}",
        e.path,
        e.message
    );
}

/// from_json must not panic; returns a description of the outcome.
fn exercise(text: &str) -> Result<(), String> {
    let outcome = catch_unwind(AssertUnwindSafe(|| Study::from_json(text)));
    match outcome {
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_default();
            Err(format!("Study::from_json panicked ({msg}) on:\n{text}"))
        }
        Ok(Ok(study)) => {
            let r = catch_unwind(AssertUnwindSafe(|| check_valid(&study, text)));
            r.map_err(|_| format!("invariant violated for:\n{text}"))
        }
        Ok(Err(e)) => {
            let r = catch_unwind(AssertUnwindSafe(|| check_error(&e, text)));
            r.map_err(|_| format!("bad error {e:?} for:\n{text}"))
        }
    }
}

fn fuzz<S: Strategy>(name: &str, strategy: S, to_text: impl Fn(S::Value) -> String)
where
    S::Value: std::fmt::Debug,
{
    // A fixed seed: CI runs the same cases every time.
    let mut runner = proptest::test_runner::TestRunner::new_with_rng(
        config(),
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    );
    let (ok, err) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let result = runner.run(&strategy, |v| {
        let text = to_text(v);
        let valid = Study::from_json(&text).is_ok();
        match exercise(&text) {
            Ok(()) => {
                if valid {
                    ok.set(ok.get() + 1);
                } else {
                    err.set(err.get() + 1);
                }
                Ok(())
            }
            Err(msg) => Err(TestCaseError::fail(msg)),
        }
    });
    eprintln!("{name}: {} valid, {} rejected", ok.get(), err.get());
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

#[test]
fn arbitrary_json_never_panics() {
    fuzz("arbitrary JSON", value(), |v| v.to_string());
}

/// Arbitrary values under the real top-level keys (the reader gets past the
/// first level more often).
#[test]
fn arbitrary_sections_never_panic() {
    let sections = (
        value(),
        value(),
        value(),
        value(),
        value(),
        value(),
        any::<u8>(),
    );
    fuzz(
        "arbitrary sections",
        sections,
        |(p, a, c, s, cr, se, drop)| {
            let mut map = Map::new();
            for (i, (k, v)) in TOP.iter().zip([p, a, c, s, cr, se]).enumerate() {
                if drop as usize % 8 != i {
                    map.insert((*k).to_owned(), v);
                }
            }
            Value::Object(map).to_string()
        },
    );
}

#[test]
fn mutated_examples_never_panic() {
    let docs = examples();
    fuzz(
        "mutated examples",
        (any::<usize>(), prop::collection::vec(mutation(), 1..=4)),
        |(which, muts)| {
            let mut doc = docs[which % docs.len()].clone();
            for m in &muts {
                apply(&mut doc, m);
            }
            doc.to_string()
        },
    );
}

#[test]
fn text_mutations_never_panic() {
    let docs: Vec<String> = examples()
        .iter()
        .map(|d| serde_json::to_string_pretty(d).unwrap())
        .collect();
    fuzz(
        "text mutations",
        (any::<usize>(), prop::collection::vec(text_edit(), 1..=3)),
        |(which, edits)| {
            let mut text = docs[which % docs.len()].clone();
            for e in &edits {
                text = edit_text(&text, e);
            }
            text
        },
    );
}

/// Hand-picked inputs near the edges of the rules.
#[test]
fn edge_cases_never_panic() {
    let paper: Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    let mut cases: Vec<String> = vec![
        String::new(),
        " ".into(),
        "null".into(),
        "[]".into(),
        "{}".into(),
        "\u{feff}{}".into(),
        "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[".into(),
        format!("{}{}", "[".repeat(10_000), "]".repeat(10_000)),
    ];
    let edits: Vec<(&str, Value)> = vec![
        ("/plant/chain/masses", serde_json::json!([])),
        ("/plant/chain/masses", serde_json::json!([5e-324, 1.0])),
        ("/plant/chain/masses", serde_json::json!([1e-300, 1e-300])),
        (
            "/plant/chain/stiffness",
            serde_json::json!([1e308, 1e308, 1e308]),
        ),
        (
            "/plant/chain/damping",
            serde_json::json!([1e308, 1e308, 1e308]),
        ),
        ("/control/q", serde_json::json!(1e308)),
        ("/control/q", serde_json::json!(-0.0)),
        ("/control/q", serde_json::json!(0)),
        ("/control/r", serde_json::json!(5e-324)),
        ("/control/r", serde_json::json!(1e308)),
        ("/control/dt", serde_json::json!(5e-324)),
        ("/control/dt", serde_json::json!(1e308)),
        ("/simulation/horizon", serde_json::json!(1e300)),
        ("/simulation/horizon", serde_json::json!(1e6)),
        ("/actuators/count", serde_json::json!(0)),
        ("/actuators/count", serde_json::json!(u64::MAX)),
        ("/actuators/candidates", serde_json::json!([u64::MAX])),
        ("/actuators/candidates", serde_json::json!([0])),
        ("/actuators/candidates", serde_json::json!("all")),
        ("/actuators/candidates", serde_json::json!("al")),
        (
            "/actuators/candidates",
            serde_json::json!({"from": 1, "to": u64::MAX}),
        ),
        (
            "/actuators/candidates",
            serde_json::json!({"from": u64::MAX, "to": 1}),
        ),
        (
            "/actuators/candidates",
            serde_json::json!([1, {"from": 1, "to": 2}]),
        ),
        (
            "/actuators/candidates",
            serde_json::json!([{"from": 2, "to": 3}, 1]),
        ),
        (
            "/search",
            serde_json::json!({"strategy": "ga", "population": u64::MAX}),
        ),
        (
            "/search",
            serde_json::json!({"strategy": "ga", "elite": u64::MAX}),
        ),
        (
            "/search",
            serde_json::json!({"strategy": "ga", "mutation_factor": 1e308}),
        ),
        (
            "/search",
            serde_json::json!({"strategy": "ga", "fitness_limit": -1e308}),
        ),
        (
            "/search",
            serde_json::json!({"strategy": "random", "samples": u64::MAX}),
        ),
        (
            "/search",
            serde_json::json!({"strategy": "random", "samples": 0}),
        ),
        (
            "/search",
            serde_json::json!({"strategy": "random", "samples": 1, "seed": -1}),
        ),
        ("/search", serde_json::json!({"strategy": 7})),
        ("/search", serde_json::json!([])),
        (
            "/plant",
            serde_json::json!({"second_order": {"mass": [], "damping": [], "stiffness": [], "influence": []}}),
        ),
        (
            "/plant",
            serde_json::json!({"second_order": {"mass": [[1.0]], "damping": [[0.0]], "stiffness": [[1.0]], "influence": [[]]}}),
        ),
        (
            "/plant",
            serde_json::json!({"second_order": {"mass": [[1e-320]], "damping": [[0.0]], "stiffness": [[1.0]], "influence": [[1.0]]}}),
        ),
        (
            "/plant",
            serde_json::json!({"second_order": {"mass": [[1e308, 1e308], [1e308, 1e308]], "damping": [[0.0, 0.0], [0.0, 0.0]], "stiffness": [[1.0, 0.0], [0.0, 1.0]], "influence": [[1.0], [0.0]]}}),
        ),
        (
            "/plant",
            serde_json::json!({"chain": {"masses": [1.0], "stiffness": [1.0, 1.0], "damping": [0.0, 0.0]}, "second_order": {}}),
        ),
    ];
    for (pointer, v) in edits {
        let mut doc = paper.clone();
        *doc.pointer_mut(pointer).unwrap() = v;
        cases.push(doc.to_string());
    }
    for text in &cases {
        if let Err(msg) = exercise(text) {
            panic!("{msg}");
        }
    }
}

/// A config that validates must also run without panicking. A GA population
/// of 2⁶⁴ − 1 once passed `validate` (only ≥ 2 was required) and the first
/// generation asked `Vec` for 2⁶⁴ − 1 placements; populations are now capped.
#[test]
fn huge_population_is_rejected_or_runs() {
    let mut doc: Value = serde_json::from_str(quell_study::PAPER_CONFIG).unwrap();
    doc["search"] = serde_json::json!({"strategy": "ga", "population": u64::MAX, "elite": 2});
    let text = doc.to_string();
    let Ok(study) = Study::from_json(&text) else {
        return; // rejected at validation: fine
    };
    let run = catch_unwind(AssertUnwindSafe(|| study.run(None).map(|_| ())));
    assert!(run.is_ok(), "Study::run panicked on {text}");
}
