//! The property-test harness every quell crate's tests share.
//!
//! * [`config`]: `cases` cases (or `PROPTEST_CASES` from the environment), no
//!   failure persistence files.
//! * [`runner`]: a runner with a fixed seed, so CI runs the same cases every time.
//! * [`run`]: runs a property whose value is its error in units of its
//!   tolerance (≤ 1 passes), with shrinking, and prints the worst ratio.
#![allow(clippy::panic)]

use std::cell::Cell;

use proptest::prelude::ProptestConfig;
use proptest::prop_assert;
use proptest::strategy::Strategy;
use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};

/// `default` cases, or `PROPTEST_CASES` when set; no persistence files.
pub fn config(default: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A runner of [`config`]`(default)` with a fixed ChaCha seed.
pub fn runner(default: u32) -> TestRunner {
    TestRunner::new_with_rng(
        config(default),
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    )
}

/// Runs `property` on `cases` values of `strategy`; it returns the error in
/// units of its tolerance (≤ 1 passes). Panics with the shrunk failure; prints
/// the worst ratio seen.
pub fn run<S: Strategy>(name: &str, cases: u32, strategy: S, property: impl Fn(S::Value) -> f64)
where
    S::Value: std::fmt::Debug,
{
    let worst = Cell::new(0.0f64);
    let result = runner(cases).run(&strategy, |v| {
        let ratio = property(v);
        worst.set(worst.get().max(ratio));
        prop_assert!(ratio <= 1.0, "error / tolerance = {ratio:e}");
        Ok(())
    });
    eprintln!("{name}: worst error / tolerance = {:.3e}", worst.get());
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}
