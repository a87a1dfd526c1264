//! `search`: the strategy, its settings and the budget, one JSON object
//! (`{"strategy": "ga", "population": 20, "max_evaluations": 500}`) read
//! into [`SearchSection`] with the JSON path of every error.
//!
//! The config's other fields are read by `parse`; both use `path`'s helpers.

use quell_search::{GaParams, RandomParams};
use serde::de::Deserializer;
use serde::{Deserialize, Serialize};

use super::path::at;
use crate::ConfigError;

/// `search`: the strategy with its settings, and the budget every strategy
/// gets from the executor (`max_evaluations`, `time_limit_s`, `target_cost`).
///
/// In JSON it is one object: `{"strategy": "ga", "population": 20,
/// "max_evaluations": 500}`; `parse_search` reads it with JSON paths.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchSection {
    /// The strategy and its own settings.
    pub strategy: SearchConfig,
    /// The shared budget.
    pub budget: BudgetConfig,
}

/// The budget of a search: each limit, when given, stops any strategy.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BudgetConfig {
    /// Stop after this many distinct placements (≥ 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_evaluations: Option<usize>,
    /// Stop after the first batch that ends past this wall-clock time (s, > 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit_s: Option<f64>,
    /// Stop as soon as the best J is at least as good as this (criterion units).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_cost: Option<f64>,
}

/// The budget's field names, as they appear in `search`.
pub const BUDGET_FIELDS: [&str; 3] = ["max_evaluations", "time_limit_s", "target_cost"];

impl Serialize for SearchSection {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error;
        let mut v = serde_json::to_value(&self.strategy).map_err(S::Error::custom)?;
        let budget = serde_json::to_value(self.budget).map_err(S::Error::custom)?;
        if let (Some(map), serde_json::Value::Object(extra)) = (v.as_object_mut(), budget) {
            map.extend(extra);
        }
        v.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for SearchSection {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let value = serde_json::Value::deserialize(deserializer)?;
        parse_search(value).map_err(D::Error::custom)
    }
}

/// The search strategy, tagged by `"strategy"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "strategy", rename_all = "snake_case")]
pub enum SearchConfig {
    /// Every placement.
    Exhaustive(ExhaustiveConfig),
    /// `samples` distinct placements at random.
    Random(RandomParams),
    /// The genetic algorithm.
    Ga(GaParams),
    /// Greedy forward selection, then 1-swap local search.
    Greedy(GreedyConfig),
    /// Branch and bound with the modal or the monotone bound: the proved optimum.
    BranchAndBound(BranchAndBoundConfig),
}

/// Settings of branch and bound (none: the budget is the executor's).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BranchAndBoundConfig {}

/// Settings of the greedy search (none).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GreedyConfig {}

/// Settings of the exhaustive search (none yet).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExhaustiveConfig {}

/// The strategies, as `"strategy"` names them.
const STRATEGIES: &str = "`exhaustive`, `random`, `ga`, `greedy`, `branch_and_bound`";

/// The `search` object: `"strategy"`, the budget, then that strategy's settings.
pub(super) fn parse_search(value: serde_json::Value) -> Result<SearchSection, ConfigError> {
    let serde_json::Value::Object(mut map) = value else {
        return Err(ConfigError::new(
            "search",
            format!(
                "must be an object with a \"strategy\" field (one of {STRATEGIES}), got {value}"
            ),
        ));
    };
    let strategy = match map.remove("strategy") {
        None => {
            return Err(ConfigError::new(
                "search",
                format!("missing field `strategy` (one of {STRATEGIES})"),
            ))
        }
        Some(serde_json::Value::String(s)) => s,
        Some(other) => {
            return Err(ConfigError::new(
                "search.strategy",
                format!("must be a string, one of {STRATEGIES}; got {other}"),
            ))
        }
    };
    let mut budget = serde_json::Map::new();
    for field in BUDGET_FIELDS {
        if let Some(v) = map.remove(field) {
            budget.insert(field.to_string(), v);
        }
    }
    let budget: BudgetConfig = at("search", serde_json::Value::Object(budget))?;
    let rest = serde_json::Value::Object(map);
    let strategy = match strategy.as_str() {
        "exhaustive" => SearchConfig::Exhaustive(at("search", rest)?),
        "random" => SearchConfig::Random(at("search", rest)?),
        "ga" => SearchConfig::Ga(at("search", rest)?),
        "greedy" => SearchConfig::Greedy(at("search", rest)?),
        "branch_and_bound" => SearchConfig::BranchAndBound(at("search", rest)?),
        other => {
            return Err(ConfigError::new(
                "search.strategy",
                format!("unknown strategy `{other}`, expected one of {STRATEGIES}"),
            ))
        }
    };
    Ok(SearchSection { strategy, budget })
}
