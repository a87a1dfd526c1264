//! The plug-in contract, from outside quell's crates: a strategy
//! (examples/custom_strategy.rs, simulated annealing) and a criterion written
//! against the public API run through `Study`, with results.json in the
//! CLI's schema naming them.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[allow(dead_code, missing_docs)]
#[path = "../examples/custom_strategy.rs"]
mod custom_strategy;

use custom_strategy::{Annealing, CONFIG};
use quell::criterion::{Criterion, Design};
use quell::search::{
    Ask, Iteration, Observer, Placement, Progress, SearchSpace, Strategy, Termination, Told,
};
use quell::study::{Study, StudyResults};

/// The largest |displacement| over the transient: a criterion quell does not ship.
struct PeakDisplacement;

impl Criterion for PeakDisplacement {
    fn name(&self) -> &'static str {
        "peak_displacement"
    }
    fn evaluate(&self, d: &Design<'_>) -> quell::criterion::Result<f64> {
        let c = d.displacements;
        let peak = std::cell::Cell::new(0.0f64);
        quell::sim::fold(d.closed_loop, d.initial_state, d.samples, |x| {
            for i in 0..c.nrows() {
                let y: f64 = (0..c.ncols()).map(|j| c[(i, j)] * x[j]).sum();
                peak.set(peak.get().max(y.abs()));
            }
            0.0
        })?;
        Ok(peak.get())
    }
}

#[test]
fn annealing_runs_through_the_study_and_writes_the_cli_schema() {
    let study = Study::from_json(CONFIG).unwrap();
    let results = study.run_with(&mut Annealing::new(7), None).unwrap();
    assert_eq!(results.search.strategy, "simulated_annealing");
    assert!(
        ["cooled", "max_evaluations"].contains(&results.search.termination.as_str()),
        "{}",
        results.search.termination
    );
    // The config's budget holds for a plug-in strategy too.
    assert!(results.search.unique_evaluations <= 60);
    assert_eq!(results.search.seed, None);
    let best = results.best.as_ref().unwrap();
    let min = results
        .evaluated
        .iter()
        .filter_map(|e| e.cost)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(best.cost, min);
    // No better than the true optimum, which exhaustive search finds.
    let mut all: serde_json::Value = serde_json::from_str(CONFIG).unwrap();
    all["search"] = serde_json::json!({"strategy": "exhaustive"});
    let exhaustive = Study::from_json(&all.to_string())
        .unwrap()
        .run(None)
        .unwrap();
    assert_eq!(exhaustive.evaluated.len(), 165);
    assert!(best.cost >= exhaustive.best.unwrap().cost);
    // results.json reads back as the same results.
    let text = results.to_json().unwrap();
    let back: StudyResults = serde_json::from_str(&text).unwrap();
    assert_eq!(back, results);
}

#[test]
fn a_criterion_from_outside_ranks_the_placements() {
    let study = Study::from_json(quell::study::PAPER_CONFIG)
        .unwrap()
        .with_criterion(Box::new(PeakDisplacement));
    let results = study.run(None).unwrap();
    assert_eq!(results.criterion, "peak_displacement");
    // x(0) = 1 mm on mass 1: the peak is at least that, at k = 0.
    for e in &results.evaluated {
        assert!(e.cost.unwrap() >= 1e-3 - 1e-15, "{:?}", e.cost);
    }
}

/// Asks for one placement forever: only the executor's budget stops it.
struct Forever;

