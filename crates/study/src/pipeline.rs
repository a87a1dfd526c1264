//! The study: its config, its `Designer` (the one per-placement pipeline)
//! and the search over placements.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use quell_criterion::{Criterion, Sense};
use quell_design::{DesignError, DesignSpec, Designer, PlacementDesign};
use quell_search::{
    Budget, Cost, Executor, Exhaustive, Ga, GaParams, Greedy, Infeasible, Observer, Placement,
    RandomSearch, SearchReport, SearchSpace, Strategy,
};

use crate::config::{self, Config, Matrices, SearchConfig, Validated};
use crate::results::StudyResults;
use crate::summary::{DesignSummary, DESIGN_CACHE};
use crate::{ConfigError, Result};

/// How a search's certificate is made.
pub(crate) enum Proof {
    /// Branch and bound proved this (its own certificate).
    Search(quell_search::Certificate, usize),
    /// Exhaustive search (of the space or of a shard's range).
    Exhaustive,
    /// Any other strategy: a pass after it, if the criterion has a bound.
    After,
}

/// Why `branch_and_bound` cannot rank by the criterion `name`.
pub(crate) fn refusal(name: &str) -> ConfigError {
    ConfigError::new(
        "search.strategy",
        format!(
            "`branch_and_bound` needs a criterion that is monotone in the placement \
             (quadratic_cost, expected_quadratic_cost, hac_liu, open_loop_h2, or a plug-in \
             whose Criterion::monotone is true); the criterion `{name}` is not"
        ),
    )
}

/// A validated, ready-to-run study.
pub struct Study {
    config: Config,
    valid: Validated,
    /// The folder the config's file names are relative to.
    base: PathBuf,
    /// The model's designer: the config's dt, weights, criteria (the ranking
    /// one first, then `criteria`), x(0), samples and `max_input`, with the
    /// one all-locations ZOH.
    designer: Designer,
    /// The placements: `actuators.count` of `actuators.candidates`.
    space: SearchSpace,
}

impl Study {
    /// Validates a config; file names in it (an `fe_model`'s matrices) are
    /// relative to the current folder.
    pub fn new(config: Config) -> std::result::Result<Self, ConfigError> {
        Self::in_folder(config, Path::new("."))
    }

    /// Validates a config whose file names are relative to `base`.
    pub fn in_folder(config: Config, base: &Path) -> std::result::Result<Self, ConfigError> {
        Self::with_matrices(config, base, &Matrices::new())
    }

    /// [`Study::in_folder`] with an `fe_model`'s matrices given in memory
    /// (e.g. from NumPy arrays) instead of the files the config names.
    pub fn with_matrices(
        config: Config,
        base: &Path,
        matrices: &Matrices,
    ) -> std::result::Result<Self, ConfigError> {
        let valid = config.validate_with(base, matrices)?;
        let mut criteria = vec![quell_criterion::by_name(&config.criterion)
            .map_err(|e| ConfigError::new("criterion", e.to_string()))?];
        for (i, name) in config.criteria.iter().enumerate() {
            criteria.push(
                quell_criterion::by_name(name)
                    .map_err(|e| ConfigError::new(format!("criteria[{i}]"), e.to_string()))?,
            );
        }
        if matches!(config.search.strategy, SearchConfig::BranchAndBound(_))
            && !criteria[0].monotone()
        {
            return Err(refusal(criteria[0].name()));
        }
        let control = &config.control;
        let mut spec = DesignSpec::builder()
            .dt(control.dt)
            .weights(valid.q.as_ref(), valid.r.as_ref())
            .criteria(criteria)
            .initial_state(&valid.initial_state)
            .samples(valid.samples);
        if let Some(limit) = control.max_input {
            spec = spec.max_input(limit);
        }
        // Config validation has checked every field already, naming its path;
        // what is left is the step that failed.
        let designer = spec
            .build()
            .and_then(|spec| Designer::new(&valid.model, spec))
            .and_then(|d| match valid.estimator.clone() {
                Some(e) => d.with_estimator(e),
                None => Ok(d),
            })
            .and_then(|d| match valid.validation.clone() {
                Some(v) => d.with_validation(v),
                None => Ok(d),
            })
            .and_then(|d| match valid.uncertainty.as_ref() {
                Some((_, u)) => d.with_uncertainty(u.clone()),
                None => Ok(d),
            })
            .map_err(|e| match e {
                DesignError::Invalid { field, rule }
                    if field.starts_with("estimator")
                        || field.starts_with("uncertainty")
                        || field.starts_with("robust")
                        || field == "validation"
                        || field == "validation.modes" =>
                {
                    ConfigError::new(field, rule)
                }
                DesignError::Discretisation(e) => {
                    ConfigError::new("control.dt", format!("the zero-order hold: {e}"))
                }
                DesignError::Plant(e) => ConfigError::new("plant", e.to_string()),
                other => ConfigError::new("control", other.to_string()),
            })?;
        let space = SearchSpace::new(valid.candidates.len(), config.actuators.count)
            .map_err(|e| ConfigError::new("actuators.count", e.to_string()))?;
        Ok(Self {
            space,
            config,
            valid,
            base: base.to_path_buf(),
            designer,
        })
    }

