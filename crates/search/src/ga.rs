//! A binary-coded genetic algorithm after MATLAB's `ga`, the paper's search.
//!
//! **Coding.** A placement of k locations out of n is a genome of k genes of
//! b = ⌈log₂ n⌉ bits (at least 1); gene j holds the j-th smallest candidate
//! index in binary. For the paper, n = 3 and b = 2, so code 3 maps to no
//! candidate.
//!
//! **Repair.** After crossover and mutation every child is repaired into a
//! valid placement, and the repaired genome is written back (Lamarckian
//! repair): a gene whose code is ≥ n, or that repeats an earlier gene, is
//! replaced by a uniformly drawn unused candidate; the genes are then sorted
//! so that one placement has one genome. Repair rather than a penalty: a
//! penalised child spends an evaluation to learn nothing, and with the
//! executor's memo a repaired child that lands on a known placement costs
//! nothing.
//!
//! **Generation.** As in MATLAB: the `elite` best individuals survive; of the
//! remaining `population − elite` children, round(`crossover_fraction` ·
//! (population − elite)) come from scattered crossover (each bit from either
//! parent with probability ½) and the rest from mutation. Parents are picked
//! by stochastic universal sampling on rank scaling (expectation ∝ 1/√rank),
//! MATLAB's defaults.
//!
//! **Adaptive mutation** — what "adaptive feasible" means here. MATLAB's
//! `mutationadaptfeasible` moves along random directions with a step scale
//! that grows (×4, at most 1) after a generation that improved the best and
//! shrinks (÷4) after one that did not, and keeps children feasible. On bits
//! the scale s sets the per-bit flip probability s/2: s = 1 re-draws the
//! genome at random (global), a small s flips about one bit (a neighbouring
//! placement). At least one bit always flips, so a mutant differs from its
//! parent; repair keeps it feasible. `mutation_factor` and
//! `mutation_min_scale` set the ×/÷ factor and the floor.
//!
//! **Duplicates.** With `duplicate_retries` > 0, a child equal to a current
//! individual or to an earlier sibling is mutated again, up to that many
//! times. The default 0 is MATLAB's behaviour.
//!
//! **Termination**, checked after each generation, in this order: the best
//! cost ≤ `fitness_limit`; `generations` reached; the best improved by no more
//! than `function_tolerance` · max(1, |best|) over the last
//! `stall_generations` generations.

use std::collections::HashSet;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Ask, Placement, Result, SearchError, SearchSpace, Strategy, Termination, Told};

/// Upper bounds that keep a typo from exhausting memory or time.
const MAX_POPULATION: usize = 100_000;
const MAX_GENERATIONS: usize = 1_000_000;
const MAX_RETRIES: usize = 100;

/// Parameters of [`Ga`]; the defaults are the paper's (MATLAB's) settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaParams {
    /// Seed of the GA's random number generator (ChaCha8).
    pub seed: u64,
    /// Individuals per generation.
    pub population: usize,
    /// Generation limit.
    pub generations: usize,
    /// Generations over which the best must improve by more than `function_tolerance`.
    pub stall_generations: usize,
    /// Best individuals copied unchanged into the next generation.
    pub elite: usize,
    /// Fraction of the non-elite children made by crossover (the rest by mutation).
    pub crossover_fraction: f64,
    /// Stall threshold on the best cost's improvement (relative to max(1, |best|)).
    pub function_tolerance: f64,
    /// Stop as soon as the best cost (the minimised one: a study passes −J's
    /// limit for a maximised criterion) is ≤ this; `null` in JSON means −∞ (never).
    pub fitness_limit: Option<f64>,
    /// Initial mutation scale in (0, 1]; per-bit flip probability is scale/2.
    pub mutation_initial_scale: f64,
    /// Factor (> 1) by which the scale grows after an improving generation and shrinks otherwise.
    pub mutation_factor: f64,
    /// Smallest mutation scale, in (0, 1].
    pub mutation_min_scale: f64,
    /// Times a child equal to a current individual (or an earlier sibling) is
    /// mutated again. 0 (MATLAB's behaviour) spends fewer evaluations; more
    /// buys diversity: see docs/search.md for the trade-off measured.
    pub duplicate_retries: usize,
}

