//! The rules of a config that its types cannot say, checked once, with the
//! JSON path of the offending value.

use std::path::Path;

use faer::Mat;

use super::plant::{matrix, Built, Role};
use super::schema::{
    CandidateItem, Candidates, Config, DampingRatio, Drawn, InitialState, LocationRange,
    PlantConfig, RankBy, RobustConfig, SearchConfig, StaticLoad, ValidationConfig, ValidationModes,
    Weight, WeightName,
};
use super::Matrices;
use crate::model::Model;
use crate::ConfigError;

/// Most samples a transient may have.
pub const MAX_SAMPLES: usize = 10_000_000;

/// A validated config: the plant, the weights, the sampling.
#[derive(Debug, Clone)]
pub struct Validated {
    /// The model (its system, displacement outputs, modes).
    pub model: Model,
    /// C = [D 0]: the displacement outputs of the state, for the criteria.
    pub output: Mat<f64>,
    /// x(0), resolved (a mode or a static deflection made explicit), 2n entries.
    pub initial_state: Vec<f64>,
    /// Q, 2n×2n.
    pub q: Mat<f64>,
    /// R, count×count.
    pub r: Mat<f64>,
    /// N samples.
    pub samples: usize,
    /// The locations `actuators.candidates` names, in its order, distinct:
    /// index i of a search placement is location `candidates[i]`.
    pub candidates: Vec<usize>,
    /// `sensors` and `estimator` as the designer's estimator (LQG), if given.
    pub estimator: Option<quell_design::Estimator>,
    /// `validation`: the validation model, x(0) on it, its sensors.
    pub validation: Option<quell_design::Validation>,
    /// `uncertainty`: the draws (for results.json) and the sampled plants.
    pub uncertainty: Option<(Vec<Drawn>, quell_design::Uncertainty)>,
}

impl Config {
    /// Checks every rule and builds the plant and the weights; file names in
    /// the config are relative to `base` (the config file's folder).
    pub fn validate(&self, base: &Path) -> Result<Validated, ConfigError> {
        self.validate_with(base, &Matrices::new())
    }

