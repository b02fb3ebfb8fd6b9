//! The paper's experiment in simulation: every method on every scenario, runs split
//! over both directions, outcomes measured by the simulator, with result files and
//! pictures (bird's-eye cost maps with trajectories, LaC camera strips).

pub mod e2map;
pub mod method;
pub mod output;
pub mod pictures;
pub mod plan;
pub mod runner;
pub mod success;
pub mod sweep;
pub mod sweep_plot;
pub mod sweep_summary;

pub use method::Method;
pub use plan::{ExperimentResult, format_table, run_experiment};
pub use runner::{RunConfig, RunResult, run_once};