impl Default for GaParams {
    fn default() -> Self {
        Self {
            seed: 0,
            population: 10,
            generations: 50,
            stall_generations: 25,
            elite: 2,
            crossover_fraction: 0.8,
            function_tolerance: 1e-6,
            fitness_limit: None,
            mutation_initial_scale: 1.0,
            mutation_factor: 4.0,
            mutation_min_scale: 1e-3,
            duplicate_retries: 0,
        }
    }
}

impl GaParams {
    /// Checks every parameter; the error names it.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, rule, value: String| Err(SearchError::Parameter { field, rule, value });
        if !(2..=MAX_POPULATION).contains(&self.population) {
            return bad(
                "population",
                "must be in 2 … 100000",
                self.population.to_string(),
            );
        }
        if !(1..=MAX_GENERATIONS).contains(&self.generations) {
            return bad(
                "generations",
                "must be in 1 … 1000000",
                self.generations.to_string(),
            );
        }
        if !(1..=MAX_GENERATIONS).contains(&self.stall_generations) {
            return bad(
                "stall_generations",
                "must be in 1 … 1000000",
                self.stall_generations.to_string(),
            );
        }
        if self.duplicate_retries > MAX_RETRIES {
            return bad(
                "duplicate_retries",
                "must be ≤ 100",
                self.duplicate_retries.to_string(),
            );
        }
        if self.elite >= self.population {
            return bad("elite", "must be < population", self.elite.to_string());
        }
        if !(0.0..=1.0).contains(&self.crossover_fraction) {
            return bad(
                "crossover_fraction",
                "must be in [0, 1]",
                self.crossover_fraction.to_string(),
            );
        }
        if !(self.function_tolerance.is_finite() && self.function_tolerance >= 0.0) {
            return bad(
                "function_tolerance",
                "must be finite and ≥ 0",
                self.function_tolerance.to_string(),
            );
        }
        if let Some(f) = self.fitness_limit {
            if f.is_nan() {
                return bad("fitness_limit", "must be a number or null", f.to_string());
            }
        }
        let unit = |v: f64| v.is_finite() && v > 0.0 && v <= 1.0;
        if !unit(self.mutation_initial_scale) {
            return bad(
                "mutation_initial_scale",
                "must be in (0, 1]",
                self.mutation_initial_scale.to_string(),
            );
        }
        if !unit(self.mutation_min_scale) {
            return bad(
                "mutation_min_scale",
                "must be in (0, 1]",
                self.mutation_min_scale.to_string(),
            );
        }
        if !(self.mutation_factor.is_finite() && self.mutation_factor > 1.0) {
            return bad(
                "mutation_factor",
                "must be finite and > 1",
                self.mutation_factor.to_string(),
            );
        }
        Ok(())
    }
}

/// Statistics of one generation (0 is the initial population), as every
/// iterating strategy reports them.
pub type Generation = crate::Iteration;

#[derive(Debug, Clone)]
struct Individual {
    genes: Vec<usize>,
    cost: f64,
}

/// The genetic algorithm strategy.
#[derive(Debug, Clone)]
pub struct Ga {
    params: GaParams,
    rng: ChaCha8Rng,
    population: Vec<Individual>,
    /// Elites carried over, waiting to be merged with the evaluated children.
    elites: Vec<Individual>,
    pending: Vec<Vec<usize>>,
    history: Vec<Generation>,
    scale: f64,
    best: f64,
}

impl Ga {
    /// Validates the parameters; the RNG is seeded from `params.seed`.
    pub fn new(params: GaParams) -> Result<Self> {
        Self::with_rng(params, ChaCha8Rng::seed_from_u64(params.seed))
    }