    /// Parses and validates a JSON config (file names relative to the current folder).
    pub fn from_json(text: &str) -> std::result::Result<Self, ConfigError> {
        Self::new(config::parse(text)?)
    }

    /// Reads, parses and validates a config file; file names in it are
    /// relative to the file's folder.
    pub fn from_file(path: &Path) -> std::result::Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::new(".", format!("cannot read {}: {e}", path.display())))?;
        Self::from_json_in(&text, &Self::folder_of(path))
    }

    /// Parses and validates the JSON text of a config whose file names are
    /// relative to `base` (e.g. a file's text read by the caller, and
    /// [`Study::folder_of`] it).
    pub fn from_json_in(text: &str, base: &Path) -> std::result::Result<Self, ConfigError> {
        Self::in_folder(config::parse(text)?, base)
    }

    /// The folder the file names of the config file at `path` are relative to.
    pub fn folder_of(path: &Path) -> PathBuf {
        path.parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    }

    /// The folder the config's file names are resolved against.
    pub fn base(&self) -> &Path {
        &self.base
    }

    /// The config.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The model, weights and resolved initial state.
    pub fn validated(&self) -> &Validated {
        &self.valid
    }

    /// The model.
    pub fn model(&self) -> &crate::model::Model {
        &self.valid.model
    }

    /// x(0), resolved (2n entries).
    pub fn initial_state(&self) -> &[f64] {
        &self.valid.initial_state
    }

    /// Designs and scores one placement (locations 1-based, any order):
    /// the study's [`Designer`] on the locations in ascending order.
    pub fn design(&self, locations: &[usize]) -> std::result::Result<PlacementDesign, DesignError> {
        self.designer.design(&sorted(locations))
    }

    /// The study's designer: the one per-placement pipeline (its spec, the
    /// all-locations discrete model).
    pub fn designer(&self) -> &Designer {
        &self.designer
    }

    /// The actuators' input unit: V for piezo patches, N for forces.
    pub fn input_unit(&self) -> &'static str {
        quell_plant::Plant::input_unit(&self.valid.model)
    }

    /// The ranking criterion's sense; the search minimises
    /// [`Sense::minimised`] of J (−J for a maximised criterion).
    pub fn sense(&self) -> Sense {
        self.criterion().sense()
    }

    /// Whether the ranking criterion is maximised.
    pub fn maximises(&self) -> bool {
        self.sense() == Sense::Maximise
    }

    /// Locations of a search placement (indices into the candidate list), ascending.
    pub fn locations_of(&self, placement: &Placement) -> Vec<usize> {
        let cand = &self.valid.candidates;
        // The executor only passes placements of the space, whose indices are
        // in range; `get` keeps a foreign placement from panicking.
        let mut locs: Vec<usize> = placement
            .indices()
            .iter()
            .filter_map(|&i| cand.get(i).copied())
            .collect();
        locs.sort_unstable();
        locs
    }

    /// Replaces the criterion that ranks the placements: any implementation
    /// of [`Criterion`], e.g. one written outside quell. results.json then
    /// names it (`criterion` = its `name()`).
    pub fn with_criterion(mut self, criterion: Box<dyn Criterion>) -> Self {
        self.designer = self.designer.with_criterion(criterion);
        self
    }

    /// Adds a criterion evaluated beside the ranking one and the config's
    /// `criteria`, e.g. one written outside quell: results.json lists it
    /// under each placement's `criteria` by its `name()` (it is not part of
    /// the Pareto front, which is over the config's criteria).
    pub fn with_extra_criterion(mut self, criterion: Box<dyn Criterion>) -> Self {
        self.designer = self.designer.with_extra_criterion(criterion);
        self
    }

    /// The criterion that ranks the placements.
    pub fn criterion(&self) -> &dyn Criterion {
        self.designer.spec().criterion()
    }

    /// The executor's budget from `search.max_evaluations`, `time_limit_s`
    /// and `target_cost`.
    fn budget(&self) -> Budget {
        let b = &self.config.search.budget;
        Budget {
            max_evaluations: b.max_evaluations,
            time_limit: b.time_limit_s.map(Duration::from_secs_f64),
            target_cost: b.target_cost.map(|t| self.sense().minimised(t)),
        }
    }

    /// The GA's parameters as the search sees them: `fitness_limit` is J's
    /// ("stop once the best J is at least as good as this"), the search's
    /// cost the minimised J.
    pub(crate) fn ga_params(&self, p: &GaParams) -> GaParams {
        GaParams {
            fitness_limit: p.fitness_limit.map(|f| self.sense().minimised(f)),
            ..*p
        }
    }

    /// Runs the configured search; `observer` sees every batch.
    ///
    /// Infeasible placements are part of the results, with their reasons;
    /// [`StudyResults::require_feasible`] tells whether any placement worked.
    pub fn run(&self, observer: Option<&mut dyn Observer>) -> Result<StudyResults> {
        match &self.config.search.strategy {
            SearchConfig::Exhaustive(_) => {
                self.run_seeded(&mut Exhaustive::new(), None, observer, Proof::Exhaustive)
            }
            SearchConfig::Random(p) => self.run_seeded(
                &mut RandomSearch::new(*p)?,
                Some(p.seed),
                observer,
                Proof::After,
            ),
            SearchConfig::Ga(p) => self.run_seeded(
                &mut Ga::new(self.ga_params(p))?,
                Some(p.seed),
                observer,
                Proof::After,
            ),
            SearchConfig::Greedy(_) => {
                self.run_seeded(&mut Greedy::new(), None, observer, Proof::After)
            }
            SearchConfig::BranchAndBound(_) => self.run_branch_and_bound(None, observer),
        }
    }

    /// The cost the search minimises: J of the placement's design, −J for
    /// a maximised criterion; infeasible with the design's error.
    pub(crate) fn cost(&self, p: &Placement) -> Cost {
        match self.designer.evaluate(&self.locations_of(p)) {
            Ok(d) => Ok(self.sense().minimised(d.cost)),
            Err(e) => Err(Infeasible(crate::infeasible::reason(self.model(), &e))),
        }
    }

    /// Runs any strategy — a built-in or one written outside quell — over
    /// this study's placements, with the config's budget; the results are
    /// those [`Study::run`] gives (the same results.json schema), naming the
    /// strategy by its `name()`.
    pub fn run_with(
        &self,
        strategy: &mut dyn Strategy,
        observer: Option<&mut dyn Observer>,
    ) -> Result<StudyResults> {
        self.run_seeded(strategy, None, observer, Proof::After)
    }

    /// An exhaustive search (or a shard's slice of one), proved when it finished.
    pub(crate) fn run_exhaustive(
        &self,
        strategy: &mut dyn Strategy,
        observer: Option<&mut dyn Observer>,
    ) -> Result<StudyResults> {
        self.run_seeded(strategy, None, observer, Proof::Exhaustive)
    }

    /// The search, then its certificate (`proof`): exhaustive search's own
    /// when it finished, else one branch-and-bound pass after it (criteria
    /// with a bound).
    fn run_seeded(
        &self,
        strategy: &mut dyn Strategy,
        seed: Option<u64>,
        observer: Option<&mut dyn Observer>,
        proof: Proof,
    ) -> Result<StudyResults> {
        let mut results = self.search(strategy, seed, observer)?;
        self.certify(&mut results, proof);
        Ok(results)
    }

    /// The search alone.
    pub(crate) fn search(
        &self,
        strategy: &mut dyn Strategy,
        seed: Option<u64>,
        observer: Option<&mut dyn Observer>,
    ) -> Result<StudyResults> {
        let keep = self.config.output.keep();
        // Designs are kept for the results while the search runs, up to a
        // bound; kept placements beyond it are designed again at the end.
        let cache_limit = keep.all_up_to.min(DESIGN_CACHE);
        let designs: Mutex<HashMap<Vec<usize>, DesignSummary>> = Mutex::new(HashMap::new());
        let problem = |p: &Placement| {
            let locs = self.locations_of(p);
            match self.designer.evaluate(&locs) {
                Ok(d) => {
                    let cost = self.sense().minimised(d.cost);
                    // A poisoned lock means another evaluation panicked; keep its data.
                    let mut cache = designs.lock().unwrap_or_else(|e| e.into_inner());
                    if cache.len() < cache_limit {
                        cache.insert(locs, DesignSummary::of(&d));
                    }
                    Ok(cost)
                }
                Err(e) => Err(Infeasible(crate::infeasible::reason(self.model(), &e))),
            }
        };
        let mut exec = Executor::new(&self.space, &problem)
            .budget(self.budget())
            .keep(keep);
        if let Some(obs) = observer {
            exec = exec.observer(obs);
        }
        let report: SearchReport = exec.run(strategy)?;
        let designs = designs.into_inner().unwrap_or_else(|e| e.into_inner());
        Ok(self.assemble(&report, seed, designs))
    }

    /// Samples N of the transient.
    pub fn samples(&self) -> usize {
        self.valid.samples
    }

    /// The search space: `actuators.count` of the candidates, C(n, k) placements.
    pub fn space(&self) -> &SearchSpace {
        &self.space
    }

    /// The config's extra `criteria`, in its order.
    pub fn extra_criteria(&self) -> impl Iterator<Item = &dyn Criterion> {
        self.designer.spec().criteria().skip(1)
    }
}

/// Locations in ascending order: a study's placements are sets.
fn sorted(locations: &[usize]) -> Vec<usize> {
    let mut l = locations.to_vec();
    l.sort_unstable();
    l
}
