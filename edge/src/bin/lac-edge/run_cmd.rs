//! `lac-edge run --config edge.toml`: loads the configuration, applies command-line
//! overrides, sets up the tokio runtime, and runs the edge until a signal (logging is set
//! up in `main` for every command).

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::run::config::{Overrides, RunConfig};
use crate::run::ros2::config::Ros2Overrides;
use crate::run::shell;

#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Configuration file (TOML); see `deploy/edge.example.toml`.
    #[arg(long)]
    pub config: PathBuf,
    /// Robot id (replaces `robot_id`).
    #[arg(long)]
    pub robot_id: Option<String>,
    /// Zenoh endpoint to connect to, e.g. `tcp/10.0.0.2:7447` (repeatable; replaces
    /// `zenoh.connect`).
    #[arg(long)]
    pub connect: Vec<String>,
    /// Zenoh endpoint to listen on (repeatable; replaces `zenoh.listen`).
    #[arg(long)]
    pub listen: Vec<String>,
    /// Map snapshot file (replaces `snapshot.path`).
    #[arg(long)]
    pub snapshot: Option<PathBuf>,
    /// Record the run to this MCAP file (replaces `record.path`): every core input for
    /// exact replay, the camera, transforms and the edge's outputs; finished on
    /// SIGINT/SIGTERM.
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Serve the local HTTP endpoint (`/healthz`, `/status`, `/hazards`, `/metrics`) on
    /// this address, e.g. `127.0.0.1:9090`, or `off` (replaces the `[http]` table).
    #[arg(long, env = "LAC_EDGE_HTTP", value_name = "LISTEN")]
    pub http: Option<String>,
    /// Speak ROS 2 over zenoh: `rmw_zenoh` or `bridge` (zenoh-bridge-ros2dds) turns
    /// `[ros2]` on in that convention, `off` turns it off.
    #[arg(long, value_name = "CONVENTION")]
    pub ros2: Option<String>,
    /// ROS domain id (replaces `ros2.domain_id`).
    #[arg(long)]
    pub ros2_domain_id: Option<u32>,
    /// ROS namespace (replaces `ros2.namespace`).
    #[arg(long)]
    pub ros2_namespace: Option<String>,
    /// Only publish the cost map and markers: LaC's planner and controller off (Nav2
    /// drives); sets `ros2.costmap_only`.
    #[arg(long)]
    pub costmap_only: bool,
    /// Check the configuration, print it with every default filled in, and exit.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: RunArgs) -> anyhow::Result<()> {
    let mut config = RunConfig::load(&args.config)?;
    config.apply(Overrides {
        robot_id: args.robot_id,
        connect: args.connect,
        listen: args.listen,
        snapshot: args.snapshot,
        record: args.record,
        http: args.http,
        ros2: Ros2Overrides {
            convention: args.ros2,
            domain_id: args.ros2_domain_id,
            namespace: args.ros2_namespace,
            costmap_only: args.costmap_only,
        },
    })?;
    config.validate().with_context(|| format!("config {}", args.config.display()))?;
    if args.check {
        print!("{}", toml::to_string(&config).context("cannot print the configuration")?);
        return Ok(());
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .thread_name("lac-edge-io")
        .enable_all()
        .build()
        .context("cannot start the tokio runtime")?;
    runtime.block_on(shell::run(config))
}
