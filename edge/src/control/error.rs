//! Typed errors of the controller: bad configuration and bad per-call input (cost grid,
//! robot state, path, goal), each naming the offending value.

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControlError {
    #[error("invalid MPPI config: {field} = {value} ({reason})")]
    InvalidConfig { field: &'static str, value: f64, reason: &'static str },
    #[error("cost grid has {actual} cells but its geometry {width}x{height} needs {expected}")]
    CostGridSize { width: usize, height: usize, expected: usize, actual: usize },
    #[error("cost grid geometry is invalid: {0}")]
    CostGridGeometry(&'static str),
    #[error("robot state has a non-finite {0}")]
    NonFiniteState(&'static str),
    #[error("path point {index} is not finite: ({x}, {y})")]
    NonFinitePath { index: usize, x: f64, y: f64 },
    #[error("goal is not finite: ({x}, {y}, {yaw:?})")]
    NonFiniteGoal { x: f64, y: f64, yaw: Option<f64> },
    #[error("could not build a rayon pool of {threads} threads: {message}")]
    ThreadPool { threads: usize, message: String },
}
