//! The plug-in contract, from a crate outside quell's workspace: a criterion
//! and a search strategy that quell does not ship, run through
//! `quell::study::Study`, their results.json written and read back.
//!
//! `cargo run --manifest-path tests/outside-crate/Cargo.toml [-- DIR]`
//! (DIR gets results.json; default: a temporary folder, removed after).

use std::error::Error;
use std::path::PathBuf;

use quell::criterion::{Criterion, Design};
use quell::search::{Ask, Placement, SearchSpace, Strategy, Termination, Told};
use quell::study::StudyResults;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// ‖K‖²_F, the squared size of the LQR gain: the placement that needs the
/// least feedback to meet the weights. (quell ships no such criterion.)
struct MyCriterion;

impl Criterion for MyCriterion {
    fn name(&self) -> &str {
        "squared_gain_norm"
    }

    fn evaluate(&self, d: &Design<'_>) -> quell::criterion::Result<f64> {
        let k = d.gain;
        Ok((0..k.nrows())
            .flat_map(|i| (0..k.ncols()).map(move |j| k[(i, j)] * k[(i, j)]))
            .sum())
    }
}

/// Steepest descent over 1-swap moves from seeded random starts: ask for
/// every neighbour of the current placement, move to the best while it
/// improves, restart at a local optimum; stop after `DESCENTS` descents.
struct MyStrategy {
    rng: ChaCha8Rng,
    descents_left: usize,
    /// Where the descent is, and its cost; `None` between descents.
    at: Option<(Placement, f64)>,
}

const DESCENTS: usize = 2;

impl MyStrategy {
    fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            descents_left: DESCENTS,
            at: None,
        }
    }
}

impl Strategy for MyStrategy {
    fn name(&self) -> &str {
        "steepest_descent"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        match &self.at {
            Some((p, _)) => Ask::Evaluate(space.neighbours(p)),
            None if self.descents_left == 0 => Ask::Stop(Termination::Custom("descents".into())),
            None => {
                self.descents_left -= 1;
                Ask::Evaluate(vec![space.random(&mut self.rng)])
            }
        }
    }

    fn tell(&mut self, results: &[Told<'_>]) {
        let best = results
            .iter()
            .min_by(|a, b| a.value().total_cmp(&b.value()));
        // A start, or a better neighbour: move there. A local optimum (or
        // no neighbours): `None`, and the next ask restarts.
        self.at = best
            .filter(|t| self.at.as_ref().is_none_or(|(_, now)| t.value() < *now))
            .map(|t| (t.placement.clone(), t.value()));
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let (dir, temporary) = match std::env::args_os().nth(1) {
        Some(d) => (PathBuf::from(d), false),
        None => {
            let name = format!("quell-outside-crate-{}", std::process::id());
            (std::env::temp_dir().join(name), true)
        }
    };
    std::fs::create_dir_all(&dir)?;
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/study.json"))?;

    // The contract (docs/architecture.md, "Plug-ins"):
    let study = quell::study::Study::from_json(&text)? // the JSON's criterion is replaced:
        .with_criterion(Box::new(MyCriterion)); // any impl quell::criterion::Criterion
    let results = study.run_with(&mut MyStrategy::new(7), None)?; // any impl Strategy
    std::fs::write(dir.join("results.json"), results.to_json()?)?; // the CLI's schema

    // results.json reads back as the results and names the plug-ins; the
    // best is the optimum that the config's exhaustive search finds with
    // the same criterion.
    let back: StudyResults =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json"))?)?;
    let exhaustive = study.run(None)?;
    assert_eq!(back, results);
    assert_eq!(back.criterion, "squared_gain_norm");
    // J is MyCriterion's: ‖K‖² of the gain results.json lists.
    for e in &back.evaluated {
        let k = e.gain.as_ref().ok_or("no gain in results.json")?;
        let norm: f64 = k.iter().flatten().map(|g| g * g).sum();
        let j = e.cost.ok_or("an infeasible placement")?;
        assert!(
            (j - norm).abs() <= 1e-12 * norm,
            "{:?}: {j} vs {norm}",
            e.locations
        );
    }
    assert_eq!(back.search.strategy, "steepest_descent");
    assert_eq!(back.search.termination, "descents");
    assert_eq!(back.search.seed, None, "the strategy owns its RNG");
    assert_eq!(exhaustive.search.strategy, "exhaustive");
    assert_eq!(exhaustive.evaluated.len(), 55, "C(11, 2)");
    let optimum = exhaustive.best.as_ref().ok_or("no feasible placement")?;
    assert_eq!(back.best.as_ref(), Some(optimum), "MyStrategy's best");
    // Each placement it asked for was designed once (repeats from the memo).
    let tried = back.search.unique_evaluations;
    assert!(tried <= 55 && tried <= back.search.evaluations, "{tried}");

    println!(
        "outside crate: {} + {}: best {:?}, J = {:.6e} (= exhaustive's), {tried} of 55 placements \
         designed, stopped: {}",
        back.search.strategy,
        back.criterion,
        optimum.locations,
        optimum.cost,
        back.search.termination
    );
    if temporary {
        std::fs::remove_dir_all(&dir)?;
    }
    Ok(())
}