    /// [`Config::validate`] with an `fe_model`'s matrices given in memory
    /// where `matrices` has them.
    pub fn validate_with(
        &self,
        base: &Path,
        matrices: &Matrices,
    ) -> Result<Validated, ConfigError> {
        let known = ["mass", "stiffness", "influence", "damping"];
        if let Some(field) = matrices.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(ConfigError::new(
                "plant.fe_model",
                format!("no matrix field `{field}`; known: {}", known.join(", ")),
            ));
        }
        if !matrices.is_empty() && !matches!(self.plant, PlantConfig::FeModel(_)) {
            return Err(ConfigError::new(
                "plant",
                "matrices given in memory need an `fe_model` plant",
            ));
        }
        let load = match &self.simulation.initial_state {
            InitialState::StaticLoad { static_load } => Some(static_load),
            _ => None,
        };
        let Built {
            model,
            static_state,
        } = self.plant.build_with(base, matrices, load)?;
        let system = &model.system;
        let n_loc = system.locations();
        let acts = &self.actuators;
        let candidates = candidates(&acts.candidates, n_loc)?;
        if acts.count == 0 || acts.count > candidates.len() {
            return Err(ConfigError::new(
                "actuators.count",
                format!(
                    "must be in 1 … {} (the number of candidates), got {}",
                    candidates.len(),
                    acts.count
                ),
            ));
        }
        let ctl = &self.control;
        if !(ctl.dt.is_finite() && ctl.dt > 0.0) {
            return Err(ConfigError::new(
                "control.dt",
                format!("must be finite and > 0, got {}", ctl.dt),
            ));
        }
        let states = system.states();
        let q = match &ctl.q {
            Weight::Named(WeightName::Energy) => {
                let q = model.energy_weight();
                quell_lqr::check_weight("Q", q.as_ref(), false)
                    .map_err(|e| ConfigError::new("control.q", format!("\"energy\": {e}")))?;
                q
            }
            other => weight("control.q", other, states, false)?,
        };
        let r = weight("control.r", &ctl.r, acts.count, true)?;
        let sim = &self.simulation;
        if !(sim.horizon.is_finite() && sim.horizon >= ctl.dt) {
            return Err(ConfigError::new(
                "simulation.horizon",
                format!(
                    "must be finite and ≥ control.dt = {}, got {}",
                    ctl.dt, sim.horizon
                ),
            ));
        }
        let samples = quell_sim::samples(sim.horizon, ctl.dt)
            .map_err(|e| ConfigError::new("simulation.horizon", e.to_string()))?;
        // Trajectories of the best placements are kept in memory for the outputs.
        if samples > MAX_SAMPLES {
            return Err(ConfigError::new(
                "simulation.horizon",
                format!(
                    "gives {samples} samples (horizon / dt); at most {MAX_SAMPLES} are supported"
                ),
            ));
        }
        let initial_state = initial_state(&sim.initial_state, &model, static_state)?;
        quell_criterion::by_name(&self.criterion)
            .map_err(|e| ConfigError::new("criterion", e.to_string()))?;
        for (i, name) in self.criteria.iter().enumerate() {
            let path = format!("criteria[{i}]");
            quell_criterion::by_name(name).map_err(|e| ConfigError::new(&path, e.to_string()))?;
            if self.criteria[..i].contains(name) {
                return Err(ConfigError::new(
                    path,
                    format!("criterion `{name}` is listed twice"),
                ));
            }
        }
        if let Some(max) = ctl.max_input {
            if !(max.is_finite() && max > 0.0) {
                return Err(ConfigError::new(
                    "control.max_input",
                    format!("must be finite and > 0, got {max}"),
                ));
            }
        }
        match &self.search.strategy {
            SearchConfig::Exhaustive(_)
            | SearchConfig::Greedy(_)
            | SearchConfig::BranchAndBound(_) => {}
            SearchConfig::Random(r) => r.validate().map_err(search_error)?,
            SearchConfig::Ga(g) => g.validate().map_err(search_error)?,
        }
        let b = &self.search.budget;
        if b.max_evaluations == Some(0) {
            return Err(ConfigError::new(
                "search.max_evaluations",
                "must be ≥ 1, got 0",
            ));
        }
        if let Some(t) = b.time_limit_s {
            if !(t.is_finite() && t > 0.0) {
                return Err(ConfigError::new(
                    "search.time_limit_s",
                    format!("must be finite and > 0 (seconds), got {t}"),
                ));
            }
        }
        let estimator =
            super::lqg::estimator(self.sensors.as_ref(), self.estimator.as_ref(), &model)?;
        let validation = self.validation_model(base, matrices, load, &model)?;
        let uncertainty = match (&self.uncertainty, self.robust) {
            (None, None) => None,
            (None, Some(_)) => {
                return Err(ConfigError::new(
                    "robust",
                    "needs an `uncertainty` section (the samples it ranks over)",
                ))
            }
            (Some(u), robust) => {
                if robust.is_some() && self.rank_by.is_some() {
                    return Err(ConfigError::new(
                        "rank_by",
                        "give either `rank_by` or `robust` (which ranks by its statistic), not both",
                    ));
                }
                if let Some(RobustConfig::Quantile(q)) = robust {
                    if !(q.is_finite() && (0.0..=1.0).contains(&q)) {
                        return Err(ConfigError::new(
                            "robust.quantile",
                            format!("must be in [0, 1], got {q}"),
                        ));
                    }
                }
                let chain = match &self.plant {
                    PlantConfig::Chain(c) => Some(quell_plant::Chain {
                        masses: c.masses.clone(),
                        stiffness: c.stiffness.clone(),
                        damping: c.damping.clone(),
                    }),
                    _ => None,
                };
                let s = super::uncertainty::sample(u, chain.as_ref(), &model)?;
                Some((
                    s.drawn,
                    quell_design::Uncertainty {
                        plants: s.plants,
                        rank: robust.map(Into::into),
                    },
                ))
            }
        };
        let output = model.output();
        Ok(Validated {
            model,
            output,
            initial_state,
            q,
            r,
            samples,
            candidates,
            estimator,
            validation,
            uncertainty,
        })
    }

    /// `validation` on `model`: the same structure with more modes, x(0)
    /// and the sensors on it; `rank_by` checked.
    fn validation_model(
        &self,
        base: &Path,
        matrices: &Matrices,
        load: Option<&StaticLoad>,
        model: &Model,
    ) -> Result<Option<quell_design::Validation>, ConfigError> {
        let Some(v) = &self.validation else {
            if self.rank_by == Some(RankBy::Validation) {
                return Err(ConfigError::new(
                    "rank_by",
                    "\"validation\" needs a `validation` section",
                ));
            }
            return Ok(None);
        };
        // The pencil's order: a massless DOF condensed out has no mode.
        let dofs = model.dofs - model.condensed_dofs.len();
        let plant = validation_plant(&self.plant, v, dofs)?;
        let at_modes = |e: ConfigError| {
            ConfigError::new("validation.modes", format!("the validation model: {e}"))
        };
        let Built {
            model: big,
            static_state,
        } = plant
            .build_as(base, matrices, load, Role::Validation)
            .map_err(at_modes)?;
        // The kept modes must be the validation model's first ones, signs
        // and all (the same eigenproblem, more pairs).
        let (r, outputs) = (model.coordinates(), model.mode_displacements.nrows());
        for i in 0..r {
            let scale = (0..outputs)
                .map(|o| model.mode_displacements[(o, i)].abs())
                .fold(0.0, f64::max);
            let diff = (0..outputs)
                .map(|o| (model.mode_displacements[(o, i)] - big.mode_displacements[(o, i)]).abs())
                .fold(0.0, f64::max);
            if diff > 1e-6 * scale {
                return Err(ConfigError::new(
                    "validation.modes",
                    format!(
                        "mode {} of the validation model differs from the design model's \
                         (relative {:.1e}): a degenerate pair split differently?",
                        i + 1,
                        diff / scale
                    ),
                ));
            }
        }
        let initial_state = match &self.simulation.initial_state {
            // Modal coordinates of the kept modes; the added ones start at rest.
            InitialState::State(x) => {
                let n = big.coordinates();
                let mut out = vec![0.0; 2 * n];
                out[..r].copy_from_slice(&x[..r]);
                out[n..n + r].copy_from_slice(&x[r..]);
                out
            }
            other => initial_state(other, &big, static_state)?,
        };
        let sensors = super::lqg::estimator(self.sensors.as_ref(), self.estimator.as_ref(), &big)?
            .map(|e| e.sensors);
        let all: Vec<usize> = (1..=big.system.locations()).collect();
        let state_space = quell_plant::Plant::state_space(&big, &all)
            .map_err(|e| ConfigError::new("validation", e.to_string()))?;
        Ok(Some(quell_design::Validation {
            model: state_space,
            initial_state,
            sensors,
            rank: self.rank_by != Some(RankBy::Nominal) && self.robust.is_none(),
        }))
    }
}

