//! A search strategy written outside quell — simulated annealing over
//! 1-swap moves — run through `Study::run_with` on a 3-of-10 chain study.
//!
//! `cargo run --release --example custom_strategy`

use quell::search::{Ask, Iteration, Placement, SearchSpace, Strategy, Termination, Told};
use quell::study::Study;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Simulated annealing: one 1-swap neighbour per step, accepted with
/// probability exp(−Δ/T), T cooling geometrically.
pub struct Annealing {
    rng: ChaCha8Rng,
    temperature: f64,
    steps_left: usize,
    current: Option<(Placement, f64)>,
    best: f64,
    step: usize,
}

impl Annealing {
    /// `steps` proposals from a seeded start; T starts at 1 (relative to J) and ends at 1e-3.
    pub fn new(seed: u64, steps: usize) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            temperature: 1.0,
            steps_left: steps,
            current: None,
            best: f64::INFINITY,
            step: 0,
        }
    }
}

impl Strategy for Annealing {
    fn name(&self) -> &str {
        "simulated_annealing"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        if self.steps_left == 0 {
            return Ask::Stop(Termination::Custom("cooled".into()));
        }
        self.steps_left -= 1;
        let proposal = match &self.current {
            None => space.random(&mut self.rng),
            Some((p, _)) => {
                let moves = space.neighbours(p);
                moves[self.rng.random_range(0..moves.len())].clone()
            }
        };
        Ask::Evaluate(vec![proposal])
    }

    fn tell(&mut self, results: &[Told<'_>]) {
        let Some(told) = results.first() else { return };
        let cost = told.value();
        let accept = match &self.current {
            None => true,
            Some((_, now)) => {
                let scale = now.abs().max(f64::MIN_POSITIVE);
                let delta = (cost - now) / scale;
                delta <= 0.0 || self.rng.random::<f64>() < (-delta / self.temperature).exp()
            }
        };
        if accept && cost.is_finite() {
            self.current = Some((told.placement.clone(), cost));
        }
        self.best = self.best.min(cost);
        self.temperature *= 0.95;
        self.step += 1;
    }

    fn iteration(&self) -> Option<Iteration> {
        let now = self.current.as_ref().map_or(f64::NAN, |c| c.1);
        Some(Iteration {
            iteration: self.step - 1,
            best: self.best,
            mean: now,
            infeasible: 0,
        })
    }
}

/// A 10-mass chain, 3 actuators among its 11 elements (165 placements).
pub const CONFIG: &str = r#"{
  "plant": {"chain": {"masses": [1, 2, 1, 2, 1, 2, 1, 2, 1, 2],
    "stiffness": [900, 500, 700, 500, 900, 500, 700, 500, 900, 500, 700],
    "damping": [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]}},
  "actuators": {"candidates": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11], "count": 3},
  "control": {"dt": 0.002, "q": 1.0, "r": 0.01},
  "simulation": {"horizon": 4.0, "initial_state": {"mode": 1, "peak_displacement": 0.001}},
  "criterion": "sum_abs_displacement",
  "search": {"strategy": "exhaustive", "max_evaluations": 60}
}"#;

/// Writes results.json (the CLI's schema) into the folder given as the first argument.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let study = Study::from_json(CONFIG)?;
    let results = study.run_with(&mut Annealing::new(7, 200), None)?;
    std::fs::write(dir.join("results.json"), results.to_json()?)?;
    let best = results.best.as_ref().ok_or("no feasible placement")?;
    println!(
        "{}: best {:?}, J = {:.6}, {} placements, stopped: {}",
        results.search.strategy,
        best.locations,
        best.cost,
        results.search.unique_evaluations,
        results.search.termination
    );
    Ok(())
}
