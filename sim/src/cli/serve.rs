//! `lac-sim serve`: the simulator as a real-time robot on zenoh for a separate
//! `lac-edge run`, with its run state over HTTP.

use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::{Context, anyhow};
use clap::Args;
use lac_shared::ZenohMode;
use lac_sim::Scenario;
use lac_sim::serve::{ServeConfig, ServeOptions};

#[derive(Debug, Args)]
pub struct ServeArgs {
    /// Scenario file (.toml) or built-in name.
    #[arg(long, env = "LAC_SIM_SCENARIO")]
    scenario: String,
    /// Route name or index.
    #[arg(long, env = "LAC_SIM_ROUTE", default_value = "0")]
    route: String,
    /// Simulated seconds per wall second [config: realtime_factor, default 1].
    #[arg(long, env = "LAC_SIM_REALTIME_FACTOR")]
    realtime_factor: Option<f64>,
    /// Serve configuration file (TOML; see docs/sim-serve.md).
    #[arg(long, env = "LAC_SIM_CONFIG")]
    config: Option<PathBuf>,
    /// HTTP status server address [config: http.listen, default 127.0.0.1:8090].
    #[arg(long, env = "LAC_SIM_HTTP")]
    http: Option<SocketAddr>,
    /// Zenoh endpoint to connect to, e.g. tcp/edge:7447 (repeatable; env: comma-separated).
    #[arg(long = "zenoh-connect", env = "LAC_SIM_ZENOH_CONNECT", value_delimiter = ',')]
    zenoh_connect: Vec<String>,
    /// Zenoh endpoint to listen on, e.g. tcp/0.0.0.0:7448 (repeatable; env: comma-separated).
    #[arg(long = "zenoh-listen", env = "LAC_SIM_ZENOH_LISTEN", value_delimiter = ',')]
    zenoh_listen: Vec<String>,
    /// Zenoh mode: peer, client or router.
    #[arg(long = "zenoh-mode", env = "LAC_SIM_ZENOH_MODE", value_parser = parse_mode)]
    zenoh_mode: Option<ZenohMode>,
    /// Robot id in the keys [default go1].
    #[arg(long, env = "LAC_SIM_ROBOT_ID")]
    robot_id: Option<String>,
    /// Key prefix [default lac].
    #[arg(long, env = "LAC_SIM_KEY_PREFIX")]
    key_prefix: Option<String>,
    /// Camera frame rate, Hz of simulated time [default 10].
    #[arg(long, env = "LAC_SIM_CAMERA_RATE_HZ")]
    camera_rate_hz: Option<f64>,
    /// Stop the robot when no command came for this long, simulated seconds [default 0.5].
    #[arg(long, env = "LAC_SIM_CMD_TIMEOUT_S")]
    cmd_timeout_s: Option<f64>,
    /// Do not publish the route goal to the edge.
    #[arg(long, env = "LAC_SIM_NO_GOAL")]
    no_goal: bool,
    /// Exit once the run finished (goal reached, collision or time limit).
    #[arg(long, env = "LAC_SIM_EXIT_ON_FINISH")]
    exit_on_finish: bool,
    /// Record the robot side of the run to this MCAP file [config: record].
    #[arg(long, env = "LAC_SIM_RECORD")]
    record: Option<PathBuf>,
}

fn parse_mode(s: &str) -> Result<ZenohMode, String> {
    match s {
        "peer" => Ok(ZenohMode::Peer),
        "client" => Ok(ZenohMode::Client),
        "router" => Ok(ZenohMode::Router),
        _ => Err(format!("{s:?}: expected peer, client or router")),
    }
}

/// A route by name, else by index.
fn route_index(scenario: &Scenario, spec: &str) -> anyhow::Result<usize> {
    if let Some(i) = scenario.routes.iter().position(|r| r.name == spec) {
        return Ok(i);
    }
    let names: Vec<&str> = scenario.routes.iter().map(|r| r.name.as_str()).collect();
    spec.parse::<usize>().ok().filter(|&i| i < scenario.routes.len()).ok_or_else(|| {
        anyhow!("scenario {} has no route {spec:?} (routes: {names:?})", scenario.name)
    })
}

impl ServeArgs {
    fn into_config(self) -> anyhow::Result<(ServeConfig, Self)> {
        let mut config = match &self.config {
            Some(path) => ServeConfig::load(path)?,
            None => ServeConfig::default(),
        };
        if let Some(v) = self.realtime_factor {
            config.realtime_factor = v;
        }
        if let Some(v) = self.http {
            config.http.listen = v;
        }
        if !self.zenoh_connect.is_empty() {
            config.zenoh.connect = self.zenoh_connect.clone();
        }
        if !self.zenoh_listen.is_empty() {
            config.zenoh.listen = self.zenoh_listen.clone();
        }
        if let Some(m) = self.zenoh_mode {
            config.zenoh.mode = m;
        }
        if let Some(v) = &self.robot_id {
            config.robot_id = v.clone();
        }
        if let Some(v) = &self.key_prefix {
            config.key_prefix = v.clone();
        }
        if let Some(v) = self.camera_rate_hz {
            config.camera_rate_hz = v;
        }
        if let Some(v) = self.cmd_timeout_s {
            config.cmd_timeout_s = v;
        }
        if let Some(v) = &self.record {
            config.record = Some(v.clone());
        }
        config.validate()?;
        Ok((config, self))
    }
}

pub fn run(args: ServeArgs) -> anyhow::Result<()> {
    let scenario = Scenario::load_or_builtin(&args.scenario)?;
    let route = route_index(&scenario, &args.route)?;
    let (config, args) = args.into_config()?;
    let options = ServeOptions {
        scenario,
        route,
        config,
        publish_goal: !args.no_goal,
        exit_on_finish: args.exit_on_finish,
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("lac-sim-serve")
        .build()
        .context("cannot start the async runtime")?;
    runtime.block_on(lac_sim::serve::run(options))
}