/// The locations `actuators.candidates` names, in its order, for a plant
/// of `n_loc` locations: each in 1 … n_loc, none twice.
fn candidates(given: &Candidates, n_loc: usize) -> Result<Vec<usize>, ConfigError> {
    const PATH: &str = "actuators.candidates";
    let items: Vec<(String, CandidateItem)> = match given {
        // Nothing to check: every location, once.
        Candidates::All => return non_empty((1..=n_loc).collect()),
        Candidates::Range(r) => vec![(PATH.to_string(), CandidateItem::Range(*r))],
        Candidates::List(list) => list
            .iter()
            .enumerate()
            .map(|(i, item)| (format!("{PATH}[{i}]"), *item))
            .collect(),
    };
    // first[ℓ]: the item that named location ℓ first, to name it on a repeat.
    let mut first: Vec<Option<usize>> = vec![None; n_loc + 1];
    let mut out = Vec::new();
    for (i, (path, item)) in items.iter().enumerate() {
        let range = match *item {
            CandidateItem::Location(c) => {
                in_plant(path, c, n_loc)?;
                c..=c
            }
            CandidateItem::Range(LocationRange { from, to }) => {
                if from == 0 {
                    return Err(ConfigError::new(
                        format!("{path}.from"),
                        "locations are numbered from 1, got 0",
                    ));
                }
                if to < from {
                    return Err(ConfigError::new(
                        format!("{path}.to"),
                        format!("must be ≥ from ({from}), got {to}"),
                    ));
                }
                in_plant(&format!("{path}.to"), to, n_loc)?;
                from..=to
            }
        };
        for c in range {
            // A range names distinct locations, so j is an earlier item.
            if let Some(j) = first[c] {
                return Err(ConfigError::new(
                    path,
                    format!("location {c} is listed twice (also in {})", items[j].0),
                ));
            }
            first[c] = Some(i);
            out.push(c);
        }
    }
    non_empty(out)
}

