//! Planner configuration: the cost weight, what counts as impassable, how diagonal steps
//! pass obstacle corners, and an optional per-call expansion budget.

use serde::{Deserialize, Serialize};

use super::PlanError;
use super::global::GlobalRouteConfig;

/// When a diagonal step between two passable cells is refused because of the two cells
/// beside it (the orthogonal neighbours it passes between).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CornerRule {
    /// Refused only when both side cells are impassable: the path never squeezes through
    /// the zero-width gap between two diagonally touching obstacles, but may graze a corner.
    #[default]
    NoSqueeze,
    /// Refused when either side cell is impassable: the path never cuts an obstacle corner.
    NoCornerCut,
}

/// Parameters of the planner graph and search. Defaults: `cost_weight` 10, lethal at 1.0,
/// unknown cells impassable, [`CornerRule::NoSqueeze`], no expansion budget.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// `w` in the edge cost `length x (1 + w x cost)`; 0 plans shortest geometric paths.
    pub cost_weight: f64,
    /// Cells whose cost is at or above this value are impassable (in (0, 1]).
    pub lethal_cost: f32,
    /// Cost given to unknown (NaN) cells; `None` makes them impassable.
    pub unknown_cost: Option<f32>,
    /// How diagonal steps pass impassable side cells.
    pub corner_rule: CornerRule,
    /// Most vertex expansions one `compute` call may do before it returns
    /// `PlanOutcome::Incomplete`; the next call resumes. `None`: no budget (a call always
    /// finishes, bounded by twice the number of cells).
    pub max_expansions: Option<usize>,
    /// The coarse global layer for goals outside the rolling window (`[planner.global]`).
    pub global: GlobalRouteConfig,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            cost_weight: 10.0,
            lethal_cost: 1.0,
            unknown_cost: None,
            corner_rule: CornerRule::default(),
            max_expansions: None,
            global: GlobalRouteConfig::default(),
        }
    }
}

impl PlannerConfig {
    /// Checks ranges: finite non-negative weight, lethal cost in (0, 1], unknown cost in
    /// [0, 1], a budget of at least one expansion.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |field, reason: String| Err(PlanError::InvalidConfig { field, reason });
        if !(self.cost_weight.is_finite() && self.cost_weight >= 0.0) {
            return bad(
                "cost_weight",
                format!("must be finite and >= 0, got {}", self.cost_weight),
            );
        }
        if !(self.lethal_cost > 0.0 && self.lethal_cost <= 1.0) {
            return bad("lethal_cost", format!("must lie in (0, 1], got {}", self.lethal_cost));
        }
        if let Some(c) = self.unknown_cost
            && !(0.0..=1.0).contains(&c)
        {
            return bad("unknown_cost", format!("must lie in [0, 1], got {c}"));
        }
        if self.max_expansions == Some(0) {
            return bad("max_expansions", "must be at least 1 when set".to_string());
        }
        self.global.validate()
    }
}
