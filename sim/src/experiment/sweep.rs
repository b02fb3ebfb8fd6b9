//! `lac-sim sweep`: LaC's success rate as the Gaussian sigma scale, the Weber-Fechner
//! temperature T, the VLM latency and each perception error parameter vary, to show where
//! proactive mapping stops helping.

use image::{Rgb, RgbImage};
use lac_edge::map::SigmaMethod;
use lac_reason::SceneOracle;
use serde::{Deserialize, Serialize};

use super::method::Method;
use super::pictures::draw_text;
use super::plan::run_experiment;
use super::runner::RunConfig;
use crate::perception::profile::parameter_range;
use crate::perception::{HazardScore, PerceptionProfile};
use crate::scenario::Scenario;

/// One swept setting and its outcome over all scenarios.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepPoint {
    pub parameter: String,
    pub value: f64,
    pub successes: usize,
    pub runs: usize,
    pub collisions: usize,
    /// Reported hazards against ground truth, pooled over the point's runs.
    #[serde(default)]
    pub precision: Option<f64>,
    #[serde(default)]
    pub recall: Option<f64>,
}

impl SweepPoint {
    pub fn rate(&self) -> f64 {
        if self.runs == 0 { 0.0 } else { self.successes as f64 / self.runs as f64 }
    }
}

/// What to sweep.
#[derive(Debug, Clone)]
pub struct SweepPlan {
    pub sigma_scales: Vec<f64>,
    pub temperatures: Vec<f64>,
    /// sigma_k of the Weber-Fechner sweep (metres).
    pub sigma_k_m: f64,
    pub latencies_s: Vec<f64>,
    /// Perception error parameters (dotted names, see `PerceptionProfile::parameters`)
    /// and the values to set each to, one at a time on the base profile.
    pub perception: Vec<(String, Vec<f64>)>,
    pub runs: usize,
    pub seed: u64,
}

fn point(
    parameter: &str,
    value: f64,
    scenarios: &[Scenario],
    config: &RunConfig,
    plan: &SweepPlan,
    oracle: &SceneOracle,
) -> anyhow::Result<SweepPoint> {
    let r = run_experiment(scenarios, &[Method::Lac], plan.runs, plan.seed, config, oracle)?;
    tracing::info!(
        parameter,
        value,
        successes = r.runs.iter().filter(|x| x.success).count(),
        "sweep point"
    );
    let total = |f: fn(&HazardScore) -> u64| r.runs.iter().map(|x| f(&x.perception)).sum::<u64>();
    let tp = total(|s| s.true_positives);
    let (fp, fn_) = (total(|s| s.false_positives), total(|s| s.false_negatives));
    Ok(SweepPoint {
        parameter: parameter.to_string(),
        value,
        successes: r.runs.iter().filter(|x| x.success).count(),
        runs: r.runs.len(),
        collisions: r.runs.iter().filter(|x| x.collision.is_some()).count(),
        precision: (tp + fp > 0).then(|| tp as f64 / (tp + fp) as f64),
        recall: (tp + fn_ > 0).then(|| tp as f64 / (tp + fn_) as f64),
    })
}

