//! Path planning on the fused cost grid: an incremental D* Lite (Koenig & Likhachev 2002)
//! over an 8-connected graph whose edge costs grow with the cells' hazard cost, so a
//! robot can replan cheaply as the map changes around it and as it moves.

mod config;
mod dstar_lite;
mod error;
mod forward;
pub mod global;
mod goal_bounds;
mod graph;
mod grid_file;
mod path;
mod potential;
mod queue;
mod raise;
mod search;
mod shift;
mod snap;
#[cfg(test)]
mod test_grids;
mod values;

pub use config::{CornerRule, PlannerConfig};
pub use dstar_lite::{DEFAULT_FRESH_FRACTION, DStarLite, PlanOutcome};
pub use error::PlanError;
pub use graph::{CostGraph, MAX_CELLS, NEIGHBOUR_OFFSETS};
pub use grid_file::{CostGridFile, GridFileError, MAX_FILE_CELLS, read_cost_grid};
pub use path::{path_cost, path_to_world};
pub use snap::{nearest_cell_below, nearest_free_cell, nearest_passable_cell};
