//! One placement → ZOH → DLQR → criterion, and the search over placements.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

use faer::Mat;
use quell_criterion::{Criterion, PeakInput, Sense};
use quell_design::{design_discrete, Scoring};
use quell_linalg::{zoh, DiscreteStateSpace};
use quell_lqr::{DareOptions, Dlqr, Weights};
use quell_plant::StateSpace;
use quell_search::{
    Budget, Executor, Exhaustive, Ga, Greedy, Infeasible, Observer, Placement, RandomSearch,
    SearchReport, SearchSpace, Strategy,
};

use crate::assemble::{DesignSummary, DESIGN_CACHE};
use crate::config::{self, Config, SearchConfig, Validated};
use crate::results::StudyResults;
use crate::{ConfigError, PlacementError, Result};

/// A validated, ready-to-run study.
pub struct Study {
    config: Config,
    valid: Validated,
    criterion: Box<dyn Criterion>,
    /// `criteria`: evaluated for every placement beside the ranking one.
    extra: Vec<Box<dyn Criterion>>,
    /// Q and R, checked once for every placement's design.
    weights: Weights,
    /// (A_c, B_c) with an actuator at every location: A_c is the placement's,
    /// B_c's columns are picked per placement.
    continuous: StateSpace,
    /// A = e^{A_c dt} and B for every location at once (B = Γ B_c, Γ = ∫₀^dt e^{A_c s} ds):
    /// neither depends on the placement, which only picks columns of B.
    discrete: DiscreteStateSpace,
    options: DareOptions,
    /// The placements: `actuators.count` of `actuators.candidates`.
    space: SearchSpace,
}

/// Everything computed for one placement.
#[derive(Debug, Clone)]
pub struct PlacementDesign {
    /// Locations (1-based, ascending); input j of B is `locations[j]`.
    pub locations: Vec<usize>,
    /// The ZOH pair (A, B).
    pub discrete: DiscreteStateSpace,
    /// The LQR design (K, P, A − BK, certificates).
    pub lqr: Dlqr,
    /// The criterion's value J.
    pub cost: f64,
    /// The extra criteria's values (`criteria` of the config), in its order;
    /// `None` where one could not be evaluated (e.g. no gramian of an undamped plant).
    pub criteria: Vec<(String, Option<f64>)>,
}

impl Study {
    /// Validates a config; file names in it (an `fe_model`'s matrices) are
    /// relative to the current folder.
    pub fn new(config: Config) -> std::result::Result<Self, ConfigError> {
        Self::in_folder(config, Path::new("."))
    }

