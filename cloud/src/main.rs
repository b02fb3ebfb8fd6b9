//! `lac-cloud`: `serve` runs the hazard-reasoning service (zenoh + HTTP); `reason` runs one
//! reasoning cycle on a JPEG from the command line and prints the report JSON.

use anyhow::Context;
use clap::{Parser, Subcommand};
use lac_cloud::config::{BackendKind, CloudConfig};
use lac_cloud::metrics::Metrics;
use lac_cloud::service::{RunningCloud, build_backend};
use lac_cloud::state::FleetState;
use lac_shared::KeyframeRequest;
use lac_shared::process::ShutdownSignals;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Parser)]
#[command(name = "lac-cloud", version, about = "LaC hazard-reasoning service")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Backend {
    Openai,
    SceneOracle,
    Replay,
}

#[derive(Subcommand)]
enum Command {
    /// Serve keyframe queries over zenoh and the HTTP API and dashboard.
    Serve {
        /// Configuration file (TOML); defaults apply when omitted.
        #[arg(long)]
        config: Option<PathBuf>,
        /// OpenAI-compatible base URL, e.g. http://localhost:8000/v1.
        #[arg(long, env = "OPENAI_BASE_URL")]
        base_url: Option<String>,
        /// Reasoning backend (overrides the config).
        #[arg(long, value_enum)]
        backend: Option<Backend>,
        /// HTTP listen address (overrides the config).
        #[arg(long)]
        http_listen: Option<std::net::SocketAddr>,
    },
    /// Reason about one image and print the hazard report JSON.
    Reason {
        /// The keyframe, a JPEG file.
        #[arg(long)]
        image: PathBuf,
        /// Hazardous objects of the previous keyframe, comma separated.
        #[arg(long)]
        prev: Option<String>,
        #[arg(long)]
        config: Option<PathBuf>,
        #[arg(long, env = "OPENAI_BASE_URL")]
        base_url: Option<String>,
        #[arg(long)]
        reasoner_model: Option<String>,
        #[arg(long)]
        evaluator_model: Option<String>,
        /// Print compact single-line JSON (default: indented).
        #[arg(long)]
        json: bool,
    },
}

fn load_config(path: Option<&PathBuf>, base_url: Option<String>) -> anyhow::Result<CloudConfig> {
    let mut config = match path {
        Some(path) => CloudConfig::load(path)?,
        None => CloudConfig::default(),
    };
    if let Some(url) = base_url.filter(|u| !u.trim().is_empty()) {
        config.vlm.base_url = url;
    }
    Ok(config)
}

async fn serve(
    mut config: CloudConfig,
    backend: Option<Backend>,
    http_listen: Option<std::net::SocketAddr>,
) -> anyhow::Result<()> {
    if let Some(backend) = backend {
        config.reasoning.backend = match backend {
            Backend::Openai => BackendKind::Openai,
            Backend::SceneOracle => BackendKind::SceneOracle,
            Backend::Replay => BackendKind::Replay,
        };
    }
    if let Some(addr) = http_listen {
        config.http.listen = addr;
    }
    config.validate()?;
    // Registered before start-up, so a signal during it is a clean stop too.
    let mut signals = ShutdownSignals::new().context("cannot watch SIGTERM and SIGINT")?;
    let cloud = RunningCloud::start(config).await.context("cannot start the cloud")?;
    let signal = signals.next().await;
    tracing::info!("{signal} received, shutting down");
    cloud.shutdown().await;
    Ok(())
}

async fn reason_once(
    mut config: CloudConfig,
    image: PathBuf,
    prev: Option<String>,
    reasoner_model: Option<String>,
    evaluator_model: Option<String>,
) -> anyhow::Result<lac_shared::HazardReport> {
    if let Some(model) = reasoner_model {
        config.reasoning.openai.reasoner.model = model;
    }
    if let Some(model) = evaluator_model {
        config.reasoning.openai.evaluator.model = model;
    }
    config.validate()?;
    let jpeg = std::fs::read(&image).with_context(|| format!("cannot read {}", image.display()))?;
    let keyframe = KeyframeRequest {
        robot_id: "cli".into(),
        seq: 0,
        stamp: 0.0,
        jpeg,
        previous_labels: prev
            .map(|p| {
                p.split(',').map(str::trim).filter(|l| !l.is_empty()).map(str::to_owned).collect()
            })
            .unwrap_or_default(),
        annotations: Vec::new(),
        sign_texts: Vec::new(),
    };
    keyframe
        .validate(&config.limits)
        .with_context(|| format!("{} is not a usable keyframe", image.display()))?;
    let metrics = Arc::new(Metrics::new());
    let fleet = Arc::new(FleetState::new(config.service.fleet_limits(), metrics.clone()));
    let backend = build_backend(&config, metrics, fleet)?;
    Ok(backend.reason(&keyframe).await?)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // `reason` keeps stderr for its one-line error unless RUST_LOG asks for more.
    lac_shared::process::init_logging(match cli.command {
        Command::Serve { .. } => "info,zenoh=warn",
        Command::Reason { .. } => "off",
    });
    let runtime = match tokio::runtime::Builder::new_multi_thread().enable_all().build() {
        Ok(runtime) => runtime,
        Err(e) => {
            eprintln!("error: cannot start the async runtime: {e}");
            return ExitCode::from(2);
        }
    };
    match cli.command {
        Command::Serve { config, base_url, backend, http_listen } => {
            let result = runtime.block_on(async {
                let config = load_config(config.as_ref(), base_url)?;
                serve(config, backend, http_listen).await
            });
            match result {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e:#}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Reason {
            image,
            prev,
            config,
            base_url,
            reasoner_model,
            evaluator_model,
            json,
        } => {
            let result = runtime.block_on(async {
                let config = load_config(config.as_ref(), base_url)?;
                reason_once(config, image, prev, reasoner_model, evaluator_model).await
            });
            match result {
                Ok(report) => {
                    let text = if json {
                        serde_json::to_string(&report)
                    } else {
                        serde_json::to_string_pretty(&report)
                    };
                    match text {
                        Ok(text) => {
                            println!("{text}");
                            ExitCode::SUCCESS
                        }
                        Err(e) => {
                            eprintln!("error: cannot print the report: {e}");
                            ExitCode::from(2)
                        }
                    }
                }
                Err(e) => {
                    eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
                    ExitCode::from(2)
                }
            }
        }
    }
}
