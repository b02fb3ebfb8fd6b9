//! `lac-sim sweep`: every selected method against sigma scale, temperature T, VLM latency
//! and each perception error parameter, one at a time; a text table, `sweep.json` and
//! one PNG plot per parameter.

use std::path::PathBuf;

use clap::Args;
use lac_reason::{OracleSettings, SceneOracle};
use lac_sim::Scenario;
use lac_sim::experiment::Method;
use lac_sim::experiment::sweep::{SweepPlan, perception_sweep, run_sweep};
use lac_sim::experiment::sweep_plot::write_sweep_plots;
use lac_sim::experiment::sweep_summary::format_sweep;

use super::experiment::{load_config, parse_list, with_perception};

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[arg(long, default_value = "danger_sign,dynamic_door,seated_chair")]
    pub scenarios: String,
    /// Comma-separated methods every point runs (see `lac-sim experiment --methods`).
    #[arg(long, default_value = "geometric,e2map,lac,lac+e2map")]
    pub methods: String,
    /// Factors applied to the fixed sigmas (0.15, 0.20, 0.25 m), e.g. `0.5,1,1.5`; empty
    /// (the default): not swept.
    #[arg(long, default_value = "")]
    pub sigma_scales: String,
    /// Temperatures T of the Weber-Fechner sigma `sigma_k ln(a / T)`; empty: not swept.
    #[arg(long, default_value = "")]
    pub temperatures: String,
    #[arg(long, default_value_t = 0.1)]
    pub sigma_k: f64,
    /// Modelled VLM latencies (s), e.g. `1,4,12`; empty (the default): not swept.
    #[arg(long, default_value = "")]
    pub latencies: String,
    /// Multiples of each perception error parameter's realistic value to sweep, one
    /// parameter at a time on the base profile (empty: no perception sweep). The default
    /// grid (13 parameters at 0, 1 and 3 times realistic, 4 methods, 1 run per scenario)
    /// is 27 distinct settings, about 320 runs.
    #[arg(long, default_value = "0,1,3")]
    pub perception_factors: String,
    /// Base perception profile of every point: `perfect`, `realistic` or a file.
    #[arg(long)]
    pub perception: Option<String>,
    /// Runs per scenario, method and point (alternating directions; 2 covers both).
    #[arg(long, default_value_t = 1)]
    pub runs: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Directory for sweep.json and the plots (`<parameter>.png`).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    #[arg(long)]
    pub json: bool,
    #[arg(long)]
    pub config: Option<PathBuf>,
}

pub fn run(a: SweepArgs) -> anyhow::Result<()> {
    let scenarios =
        parse_list(&a.scenarios, |s| Scenario::load_or_builtin(s).map_err(|e| e.to_string()))?;
    let methods = parse_list(&a.methods, Method::parse)?;
    anyhow::ensure!(!methods.is_empty(), "--methods names no method");
    let numbers = |s: &str| parse_list(s, |v| v.parse::<f64>().map_err(|e| format!("{v:?}: {e}")));
    let plan = SweepPlan {
        methods,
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
    let result = run_sweep(&scenarios, &config, &plan, &oracle)?;
    std::fs::create_dir_all(&a.out)?;
    std::fs::write(a.out.join("sweep.json"), serde_json::to_vec_pretty(&result)?)?;
    let plots = write_sweep_plots(&result, &a.out)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&result)?);
    } else {
        print!("{}", format_sweep(&result));
        println!(
            "\n{} points in {:.1} s wall time; sweep.json and {} plots in {}",
            result.points.len(),
            result.wall_time_s,
            plots.len(),
            a.out.display()
        );
    }
    Ok(())
}