impl Strategy for Forever {
    fn name(&self) -> &str {
        "forever"
    }
    fn ask(&mut self, space: &SearchSpace) -> Ask {
        Ask::Evaluate(vec![space.first()])
    }
    fn tell(&mut self, _: &[Told<'_>]) {}
}

#[test]
fn budgets_stop_any_strategy_with_their_own_termination() {
    let mut doc: serde_json::Value = serde_json::from_str(CONFIG).unwrap();
    doc["search"] = serde_json::json!({"strategy": "exhaustive", "max_evaluations": 7});
    let study = Study::from_json(&doc.to_string()).unwrap();
    let r = study.run(None).unwrap();
    assert_eq!(r.search.termination, "max_evaluations");
    assert_eq!(r.evaluated.len(), 7);
    // An unreachable target: the time limit ends a strategy that never stops.
    doc["search"] =
        serde_json::json!({"strategy": "exhaustive", "time_limit_s": 0.05, "target_cost": -1.0});
    let study = Study::from_json(&doc.to_string()).unwrap();
    let r = study.run_with(&mut Forever, None).unwrap();
    assert_eq!(r.search.termination, Termination::TimeLimit.as_str());
    assert_eq!(r.evaluated.len(), 1);
    // A reachable target stops at once.
    doc["search"] = serde_json::json!({"strategy": "random", "samples": 100, "target_cost": 1e9});
    let r = Study::from_json(&doc.to_string())
        .unwrap()
        .run(None)
        .unwrap();
    assert_eq!(r.search.termination, "target_cost");
    // Budget fields are checked and written back into results.json's config.
    doc["search"] = serde_json::json!({"strategy": "ga", "max_evaluations": 0});
    let e = Study::from_json(&doc.to_string()).err().unwrap();
    assert_eq!(e.path, "search.max_evaluations");
    doc["search"] = serde_json::json!({"strategy": "ga", "time_limit_s": -1});
    let e = Study::from_json(&doc.to_string()).err().unwrap();
    assert_eq!(e.path, "search.time_limit_s");
    doc["search"] = serde_json::json!({"strategy": "ga", "max_evaluations": 5, "seed": 3});
    let r = Study::from_json(&doc.to_string())
        .unwrap()
        .run(None)
        .unwrap();
    let again = serde_json::to_value(&r.config).unwrap();
    assert_eq!(again["search"]["max_evaluations"], 5);
    assert_eq!(again["search"]["seed"], 3);
}

/// Every placement in enumeration order, `BATCH` at a time, each batch
/// reported as an iteration.
struct Sweep {
    next: Vec<Placement>,
    told: Vec<f64>,
    best: f64,
    batches: usize,
}

const BATCH: usize = 10;

impl Strategy for Sweep {
    fn name(&self) -> &str {
        "sweep"
    }
    fn ask(&mut self, _: &SearchSpace) -> Ask {
        if self.next.is_empty() {
            return Ask::Stop(Termination::Exhausted);
        }
        let rest = self.next.split_off(self.next.len().min(BATCH));
        Ask::Evaluate(std::mem::replace(&mut self.next, rest))
    }
    fn tell(&mut self, results: &[Told<'_>]) {
        self.told = results.iter().map(Told::value).collect();
        self.best = self.told.iter().copied().fold(self.best, f64::min);
        self.batches += 1;
    }
    fn iteration(&self) -> Option<Iteration> {
        let feasible: Vec<f64> = self
            .told
            .iter()
            .copied()
            .filter(|c| c.is_finite())
            .collect();
        Some(Iteration {
            iteration: self.batches - 1,
            best: self.best,
            mean: feasible.iter().sum::<f64>() / feasible.len() as f64,
            infeasible: self.told.len() - feasible.len(),
        })
    }
}

/// Counts what the executor forwards.
#[derive(Default)]
struct Count {
    iterations: Vec<Iteration>,
    batches: usize,
}

impl Observer for Count {
    fn observe(&mut self, _: &Progress<'_>) {
        self.batches += 1;
    }
    fn iteration(&mut self, iteration: &Iteration) {
        self.iterations.push(*iteration);
    }
}

#[test]
fn a_plug_in_strategys_iterations_reach_the_observer_and_the_history() {
    let mut doc: serde_json::Value = serde_json::from_str(CONFIG).unwrap();
    doc["search"] = serde_json::json!({"strategy": "exhaustive"});
    let study = Study::from_json(&doc.to_string()).unwrap();
    let mut sweep = Sweep {
        next: study.space().combinations().collect(),
        told: vec![],
        best: f64::INFINITY,
        batches: 0,
    };
    let mut seen = Count::default();
    let r = study.run_with(&mut sweep, Some(&mut seen)).unwrap();
    assert_eq!(r.search.strategy, "sweep");
    assert_eq!(r.search.termination, "exhausted");
    // C(11, 3) = 165 placements, 10 a batch: 17 batches, each an iteration.
    assert_eq!(r.evaluated.len(), 165);
    assert_eq!(seen.batches, 17);
    assert_eq!(seen.iterations.len(), 17);
    assert_eq!(r.search.history.len(), 17);
    for (i, (h, it)) in r.search.history.iter().zip(&seen.iterations).enumerate() {
        assert_eq!((h.generation, it.iteration), (i, i));
        assert_eq!(h.best, Some(it.best));
        assert_eq!(h.infeasible, it.infeasible);
    }
    // The last iteration's best is the study's best, = exhaustive search's.
    let exhaustive = study.run(None).unwrap().best.unwrap();
    assert_eq!(seen.iterations[16].best, exhaustive.cost);
    assert_eq!(r.best.unwrap(), exhaustive);
}
