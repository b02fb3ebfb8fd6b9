//! Command line of `lac-sim`: one subcommand per file.

mod experiment;
mod render;
mod render_bench;
mod serve;
mod sweep;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "lac-sim", version, about = "LaC simulator")]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The paper's experiment: every method on every scenario, success table, results and pictures.
    Experiment(experiment::ExperimentArgs),
    /// Runs of one scenario file with one method; also writes the final map layers.
    Run(experiment::RunArgs),
    /// Every method's success rate against sigma scale, temperature T, VLM latency and each
    /// perception error parameter (table, sweep.json and one plot per parameter).
    Sweep(sweep::SweepArgs),
    /// Render one camera frame of a scenario at a time and write PNGs to a directory.
    Render(render::RenderArgs),
    /// Measure render times along a route.
    RenderBench(render_bench::BenchArgs),
    /// Serve a scenario in real time over zenoh as a robot for `lac-edge run`, with an HTTP status.
    Serve(serve::ServeArgs),
}

impl Cli {
    pub fn run(self) -> anyhow::Result<()> {
        match self.command {
            Command::Experiment(a) => experiment::experiment(a),
            Command::Run(a) => experiment::run(a),
            Command::Sweep(a) => sweep::run(a),
            Command::Render(a) => render::run(a),
            Command::RenderBench(a) => render_bench::run(a),
            Command::Serve(a) => serve::run(a),
        }
    }
}

/// Parses "x,y,yaw_deg".
pub fn parse_pose(s: &str) -> Result<lac_sim::Pose2, String> {
    let parts: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|e| format!("{p:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match parts.as_slice() {
        [x, y, yaw] if parts.iter().all(|v| v.is_finite()) => {
            Ok(lac_sim::Pose2::new(*x, *y, yaw.to_radians()))
        }
        _ => Err("expected three finite numbers: x,y,yaw_deg".to_string()),
    }
}
