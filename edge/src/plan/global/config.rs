//! Configuration of the coarse global layer (`[planner.global]`): its grid, the price of
//! cells it has never seen, when its route is searched again and how the window's subgoal
//! is chosen and held.

use serde::{Deserialize, Serialize};

use crate::plan::PlanError;

/// Most cells the coarse grid may hold (16 MB of `f32` costs).
pub const MAX_COARSE_CELLS: usize = 4_000_000;

/// Parameters of the coarse global layer. Defaults: on, 0.2 m cells over a 100 m square
/// centred where the map started, unknown cells priced 0.1, a route search every second,
/// engaged for goals at least 3 m beyond the window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GlobalRouteConfig {
    /// Feed the coarse grid and plan to a subgoal when the goal lies outside the window.
    /// Goals inside the window are planned exactly as without the layer.
    pub enabled: bool,
    /// Metres per coarse cell.
    pub resolution_m: f64,
    /// Side of the square the coarse grid covers, centred on the first map window.
    pub size_m: f64,
    /// Cost (in [0, 1]) of a coarse cell the window has never covered with known cells.
    pub unknown_cost: f32,
    /// Seconds between route searches; a new goal, a blocked route or a route that no
    /// longer starts near the robot are searched at once.
    pub replan_interval_s: f64,
    /// The subgoal lies at least this far inside the window's edge.
    pub margin_m: f64,
    /// The subgoal is snapped to the nearest window cell with a planning cost below this.
    pub subgoal_max_cost: f32,
    /// The held subgoal is replaced once the new candidate lies this far from it.
    pub hold_distance_m: f64,
    /// The held subgoal is replaced once it lies this far from the current route.
    pub route_deviation_m: f64,
    /// Only goals at least this far outside the window (metres beyond its edge) use the
    /// layer; nearer ones are clamped to the window as without it. The default 3 m keeps
    /// the paper's scenarios (goals at most 2.4 m beyond the experiment's 12 m window)
    /// planned exactly as before the layer existed.
    pub engage_beyond_m: f64,
    /// Pool the map's prior (`[map.obstacle] prior_map_yaml`, a floor plan) into the coarse
    /// grid's unknown cells at the start, so the route knows walls the window has not seen.
    pub seed_from_prior: bool,
}

impl Default for GlobalRouteConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            resolution_m: 0.2,
            size_m: 100.0,
            unknown_cost: 0.1,
            replan_interval_s: 1.0,
            margin_m: 1.0,
            subgoal_max_cost: 0.5,
            hold_distance_m: 2.0,
            route_deviation_m: 1.0,
            engage_beyond_m: 3.0,
            seed_from_prior: true,
        }
    }
}

impl GlobalRouteConfig {
    /// Cells per side of the coarse grid.
    pub fn cells_per_side(&self) -> usize {
        (self.size_m / self.resolution_m).ceil().max(1.0) as usize
    }

    /// Checks ranges; the error names the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |field, reason: String| Err(PlanError::InvalidConfig { field, reason });
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        if !positive(self.resolution_m) {
            return bad("global.resolution_m", format!("must be > 0, got {}", self.resolution_m));
        }
        if !positive(self.size_m) {
            return bad("global.size_m", format!("must be > 0, got {}", self.size_m));
        }
        let side = self.size_m / self.resolution_m;
        if side * side > MAX_COARSE_CELLS as f64 {
            return bad(
                "global.size_m",
                format!(
                    "{} m at {} m per cell needs {:.0} cells, more than {MAX_COARSE_CELLS}",
                    self.size_m,
                    self.resolution_m,
                    side * side
                ),
            );
        }
        if !(0.0..1.0).contains(&self.unknown_cost) {
            return bad(
                "global.unknown_cost",
                format!("must lie in [0, 1), got {}", self.unknown_cost),
            );
        }
        if !(self.subgoal_max_cost > 0.0 && self.subgoal_max_cost <= 1.0) {
            return bad(
                "global.subgoal_max_cost",
                format!("must lie in (0, 1], got {}", self.subgoal_max_cost),
            );
        }
        for (field, v) in [
            ("global.replan_interval_s", self.replan_interval_s),
            ("global.margin_m", self.margin_m),
            ("global.hold_distance_m", self.hold_distance_m),
            ("global.route_deviation_m", self.route_deviation_m),
            ("global.engage_beyond_m", self.engage_beyond_m),
        ] {
            if !non_negative(v) {
                return bad(field, format!("must be finite and >= 0, got {v}"));
            }
        }
        Ok(())
    }
}