    /// Validates the parameters and uses the given RNG (ignoring `params.seed`).
    pub fn with_rng(params: GaParams, rng: ChaCha8Rng) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            rng,
            population: Vec::new(),
            elites: Vec::new(),
            pending: Vec::new(),
            history: Vec::new(),
            scale: params.mutation_initial_scale,
            best: f64::INFINITY,
        })
    }

    fn stop_reason(&self) -> Option<Termination> {
        let last = self.history.last()?;
        if let Some(limit) = self.params.fitness_limit {
            if last.best <= limit {
                return Some(Termination::FitnessLimit);
            }
        }
        if last.iteration >= self.params.generations {
            return Some(Termination::Generations);
        }
        let stall = self.params.stall_generations;
        if last.iteration >= stall {
            let before = self.history[last.iteration - stall].best;
            let gain = before - last.best;
            let tol = self.params.function_tolerance * last.best.abs().max(1.0);
            // ∞ − ∞ (nothing feasible yet) is NaN: that is a stall as well.
            if gain.is_nan() || gain <= tol {
                return Some(Termination::StallGenerations);
            }
        }
        None
    }

    fn children(&mut self, space: &SearchSpace) -> Vec<Vec<usize>> {
        let pop = self.params.population;
        let n_elite = self.params.elite;
        let n_kids = pop - n_elite;
        let n_xover =
            ((self.params.crossover_fraction * n_kids as f64).round() as usize).min(n_kids);
        let n_mut = n_kids - n_xover;
        let parents = self.select(2 * n_xover + n_mut);
        let bits = gene_bits(space.candidates());
        let mut kids = Vec::with_capacity(n_kids);
        for pair in parents[..2 * n_xover].chunks_exact(2) {
            let (a, b) = (
                &self.population[pair[0]].genes,
                &self.population[pair[1]].genes,
            );
            let mut child = Vec::with_capacity(a.len());
            for (&ga, &gb) in a.iter().zip(b) {
                let mask: usize = self.rng.random_range(0..1usize << bits);
                child.push((ga & mask) | (gb & !mask & ((1 << bits) - 1)));
            }
            kids.push(child);
        }
        for &parent in &parents[2 * n_xover..] {
            let mut child = self.population[parent].genes.clone();
            self.mutate(&mut child, bits);
            kids.push(child);
        }
        // A child equal to a current individual or an earlier sibling teaches
        // nothing new: optionally mutate it again to keep diversity.
        let mut seen: HashSet<Vec<usize>> =
            self.population.iter().map(|i| i.genes.clone()).collect();
        for kid in &mut kids {
            repair(kid, space.candidates(), &mut self.rng);
            for _ in 0..self.params.duplicate_retries {
                if !seen.contains(kid) {
                    break;
                }
                self.mutate(kid, bits);
                repair(kid, space.candidates(), &mut self.rng);
            }
            seen.insert(kid.clone());
        }
        kids
    }

    /// Flips each bit with probability scale/2, and at least one bit.
    fn mutate(&mut self, genes: &mut [usize], bits: usize) {
        let p_flip = 0.5 * self.scale;
        let total_bits = bits * genes.len();
        let mut flipped = false;
        for bit in 0..total_bits {
            if self.rng.random_bool(p_flip) {
                genes[bit / bits] ^= 1 << (bit % bits);
                flipped = true;
            }
        }
        if !flipped {
            let bit = self.rng.random_range(0..total_bits);
            genes[bit / bits] ^= 1 << (bit % bits);
        }
    }

    /// Stochastic universal sampling on rank scaling; returns population indices, shuffled.
    fn select(&mut self, count: usize) -> Vec<usize> {
        if count == 0 {
            return Vec::new();
        }
        // population is sorted by cost: rank r (1-based) has weight 1/√r.
        let weights: Vec<f64> = (1..=self.population.len())
            .map(|r| 1.0 / (r as f64).sqrt())
            .collect();
        let total: f64 = weights.iter().sum();
        let step = total / count as f64;
        let mut pointer = self.rng.random_range(0.0..step);
        let mut out = Vec::with_capacity(count);
        let mut cumulative = 0.0;
        for (i, w) in weights.iter().enumerate() {
            cumulative += w;
            while pointer < cumulative && out.len() < count {
                out.push(i);
                pointer += step;
            }
        }
        // Rounding can leave the last pointer just past the end.
        while out.len() < count {
            out.push(self.population.len() - 1);
        }
        out.shuffle(&mut self.rng);
        out
    }

    fn record(&mut self, generation: &[Individual]) {
        let feasible: Vec<f64> = generation
            .iter()
            .map(|i| i.cost)
            .filter(|c| c.is_finite())
            .collect();
        let gen_best = feasible.iter().copied().fold(f64::INFINITY, f64::min);
        let improved = gen_best < self.best;
        self.best = self.best.min(gen_best);
        let mean = if feasible.is_empty() {
            f64::NAN
        } else {
            feasible.iter().sum::<f64>() / feasible.len() as f64
        };
        let number = self.history.len();
        // Adapt only from generation 1 on: generation 0 has nothing to compare with.
        if number > 0 {
            self.scale = if improved {
                (self.scale * self.params.mutation_factor).min(1.0)
            } else {
                (self.scale / self.params.mutation_factor).max(self.params.mutation_min_scale)
            };
        }
        self.history.push(Generation {
            iteration: number,
            best: self.best,
            mean,
            infeasible: generation.len() - feasible.len(),
        });
    }
}

