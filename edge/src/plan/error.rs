//! Errors of the planner: bad grids, bad cells and bad configuration, each naming the
//! offending value so a caller can report it.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    #[error("cost grid has {got} cells, the geometry needs {expected} ({width}x{height})")]
    CostsLength { expected: usize, got: usize, width: usize, height: usize },
    #[error(
        "grid of {width}x{height} cells is empty or too large for the planner (max {max} cells)"
    )]
    GridSize { width: usize, height: usize, max: usize },
    #[error("cell {index} has cost {value}; costs must lie in [0, 1] (NaN marks an unknown cell)")]
    InvalidCost { index: usize, value: f32 },
    #[error("cell index {index} is outside the grid of {len} cells")]
    IndexOutOfGrid { index: usize, len: usize },
    #[error("{what} cell ({x}, {y}) is outside the {width}x{height} grid")]
    CellOutOfGrid { what: &'static str, x: usize, y: usize, width: usize, height: usize },
    #[error("a window shift by ({dx}, {dy}) cells moves the goal out of the {width}x{height} grid")]
    GoalLeftWindow { dx: i64, dy: i64, width: usize, height: usize },
    #[error("no passable cell within {radius} cells of ({x}, {y})")]
    NoFreeCell { x: usize, y: usize, radius: usize },
    #[error("invalid planner configuration: {field} {reason}")]
    InvalidConfig { field: &'static str, reason: String },
}