fn non_empty(candidates: Vec<usize>) -> Result<Vec<usize>, ConfigError> {
    if candidates.is_empty() {
        return Err(ConfigError::new(
            "actuators.candidates",
            "needs at least one location",
        ));
    }
    Ok(candidates)
}

/// A location of the plant: 1 … n_loc.
fn in_plant(path: &str, c: usize, n_loc: usize) -> Result<(), ConfigError> {
    if c == 0 || c > n_loc {
        return Err(ConfigError::new(
            path,
            format!("a location must be in 1 … {n_loc} for this plant, got {c}"),
        ));
    }
    Ok(())
}

fn search_error(e: quell_search::SearchError) -> ConfigError {
    match e {
        quell_search::SearchError::Parameter { field, rule, value } => {
            ConfigError::new(format!("search.{field}"), format!("{rule}, got {value}"))
        }
        other => ConfigError::new("search", other.to_string()),
    }
}

/// Q or R: a full matrix or s·I, then the definiteness rule of quell-lqr.
fn weight(path: &str, w: &Weight, size: usize, strict: bool) -> Result<Mat<f64>, ConfigError> {
    let (what, role) = if strict {
        (
            "R",
            format!("one row and column per actuator, actuators.count = {size}"),
        )
    } else {
        ("Q", format!("one row and column per state, 2n = {size}"))
    };
    let m = match w {
        Weight::Named(WeightName::Energy) => {
            return Err(ConfigError::new(
                path,
                "\"energy\" is a state weight: use it for control.q only",
            ))
        }
        Weight::Scalar(s) => {
            if !s.is_finite() {
                return Err(ConfigError::new(path, format!("must be finite, got {s}")));
            }
            Mat::from_fn(size, size, |i, j| if i == j { *s } else { 0.0 })
        }
        Weight::Matrix(rows) => {
            if rows.len() != size {
                return Err(ConfigError::new(
                    path,
                    format!(
                        "{what} must be {size}×{size} ({role}), got {} rows",
                        rows.len()
                    ),
                ));
            }
            if let Some((i, row)) = rows.iter().enumerate().find(|(_, r)| r.len() != size) {
                return Err(ConfigError::new(
                    format!("{path}[{i}]"),
                    format!(
                        "{what} must be {size}×{size} ({role}), got a row of {}",
                        row.len()
                    ),
                ));
            }
            matrix(path, rows, size, size)?
        }
    };
    quell_lqr::check_weight(what, m.as_ref(), strict)
        .map_err(|e| ConfigError::new(path, e.to_string()))?;
    Ok(m)
}

/// x(0) from the config: as given (2n entries), a mode alone scaled to a
/// peak displacement, or the static deflection at rest.
fn initial_state(
    given: &InitialState,
    model: &Model,
    static_state: Option<Vec<f64>>,
) -> Result<Vec<f64>, ConfigError> {
    let path = "simulation.initial_state";
    let (n, states) = (model.coordinates(), model.states());
    match given {
        InitialState::State(x) => {
            if x.len() != states {
                return Err(ConfigError::new(
                    path,
                    if model.modal {
                        format!(
                            "needs {states} entries (the {n} modal coordinates η then their rates η̇), got {}",
                            x.len()
                        )
                    } else {
                        format!(
                            "needs {states} entries (n displacements then n velocities), got {}",
                            x.len()
                        )
                    },
                ));
            }
            if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                return Err(ConfigError::new(
                    format!("{path}[{i}]"),
                    format!("must be finite, got {}", x[i]),
                ));
            }
            Ok(x.clone())
        }
        InitialState::Mode {
            mode,
            peak_displacement,
        } => {
            let modes = model.modes.ncols();
            if *mode == 0 || *mode > modes {
                return Err(ConfigError::new(
                    format!("{path}.mode"),
                    format!("must be a mode in 1 … {modes}, got {mode}"),
                ));
            }
            if !(peak_displacement.is_finite() && *peak_displacement != 0.0) {
                return Err(ConfigError::new(
                    format!("{path}.peak_displacement"),
                    format!("must be finite and non-zero, got {peak_displacement}"),
                ));
            }
            let i = mode - 1;
            let w = model.mode_displacements.col(i);
            let peak = (0..w.nrows()).map(|r| w[r].abs()).fold(0.0, f64::max);
            if peak == 0.0 {
                return Err(ConfigError::new(
                    format!("{path}.mode"),
                    format!("mode {mode} has no displacement at the displacement outputs"),
                ));
            }
            let scale = peak_displacement / peak;
            let mut x = vec![0.0; states];
            for (r, xr) in x.iter_mut().take(n).enumerate() {
                *xr = scale * model.modes[(r, i)];
            }
            Ok(x)
        }
        InitialState::StaticLoad { static_load } => {
            if !static_load.force.is_finite() {
                return Err(ConfigError::new(
                    format!("{path}.static_load.force"),
                    format!("must be finite, got {}", static_load.force),
                ));
            }
            let q = static_state
                .ok_or_else(|| ConfigError::new(path, "the plant computed no static deflection"))?;
            let mut x = q;
            x.resize(states, 0.0);
            Ok(x)
        }
    }
}

