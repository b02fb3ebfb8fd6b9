//! `lac-bench mppi`: time of one MPPI control iteration (2000 samples x 56 steps, Nav2's
//! sizes) on a 200 x 200 cost grid with obstacles and hazard blobs, single-threaded (a
//! rayon pool of one thread) and on all threads; median and p90 over 50 timed calls of the
//! fused rollout kernel, against the scalar kernel timed call for call in the same run.

use std::time::Instant;

use anyhow::Context;
use lac_edge::control::{CostGridRef, Mppi, MppiConfig, RobotState, RolloutKernel};
use lac_edge::map::GridGeometry;

const WARMUP: usize = 10;
const ITERATIONS: usize = 50;
const GRID: usize = 200;
const RESOLUTION: f64 = 0.05;

/// A 10 m x 10 m world: a wall with a gap, a box, and three Gaussian hazard blobs.
fn world() -> (GridGeometry, Vec<f32>) {
    let geometry = GridGeometry::new(GRID, GRID, RESOLUTION, 0.0, 0.0);
    let blobs = [(4.2, 5.3, 0.35, 1.0f32), (6.5, 4.4, 0.25, 0.66), (3.0, 3.8, 0.2, 0.33)];
    let mut cells = vec![0.0f32; geometry.len()];
    for y in 0..GRID {
        for x in 0..GRID {
            let (wx, wy) = geometry.cell_center(x, y);
            let wall = (wx - 7.0).abs() < 0.1 && !(4.3..5.7).contains(&wy);
            let block = (5.2..5.8).contains(&wx) && (3.0..3.6).contains(&wy);
            let mut c = if wall || block { 1.0f32 } else { 0.0 };
            for &(bx, by, s, a) in &blobs {
                let d2 = (wx - bx).powi(2) + (wy - by).powi(2);
                c = c.max(a * (-d2 / (2.0 * s * s)).exp() as f32);
            }
            cells[geometry.index(x, y)] = c;
        }
    }
    (geometry, cells)
}

/// Median and p90 (ms) of one kernel's calls.
struct Timing {
    median_ms: f64,
    p90_ms: f64,
}

impl Timing {
    fn of(mut times: Vec<f64>) -> Self {
        times.sort_by(f64::total_cmp);
        let pick = |q: f64| times[((times.len() - 1) as f64 * q).round() as usize];
        Self { median_ms: pick(0.5), p90_ms: pick(0.9) }
    }
}

struct CaseResult {
    fused: Timing,
    scalar: Timing,
    mean_effective_samples: f64,
}

/// Drives two controllers with the same seed, one per kernel, alternating calls so both
/// see the same machine load; their outputs must be equal call for call.
fn time_case(threads_in_config: usize) -> anyhow::Result<CaseResult> {
    let (geometry, cells) = world();
    let grid = CostGridRef::new(geometry, &cells).context("bench cost grid")?;
    let path: Vec<(f64, f64)> = (0..=160).map(|i| (1.5 + i as f64 * 0.05, 5.0)).collect();
    let goal = (9.5, 5.0, None);
    let config = MppiConfig { threads: threads_in_config, ..MppiConfig::default() };
    let mut fused = Mppi::new(config.clone(), 42).context("controller")?;
    let mut scalar = Mppi::new(config, 42).context("controller")?;
    scalar.set_rollout_kernel(RolloutKernel::Scalar);
    let mut state = RobotState::new(2.5, 5.0, 0.0);
    let (mut fused_times, mut scalar_times) =
        (Vec::with_capacity(ITERATIONS), Vec::with_capacity(ITERATIONS));
    let mut ess = 0.0;
    for i in 0..WARMUP + ITERATIONS {
        let start = Instant::now();
        let out = fused.compute(state, &grid, &path, goal).context("control iteration")?;
        let fused_ms = start.elapsed().as_secs_f64() * 1e3;
        let start = Instant::now();
        let reference = scalar.compute(state, &grid, &path, goal).context("control iteration")?;
        let scalar_ms = start.elapsed().as_secs_f64() * 1e3;
        anyhow::ensure!(out == reference, "call {i}: the fused and scalar kernels differ");
        if i >= WARMUP {
            fused_times.push(fused_ms);
            scalar_times.push(scalar_ms);
            ess += out.stats.effective_samples;
        }
        // Drive the robot with its own command so the window and warm start evolve.
        let dt = fused.config().dt;
        let c = out.cmd;
        state.x += c.v * state.yaw.cos() * dt;
        state.y += c.v * state.yaw.sin() * dt;
        state.yaw += c.w * dt;
        (state.v, state.w) = (c.v, c.w);
    }
    Ok(CaseResult {
        fused: Timing::of(fused_times),
        scalar: Timing::of(scalar_times),
        mean_effective_samples: ess / ITERATIONS as f64,
    })
}

pub fn run(json: bool) -> anyhow::Result<()> {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let defaults = MppiConfig::default();
    let cases = [("single_thread", 1usize), ("all_threads", all)];
    for (case, threads) in cases {
        // Both cases run the controller on the ambient rayon pool (`threads = 0`) inside a
        // pool of the given size, so the single-thread figure includes rayon's overhead.
        let pool =
            rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("rayon pool")?;
        let t = pool.install(|| time_case(0))?;
        let round = |ms: f64| (ms * 1000.0).round() / 1000.0;
        let ratio = t.fused.median_ms / t.scalar.median_ms;
        if json {
            println!(
                "{}",
                serde_json::json!({
                    "bench": "mppi",
                    "case": case,
                    "samples": defaults.samples,
                    "steps": defaults.steps,
                    "threads": threads,
                    "grid": format!("{GRID}x{GRID}"),
                    "iterations": ITERATIONS,
                    "median_ms": round(t.fused.median_ms),
                    "p90_ms": round(t.fused.p90_ms),
                    "effective_samples": (t.mean_effective_samples * 10.0).round() / 10.0,
                    "scalar_median_ms": round(t.scalar.median_ms),
                    "scalar_p90_ms": round(t.scalar.p90_ms),
                    "ratio_to_scalar": (ratio * 1000.0).round() / 1000.0,
                })
            );
        } else {
            println!(
                "mppi {case}: {} x {} on {GRID}x{GRID}, {threads} thread(s): median {:.3} ms, p90 {:.3} ms (ESS {:.1}); scalar kernel median {:.3} ms, p90 {:.3} ms; fused / scalar {ratio:.3}",
                defaults.samples,
                defaults.steps,
                t.fused.median_ms,
                t.fused.p90_ms,
                t.mean_effective_samples,
                t.scalar.median_ms,
                t.scalar.p90_ms,
            );
        }
    }
    Ok(())
}
