//! A search strategy written outside quell — simulated annealing over
//! 1-swap moves — run through `Study::run_with` on a 3-of-10 chain study.
//!
//! `cargo run --release --example custom_strategy [-- DIR]` writes DIR/results.json.

use quell::search::{Ask, Placement, SearchSpace, Strategy, Termination, Told};
use quell::study::Study;
use rand::{seq::IndexedRandom, Rng, SeedableRng};

/// Simulated annealing: one random neighbour per step, a worse one accepted
/// with probability exp(−Δ/T) (Δ relative to the current J); T falls from 1
/// by 5 % a step, and the walk stops below 10⁻³ (135 steps).
pub struct Annealing {
    rng: rand_chacha::ChaCha8Rng,
    temperature: f64,
    /// Where the walk is, and its J.
    current: Option<(Placement, f64)>,
}

impl Annealing {
    /// A walk from a random placement, drawn with `seed` like every move.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: SeedableRng::seed_from_u64(seed),
            temperature: 1.0,
            current: None,
        }
    }
}

impl Strategy for Annealing {
    fn name(&self) -> &str {
        "simulated_annealing"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        if self.temperature < 1e-3 {
            return Ask::Stop(Termination::Custom("cooled".into()));
        }
        let moves = self
            .current
            .as_ref()
            .map_or(vec![], |(p, _)| space.neighbours(p));
        let next = moves.choose(&mut self.rng).cloned();
        Ask::Evaluate(vec![next.unwrap_or_else(|| space.random(&mut self.rng))])
    }

    fn tell(&mut self, told: &[Told<'_>]) {
        let Some(t) = told.first() else { return };
        let cost = t.value();
        let accept = self.current.as_ref().is_none_or(|(_, now)| {
            let delta = (cost - now) / now.abs().max(f64::MIN_POSITIVE);
            self.rng.random::<f64>() < (-delta / self.temperature).exp()
        });
        if accept && cost.is_finite() {
            self.current = Some((t.placement.clone(), cost));
        }
        self.temperature *= 0.95;
    }
}

/// A 10-mass chain, 3 actuators among its 11 elements (165 placements).
pub const CONFIG: &str = include_str!("custom_strategy.json");

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let results = Study::from_json(CONFIG)?.run_with(&mut Annealing::new(7), None)?;
    std::fs::write(dir.join("results.json"), results.to_json()?)?;
    let best = results.best.as_ref().ok_or("no feasible placement")?;
    let s = &results.search;
    println!(
        "{}: best {:?}, J = {:.6}, {} placements, stopped: {}",
        s.strategy, best.locations, best.cost, s.unique_evaluations, s.termination
    );
    Ok(())
}