/// Most DOFs `"all"` takes (every mode of an FE model, in modal
/// coordinates; the DOFs with mass when some have none).
pub use quell_plant::fe::MAX_ALL_MODES;

/// The plant config of the validation model: the same structure with
/// N modes (a per-mode damping list extended by its last ratio); `dofs`
/// is the FE model's size, for `"all"`. Chains, second-order plants and
/// unreduced FE models are their own full model: an error.
fn validation_plant(
    plant: &PlantConfig,
    v: &ValidationConfig,
    dofs: usize,
) -> Result<PlantConfig, ConfigError> {
    let full = |what: &str| {
        ConfigError::new(
            "validation",
            format!(
                "{what} is already its own full model: there are no truncated modes to put back"
            ),
        )
    };
    let (kept, out) = match plant {
        PlantConfig::Chain(_) => return Err(full("a chain")),
        PlantConfig::SecondOrder(_) => return Err(full("a second_order plant")),
        PlantConfig::FeModel(f) if f.modes.is_none() => return Err(full("an unreduced fe_model")),
        PlantConfig::Beam(b) => (b.modes, plant.clone()),
        PlantConfig::Plate(p) => (p.modes, plant.clone()),
        PlantConfig::FeModel(f) => (f.modes.unwrap_or(dofs), plant.clone()),
    };
    let big = match v.modes {
        ValidationModes::Count(n) => n,
        ValidationModes::All => match plant {
            PlantConfig::FeModel(_) if dofs <= MAX_ALL_MODES => dofs,
            PlantConfig::FeModel(_) => {
                return Err(ConfigError::new(
                    "validation.modes",
                    format!("\"all\" takes at most {MAX_ALL_MODES} DOFs, the model has {dofs}"),
                ))
            }
            _ => {
                return Err(ConfigError::new(
                    "validation.modes",
                    "\"all\" is for an fe_model; give a beam's or a plate's number of modes",
                ))
            }
        },
    };
    if big <= kept {
        return Err(ConfigError::new(
            "validation.modes",
            format!("must be more than the {kept} modes the controller is designed on, got {big}"),
        ));
    }
    if big > dofs {
        return Err(ConfigError::new(
            "validation.modes",
            format!("the structure has {dofs} DOFs (modes), got {big}"),
        ));
    }
    let extend = |d: &DampingRatio| match d {
        DampingRatio::PerMode(list) => {
            let mut l = list.clone();
            let last = l.last().copied().unwrap_or(0.0);
            l.resize(big, last);
            DampingRatio::PerMode(l)
        }
        uniform => uniform.clone(),
    };
    Ok(match out {
        PlantConfig::Beam(mut b) => {
            b.modes = big;
            b.damping_ratio = extend(&b.damping_ratio);
            PlantConfig::Beam(b)
        }
        PlantConfig::Plate(mut p) => {
            p.modes = big;
            p.damping_ratio = extend(&p.damping_ratio);
            PlantConfig::Plate(p)
        }
        PlantConfig::FeModel(mut f) => {
            f.modes = Some(big);
            f.damping_ratio = f.damping_ratio.as_ref().map(extend);
            PlantConfig::FeModel(f)
        }
        other => other,
    })
}
