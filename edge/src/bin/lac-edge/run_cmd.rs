//! `lac-edge run --config edge.toml`: loads the configuration, applies command-line
//! overrides, sets up the tokio runtime, and runs the edge until a signal (logging is set
//! up in `main` for every command).

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use crate::run::config::{Overrides, RunConfig};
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
    /// Serve the local HTTP endpoint (`/healthz`, `/status`, `/hazards`, `/metrics`) on
    /// this address, e.g. `127.0.0.1:9090`, or `off` (replaces the `[http]` table).
    #[arg(long, env = "LAC_EDGE_HTTP", value_name = "LISTEN")]
    pub http: Option<String>,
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
        http: args.http,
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