    /// Validates a config whose file names are relative to `base`.
    pub fn in_folder(config: Config, base: &Path) -> std::result::Result<Self, ConfigError> {
        let valid = config.validate(base)?;
        let criterion = quell_criterion::by_name(&config.criterion)
            .map_err(|e| ConfigError::new("criterion", e.to_string()))?;
        let extra = config
            .criteria
            .iter()
            .enumerate()
            .map(|(i, name)| {
                quell_criterion::by_name(name)
                    .map_err(|e| ConfigError::new(format!("criteria[{i}]"), e.to_string()))
            })
            .collect::<std::result::Result<Vec<_>, _>>()?;
        // Config validation has checked Q and R already, naming their paths.
        let weights = Weights::new(valid.q.as_ref(), valid.r.as_ref())
            .map_err(|e| ConfigError::new("control", e.to_string()))?;
        let (continuous, discrete) = discretise(&valid.model.system, config.control.dt)?;
        let space = SearchSpace::new(valid.candidates.len(), config.actuators.count)
            .map_err(|e| ConfigError::new("actuators.count", e.to_string()))?;
        Ok(Self {
            space,
            config,
            valid,
            criterion,
            extra,
            weights,
            continuous,
            discrete,
            options: DareOptions::default(),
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
        let base: PathBuf = path
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
        Self::in_folder(config::parse(&text)?, &base)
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

    /// Designs and scores one placement (locations 1-based, any order).
    pub fn design(
        &self,
        locations: &[usize],
    ) -> std::result::Result<PlacementDesign, PlacementError> {
        let mut locations = locations.to_vec();
        locations.sort_unstable();
        self.valid.model.system.check_placement(&locations)?;
        let all = &self.discrete;
        let discrete = DiscreteStateSpace {
            a: all.a.clone(),
            b: Mat::from_fn(all.b.nrows(), locations.len(), |i, j| {
                all.b[(i, locations[j] - 1)]
            }),
            dt: all.dt,
        };
        // A partial placement (fewer actuators than actuators.count, e.g.
        // greedy's forward steps) is weighted by R's leading block.
        let partial;
        let weights = if locations.len() == self.config.actuators.count {
            &self.weights
        } else {
            let m = locations.len();
            partial = Weights::new(
                self.valid.q.as_ref(),
                self.valid.r.as_ref().submatrix(0, 0, m, m),
            )?;
            &partial
        };
        // A_c (the same for every placement) and the placement's columns of B_c,
        // for the gramian criteria.
        let b_c = &self.continuous.b;
        let continuous_b = Mat::from_fn(b_c.nrows(), locations.len(), |i, j| {
            b_c[(i, locations[j] - 1)]
        });
        let scoring = Scoring {
            continuous_a: self.continuous.a.as_ref(),
            continuous_b: continuous_b.as_ref(),
            initial_state: &self.valid.initial_state,
            samples: self.valid.samples,
            displacements: self.valid.output.as_ref(),
        };
        // One simulation serves the ranking criterion, the extra ones and the
        // input limit's peak |u|.
        let peak = PeakInput;
        let mut all: Vec<&dyn Criterion> = vec![self.criterion.as_ref()];
        all.extend(self.extra.iter().map(|c| c.as_ref()));
        let limit = self.config.control.max_input;
        if limit.is_some() {
            all.push(&peak);
        }
        let (lqr, values) = design_discrete(&discrete, weights, &self.options, &scoring, &all)?;
        let mut values = values.into_iter();
        let cost = values.next().unwrap_or(Ok(f64::NAN))?;
        let criteria: Vec<(String, Option<f64>)> = self
            .extra
            .iter()
            .zip(values.by_ref())
            .map(|(c, v)| (c.name().to_string(), v.ok()))
            .collect();
        if let Some(max) = limit {
            let peak = values.next().unwrap_or(Ok(f64::NAN))?;
            // A NaN peak is no proof of staying within the limit.
            if peak.is_nan() || peak > max {
                return Err(PlacementError::InputLimit {
                    peak,
                    max,
                    unit: self.input_unit(),
                });
            }
        }
        Ok(PlacementDesign {
            locations,
            discrete,
            lqr,
            cost,
            criteria,
        })
    }

    /// The actuators' input unit: V for piezo patches, N for forces.
    pub fn input_unit(&self) -> &'static str {
        match self.valid.model.kind {
            crate::ModelKind::Beam => "V",
            _ => "N",
        }
    }

    /// Whether the ranking criterion is maximised; the search then minimises −J.
    pub fn maximises(&self) -> bool {
        self.criterion.sense() == Sense::Maximise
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
        self.criterion = criterion;
        self
    }

    /// The criterion that ranks the placements.
    pub fn criterion(&self) -> &dyn Criterion {
        self.criterion.as_ref()
    }

    /// The executor's budget from `search.max_evaluations`, `time_limit_s`
    /// and `target_cost`.
    fn budget(&self) -> Budget {
        let b = &self.config.search.budget;
        Budget {
            max_evaluations: b.max_evaluations,
            time_limit: b.time_limit_s.map(Duration::from_secs_f64),
            target_cost: b.target_cost.map(|t| if self.maximises() { -t } else { t }),
        }
    }

    /// Runs the configured search; `observer` sees every batch.
    ///
    /// Infeasible placements are part of the results, with their reasons;
    /// [`StudyResults::require_feasible`] tells whether any placement worked.
    pub fn run(&self, observer: Option<&mut dyn Observer>) -> Result<StudyResults> {
        match &self.config.search.strategy {
            SearchConfig::Exhaustive(_) => self.run_seeded(&mut Exhaustive::new(), None, observer),
            SearchConfig::Random(p) => {
                self.run_seeded(&mut RandomSearch::new(*p)?, Some(p.seed), observer)
            }
            SearchConfig::Ga(p) => self.run_seeded(&mut Ga::new(*p)?, Some(p.seed), observer),
            SearchConfig::Greedy(_) => self.run_seeded(&mut Greedy::new(), None, observer),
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
        self.run_seeded(strategy, None, observer)
    }

    fn run_seeded(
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
            match self.design(&locs) {
                Ok(d) => {
                    // The search minimises: −J for a maximised criterion.
                    let cost = if self.maximises() { -d.cost } else { d.cost };
                    // A poisoned lock means another evaluation panicked; keep its data.
                    let mut cache = designs.lock().unwrap_or_else(|e| e.into_inner());
                    if cache.len() < cache_limit {
                        cache.insert(locs, DesignSummary::of(&d));
                    }
                    Ok(cost)
                }
                Err(e) => Err(Infeasible(e.to_string())),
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
        self.extra.iter().map(|c| c.as_ref())
    }
}

/// The ZOH of the plant with an actuator at every location: A, and B with
/// one column per location. Computed as (A, Γ) from the augmented
/// exponential with B_c = I, then B = Γ B_c, so its cost does not grow with the
/// number of locations.
fn discretise(
    system: &quell_plant::SecondOrderSystem,
    dt: f64,
) -> std::result::Result<(StateSpace, DiscreteStateSpace), ConfigError> {
    let locations: Vec<usize> = (1..=system.locations()).collect();
    let ss = system
        .state_space(&locations)
        .map_err(|e| ConfigError::new("plant", e.to_string()))?;
    let n = ss.a.nrows();
    let gamma = zoh(ss.a.as_ref(), Mat::<f64>::identity(n, n).as_ref(), dt)
        .map_err(|e| ConfigError::new("control.dt", format!("the zero-order hold: {e}")))?;
    let discrete = DiscreteStateSpace {
        b: &gamma.b * &ss.b,
        a: gamma.a,
        dt: gamma.dt,
    };
    Ok((ss, discrete))
}

/// Rows of a matrix as nested vectors, for JSON.
pub(crate) fn rows(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}
