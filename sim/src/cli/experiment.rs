//! `lac-sim experiment` and `lac-sim run`: the paper's Table II experiment on the
//! built-in scenarios (or any scenario file), with result files and pictures.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use lac_reason::{OracleSettings, SceneOracle};
use lac_sim::Scenario;
use lac_sim::experiment::output::{experiment_json, write_experiment, write_layers};
use lac_sim::experiment::{Method, RunConfig, format_table, run_experiment};
use lac_sim::perception::PerceptionProfile;

#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// Comma-separated built-in scenario names or scenario files.
    #[arg(long, default_value = "danger_sign,dynamic_door,seated_chair")]
    pub scenarios: String,
    /// Comma-separated methods: the paper's geometric, e2map, lac, lac+e2map, and beyond
    /// it lac-reach, lac-reach+e2map (hazards that reach).
    #[arg(long, default_value = "geometric,e2map,lac,lac+e2map")]
    pub methods: String,
    /// Runs per scenario and method, alternating the scenario's routes.
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Directory for results.json and pictures.
    #[arg(long, default_value = "out/experiment")]
    pub out: PathBuf,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Run configuration (TOML, `RunConfig`); defaults when absent.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Modelled VLM latency per reasoning cycle (s).
    #[arg(long)]
    pub vlm_latency_s: Option<f64>,
    /// Perception errors: `perfect`, `realistic` or a profile file (TOML); the run
    /// configuration's (perfect unless it sets one) when absent.
    #[arg(long)]
    pub perception: Option<String>,
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// A scenario file (or a built-in name).
    #[arg(long)]
    pub scenario: String,
    #[arg(long, default_value = "lac")]
    pub method: String,
    #[arg(long, default_value_t = 2)]
    pub runs: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value = "out/run")]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Perception errors: `perfect`, `realistic` or a profile file (TOML).
    #[arg(long)]
    pub perception: Option<String>,
    /// Record each run to an MCAP file (run k > 0 to `<stem>_run<k>.mcap`).
    #[arg(long)]
    pub record: Option<PathBuf>,
}

/// The run configuration with the perception profile named on the command line.
pub(super) fn with_perception(
    mut config: RunConfig,
    arg: Option<&str>,
) -> anyhow::Result<RunConfig> {
    if let Some(arg) = arg {
        config.perception = PerceptionProfile::from_arg(arg)?;
    }
    Ok(config)
}

pub(super) fn load_config(path: Option<&PathBuf>) -> anyhow::Result<RunConfig> {
    match path {
        None => Ok(RunConfig::default()),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("parsing {}", p.display()))
        }
    }
}

pub(super) fn parse_list<T>(
    s: &str,
    f: impl Fn(&str) -> Result<T, String>,
) -> anyhow::Result<Vec<T>> {
    s.split(',')
        .filter(|p| !p.trim().is_empty())
        .map(|p| f(p.trim()).map_err(anyhow::Error::msg))
        .collect()
}

pub fn experiment(a: ExperimentArgs) -> anyhow::Result<()> {
    let scenarios =
        parse_list(&a.scenarios, |s| Scenario::load_or_builtin(s).map_err(|e| e.to_string()))?;
    let methods = parse_list(&a.methods, Method::parse)?;
    let mut config = with_perception(load_config(a.config.as_ref())?, a.perception.as_deref())?;
    if let Some(l) = a.vlm_latency_s {
        config.vlm_latency_s = l;
    }
    let oracle = SceneOracle::from_settings(OracleSettings::default(), std::path::Path::new("."))?;
    let result = run_experiment(&scenarios, &methods, a.runs, a.seed, &config, &oracle)?;
    write_experiment(&a.out, &result, &scenarios, &config.perception)?;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&experiment_json(&result, &config.perception)?)?
        );
    } else {
        print!("{}", format_table(&result));
        println!(
            "{} runs in {:.1} s wall time; results and pictures in {}",
            result.runs.len(),
            result.wall_time_s,
            a.out.display()
        );
    }
    Ok(())
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let scenario = Scenario::load_or_builtin(&a.scenario)?;
    let method = Method::parse(&a.method).map_err(anyhow::Error::msg)?;
    let mut config = with_perception(load_config(a.config.as_ref())?, a.perception.as_deref())?;
    config.record = a.record.clone();
    let oracle = SceneOracle::from_settings(OracleSettings::default(), std::path::Path::new("."))?;
    let scenarios = [scenario];
    let result = run_experiment(&scenarios, &[method], a.runs, a.seed, &config, &oracle)?;
    write_experiment(&a.out, &result, &scenarios, &config.perception)?;
    for r in &result.runs {
        if let Some(layers) = &r.final_map {
            let stem = format!("{}_{}_run{}", r.scenario, r.method.name().replace('+', "_"), r.run);
            write_layers(&a.out, &stem, layers, &config)?;
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&experiment_json(&result, &config.perception)?)?
        );
    } else {
        print!("{}", format_table(&result));
        println!("map layers (.npy, .pgm + .yaml) and pictures in {}", a.out.display());
    }
    Ok(())
}
