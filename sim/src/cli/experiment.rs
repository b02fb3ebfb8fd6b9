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
}

/// The run configuration with the perception profile named on the command line.
fn with_perception(mut config: RunConfig, arg: Option<&str>) -> anyhow::Result<RunConfig> {
    if let Some(arg) = arg {
        config.perception = PerceptionProfile::from_arg(arg)?;
    }
    Ok(config)
}

fn load_config(path: Option<&PathBuf>) -> anyhow::Result<RunConfig> {
    match path {
        None => Ok(RunConfig::default()),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("parsing {}", p.display()))
        }
    }
}

fn parse_list<T>(s: &str, f: impl Fn(&str) -> Result<T, String>) -> anyhow::Result<Vec<T>> {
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
    let config = with_perception(load_config(a.config.as_ref())?, a.perception.as_deref())?;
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

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[arg(long, default_value = "danger_sign,dynamic_door,seated_chair")]
    pub scenarios: String,
    /// Factors applied to the fixed sigmas (0.15, 0.20, 0.25 m).
    #[arg(long, default_value = "0.25,0.5,0.75,1,1.5")]
    pub sigma_scales: String,
    /// Temperatures T of the Weber-Fechner sigma `sigma_k ln(a / T)`.
    #[arg(long, default_value = "0.1,0.3,0.5")]
    pub temperatures: String,
    #[arg(long, default_value_t = 0.1)]
    pub sigma_k: f64,
    /// Modelled VLM latencies (s).
    #[arg(long, default_value = "1,4,8,16")]
    pub latencies: String,
    /// Multiples of each perception error parameter's realistic value to sweep, one
    /// parameter at a time on the base profile (empty: no perception sweep).
    #[arg(long, default_value = "0,1,2")]
    pub perception_factors: String,
    /// Base perception profile of every point: `perfect`, `realistic` or a file.
    #[arg(long)]
    pub perception: Option<String>,
    /// Runs per scenario and point (alternating directions).
    #[arg(long, default_value_t = 2)]
    pub runs: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
    #[arg(long)]
    pub config: Option<PathBuf>,
}

pub fn sweep(a: SweepArgs) -> anyhow::Result<()> {
    use lac_sim::experiment::sweep::{
        SweepPlan, format_sweep, perception_sweep, plot_sweep, run_sweep,
    };
    let scenarios =
        parse_list(&a.scenarios, |s| Scenario::load_or_builtin(s).map_err(|e| e.to_string()))?;
    let numbers = |s: &str| parse_list(s, |v| v.parse::<f64>().map_err(|e| format!("{v:?}: {e}")));
    let plan = SweepPlan {
        sigma_scales: numbers(&a.sigma_scales)?,
        temperatures: numbers(&a.temperatures)?,
        sigma_k_m: a.sigma_k,
        latencies_s: numbers(&a.latencies)?,
        perception: perception_sweep(&numbers(&a.perception_factors)?),
        runs: a.runs,
        seed: a.seed,
    };
    let config = with_perception(load_config(a.config.as_ref())?, a.perception.as_deref())?;
    let oracle = SceneOracle::from_settings(OracleSettings::default(), std::path::Path::new("."))?;
    let points = run_sweep(&scenarios, &config, &plan, &oracle)?;
    std::fs::create_dir_all(&a.out)?;
    std::fs::write(a.out.join("sweep.json"), serde_json::to_vec_pretty(&points)?)?;
    plot_sweep(&points).save(a.out.join("sweep.png"))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&points)?);
    } else {
        print!("{}", format_sweep(&points));
        println!("\nsweep.json and sweep.png in {}", a.out.display());
    }
    Ok(())
}