impl Strategy for Ga {
    fn name(&self) -> &str {
        "ga"
    }

    fn ask(&mut self, space: &SearchSpace) -> Ask {
        if self.history.is_empty() {
            let initial: Vec<Vec<usize>> = (0..self.params.population)
                .map(|_| space.random(&mut self.rng).indices().to_vec())
                .collect();
            self.pending = initial;
        } else {
            if let Some(t) = self.stop_reason() {
                return Ask::Stop(t);
            }
            self.elites = self.population[..self.params.elite].to_vec();
            self.pending = self.children(space);
        }
        Ask::Evaluate(
            self.pending
                .iter()
                .map(|g| Placement::from_canonical(g.clone()))
                .collect(),
        )
    }

    fn tell(&mut self, results: &[Told<'_>]) {
        let kids: Vec<Individual> = self
            .pending
            .drain(..)
            .zip(results)
            .map(|(genes, told)| Individual {
                genes,
                cost: told.value(),
            })
            .collect();
        self.record(&kids);
        let mut next = std::mem::take(&mut self.elites);
        next.extend(kids);
        // Stable sort: among equal costs the earlier (elites first) ranks higher.
        next.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        self.population = next;
    }

    fn iteration(&self) -> Option<Generation> {
        self.history.last().copied()
    }
}

/// Bits per gene, ⌈log₂ n⌉, at least 1.
fn gene_bits(n: usize) -> usize {
    (usize::BITS - n.saturating_sub(1).leading_zeros()).max(1) as usize
}

/// Makes `genes` a canonical valid placement in place: codes ≥ n and repeats
/// are replaced by uniformly drawn unused candidates, then the genes are sorted.
fn repair(genes: &mut [usize], n: usize, rng: &mut ChaCha8Rng) {
    for j in 0..genes.len() {
        if genes[j] >= n || genes[..j].contains(&genes[j]) {
            let unused: Vec<usize> = (0..n)
                .filter(|c| !genes[..j].contains(c) && !genes[j + 1..].contains(c))
                .collect();
            // k ≤ n guarantees an unused candidate exists.
            genes[j] = unused[rng.random_range(0..unused.len())];
        }
    }
    genes.sort_unstable();
}