/// Runs every point of the plan with LaC on `scenarios`.
pub fn run_sweep(
    scenarios: &[Scenario],
    base: &RunConfig,
    plan: &SweepPlan,
    oracle: &SceneOracle,
) -> anyhow::Result<Vec<SweepPoint>> {
    let mut out = Vec::new();
    let base_sigmas = match base.edge.map.gaussian.sigma {
        SigmaMethod::Fixed { sigmas_m } => sigmas_m,
        SigmaMethod::WeberFechner { .. } => [0.15, 0.20, 0.25],
    };
    for &s in &plan.sigma_scales {
        let mut c = base.clone();
        c.edge.map.gaussian.sigma = SigmaMethod::Fixed { sigmas_m: base_sigmas.map(|x| x * s) };
        out.push(point("sigma_scale", s, scenarios, &c, plan, oracle)?);
    }
    for &t in &plan.temperatures {
        let mut c = base.clone();
        c.edge.map.gaussian.sigma =
            SigmaMethod::WeberFechner { sigma_k_m: plan.sigma_k_m, temperature: t, floor_m: 0.01 };
        out.push(point("temperature", t, scenarios, &c, plan, oracle)?);
    }
    for &l in &plan.latencies_s {
        let mut c = base.clone();
        c.vlm_latency_s = l;
        c.vlm_jitter_s = base.vlm_jitter_s.min(l / 2.0);
        out.push(point("vlm_latency_s", l, scenarios, &c, plan, oracle)?);
    }
    for (name, values) in &plan.perception {
        for &v in values {
            let mut c = base.clone();
            c.perception.set_parameter(name, v)?;
            out.push(point(name, v, scenarios, &c, plan, oracle)?);
        }
    }
    Ok(out)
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

/// The sweep as a text table, one block per parameter.
pub fn format_sweep(points: &[SweepPoint]) -> String {
    let mut out = String::new();
    let mut last = "";
    for p in points {
        if p.parameter != last {
            out.push_str(&format!(
                "\n{:<38}{:>10}{:>8}{:>12}{:>11}{:>8}\n",
                p.parameter, "success", "rate", "collisions", "precision", "recall"
            ));
            last = &p.parameter;
        }
        let shown = |x: Option<f64>| x.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into());
        out.push_str(&format!(
            "{:<38}{:>10}{:>8.2}{:>12}{:>11}{:>8}\n",
            format!("{}", p.value),
            format!("{}/{}", p.successes, p.runs),
            p.rate(),
            p.collisions,
            shown(p.precision),
            shown(p.recall)
        ));
    }
    out
}

/// One panel per parameter: success rate (0..1) against the swept values.
pub fn plot_sweep(points: &[SweepPoint]) -> RgbImage {
    let mut params: Vec<&str> = points.iter().map(|p| p.parameter.as_str()).collect();
    params.dedup();
    let (pw, ph, m) = (320i64, 220i64, 36i64);
    let mut img = RgbImage::from_pixel(
        (pw * params.len().max(1) as i64) as u32,
        ph as u32,
        Rgb([255, 255, 255]),
    );
    for (k, param) in params.iter().enumerate() {
        let ox = k as i64 * pw;
        let pts: Vec<&SweepPoint> = points.iter().filter(|p| p.parameter == *param).collect();
        let (lo, hi) = pts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.value), b.max(p.value)));
        let span = (hi - lo).max(1e-9);
        let to_px = |v: f64, r: f64| {
            (
                ox + m + ((v - lo) / span * (pw - 2 * m) as f64) as i64,
                ph - m - (r * (ph - 2 * m) as f64) as i64,
            )
        };
        for x in ox + m..ox + pw - m {
            img.put_pixel(x as u32, (ph - m) as u32, Rgb([0, 0, 0]));
        }
        for y in m..=ph - m {
            img.put_pixel((ox + m) as u32, y as u32, Rgb([0, 0, 0]));
        }
        draw_text(&mut img, ox + m, 8, param, 1, [0, 0, 0]);
        draw_text(&mut img, ox + 4, m - 4, "1.0", 1, [80, 80, 80]);
        draw_text(&mut img, ox + 4, ph - m - 4, "0.0", 1, [80, 80, 80]);
        let mut prev: Option<(i64, i64)> = None;
        for p in &pts {
            let (x, y) = to_px(p.value, p.rate());
            if let Some((px, py)) = prev {
                let n = (x - px).abs().max((y - py).abs()).max(1);
                for i in 0..=n {
                    let (qx, qy) = (px + (x - px) * i / n, py + (y - py) * i / n);
                    if qx >= 0 && qy >= 0 && (qx as u32) < img.width() && (qy as u32) < img.height()
                    {
                        img.put_pixel(qx as u32, qy as u32, Rgb([30, 110, 230]));
                    }
                }
            }
            for dy in -3..=3 {
                for dx in -3..=3 {
                    let (qx, qy) = (x + dx, y + dy);
                    if qx >= 0 && qy >= 0 && (qx as u32) < img.width() && (qy as u32) < img.height()
                    {
                        img.put_pixel(qx as u32, qy as u32, Rgb([30, 110, 230]));
                    }
                }
            }
            draw_text(&mut img, x - 8, ph - m + 6, &format!("{}", p.value), 1, [0, 0, 0]);
            prev = Some((x, y));
        }
    }
    img
}
