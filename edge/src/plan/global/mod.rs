//! The coarse global layer, Nav2's global costmap beside the rolling window's local one:
//! a world-fixed coarse grid max-pooled from the window's planning cost as the robot
//! moves, an A* route on it, and the window subgoal on that route for goals beyond it.

mod coarse;
mod config;
mod layer;
mod prior_seed;
mod route;

pub use coarse::CoarseGrid;
pub use config::{GlobalRouteConfig, MAX_COARSE_CELLS};
pub use layer::{CoarseRoute, GlobalRoute, Subgoal};
pub use prior_seed::PriorCost;
pub use route::{RouteCells, search_route};
