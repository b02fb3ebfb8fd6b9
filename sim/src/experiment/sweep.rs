//! `lac-sim sweep`: every selected method's success rate as the Gaussian sigma scale, the
//! Weber-Fechner temperature T, the VLM latency and each perception error parameter vary,
//! one at a time, to show where proactive mapping stops helping and what the baselines do.

use std::time::Instant;

use lac_edge::map::SigmaMethod;
use lac_reason::SceneOracle;

use super::method::Method;
use super::plan::run_experiment;
use super::runner::RunConfig;
use super::sweep_summary::{RunOutcome, SweepPoint, SweepResult, summarise};
use crate::perception::PerceptionProfile;
use crate::perception::profile::parameter_range;
use crate::scenario::Scenario;

/// What to sweep.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    /// The methods every point runs (each on the same seeds at every point).
    pub methods: Vec<Method>,
    pub sigma_scales: Vec<f64>,
    pub temperatures: Vec<f64>,
    /// sigma_k of the Weber-Fechner sweep (metres).
    pub sigma_k_m: f64,
    pub latencies_s: Vec<f64>,
    /// Perception error parameters (dotted names, see `PerceptionProfile::parameters`)
    /// and the values to set each to, one at a time on the base profile.
    pub perception: Vec<(String, Vec<f64>)>,
    /// Runs per scenario, method and point (alternating the scenario's routes).
    pub runs: usize,
    pub seed: u64,
}

/// Every (parameter, value) of the plan with its run configuration, in sweep order.
pub fn sweep_configs(
    base: &RunConfig,
    plan: &SweepPlan,
) -> anyhow::Result<Vec<(String, f64, RunConfig)>> {
    let mut out = Vec::new();
    let base_sigmas = match base.edge.map.gaussian.sigma {
        SigmaMethod::Fixed { sigmas_m } => sigmas_m,
        SigmaMethod::WeberFechner { .. } => [0.15, 0.20, 0.25],
    };
    for &s in &plan.sigma_scales {
        let mut c = base.clone();
        c.edge.map.gaussian.sigma = SigmaMethod::Fixed { sigmas_m: base_sigmas.map(|x| x * s) };
        out.push(("sigma_scale".to_string(), s, c));
    }
    for &t in &plan.temperatures {
        let mut c = base.clone();
        c.edge.map.gaussian.sigma =
            SigmaMethod::WeberFechner { sigma_k_m: plan.sigma_k_m, temperature: t, floor_m: 0.01 };
        out.push(("temperature".to_string(), t, c));
    }
    for &l in &plan.latencies_s {
        let mut c = base.clone();
        c.vlm_latency_s = l;
        c.vlm_jitter_s = base.vlm_jitter_s.min(l / 2.0);
        out.push(("vlm_latency_s".to_string(), l, c));
    }
    for (name, values) in &plan.perception {
        for &v in values {
            let mut c = base.clone();
            c.perception.set_parameter(name, v)?;
            out.push((name.clone(), v, c));
        }
    }
    Ok(out)
}

/// Runs every point of the plan with every method of the plan on `scenarios`. Every
/// point uses the plan's seed, so the methods see the same runs at every value; a point
/// whose configuration equals an earlier one's (the base value of several parameters)
/// reuses that point's runs, since a run is determined by its seed and configuration.
pub fn run_sweep(
    scenarios: &[Scenario],
    base: &RunConfig,
    plan: &SweepPlan,
    oracle: &SceneOracle,
) -> anyhow::Result<SweepResult> {
    let start = Instant::now();
    let mut done: Vec<(RunConfig, Vec<RunOutcome>)> = Vec::new();
    let mut points: Vec<SweepPoint> = Vec::new();
    for (parameter, value, config) in sweep_configs(base, plan)? {
        let cached = done.iter().position(|(c, _)| *c == config);
        let index = match cached {
            Some(i) => i,
            None => {
                let r = run_experiment(
                    scenarios,
                    &plan.methods,
                    plan.runs,
                    plan.seed,
                    &config,
                    oracle,
                )?;
                done.push((config, r.runs.iter().map(RunOutcome::from).collect()));
                done.len() - 1
            }
        };
        let point = summarise(&parameter, value, &plan.methods, &done[index].1);
        for m in &point.methods {
            tracing::info!(
                parameter,
                value,
                method = m.method.name(),
                successes = m.successes,
                runs = m.runs,
                reused = cached.is_some(),
                "sweep point"
            );
        }
        points.push(point);
    }
    Ok(SweepResult {
        seed: plan.seed,
        runs: plan.runs,
        scenarios: scenarios.iter().map(|s| s.name.clone()).collect(),
        methods: plan.methods.clone(),
        base_perception: base.perception.name.clone(),
        wall_time_s: start.elapsed().as_secs_f64(),
        points,
    })
}

/// Every error parameter of the realistic profile with `factors` times its realistic
/// value (0 = no error), capped at the parameter's largest accepted value.
pub fn perception_sweep(factors: &[f64]) -> Vec<(String, Vec<f64>)> {
    PerceptionProfile::realistic()
        .parameters()
        .into_iter()
        .filter(|(name, _)| SWEPT_PERCEPTION.contains(name))
        .map(|(name, value)| {
            let mut values: Vec<f64> = Vec::new();
            for f in factors {
                let (lo, hi) = parameter_range(name);
                let mut v = (f * value).clamp(lo, hi);
                if name.ends_with("_px") {
                    v = v.round();
                }
                if !values.contains(&v) {
                    values.push(v);
                }
            }
            (name.to_string(), values)
        })
        .collect()
}

/// The error parameters a sweep varies (sizes and answer formats are left out).
pub const SWEPT_PERCEPTION: [&str; 13] = [
    "vlm.miss_rate",
    "vlm.false_hazard_rate",
    "vlm.anxiety_off_by_one_rate",
    "vlm.paraphrase_rate",
    "vlm.latency_log_sigma",
    "segmentation.frame_miss_rate",
    "segmentation.mask_boundary_px",
    "segmentation.false_blob_rate",
    "segmentation.label_mismatch_rate",
    "depth.noise_quadratic_per_m",
    "depth.hole_rate",
    "odometry.scale_error_std",
    "odometry.heading_drift_std_rad_per_m",
];
