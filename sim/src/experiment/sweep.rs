//! `lac-sim sweep`: LaC's success rate as the Gaussian sigma scale, the Weber-Fechner
//! temperature T and the VLM latency vary, to show where proactive mapping stops helping.

use image::{Rgb, RgbImage};
use lac_edge::map::SigmaMethod;
use lac_reason::SceneOracle;
use serde::{Deserialize, Serialize};

use super::method::Method;
use super::pictures::draw_text;
use super::plan::run_experiment;
use super::runner::RunConfig;
use crate::scenario::Scenario;

/// One swept setting and its outcome over all scenarios.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepPoint {
    pub parameter: String,
    pub value: f64,
    pub successes: usize,
    pub runs: usize,
    pub collisions: usize,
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
    Ok(SweepPoint {
        parameter: parameter.to_string(),
        value,
        successes: r.runs.iter().filter(|x| x.success).count(),
        runs: r.runs.len(),
        collisions: r.runs.iter().filter(|x| x.collision.is_some()).count(),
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
    Ok(out)
}

/// The sweep as a text table, one block per parameter.
pub fn format_sweep(points: &[SweepPoint]) -> String {
    let mut out = String::new();
    let mut last = "";
    for p in points {
        if p.parameter != last {
            out.push_str(&format!(
                "\n{:<16}{:>10}{:>12}{:>12}\n",
                p.parameter, "success", "rate", "collisions"
            ));
            last = &p.parameter;
        }
        out.push_str(&format!(
            "{:<16}{:>10}{:>12.2}{:>12}\n",
            format!("{}", p.value),
            format!("{}/{}", p.successes, p.runs),
            p.rate(),
            p.collisions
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
